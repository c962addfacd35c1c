#include <shadelab/lab/shadow_sweep.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/lab/exact.h>
#include <shadelab/lab/sweep_plan.h>

#include <glm/geometric.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace shadelab::lab {

namespace fs = std::filesystem;

namespace {

scene::Scene shadowScene(scene::Object caster) {
  scene::Scene s;
  s.camera.position = {0.0f, 3.2f, 5.5f};
  s.camera.target = {0.0f, 0.4f, 0.0f};
  s.camera.fovY = 40.0f;
  scene::Light ambient;
  ambient.type = shading::LIGHT_AMBIENT;
  ambient.intensity = 0.08f;
  s.lights.push_back(ambient);
  scene::Light spot;
  spot.type = shading::LIGHT_SPOT;
  spot.position = {2.0f, 4.5f, 1.5f};
  spot.direction = -spot.position;  // at the origin
  spot.innerCone = 30.0f;
  spot.outerCone = 40.0f;
  spot.intensity = 1.2f;
  scene::ShadowSettings shadows;
  shadows.filter = scene::ShadowFilter::Pcss;
  shadows.mapSize = 1024;
  shadows.lightSize = 0.3f;
  spot.shadows = shadows;
  s.lights.push_back(spot);
  scene::Material floor;
  floor.model = shading::MODEL_BLINN_PHONG;
  floor.diffuse = floor.ambient = floor.baseColor = glm::vec3(0.7f);
  floor.specular = glm::vec3(0.05f);
  floor.shininess = 8.0f;
  s.materials["floor"] = floor;
  scene::Material red = floor;
  red.diffuse = red.ambient = red.baseColor = {0.8f, 0.3f, 0.2f};
  red.specular = glm::vec3(0.3f);
  red.shininess = 32.0f;
  s.materials["caster"] = red;
  scene::Object ground;
  ground.name = "floor";
  scene::PrimitiveSpec plane;
  plane.primitive = "plane";
  plane.size = 8.0f;
  ground.mesh = plane;
  ground.material = "floor";
  s.objects.push_back(ground);
  caster.material = "caster";
  s.objects.push_back(caster);
  s.render.width = 512;
  s.render.height = 384;
  return s;
}

// Shirley & Chiu 1997: the unit square onto the unit disc, keeping strata compact.
glm::dvec2 concentricDisc(double u, double v) {
  const double a = 2.0 * u - 1.0, b = 2.0 * v - 1.0;
  if (a == 0.0 && b == 0.0) return {0.0, 0.0};
  constexpr double quarter = std::numbers::pi / 4.0;
  const double r = std::abs(a) > std::abs(b) ? a : b;
  const double phi = std::abs(a) > std::abs(b) ? quarter * (b / a) : 2.0 * quarter - quarter * (a / b);
  return {r * std::cos(phi), r * std::sin(phi)};
}

std::size_t shadowedLight(const scene::PreparedScene& scene) {
  std::size_t found = scene.lights.size(), count = 0;
  for (std::size_t i = 0; i < scene.lights.size(); ++i)
    if (scene.lights[i].shadows && scene.lights[i].type != shading::LIGHT_AMBIENT) {
      found = i;
      ++count;
    }
  if (count != 1)
    throw Error("compare --sweep shadows: the scene needs exactly one light with \"shadows\" (it has " +
                    std::to_string(count) + "); the sweep sets that light's filter, map size and bias",
                ErrorKind::Usage);
  return found;
}

}  // namespace

std::vector<Subject> shadowSubjects() {
  scene::Object cube;
  cube.name = "cube";
  scene::PrimitiveSpec c;
  c.primitive = "cube";
  c.size = 1.0f;
  cube.mesh = c;
  cube.transform.translate = {0.0f, 0.5f, 0.0f};
  cube.transform.rotate = {0.0f, 30.0f, 0.0f};
  scene::Object sphere;
  sphere.name = "sphere";
  scene::PrimitiveSpec p;
  p.primitive = "uv-sphere";
  p.radius = 0.6f;
  sphere.mesh = p;
  sphere.transform.translate = {0.0f, 0.6f, 0.0f};
  return {{"cube", shadowScene(cube), {}, nullptr}, {"sphere", shadowScene(sphere), {}, nullptr}};
}

std::vector<std::string> shadowMeasureNames() {
  return {"iou", "penumbra_px", "penumbra_reference_px", "acne", "peter_panning", "contact_pixels"};
}

ExactShadow exactShadow(const scene::PreparedScene& scene, int samplesPerSide, int threads) {
  SHADELAB_ASSERT(samplesPerSide >= 1, "lab::exactShadow(): samplesPerSide must be >= 1");
  const std::size_t k = shadowedLight(scene);
  const shading::PunctualLight& light = scene.shadingLights[k];
  const double radius = double(scene.lights[k].shadows->lightSize);
  const bool directional = light.type == shading::LIGHT_DIRECTIONAL;
  scene::PreparedScene blockers = scene;
  blockers.render.cull = scene::CullMode::None;  // every surface blocks light, whichever way it faces
  std::vector<double> itemRadius;
  for (const scene::DrawItem& d : scene.items) {
    geometry::Bounds b;
    for (const glm::vec3& p : d.mesh->positions) b.extend(glm::vec3(d.worldFromObject * glm::vec4(p, 1.0f)));
    itemRadius.push_back(0.5 * double(glm::length(b.extent())));
  }
  ExactShadow out;
  out.width = scene.render.width;
  out.height = scene.render.height;
  const std::size_t n = std::size_t(out.width) * std::size_t(out.height);
  out.visibility.assign(n, std::numeric_limits<float>::quiet_NaN());
  out.occluderDistance.assign(n, std::numeric_limits<float>::infinity());
  out.contactRadius.assign(n, 0.0f);
  out.facing.assign(n, 0.0f);
  out.coverage.width = out.width;
  out.coverage.height = out.height;
  out.coverage.label.assign(n, -1);
  out.coverage.mixed.assign(n, 0);
  const auto row = [&](int r) {
    for (int x = 0; x < out.width; ++x) {
      const std::size_t i = std::size_t(r) * std::size_t(out.width) + std::size_t(x);
      const std::optional<SurfaceHit> hit = primaryHit(scene, double(x) + 0.5, double(out.height - r) - 0.5);
      if (!hit) continue;
      out.coverage.label[i] = hit->item;
      const glm::dvec3 p(hit->position), nrm(hit->normal);
      const glm::dvec3 toCentre = directional ? -glm::dvec3(light.direction) : glm::dvec3(light.position) - p;
      const glm::dvec3 w = glm::normalize(toCentre);
      out.facing[i] = float(glm::dot(nrm, w));
      const glm::dvec3 start = p + nrm * 1e-5 * std::max(1.0, glm::length(p));
      const double tMax = directional ? 1e30 : 1.0;
      if (const auto b = intersectScene(blockers, start, toCentre, 0.0, tMax)) {
        out.occluderDistance[i] = float(b->t * glm::length(toCentre));
        out.contactRadius[i] = float(0.25 * itemRadius[std::size_t(b->item)]);
      }
      const glm::dvec3 u =
          glm::normalize(glm::cross(std::abs(w.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0), w));
      const glm::dvec3 v = glm::cross(w, u);
      int open = 0;
      for (int a = 0; a < samplesPerSide; ++a)
        for (int c = 0; c < samplesPerSide; ++c) {
          const glm::dvec2 d = radius * concentricDisc((double(a) + 0.5) / double(samplesPerSide),
                                                       (double(c) + 0.5) / double(samplesPerSide));
          // Point lights: a point of the disc facing p; directional: a direction of the cone.
          const glm::dvec3 ray = directional ? w + u * d.x + v * d.y : toCentre + u * d.x + v * d.y;
          if (!intersectScene(blockers, start, ray, 0.0, tMax)) ++open;
        }
      out.visibility[i] = float(double(open) / double(samplesPerSide * samplesPerSide));
    }
  };
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, out.height, 1), [&](const tbb::blocked_range<int>& range) {
      for (int r = range.begin(); r != range.end(); ++r) row(r);
    });
  });
  return out;
}

ShadowMeasures measureShadow(const ExactShadow& exact, const std::vector<float>& test, const Mask& compared) {
  const std::size_t n = exact.visibility.size();
  SHADELAB_ASSERT(test.size() == n && compared.size() == n, "lab::measureShadow(): maps of another size");
  const int w = exact.width, h = exact.height;
  const auto width = [&](const std::vector<float>& v) {
    std::size_t area = 0, boundary = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
        if (!compared[i]) continue;
        if (v[i] > 0.1f && v[i] < 0.9f) ++area;
        if (!(v[i] < 0.5f)) continue;
        bool edge = false;
        const int dx[] = {1, -1, 0, 0}, dy[] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
          const int xx = x + dx[k], yy = y + dy[k];
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          const std::size_t j = std::size_t(yy) * std::size_t(w) + std::size_t(xx);
          if (compared[j] && v[j] >= 0.5f) edge = true;
        }
        boundary += edge ? 1 : 0;
      }
    return boundary > 0 ? double(area) / double(boundary) : 0.0;
  };
  ShadowMeasures m;
  std::size_t both = 0, either = 0, lit = 0, acne = 0, contact = 0, leaks = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!compared[i]) continue;
    const float r = exact.visibility[i], t = test[i];
    const bool rs = r < 0.5f, ts = t < 0.5f;
    both += rs && ts ? 1 : 0;
    either += rs || ts ? 1 : 0;
    if (r >= 0.95f) {
      ++lit;
      acne += t < r - 0.25f ? 1 : 0;
    }
    if (r <= 0.05f && exact.occluderDistance[i] < exact.contactRadius[i]) {
      ++contact;
      leaks += t > r + 0.25f ? 1 : 0;
    }
  }
  m.iou = either > 0 ? double(both) / double(either) : 1.0;
  m.penumbra = width(test);
  m.penumbraReference = width(exact.visibility);
  m.acne = lit > 0 ? double(acne) / double(lit) : 0.0;
  m.peterPanning = contact > 0 ? double(leaks) / double(contact) : 0.0;
  m.contactPixels = double(contact);
  return m;
}

namespace {

// Per backend, model, material and shading: the renders without the light's shadows (U) and
// without the light (U0), from which a render's visibility is read and the reference composed.
struct Unshadowed {
  Image lit, unlit;
};

class ShadowPlan final : public PreparedScenePlan {
 public:
  using PreparedScenePlan::PreparedScenePlan;

  std::vector<CellGroup> groups() const override {
    std::vector<std::string> maps;
    for (int m : m_config.shadowMapSizes) maps.push_back(std::to_string(m));
    std::vector<CellGroup> groups;
    for (const Subject& subject : m_config.subjects)
      for (const scene::Scene& level : levelScenes(subject, m_config)) {
        const scene::NormalMode normals =
            level.objects.empty() ? scene::NormalMode::Analytic : level.objects[0].normals;
        std::vector<Cell> cells =
            withAxis(baseCells(m_config, subject, level, normals), "filter", m_config.shadowFilters);
        cells = withAxis(withAxis(cells, "map", maps), "bias", m_config.shadowBiases);
        groups.push_back({&subject, level, std::move(cells), 0});
      }
    return groups;
  }

  void beginGroup(const CellGroup& group) override {
    PreparedScenePlan::beginGroup(group);
    m_light = shadowedLight(m_prepared);
    m_shadowSettings = *m_prepared.lights[m_light].shadows;
    m_exact = exactShadow(m_prepared, m_config.shadowLightSamples, m_config.threads);
    Coverage coverage = m_exact.coverage;
    markCreases(m_prepared, coverage);
    m_regions = makeRegions(coverage);
    m_unshadowed.clear();
  }

  CellResult runCell(const Cell& cell) override {
    applyCell(cell);
    const render::RenderOptions options = renderOptions(m_config, cell.backend);
    const std::string stem =
        stemOf("ref/" + cell.subject + "/" + std::string(scene::toString(cell.shading)) + "/" + modelText(cell.model) +
               "/" + materialText(cell.material) + "/" + std::string(render::toString(cell.backend)));
    auto u = m_unshadowed.find(stem);
    if (u == m_unshadowed.end()) u = m_unshadowed.emplace(stem, unshadowed(options, stem)).first;

    scene::ShadowSettings s = m_shadowSettings;
    applyShadowVariant(s, cell.variantValue("filter"), std::stoi(cell.variantValue("map")), cell.variantValue("bias"));
    m_prepared.lights[m_light].shadows = s;
    const TimedRender timed = timedRender(*m_renderer, m_prepared, options, m_config.timingRepeats);

    // The render's visibility and where it is read.
    const Image& S = timed.first.image;
    const std::size_t n = S.pixelCount();
    std::vector<float> v(n, 1.0f);
    Mask compared(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
      const float u0 = luminance(glm::vec3(u->second.unlit.pixels()[i]));
      const float du = luminance(glm::vec3(u->second.lit.pixels()[i])) - u0;
      v[i] = du > 0.0f ? std::clamp((luminance(glm::vec3(S.pixels()[i])) - u0) / du, 0.0f, 1.0f) : 1.0f;
      compared[i] = std::isfinite(m_exact.visibility[i]) && m_exact.facing[i] > 0.1f && du > 1e-3f ? 1 : 0;
    }
    CellResult r = measuredCell(cell, timed, Reference{composed(u->second), m_regions}, m_prepared, m_dir);
    const ShadowMeasures m = measureShadow(m_exact, v, compared);
    r.measures = {{"iou", m.iou},   {"penumbra_px", m.penumbra},       {"penumbra_reference_px", m.penumbraReference},
                  {"acne", m.acne}, {"peter_panning", m.peterPanning}, {"contact_pixels", m.contactPixels}};
    return r;
  }

 private:
  Unshadowed unshadowed(const render::RenderOptions& options, const std::string& stem) {
    Unshadowed u;
    m_prepared.lights[m_light].shadows.reset();
    u.lit = m_renderer->render(m_prepared, options).image;
    const glm::vec3 radiance = m_prepared.shadingLights[m_light].radiance;
    m_prepared.shadingLights[m_light].radiance = glm::vec3(0.0f);
    u.unlit = m_renderer->render(m_prepared, options).image;
    m_prepared.shadingLights[m_light].radiance = radiance;
    m_prepared.lights[m_light].shadows = m_shadowSettings;
    writePng(m_dir / "images" / (stem + ".png"), displayEncoded(composed(u), m_prepared.render));
    return u;
  }

  // U0 + v_exact (U - U0): the backend's own lighting with the exact shadow.
  Image composed(const Unshadowed& u) const {
    Image out = u.lit;
    for (std::size_t i = 0; i < out.pixelCount(); ++i) {
      const float v = m_exact.visibility[i];
      if (!std::isfinite(v)) continue;
      const glm::vec4 a = u.unlit.pixels()[i], b = u.lit.pixels()[i];
      out.pixels()[i] = glm::vec4(glm::vec3(a) + v * (glm::vec3(b) - glm::vec3(a)), b.w);
    }
    return out;
  }

  std::size_t m_light = 0;
  scene::ShadowSettings m_shadowSettings;
  ExactShadow m_exact;
  Regions m_regions;
  std::map<std::string, Unshadowed> m_unshadowed;
};

}  // namespace

std::unique_ptr<SweepPlan> makeShadowPlan(const SweepConfig& config, const fs::path& dir) {
  return std::make_unique<ShadowPlan>(config, dir);
}

}  // namespace shadelab::lab
