#include <shadelab/lab/environment_sweep.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/core/text.h>
#include <shadelab/environment/environment.h>
#include <shadelab/environment/presets.h>
#include <shadelab/lab/exact.h>
#include <shadelab/lab/sweep_plan.h>
#include <shadelab/scene/presets.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace shadelab::lab {

namespace fs = std::filesystem;

namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

scene::Object sphere(const std::string& name, glm::vec3 at, float radius) {
  scene::Object o;
  o.name = name;
  scene::PrimitiveSpec p;
  p.radius = radius;
  o.mesh = p;
  o.material = name;
  o.transform.translate = at;
  return o;
}

scene::Scene orthographic(float height, int size) {
  scene::Scene s;
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {0.0f, 0.0f, 10.0f};
  s.camera.height = height;
  s.camera.near = 1.0f;
  s.camera.far = 20.0f;
  s.lights = {environmentLight("studio", false)};
  s.render.width = s.render.height = size;
  return s;
}

scene::Scene sphereSubjectScene() {
  scene::Scene s = orthographic(2.2f, 128);
  s.materials["sphere"] = environmentMaterial(shading::MODEL_COOK_TORRANCE, 0.5f, 0.0f);
  s.objects = {sphere("sphere", glm::vec3(0.0f), 1.0f)};
  return s;
}

// Columns roughness 0.05, 0.3, 0.6, 1; rows grey (0.5, dielectric), gold (metal-gold),
// blue (0.05, 0.15, 0.6, dielectric).
scene::Scene chartScene() {
  scene::Scene s = orthographic(4.2f, 512);
  const float roughness[] = {0.05f, 0.3f, 0.6f, 1.0f};
  const struct {
    const char* name;
    glm::vec3 base;
    float metallic;
  } rows[] = {{"grey", glm::vec3(0.5f), 0.0f},
              {"gold", scene::materialPreset("metal-gold")->baseColor, 1.0f},
              {"blue", glm::vec3(0.05f, 0.15f, 0.6f), 0.0f}};
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i) {
      const std::string name = std::string(rows[j].name) + "-" + fixed(roughness[i], 2);
      scene::Material m;
      m.model = shading::MODEL_COOK_TORRANCE;
      m.baseColor = rows[j].base;
      m.metallic = rows[j].metallic;
      m.roughness = roughness[i];
      m.energyCompensation = false;
      s.materials[name] = m;
      s.objects.push_back(sphere(name, glm::vec3(-1.5f + float(i), 1.0f - float(j), 0.0f), 0.45f));
    }
  return s;
}

// "0.05", "0.3", "1": an axis value as text.
std::string axisText(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", double(v));
  return buf;
}

bool usesRoughness(int model) { return model != shading::MODEL_LAMBERT; }

}  // namespace

std::vector<Subject> environmentSubjects() {
  return {{"sphere", sphereSubjectScene(), {}, nullptr}, {kChartSubject, chartScene(), {}, nullptr}};
}

std::vector<std::string> environmentMeasureNames() {
  return {"mean",        "p99",         "max",           "centre_mean", "grazing_mean",
          "signed_mean", "exact_noise", "exact_samples", "sun_share"};
}

bool isEnvironmentFile(const std::string& environment) {
  const std::vector<std::string> presets = environment::environmentPresetNames();
  return std::find(presets.begin(), presets.end(), environment) == presets.end();
}

std::string environmentLabel(const std::string& environment) {
  return isEnvironmentFile(environment) ? fs::path(environment).stem().string() : environment;
}

scene::Light environmentLight(const std::string& environment, bool shIrradiance) {
  scene::Light l;
  l.type = shading::LIGHT_ENVIRONMENT;
  if (isEnvironmentFile(environment)) l.file = environment;
  else l.preset = environment;
  l.background = false;
  l.shIrradiance = shIrradiance;
  return l;
}

scene::Material environmentMaterial(int model, float roughness, float metallic) {
  scene::Material m;
  m.model = model;
  const float alpha = std::max(roughness * roughness, 0.01f);
  const float exponent = std::min(2.0f / (alpha * alpha) - 2.0f, 10000.0f);
  m.ambient = glm::vec3(0.0f);
  m.diffuse = glm::vec3(0.45f);
  m.specular = glm::vec3(0.3f);
  m.shininess = model == shading::MODEL_PHONG ? exponent / 4.0f : exponent;
  switch (model) {
    case shading::MODEL_COOK_TORRANCE:
      m.baseColor = glm::mix(glm::vec3(0.5f), scene::materialPreset("metal-gold")->baseColor, metallic);
      m.metallic = metallic;
      m.roughness = roughness;
      m.energyCompensation = false;
      break;
    case shading::MODEL_WARD: m.alphaX = m.alphaY = alpha; break;
    case shading::MODEL_ASHIKHMIN_SHIRLEY:
      m.alphaX = m.alphaY = exponent;
      m.specular = glm::vec3(0.04f);
      m.diffuse = glm::vec3(0.5f);
      break;
    case shading::MODEL_OREN_NAYAR:
      m.roughness = roughness;
      m.diffuse = glm::vec3(0.5f);
      break;
    case shading::MODEL_LAMBERT: m.diffuse = glm::vec3(0.5f); break;
    default: break;
  }
  return m;
}

void loadSweepEnvironments(const SweepConfig& config) {
  if (config.kind != SweepKind::Environment) return;
  for (const std::string& e : config.environments)
    if (isEnvironmentFile(e)) {
      environment::EnvironmentSource source;
      source.file = e;
      source.preset.clear();
      try {
        environment::loadEnvironment(source);
      } catch (const Error& err) {
        throw Error("compare: --environments: " + std::string(err.what()), ErrorKind::BadInput);
      }
    }
}

ErrorStats errorStats(const Image& reference, const Image& test, const Mask& mask) {
  SHADELAB_ASSERT(reference.pixelCount() == test.pixelCount() && mask.size() == test.pixelCount(),
                  "lab::errorStats(): images of another size");
  std::vector<double> e;
  double sum = 0.0, signedSum = 0.0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    const glm::vec3 d = glm::vec3(test.pixels()[i]) - glm::vec3(reference.pixels()[i]);
    const double m = double(std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)})) * 255.0;
    e.push_back(m);
    sum += m;
    signedSum += double(d.x + d.y + d.z) / 3.0 * 255.0;
  }
  ErrorStats out;
  out.pixels = e.size();
  if (e.empty()) return out;
  out.mean = sum / double(e.size());
  out.signedMean = signedSum / double(e.size());
  const std::size_t k = std::size_t(0.99 * double(e.size() - 1));
  std::nth_element(e.begin(), e.begin() + std::ptrdiff_t(k), e.end());
  out.p99 = e[k];
  out.max = *std::max_element(e.begin(), e.end());
  return out;
}

double brightestShare(const environment::EquirectMap& map, double fraction) {
  struct Texel {
    double radiance, solidAngle;
  };
  std::vector<Texel> texels;
  texels.reserve(std::size_t(map.width) * std::size_t(map.height));
  double area = 0.0, power = 0.0;
  for (int y = 0; y < map.height; ++y) {
    // Row y spans latitudes pi (0.5 - (y + 1) / h) .. pi (0.5 - y / h).
    const double top = std::numbers::pi * (0.5 - double(y) / double(map.height));
    const double bottom = std::numbers::pi * (0.5 - double(y + 1) / double(map.height));
    const double solidAngle = (std::sin(top) - std::sin(bottom)) * 2.0 * std::numbers::pi / double(map.width);
    for (int x = 0; x < map.width; ++x) {
      const double l = double(luminance(map.at(x, y)));
      texels.push_back({l, solidAngle});
      area += solidAngle;
      power += l * solidAngle;
    }
  }
  if (!(power > 0.0)) return 0.0;
  std::sort(texels.begin(), texels.end(), [](const Texel& a, const Texel& b) { return a.radiance > b.radiance; });
  double taken = 0.0, share = 0.0;
  for (const Texel& t : texels) {
    if (taken >= fraction * area) break;
    const double part = std::min(1.0, (fraction * area - taken) / t.solidAngle);
    taken += part * t.solidAngle;
    share += part * t.radiance * t.solidAngle;
  }
  return share / power;
}

namespace {

// A cell's exact reference and what the split by n.v and per item needs.
struct EnvironmentReference {
  Reference reference;
  Coverage coverage;
  std::vector<float> facing;  // n.v of the exact surface per pixel (0 where nothing is seen)
  MonteCarloStats monteCarlo;
};

Image opaque(Image img) {
  for (glm::vec4& p : img.pixels()) p.w = 1.0f;
  return img;
}

Image enlarged(const Image& img, int zoom) {
  if (zoom == 1) return img;
  Image out(img.width() * zoom, img.height() * zoom);
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x)
      out.pixels()[std::size_t(y) * std::size_t(out.width()) + std::size_t(x)] =
          img.pixels()[std::size_t(y / zoom) * std::size_t(img.width()) + std::size_t(x / zoom)];
  return out;
}

class EnvironmentPlan final : public SweepPlan {
 public:
  EnvironmentPlan(const SweepConfig& config, const fs::path& dir) : m_config(config), m_dir(dir) {}

  // One group per subject, environment and irradiance source (the light they prepare); in
  // each, backend x shading x interpolation x model x roughness x metallic. Subjects keep
  // their own materials (the chart) when the sweep has no models; roughness applies to all
  // models but lambert, metallic to cook-torrance only ("-" where not).
  std::vector<CellGroup> groups() const override {
    std::vector<std::string> roughness, metallic;
    for (float r : m_config.environmentRoughness) roughness.push_back(axisText(r));
    for (float m : m_config.environmentMetallic) metallic.push_back(axisText(m));
    const std::vector<std::string> none{"-"};
    std::vector<CellGroup> groups;
    for (const Subject& subject : m_config.subjects) {
      const bool own = subject.name == kChartSubject;
      for (const scene::Scene& level : levelScenes(subject, m_config))
        for (const std::string& environment : m_config.environments)
          for (const std::string& irradiance : m_config.irradiance) {
            CellGroup g{&subject, level, {}, 0};
            g.scene.lights = {environmentLight(environment, irradiance == "sh")};
            for (scene::Object& o : g.scene.objects) o.normals = m_config.normals.front();
            for (render::BackendKind backend : m_config.backends)
              for (scene::Shading shading : m_config.shadings) {
                const bool flat = shading == scene::Shading::Flat;
                for (std::size_t ii = 0; ii < (flat ? 1 : m_config.interpolations.size()); ++ii)
                  for (std::optional<int> model :
                       own ? std::vector<std::optional<int>>{std::nullopt} : modelAxis(m_config))
                    for (const std::string& r : model&& usesRoughness(*model) ? roughness : none)
                      for (const std::string& m : model == shading::MODEL_COOK_TORRANCE ? metallic : none) {
                        Cell c;
                        c.subject = subject.name;
                        c.shading = shading;
                        c.model = model;
                        if (!flat) {
                          c.interpolation = m_config.interpolations[ii];
                          c.normals = m_config.normals.front();
                        }
                        c.backend = backend;
                        c.triangles = sceneTriangles(level);
                        c.tessellation = tessellationLabel(level);
                        c.variant = {{"roughness", r},
                                     {"metallic", m},
                                     {"environment", environmentLabel(environment)},
                                     {"irradiance", irradiance}};
                        g.cells.push_back(std::move(c));
                      }
              }
            groups.push_back(std::move(g));
          }
    }
    return groups;
  }

  void beginGroup(const CellGroup& group) override {
    m_group = &group;
    m_prepared = scene::prepareScene(group.scene);
    checkExactSupported(m_prepared);
    m_original.clear();
    for (const scene::DrawItem& d : m_prepared.items) m_original.push_back(d.material);
    m_renderer = std::make_unique<render::Renderer>();
    m_sunShare = m_prepared.environment ? brightestShare(m_prepared.environment->map(), 0.01) : 0.0;
  }

  CellResult runCell(const Cell& cell) override {
    const std::string r = cell.variantValue("roughness"), m = cell.variantValue("metallic");
    for (std::size_t i = 0; i < m_prepared.items.size(); ++i)
      m_prepared.items[i].material =
          cell.model ? environmentMaterial(*cell.model, r == "-" ? 0.5f : std::stof(r), m == "-" ? 0.0f : std::stof(m))
                     : m_original[i];
    m_prepared.render.shading = cell.shading;
    m_prepared.render.interpolation = cell.interpolation.value_or(scene::Interpolation::Perspective);
    // The exact image depends on neither the irradiance source nor the backend.
    const std::string stem = stemOf("ref/" + cell.subject + "/" + modelText(cell.model) + "/" + r + "/" + m + "/" +
                                    cell.variantValue("environment"));
    auto ref = m_references.find(stem);
    if (ref == m_references.end()) ref = m_references.emplace(stem, makeReference(stem)).first;
    const EnvironmentReference& e = ref->second;
    const TimedRender timed =
        timedRender(*m_renderer, m_prepared, renderOptions(m_config, cell.backend), m_config.timingRepeats);
    CellResult result = measuredCell(cell, timed, e.reference, m_prepared, m_dir);

    const Image exactDisplay = opaque(displayEncoded(e.reference.linear, m_prepared.render));
    const Image testDisplay = opaque(displayEncoded(timed.first.image, m_prepared.render));
    const Mask& interior = e.reference.regions.interior;
    // The rim lies mostly in the silhouette band the interior leaves out; it is read on the
    // pixels whose centre both images cover with one item, where coverage plays no part.
    Mask centre(interior.size(), 0), grazing(interior.size(), 0);
    for (std::size_t i = 0; i < interior.size(); ++i) {
      const bool covered = e.coverage.label[i] >= 0 && !e.coverage.mixed[i] && timed.first.image.pixels()[i].w >= 1.0f;
      centre[i] = interior[i] && e.facing[i] >= 0.7f;
      grazing[i] = covered && e.facing[i] < 0.3f;
    }
    const ErrorStats all = errorStats(exactDisplay, testDisplay, interior);
    result.measures = {{"mean", all.mean},
                       {"p99", all.p99},
                       {"max", all.max},
                       {"centre_mean", errorStats(exactDisplay, testDisplay, centre).mean},
                       {"grazing_mean", errorStats(exactDisplay, testDisplay, grazing).mean},
                       {"signed_mean", all.signedMean},
                       {"exact_noise", double(e.monteCarlo.meanError) * 255.0},
                       {"exact_samples", e.monteCarlo.meanSamples},
                       {"sun_share", m_sunShare}};
    writePng(m_dir / "images" / (cell.fileStem() + "-figure.png"), figure(cell, e, exactDisplay, testDisplay, all));
    return result;
  }

 private:
  EnvironmentReference makeReference(const std::string& stem) {
    ExactOptions options;
    options.threads = m_config.threads;
    options.samples = m_config.exactSamples;
    options.noiseTarget = m_config.exactNoise / 255.0f;
    ExactRender exact = renderExactWithCoverage(m_prepared, options);
    EnvironmentReference e;
    markCreases(m_prepared, exact.coverage);
    writePng(m_dir / "images" / (stem + ".png"), displayEncoded(exact.result.image, m_prepared.render));
    const int w = m_prepared.render.width, h = m_prepared.render.height;
    e.facing.assign(std::size_t(w) * std::size_t(h), 0.0f);
    for (int row = 0; row < h; ++row)
      for (int x = 0; x < w; ++x)
        if (const auto hit = primaryHit(m_prepared, double(x) + 0.5, double(h - row) - 0.5)) {
          const glm::vec3 v =
              m_prepared.orthographic ? m_prepared.towardCamera : glm::normalize(m_prepared.eye - hit->position);
          e.facing[std::size_t(row) * std::size_t(w) + std::size_t(x)] = glm::dot(hit->normal, v);
        }
    e.monteCarlo = exact.monteCarlo;
    e.coverage = exact.coverage;
    e.reference = Reference{std::move(exact.result.image), makeRegions(exact.coverage)};
    return e;
  }

  // A title, then exact | real time | |difference| (16/255 full scale) with their labels;
  // where there are several items, each one's mean error under it in the difference panel.
  Image figure(const Cell& cell, const EnvironmentReference& e, const Image& exactDisplay, const Image& testDisplay,
               const ErrorStats& all) const {
    constexpr float kFullScale = 16.0f / 255.0f;
    // Small renders are enlarged (nearest neighbour, an integer factor) to 256 px or more.
    const int zoom = std::max(1, (256 + exactDisplay.width() - 1) / exactDisplay.width());
    const int w = exactDisplay.width() * zoom, h = exactDisplay.height() * zoom;
    const int scale = w >= 384 ? 2 : 1, gap = 4 * scale, line = textHeight(scale) + 4 * scale;
    const std::string material =
        cell.model ? modelText(cell.model) +
                         (cell.variantValue("roughness") != "-" ? " r " + cell.variantValue("roughness") : "") +
                         (cell.variantValue("metallic") != "-" ? " m " + cell.variantValue("metallic") : "")
                   : "own materials";
    const std::string title = cell.subject + ", " + material + ": " + cell.variantValue("environment") + ", " +
                              cell.variantValue("irradiance") + " irradiance, " +
                              std::string(render::toString(cell.backend)) + ": mean " + fixed(all.mean, 2) +
                              "/255, p99 " + fixed(all.p99, 1) + "/255 (interior)";
    const int width = std::max(3 * w + 2 * gap, textWidth(title, scale)) + 2 * gap;
    Image out(width, h + 3 * line + 2 * gap, glm::vec4(1.0f));
    const glm::vec4 ink(0.08f, 0.08f, 0.08f, 1.0f);
    drawText(out, gap, gap, title, scale, ink);
    const int top = gap + 2 * line;
    const std::string labels[] = {"exact (" + fixed(e.monteCarlo.meanSamples, 0) + " spp, noise " +
                                      fixed(double(e.monteCarlo.meanError) * 255.0, 2) + "/255)",
                                  "real time (" + std::string(render::toString(cell.backend)) + ")",
                                  "|difference|, 16/255 = full"};
    const Image panels[] = {enlarged(exactDisplay, zoom), enlarged(testDisplay, zoom),
                            enlarged(errorHeatMap(exactDisplay, testDisplay, kFullScale), zoom)};
    for (int k = 0; k < 3; ++k) {
      const int x = gap + k * (w + gap);
      drawText(out, x, gap + line, labels[k], scale, ink);
      out.blit(panels[k], x, top);
    }
    if (m_prepared.items.size() > 1) {
      // Per item: its interior's mean, centred under its pixels.
      for (std::size_t item = 0; item < m_prepared.items.size(); ++item) {
        Mask mask(e.reference.regions.interior.size(), 0);
        const int sw = exactDisplay.width(), sh = exactDisplay.height();
        int x0 = sw, x1 = -1, y1 = -1;
        for (int y = 0; y < sh; ++y)
          for (int x = 0; x < sw; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(sw) + std::size_t(x);
            if (e.coverage.label[i] != int(item)) continue;
            mask[i] = e.reference.regions.interior[i];
            x0 = std::min(x0, x), x1 = std::max(x1, x), y1 = std::max(y1, y);
          }
        if (x1 < 0) continue;
        const ErrorStats s = errorStats(exactDisplay, testDisplay, mask);
        const std::string text = fixed(s.mean, 2) + " / " + fixed(s.p99, 0);
        drawText(out, gap + 2 * (w + gap) + zoom * (x0 + x1) / 2 - textWidth(text, 1) / 2, top + zoom * y1 + 3, text, 1,
                 glm::vec4(0.85f, 0.85f, 0.85f, 1.0f));  // on the heat map's black
      }
      drawText(out, gap + 2 * (w + gap), top + h + gap / 2, "per sphere: mean / p99, 1/255", 1, ink);
    }
    return out;
  }

  const SweepConfig& m_config;
  fs::path m_dir;
  const CellGroup* m_group = nullptr;
  scene::PreparedScene m_prepared;
  std::vector<scene::Material> m_original;
  std::unique_ptr<render::Renderer> m_renderer;
  std::map<std::string, EnvironmentReference> m_references;
  double m_sunShare = 0.0;
};

}  // namespace

std::unique_ptr<SweepPlan> makeEnvironmentPlan(const SweepConfig& config, const fs::path& dir) {
  return std::make_unique<EnvironmentPlan>(config, dir);
}

}  // namespace shadelab::lab
