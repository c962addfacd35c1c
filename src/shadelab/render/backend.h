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
  int threads = 0;  // 0: all hardware threads
  RasterStrategy strategy = RasterStrategy::Tiled;
  CpuIsa isa = CpuIsa::Auto;  // one that this CPU lacks is a usage error
  bool countWrites = false;  // debug: record how many times each sample is written
  // gl backend
  std::string eglPlatform = "auto";  // auto | surfaceless | device
};

// Counted by both backends where available (GL: pipeline statistics queries).
struct RenderStats {
  double frameMilliseconds = 0.0;       // GPU time (GL timer query) or CPU wall time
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
