// Inside the lab: what each kind of sweep provides to the runner (sweep.cpp), and the steps
// they share. A plan lists its cells in groups that share one prepared scene; the runner
// starts each group that has unfinished cells and asks the plan for each of them, saving
// every result as it comes.
#pragma once

#include <shadelab/lab/sweep.h>
#include <shadelab/render/backend.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/prepared_scene.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace shadelab::lab {

// A reference image and the regions of its coverage.
struct Reference {
  Image linear;
  Regions regions;
};

// Cells that share one prepared scene: a subject at one level (one normals setting, ...).
struct CellGroup {
  const Subject* subject = nullptr;
  scene::Scene scene;
  std::vector<Cell> cells;
  int level = 0;  // the kind's own index (normals: the subdivision level of a mesh subject)
};

class SweepPlan {
 public:
  virtual ~SweepPlan() = default;
  virtual std::vector<CellGroup> groups() const = 0;
  // Before the first cell of a group that has unfinished cells.
  virtual void beginGroup(const CellGroup& group) = 0;
  // Renders, measures and writes the images of one cell of the current group.
  virtual CellResult runCell(const Cell& cell) = 0;
};

// The plan of config.kind, writing its images into dir/images.
std::unique_ptr<SweepPlan> makePlan(const SweepConfig& config, const std::filesystem::path& dir);
std::unique_ptr<SweepPlan> makeShadingPlan(const SweepConfig& config, const std::filesystem::path& dir);
std::unique_ptr<SweepPlan> makeShadowPlan(const SweepConfig& config, const std::filesystem::path& dir);
std::unique_ptr<SweepPlan> makeLightPlan(const SweepConfig& config, const std::filesystem::path& dir);
std::unique_ptr<SweepPlan> makeNormalPlan(const SweepConfig& config, const std::filesystem::path& dir);
std::unique_ptr<SweepPlan> makeEnvironmentPlan(const SweepConfig& config, const std::filesystem::path& dir);

// The cells of one level of a subject over backend x shading x interpolation x model x
// material, in that order, with `normals`; flat cells leave interpolation and normals empty
// and come once. Kinds add their own axes to each.
std::vector<Cell> baseCells(const SweepConfig& config, const Subject& subject, const scene::Scene& level,
                            scene::NormalMode normals);
// Each cell of `cells` once per value of the kind's axis `axis`, that axis innermost.
std::vector<Cell> withAxis(const std::vector<Cell>& cells, const std::string& axis,
                           const std::vector<std::string>& values);

// The body most kinds share: one prepared scene per group (prepare()), per cell its material,
// the kind's own settings (configure()), the reference of its stem computed once
// (makeReference(): by default the exact image), the shading and a timed render.
class PreparedScenePlan : public SweepPlan {
 public:
  PreparedScenePlan(const SweepConfig& config, const std::filesystem::path& dir) : m_config(config), m_dir(dir) {}
  void beginGroup(const CellGroup& group) override;
  CellResult runCell(const Cell& cell) override;

 protected:
  virtual scene::PreparedScene prepare(const CellGroup& group);  // prepareScene, checkExactSupported
  virtual void configure(const Cell&) {}
  virtual std::string referenceStemOf(const Cell& cell) const;  // referenceStem(subject, model, material)
  virtual Reference makeReference(const Cell& cell, const std::string& stem);
  // The cell's material, shading and interpolation on m_prepared.
  void applyCell(const Cell& cell);

  const SweepConfig& m_config;
  std::filesystem::path m_dir;
  const CellGroup* m_group = nullptr;
  scene::PreparedScene m_prepared;
  std::vector<scene::Material> m_original;
  std::unique_ptr<render::Renderer> m_renderer;  // per group: its GL caches hold the group's meshes only
  std::map<std::string, Reference> m_references;
};

// ---- shared steps ----------------------------------------------------------------------

std::string modelText(std::optional<int> model);        // "own" for nullopt
std::string materialText(const std::string& material);  // "own" for empty
std::string stemOf(std::string key);                    // a key as a file name
std::vector<std::optional<int>> modelAxis(const SweepConfig& config);
std::vector<std::string> materialAxis(const SweepConfig& config);

// A subject's scene at the sweep's image size and samples: the longer side `size`, aspect kept.
scene::Scene sized(const Subject& subject, const SweepConfig& config);
// The scenes of a subject's levels (distinct triangle counts only); refuses mesh files.
std::vector<scene::Scene> levelScenes(const Subject& subject, const SweepConfig& config);

// Sets the model and material on every item, from the originals; throws Error(Usage) for a
// material that is neither the scene's nor a preset.
void applyMaterial(scene::PreparedScene& prepared, const std::vector<scene::Material>& original,
                   const scene::Scene& scene, const std::optional<int>& model, const std::string& material);
std::size_t meshBytes(const scene::PreparedScene& scene);

// The first frame and the medians of `repeats` more (of the first alone when 0).
struct TimedRender {
  render::RenderResult first;
  double frameMilliseconds = 0.0;
  double wallMilliseconds = 0.0;
  double cpuMilliseconds = 0.0;
};
TimedRender timedRender(render::Renderer& renderer, const scene::PreparedScene& scene,
                        const render::RenderOptions& options, int repeats);
render::RenderOptions renderOptions(const SweepConfig& config, render::BackendKind backend);

// The result of a cell rendered as `timed`: its statistics, its metrics against `reference`
// (compareImages with `settings`' output transform), and its render and heat map written as
// dir/images/<stem>.png and -error.png.
CellResult measuredCell(const Cell& cell, const TimedRender& timed, const Reference& reference,
                        const scene::PreparedScene& prepared, const std::filesystem::path& dir);

// Marks as edges (Coverage::mixed) the pixels beside a crease of the true surface: where its
// normal at this pixel's centre and at a 4-neighbour's, on the same item, differ by more than
// kCreaseDegrees. So the band around edges holds the cube's edges between its faces too,
// where a pixel centre on the edge may go to either face, and the interior is the faces'.
inline constexpr float kCreaseDegrees = 30.0f;
void markCreases(const scene::PreparedScene& scene, Coverage& coverage);

// The exact reference of a prepared scene (lab/exact.h) with its creases marked, written as
// dir/images/<stem>.png.
Reference exactReference(const scene::PreparedScene& prepared, const SweepConfig& config,
                         const std::filesystem::path& dir, const std::string& stem);

}  // namespace shadelab::lab
