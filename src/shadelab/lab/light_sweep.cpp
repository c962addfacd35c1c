// The lights sweep: each cell's lights are spreadLights(scene, N) (light_sweep.h), the
// reference is the exact image under the same lights.
#include <shadelab/lab/light_sweep.h>
#include <shadelab/lab/sweep_plan.h>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>
#include <numbers>

namespace shadelab::lab {

namespace fs = std::filesystem;

std::vector<scene::Light> spreadLights(const scene::Scene& scene, int count) {
  std::vector<scene::Light> out;
  const scene::Light* key = nullptr;
  for (const scene::Light& l : scene.lights)
    if (l.type != shading::LIGHT_AMBIENT && !key) key = &l;
  const glm::vec3 centre = scene.camera.target;
  const glm::vec3 w = glm::normalize(scene.camera.position - centre);
  const float distance = key && key->type != shading::LIGHT_DIRECTIONAL ? glm::length(key->position - centre) : 6.0f;
  const glm::vec3 u = glm::normalize(glm::cross(std::abs(w.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0), w));
  const glm::vec3 v = glm::cross(w, u);
  const double cosCap = std::cos(glm::radians(60.0));
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    // Equal areas of the cap: cos(theta) uniform in [cosCap, 1].
    const double z = 1.0 - (1.0 - cosCap) * (double(i) + 0.5) / double(count);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = golden * double(i);
    scene::Light l;
    l.type = shading::LIGHT_POINT;
    l.color = key ? key->color : glm::vec3(1.0f);
    l.intensity = (key ? key->intensity : 1.0f) / float(count);
    l.attenuation = key ? key->attenuation : glm::vec3(1.0f, 0.0f, 0.0f);
    l.position =
        centre + distance * glm::vec3(float(r * std::cos(phi)) * u + float(r * std::sin(phi)) * v + float(z) * w);
    out.push_back(l);
  }
  return out;
}

namespace {

class LightPlan final : public PreparedScenePlan {
 public:
  using PreparedScenePlan::PreparedScenePlan;

  std::vector<CellGroup> groups() const override {
    std::vector<std::string> counts;
    for (int n : m_config.lightCounts) counts.push_back(std::to_string(n));
    std::vector<CellGroup> groups;
    for (const Subject& subject : m_config.subjects)
      for (const scene::Scene& level : levelScenes(subject, m_config)) {
        CellGroup g{&subject, level,
                    withAxis(baseCells(m_config, subject, level, m_config.normals.front()), "lights", counts), 0};
        for (scene::Object& o : g.scene.objects) o.normals = m_config.normals.front();
        groups.push_back(std::move(g));
      }
    return groups;
  }

 private:
  void configure(const Cell& cell) override {
    m_prepared.lights = spreadLights(m_group->scene, std::stoi(cell.variantValue("lights")));
    m_prepared.shadingLights.clear();
    for (const scene::Light& l : m_prepared.lights) m_prepared.shadingLights.push_back(scene::resolveLight(l));
  }

  std::string referenceStemOf(const Cell& cell) const override {
    return PreparedScenePlan::referenceStemOf(cell) + "_" + cell.variantValue("lights") + "-lights";
  }
};

}  // namespace

std::unique_ptr<SweepPlan> makeLightPlan(const SweepConfig& config, const fs::path& dir) {
  return std::make_unique<LightPlan>(config, dir);
}

}  // namespace shadelab::lab
