#include <shadelab/lab/sweep_plan.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/lab/exact.h>
#include <shadelab/scene/presets.h>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

namespace shadelab::lab {

namespace fs = std::filesystem;

std::unique_ptr<SweepPlan> makePlan(const SweepConfig& config, const fs::path& dir) {
  switch (config.kind) {
    case SweepKind::Shading: return makeShadingPlan(config, dir);
    case SweepKind::Shadows: return makeShadowPlan(config, dir);
    case SweepKind::Lights: return makeLightPlan(config, dir);
    case SweepKind::Normals: return makeNormalPlan(config, dir);
    case SweepKind::Environment: return makeEnvironmentPlan(config, dir);
  }
  SHADELAB_ASSERT(false, "lab::makePlan(): unknown sweep kind");
  return nullptr;
}

std::string modelText(std::optional<int> m) { return m ? std::string(shading::modelName(*m)) : "own"; }
std::string materialText(const std::string& m) { return m.empty() ? "own" : m; }

std::string stemOf(std::string key) {
  for (char& ch : key)
    if (ch == '/') ch = '_';
    else if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '.' || ch == '_')) ch = '-';
  return key;
}

std::vector<std::optional<int>> modelAxis(const SweepConfig& c) {
  std::vector<std::optional<int>> m;
  for (int v : c.models) m.emplace_back(v);
  if (m.empty()) m.emplace_back(std::nullopt);
  return m;
}

std::vector<std::string> materialAxis(const SweepConfig& c) {
  return c.materials.empty() ? std::vector<std::string>{""} : c.materials;
}

scene::Scene sized(const Subject& subject, const SweepConfig& config) {
  scene::Scene s = subject.scene;
  const int w = s.render.width, h = s.render.height;
  if (w >= h) {
    s.render.width = config.size;
    s.render.height = std::max(1, int(std::lround(double(config.size) * double(h) / double(w))));
  } else {
    s.render.height = config.size;
    s.render.width = std::max(1, int(std::lround(double(config.size) * double(w) / double(h))));
  }
  s.render.samples = config.samples;
  return s;
}

std::vector<scene::Scene> levelScenes(const Subject& subject, const SweepConfig& config) {
  const scene::Scene base = sized(subject, config);
  for (const scene::Object& o : base.objects)
    if (!std::holds_alternative<scene::PrimitiveSpec>(o.mesh))
      throw Error(
          "compare: scene '" + subject.name + "': object '" + o.name +
          "' is a mesh file; the exact ground truth needs analytic primitives (--sweep normals measures meshes)");
  if (!isTessellable(base)) return {base};
  std::vector<scene::Scene> out;
  std::set<std::uint64_t> seen;
  for (std::uint64_t t : tessellationTargets(config.minTriangles, config.maxTriangles, config.tessellationLevels)) {
    scene::Scene s = tessellate(base, t);
    if (seen.insert(sceneTriangles(s)).second) out.push_back(std::move(s));
  }
  return out;
}

void applyMaterial(scene::PreparedScene& prepared, const std::vector<scene::Material>& original,
                   const scene::Scene& scene, const std::optional<int>& model, const std::string& material) {
  std::optional<scene::Material> chosen;
  if (!material.empty()) {
    chosen = scene::lookUpMaterial(scene, material);
    if (!chosen)
      throw Error("compare: --materials: '" + material +
                      "' is neither a material of the scene nor a preset "
                      "(`shadelab presets` lists them)",
                  ErrorKind::Usage);
  }
  for (std::size_t i = 0; i < prepared.items.size(); ++i) {
    prepared.items[i].material = chosen ? *chosen : original[i];
    if (model) prepared.items[i].material.model = *model;
  }
}

std::size_t meshBytes(const scene::PreparedScene& s) {
  std::set<const geometry::Mesh*> seen;
  std::size_t n = 0;
  for (const scene::DrawItem& d : s.items)
    if (d.mesh && seen.insert(d.mesh.get()).second) n += d.mesh->byteSize();
  return n;
}

std::vector<Cell> baseCells(const SweepConfig& config, const Subject& subject, const scene::Scene& level,
                            scene::NormalMode normals) {
  std::vector<Cell> cells;
  for (render::BackendKind backend : config.backends)
    for (scene::Shading shading : config.shadings) {
      const bool flat = shading == scene::Shading::Flat;
      for (std::size_t ii = 0; ii < (flat ? 1 : config.interpolations.size()); ++ii)
        for (std::optional<int> model : modelAxis(config))
          for (const std::string& material : materialAxis(config)) {
            Cell c;
            c.subject = subject.name;
            c.shading = shading;
            c.model = model;
            c.material = material;
            if (!flat) {
              c.interpolation = config.interpolations[ii];
              c.normals = normals;
            }
            c.backend = backend;
            c.triangles = sceneTriangles(level);
            c.tessellation = tessellationLabel(level);
            cells.push_back(c);
          }
    }
  return cells;
}

std::vector<Cell> withAxis(const std::vector<Cell>& cells, const std::string& axis,
                           const std::vector<std::string>& values) {
  std::vector<Cell> out;
  for (const Cell& c : cells)
    for (const std::string& v : values) {
      out.push_back(c);
      out.back().variant.emplace_back(axis, v);
    }
  return out;
}

void PreparedScenePlan::beginGroup(const CellGroup& group) {
  m_group = &group;
  m_prepared = prepare(group);
  m_original.clear();
  for (const scene::DrawItem& d : m_prepared.items) m_original.push_back(d.material);
  m_renderer = std::make_unique<render::Renderer>();
}

scene::PreparedScene PreparedScenePlan::prepare(const CellGroup& group) {
  scene::PreparedScene prepared = scene::prepareScene(group.scene);
  checkExactSupported(prepared);
  return prepared;
}

std::string PreparedScenePlan::referenceStemOf(const Cell& cell) const {
  return referenceStem(cell.subject, cell.model, cell.material);
}

Reference PreparedScenePlan::makeReference(const Cell&, const std::string& stem) {
  return exactReference(m_prepared, m_config, m_dir, stem);
}

void PreparedScenePlan::applyCell(const Cell& cell) {
  applyMaterial(m_prepared, m_original, m_group->scene, cell.model, cell.material);
  m_prepared.render.shading = cell.shading;
  m_prepared.render.interpolation = cell.interpolation.value_or(scene::Interpolation::Perspective);
}

CellResult PreparedScenePlan::runCell(const Cell& cell) {
  configure(cell);
  applyCell(cell);
  const std::string stem = referenceStemOf(cell);
  auto ref = m_references.find(stem);
  if (ref == m_references.end()) ref = m_references.emplace(stem, makeReference(cell, stem)).first;
  const TimedRender timed =
      timedRender(*m_renderer, m_prepared, renderOptions(m_config, cell.backend), m_config.timingRepeats);
  return measuredCell(cell, timed, ref->second, m_prepared, m_dir);
}

render::RenderOptions renderOptions(const SweepConfig& config, render::BackendKind backend) {
  render::RenderOptions options;
  options.backend = backend;
  options.threads = config.threads;
  options.eglPlatform = config.eglPlatform;
  return options;
}

TimedRender timedRender(render::Renderer& renderer, const scene::PreparedScene& scene,
                        const render::RenderOptions& options, int repeats) {
  TimedRender t;
  t.first = renderer.render(scene, options);
  std::vector<double> frame, wall, cpu;
  for (int i = 0; i < repeats; ++i) {
    const render::RenderStats s = renderer.render(scene, options).stats;
    frame.push_back(s.frameMilliseconds);
    wall.push_back(s.wallMilliseconds);
    cpu.push_back(s.cpuMilliseconds);
  }
  if (frame.empty()) {
    frame.push_back(t.first.stats.frameMilliseconds);
    wall.push_back(t.first.stats.wallMilliseconds);
    cpu.push_back(t.first.stats.cpuMilliseconds);
  }
  const auto median = [](std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  t.frameMilliseconds = median(frame);
  t.wallMilliseconds = median(wall);
  t.cpuMilliseconds = median(cpu);
  return t;
}

CellResult measuredCell(const Cell& cell, const TimedRender& timed, const Reference& reference,
                        const scene::PreparedScene& prepared, const fs::path& dir) {
  CellResult r;
  r.cell = cell;
  r.meshBytes = meshBytes(prepared);
  r.milliseconds = timed.frameMilliseconds;
  r.wallMilliseconds = timed.wallMilliseconds;
  r.cpuMilliseconds = timed.cpuMilliseconds;
  const render::RenderStats& s = timed.first.stats;
  r.vertexInvocations = s.vertexInvocations;
  r.fragmentInvocations = s.fragmentInvocations;
  r.trianglesDrawn = s.trianglesDrawn;
  r.hasPipelineStatistics = s.hasPipelineStatistics;
  r.metrics = compareImages(reference.linear, timed.first.image, reference.regions, prepared.render);
  r.image = "images/" + cell.fileStem() + ".png";
  r.errorImage = "images/" + cell.fileStem() + "-error.png";
  const Image display = displayEncoded(timed.first.image, prepared.render);
  writePng(dir / r.image, display);
  writePng(dir / r.errorImage, errorHeatMap(displayEncoded(reference.linear, prepared.render), display));
  return r;
}

void markCreases(const scene::PreparedScene& scene, Coverage& coverage) {
  const int w = coverage.width, h = coverage.height;
  std::vector<glm::vec3> normal(std::size_t(w) * std::size_t(h), glm::vec3(0.0f));
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x)
      if (const auto hit = primaryHit(scene, double(x) + 0.5, double(h - r) - 0.5))
        normal[std::size_t(r) * std::size_t(w) + std::size_t(x)] = hit->normal;
  const float cosCrease = std::cos(glm::radians(kCreaseDegrees));
  const auto at = [w](int x, int y) { return std::size_t(y) * std::size_t(w) + std::size_t(x); };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = at(x, y);
      if (coverage.label[i] < 0) continue;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
        const std::size_t j = at(xx, yy);
        if (coverage.label[j] == coverage.label[i] && glm::dot(normal[i], normal[j]) < cosCrease) coverage.mixed[i] = 1;
      }
    }
}

Reference exactReference(const scene::PreparedScene& prepared, const SweepConfig& config, const fs::path& dir,
                         const std::string& stem) {
  ExactRender exact = renderExactWithCoverage(prepared, config.threads);
  markCreases(prepared, exact.coverage);
  writePng(dir / "images" / (stem + ".png"), displayEncoded(exact.result.image, prepared.render));
  return Reference{std::move(exact.result.image), makeRegions(exact.coverage)};
}

}  // namespace shadelab::lab
