#include <shadelab/render/renderer.h>

#include <shadelab/core/error.h>
#include <shadelab/render/cpu/cpu_backend.h>
#include <shadelab/render/gl/context_egl.h>
#include <shadelab/render/gl/gl_renderer.h>

#include <chrono>
#include <ctime>

namespace shadelab::render {

Renderer::Renderer() = default;

Renderer::~Renderer() {
  if (m_context) m_context->makeCurrent();
  m_gl.reset();  // GL objects go before their context
  m_context.reset();
}

gl::HeadlessContext& Renderer::glContext(const std::string& eglPlatform) {
  if (!m_context) m_context = gl::HeadlessContext::create(eglPlatform);
  return *m_context;
}

namespace {

void checkOptions(const RenderOptions& options) {
  if (options.threads < 0 || options.threads > kMaxThreads)
    throw Error("--threads: expected 0 (all hardware threads) to " + std::to_string(kMaxThreads) + ", got " +
                    std::to_string(options.threads),
                ErrorKind::Usage);
}

// What the check of an output names: the backend and the scene.
std::string outputName(const scene::PreparedScene& scene, const RenderOptions& options, const char* what) {
  return "the " + std::string(toString(options.backend)) + " backend's " + what +
         (scene.sourceFile.empty() ? std::string() : " of " + scene.sourceFile.string());
}

}  // namespace

RenderResult Renderer::render(const scene::PreparedScene& scene, const RenderOptions& options) {
  checkOptions(options);
  requireRasterShading(scene);
  const auto cpuNow = [] {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
  };
  const double cpu0 = cpuNow();
  const auto wall0 = std::chrono::steady_clock::now();
  RenderResult r =
      options.backend == BackendKind::Cpu ? cpuRenderer().render(scene, options) : glRenderer(options).render(scene);
  r.stats.wallMilliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count();
  r.stats.cpuMilliseconds = cpuNow() - cpu0;
  requireFinite(r.image, outputName(scene, options, "image"));
  return r;
}

gl::GlRenderer& Renderer::glRenderer(const RenderOptions& options) {
  gl::HeadlessContext& context = glContext(options.eglPlatform);
  context.makeCurrent();
  if (!m_gl) m_gl = std::make_unique<gl::GlRenderer>(context.info().maxSamples);
  return *m_gl;
}

cpu::CpuRenderer& Renderer::cpuRenderer() {
  if (!m_cpu) m_cpu = std::make_unique<cpu::CpuRenderer>();
  return *m_cpu;
}

std::vector<Image> Renderer::shadowMapImages(const scene::PreparedScene& scene, const RenderOptions& options) {
  checkOptions(options);
  std::vector<Image> maps = options.backend == BackendKind::Cpu ? cpuRenderer().shadowMapImages(scene, options)
                                                                : glRenderer(options).shadowMapImages(scene);
  for (const Image& m : maps) requireFinite(m, outputName(scene, options, "shadow map"));
  return maps;
}

}  // namespace shadelab::render
