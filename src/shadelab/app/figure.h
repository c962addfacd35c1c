// Figures made of labelled panels: the thesis's comparison (rows sphere and cube, columns
// flat, Gouraud, Phong) and, later, material charts.
#pragma once

#include <shadelab/core/image.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/mesh_file.h>
#include <shadelab/scene/scene.h>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace shadelab::app {

struct Panel {
  scene::Scene scene;
  std::string label;
  std::optional<render::BackendKind> backend;  // default: the figure's
};

struct FigureLayout {
  int panelWidth = 0;  // 0: panelSize (square panels)
  std::string title;
  std::vector<std::string> columnLabels;
  std::vector<std::string> rowLabels;
  int panelSize = 256;  // pixels, square panels
  int columns = 0;      // 0: one per column label
  int textScale = 2;    // stb_easy_font pixel multiplier of every label
};

struct LabelledImage {
  Image image;  // display-encoded, at most the panel's size
  std::string label;
};

// Lays out images row-major (rows x columns = panels.size()) in one image with a title,
// column headers, row labels and a label under each panel; an image smaller than the panel
// is centred in it.
Image composeFigure(const FigureLayout& layout, const std::vector<LabelledImage>& panels);

// `image` (display-encoded, straight alpha) scaled down by a box filter to fit inside
// width x height, keeping its aspect ratio, over white.
Image fitImage(const Image& image, int width, int height);

// Renders panels row-major (rows x columns = panels.size()) into one sRGB-encoded image
// with a title, column headers and row labels; each scene's own tone mapping applies.
// `loader` loads the model files the scenes name.
Image renderFigure(render::Renderer& renderer, const render::RenderOptions& options, const FigureLayout& layout,
                   const std::vector<Panel>& panels, const scene::MeshFileLoader& loader = {});

// The default comparison figure: rows sphere and cube, columns flat, Gouraud, Phong.
Image comparisonFigure(render::Renderer& renderer, const render::RenderOptions& options, int panelSize = 256,
                       int samples = 4);

// The same comparison for a user's scene or model (`name` in the title): one row, columns
// flat, Gouraud and Phong, each with the scene's own camera, lights and materials, panels
// panelSize pixels high and as wide as the scene's aspect.
Image sceneFigure(render::Renderer& renderer, const render::RenderOptions& options, const scene::Scene& scene,
                  const std::string& name, const scene::MeshFileLoader& loader, int panelSize = 256, int samples = 4);

// The material chart: roughness x metallic sweeps, anisotropy strengths and rotations, the
// thesis's three surfaces and other models, and the measured metals; spheres under a key
// light, a fill light and ambient, tone mapped with Khronos PBR Neutral.
Image materialChart(render::Renderer& renderer, const render::RenderOptions& options, int panelSize = 160,
                    int samples = 4);

// Shadow filters side by side on scenes/shadows.json's spot light: hard, PCF, PCSS (both
// backends) and exact ray-traced shadows (always on the CPU backend, the ground truth).
Image shadowFigure(render::Renderer& renderer, const render::RenderOptions& options, int samples = 4);

}  // namespace shadelab::app
