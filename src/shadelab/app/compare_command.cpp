#include <shadelab/app/compare_command.h>

#include <shadelab/app/scene_input.h>
#include <shadelab/core/error.h>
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
#include <memory>
#include <sstream>
#include <tuple>

namespace shadelab::app {

namespace fs = std::filesystem;

namespace {

struct CompareFlags {
  std::string scene;
  std::string output;
  std::vector<std::string> shadings{"flat", "gouraud", "phong"};
  std::vector<std::string> models{"phong", "blinn-phong"};
  std::vector<std::string> materials;
  std::vector<std::string> interpolations{"perspective"};
  std::vector<std::string> backends{"gl", "cpu"};
  std::vector<std::string> normals{"analytic"};
  int tessellation = 8;
  std::uint64_t minTriangles = 20;
  std::uint64_t maxTriangles = 2'000'000;
  int size = 256;
  int samples = 1;
  int repeats = 3;
  int threads = 0;
  std::string eglPlatform = "auto";
  std::string shard;               // "K/N"; empty: the whole sweep
  std::vector<std::string> merge;  // OUT DIR...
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

template <typename T, typename Parse>
std::vector<T> parseList(const std::vector<std::string>& values, const char* flag, Parse parse, const std::string& valid) {
  std::vector<T> out;
  for (const std::string& v : values) {
    const auto parsed = parse(v);
    if (!parsed) throw Error(std::string(flag) + ": unknown '" + v + "'; expected " + valid, ErrorKind::Usage);
    out.push_back(*parsed);
  }
  return out;
}

// The command that makes the sweep, without its -o and --shard (the report and the merge
// add the folder they are about).
std::string sweepCommand(const CompareFlags& f) {
  std::ostringstream s;
  s << "shadelab compare";
  if (!f.scene.empty()) s << " " << f.scene;
  s << " --shading " << joined(f.shadings) << " --models " << joined(f.models);
  if (!f.materials.empty()) s << " --materials " << joined(f.materials);
  s << " --interpolation " << joined(f.interpolations) << " --normals " << joined(f.normals) << " --backends "
    << joined(f.backends) << " --tessellation " << f.tessellation << " --min-triangles " << f.minTriangles
    << " --max-triangles " << f.maxTriangles << " --size " << f.size << " --samples " << f.samples << " --repeats "
    << f.repeats;
  return s.str();
}

lab::SweepConfig configFrom(const CompareFlags& f) {
  lab::SweepConfig c;
  if (f.scene.empty()) {
    c.subjects = lab::defaultSubjects();
  } else {
    std::string name = fs::path(f.scene).stem().string();
    c.subjects = {{name.empty() ? "scene" : name, loadSceneInput(f.scene)}};
  }
  c.shadings = parseList<scene::Shading>(f.shadings, "--shading", [](const std::string& s) {
    const auto v = scene::parseShading(s);
    return v && *v != scene::Shading::Exact ? v : std::nullopt;
  }, "flat, gouraud or phong");
  c.models = parseList<int>(f.models, "--models", [](const std::string& s) { return shading::parseModel(s); },
                            "lambert, phong, blinn-phong, blinn-phong-normalized, cook-torrance, ward, "
                            "ashikhmin-shirley, kajiya-kay or oren-nayar");
  c.materials = f.materials;
  c.interpolations = parseList<scene::Interpolation>(f.interpolations, "--interpolation",
                                                     [](const std::string& s) { return scene::parseInterpolation(s); },
                                                     "perspective or screen");
  c.backends = parseList<render::BackendKind>(f.backends, "--backends",
                                              [](const std::string& s) { return render::parseBackend(s); }, "gl or cpu");
  c.normals = parseList<scene::NormalMode>(f.normals, "--normals", [](const std::string& s) {
    const auto v = scene::parseNormalMode(s);
    return v && *v != scene::NormalMode::Face ? v : std::nullopt;
  }, "analytic, mean, area or angle");
  c.tessellationLevels = f.tessellation;
  c.minTriangles = f.minTriangles;
  c.maxTriangles = f.maxTriangles;
  c.size = f.size;
  c.samples = f.samples;
  c.timingRepeats = f.repeats;
  c.threads = f.threads;
  c.eglPlatform = f.eglPlatform;
  if (!f.shard.empty()) std::tie(c.shardIndex, c.shardCount) = parseShard(f.shard);
  c.commandLine = sweepCommand(f);
  lab::validateSweep(c);
  return c;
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
  info.date = utcNow();
  lab::writeReport(out, merged.config, merged.results, info);
  std::fputs(lab::summaryTable(merged.config, merged.results).c_str(), stdout);
  std::fflush(stdout);
  std::fprintf(stderr, "shadelab: wrote %s (%zu cells from %zu shards)\n", (out / "index.html").c_str(),
               merged.results.size(), shards.size());
}

}  // namespace

void addCompareCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "compare",
      "Sweep shading x model x tessellation x material x interpolation x normals x backend against the exact "
      "ray-cast ground truth; write a report folder (index.html, results.csv, results.json)");
  auto f = std::make_shared<CompareFlags>();
  cmd->add_option("scene", f->scene,
                  "Scene file (.json) of analytic primitives; omitted: the thesis's sphere and cube, swept apart");
  auto* output = cmd->add_option("-o,--output", f->output, "Report folder (created; a rerun into it resumes)");
  cmd->add_option("--shading", f->shadings, "Shading frequencies: flat, gouraud, phong")->delimiter(',')->capture_default_str();
  cmd->add_option("--models", f->models, "Reflection models (see `shadelab render --help`)")->delimiter(',')->capture_default_str();
  cmd->add_option("--materials", f->materials, "Materials (scene materials or presets); default: each object's own")
      ->delimiter(',');
  cmd->add_option("--interpolation", f->interpolations, "perspective, screen")->delimiter(',')->capture_default_str();
  cmd->add_option("--normals", f->normals, "Vertex normals: analytic, mean, area, angle")->delimiter(',')->capture_default_str();
  cmd->add_option("--backends", f->backends, "gl, cpu")->delimiter(',')->capture_default_str();
  cmd->add_option("--tessellation", f->tessellation, "Tessellation levels, geometrically spaced")->capture_default_str();
  cmd->add_option("--min-triangles", f->minTriangles, "Triangles at the coarsest level")->capture_default_str();
  cmd->add_option("--max-triangles", f->maxTriangles, "Triangles at the finest level")->capture_default_str();
  cmd->add_option("--size", f->size, "Longer image side in pixels")->capture_default_str();
  cmd->add_option("--samples", f->samples, "MSAA samples per pixel (1, 2, 4, 8), also of the reference")->capture_default_str();
  cmd->add_option("--repeats", f->repeats, "Timed frames per cell after the first (median reported)")->capture_default_str();
  cmd->add_option("--threads", f->threads, "CPU backend and exact renderer threads (0: all; at most 256)")
      ->check(CLI::Range(0, render::kMaxThreads));
  cmd->add_option("--egl-platform", f->eglPlatform, "EGL platform: auto, device or surfaceless")
      ->check(CLI::IsMember({"auto", "device", "surfaceless"}))
      ->capture_default_str();
  cmd->add_option("--shard", f->shard,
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
    if (std::find(config.backends.begin(), config.backends.end(), render::BackendKind::Gl) != config.backends.end())
      info.glRenderer = render::gl::HeadlessContext::create(config.eglPlatform)->info().glRenderer;  // fails early without GL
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
      std::fputs(lab::summaryTable(config, outcome.results).c_str(), stdout);
    }
    std::fflush(stdout);
    if (outcome.interrupted) {
      std::fprintf(stderr, "interrupted: %zu of %zu cells done, rerun to resume\n", outcome.skipped + outcome.computed,
                   outcome.total);
      std::fflush(stderr);
      std::exit(130);  // 128 + SIGINT, as a shell reports a process ended by Ctrl-C
    }
    if (shard)
      std::fprintf(stderr, "shadelab: shard %d/%d done in %s (%zu cells, %zu computed now); when every shard is, "
                           "`shadelab compare --merge OUT SHARD_DIR...` writes the report\n",
                   config.shardIndex + 1, config.shardCount, dir.c_str(), outcome.total, outcome.computed);
    else
      std::fprintf(stderr, "shadelab: wrote %s (%zu cells, %zu computed now)\n", (dir / "index.html").c_str(),
                   outcome.total, outcome.computed);
  });
}

}  // namespace shadelab::app
