#include <shadelab/render/gl/environment_textures.h>

#include <shadelab/core/error.h>
#include <shadelab/render/gl/program.h>
#include <shadelab/shading/dfg.h>
#include <shadelab/shading/energy.h>
#include <shadelab/shading/sheen.h>

#include <glm/gtc/type_ptr.hpp>
#include <glm/matrix.hpp>

namespace shadelab::render::gl {

namespace {

// The side of every table in m_tables (shaders/gl/dfg.glsl's u_tableSize).
constexpr int kTableSize = shading::kDfgTableSize;
static_assert(shading::kGgxAlbedoTableSize == kTableSize && shading::kSheenAlbedoTableSize == kTableSize,
              "the tables share one 2D array texture");
constexpr int kDfgGgxAlbedoLayer = 0;  // dfg.glsl's TABLE_DFG_GGX_ALBEDO
constexpr int kSheenAlbedoLayer = 1;   // TABLE_SHEEN_ALBEDO

// Texel fetches only (with nearest filtering and one level, complete).
void setTexelFetchParameters(GLenum target) {
  glTexParameteri(target, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(target, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(target, GL_TEXTURE_MAX_LEVEL, 0);
  glTexParameteri(target, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(target, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
}

GLuint uploadRgb32f(int width, int height, const float* texels) {
  GLuint id = 0;
  glGenTextures(1, &id);
  glBindTexture(GL_TEXTURE_2D, id);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, width, height, 0, GL_RGB, GL_FLOAT, texels);
  setTexelFetchParameters(GL_TEXTURE_2D);
  glBindTexture(GL_TEXTURE_2D, 0);
  return id;
}

// The tables' two layers: the DFG table's (A, B, C) and the GGX albedo table's E_ss as A;
// the sheen albedo table in R.
std::vector<float> tableLayers() {
  const std::vector<float>& dfg = shading::dfgTable(nullptr);
  const std::vector<float>& albedo = shading::ggxSpecularAlbedoTable(nullptr);
  const std::vector<float>& sheen = shading::sheenAlbedoTable(nullptr);
  const std::size_t layer = std::size_t(4 * kTableSize * kTableSize);
  std::vector<float> texels(2 * layer, 0.0f);
  for (std::size_t i = 0; i < std::size_t(kTableSize * kTableSize); ++i) {
    for (std::size_t c = 0; c < 3; ++c) texels[kDfgGgxAlbedoLayer * layer + 4 * i + c] = dfg[3 * i + c];
    texels[kDfgGgxAlbedoLayer * layer + 4 * i + 3] = albedo[i];
    texels[kSheenAlbedoLayer * layer + 4 * i] = sheen[i];
  }
  return texels;
}

void setEnvironmentLight(Program& p, const std::string& base, const shading::EnvironmentLight& e) {
  glUniform3fv(p.uniform(base + "radiance"), 1, glm::value_ptr(e.radiance));
  glUniform1f(p.uniform(base + "cosRotation"), e.cosRotation);
  glUniform1f(p.uniform(base + "sinRotation"), e.sinRotation);
  for (int i = 0; i < 9; ++i)
    glUniform3fv(p.uniform(base + "sh[" + std::to_string(i) + "]"), 1, glm::value_ptr(e.sh[i]));
  glUniform1i(p.uniform(base + "levelCount"), e.levelCount);
  glUniform1iv(p.uniform(base + "levelSize[0]"), shading::ENVIRONMENT_MAX_LEVELS, e.levelSize);
  glUniform1iv(p.uniform(base + "levelY[0]"), shading::ENVIRONMENT_MAX_LEVELS, e.levelY);
  glUniform1i(p.uniform(base + "irradiance"), e.irradiance);
  glUniform1i(p.uniform(base + "sourceWidth"), e.sourceWidth);
  glUniform1i(p.uniform(base + "sourceHeight"), e.sourceHeight);
  glUniform1f(p.uniform(base + "blur"), e.blur);
}

}  // namespace

EnvironmentTextures::EnvironmentTextures() {
  glGenTextures(1, &m_tables);
  glBindTexture(GL_TEXTURE_2D_ARRAY, m_tables);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_RGBA32F, kTableSize, kTableSize, 2, 0, GL_RGBA, GL_FLOAT,
               tableLayers().data());
  setTexelFetchParameters(GL_TEXTURE_2D_ARRAY);
  glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
  glGenVertexArrays(1, &m_vao);
}

EnvironmentTextures::~EnvironmentTextures() {
  glDeleteTextures(1, &m_tables);
  glDeleteTextures(1, &m_atlas);
  glDeleteTextures(1, &m_source);
  glDeleteVertexArrays(1, &m_vao);
}

void EnvironmentTextures::bindTables(Program& p) {
  glActiveTexture(GL_TEXTURE0 + kTablesUnit);
  glBindTexture(GL_TEXTURE_2D_ARRAY, m_tables);
  glActiveTexture(GL_TEXTURE0);
  glUniform1i(p.uniform("u_tables"), kTablesUnit);
  glUniform1i(p.uniform("u_tableSize"), kTableSize);
}

void EnvironmentTextures::ensure(const std::shared_ptr<const environment::Environment>& env) {
  if (env == m_uploaded) return;
  glDeleteTextures(1, &m_atlas);
  glDeleteTextures(1, &m_source);
  m_atlas = m_source = 0;
  m_uploaded.reset();
  if (!env) return;
  GLint maxSize = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
  const environment::EquirectMap& map = env->map();
  const environment::PrefilteredRadiance& r = env->radiance();
  if (map.width > maxSize || map.height > maxSize || r.atlasWidth > maxSize || r.atlasHeight > maxSize)
    throw Error(env->name() + ": a " + std::to_string(map.width) + "x" + std::to_string(map.height) +
                " environment map exceeds this OpenGL implementation's limit of " + std::to_string(maxSize) +
                " (GL_MAX_TEXTURE_SIZE)");
  m_atlas = uploadRgb32f(r.atlasWidth, r.atlasHeight, r.atlas.data());
  m_source = uploadRgb32f(map.width, map.height, map.texels.data());
  m_uploaded = env;
}

void EnvironmentTextures::bindEnvironment(Program& p, const shading::EnvironmentLight& light) {
  glActiveTexture(GL_TEXTURE0 + kEnvironmentAtlasUnit);
  glBindTexture(GL_TEXTURE_2D, m_atlas);
  glActiveTexture(GL_TEXTURE0 + kEnvironmentSourceUnit);
  glBindTexture(GL_TEXTURE_2D, m_source);
  glActiveTexture(GL_TEXTURE0);
  glUniform1i(p.uniform("u_environmentAtlas"), kEnvironmentAtlasUnit);
  glUniform1i(p.uniform("u_environmentSource"), kEnvironmentSourceUnit);
  setEnvironmentLight(p, "u_environment.", light);
}

void EnvironmentTextures::drawBackground(const scene::PreparedScene& scene, int x, int y, int w, int h) {
  if (!m_background) {
    const std::vector<std::string> frag = {
        "shading/brdf.glsl",        "shading/cube_face.glsl",   "gl/dfg.glsl",
        "gl/environment_maps.glsl", "shading/environment.glsl", "gl/background.frag"};
    m_background = std::make_unique<Program>(
        "environment background",
        std::vector<StageSource>{{GL_VERTEX_SHADER, {"gl/background.vert"}}, {GL_FRAGMENT_SHADER, frag}},
        std::vector<std::string>{});
  }
  Program& p = *m_background;
  p.use();
  bindTables(p);
  bindEnvironment(p, scene.environmentLighting);
  const glm::mat4 worldFromClip(glm::inverse(glm::dmat4(scene.clipFromWorld)));
  glUniformMatrix4fv(p.uniform("u_worldFromClip"), 1, GL_FALSE, glm::value_ptr(worldFromClip));
  glUniform4f(p.uniform("u_viewport"), float(x), float(y), float(w), float(h));
  glDisable(GL_DEPTH_TEST);
  glDepthMask(GL_FALSE);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glBindVertexArray(m_vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glEnable(GL_DEPTH_TEST);
  glDepthMask(GL_TRUE);
}

}  // namespace shadelab::render::gl
