#include <shadelab/lab/sweep.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/lab/exact.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/presets.h>
#include <shadelab/scene/scene_json.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace shadelab::lab {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- configuration ---------------------------------------------------------------------

std::vector<Subject> defaultSubjects() { return {{"sphere", scene::sphereScene()}, {"cube", scene::cubeScene()}}; }

void validateSweep(const SweepConfig& c) {
  const auto usage = [](const std::string& what) { throw Error("compare: " + what, ErrorKind::Usage); };
  if (c.subjects.empty()) usage("no scene to sweep");
  if (c.shadings.empty() || c.interpolations.empty() || c.normals.empty() || c.backends.empty())
    usage("--shading, --interpolation, --normals and --backends each need at least one value");
  for (scene::Shading s : c.shadings)
    if (s == scene::Shading::Exact) usage("--shading: 'exact' is the reference every cell is compared with");
  if (c.tessellationLevels < 1 || c.tessellationLevels > 64) usage("--tessellation: expected 1 to 64 levels");
  if (c.minTriangles < 2 || c.minTriangles > c.maxTriangles)
    usage("--min-triangles must be at least 2 and at most --max-triangles");
  if (c.maxTriangles > scene::kMaxTrianglesPerMesh) usage("--max-triangles: the limit is 50M");
  if (c.size < 16 || c.size > 4096) usage("--size: expected 16 to 4096 pixels");
  if (c.samples != 1 && c.samples != 2 && c.samples != 4 && c.samples != 8) usage("--samples: expected 1, 2, 4 or 8");
  if (c.timingRepeats < 0) usage("--repeats: expected 0 or more");
  std::set<std::string> names;
  for (const Subject& s : c.subjects)
    if (!names.insert(s.name).second) usage("two scenes are called '" + s.name + "'");
}

// ---- tessellation ----------------------------------------------------------------------

namespace {

bool tessellable(const scene::PrimitiveSpec& p) {
  return p.primitive == "uv-sphere" || p.primitive == "icosphere" || p.primitive == "cylinder" ||
         p.primitive == "cone" || p.primitive == "torus" || p.primitive == "plane";
}

// The candidate whose count is closest to `target` in ratio.
template <typename Count>
long long closestInRatio(long long lo, long long hi, double target, Count count) {
  long long best = lo;
  double bestErr = 1e300;
  for (long long k = lo; k <= hi; ++k) {
    const double err = std::abs(std::log(double(count(k)) / target));
    if (err < bestErr) {
      bestErr = err;
      best = k;
    }
  }
  return best;
}

void retessellate(scene::PrimitiveSpec& p, double target) {
  const auto around = [](double x) { return (long long)std::llround(x); };
  if (p.primitive == "uv-sphere") {
    // 2 slices (stacks - 1) triangles with slices = 2 stacks: 4 s (s - 1).
    const long long s0 = std::max<long long>(2, around((1.0 + std::sqrt(1.0 + target)) / 2.0));
    const long long s = closestInRatio(std::max<long long>(2, s0 - 1), s0 + 1, target,
                                       [](long long k) { return 4 * k * (k - 1); });
    p.stacks = int(s);
    p.slices = int(2 * s);
  } else if (p.primitive == "icosphere") {
    p.subdivisions = int(closestInRatio(0, 9, target, [](long long k) { return 20LL << (2 * k); }));
  } else if (p.primitive == "cylinder") {
    p.slices = int(std::max<long long>(3, around(target / 4.0)));
  } else if (p.primitive == "cone") {
    p.slices = int(std::max<long long>(3, around(target / 2.0)));
  } else if (p.primitive == "torus") {
    const long long m = std::max<long long>(3, around(std::sqrt(target / 4.0)));
    p.stacks = int(m);      // minor segments
    p.slices = int(2 * m);  // major segments
  } else if (p.primitive == "plane") {
    p.subdivisions = int(std::max<long long>(0, around(std::sqrt(target / 2.0)) - 1));
  }
}

std::uint64_t sceneTriangles(const scene::Scene& s) {
  std::uint64_t n = 0;
  for (const scene::Object& o : s.objects)
    if (const auto* p = std::get_if<scene::PrimitiveSpec>(&o.mesh)) n += scene::primitiveTriangleCount(*p);
  return n;
}

}  // namespace

std::vector<std::uint64_t> tessellationTargets(std::uint64_t minTriangles, std::uint64_t maxTriangles, int levels) {
  SHADELAB_ASSERT(levels >= 1 && minTriangles >= 1 && minTriangles <= maxTriangles,
                  "lab::tessellationTargets(): expected levels >= 1 and 1 <= min <= max");
  if (levels == 1) return {maxTriangles};
  std::vector<std::uint64_t> t;
  const double ratio = double(maxTriangles) / double(minTriangles);
  for (int i = 0; i < levels; ++i)
    t.push_back(std::uint64_t(std::llround(double(minTriangles) * std::pow(ratio, double(i) / double(levels - 1)))));
  return t;
}

bool isTessellable(const scene::Scene& scene) {
  for (const scene::Object& o : scene.objects)
    if (const auto* p = std::get_if<scene::PrimitiveSpec>(&o.mesh); p && tessellable(*p)) return true;
  return false;
}

scene::Scene tessellate(const scene::Scene& scene, std::uint64_t targetTriangles) {
  scene::Scene out = scene;
  int count = 0;
  for (const scene::Object& o : scene.objects)
    if (const auto* p = std::get_if<scene::PrimitiveSpec>(&o.mesh); p && tessellable(*p)) ++count;
  if (count == 0) return out;
  for (scene::Object& o : out.objects)
    if (auto* p = std::get_if<scene::PrimitiveSpec>(&o.mesh); p && tessellable(*p))
      retessellate(*p, double(targetTriangles) / double(count));
  return out;
}

std::string tessellationLabel(const scene::Scene& scene) {
  std::string first;
  int more = 0;
  for (const scene::Object& o : scene.objects) {
    const auto* p = std::get_if<scene::PrimitiveSpec>(&o.mesh);
    if (!p || !tessellable(*p)) continue;
    if (!first.empty()) {
      ++more;
      continue;
    }
    const std::string& k = p->primitive;
    if (k == "uv-sphere") first = k + " " + std::to_string(p->stacks) + "x" + std::to_string(p->slices);
    else if (k == "torus") first = k + " " + std::to_string(p->slices) + "x" + std::to_string(p->stacks);
    else if (k == "icosphere" || k == "plane") first = k + " " + std::to_string(p->subdivisions);
    else first = k + " " + std::to_string(p->slices);
  }
  if (first.empty()) return "exact";
  return more > 0 ? first + " +" + std::to_string(more) + " more" : first;
}

// ---- cells -----------------------------------------------------------------------------

namespace {

std::string modelText(std::optional<int> m) { return m ? std::string(shading::modelName(*m)) : "own"; }
std::string materialText(const std::string& m) { return m.empty() ? "own" : m; }

std::string stemOf(std::string key) {
  for (char& ch : key)
    if (ch == '/') ch = '_';
    else if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '.' || ch == '_')) ch = '-';
  return key;
}

}  // namespace

std::string Cell::key() const {
  return subject + "/" + std::string(scene::toString(shading)) + "/" + modelText(model) + "/" + materialText(material) +
         "/" + (interpolation ? std::string(scene::toString(*interpolation)) : "-") + "/" +
         (normals ? std::string(scene::toString(*normals)) : "-") + "/" + std::string(render::toString(backend)) + "/" +
         std::to_string(triangles);
}

std::string Cell::fileStem() const { return stemOf(key()); }

std::string referenceStem(const std::string& subject, std::optional<int> model, const std::string& material) {
  return stemOf("ref/" + subject + "/" + modelText(model) + "/" + materialText(material));
}

std::string algorithmLabel(const Cell& cell, const SweepConfig& config) {
  std::string s(scene::toString(cell.shading));
  if (config.models.size() > 1) s += " " + modelText(cell.model);
  if (config.materials.size() > 1) s += " " + materialText(cell.material);
  if (cell.interpolation && config.interpolations.size() > 1) s += " " + std::string(scene::toString(*cell.interpolation));
  if (cell.normals && config.normals.size() > 1) s += " " + std::string(scene::toString(*cell.normals));
  return s;
}

namespace {

// A subject at the sweep's image size and samples: the longer side `size`, aspect kept.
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

// The scenes of a subject's levels, distinct triangle counts only.
std::vector<scene::Scene> levelScenes(const Subject& subject, const SweepConfig& config) {
  const scene::Scene base = sized(subject, config);
  for (const scene::Object& o : base.objects)
    if (!std::holds_alternative<scene::PrimitiveSpec>(o.mesh))
      throw Error("compare: scene '" + subject.name + "': object '" + o.name +
                  "' is a mesh file; the exact ground truth needs analytic primitives");
  if (!isTessellable(base)) return {base};
  std::vector<scene::Scene> out;
  std::set<std::uint64_t> seen;
  for (std::uint64_t t : tessellationTargets(config.minTriangles, config.maxTriangles, config.tessellationLevels)) {
    scene::Scene s = tessellate(base, t);
    if (seen.insert(sceneTriangles(s)).second) out.push_back(std::move(s));
  }
  return out;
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

// One prepared scene's worth of cells: a subject at one level with one normal mode.
struct Group {
  const Subject* subject = nullptr;
  scene::Scene scene;
  scene::NormalMode normals = scene::NormalMode::Analytic;
  std::vector<Cell> cells;
};

std::vector<Group> enumerateGroups(const SweepConfig& config) {
  std::vector<Group> groups;
  for (const Subject& subject : config.subjects) {
    const std::vector<scene::Scene> levels = levelScenes(subject, config);
    for (std::size_t ni = 0; ni < config.normals.size(); ++ni)
      for (const scene::Scene& level : levels) {
        Group g;
        g.subject = &subject;
        g.scene = level;
        g.normals = config.normals[ni];
        for (scene::Object& o : g.scene.objects) o.normals = g.normals;
        for (render::BackendKind backend : config.backends)
          for (scene::Shading shading : config.shadings) {
            const bool flat = shading == scene::Shading::Flat;
            if (flat && ni > 0) continue;  // flat ignores vertex normals: rendered with the first group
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
                    c.normals = g.normals;
                  }
                  c.backend = backend;
                  c.triangles = sceneTriangles(level);
                  c.tessellation = tessellationLabel(level);
                  g.cells.push_back(c);
                }
          }
        groups.push_back(std::move(g));
      }
  }
  return groups;
}

}  // namespace

std::vector<Cell> enumerateCells(const SweepConfig& config) {
  validateSweep(config);
  std::vector<Cell> cells;
  for (Group& g : enumerateGroups(config))
    for (Cell& c : g.cells) cells.push_back(std::move(c));
  return cells;
}

// ---- results files ---------------------------------------------------------------------

namespace {

constexpr const char* kFormat = "shadelab-compare-1";

// FNV-1a, 64 bit (Fowler, Noll, Vo): a stable fingerprint of a scene's JSON text.
std::string fingerprint(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

json settingsJson(const SweepConfig& config) {
  json subjects = json::object();
  for (const Subject& s : config.subjects) subjects[s.name] = fingerprint(scene::sceneToJsonText(s.scene));
  return {{"size", config.size}, {"samples", config.samples}, {"scenes", subjects}};
}

json finiteOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double numberOr(const json& j, double fallback) { return j.is_number() ? j.get<double>() : fallback; }

json regionJson(const RegionMetrics& r) {
  return {{"pixels", r.pixels},          {"rmse", r.rmse},
          {"psnr", finiteOrNull(r.psnr)}, {"max_error", r.maxError},
          {"ssim", r.ssim},              {"peak_reference", r.peakReference},
          {"peak_test", r.peakTest},     {"peak_error", r.peakError},
          {"peak_shift", r.peakShift}};
}

RegionMetrics regionFromJson(const json& j) {
  RegionMetrics r;
  r.pixels = j.at("pixels").get<std::size_t>();
  r.rmse = j.at("rmse").get<double>();
  r.psnr = numberOr(j.at("psnr"), std::numeric_limits<double>::infinity());
  r.maxError = j.at("max_error").get<double>();
  r.ssim = j.at("ssim").get<double>();
  r.peakReference = j.at("peak_reference").get<double>();
  r.peakTest = j.at("peak_test").get<double>();
  r.peakError = j.at("peak_error").get<double>();
  r.peakShift = j.at("peak_shift").get<double>();
  return r;
}

json cellJson(const CellResult& r) {
  const Cell& c = r.cell;
  return {{"key", c.key()},
          {"subject", c.subject},
          {"shading", scene::toString(c.shading)},
          {"model", modelText(c.model)},
          {"material", materialText(c.material)},
          {"interpolation", c.interpolation ? json(scene::toString(*c.interpolation)) : json(nullptr)},
          {"normals", c.normals ? json(scene::toString(*c.normals)) : json(nullptr)},
          {"backend", render::toString(c.backend)},
          {"triangles", c.triangles},
          {"tessellation", c.tessellation},
          {"mesh_bytes", r.meshBytes},
          {"ms", r.milliseconds},
          {"wall_ms", r.wallMilliseconds},
          {"vertex_invocations", r.vertexInvocations},
          {"fragment_invocations", r.fragmentInvocations},
          {"triangles_drawn", r.trianglesDrawn},
          {"pipeline_statistics", r.hasPipelineStatistics},
          {"image", r.image},
          {"error_image", r.errorImage},
          {"metrics",
           {{"all", regionJson(r.metrics.all)},
            {"interior", regionJson(r.metrics.interior)},
            {"silhouette", regionJson(r.metrics.silhouette)}}}};
}

CellResult cellFromJson(const json& j, const fs::path& file) {
  const auto bad = [&](const std::string& what) {
    return Error(file.string() + ": cells[]: " + what + " (delete the folder to start over)");
  };
  CellResult r;
  Cell& c = r.cell;
  c.subject = j.at("subject").get<std::string>();
  const auto shading = scene::parseShading(j.at("shading").get<std::string>());
  if (!shading) throw bad("unknown shading");
  c.shading = *shading;
  const std::string model = j.at("model").get<std::string>();
  if (model != "own") {
    const auto m = shading::parseModel(model);
    if (!m) throw bad("unknown model '" + model + "'");
    c.model = *m;
  }
  const std::string material = j.at("material").get<std::string>();
  c.material = material == "own" ? "" : material;
  if (!j.at("interpolation").is_null()) c.interpolation = scene::parseInterpolation(j.at("interpolation").get<std::string>());
  if (!j.at("normals").is_null()) c.normals = scene::parseNormalMode(j.at("normals").get<std::string>());
  const auto backend = render::parseBackend(j.at("backend").get<std::string>());
  if (!backend) throw bad("unknown backend");
  c.backend = *backend;
  c.triangles = j.at("triangles").get<std::uint64_t>();
  c.tessellation = j.at("tessellation").get<std::string>();
  r.meshBytes = j.at("mesh_bytes").get<std::size_t>();
  r.milliseconds = j.at("ms").get<double>();
  r.wallMilliseconds = j.at("wall_ms").get<double>();
  r.vertexInvocations = j.at("vertex_invocations").get<std::uint64_t>();
  r.fragmentInvocations = j.at("fragment_invocations").get<std::uint64_t>();
  r.trianglesDrawn = j.at("triangles_drawn").get<std::uint64_t>();
  r.hasPipelineStatistics = j.at("pipeline_statistics").get<bool>();
  r.image = j.at("image").get<std::string>();
  r.errorImage = j.at("error_image").get<std::string>();
  const json& m = j.at("metrics");
  r.metrics.all = regionFromJson(m.at("all"));
  r.metrics.interior = regionFromJson(m.at("interior"));
  r.metrics.silhouette = regionFromJson(m.at("silhouette"));
  if (c.key() != j.at("key").get<std::string>()) throw bad("key '" + j.at("key").get<std::string>() + "' does not match its fields");
  return r;
}

json readResultsJson(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error("cannot read '" + file.string() + "'");
  try {
    json j = json::parse(in);
    if (j.value("format", "") != kFormat) throw Error(file.string() + ": format: expected \"" + kFormat + "\"");
    return j;
  } catch (const json::exception& e) {
    throw Error(file.string() + ": not a results file of `shadelab compare` (" + e.what() +
                "); delete the folder to start over");
  }
}

const char* kCsvHeader =
    "key,subject,shading,model,material,interpolation,normals,backend,triangles,tessellation,mesh_bytes,ms,wall_ms,"
    "vertex_invocations,fragment_invocations,triangles_drawn,pipeline_statistics";
const char* kRegionNames[] = {"all", "interior", "silhouette"};

std::string csvNumber(double v) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string csvHeader() {
  std::string h = kCsvHeader;
  for (const char* r : kRegionNames)
    for (const char* m : {"pixels", "rmse", "psnr", "max_error", "ssim", "peak_reference", "peak_test", "peak_error", "peak_shift"})
      h += std::string(",") + r + "_" + m;
  return h + ",image,error_image\n";
}

std::string csvLine(const CellResult& r) {
  const Cell& c = r.cell;
  std::ostringstream s;
  s << c.key() << ',' << c.subject << ',' << scene::toString(c.shading) << ',' << modelText(c.model) << ','
    << materialText(c.material) << ',' << (c.interpolation ? scene::toString(*c.interpolation) : "-") << ','
    << (c.normals ? scene::toString(*c.normals) : "-") << ',' << render::toString(c.backend) << ',' << c.triangles << ','
    << c.tessellation << ',' << r.meshBytes << ',' << csvNumber(r.milliseconds) << ',' << csvNumber(r.wallMilliseconds) << ',' << r.vertexInvocations << ','
    << r.fragmentInvocations << ',' << r.trianglesDrawn << ',' << (r.hasPipelineStatistics ? 1 : 0);
  for (const RegionMetrics* m : {&r.metrics.all, &r.metrics.interior, &r.metrics.silhouette})
    s << ',' << m->pixels << ',' << csvNumber(m->rmse) << ',' << csvNumber(m->psnr) << ',' << csvNumber(m->maxError) << ','
      << csvNumber(m->ssim) << ',' << csvNumber(m->peakReference) << ',' << csvNumber(m->peakTest) << ','
      << csvNumber(m->peakError) << ',' << csvNumber(m->peakShift);
  s << ',' << r.image << ',' << r.errorImage << '\n';
  return s.str();
}

void writeText(const fs::path& path, const std::string& text) {
  writeFileAtomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out.flush()) throw Error("cannot write '" + tmp.string() + "'");
  });
}

// The record of a sweep folder: results.json (the truth, rewritten atomically after every
// cell) and results.csv (appended; rebuilt from the JSON when a run starts).
class ResultsStore {
 public:
  ResultsStore(const fs::path& dir, const SweepConfig& config) : m_dir(dir), m_settings(settingsJson(config)) {
    const fs::path file = dir / "results.json";
    if (fs::exists(file)) {
      const json j = readResultsJson(file);
      const json& old = j.at("settings");
      if (old.at("size") != m_settings.at("size") || old.at("samples") != m_settings.at("samples"))
        throw Error(file.string() + ": holds a sweep at size " + old.at("size").dump() + ", samples " +
                        old.at("samples").dump() + " (this one: size " + std::to_string(config.size) + ", samples " +
                        std::to_string(config.samples) + "); use another folder or delete it",
                    ErrorKind::Usage);
      for (const auto& [name, hash] : old.at("scenes").items()) {
        if (m_settings["scenes"].contains(name) && m_settings["scenes"][name] != hash)
          throw Error(file.string() + ": scene '" + name +
                          "' has changed since these results were made; use another folder or delete it",
                      ErrorKind::Usage);
        if (!m_settings["scenes"].contains(name)) m_settings["scenes"][name] = hash;
      }
      for (const json& c : j.at("cells")) {
        CellResult r = cellFromJson(c, file);
        const std::string key = r.cell.key();
        if (m_byKey.emplace(key, m_cells.size()).second) m_cells.push_back(std::move(r));
      }
    }
    std::string csv = csvHeader();
    for (const CellResult& r : m_cells) csv += csvLine(r);
    writeText(dir / "results.csv", csv);
  }

  const CellResult* find(const std::string& key) const {
    const auto it = m_byKey.find(key);
    return it == m_byKey.end() ? nullptr : &m_cells[it->second];
  }

  void add(const CellResult& r) {
    m_byKey[r.cell.key()] = m_cells.size();
    m_cells.push_back(r);
    json cells = json::array();
    for (const CellResult& c : m_cells) cells.push_back(cellJson(c));
    writeText(m_dir / "results.json", json{{"format", kFormat}, {"settings", m_settings}, {"cells", cells}}.dump(1) + "\n");
    std::ofstream csv(m_dir / "results.csv", std::ios::app | std::ios::binary);
    csv << csvLine(r);
    if (!csv.flush()) throw Error("cannot append to '" + (m_dir / "results.csv").string() + "'");
  }

 private:
  fs::path m_dir;
  json m_settings;
  std::vector<CellResult> m_cells;
  std::map<std::string, std::size_t> m_byKey;
};

}  // namespace

std::vector<CellResult> readResults(const fs::path& dir) {
  const fs::path file = dir / "results.json";
  if (!fs::exists(file)) return {};
  std::vector<CellResult> out;
  const json j = readResultsJson(file);
  for (const json& c : j.at("cells")) out.push_back(cellFromJson(c, file));
  return out;
}

// ---- running ---------------------------------------------------------------------------

namespace {

// Sets the cell's model and material on every item, from the originals.
void applyMaterial(scene::PreparedScene& prepared, const std::vector<scene::Material>& original,
                   const scene::Scene& scene, const std::optional<int>& model, const std::string& material) {
  std::optional<scene::Material> chosen;
  if (!material.empty()) {
    chosen = scene::lookUpMaterial(scene, material);
    if (!chosen)
      throw Error("compare: --materials: '" + material + "' is neither a material of the scene nor a preset "
                  "(`shadelab presets` lists them)", ErrorKind::Usage);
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

// The relative cost of a cell for the ETA: its triangles plus its samples.
double cellCost(const Cell& c, const SweepConfig& config) {
  return double(c.triangles) + double(config.size) * double(config.size) * double(config.samples);
}

struct Reference {
  Image linear;
  Regions regions;
};

}  // namespace

SweepOutcome runSweep(const SweepConfig& config, const fs::path& dir, const SweepCallbacks& callbacks) {
  validateSweep(config);
  std::vector<Group> groups = enumerateGroups(config);
  std::error_code ec;
  fs::create_directories(dir / "images", ec);
  if (ec) throw Error("cannot create '" + (dir / "images").string() + "': " + ec.message(), ErrorKind::Usage);
  ResultsStore store(dir, config);

  SweepOutcome outcome;
  double remainingCost = 0.0;
  for (const Group& g : groups)
    for (const Cell& c : g.cells) {
      ++outcome.total;
      if (store.find(c.key())) ++outcome.skipped;
      else remainingCost += cellCost(c, config);
    }
  const auto start = std::chrono::steady_clock::now();
  double doneCost = 0.0;
  SweepProgress progress;
  progress.total = outcome.total;
  progress.done = progress.skipped = outcome.skipped;
  if (callbacks.progress) callbacks.progress(progress);
  const auto stop = [&] { return callbacks.stopRequested && callbacks.stopRequested(); };

  std::map<std::string, Reference> references;
  for (const Group& g : groups) {
    if (outcome.interrupted) break;
    const bool pending = std::any_of(g.cells.begin(), g.cells.end(), [&](const Cell& c) { return !store.find(c.key()); });
    if (!pending) continue;
    scene::PreparedScene prepared = scene::prepareScene(g.scene);
    checkExactSupported(prepared);
    std::vector<scene::Material> original;
    for (const scene::DrawItem& d : prepared.items) original.push_back(d.material);
    // A renderer per group: its GL caches hold this group's meshes only.
    render::Renderer renderer;
    for (const Cell& cell : g.cells) {
      if (store.find(cell.key())) continue;
      if (stop()) {
        outcome.interrupted = true;
        break;
      }
      applyMaterial(prepared, original, g.scene, cell.model, cell.material);
      const std::string refStem = referenceStem(cell.subject, cell.model, cell.material);
      auto ref = references.find(refStem);
      if (ref == references.end()) {
        ExactRender exact = renderExactWithCoverage(prepared, config.threads);
        writePng(dir / "images" / (refStem + ".png"), displayEncoded(exact.result.image, prepared.render));
        ref = references.emplace(refStem, Reference{std::move(exact.result.image), makeRegions(exact.coverage)}).first;
      }
      prepared.render.shading = cell.shading;
      prepared.render.interpolation = cell.interpolation.value_or(scene::Interpolation::Perspective);
      render::RenderOptions options;
      options.backend = cell.backend;
      options.threads = config.threads;
      options.eglPlatform = config.eglPlatform;
      const auto timed = [&] {
        const auto t0 = std::chrono::steady_clock::now();
        render::RenderResult result = renderer.render(prepared, options);
        return std::make_pair(std::move(result),
                              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      };
      const auto [first, firstWall] = timed();
      std::vector<double> times, walls;
      for (int i = 0; i < config.timingRepeats; ++i) {
        const auto [again, wall] = timed();
        times.push_back(again.stats.frameMilliseconds);
        walls.push_back(wall);
      }
      if (times.empty()) {
        times.push_back(first.stats.frameMilliseconds);
        walls.push_back(firstWall);
      }
      std::sort(times.begin(), times.end());
      std::sort(walls.begin(), walls.end());

      CellResult r;
      r.cell = cell;
      r.meshBytes = meshBytes(prepared);
      r.milliseconds = times[times.size() / 2];
      r.wallMilliseconds = walls[walls.size() / 2];
      r.vertexInvocations = first.stats.vertexInvocations;
      r.fragmentInvocations = first.stats.fragmentInvocations;
      r.trianglesDrawn = first.stats.trianglesDrawn;
      r.hasPipelineStatistics = first.stats.hasPipelineStatistics;
      r.metrics = compareImages(ref->second.linear, first.image, ref->second.regions, prepared.render);
      r.image = "images/" + cell.fileStem() + ".png";
      r.errorImage = "images/" + cell.fileStem() + "-error.png";
      const Image display = displayEncoded(first.image, prepared.render);
      writePng(dir / r.image, display);
      writePng(dir / r.errorImage, errorHeatMap(displayEncoded(ref->second.linear, prepared.render), display));
      store.add(r);
      ++outcome.computed;

      doneCost += cellCost(cell, config);
      progress.done = outcome.skipped + outcome.computed;
      progress.elapsedSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      progress.etaSeconds = progress.elapsedSeconds * (remainingCost - doneCost) / doneCost;
      progress.last = store.find(cell.key());
      if (callbacks.progress) callbacks.progress(progress);
    }
  }
  for (const Group& g : groups)
    for (const Cell& c : g.cells)
      if (const CellResult* r = store.find(c.key())) outcome.results.push_back(*r);
  return outcome;
}

// ---- SIGINT ----------------------------------------------------------------------------

namespace {

volatile std::sig_atomic_t g_interrupted = 0;  // see InterruptGuard: a handler reaches only statics

void onInterrupt(int) {
  if (g_interrupted) {  // a second Ctrl-C: end now, as without the guard
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
    return;
  }
  g_interrupted = 1;
}

}  // namespace

InterruptGuard::InterruptGuard() {
  g_interrupted = 0;
  m_previous = std::signal(SIGINT, onInterrupt);
  // A process started to ignore SIGINT (a background job of a script, nohup) keeps ignoring it.
  if (m_previous == SIG_IGN) std::signal(SIGINT, SIG_IGN);
}

InterruptGuard::~InterruptGuard() { std::signal(SIGINT, m_previous == SIG_ERR ? SIG_DFL : m_previous); }

bool InterruptGuard::interrupted() const { return g_interrupted != 0; }

}  // namespace shadelab::lab
