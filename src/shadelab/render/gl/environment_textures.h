// The GL side of image-based lighting: the lookup tables every program reads (brdf.glsl's
// dfgTerms, for the ambient light of physically based models too, the GGX albedo of the
// energy compensation and the sheen albedo; shaders/gl/dfg.glsl), the environment light's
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
  EnvironmentTextures();  // uploads the DFG and GGX albedo tables; needs a current context
  ~EnvironmentTextures();
  EnvironmentTextures(const EnvironmentTextures&) = delete;
  EnvironmentTextures& operator=(const EnvironmentTextures&) = delete;

  // Binds the tables and sets u_tables, u_tableSize (every scene program).
  void bindTables(Program& p);
  // Uploads the scene's environment if it is not the one uploaded; throws Error(BadInput)
  // when its map exceeds GL_MAX_TEXTURE_SIZE.
  void ensure(const std::shared_ptr<const environment::Environment>& env);
  // Binds the uploaded maps and sets u_environment from `light` (programs with ENVIRONMENT).
  void bindEnvironment(Program& p, const shading::EnvironmentLight& light);
  // Draws the scene's environment into the viewport (x, y, w, h) of the bound framebuffer,
  // depth test and writes off (after ensure()).
  void drawBackground(const scene::PreparedScene& scene, int x, int y, int w, int h);

 private:
  // RGBA32F 2D array, kTableSize square: layer 0 (A, B, C) of shading::dfgTable and E_ss of
  // shading::ggxSpecularAlbedoTable, layer 1 shading::sheenAlbedoTable in R. One texture, so
  // that the tables take one of OpenGL 3.3's 16 units.
  GLuint m_tables = 0;
  GLuint m_atlas = 0;
  GLuint m_source = 0;
  GLuint m_vao = 0;  // empty: the background triangle comes from gl_VertexID
  std::shared_ptr<const environment::Environment> m_uploaded;
  std::unique_ptr<Program> m_background;
};

// Texture units (gl_renderer.cpp uses the others: the shadow maps and the material maps).
inline constexpr int kTablesUnit = 7;
inline constexpr int kEnvironmentAtlasUnit = 8;
inline constexpr int kEnvironmentSourceUnit = 9;

}  // namespace shadelab::render::gl
