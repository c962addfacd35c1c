// How the window is divided among the split view's viewports, and the settings each one
// draws with. Plain data and arithmetic, no GL: the tests check it directly.
#pragma once

#include <shadelab/scene/scene.h>

#include <optional>
#include <string>
#include <vector>

namespace shadelab::viewer {

inline constexpr int kMaxViewports = 4;

// A rectangle in framebuffer pixels with GL's origin: (x, y) is the bottom-left corner.
struct ViewRect {
  int x = 0, y = 0, width = 0, height = 0;
  float aspect() const { return height > 0 ? float(width) / float(height) : 1.0f; }
  // (px, py) in framebuffer pixels with the origin at the top left (as the cursor is).
  bool containsTopLeft(double px, double py, int framebufferHeight) const;
};

// 1, 2 or 3 viewports side by side in equal columns; 4 in a 2 x 2 grid (row-major from the
// top left). Columns and rows split the framebuffer exactly (the widths sum to `width`);
// count is clamped to [1, kMaxViewports].
std::vector<ViewRect> layoutViewports(int count, int width, int height);

// A rectangle in screen coordinates with the origin at the top left (ImGui's and the
// cursor's units).
struct WindowRect {
  float left = 0, top = 0, right = 0, bottom = 0;
};

// The window in its two units, which differ on HiDPI screens where the framebuffer has more
// pixels than the window has screen coordinates (macOS, Wayland: twice as many at scale 2;
// on X11 and Windows they are equal and the content scale enlarges the UI instead):
// - framebuffer pixels: GL viewports, the viewer's targets, the UI's cached layer, screenshots;
// - screen coordinates: the window size, cursor positions, drags, ImGui's DisplaySize.
// Every conversion between them is here, so that the tests can check a framebuffer twice the
// window's size, which Xvfb cannot show.
struct WindowGeometry {
  int windowWidth = 0, windowHeight = 0;            // screen coordinates
  int framebufferWidth = 0, framebufferHeight = 0;  // pixels

  bool drawable() const { return framebufferWidth > 0 && framebufferHeight > 0; }
  // The whole framebuffer: what is drawn, and what a screenshot holds.
  ViewRect framebufferRect() const { return {0, 0, framebufferWidth, framebufferHeight}; }
  // Framebuffer pixels per screen coordinate in x and y (1 while either size is empty).
  double scaleX() const;
  double scaleY() const;
  std::vector<ViewRect> viewports(int count) const {
    return layoutViewports(count, framebufferWidth, framebufferHeight);
  }
  // The viewport under a cursor position (screen coordinates, top-left origin), or -1.
  int viewportAt(int count, double windowX, double windowY) const;
  // A viewport (framebuffer pixels, GL origin) in screen coordinates from the top left, for
  // what ImGui draws on it.
  WindowRect toWindow(const ViewRect& r) const;
  // A viewport's height in screen coordinates: a drag over it turns the camera by 360
  // degrees whatever the pixel density.
  float heightInWindowUnits(const ViewRect& r) const;
  // The factor for ImGui's sizes (in screen coordinates) from GLFW's content scale: the
  // content scale is the pixel density relative to 96 dpi, of which the framebuffer scale
  // already provides the part that GLFW's screen coordinates hide (so 1 on macOS at scale 2,
  // the content scale on X11 and Windows).
  float uiScale(float contentScale) const;
};

// What one viewport draws: its own shading frequency, interpolation and, optionally, one
// reflection model for every material (otherwise each material's own).
struct ViewportSettings {
  scene::Shading shading = scene::Shading::Phong;
  scene::Interpolation interpolation = scene::Interpolation::Perspective;
  std::optional<int> model;  // shading::MODEL_*

  // "flat", "gouraud / cook-torrance", "phong / screen": the shading, then what differs from
  // the scene's materials and perspective-correct interpolation.
  std::string label() const;
};

// The split view's starting settings: flat, Gouraud, Phong (the thesis's comparison), and
// fourth Phong with screen-space (affine) interpolation.
ViewportSettings defaultSplitSettings(int index);

}  // namespace shadelab::viewer
