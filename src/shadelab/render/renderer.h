// The one entry point that renders a prepared scene on either backend (render/backend.h's
// contract): it owns both backends and the GL context.
#pragma once

#include <shadelab/render/backend.h>

#include <memory>
#include <string>
#include <vector>

namespace shadelab::render {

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
