// The GL side of image-based lighting: the DFG table every program reads (brdf.glsl's
// dfgTerms, for the ambient light of physically based models too), the environment light's
// two maps (the prefiltered atlas and the equirectangular source, RGB32F, read by texel
// fetches as shaders/gl/environment_maps.glsl does), the EnvironmentLight uniform, and the
// background pass. One environment is uploaded at a time, again only when it changes.
#pragma once

#include <shadelab/environment/environment.h>
#include <shadelab/scene/prepared_scene.h>

#include <epoxy/gl.h>

#include <memory>
#include <string>

namespace shadelab::render::gl {

class Program;

class EnvironmentTextures {
 public:
  EnvironmentTextures();  // uploads the DFG table; needs a current context
  ~EnvironmentTextures();
  EnvironmentTextures(const EnvironmentTextures&) = delete;
  EnvironmentTextures& operator=(const EnvironmentTextures&) = delete;

  // Binds the DFG table and sets u_dfg, u_dfgSize, and u_sheenAlbedo, u_sheenAlbedoSize
  // (every scene program).
  void bindDfg(Program& p);
  // Binds KHR_materials_sheen's albedo table (shading::sheenAlbedoTable) where bindDfg's
  // u_sheenAlbedo reads it, built and uploaded at the first sheened material: the table
  // costs a few tenths of a second to integrate, which only sheen should pay.
  void bindSheenAlbedo();
  // Uploads the scene's environment if it is not the one uploaded; throws Error(BadInput)
  // when its map exceeds GL_MAX_TEXTURE_SIZE.
  void ensure(const std::shared_ptr<const environment::Environment>& env);
  // Binds the uploaded maps and sets u_environment from `light` (programs with ENVIRONMENT).
  void bindEnvironment(Program& p, const shading::EnvironmentLight& light);
  // Draws the scene's environment into the viewport (x, y, w, h) of the bound framebuffer,
  // depth test and writes off (after ensure()).
  void drawBackground(const scene::PreparedScene& scene, int x, int y, int w, int h);

 private:
  GLuint m_dfg = 0;
  GLuint m_sheenAlbedo = 0;  // R32F, shading::sheenAlbedoTable
  GLuint m_atlas = 0;
  GLuint m_source = 0;
  GLuint m_vao = 0;  // empty: the background triangle comes from gl_VertexID
  std::shared_ptr<const environment::Environment> m_uploaded;
  std::unique_ptr<Program> m_background;
};

// Texture units (gl_renderer.cpp uses 0..6).
inline constexpr int kDfgUnit = 7;
inline constexpr int kEnvironmentAtlasUnit = 8;
inline constexpr int kEnvironmentSourceUnit = 9;
inline constexpr int kSheenAlbedoUnit = 10;

}  // namespace shadelab::render::gl
