#include <shadelab/app/compare_command.h>

#include <shadelab/app/scene_input.h>
#include <shadelab/core/error.h>
#include <shadelab/import/model_library.h>
#include <shadelab/lab/environment_sweep.h>
#include <shadelab/lab/normal_sweep.h>
#include <shadelab/lab/report.h>
#include <shadelab/lab/sweep.h>
#include <shadelab/render/gl/context_egl.h>

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <thread>
#include <tuple>

namespace shadelab::app {

namespace fs = std::filesystem;

namespace {

struct CompareFlags {
  std::string sweep = "shading";
  std::vector<std::string> scenes;
  std::string output;
  std::vector<std::string> shadings, models, materials, interpolations, backends, normals;
  int tessellation = 0;
  std::uint64_t minTriangles = 0, maxTriangles = 0;
  std::vector<std::string> filters, biases;
  std::vector<int> mapSizes, lights;
  std::vector<float> creases;
  std::vector<float> roughness, metallic;  // environment
  std::vector<std::string> environments, irradiance;
  int exactSamples = 0;
  float noise = 0.5f;
  int lightSamples = 16;
  int size = 256;
  int samples = 1;
  int repeats = 3;
  int threads = 0;
  std::string eglPlatform = "auto";
  std::string shard;               // "K/N"; empty: the whole sweep
  std::vector<std::string> merge;  // OUT DIR...
  // The options whose defaults depend on the sweep, to tell given from default.
  std::map<std::string, CLI::Option*> options;
  bool given(const std::string& name) const { return options.at(name)->count() > 0; }
};

// "K/N" with 1 <= K <= N as the 0-based index and the count.
std::pair<int, int> parseShard(const std::string& text) {
  int k = 0, n = 0;
  char slash = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &k, &slash, &n, &rest) != 3 || slash != '/' || k < 1 || n < 1 || k > n)
    throw Error("--shard: expected K/N with 1 <= K <= N, got '" + text + "'", ErrorKind::Usage);
  return {k - 1, n};
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ",") + x;
  return s;
}

template <typename T>
std::string joinedNumbers(const std::vector<T>& v) {
  std::ostringstream s;
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
  return s.str();
}

template <typename T, typename Parse>
std::vector<T> parseList(const std::vector<std::string>& values, const char* flag, Parse parse,
                         const std::string& valid) {
  std::vector<T> out;
  for (const std::string& v : values) {
    const auto parsed = parse(v);
    if (!parsed) throw Error(std::string(flag) + ": unknown '" + v + "'; expected " + valid, ErrorKind::Usage);
    out.push_back(*parsed);
  }
  return out;
}

// The command that makes the sweep, with every setting it used but its -o and --shard (the
// report and the merge add the folder they are about).
std::string sweepCommand(const std::vector<std::string>& scenes, const lab::SweepConfig& c) {
  std::ostringstream s;
  s << "shadelab compare --sweep " << lab::toString(c.kind);
  for (const std::string& scene : scenes) s << " " << scene;
  std::vector<std::string> shadings, models, interpolations, normals, backends;
  for (scene::Shading x : c.shadings) shadings.emplace_back(scene::toString(x));
  for (int x : c.models) models.emplace_back(shading::modelName(x));
  for (scene::Interpolation x : c.interpolations) interpolations.emplace_back(scene::toString(x));
  for (scene::NormalMode x : c.normals) normals.emplace_back(scene::toString(x));
  for (render::BackendKind x : c.backends) backends.emplace_back(render::toString(x));
  s << " --shading " << joined(shadings);
  if (!models.empty()) s << " --models " << joined(models);
  if (!c.materials.empty()) s << " --materials " << joined(c.materials);
  s << " --interpolation " << joined(interpolations) << " --normals " << joined(normals) << " --backends "
    << joined(backends) << " --tessellation " << c.tessellationLevels << " --min-triangles " << c.minTriangles
    << " --max-triangles " << c.maxTriangles;
  if (c.kind == lab::SweepKind::Shadows)
    s << " --filters " << joined(c.shadowFilters) << " --map-sizes " << joinedNumbers(c.shadowMapSizes) << " --biases "
      << joined(c.shadowBiases) << " --light-samples " << c.shadowLightSamples;
  if (c.kind == lab::SweepKind::Lights) s << " --lights " << joinedNumbers(c.lightCounts);
  if (c.kind == lab::SweepKind::Normals) s << " --crease " << joinedNumbers(c.creaseAngles);
  if (c.kind == lab::SweepKind::Environment)
    s << " --roughness " << joinedNumbers(c.environmentRoughness) << " --metallic "
      << joinedNumbers(c.environmentMetallic) << " --environments " << joined(c.environments) << " --irradiance "
      << joined(c.irradiance) << " --exact-samples " << c.exactSamples << " --noise " << c.exactNoise;
  s << " --size " << c.size << " --samples " << c.samples << " --repeats " << c.timingRepeats;
  return s.str();
}

lab::SweepConfig configFrom(const CompareFlags& f) {
  const auto kind = lab::parseSweepKind(f.sweep);
  if (!kind)
    throw Error("--sweep: unknown '" + f.sweep + "'; expected shading, shadows, lights, normals or environment",
                ErrorKind::Usage);
  lab::SweepConfig c = lab::defaultSweep(*kind);
  const auto only = [&](const char* flag, lab::SweepKind k) {
    if (f.given(flag) && c.kind != k)
      throw Error(std::string(flag) + ": only for --sweep " + std::string(lab::toString(k)), ErrorKind::Usage);
  };
  only("--filters", lab::SweepKind::Shadows);
  only("--map-sizes", lab::SweepKind::Shadows);
  only("--biases", lab::SweepKind::Shadows);
  only("--light-samples", lab::SweepKind::Shadows);
  only("--lights", lab::SweepKind::Lights);
  only("--crease", lab::SweepKind::Normals);
  for (const char* flag : {"--roughness", "--metallic", "--environments", "--irradiance", "--exact-samples", "--noise"})
    only(flag, lab::SweepKind::Environment);
  if (!f.scenes.empty()) {
    // The environment sweep's chart is a built-in subject by name only.
    const std::vector<lab::Subject> builtIn =
        c.kind == lab::SweepKind::Environment ? lab::environmentSubjects() : c.subjects;
    c.subjects.clear();
    for (const std::string& path : f.scenes) {
      // A built-in subject of the sweep by its name ("sphere", "cube", ...), unless a file of
      // that name is there; a folder of that name (say the last run's `-o chart`) is not one.
      const auto named =
          std::find_if(builtIn.begin(), builtIn.end(), [&](const lab::Subject& s) { return s.name == path; });
      if (named != builtIn.end() && !fs::is_regular_file(path)) {
        c.subjects.push_back(*named);
        continue;
      }
      if (import::isModelFile(path)) {
        if (c.kind != lab::SweepKind::Normals)
          throw Error("'" + path +
                          "': a mesh file has no exact surface to compare with; only --sweep normals measures "
                          "meshes (against their finest tessellation)",
                      ErrorKind::Usage);
        c.subjects.push_back(lab::meshSubject(path));
        continue;
      }
      const std::string name = fs::path(path).stem().string();
      c.subjects.push_back({name.empty() ? "scene" : name, loadSceneInput(path), {}, nullptr});
    }
  }
  if (f.given("--shading"))
    c.shadings = parseList<scene::Shading>(
        f.shadings, "--shading",
        [](const std::string& s) {
          const auto v = scene::parseShading(s);
          return v && *v != scene::Shading::Exact ? v : std::nullopt;
        },
        "flat, gouraud or phong");
  if (f.given("--models"))
    c.models = parseList<int>(
        f.models, "--models", [](const std::string& s) { return shading::parseModel(s); },
        "lambert, phong, blinn-phong, blinn-phong-normalized, cook-torrance, ward, "
        "ashikhmin-shirley, kajiya-kay or oren-nayar");
  if (f.given("--materials")) c.materials = f.materials;
  if (f.given("--interpolation"))
    c.interpolations = parseList<scene::Interpolation>(
        f.interpolations, "--interpolation", [](const std::string& s) { return scene::parseInterpolation(s); },
        "perspective or screen");
  if (f.given("--backends"))
    c.backends = parseList<render::BackendKind>(
        f.backends, "--backends", [](const std::string& s) { return render::parseBackend(s); }, "gl or cpu");
  if (f.given("--normals"))
    c.normals = parseList<scene::NormalMode>(
        f.normals, "--normals",
        [](const std::string& s) {
          const auto v = scene::parseNormalMode(s);
          return v && *v != scene::NormalMode::Face ? v : std::nullopt;
        },
        "analytic, mean, area or angle");
  if (f.given("--tessellation")) c.tessellationLevels = f.tessellation;
  if (f.given("--min-triangles")) c.minTriangles = f.minTriangles;
  if (f.given("--max-triangles")) c.maxTriangles = f.maxTriangles;
  if (f.given("--filters")) c.shadowFilters = f.filters;
  if (f.given("--map-sizes")) c.shadowMapSizes = f.mapSizes;
  if (f.given("--biases")) c.shadowBiases = f.biases;
  if (f.given("--light-samples")) c.shadowLightSamples = f.lightSamples;
  if (f.given("--lights")) c.lightCounts = f.lights;
  if (f.given("--crease")) c.creaseAngles = f.creases;
  if (f.given("--roughness")) c.environmentRoughness = f.roughness;
  if (f.given("--metallic")) c.environmentMetallic = f.metallic;
  if (f.given("--environments")) c.environments = f.environments;
  if (f.given("--irradiance")) c.irradiance = f.irradiance;
  if (f.given("--exact-samples")) c.exactSamples = f.exactSamples;
  if (f.given("--noise")) c.exactNoise = f.noise;
  c.size = f.size;
  c.samples = f.samples;
  c.timingRepeats = f.repeats;
  c.threads = f.threads;
  c.eglPlatform = f.eglPlatform;
  if (!f.shard.empty()) std::tie(c.shardIndex, c.shardCount) = parseShard(f.shard);
  c.commandLine = sweepCommand(f.scenes, c);
  lab::validateSweep(c);
  return c;
}

// "Intel(R) Xeon(R) ... , 2 threads": the CPU model from /proc/cpuinfo where there is one.
std::string machineDescription() {
  std::ifstream in("/proc/cpuinfo");
  std::string model;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      const std::size_t colon = line.find(':');
      if (colon != std::string::npos) model = line.substr(colon + 2);
      break;
    }
  const unsigned threads = std::thread::hardware_concurrency();
  return (model.empty() ? "unknown CPU" : model) + ", " + std::to_string(threads) + " hardware thread" +
         (threads == 1 ? "" : "s");
}

std::string duration(double seconds) {
  if (!(seconds >= 0.0)) return "--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%lds", s);
  return buf;
}

// A progress bar redrawn in place on a terminal; one line per cell otherwise (logs, CI).
class Progress {
 public:
  explicit Progress(const lab::SweepConfig& config) : m_config(config), m_tty(isatty(fileno(stderr)) != 0) {}
  ~Progress() {
    if (m_drawn) std::fputc('\n', stderr);
  }

  void operator()(const lab::SweepProgress& p) {
    if (!p.last) {
      std::fprintf(stderr, "compare: %zu cells, %zu finished before%s\n", p.total, p.skipped,
                   p.skipped == p.total ? ": nothing to do" : "");
      return;
    }
    const lab::Cell& c = p.last->cell;
    const std::string what = c.subject + " " + lab::algorithmLabel(c, m_config) + " " +
                             std::string(render::toString(c.backend)) + " " + std::to_string(c.triangles) + " tris";
    char psnr[32];
    std::snprintf(psnr, sizeof psnr, std::isfinite(p.last->metrics.all.psnr) ? "%.1f dB" : "exact",
                  p.last->metrics.all.psnr);
    if (!m_tty) {
      std::fprintf(stderr, "[%zu/%zu] %s: %s, %.2f ms, ETA %s\n", p.done, p.total, what.c_str(), psnr,
                   p.last->milliseconds, duration(p.etaSeconds).c_str());
      return;
    }
    constexpr int kWidth = 30;
    const int filled = int(double(kWidth) * double(p.done) / double(std::max<std::size_t>(1, p.total)));
    std::string bar(std::size_t(filled), '#');
    bar.resize(kWidth, '.');
    std::string line = "[" + bar + "] " + std::to_string(p.done) + "/" + std::to_string(p.total) + "  ETA " +
                       duration(p.etaSeconds) + "  " + what + ": " + psnr;
    if (line.size() > 118) line.resize(118);
    std::fprintf(stderr, "\r%-118s", line.c_str());
    std::fflush(stderr);
    m_drawn = true;
  }

 private:
  const lab::SweepConfig& m_config;
  bool m_tty;
  bool m_drawn = false;
};

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

// `compare --merge OUT DIR...`: the shards' folders joined into OUT and its report.
void mergeCommand(const std::vector<std::string>& args) {
  const fs::path out = args.front();
  const std::vector<fs::path> shards(args.begin() + 1, args.end());
  const lab::MergedSweep merged = lab::mergeShards(out, shards);
  lab::ReportInfo info;
  info.commandLine = merged.config.commandLine + " -o " + out.string();
  info.glRenderer = merged.config.glRenderer;
  info.machine = merged.config.machine;
  info.date = utcNow();
  lab::writeReport(out, merged.config, merged.results, info);
  std::fputs(lab::summaryTable(merged.config, merged.results, info).c_str(), stdout);
  std::fflush(stdout);
  std::fprintf(stderr, "shadelab: wrote %s (%zu cells from %zu shards)\n", (out / "index.html").c_str(),
               merged.results.size(), shards.size());
}

}  // namespace

void addCompareCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "compare",
      "Measure real-time approximations against their exact references (--sweep shading, shadows, lights, "
      "normals or environment); write a report folder (index.html, report.md, results.csv, results.json)");
  auto f = std::make_shared<CompareFlags>();
  cmd->add_option(
         "--sweep", f->sweep,
         "What to sweep: shading (flat/gouraud/phong x models x tessellation, the default), "
         "shadows (filters x map sizes x bias), lights (1 to 64 lights), normals (weighting x "
         "crease angle, also on meshes from files), environment (image-based light's real-time approximation x "
         "roughness x metallic x environment against Monte Carlo; subject `chart`: the 12-sphere "
         "accuracy chart)")
      ->check(CLI::IsMember({"shading", "shadows", "lights", "normals", "environment"}))
      ->capture_default_str();
  cmd->add_option(
      "scenes", f->scenes,
      "Scene files (.json) of analytic primitives; for --sweep normals also mesh files (.obj, .gltf, .glb); "
      "or the names of the sweep's own subjects (sphere, cube; normals: cylinder too). Omitted: the "
      "sweep's own subjects (docs/lab.md)");
  auto* output = cmd->add_option("-o,--output", f->output, "Report folder (created; a rerun into it resumes)");
  const auto sweepDefault = [&](const std::string& name, CLI::Option* o) { f->options[name] = o; };
  sweepDefault("--shading", cmd->add_option("--shading", f->shadings,
                                            "Shading frequencies: flat, gouraud, phong (default: per sweep)")
                                ->delimiter(','));
  sweepDefault("--models", cmd->add_option("--models", f->models,
                                           "Reflection models (see `shadelab render --help`; default: per sweep)")
                               ->delimiter(','));
  sweepDefault("--materials", cmd->add_option("--materials", f->materials,
                                              "Materials (scene materials or presets); default: each object's own")
                                  ->delimiter(','));
  sweepDefault("--interpolation",
               cmd->add_option("--interpolation", f->interpolations, "perspective, screen (default perspective)")
                   ->delimiter(','));
  sweepDefault("--normals", cmd->add_option("--normals", f->normals,
                                            "Vertex normals: analytic, mean, area, angle (default: per sweep)")
                                ->delimiter(','));
  sweepDefault("--backends",
               cmd->add_option("--backends", f->backends, "gl, cpu (default: both; normals: cpu)")->delimiter(','));
  sweepDefault("--tessellation", cmd->add_option("--tessellation", f->tessellation,
                                                 "Tessellation levels, geometrically spaced (default: per sweep)"));
  sweepDefault("--min-triangles", cmd->add_option("--min-triangles", f->minTriangles,
                                                  "Triangles at the coarsest level (default: per sweep)"));
  sweepDefault("--max-triangles", cmd->add_option("--max-triangles", f->maxTriangles,
                                                  "Triangles at the finest level (default: per sweep)"));
  sweepDefault("--filters", cmd->add_option("--filters", f->filters,
                                            "shadows: hard, pcf<N> (N odd), pcss (default hard,pcf3,pcf7,pcss)")
                                ->delimiter(','));
  sweepDefault("--map-sizes",
               cmd->add_option("--map-sizes", f->mapSizes, "shadows: texels per side (default 256,512,1024,2048)")
                   ->delimiter(','));
  sweepDefault("--biases",
               cmd->add_option("--biases", f->biases, "shadows: none, constant, default, large (default: all four)")
                   ->delimiter(','));
  sweepDefault("--light-samples", cmd->add_option("--light-samples", f->lightSamples,
                                                  "shadows: the exact shadow casts this squared rays to the area light")
                                      ->capture_default_str());
  sweepDefault(
      "--lights",
      cmd->add_option("--lights", f->lights, "lights: light counts (default 1,2,4,8,16,32,64)")->delimiter(','));
  sweepDefault(
      "--crease",
      cmd->add_option("--crease", f->creases, "normals: crease angles in degrees (default 180,60,30)")->delimiter(','));
  sweepDefault("--roughness", cmd->add_option("--roughness", f->roughness,
                                              "environment: roughness of the materials (default 0.05,0.3,0.6,1)")
                                  ->delimiter(','));
  sweepDefault("--metallic",
               cmd->add_option("--metallic", f->metallic, "environment: cook-torrance's metallic (default 0,1)")
                   ->delimiter(','));
  sweepDefault("--environments",
               cmd->add_option("--environments", f->environments,
                               "environment: presets (uniform, studio) or .hdr/.exr files (default studio)")
                   ->delimiter(','));
  sweepDefault("--irradiance", cmd->add_option("--irradiance", f->irradiance,
                                               "environment: diffuse light from the map's irradiance level (map) or "
                                               "spherical harmonics (sh); default map,sh")
                                   ->delimiter(','));
  sweepDefault("--exact-samples",
               cmd->add_option("--exact-samples", f->exactSamples,
                               "environment: Monte Carlo samples per pixel of the exact image (0: until --noise)")
                   ->capture_default_str());
  sweepDefault("--noise", cmd->add_option("--noise", f->noise,
                                          "environment: the exact image's standard error target, 1/255 after encoding")
                              ->capture_default_str());
  cmd->add_option("--size", f->size, "Longer image side in pixels")->capture_default_str();
  cmd->add_option("--samples", f->samples, "MSAA samples per pixel (1, 2, 4, 8), also of the reference")
      ->capture_default_str();
  cmd->add_option("--repeats", f->repeats, "Timed frames per cell after the first (median reported)")
      ->capture_default_str();
  cmd->add_option("--threads", f->threads, "CPU backend and exact renderer threads (0: all; at most 256)")
      ->check(CLI::Range(0, render::kMaxThreads));
  cmd->add_option("--egl-platform", f->eglPlatform, "EGL platform: auto, device or surfaceless")
      ->check(CLI::IsMember({"auto", "device", "surfaceless"}))
      ->capture_default_str();
  cmd->add_option(
      "--shard", f->shard,
      "K/N: compute every N-th cell, starting at the K-th, into -o's folder; join the N folders with --merge");
  auto* merge = cmd->add_option("--merge", f->merge,
                                "OUT DIR...: join the folders of shards 1..N of one sweep into the report folder OUT")
                    ->expected(2, 1 << 20)
                    ->excludes(output);
  cmd->callback([cmd, f, merge] {
    if (merge->count() > 0) {
      for (const CLI::Option* o : cmd->get_options())
        if (o != merge && o->count() > 0 && o->get_name() != "--help")
          throw Error("compare --merge: takes the shards' settings, not " + o->get_name(), ErrorKind::Usage);
      mergeCommand(f->merge);
      return;
    }
    if (f->output.empty()) throw Error("compare: -o OUT is required (or --merge OUT SHARD_DIR...)", ErrorKind::Usage);
    lab::SweepConfig config = configFrom(*f);
    const fs::path dir = f->output;
    lab::ReportInfo info;
    info.commandLine = config.commandLine + " -o " + f->output;
    info.machine = machineDescription();
    config.machine = info.machine;
    if (std::find(config.backends.begin(), config.backends.end(), render::BackendKind::Gl) != config.backends.end())
      info.glRenderer =
          render::gl::HeadlessContext::create(config.eglPlatform)->info().glRenderer;  // fails early without GL
    config.glRenderer = info.glRenderer;
    lab::SweepOutcome outcome;
    {
      lab::InterruptGuard guard;
      Progress progress(config);
      lab::SweepCallbacks callbacks;
      callbacks.progress = [&](const lab::SweepProgress& p) { progress(p); };
      callbacks.stopRequested = [&] { return guard.interrupted(); };
      outcome = lab::runSweep(config, dir, callbacks);
    }
    info.date = utcNow();
    info.complete = !outcome.interrupted;
    const bool shard = config.shardCount > 1;  // a shard's report is the merged one
    if (!outcome.results.empty() && !shard) {
      lab::writeReport(dir, config, outcome.results, info);
      std::fputs(lab::summaryTable(config, outcome.results, info).c_str(), stdout);
    }
    std::fflush(stdout);
    if (outcome.interrupted) {
      std::fprintf(stderr, "interrupted: %zu of %zu cells done, rerun to resume\n", outcome.skipped + outcome.computed,
                   outcome.total);
      std::fflush(stderr);
      std::exit(130);  // 128 + SIGINT, as a shell reports a process ended by Ctrl-C
    }
    if (shard)
      std::fprintf(stderr,
                   "shadelab: shard %d/%d done in %s (%zu cells, %zu computed now); when every shard is, "
                   "`shadelab compare --merge OUT SHARD_DIR...` writes the report\n",
                   config.shardIndex + 1, config.shardCount, dir.c_str(), outcome.total, outcome.computed);
    else
      std::fprintf(stderr, "shadelab: wrote %s (%zu cells, %zu computed now)\n", (dir / "index.html").c_str(),
                   outcome.total, outcome.computed);
  });
}

}  // namespace shadelab::app
