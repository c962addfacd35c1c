#include <shadelab/render/renderer.h>

#include <shadelab/core/error.h>
#include <shadelab/render/cpu/cpu_backend.h>
#include <shadelab/render/gl/context_egl.h>
#include <shadelab/render/gl/gl_renderer.h>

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

RenderResult Renderer::render(const scene::PreparedScene& scene, const RenderOptions& options) {
  if (options.backend == BackendKind::Cpu) return cpuRenderer().render(scene, options);
  return glRenderer(options).render(scene);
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
  if (options.backend == BackendKind::Cpu) return cpuRenderer().shadowMapImages(scene, options);
  return glRenderer(options).shadowMapImages(scene);
}

}  // namespace shadelab::render
