// The contract both backends and the lab share: what a render is asked (RenderOptions) and
// what it returns (RenderResult, RenderStats). Both backends return the scene in linear
// light, before tone mapping and encoding (see core/color.h), as an RGBA float image with row
// 0 at the top; alpha is coverage. Both implement exactly the same pipeline, documented in
// docs/ARCHITECTURE.md ("The pipeline, exactly"); render/draw_order.h and
// render/sample_pattern.h are the rest of the contract. Header-only (the target
// shadelab_render_contract), so that each backend links it without linking the other; the
// one entry point for both is render/renderer.h.
#pragma once

#include <shadelab/core/error.h>
#include <shadelab/core/image.h>
#include <shadelab/scene/prepared_scene.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace shadelab::render {

enum class BackendKind { Gl, Cpu };
inline std::optional<BackendKind> parseBackend(std::string_view name) {
  if (name == "gl") return BackendKind::Gl;
  if (name == "cpu") return BackendKind::Cpu;
  return std::nullopt;
}
inline std::string_view toString(BackendKind kind) { return kind == BackendKind::Gl ? "gl" : "cpu"; }

enum class RasterStrategy { Tiled, Scanline };

// The most CPU threads a render may ask for (--threads): thread creation aborts the process
// somewhere above, and no machine shadelab runs on has more cores.
inline constexpr int kMaxThreads = 256;
// The instruction set the CPU backend runs: Auto, the widest this CPU has; Scalar, the
// reference path (plain per-pixel code, one thread, no batching: what the fast paths are
// tested against); or the fast paths' kernels for the baseline x86-64 (SSE2), AVX2 with FMA,
// AVX-512 (F, VL, BW, DQ). Names as the command line spells them: "auto", "scalar", "x86-64",
// "avx2", "avx512".
enum class CpuIsa { Auto, Scalar, X86_64, Avx2, Avx512 };
inline std::string_view toString(CpuIsa isa) {
  switch (isa) {
    case CpuIsa::Scalar: return "scalar";
    case CpuIsa::X86_64: return "x86-64";
    case CpuIsa::Avx2: return "avx2";
    case CpuIsa::Avx512: return "avx512";
    default: return "auto";
  }
}
inline std::optional<CpuIsa> parseCpuIsa(std::string_view name) {
  for (CpuIsa isa : {CpuIsa::Auto, CpuIsa::Scalar, CpuIsa::X86_64, CpuIsa::Avx2, CpuIsa::Avx512})
    if (name == toString(isa)) return isa;
  return std::nullopt;
}

struct RenderOptions {
  BackendKind backend = BackendKind::Gl;
  // cpu backend
  int threads = 0;  // 0: all hardware threads; at most kMaxThreads
  RasterStrategy strategy = RasterStrategy::Tiled;
  CpuIsa isa = CpuIsa::Auto;  // one that this CPU lacks is a usage error
  bool countWrites = false;   // debug: record how many times each sample is written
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
  std::uint64_t trianglesDrawn = 0;  // after culling and clipping
  bool hasPipelineStatistics = false;
};

struct RenderResult {
  Image image;
  RenderStats stats;
  Image writeCounts;  // cpu + countWrites: per-pixel max writes of any sample, in .x
};

// Throws Error(Usage) unless the scene's shading frequency is one that a rasterizer draws
// (flat, gouraud, phong): `exact` is the lab's ray-cast ground truth (`shadelab compare`).
// Both backends check it before anything else.
inline void requireRasterShading(const scene::PreparedScene& scene) {
  if (scene.render.shading == scene::Shading::Exact)
    throw Error(
        "shading 'exact' is the lab's ray-cast ground truth, rendered by `shadelab render` and "
        "`shadelab compare` (lab::renderExact); the rasterizing backends draw flat, gouraud or phong",
        ErrorKind::Usage);
}

}  // namespace shadelab::render
