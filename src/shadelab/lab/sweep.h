// The experiment runner behind `shadelab compare`: a sweep over shading frequency x
// reflection model x tessellation x material x interpolation x vertex normals x backend,
// each render measured against the exact ground truth (exact.h) with the metrics of
// metrics.h and timed. Resumable: every finished cell is saved at once (results.json
// rewritten atomically, a line appended to results.csv, its images written), cells are
// keyed by their parameters, and a rerun into the same folder skips the finished ones.
#pragma once

#include <shadelab/lab/metrics.h>
#include <shadelab/render/backend.h>
#include <shadelab/scene/scene.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace shadelab::lab {

// One scene of the sweep, under a short name used in keys, labels and file names.
struct Subject {
  std::string name;
  scene::Scene scene;
};

// The thesis's two objects, each in its own 512x512 scene (scene::sphereScene(),
// scene::cubeScene()): "sphere" and "cube". Metrics need one object per image to be read
// per object, so the default figure's two objects are swept apart.
std::vector<Subject> defaultSubjects();

struct SweepConfig {
  std::vector<Subject> subjects;
  std::vector<scene::Shading> shadings{scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong};
  std::vector<int> models{shading::MODEL_PHONG, shading::MODEL_BLINN_PHONG};  // empty: each material's own
  std::vector<std::string> materials;  // scene materials or presets; empty: each object's own
  std::vector<scene::Interpolation> interpolations{scene::Interpolation::Perspective};
  std::vector<scene::NormalMode> normals{scene::NormalMode::Analytic};
  std::vector<render::BackendKind> backends{render::BackendKind::Gl, render::BackendKind::Cpu};
  int tessellationLevels = 8;
  std::uint64_t minTriangles = 20;
  std::uint64_t maxTriangles = 2'000'000;
  int size = 256;     // the longer image side; the subject's aspect ratio is kept
  int samples = 1;    // MSAA samples per pixel, of the renders and of the reference
  int threads = 0;    // CPU backend and exact renderer (0: all hardware threads)
  int timingRepeats = 3;  // timed frames per cell after the first (median reported)
  std::string eglPlatform = "auto";
  // A shard computes the cells whose index in enumerateCells() order is shardIndex modulo
  // shardCount, into a folder of its own; mergeShards() joins the folders (docs/lab.md,
  // "Sweeps across machines"). Interleaving gives every shard a like mix of cheap and costly
  // cells.
  int shardIndex = 0;  // 0-based
  int shardCount = 1;
  // How the sweep was asked for and the GL backend's GL_RENDERER, recorded in results.json
  // for the report of merged shards; neither is part of what makes two sweeps the same.
  std::string commandLine;
  std::string glRenderer;
};

// Throws Error(Usage) for an empty axis, a level count outside [1, 64], min > max
// triangles, size outside [16, 4096], samples other than 1, 2, 4, 8, repeats < 0, two
// subjects of one name, or a shard index outside [0, shardCount).
void validateSweep(const SweepConfig& config);

// Tessellation. The targets of levels 0..n-1 are spaced geometrically from min to max
// triangles. A subject's tessellable primitives (uv-sphere, icosphere, cylinder, cone,
// torus, plane) share the target equally, each getting the counts that come closest to it
// in ratio: uv-sphere slices = 2 stacks (2 slices (stacks - 1) triangles); cylinder
// 4 segments and cone 2 segments; torus 2 major x minor with major = 2 minor; plane
// 2 (subdivisions + 1)^2; icosphere 20 * 4^k. Cubes and pyramids are exact as they are and
// keep their triangles; a subject with nothing to tessellate has one level. Levels whose
// triangle count repeats an earlier one's are dropped.
std::vector<std::uint64_t> tessellationTargets(std::uint64_t minTriangles, std::uint64_t maxTriangles, int levels);
// The scene with its tessellable primitives re-tessellated for `targetTriangles` in all.
scene::Scene tessellate(const scene::Scene& scene, std::uint64_t targetTriangles);
bool isTessellable(const scene::Scene& scene);
// "uv-sphere 12x24", "cylinder 64", ...: what tessellate() chose (the first tessellable
// primitive's counts, "+N more" for the others); "exact" when nothing is tessellable.
std::string tessellationLabel(const scene::Scene& scene);

// One cell of the sweep. Flat shading reads neither the interpolated attributes nor the
// vertex normals (one colour per triangle from its face normal), so its cells leave
// `interpolation` and `normals` empty and are rendered once.
struct Cell {
  std::string subject;
  scene::Shading shading = scene::Shading::Phong;
  std::optional<int> model;         // nullopt: the material's own
  std::string material;             // empty: the object's own
  std::optional<scene::Interpolation> interpolation;
  std::optional<scene::NormalMode> normals;
  render::BackendKind backend = render::BackendKind::Cpu;
  std::uint64_t triangles = 0;      // of the subject at this level
  std::string tessellation;         // tessellationLabel()

  // "sphere/phong/blinn-phong/own/perspective/analytic/gl/2002224" (empty axes as "-"):
  // the key that identifies the cell across runs.
  std::string key() const;
  // The file name stem for its images: the key with '/' as '_'.
  std::string fileStem() const;
};

struct CellResult {
  Cell cell;
  std::size_t meshBytes = 0;        // positions, normals, tangents, uvs and indices
  double milliseconds = 0.0;        // median frame time the backend reports (RenderStats::frameMilliseconds)
  double wallMilliseconds = 0.0;    // median wall clock of a whole Renderer::render() call (GL: with readback)
  std::uint64_t vertexInvocations = 0;
  std::uint64_t fragmentInvocations = 0;
  std::uint64_t trianglesDrawn = 0;
  bool hasPipelineStatistics = false;
  Comparison metrics;
  std::string image;       // the render, display-encoded PNG, relative to the report folder
  std::string errorImage;  // its heat map against the reference
};

// The label of a cell's algorithm in plots and tables: the shading, then the axes that have
// more than one value in `config` (model, material, interpolation, normals), e.g.
// "phong blinn-phong", "gouraud screen mean". Backends are not part of it.
std::string algorithmLabel(const Cell& cell, const SweepConfig& config);
std::string referenceStem(const std::string& subject, std::optional<int> model, const std::string& material);

// Every cell of `config` in the order the runner visits them (of its shard only, when
// shardCount > 1).
std::vector<Cell> enumerateCells(const SweepConfig& config);

struct SweepProgress {
  std::size_t total = 0;       // cells in the sweep
  std::size_t done = 0;        // finished, this run's and earlier runs'
  std::size_t skipped = 0;     // found finished at start
  double elapsedSeconds = 0.0; // this run
  double etaSeconds = -1.0;    // < 0: unknown yet
  const CellResult* last = nullptr;  // the cell just finished (null for the start report)
};

struct SweepCallbacks {
  std::function<void(const SweepProgress&)> progress;  // at start and after every cell
  std::function<bool()> stopRequested;                 // polled between cells
};

struct SweepOutcome {
  std::size_t total = 0;
  std::size_t skipped = 0;    // finished by an earlier run
  std::size_t computed = 0;   // by this run
  bool interrupted = false;
  std::vector<CellResult> results;  // every finished cell, in enumeration order
};

// Runs the sweep into `dir` (created if missing): dir/results.json, dir/results.csv,
// dir/images/*.png (renders, heat maps, references). Throws Error(Usage) when dir holds
// results of a sweep with other settings or other scenes, Error(BadInput) for a scene the
// exact renderer cannot ray cast, Error(NoOpenGL) without OpenGL when gl is a backend.
// Stops between cells when callbacks.stopRequested() says so, with outcome.interrupted.
SweepOutcome runSweep(const SweepConfig& config, const std::filesystem::path& dir,
                      const SweepCallbacks& callbacks = {});

// The finished cells recorded in dir/results.json (empty when there is none).
std::vector<CellResult> readResults(const std::filesystem::path& dir);

// Joins the folders of shards 1..N of one sweep into `out`, which then holds exactly what an
// unsharded run would have written (results.json, results.csv, images/; a rerun of the
// unsharded command into it finds every cell done), except the timings, which are each
// shard's own. Throws Error(Usage) unless the folders are the complete set of shards of one
// sweep, each with every one of its cells finished (the message names what is missing and
// the command that completes it), or when `out` holds results of another sweep.
struct MergedSweep {
  SweepConfig config;               // unsharded; glRenderer: the shards' distinct renderers
  std::vector<CellResult> results;  // in enumeration order
};
MergedSweep mergeShards(const std::filesystem::path& out, const std::vector<std::filesystem::path>& shards);

// While one is alive, SIGINT (Ctrl-C) sets a flag instead of ending the process, so the
// runner can finish the cell it is on and save; the previous handler comes back when it
// goes; where SIGINT was ignored it stays ignored. A second SIGINT while the flag is set
// ends the process as usual. The flag is a
// process-wide static because a signal handler can reach nothing else.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  bool interrupted() const;

 private:
  void (*m_previous)(int) = nullptr;
};

}  // namespace shadelab::lab
