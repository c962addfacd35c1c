#include <shadelab/lab/sweep.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/lab/environment_sweep.h>
#include <shadelab/lab/exact.h>
#include <shadelab/lab/normal_sweep.h>
#include <shadelab/lab/shadow_sweep.h>
#include <shadelab/lab/sweep_plan.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene_json.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace shadelab::lab {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- kinds and configuration -----------------------------------------------------------

namespace {

constexpr std::string_view kKindNames[] = {"shading", "shadows", "lights", "normals", "environment"};

[[noreturn]] void usage(const std::string& what) { throw Error("compare: " + what, ErrorKind::Usage); }

}  // namespace

std::optional<SweepKind> parseSweepKind(std::string_view name) {
  for (std::size_t i = 0; i < std::size(kKindNames); ++i)
    if (name == kKindNames[i]) return SweepKind(i);
  return std::nullopt;
}

std::string_view toString(SweepKind kind) { return kKindNames[std::size_t(kind)]; }

std::vector<std::string_view> sweepKindNames() { return {std::begin(kKindNames), std::end(kKindNames)}; }

namespace {

// The cube's scene with a cylinder in its place: hard rims beside a smooth side, for crease angles.
Subject cylinderSubject() {
  scene::Scene s = scene::cubeScene();
  scene::PrimitiveSpec p;
  p.primitive = "cylinder";
  p.radius = 0.8f;
  p.height = 1.6f;
  s.objects.at(0).name = "cylinder";
  s.objects.at(0).mesh = p;
  return {"cylinder", s, {}, nullptr};
}

}  // namespace

std::vector<Subject> defaultSubjects() {
  return {{"sphere", scene::sphereScene(), {}, nullptr}, {"cube", scene::cubeScene(), {}, nullptr}};
}

bool isShadowFilterName(std::string_view name) {
  if (name == "hard" || name == "pcss") return true;
  if (name.size() < 4 || name.substr(0, 3) != "pcf") return false;
  const std::string digits(name.substr(3));
  if (digits.empty() || digits.size() > 2 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) return false;
  const int n = std::stoi(digits);
  return n >= 1 && n <= 15 && n % 2 == 1;
}

bool isShadowBiasName(std::string_view name) {
  return name == "none" || name == "constant" || name == "default" || name == "large";
}

void applyShadowVariant(scene::ShadowSettings& s, std::string_view filter, int mapSize, std::string_view bias) {
  SHADELAB_ASSERT(isShadowFilterName(filter) && isShadowBiasName(bias), "lab::applyShadowVariant(): unknown name");
  const scene::ShadowSettings defaults;
  if (filter == "hard") s.filter = scene::ShadowFilter::Hard;
  else if (filter == "pcss") s.filter = scene::ShadowFilter::Pcss;
  else {
    s.filter = scene::ShadowFilter::Pcf;
    s.pcfSize = std::stoi(std::string(filter.substr(3)));
  }
  s.mapSize = mapSize;
  s.bias = bias == "none" ? 0.0f : bias == "large" ? 10.0f * defaults.bias : defaults.bias;
  s.slopeBias = bias == "none" || bias == "constant" ? 0.0f
                : bias == "large"                    ? 2.0f * defaults.slopeBias
                                                     : defaults.slopeBias;
  s.normalOffset = bias == "none" || bias == "constant" ? 0.0f
                   : bias == "large"                    ? 2.0f * defaults.normalOffset
                                                        : defaults.normalOffset;
}

SweepConfig defaultSweep(SweepKind kind) {
  SweepConfig c;
  c.kind = kind;
  switch (kind) {
    case SweepKind::Shading: c.subjects = defaultSubjects(); break;
    case SweepKind::Shadows:
      c.subjects = shadowSubjects();
      c.shadings = {scene::Shading::Phong};
      c.models = {};
      c.tessellationLevels = 1;
      c.minTriangles = c.maxTriangles = 20'000;
      break;
    case SweepKind::Lights:
      c.subjects = {defaultSubjects()[0]};
      c.models = {shading::MODEL_BLINN_PHONG};
      c.tessellationLevels = 3;
      c.minTriangles = 500;
      c.maxTriangles = 100'000;
      break;
    case SweepKind::Normals:
      c.subjects = defaultSubjects();
      c.subjects.push_back(cylinderSubject());
      c.shadings = {scene::Shading::Gouraud, scene::Shading::Phong};
      c.models = {shading::MODEL_BLINN_PHONG};
      c.normals = {scene::NormalMode::Analytic, scene::NormalMode::Mean, scene::NormalMode::Area,
                   scene::NormalMode::Angle};
      c.backends = {render::BackendKind::Cpu};
      c.tessellationLevels = 6;
      c.minTriangles = 20;
      c.maxTriangles = 100'000;
      break;
    case SweepKind::Environment:
      c.subjects = {environmentSubjects()[0]};
      c.shadings = {scene::Shading::Phong};
      c.models = {shading::MODEL_LAMBERT, shading::MODEL_BLINN_PHONG, shading::MODEL_COOK_TORRANCE};
      c.backends = {render::BackendKind::Gl};
      c.tessellationLevels = 1;
      c.minTriangles = c.maxTriangles = 262'144;  // the sphere 256 x 512; the chart's each 74 x 148
      c.timingRepeats = 1;
      break;
  }
  return c;
}

void validateSweep(const SweepConfig& c) {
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
  if (c.threads < 0 || c.threads > render::kMaxThreads)
    usage("--threads: expected 0 (all hardware threads) to " + std::to_string(render::kMaxThreads));
  std::set<std::string> names;
  for (const Subject& s : c.subjects)
    if (!names.insert(s.name).second) usage("two scenes are called '" + s.name + "'");
  for (const Subject& s : c.subjects)
    if (!s.meshFile.empty() && c.kind != SweepKind::Normals)
      usage("'" + s.meshFile.string() +
            "': a mesh file has no exact surface; only --sweep normals measures meshes "
            "(against their finest tessellation)");
  if (c.kind == SweepKind::Shadows) {
    if (c.shadowFilters.empty() || c.shadowMapSizes.empty() || c.shadowBiases.empty())
      usage("--filters, --map-sizes and --biases each need at least one value");
    for (const std::string& f : c.shadowFilters)
      if (!isShadowFilterName(f))
        usage("--filters: unknown '" + f + "'; expected hard, pcf<N> (N odd, 1 to 15) or pcss");
    for (const std::string& b : c.shadowBiases)
      if (!isShadowBiasName(b)) usage("--biases: unknown '" + b + "'; expected none, constant, default or large");
    for (int m : c.shadowMapSizes)
      if (m < 16 || m > 8192) usage("--map-sizes: expected 16 to 8192 texels, got " + std::to_string(m));
    if (c.samples != 1) usage("--sweep shadows: measures visibility per pixel centre; use --samples 1");
    if (c.shadowLightSamples < 1 || c.shadowLightSamples > 64) usage("--light-samples: expected 1 to 64");
  }
  if (c.kind == SweepKind::Lights) {
    if (c.lightCounts.empty()) usage("--lights: expected at least one count");
    for (int n : c.lightCounts)
      if (n < 1 || n > scene::kMaxLights)
        usage("--lights: expected 1 to " + std::to_string(scene::kMaxLights) + " lights, got " + std::to_string(n));
  }
  if (c.kind == SweepKind::Normals) {
    if (c.creaseAngles.empty()) usage("--crease: expected at least one angle");
    for (float a : c.creaseAngles)
      if (!(a >= 0.0f && a <= 180.0f)) usage("--crease: expected angles from 0 to 180 degrees");
    for (scene::NormalMode n : c.normals)
      if (n == scene::NormalMode::Face)
        usage("--normals: 'face' is flat shading's; expected analytic, mean, area or angle");
  }
  if (c.kind == SweepKind::Environment) {
    if (!c.materials.empty())
      usage("--materials: the environment sweep's materials come from --roughness and --metallic");
    if (c.environmentRoughness.empty() || c.environmentMetallic.empty() || c.environments.empty() ||
        c.irradiance.empty())
      usage("--roughness, --metallic, --environments and --irradiance each need at least one value");
    for (float r : c.environmentRoughness)
      if (!(r >= 0.0f && r <= 1.0f)) usage("--roughness: expected values from 0 to 1");
    for (float m : c.environmentMetallic)
      if (!(m >= 0.0f && m <= 1.0f)) usage("--metallic: expected values from 0 to 1");
    std::set<std::string> labels;
    for (const std::string& e : c.environments) {
      if (isEnvironmentFile(e)) {
        std::string ext = fs::path(e).extension().string();
        for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
        if (ext != ".hdr" && ext != ".exr")
          usage("--environments: '" + e + "' is neither a preset (uniform, studio) nor an .hdr or .exr file");
      }
      if (!labels.insert(environmentLabel(e)).second)
        usage("--environments: two environments are called '" + environmentLabel(e) + "' (keys use the file's stem)");
    }
    std::set<std::string> sources;
    for (const std::string& i : c.irradiance) {
      if (i != "map" && i != "sh") usage("--irradiance: unknown '" + i + "'; expected map or sh");
      if (!sources.insert(i).second) usage("--irradiance: '" + i + "' given twice");
    }
    if (c.exactSamples < 0) usage("--exact-samples: expected 0 (until --noise) or more");
    if (!(c.exactNoise > 0.0f)) usage("--noise: expected a standard error above 0 (1/255)");
  }
  if (c.shardCount < 1 || c.shardIndex < 0 || c.shardIndex >= c.shardCount)
    usage("--shard: expected K/N with 1 <= K <= N");
}

// ---- tessellation ----------------------------------------------------------------------

namespace {

bool tessellable(const scene::PrimitiveSpec& p) {
  return p.primitive == "uv-sphere" || p.primitive == "icosphere" || p.primitive == "cylinder" ||
         p.primitive == "cone" || p.primitive == "torus" || p.primitive == "plane" || p.primitive == "cube";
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
    const long long s =
        closestInRatio(std::max<long long>(2, s0 - 1), s0 + 1, target, [](long long k) { return 4 * k * (k - 1); });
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
  } else if (p.primitive == "cube") {
    // 12 (s + 1)^2 triangles.
    const long long s0 = std::max<long long>(0, around(std::sqrt(target / 12.0)) - 1);
    p.subdivisions = int(closestInRatio(std::max<long long>(0, s0 - 1), s0 + 1, target,
                                        [](long long k) { return 12 * (k + 1) * (k + 1); }));
  }
}

}  // namespace

std::uint64_t sceneTriangles(const scene::Scene& s) {
  std::uint64_t n = 0;
  for (const scene::Object& o : s.objects)
    if (const auto* p = std::get_if<scene::PrimitiveSpec>(&o.mesh)) n += scene::primitiveTriangleCount(*p);
  return n;
}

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
    else if (k == "icosphere" || k == "plane" || k == "cube") first = k + " " + std::to_string(p->subdivisions);
    else first = k + " " + std::to_string(p->slices);
  }
  if (first.empty()) return "exact";
  return more > 0 ? first + " +" + std::to_string(more) + " more" : first;
}

// ---- cells -----------------------------------------------------------------------------

std::string Cell::key() const {
  std::string k = subject + "/" + std::string(scene::toString(shading)) + "/" + modelText(model) + "/" +
                  materialText(material) + "/" + (interpolation ? std::string(scene::toString(*interpolation)) : "-") +
                  "/" + (normals ? std::string(scene::toString(*normals)) : "-") + "/" +
                  std::string(render::toString(backend)) + "/" + std::to_string(triangles);
  for (const auto& [axis, value] : variant) k += "/" + value;
  return k;
}

std::string Cell::fileStem() const { return stemOf(key()); }

std::string Cell::variantValue(std::string_view name) const {
  for (const auto& [axis, value] : variant)
    if (axis == name) return value;
  return "";
}

std::vector<std::string> sweepVariantAxes(SweepKind kind) {
  switch (kind) {
    case SweepKind::Shadows: return {"filter", "map", "bias"};
    case SweepKind::Lights: return {"lights"};
    case SweepKind::Normals: return {"crease"};
    case SweepKind::Environment: return {"roughness", "metallic", "environment", "irradiance"};
    default: return {};
  }
}

std::vector<std::string> sweepMeasureNames(SweepKind kind) {
  if (kind == SweepKind::Shadows) return shadowMeasureNames();
  if (kind == SweepKind::Environment) return environmentMeasureNames();
  return {};
}

double CellResult::measure(std::string_view name) const {
  for (const auto& [n, v] : measures)
    if (n == name) return v;
  return std::numeric_limits<double>::quiet_NaN();
}

std::string referenceStem(const std::string& subject, std::optional<int> model, const std::string& material) {
  return stemOf("ref/" + subject + "/" + modelText(model) + "/" + materialText(material));
}

std::string algorithmLabel(const Cell& cell, const SweepConfig& config) {
  std::string s(scene::toString(cell.shading));
  if (config.models.size() > 1) s += " " + modelText(cell.model);
  if (config.materials.size() > 1) s += " " + materialText(cell.material);
  if (cell.interpolation && config.interpolations.size() > 1)
    s += " " + std::string(scene::toString(*cell.interpolation));
  if (cell.normals && config.normals.size() > 1) s += " " + std::string(scene::toString(*cell.normals));
  const auto several = [&](const std::string& axis) {
    if (axis == "filter") return config.shadowFilters.size() > 1;
    if (axis == "map") return config.shadowMapSizes.size() > 1;
    if (axis == "bias") return config.shadowBiases.size() > 1;
    if (axis == "crease") return config.creaseAngles.size() > 1;
    if (axis == "roughness") return config.environmentRoughness.size() > 1;
    if (axis == "metallic") return config.environmentMetallic.size() > 1;
    if (axis == "environment") return config.environments.size() > 1;
    if (axis == "irradiance") return config.irradiance.size() > 1;
    return false;  // lights: the x axis of its plots
  };
  const auto named = [](const std::string& axis, const std::string& value) {
    if (axis == "crease") return "crease " + value;
    if (axis == "roughness") return "r " + value;
    if (axis == "metallic") return "m " + value;
    return value;
  };
  for (const auto& [axis, value] : cell.variant)
    if (value != "-" && several(axis)) s += " " + named(axis, value);
  // One shading for the whole sweep says nothing: the other axes name the algorithm.
  const std::string shading(scene::toString(cell.shading));
  if (config.shadings.size() == 1 && s.size() > shading.size()) s.erase(0, shading.size() + 1);
  return s;
}

namespace {

// The plan's groups with the cells of config's shard only: those whose index in the plan's
// order is shardIndex modulo shardCount (groups left empty are dropped). One rule for every
// kind, so a shard of any sweep is a fixed subset that its merge can check.
std::vector<CellGroup> shardGroups(const SweepPlan& plan, const SweepConfig& config) {
  std::vector<CellGroup> groups = plan.groups();
  if (config.shardCount <= 1) return groups;
  std::size_t index = 0;
  for (CellGroup& g : groups) {
    std::vector<Cell> mine;
    for (Cell& c : g.cells)
      if (index++ % std::size_t(config.shardCount) == std::size_t(config.shardIndex)) mine.push_back(std::move(c));
    g.cells = std::move(mine);
  }
  std::erase_if(groups, [](const CellGroup& g) { return g.cells.empty(); });
  return groups;
}

}  // namespace

std::vector<Cell> enumerateCells(const SweepConfig& config) {
  validateSweep(config);
  std::vector<Cell> cells;
  for (CellGroup& g : shardGroups(*makePlan(config, {}), config))
    for (Cell& c : g.cells) cells.push_back(std::move(c));
  return cells;
}

// ---- results files ---------------------------------------------------------------------

namespace {

constexpr const char* kFormat = "shadelab-compare-2";
constexpr const char* kFormatBefore = "shadelab-compare-1";  // shading sweeps before FLIP and CPU time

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
  for (const Subject& s : config.subjects) {
    std::string text = scene::sceneToJsonText(s.scene);
    if (!s.meshFile.empty()) text += "\n" + s.meshFile.string();
    subjects[s.name] = fingerprint(text);
  }
  json settings = {{"sweep", std::string(toString(config.kind))},
                   {"size", config.size},
                   {"samples", config.samples},
                   {"scenes", subjects}};
  if (config.kind == SweepKind::Shadows) settings["light_samples"] = config.shadowLightSamples;
  if (config.kind == SweepKind::Environment) {
    // The exact images' settings, and the environments by content: a file that changed makes
    // the finished cells another sweep's. A file that cannot be read records nothing here
    // (loadSweepEnvironments refuses it before a run starts).
    settings["exact"] = {{"samples", config.exactSamples}, {"noise", config.exactNoise}};
    json environments = json::object();
    for (const std::string& e : config.environments) {
      if (!isEnvironmentFile(e)) {
        environments[environmentLabel(e)] = "preset";
        continue;
      }
      std::ifstream in(e, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (in || in.eof()) environments[environmentLabel(e)] = fingerprint(bytes);
    }
    settings["environments"] = environments;
  }
  if (config.shardCount > 1) settings["shard"] = {config.shardIndex + 1, config.shardCount};
  return settings;
}

std::string shardText(const json& settings) {
  if (!settings.contains("shard")) return "unsharded";
  return "shard " + settings["shard"][0].dump() + "/" + settings["shard"][1].dump();
}

template <typename T, typename Name>
json names(const std::vector<T>& values, Name name) {
  json out = json::array();
  for (const T& v : values) out.push_back(std::string(name(v)));
  return out;
}

// What makes two sweeps the same sweep: its kind, every axis (the kind's own too), level and
// image setting, and the scenes themselves (their full text, so that a merge needs no scene
// file; a mesh subject's file path and triangles, the merge reads the file again to list the
// cells). Not the threads, the EGL platform, the shard or the provenance (commandLine,
// glRenderer, machine).
json sweepIdentity(const SweepConfig& c) {
  json subjects = json::array();
  for (const Subject& s : c.subjects) {
    json subject = {{"name", s.name}, {"scene", json::parse(scene::sceneToJsonText(s.scene))}};
    if (!s.meshFile.empty()) {
      subject["mesh_file"] = s.meshFile.string();
      subject["mesh_triangles"] = s.mesh ? s.mesh->triangleCount() : 0;
    }
    subjects.push_back(std::move(subject));
  }
  json j = {{"kind", std::string(toString(c.kind))},
            {"subjects", subjects},
            {"shadings", names(c.shadings, [](scene::Shading v) { return scene::toString(v); })},
            {"models", names(c.models, [](int m) { return shading::modelName(m); })},
            {"materials", c.materials},
            {"interpolations", names(c.interpolations, [](scene::Interpolation v) { return scene::toString(v); })},
            {"normals", names(c.normals, [](scene::NormalMode v) { return scene::toString(v); })},
            {"backends", names(c.backends, [](render::BackendKind v) { return render::toString(v); })},
            {"tessellation_levels", c.tessellationLevels},
            {"min_triangles", c.minTriangles},
            {"max_triangles", c.maxTriangles},
            {"size", c.size},
            {"samples", c.samples},
            {"timing_repeats", c.timingRepeats}};
  switch (c.kind) {
    case SweepKind::Shadows:
      j["shadow_filters"] = c.shadowFilters;
      j["shadow_map_sizes"] = c.shadowMapSizes;
      j["shadow_biases"] = c.shadowBiases;
      j["shadow_light_samples"] = c.shadowLightSamples;
      break;
    case SweepKind::Lights: j["light_counts"] = c.lightCounts; break;
    case SweepKind::Normals: j["crease_angles"] = c.creaseAngles; break;
    case SweepKind::Environment:
      j["roughness"] = c.environmentRoughness;
      j["metallic"] = c.environmentMetallic;
      j["environments"] = c.environments;
      j["irradiance"] = c.irradiance;
      j["exact_samples"] = c.exactSamples;
      j["exact_noise"] = c.exactNoise;
      break;
    case SweepKind::Shading: break;
  }
  return j;
}

json sweepJson(const SweepConfig& c) {
  json j = sweepIdentity(c);
  j["shard"] = {c.shardIndex + 1, c.shardCount};
  j["command"] = c.commandLine;
  j["gl_renderer"] = c.glRenderer;
  j["machine"] = c.machine;
  return j;
}

// Where a sweep identity parts from another, for a message: "light_counts: [1,4], not [1,2]".
std::string identityDifference(const json& there, const json& here) {
  const auto subjectNames = [](const json& j) {
    std::string s;
    for (const json& subject : j.at("subjects")) s += (s.empty() ? "" : ", ") + subject.at("name").get<std::string>();
    return s;
  };
  std::set<std::string> keys;
  for (const auto& [key, value] : there.items()) keys.insert(key);
  for (const auto& [key, value] : here.items()) keys.insert(key);
  for (const std::string& key : keys) {
    const json a = there.value(key, json()), b = here.value(key, json());
    if (a == b) continue;
    if (key == "subjects")
      return subjectNames(there) == subjectNames(here)
                 ? "scenes of the same names with other content"
                 : "scenes: " + subjectNames(there) + ", not " + subjectNames(here);
    return key + ": " + a.dump() + ", not " + b.dump();
  }
  return "";
}

template <typename T, typename Parse>
std::vector<T> parsedNames(const json& values, Parse parse, const fs::path& file) {
  std::vector<T> out;
  for (const json& v : values) {
    const auto parsed = parse(v.get<std::string>());
    if (!parsed) throw Error(file.string() + ": sweep: unknown value '" + v.get<std::string>() + "'");
    out.push_back(*parsed);
  }
  return out;
}

// A mesh subject as recorded: its file read again (as the shard read it), refused when the
// file no longer gives the shard's triangles and framing.
Subject recordedMeshSubject(const json& s, const fs::path& file) {
  const std::string mesh = s.at("mesh_file").get<std::string>();
  Subject subject = meshSubject(mesh);
  if (subject.mesh->triangleCount() != s.at("mesh_triangles").get<std::size_t>() ||
      json::parse(scene::sceneToJsonText(subject.scene)) != s.at("scene"))
    throw Error(file.string() + ": the mesh file '" + mesh + "' has changed since this shard ran; rerun the shards",
                ErrorKind::Usage);
  subject.name = s.at("name").get<std::string>();
  return subject;
}

SweepConfig sweepFromJson(const json& j, const fs::path& file) {
  SweepConfig c;
  const std::string kind = j.value("kind", "shading");  // before there were kinds, every sweep was of shading
  if (!parseSweepKind(kind)) throw Error(file.string() + ": sweep.kind: unknown sweep '" + kind + "'");
  c.kind = *parseSweepKind(kind);
  for (const json& s : j.at("subjects"))
    c.subjects.push_back(
        s.contains("mesh_file")
            ? recordedMeshSubject(s, file)
            : Subject{s.at("name").get<std::string>(), scene::parseSceneText(s.at("scene").dump()), {}, nullptr});
  c.shadings = parsedNames<scene::Shading>(j.at("shadings"), scene::parseShading, file);
  c.models = parsedNames<int>(j.at("models"), shading::parseModel, file);
  c.materials = j.at("materials").get<std::vector<std::string>>();
  c.interpolations = parsedNames<scene::Interpolation>(j.at("interpolations"), scene::parseInterpolation, file);
  c.normals = parsedNames<scene::NormalMode>(j.at("normals"), scene::parseNormalMode, file);
  c.backends = parsedNames<render::BackendKind>(j.at("backends"), render::parseBackend, file);
  c.tessellationLevels = j.at("tessellation_levels").get<int>();
  c.minTriangles = j.at("min_triangles").get<std::uint64_t>();
  c.maxTriangles = j.at("max_triangles").get<std::uint64_t>();
  c.size = j.at("size").get<int>();
  c.samples = j.at("samples").get<int>();
  c.timingRepeats = j.at("timing_repeats").get<int>();
  switch (c.kind) {
    case SweepKind::Shadows:
      c.shadowFilters = j.at("shadow_filters").get<std::vector<std::string>>();
      c.shadowMapSizes = j.at("shadow_map_sizes").get<std::vector<int>>();
      c.shadowBiases = j.at("shadow_biases").get<std::vector<std::string>>();
      c.shadowLightSamples = j.at("shadow_light_samples").get<int>();
      break;
    case SweepKind::Lights: c.lightCounts = j.at("light_counts").get<std::vector<int>>(); break;
    case SweepKind::Normals: c.creaseAngles = j.at("crease_angles").get<std::vector<float>>(); break;
    case SweepKind::Environment:
      c.environmentRoughness = j.at("roughness").get<std::vector<float>>();
      c.environmentMetallic = j.at("metallic").get<std::vector<float>>();
      c.environments = j.at("environments").get<std::vector<std::string>>();
      c.irradiance = j.at("irradiance").get<std::vector<std::string>>();
      c.exactSamples = j.at("exact_samples").get<int>();
      c.exactNoise = j.at("exact_noise").get<float>();
      break;
    case SweepKind::Shading: break;
  }
  c.shardIndex = j.at("shard").at(0).get<int>() - 1;
  c.shardCount = j.at("shard").at(1).get<int>();
  c.commandLine = j.at("command").get<std::string>();
  c.glRenderer = j.at("gl_renderer").get<std::string>();
  c.machine = j.value("machine", "");
  validateSweep(c);
  return c;
}

json finiteOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double numberOr(const json& j, double fallback) { return j.is_number() ? j.get<double>() : fallback; }
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

json regionJson(const RegionMetrics& r) {
  return {{"pixels", r.pixels},
          {"rmse", r.rmse},
          {"psnr", finiteOrNull(r.psnr)},
          {"max_error", r.maxError},
          {"ssim", r.ssim},
          {"flip", finiteOrNull(r.flip)},
          {"peak_reference", r.peakReference},
          {"peak_test", r.peakTest},
          {"peak_error", r.peakError},
          {"peak_shift", r.peakShift}};
}

RegionMetrics regionFromJson(const json& j) {
  RegionMetrics r;
  r.pixels = j.at("pixels").get<std::size_t>();
  r.rmse = j.at("rmse").get<double>();
  r.psnr = numberOr(j.at("psnr"), std::numeric_limits<double>::infinity());
  r.maxError = j.at("max_error").get<double>();
  r.ssim = j.at("ssim").get<double>();
  r.flip = j.contains("flip") ? numberOr(j.at("flip"), kNaN) : kNaN;
  r.peakReference = j.at("peak_reference").get<double>();
  r.peakTest = j.at("peak_test").get<double>();
  r.peakError = j.at("peak_error").get<double>();
  r.peakShift = j.at("peak_shift").get<double>();
  return r;
}

json cellJson(const CellResult& r) {
  const Cell& c = r.cell;
  json variant = json::object(), measures = json::object();
  for (const auto& [axis, value] : c.variant) variant[axis] = value;
  for (const auto& [name, value] : r.measures) measures[name] = finiteOrNull(value);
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
          {"variant", variant},
          {"mesh_bytes", r.meshBytes},
          {"ms", r.milliseconds},
          {"wall_ms", r.wallMilliseconds},
          {"cpu_ms", r.cpuMilliseconds},
          {"vertex_invocations", r.vertexInvocations},
          {"fragment_invocations", r.fragmentInvocations},
          {"triangles_drawn", r.trianglesDrawn},
          {"pipeline_statistics", r.hasPipelineStatistics},
          {"image", r.image},
          {"error_image", r.errorImage},
          {"measures", measures},
          {"metrics",
           {{"all", regionJson(r.metrics.all)},
            {"interior", regionJson(r.metrics.interior)},
            {"silhouette", regionJson(r.metrics.silhouette)}}}};
}

CellResult cellFromJson(const json& j, const fs::path& file, SweepKind kind) {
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
  if (!j.at("interpolation").is_null())
    c.interpolation = scene::parseInterpolation(j.at("interpolation").get<std::string>());
  if (!j.at("normals").is_null()) c.normals = scene::parseNormalMode(j.at("normals").get<std::string>());
  const auto backend = render::parseBackend(j.at("backend").get<std::string>());
  if (!backend) throw bad("unknown backend");
  c.backend = *backend;
  c.triangles = j.at("triangles").get<std::uint64_t>();
  c.tessellation = j.at("tessellation").get<std::string>();
  for (const std::string& axis : sweepVariantAxes(kind)) {
    if (!j.contains("variant") || !j.at("variant").contains(axis)) throw bad("no '" + axis + "' in variant");
    c.variant.emplace_back(axis, j.at("variant").at(axis).get<std::string>());
  }
  r.meshBytes = j.at("mesh_bytes").get<std::size_t>();
  r.milliseconds = j.at("ms").get<double>();
  r.wallMilliseconds = j.at("wall_ms").get<double>();
  r.cpuMilliseconds = j.contains("cpu_ms") ? numberOr(j.at("cpu_ms"), kNaN) : kNaN;  // null: not measured (format 1)
  r.vertexInvocations = j.at("vertex_invocations").get<std::uint64_t>();
  r.fragmentInvocations = j.at("fragment_invocations").get<std::uint64_t>();
  r.trianglesDrawn = j.at("triangles_drawn").get<std::uint64_t>();
  r.hasPipelineStatistics = j.at("pipeline_statistics").get<bool>();
  r.image = j.at("image").get<std::string>();
  r.errorImage = j.at("error_image").get<std::string>();
  for (const std::string& name : sweepMeasureNames(kind))
    r.measures.emplace_back(name, j.contains("measures") && j.at("measures").contains(name)
                                      ? numberOr(j.at("measures").at(name), kNaN)
                                      : kNaN);
  const json& m = j.at("metrics");
  r.metrics.all = regionFromJson(m.at("all"));
  r.metrics.interior = regionFromJson(m.at("interior"));
  r.metrics.silhouette = regionFromJson(m.at("silhouette"));
  if (c.key() != j.at("key").get<std::string>())
    throw bad("key '" + j.at("key").get<std::string>() + "' does not match its fields");
  return r;
}

json readResultsJson(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error("cannot read '" + file.string() + "'");
  try {
    json j = json::parse(in);
    const std::string format = j.value("format", "");
    if (format != kFormat && format != kFormatBefore)
      throw Error(file.string() + ": format: expected \"" + kFormat + "\"");
    return j;
  } catch (const json::exception& e) {
    throw Error(file.string() + ": not a results file of `shadelab compare` (" + e.what() +
                "); delete the folder to start over");
  }
}

SweepKind kindOf(const json& results, const fs::path& file) {
  const std::string name = results.at("settings").value("sweep", "shading");
  const auto kind = parseSweepKind(name);
  if (!kind) throw Error(file.string() + ": settings.sweep: unknown sweep '" + name + "'");
  return *kind;
}

const char* kCsvHeader = "key,subject,shading,model,material,interpolation,normals,backend,triangles,tessellation";
const char* kCsvCost =
    "mesh_bytes,ms,wall_ms,cpu_ms,vertex_invocations,fragment_invocations,triangles_drawn,pipeline_statistics";
const char* kRegionNames[] = {"all", "interior", "silhouette"};

std::string csvNumber(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string csvHeader(SweepKind kind) {
  std::string h = kCsvHeader;
  for (const std::string& a : sweepVariantAxes(kind)) h += "," + a;
  h += std::string(",") + kCsvCost;
  for (const std::string& m : sweepMeasureNames(kind)) h += "," + m;
  for (const char* r : kRegionNames)
    for (const char* m : {"pixels", "rmse", "psnr", "max_error", "ssim", "flip", "peak_reference", "peak_test",
                          "peak_error", "peak_shift"})
      h += std::string(",") + r + "_" + m;
  return h + ",image,error_image\n";
}

std::string csvLine(const CellResult& r) {
  const Cell& c = r.cell;
  std::ostringstream s;
  s << c.key() << ',' << c.subject << ',' << scene::toString(c.shading) << ',' << modelText(c.model) << ','
    << materialText(c.material) << ',' << (c.interpolation ? scene::toString(*c.interpolation) : "-") << ','
    << (c.normals ? scene::toString(*c.normals) : "-") << ',' << render::toString(c.backend) << ',' << c.triangles
    << ',' << c.tessellation;
  for (const auto& [axis, value] : c.variant) s << ',' << value;
  s << ',' << r.meshBytes << ',' << csvNumber(r.milliseconds) << ',' << csvNumber(r.wallMilliseconds) << ','
    << csvNumber(r.cpuMilliseconds) << ',' << r.vertexInvocations << ',' << r.fragmentInvocations << ','
    << r.trianglesDrawn << ',' << (r.hasPipelineStatistics ? 1 : 0);
  for (const auto& [name, value] : r.measures) s << ',' << csvNumber(value);
  for (const RegionMetrics* m : {&r.metrics.all, &r.metrics.interior, &r.metrics.silhouette})
    s << ',' << m->pixels << ',' << csvNumber(m->rmse) << ',' << csvNumber(m->psnr) << ',' << csvNumber(m->maxError)
      << ',' << csvNumber(m->ssim) << ',' << csvNumber(m->flip) << ',' << csvNumber(m->peakReference) << ','
      << csvNumber(m->peakTest) << ',' << csvNumber(m->peakError) << ',' << csvNumber(m->peakShift);
  s << ',' << r.image << ',' << r.errorImage << '\n';
  return s.str();
}

// The record of a sweep folder: results.json (the truth, rewritten atomically after every
// cell) and results.csv (appended; rebuilt from the JSON when a run starts).
class ResultsStore {
 public:
  ResultsStore(const fs::path& dir, const SweepConfig& config)
      : m_dir(dir), m_kind(config.kind), m_settings(settingsJson(config)), m_sweep(sweepJson(config)) {
    const fs::path file = dir / "results.json";
    if (fs::exists(file)) {
      const json j = readResultsJson(file);
      const json& old = j.at("settings");
      const SweepKind kind = kindOf(j, file);
      if (kind != config.kind)
        throw Error(file.string() + ": holds a " + std::string(toString(kind)) + " sweep (this one: " +
                        std::string(toString(config.kind)) + "); use another folder or delete it",
                    ErrorKind::Usage);
      if (shardText(old) != shardText(m_settings))
        throw Error(file.string() + ": holds " + shardText(old) + " of a sweep (this run: " + shardText(m_settings) +
                        "); use another folder or delete it",
                    ErrorKind::Usage);
      if (old.at("size") != m_settings.at("size") || old.at("samples") != m_settings.at("samples") ||
          old.value("light_samples", json()) != m_settings.value("light_samples", json()))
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
      if (old.value("exact", json()) != m_settings.value("exact", json()))
        throw Error(file.string() + ": holds a sweep whose exact images have other settings (" +
                        old.value("exact", json()).dump() + ", this one: " + m_settings.value("exact", json()).dump() +
                        "); use another folder or delete it",
                    ErrorKind::Usage);
      const json oldEnvironments = old.value("environments", json::object());
      for (const auto& [name, hash] : oldEnvironments.items()) {
        json& mine = m_settings["environments"];
        if (mine.contains(name) && mine[name] != hash)
          throw Error(file.string() + ": environment '" + name +
                          "' has changed since these results were made; use another folder or delete it",
                      ErrorKind::Usage);
        if (!mine.contains(name)) mine[name] = hash;
      }
      for (const json& c : j.at("cells")) {
        CellResult r = cellFromJson(c, file, kind);
        const std::string key = r.cell.key();
        if (m_byKey.emplace(key, m_cells.size()).second) m_cells.push_back(std::move(r));
      }
    }
    // The record names its sweep from the start: a shard with no cells (more shards than
    // cells) is a shard folder too.
    writeJson();
    std::string csv = csvHeader(config.kind);
    for (const CellResult& r : m_cells) csv += csvLine(r);
    writeFile(dir / "results.csv", csv);
  }

  const CellResult* find(const std::string& key) const {
    const auto it = m_byKey.find(key);
    return it == m_byKey.end() ? nullptr : &m_cells[it->second];
  }

  void add(const CellResult& r) {
    m_byKey[r.cell.key()] = m_cells.size();
    m_cells.push_back(r);
    writeJson();
    std::ofstream csv(m_dir / "results.csv", std::ios::app | std::ios::binary);
    csv << csvLine(r);
    csv.close();  // flushes; a full disk shows here
    if (!csv) throw Error("cannot append to '" + (m_dir / "results.csv").string() + "'");
  }

  // Sets every cell of `results` (replacing cells of the same key), then writes both files once.
  void replaceAll(const std::vector<CellResult>& results) {
    for (const CellResult& r : results) {
      const auto [it, added] = m_byKey.emplace(r.cell.key(), m_cells.size());
      if (added) m_cells.push_back(r);
      else m_cells[it->second] = r;
    }
    writeJson();
    std::string csv = csvHeader(m_kind);
    for (const CellResult& r : m_cells) csv += csvLine(r);
    writeFile(m_dir / "results.csv", csv);
  }

 private:
  void writeJson() const {
    json cells = json::array();
    for (const CellResult& c : m_cells) cells.push_back(cellJson(c));
    writeFile(m_dir / "results.json",
              json{{"format", kFormat}, {"settings", m_settings}, {"sweep", m_sweep}, {"cells", cells}}.dump(1) + "\n");
  }

  fs::path m_dir;
  SweepKind m_kind;
  json m_settings;
  json m_sweep;
  std::vector<CellResult> m_cells;
  std::map<std::string, std::size_t> m_byKey;
};

// The relative cost of a cell for the ETA: its triangles plus its samples.
double cellCost(const Cell& c, const SweepConfig& config) {
  return double(c.triangles) + double(config.size) * double(config.size) * double(config.samples);
}

}  // namespace

std::vector<CellResult> readResults(const fs::path& dir) {
  const fs::path file = dir / "results.json";
  if (!fs::exists(file)) return {};
  std::vector<CellResult> out;
  const json j = readResultsJson(file);
  const SweepKind kind = kindOf(j, file);
  for (const json& c : j.at("cells")) out.push_back(cellFromJson(c, file, kind));
  return out;
}

// ---- merging shards --------------------------------------------------------------------

MergedSweep mergeShards(const fs::path& out, const std::vector<fs::path>& shards) {
  const auto usage = [](const std::string& what) { return Error("compare --merge: " + what, ErrorKind::Usage); };
  if (shards.empty()) throw usage("no shard folders given");
  struct Shard {
    fs::path dir;
    SweepConfig config;
    std::vector<CellResult> results;
  };
  std::vector<Shard> read;
  for (const fs::path& dir : shards) {
    const fs::path file = dir / "results.json";
    if (!fs::exists(file)) throw usage("'" + dir.string() + "' holds no results.json: not a sweep folder");
    const json j = readResultsJson(file);
    if (!j.contains("sweep"))
      throw usage("'" + file.string() + "' does not record its sweep (made by an older shadelab); rerun the shard");
    Shard shard{dir, {}, {}};
    try {
      shard.config = sweepFromJson(j.at("sweep"), file);
    } catch (const json::exception& e) {
      throw Error(file.string() + ": sweep: " + e.what());
    }
    for (const json& c : j.at("cells")) shard.results.push_back(cellFromJson(c, file, shard.config.kind));
    read.push_back(std::move(shard));
  }

  const Shard& first = read.front();
  const int count = first.config.shardCount;
  const json identity = sweepIdentity(first.config);
  std::vector<const Shard*> byIndex(std::size_t(count), nullptr);
  std::set<std::string> renderers, machines;
  const auto shardName = [](const Shard& s) {
    return std::to_string(s.config.shardIndex + 1) + "/" + std::to_string(s.config.shardCount);
  };
  for (const Shard& shard : read) {
    if (shard.config.kind != first.config.kind)
      throw usage("'" + shard.dir.string() + "' holds a shard of a " + std::string(toString(shard.config.kind)) +
                  " sweep, '" + first.dir.string() + "' one of a " + std::string(toString(first.config.kind)) +
                  " sweep: only the shards of one sweep merge");
    if (const std::string d = identityDifference(sweepIdentity(shard.config), identity); !d.empty())
      throw usage("'" + shard.dir.string() + "' holds a shard of another sweep than '" + first.dir.string() + "' (" +
                  d + "): only the shards of one sweep merge");
    if (shard.config.shardCount != count)
      throw usage("'" + shard.dir.string() + "' holds shard " + shardName(shard) + ", '" + first.dir.string() +
                  "' shard " + shardName(first) + ": the shards of one sweep share their count");
    const Shard*& slot = byIndex[std::size_t(shard.config.shardIndex)];
    if (slot)
      throw usage("'" + slot->dir.string() + "' and '" + shard.dir.string() + "' both hold shard " + shardName(shard));
    slot = &shard;
    if (!shard.config.glRenderer.empty()) renderers.insert(shard.config.glRenderer);
    if (!shard.config.machine.empty()) machines.insert(shard.config.machine);
  }
  std::string missing;
  for (int i = 0; i < count; ++i)
    if (!byIndex[std::size_t(i)]) missing += (missing.empty() ? "" : ", ") + std::to_string(i + 1);
  if (!missing.empty()) throw usage("shard(s) " + missing + " of " + std::to_string(count) + " are missing");

  // Every cell of every shard finished, and nothing else.
  std::map<std::string, const CellResult*> done;
  for (const Shard& shard : read) {
    std::map<std::string, const CellResult*> own;
    for (const CellResult& r : shard.results) own[r.cell.key()] = &r;
    std::size_t expected = 0, finished = 0;
    for (const Cell& c : enumerateCells(shard.config)) {
      ++expected;
      const auto it = own.find(c.key());
      if (it == own.end()) continue;
      ++finished;
      done[c.key()] = it->second;
    }
    if (finished < expected) {
      const std::string k = shardName(shard);
      throw usage("shard " + k + " in '" + shard.dir.string() + "' is incomplete (" + std::to_string(finished) +
                  " of " + std::to_string(expected) + " cells): run `" + shard.config.commandLine + " -o " +
                  shard.dir.string() + " --shard " + k + "` again to finish it");
    }
  }

  MergedSweep merged;
  merged.config = first.config;
  merged.config.shardIndex = 0;
  merged.config.shardCount = 1;
  const auto joinedSet = [](const std::set<std::string>& values) {
    std::string s;
    for (const std::string& v : values) s += (s.empty() ? "" : "; ") + v;
    return s;
  };
  merged.config.glRenderer = joinedSet(renderers);
  merged.config.machine = joinedSet(machines);
  for (const Cell& c : enumerateCells(merged.config)) merged.results.push_back(*done.at(c.key()));

  std::error_code ec;
  fs::create_directories(out / "images", ec);
  if (ec) throw Error("cannot create '" + (out / "images").string() + "': " + ec.message(), ErrorKind::Usage);
  ResultsStore store(out, merged.config);  // refuses a folder of another sweep
  // Images by name: the cells' from their shards, the references (the same in every shard
  // that needed them: the exact renderer is deterministic) from each in turn.
  for (const Shard& shard : read) {
    if (!fs::is_directory(shard.dir / "images")) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(shard.dir / "images")) {
      if (!e.is_regular_file()) continue;
      writeFileAtomically(out / "images" / e.path().filename(), [&](const fs::path& tmp) {
        if (!fs::copy_file(e.path(), tmp, ec) || ec)
          throw Error("cannot copy '" + e.path().string() + "': " + ec.message());
      });
    }
  }
  store.replaceAll(merged.results);
  return merged;
}

// ---- running ---------------------------------------------------------------------------

SweepOutcome runSweep(const SweepConfig& config, const fs::path& dir, const SweepCallbacks& callbacks) {
  validateSweep(config);
  loadSweepEnvironments(config);
  std::unique_ptr<SweepPlan> plan = makePlan(config, dir);
  const std::vector<CellGroup> groups = shardGroups(*plan, config);
  std::error_code ec;
  fs::create_directories(dir / "images", ec);
  if (ec) throw Error("cannot create '" + (dir / "images").string() + "': " + ec.message(), ErrorKind::Usage);
  ResultsStore store(dir, config);

  SweepOutcome outcome;
  double remainingCost = 0.0;
  for (const CellGroup& g : groups)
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

  for (const CellGroup& g : groups) {
    if (outcome.interrupted) break;
    const bool pending =
        std::any_of(g.cells.begin(), g.cells.end(), [&](const Cell& c) { return !store.find(c.key()); });
    if (!pending) continue;
    plan->beginGroup(g);
    for (const Cell& cell : g.cells) {
      if (store.find(cell.key())) continue;
      if (stop()) {
        outcome.interrupted = true;
        break;
      }
      store.add(plan->runCell(cell));
      ++outcome.computed;
      doneCost += cellCost(cell, config);
      progress.done = outcome.skipped + outcome.computed;
      progress.elapsedSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      progress.etaSeconds = progress.elapsedSeconds * (remainingCost - doneCost) / doneCost;
      progress.last = store.find(cell.key());
      if (callbacks.progress) callbacks.progress(progress);
    }
  }
  for (const CellGroup& g : groups)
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
