// The experiment runner behind `shadelab compare`. A sweep is a list of independent cells,
// each one render measured against its exact reference and timed; what varies from cell to
// cell depends on the sweep's kind:
//
//   shading   shading frequency x reflection model x material x interpolation x vertex
//             normals x tessellation (the thesis's comparison; references: lab/exact.h)
//   shadows   shadow filter x map size x bias settings, against ray-cast area-light shadows
//             (lab/shadow_sweep.h)
//   lights    number of lights x shading frequency x tessellation (lab/light_sweep.h)
//   normals   vertex-normal weighting x crease angle x tessellation, on analytic shapes and
//             on meshes from files (lab/normal_sweep.h)
//   environment  image-based light's real-time approximation (split sum, SH or map
//             irradiance) x model x roughness x metallic x environment, against the exact
//             renderer's Monte Carlo image; and the 12-sphere accuracy chart
//             (lab/environment_sweep.h)
//
// Every kind writes the same folder: results.json (the record a rerun resumes from),
// results.csv, images/, and the report (lab/report.h). Cells are keyed by their parameters,
// each is saved the moment it finishes (results.json rewritten atomically, a line appended
// to results.csv, its images written), and a rerun into the same folder skips the finished
// ones; any subset of a sweep's cells can be computed on its own.
#pragma once

#include <shadelab/geometry/mesh.h>
#include <shadelab/lab/metrics.h>
#include <shadelab/render/backend.h>
#include <shadelab/scene/scene.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shadelab::lab {

enum class SweepKind { Shading, Shadows, Lights, Normals, Environment };
std::optional<SweepKind> parseSweepKind(std::string_view name);
std::string_view toString(SweepKind kind);
std::vector<std::string_view> sweepKindNames();

// One scene of the sweep, under a short name used in keys, labels and file names. A subject
// of the normals sweep may instead be a mesh file (normal_sweep.h's meshSubject(): `scene`
// frames and lights it, `mesh` holds its triangles).
struct Subject {
  std::string name;
  scene::Scene scene;
  std::filesystem::path meshFile;
  std::shared_ptr<const geometry::Mesh> mesh;  // a mesh file's triangles, welded, in world space
};

// The thesis's two objects, each in its own 512x512 scene (scene::sphereScene(),
// scene::cubeScene()): "sphere" and "cube". Metrics need one object per image to be read
// per object, so the default figure's two objects are swept apart.
std::vector<Subject> defaultSubjects();

// Shadow settings of the shadows sweep, by name: filters "hard", "pcf<N>" (an N x N kernel,
// N odd, 1..15) and "pcss"; bias settings "none" (no bias of any kind), "constant" (the
// default constant bias alone), "default" (scene::ShadowSettings' defaults) and "large"
// (10x the constant bias, twice the slope bias and normal offset).
bool isShadowFilterName(std::string_view name);
bool isShadowBiasName(std::string_view name);
void applyShadowVariant(scene::ShadowSettings& s, std::string_view filter, int mapSize, std::string_view bias);

struct SweepConfig {
  SweepKind kind = SweepKind::Shading;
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
  int size = 256;         // the longer image side; the subject's aspect ratio is kept
  int samples = 1;        // MSAA samples per pixel, of the renders and of the reference
  int threads = 0;        // CPU backend and exact renderer (0: all hardware threads)
  int timingRepeats = 3;  // timed frames per cell after the first (median reported)
  std::string eglPlatform = "auto";
  // shadows
  std::vector<std::string> shadowFilters{"hard", "pcf3", "pcf7", "pcss"};
  std::vector<int> shadowMapSizes{256, 512, 1024, 2048};
  std::vector<std::string> shadowBiases{"none", "constant", "default", "large"};
  int shadowLightSamples = 16;  // the reference: shadowLightSamples^2 rays to each area light
  // lights
  std::vector<int> lightCounts{1, 2, 4, 8, 16, 32, 64};
  // normals
  std::vector<float> creaseAngles{180.0f, 60.0f, 30.0f};
  // environment: roughness and metallic of the sweep's materials (environmentMaterial()),
  // the environments (presets "uniform", "studio" or .hdr/.exr files), the irradiance
  // sources ("map", "sh"), and the exact image's Monte Carlo samples per pixel (0: until its
  // standard error is below exactNoise / 255 after encoding)
  std::vector<float> environmentRoughness{0.05f, 0.3f, 0.6f, 1.0f};
  std::vector<float> environmentMetallic{0.0f, 1.0f};
  std::vector<std::string> environments{"studio"};
  std::vector<std::string> irradiance{"map", "sh"};
  int exactSamples = 0;
  float exactNoise = 0.5f;
  // A shard computes the cells whose index in enumerateCells() order is shardIndex modulo
  // shardCount, into a folder of its own; mergeShards() joins the folders (docs/lab.md,
  // "Sweeps across machines"). Interleaving gives every shard a like mix of cheap and costly
  // cells. Every kind shards the same way: its plan's cells, in its plan's order.
  int shardIndex = 0;  // 0-based
  int shardCount = 1;
  // How the sweep was asked for (without -o and --shard), the GL backend's GL_RENDERER and
  // the machine (CPU model and threads), recorded in results.json for the report of merged
  // shards; none of them is part of what makes two sweeps the same.
  std::string commandLine;
  std::string glRenderer;
  std::string machine;
};

// The defaults of a kind: its subjects and the axes it sweeps (docs/lab.md lists them).
SweepConfig defaultSweep(SweepKind kind);

// Throws Error(Usage) for an empty axis, a level count outside [1, 64], min > max
// triangles, size outside [16, 4096], samples other than 1, 2, 4, 8, repeats < 0, two
// subjects of one name, an axis value the kind cannot use (unknown shadow filter or bias,
// map size outside [16, 8192], light count outside [1, 64], crease angle outside [0, 180];
// environment: materials given, roughness or metallic outside [0, 1], an environment that
// is neither a preset nor an .hdr/.exr file, two environments of one label, an irradiance
// source other than map or sh, exact samples < 0, a noise target <= 0), or a shard index
// outside [0, shardCount).
void validateSweep(const SweepConfig& config);

// Tessellation. The targets of levels 0..n-1 are spaced geometrically from min to max
// triangles. A subject's tessellable primitives (uv-sphere, icosphere, cylinder, cone,
// torus, plane, cube) share the target equally, each getting the counts that come closest to
// it in ratio: uv-sphere slices = 2 stacks (2 slices (stacks - 1) triangles); cylinder
// 4 segments and cone 2 segments; torus 2 major x minor with major = 2 minor; plane
// 2 (subdivisions + 1)^2; cube 12 (subdivisions + 1)^2; icosphere 20 * 4^k. Pyramids are
// exact as they are and keep their triangles; a subject with nothing to tessellate has one
// level. Levels whose triangle count repeats an earlier one's are dropped.
std::vector<std::uint64_t> tessellationTargets(std::uint64_t minTriangles, std::uint64_t maxTriangles, int levels);
// The scene with its tessellable primitives re-tessellated for `targetTriangles` in all.
scene::Scene tessellate(const scene::Scene& scene, std::uint64_t targetTriangles);
bool isTessellable(const scene::Scene& scene);
// "uv-sphere 12x24", "cylinder 64", "cube 4": what tessellate() chose (the first tessellable
// primitive's counts, "+N more" for the others); "exact" when nothing is tessellable.
std::string tessellationLabel(const scene::Scene& scene);
// The triangles of a scene's primitives.
std::uint64_t sceneTriangles(const scene::Scene& scene);

// One cell of the sweep. Flat shading reads neither the interpolated attributes nor the
// vertex normals (one colour per triangle from its face normal), so its cells leave
// `interpolation` and `normals` empty and are rendered once.
struct Cell {
  std::string subject;
  scene::Shading shading = scene::Shading::Phong;
  std::optional<int> model;  // nullopt: the material's own
  std::string material;      // empty: the object's own
  std::optional<scene::Interpolation> interpolation;
  std::optional<scene::NormalMode> normals;
  render::BackendKind backend = render::BackendKind::Cpu;
  std::uint64_t triangles = 0;  // of the subject at this level
  std::string tessellation;     // tessellationLabel()
  // The kind's own axes, in the order the kind declares them (sweepVariantAxes()), e.g.
  // {"filter", "pcf7"}, {"map", "1024"}, {"bias", "default"}; empty for the shading sweep.
  std::vector<std::pair<std::string, std::string>> variant;

  // "sphere/phong/blinn-phong/own/perspective/analytic/gl/2002224" (empty axes as "-"),
  // then "/value" per variant axis: the key that identifies the cell across runs.
  std::string key() const;
  // The file name stem for its images: the key with '/' as '_'.
  std::string fileStem() const;
  // The value of variant axis `name` ("" when the cell has none).
  std::string variantValue(std::string_view name) const;
};

// The variant axes of a kind: shadows {"filter", "map", "bias"}, lights {"lights"},
// normals {"crease"}, environment {"roughness", "metallic", "environment", "irradiance"},
// shading none.
std::vector<std::string> sweepVariantAxes(SweepKind kind);
// The names of a kind's own measures (CellResult::measures), in order: shadows "iou",
// "penumbra_px", "penumbra_reference_px", "acne", "peter_panning", "contact_pixels";
// environment environmentMeasureNames(); others none.
std::vector<std::string> sweepMeasureNames(SweepKind kind);

struct CellResult {
  Cell cell;
  std::size_t meshBytes = 0;      // positions, normals, tangents, uvs and indices
  double milliseconds = 0.0;      // median frame time the backend reports (RenderStats::frameMilliseconds)
  double wallMilliseconds = 0.0;  // median wall clock of a whole Renderer::render() call (GL: with readback)
  double cpuMilliseconds = 0.0;   // median CPU time of the process's threads during that call
  std::uint64_t vertexInvocations = 0;
  std::uint64_t fragmentInvocations = 0;
  std::uint64_t trianglesDrawn = 0;
  bool hasPipelineStatistics = false;
  Comparison metrics;
  // The kind's own numbers, named as sweepMeasureNames(kind) lists them.
  std::vector<std::pair<std::string, double>> measures;
  std::string image;       // the render, display-encoded PNG, relative to the report folder
  std::string errorImage;  // its heat map against the reference

  // The measure called `name`; NaN when there is none.
  double measure(std::string_view name) const;
};

// The label of a cell's algorithm in plots and tables: the shading, then the axes that have
// more than one value in `config` (model, material, interpolation, normals, then the kind's
// variant axes except those a kind plots along x: lights' count), e.g. "phong blinn-phong",
// "gouraud screen mean", "pcf7 1024 default" (the shading left out where the sweep has one
// and other axes name the algorithm). Backends are not part of it.
std::string algorithmLabel(const Cell& cell, const SweepConfig& config);
std::string referenceStem(const std::string& subject, std::optional<int> model, const std::string& material);

// Every cell of `config` in the order the runner visits them (of its shard only, when
// shardCount > 1).
std::vector<Cell> enumerateCells(const SweepConfig& config);

struct SweepProgress {
  std::size_t total = 0;             // cells in the sweep
  std::size_t done = 0;              // finished, this run's and earlier runs'
  std::size_t skipped = 0;           // found finished at start
  double elapsedSeconds = 0.0;       // this run
  double etaSeconds = -1.0;          // < 0: unknown yet
  const CellResult* last = nullptr;  // the cell just finished (null for the start report)
};

struct SweepCallbacks {
  std::function<void(const SweepProgress&)> progress;  // at start and after every cell
  std::function<bool()> stopRequested;                 // polled between cells
};

struct SweepOutcome {
  std::size_t total = 0;
  std::size_t skipped = 0;   // finished by an earlier run
  std::size_t computed = 0;  // by this run
  bool interrupted = false;
  std::vector<CellResult> results;  // every finished cell, in enumeration order
};

// Runs the sweep into `dir` (created if missing): dir/results.json, dir/results.csv,
// dir/images/*.png (renders, heat maps, references). Throws Error(Usage) when dir holds
// results of a sweep of another kind or with other settings or other scenes, or of another
// shard,
// Error(BadInput) for a scene the exact renderer cannot ray cast or an environment file that
// cannot be used (before anything is written), Error(NoOpenGL) without
// OpenGL when gl is a backend. Stops between cells when callbacks.stopRequested() says so,
// with outcome.interrupted.
SweepOutcome runSweep(const SweepConfig& config, const std::filesystem::path& dir,
                      const SweepCallbacks& callbacks = {});

// The finished cells recorded in dir/results.json (empty when there is none).
std::vector<CellResult> readResults(const std::filesystem::path& dir);

// Joins the folders of shards 1..N of one sweep into `out`, which then holds exactly what an
// unsharded run would have written (results.json, results.csv, images/; a rerun of the
// unsharded command into it finds every cell done), except the timings, which are each
// shard's own. Any kind shards and merges. Throws Error(Usage) unless the folders are the
// complete set of shards of one sweep (one kind, the same axes, the kind's own too, levels,
// image settings and scenes: the message names the kind or setting that differs), each
// with every one of its cells finished (the message names what is missing and the command
// that completes it), or when `out` holds results of another sweep. A normals sweep's mesh
// files are read again, from the paths the shards were given, to list its cells.
struct MergedSweep {
  SweepConfig config;               // unsharded; glRenderer, machine: the shards' distinct ones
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
