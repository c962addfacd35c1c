// The one entry point that renders a prepared scene on either backend. Both return the
// scene in linear light, before tone mapping and encoding (see core/color.h), as an RGBA
// float image with row 0 at the top; alpha is coverage. Both implement exactly the same
// pipeline, documented in docs/ARCHITECTURE.md ("The pipeline, exactly").
#pragma once

#include <shadelab/core/image.h>
#include <shadelab/scene/prepared_scene.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab::render {

enum class BackendKind { Gl, Cpu };
std::optional<BackendKind> parseBackend(std::string_view name);
std::string_view toString(BackendKind kind);

enum class RasterStrategy { Tiled, Scanline };

// The most CPU threads a render may ask for (--threads): thread creation aborts the process
// somewhere above, and no machine shadelab runs on has more cores.
inline constexpr int kMaxThreads = 256;

struct RenderOptions {
  BackendKind backend = BackendKind::Gl;
  // cpu backend
  int threads = 0;  // 0: all hardware threads; at most kMaxThreads
  RasterStrategy strategy = RasterStrategy::Tiled;
  bool countWrites = false;  // debug: record how many times each sample is written
  // gl backend
  std::string eglPlatform = "auto";  // auto | surfaceless | device
};

// Counted by both backends where available (GL: pipeline statistics queries).
struct RenderStats {
  // Wall time of the frame from its first command to the finished image (GL: until glFinish
  // returns, before the readback, programs compiled on first use not counted; GlRenderer::draw
  // alone: until the commands are submitted): what a frame costs on any driver.
  double frameMilliseconds = 0.0;
  // The GL timer query's GPU time, only where the driver's query measures the GPU's work;
  // absent on software rasterizers (llvmpipe's measures command recording: it reads 0.00 ms)
  // and on the CPU backend.
  std::optional<double> gpuMilliseconds;
  // Renderer::render() as a whole (GL: with the read-back, so the frame is finished): the
  // wall clock, and the CPU time of every thread of the process (CLOCK_PROCESS_CPUTIME_ID:
  // the CPU backend's workers, a software GL's rasterizer threads). Where a GPU timer does
  // not time the work (llvmpipe's measures command recording), these two do.
  double wallMilliseconds = 0.0;
  double cpuMilliseconds = 0.0;
  std::uint64_t vertexInvocations = 0;  // shading computations per vertex (gouraud) / vertices transformed
  std::uint64_t fragmentInvocations = 0;
  std::uint64_t trianglesDrawn = 0;     // after culling and clipping
  bool hasPipelineStatistics = false;
};

struct RenderResult {
  Image image;
  RenderStats stats;
  Image writeCounts;  // cpu + countWrites: per-pixel max writes of any sample, in .x
};

namespace gl {
class HeadlessContext;
class GlRenderer;
}  // namespace gl
namespace cpu {
class CpuRenderer;
}  // namespace cpu

// Renders prepared scenes on either backend. Owns the headless GL context (created on the
// first GL render; throws Error(NoOpenGL) with what was tried when there is none), the GL
// renderer's caches (programs, uploaded meshes) and the CPU renderer's frame buffers, so
// repeated frames cost only drawing.
class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Throws Error(Usage) for threads outside [0, kMaxThreads]; Error(Internal) when the
  // backend's image holds a NaN or infinite value (requireFinite): a bug, never an output.
  RenderResult render(const scene::PreparedScene& scene, const RenderOptions& options = {});
  // The shadow maps a render of `scene` uses, one grey image per layer (depth 0 black, 1
  // white), rendered by options.backend; names from scene::shadowLayerNames.
  std::vector<Image> shadowMapImages(const scene::PreparedScene& scene, const RenderOptions& options = {});
  // The GL context, created on demand with options.eglPlatform.
  gl::HeadlessContext& glContext(const std::string& eglPlatform = "auto");

 private:
  gl::GlRenderer& glRenderer(const RenderOptions& options);  // context current, created on demand
  cpu::CpuRenderer& cpuRenderer();

  std::unique_ptr<gl::HeadlessContext> m_context;
  std::unique_ptr<gl::GlRenderer> m_gl;
  std::unique_ptr<cpu::CpuRenderer> m_cpu;  // keeps its frame buffers between frames
};

}  // namespace shadelab::render
