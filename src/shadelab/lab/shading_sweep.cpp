// The shading sweep: shading frequency x model x material x interpolation x vertex normals x
// backend x tessellation, each render against the exact ray-cast image (lab/exact.h).
#include <shadelab/lab/sweep_plan.h>

namespace shadelab::lab {

namespace fs = std::filesystem;

namespace {

class ShadingPlan final : public PreparedScenePlan {
 public:
  using PreparedScenePlan::PreparedScenePlan;

  // One group per subject, level and normal mode (the mesh changes with both); flat ignores
  // vertex normals, so it is rendered with the first normal mode only.
  std::vector<CellGroup> groups() const override {
    std::vector<CellGroup> groups;
    for (const Subject& subject : m_config.subjects) {
      const std::vector<scene::Scene> levels = levelScenes(subject, m_config);
      for (std::size_t ni = 0; ni < m_config.normals.size(); ++ni)
        for (const scene::Scene& level : levels) {
          CellGroup g{&subject, level, {}, 0};
          for (scene::Object& o : g.scene.objects) o.normals = m_config.normals[ni];
          for (const Cell& c : baseCells(m_config, subject, level, m_config.normals[ni]))
            if (ni == 0 || c.shading != scene::Shading::Flat) g.cells.push_back(c);
          groups.push_back(std::move(g));
        }
    }
    return groups;
  }
};

}  // namespace

std::unique_ptr<SweepPlan> makeShadingPlan(const SweepConfig& config, const fs::path& dir) {
  return std::make_unique<ShadingPlan>(config, dir);
}

}  // namespace shadelab::lab
