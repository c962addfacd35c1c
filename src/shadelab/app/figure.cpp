#include <shadelab/app/figure.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/core/text.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/presets.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace shadelab::app {

namespace {
constexpr int kMargin = 8;
const glm::vec4 kPaper{1.0f, 1.0f, 1.0f, 1.0f};
const glm::vec4 kInk{0.08f, 0.08f, 0.08f, 1.0f};
}  // namespace

Image composeFigure(const FigureLayout& layout, const std::vector<LabelledImage>& panels) {
  const int cols = layout.columns > 0 ? layout.columns : int(std::max<std::size_t>(layout.columnLabels.size(), 1));
  const int rows = int((panels.size() + std::size_t(cols) - 1) / std::size_t(cols));
  SHADELAB_ASSERT(rows > 0, "app::composeFigure(): no panels");
  const int lineH = textHeight(layout.textScale) + kMargin;
  int rowLabelW = 0;
  for (const std::string& r : layout.rowLabels) rowLabelW = std::max(rowLabelW, textWidth(r, layout.textScale));
  if (rowLabelW > 0) rowLabelW += 2 * kMargin;
  const int titleH = layout.title.empty() ? 0 : lineH + kMargin;
  const int headerH = layout.columnLabels.empty() ? 0 : lineH;
  const int panelLabelH = lineH;  // under each panel
  const int panelW = layout.panelWidth > 0 ? layout.panelWidth : layout.panelSize;
  const int panelH = layout.panelSize;
  const int cellW = panelW + kMargin;
  const int cellH = panelH + panelLabelH + kMargin;
  Image figure(kMargin + rowLabelW + cols * cellW, titleH + headerH + rows * cellH + kMargin, kPaper);

  if (!layout.title.empty()) drawText(figure, kMargin, kMargin, layout.title, layout.textScale, kInk);
  for (int c = 0; c < cols && c < int(layout.columnLabels.size()); ++c) {
    const std::string& label = layout.columnLabels[std::size_t(c)];
    const int x = kMargin + rowLabelW + c * cellW + (panelW - textWidth(label, layout.textScale)) / 2;
    drawText(figure, x, titleH + kMargin / 2, label, layout.textScale, kInk);
  }
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const int r = int(i) / cols;
    const int c = int(i) % cols;
    const Image& img = panels[i].image;
    // Centred in its cell (an image smaller than the panel keeps the paper around it).
    const int x = kMargin + rowLabelW + c * cellW;
    const int y = titleH + headerH + r * cellH;
    figure.blit(img, x + std::max(0, (panelW - img.width()) / 2), y + std::max(0, (panelH - img.height()) / 2));
    const std::string& label = panels[i].label;
    drawText(figure, x + (panelW - textWidth(label, layout.textScale)) / 2, y + panelH + kMargin / 2, label,
             layout.textScale, kInk);
    if (c == 0 && r < int(layout.rowLabels.size()))
      drawText(figure, kMargin, y + panelH / 2 - textHeight(layout.textScale) / 2, layout.rowLabels[std::size_t(r)],
               layout.textScale, kInk);
  }
  return figure;
}

Image renderFigure(render::Renderer& renderer, const render::RenderOptions& options, const FigureLayout& layout,
                   const std::vector<Panel>& panels, const scene::MeshFileLoader& loader) {
  const int panelW = layout.panelWidth > 0 ? layout.panelWidth : layout.panelSize;
  const int panelH = layout.panelSize;
  std::vector<LabelledImage> images;
  for (const Panel& panel : panels) {
    scene::Scene s = panel.scene;
    s.render.width = panelW;
    s.render.height = panelH;
    const scene::PreparedScene prepared = scene::prepareScene(s, loader);
    render::RenderOptions o = options;
    if (panel.backend) o.backend = *panel.backend;
    Image img = renderer.render(prepared, o).image;
    // Composite over the panel's background so transparent pixels show it, then encode.
    for (glm::vec4& p : img.pixels()) p = glm::vec4(glm::vec3(p), 1.0f);
    applyOutputTransform(img, s.render.toneMap, s.render.exposure, Encoding::Srgb);
    images.push_back({std::move(img), panel.label});
  }
  return composeFigure(layout, images);
}

Image fitImage(const Image& image, int width, int height) {
  // The largest scale that fits, each output pixel the mean of the source area it covers
  // (a box filter; exact fractional coverage), on white where the image is transparent.
  const double scale = std::min({double(width) / image.width(), double(height) / image.height(), 1.0});
  const int w = std::max(1, int(std::lround(image.width() * scale))),
            h = std::max(1, int(std::lround(image.height() * scale)));
  Image out(w, h, kPaper);
  const double sx = double(image.width()) / w, sy = double(image.height()) / h;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double x0 = x * sx, x1 = (x + 1) * sx, y0 = y * sy, y1 = (y + 1) * sy;
      glm::dvec4 sum(0.0);
      double area = 0.0;
      for (int j = int(y0); j < int(std::ceil(y1)) && j < image.height(); ++j)
        for (int i = int(x0); i < int(std::ceil(x1)) && i < image.width(); ++i) {
          const double a = (std::min(x1, double(i + 1)) - std::max(x0, double(i))) *
                           (std::min(y1, double(j + 1)) - std::max(y0, double(j)));
          sum += a * glm::dvec4(image.at(i, j));
          area += a;
        }
      const glm::dvec4 mean = sum / area;
      // Straight alpha over white paper.
      out.at(x, y) = glm::vec4(glm::vec3(glm::dvec3(mean) * mean.w + (1.0 - mean.w)), 1.0f);
    }
  return out;
}

Image comparisonFigure(render::Renderer& renderer, const render::RenderOptions& options, int panelSize, int samples) {
  FigureLayout layout;
  layout.title = "shading frequency x shape, Phong reflection model, " +
                 std::string(render::toString(options.backend)) + " backend";
  layout.columnLabels = {"flat", "Gouraud", "Phong"};
  layout.rowLabels = {"sphere", "cube"};
  layout.panelSize = panelSize;
  const scene::Shading shadings[] = {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong};
  std::vector<Panel> panels;
  for (const scene::Scene& base : {scene::sphereScene(), scene::cubeScene()}) {
    for (scene::Shading sh : shadings) {
      scene::Scene s = base;
      s.render.shading = sh;
      s.render.samples = samples;
      // Counted from the primitives' parameters: no need to build the meshes twice.
      std::uint64_t tris = 0;
      for (const scene::Object& o : s.objects)
        tris += scene::primitiveTriangleCount(std::get<scene::PrimitiveSpec>(o.mesh));
      panels.push_back({s, std::to_string(tris) + " triangles", std::nullopt});
    }
  }
  return renderFigure(renderer, options, layout, panels);
}

Image sceneFigure(render::Renderer& renderer, const render::RenderOptions& options, const scene::Scene& scene,
                  const std::string& name, const scene::MeshFileLoader& loader, int panelSize, int samples) {
  FigureLayout layout;
  layout.title = name + ": shading frequency, " + std::string(render::toString(options.backend)) + " backend";
  layout.columnLabels = {"flat", "Gouraud", "Phong"};
  layout.panelSize = panelSize;
  layout.panelWidth = std::max(1, int(std::lround(double(panelSize) * scene.render.width / scene.render.height)));
  const std::size_t triangles = scene::prepareScene(scene, loader).triangleCount();
  std::vector<Panel> panels;
  for (scene::Shading sh : {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong}) {
    scene::Scene s = scene;
    s.render.shading = sh;
    s.render.samples = samples;
    panels.push_back({s, std::to_string(triangles) + " triangles", std::nullopt});
  }
  return renderFigure(renderer, options, layout, panels, loader);
}

namespace {

// One sphere in the studio environment (image-based light: metals reflect a room, as in the
// peers' material views) and under a key light for a highlight; the background stays a flat
// grey so the sphere reads against it.
scene::Scene chartScene(const scene::Material& material, int samples) {
  scene::Scene s;
  s.camera.position = {0.0f, 0.0f, 4.2f};
  s.camera.fovY = 32.0f;
  scene::Light studio;
  studio.type = shading::LIGHT_ENVIRONMENT;
  studio.preset = "studio";
  studio.background = false;
  studio.intensity = 0.55f;  // the room's mean radiance is about 1: white would clip
  scene::Light key;
  key.type = shading::LIGHT_DIRECTIONAL;
  key.direction = glm::normalize(glm::vec3(-0.6f, -0.5f, -0.7f));
  key.intensity = 1.5f;
  s.lights = {studio, key};
  s.materials["m"] = material;
  scene::Object o;
  scene::PrimitiveSpec sphere;
  sphere.primitive = "uv-sphere";
  sphere.stacks = 96;
  sphere.slices = 192;
  o.mesh = sphere;
  o.material = "m";
  o.transform.rotate = {20.0f, 0.0f, 0.0f};  // tilt the tangent frame: anisotropy reads better
  s.objects = {o};
  s.render.shading = scene::Shading::Phong;
  s.render.samples = samples;
  s.render.toneMap = ToneMap::PbrNeutral;
  s.render.background = glm::vec3(0.18f);
  return s;
}

scene::Material preset(const char* name) {
  const std::optional<scene::Material> m = scene::materialPreset(name);
  SHADELAB_ASSERT(m.has_value(), "app::materialChart(): missing preset");
  return *m;
}

std::string fixed(float v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, double(v));
  return buf;
}

}  // namespace

Image materialChart(render::Renderer& renderer, const render::RenderOptions& options, int panelSize, int samples) {
  FigureLayout layout;
  layout.title = "materials: cook-torrance (glTF), anisotropic GGX, the thesis's surfaces, measured metals";
  layout.columns = 6;
  layout.panelSize = panelSize;
  layout.rowLabels = {"dielectric", "metal", "anisotropy", "surfaces", "metals", "metals"};
  std::vector<Panel> panels;
  auto add = [&](const scene::Material& m, const std::string& label) {
    panels.push_back({chartScene(m, samples), label, std::nullopt});
  };
  const float roughness[] = {0.05f, 0.2f, 0.35f, 0.5f, 0.75f, 1.0f};
  for (int metal = 0; metal < 2; ++metal)
    for (float r : roughness) {
      scene::Material m;
      m.model = shading::MODEL_COOK_TORRANCE;
      m.baseColor = metal ? glm::vec3(0.95f, 0.64f, 0.54f) : glm::vec3(0.7f, 0.12f, 0.1f);
      m.metallic = float(metal);
      m.roughness = r;
      add(m, "rough " + fixed(r, 2));
    }
  struct Aniso {
    float strength, rotation;
  };
  for (Aniso a : {Aniso{0.0f, 0.0f}, Aniso{0.4f, 0.0f}, Aniso{0.8f, 0.0f}, Aniso{-0.8f, 0.0f}, Aniso{0.8f, 45.0f},
                  Aniso{0.8f, 90.0f}}) {
    scene::Material m = preset("brushed-aluminium");
    m.anisotropy = a.strength;
    m.anisotropyRotation = a.rotation;
    add(m, fixed(a.strength, 1) + " @" + fixed(a.rotation, 0));
  }
  for (const char* name : {"ideal", "medium-rough", "rough", "plastic", "rubber", "hair"}) add(preset(name), name);
  for (const char* name : {"metal-gold", "metal-silver", "metal-copper", "metal-aluminium", "metal-iron",
                           "metal-chromium", "metal-titanium", "metal-nickel", "metal-platinum"})
    add(preset(name), std::string(name).substr(6));
  // Multiple-scattering compensation: a rough white metal loses energy without it.
  for (bool on : {false, true}) {
    scene::Material m;
    m.model = shading::MODEL_COOK_TORRANCE;
    m.baseColor = glm::vec3(0.95f);
    m.metallic = 1.0f;
    m.roughness = 1.0f;
    m.energyCompensation = on;
    add(m, on ? "ms on" : "ms off");
  }
  {
    scene::Material m = preset("metal-gold");
    m.model = shading::MODEL_WARD;
    m.diffuse = glm::vec3(0.05f);
    m.specular = m.baseColor * 0.5f;
    m.alphaX = 0.08f;
    m.alphaY = 0.3f;
    add(m, "ward gold");
  }
  return renderFigure(renderer, options, layout, panels);
}

Image shadowFigure(render::Renderer& renderer, const render::RenderOptions& options, int samples) {
  const std::optional<scene::Scene> shipped = scene::shippedScene("shadows");
  SHADELAB_ASSERT(shipped.has_value(), "app::shadowFigure(): scenes/shadows.json is not embedded");
  FigureLayout layout;
  layout.title = "shadow filters: spot light over objects on a floor (scenes/shadows.json)";
  layout.columns = 4;
  layout.panelWidth = 400;
  layout.panelSize = 300;
  std::vector<Panel> panels;
  struct Filter {
    scene::ShadowFilter filter;
    const char* label;
  };
  for (Filter f :
       {Filter{scene::ShadowFilter::Hard, "hard"}, Filter{scene::ShadowFilter::Pcf, "PCF 5x5"},
        Filter{scene::ShadowFilter::Pcss, "PCSS"}, Filter{scene::ShadowFilter::Exact, "exact (ray traced)"}}) {
    scene::Scene s = *shipped;
    // The ambient light and the spot only: one shadow, so the filters read clearly.
    std::vector<scene::Light> lights;
    for (const scene::Light& l : s.lights)
      if (l.type == shading::LIGHT_AMBIENT || l.type == shading::LIGHT_SPOT) lights.push_back(l);
    for (scene::Light& l : lights)
      if (l.type == shading::LIGHT_SPOT) {
        l.intensity = 30.0f;
        scene::ShadowSettings settings;
        settings.filter = f.filter;
        settings.mapSize = 2048;
        settings.pcfSize = 5;
        settings.lightSize = 0.25f;
        l.shadows = settings;
      }
    s.lights = lights;
    s.render.samples = samples;
    Panel p{s, f.label, std::nullopt};
    if (f.filter == scene::ShadowFilter::Exact) p.backend = render::BackendKind::Cpu;
    panels.push_back(p);
  }
  return renderFigure(renderer, options, layout, panels);
}

}  // namespace shadelab::app
