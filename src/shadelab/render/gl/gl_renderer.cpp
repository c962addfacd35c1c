#include <shadelab/render/gl/gl_renderer.h>

#include <shadelab/core/error.h>
#include <shadelab/render/draw_order.h>
#include <shadelab/render/gl/environment_textures.h>
#include <shadelab/render/gl/gl_status.h>
#include <shadelab/render/gl/program.h>
#include <shadelab/scene/budget.h>

#include <glm/gtc/type_ptr.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <optional>

namespace shadelab::render::gl {

namespace {

std::string programKey(scene::Shading s, scene::Interpolation i, bool shadows, bool textures, bool environment) {
  return std::string(scene::toString(s)) + "/" + std::string(scene::toString(i)) + (shadows ? "/shadows" : "") +
         (textures ? "/textures" : "") + (environment ? "/environment" : "");
}

void setVec3(Program& p, const std::string& name, glm::vec3 v) { glUniform3fv(p.uniform(name), 1, glm::value_ptr(v)); }

// The texture unit of the shadow map array.
constexpr int kShadowMapUnit = 1;
// The material maps' units, in the order of kTextureSlots: every unit of the 16 that OpenGL
// 3.3 guarantees a fragment shader (GL_MAX_TEXTURE_IMAGE_UNITS) but the shadow maps' and the
// environment's (environment_textures.h: the lookup tables share one array texture for this).
// The sheen maps take 0 and 10: unit 0 is where any sampler2D left unset points, so only
// 2D samplers may use it (GL forbids two sampler types on one unit).
constexpr int kMaterialUnits[] = {2, 3, 4, 5, 6, 11, 12, 13, 14, 15, 0, 10};
constexpr bool materialUnitsAreFree() {
  for (std::size_t i = 0; i < std::size(kMaterialUnits); ++i) {
    const int u = kMaterialUnits[i];
    if (u < 0 || u > 15 || u == kShadowMapUnit || u == kTablesUnit || u == kEnvironmentAtlasUnit ||
        u == kEnvironmentSourceUnit)
      return false;
    for (std::size_t j = 0; j < i; ++j)
      if (kMaterialUnits[j] == u) return false;
  }
  return true;
}
static_assert(materialUnitsAreFree());
constexpr int materialUnit(int slot) { return kMaterialUnits[slot]; }

// A MaterialTextures member and the names of its uniforms (shaders/gl/textures.glsl).
struct TextureSlotInfo {
  std::optional<scene::TextureBinding> scene::MaterialTextures::*binding;
  const char* slot;
  const char* map;
};
constexpr TextureSlotInfo kTextureSlots[] = {
    {&scene::MaterialTextures::baseColor, "u_baseColorSlot.", "u_baseColorMap"},
    {&scene::MaterialTextures::metallicRoughness, "u_metallicRoughnessSlot.", "u_metallicRoughnessMap"},
    {&scene::MaterialTextures::normal, "u_normalSlot.", "u_normalMap"},
    {&scene::MaterialTextures::occlusion, "u_occlusionSlot.", "u_occlusionMap"},
    {&scene::MaterialTextures::emissive, "u_emissiveSlot.", "u_emissiveMap"},
    {&scene::MaterialTextures::clearcoat, "u_clearcoatSlot.", "u_clearcoatMap"},
    {&scene::MaterialTextures::clearcoatRoughness, "u_clearcoatRoughnessSlot.", "u_clearcoatRoughnessMap"},
    {&scene::MaterialTextures::clearcoatNormal, "u_clearcoatNormalSlot.", "u_clearcoatNormalMap"},
    {&scene::MaterialTextures::specular, "u_specularSlot.", "u_specularMap"},
    {&scene::MaterialTextures::specularColor, "u_specularColorSlot.", "u_specularColorMap"},
    {&scene::MaterialTextures::sheenColor, "u_sheenColorSlot.", "u_sheenColorMap"},
    {&scene::MaterialTextures::sheenRoughness, "u_sheenRoughnessSlot.", "u_sheenRoughnessMap"},
};
static_assert(std::size(kTextureSlots) == std::size(scene::MaterialTextures::kSlots));
static_assert(std::size(kTextureSlots) == std::size(kMaterialUnits));

GLint glWrap(Wrap w) {
  switch (w) {
    case Wrap::ClampToEdge: return GL_CLAMP_TO_EDGE;
    case Wrap::MirroredRepeat: return GL_MIRRORED_REPEAT;
    case Wrap::Repeat: break;
  }
  return GL_REPEAT;
}

// A shading::ShadowLight uniform struct; `base` is e.g. "u_shadows[2]." or "u_shadow.".
void setShadowLight(Program& p, const std::string& base, const shading::ShadowLight& s) {
  glUniform1i(p.uniform(base + "layer"), s.layer);
  glUniform1i(p.uniform(base + "projection"), s.projection);
  glUniform1i(p.uniform(base + "filterMode"), s.filterMode);
  glUniform1i(p.uniform(base + "mapSize"), s.mapSize);
  glUniform1i(p.uniform(base + "pcfSize"), s.pcfSize);
  glUniform1f(p.uniform(base + "bias"), s.bias);
  glUniform1f(p.uniform(base + "slopeBias"), s.slopeBias);
  glUniform1f(p.uniform(base + "normalOffset"), s.normalOffset);
  glUniform1f(p.uniform(base + "lightSize"), s.lightSize);
  glUniformMatrix4fv(p.uniform(base + "lightClipFromWorld"), 1, GL_FALSE, glm::value_ptr(s.lightClipFromWorld));
  setVec3(p, base + "position", s.position);
  glUniform1f(p.uniform(base + "depthScale"), s.depthScale);
  glUniform1f(p.uniform(base + "texelWorld"), s.texelWorld);
  glUniform1f(p.uniform(base + "texelPerDistance"), s.texelPerDistance);
  glUniform1f(p.uniform(base + "nearDepth"), s.nearDepth);
}

// The frame's timer query (and pipeline statistics), begun on construction and ended on
// every way out of the scope: an exception between the two (a shadow map that cannot be
// rendered) must not leave them active, or every later draw fails to begin them.
class FrameQueries {
 public:
  FrameQueries(const GLuint (&ids)[4], bool statistics) : m_statistics(statistics) {
    glBeginQuery(GL_TIME_ELAPSED, ids[0]);
    if (m_statistics) {
      glBeginQuery(GL_VERTEX_SHADER_INVOCATIONS_ARB, ids[1]);
      glBeginQuery(GL_FRAGMENT_SHADER_INVOCATIONS_ARB, ids[2]);
      glBeginQuery(GL_CLIPPING_OUTPUT_PRIMITIVES_ARB, ids[3]);
    }
  }
  ~FrameQueries() { end(); }
  FrameQueries(const FrameQueries&) = delete;
  FrameQueries& operator=(const FrameQueries&) = delete;
  void end() {
    if (m_ended) return;
    m_ended = true;
    glEndQuery(GL_TIME_ELAPSED);
    if (m_statistics) {
      glEndQuery(GL_VERTEX_SHADER_INVOCATIONS_ARB);
      glEndQuery(GL_FRAGMENT_SHADER_INVOCATIONS_ARB);
      glEndQuery(GL_CLIPPING_OUTPUT_PRIMITIVES_ARB);
    }
  }

 private:
  bool m_statistics;
  bool m_ended = false;
};

std::string filePrefix(const scene::PreparedScene& scene) {
  return scene.sourceFile.empty() ? std::string() : scene.sourceFile.string() + ": ";
}

}  // namespace

GlRenderer::GlRenderer(int maxSamples) : m_maxSamples(maxSamples) {
  m_environment = std::make_unique<EnvironmentTextures>();

  glGenQueries(4, m_queries);
  m_hasPipelineStatistics = epoxy_has_gl_extension("GL_ARB_pipeline_statistics_query");
  // Software rasterizers draw when the commands are flushed, after the query has ended.
  const std::string renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  m_timerMeasuresGpu = renderer.find("llvmpipe") == std::string::npos &&
                       renderer.find("softpipe") == std::string::npos &&
                       renderer.find("SwiftShader") == std::string::npos;
}

GlRenderer::~GlRenderer() {
  for (auto& [key, m] : m_meshes) {
    glDeleteVertexArrays(1, &m.vao);
    glDeleteBuffers(2, m.buffers);
  }
  for (auto& [key, t] : m_textures) glDeleteTextures(1, &t.id);
  for (auto& [key, id] : m_samplers) glDeleteSamplers(1, &id);
  destroyTarget();
  destroyShadowMaps();
  m_environment.reset();
  glDeleteQueries(4, m_queries);
}

Program& GlRenderer::program(scene::Shading shading, scene::Interpolation interpolation, bool shadows, bool textures,
                             bool environment) {
  const std::string key = programKey(shading, interpolation, shadows, textures, environment);
  auto it = m_programs.find(key);
  if (it != m_programs.end()) return *it->second;
  std::vector<std::string> defines;
  switch (shading) {
    case scene::Shading::Flat: defines.push_back("SHADING_FLAT"); break;
    case scene::Shading::Gouraud: defines.push_back("SHADING_GOURAUD"); break;
    case scene::Shading::Phong: defines.push_back("SHADING_PHONG"); break;
    case scene::Shading::Exact: SHADELAB_ASSERT(false, "render::gl::GlRenderer::program(): exact is no raster mode");
  }
  if (interpolation == scene::Interpolation::Screen) defines.push_back("INTERP_SCREEN");
  if (shadows) defines.push_back("SHADOWS");
  if (textures) defines.push_back("TEXTURES");
  // Without an environment light only environment.glsl's first part (the ambient light of
  // physically based models needs it), which reads no maps.
  defines.push_back(environment ? "ENVIRONMENT" : "SL_ENVIRONMENT_PART 1");
  std::vector<std::string> shared = {"shading/brdf.glsl", "shading/cube_face.glsl", "shading/frame.glsl",
                                     "shading/texture.glsl", "gl/dfg.glsl"};
  if (shadows) shared.insert(shared.end(), {"gl/shadow_maps.glsl", "shading/shadow.glsl"});
  if (environment) shared.push_back("gl/environment_maps.glsl");
  shared.push_back("shading/environment.glsl");
  shared.push_back("gl/lighting.glsl");
  auto withStage = [&](std::vector<std::string> stageFiles) {
    std::vector<std::string> files = shared;
    files.insert(files.end(), stageFiles.begin(), stageFiles.end());
    return files;
  };
  std::vector<StageSource> stages = {{GL_VERTEX_SHADER, withStage({"gl/scene.vert"})}};
  if (shading == scene::Shading::Flat) stages.push_back({GL_GEOMETRY_SHADER, withStage({"gl/flat.geom"})});
  stages.push_back(
      {GL_FRAGMENT_SHADER, textures ? withStage({"gl/textures.glsl", "gl/scene.frag"}) : withStage({"gl/scene.frag"})});
  auto p = std::make_unique<Program>("scene " + key, stages, defines);
  Program& ref = *p;
  m_programs.emplace(key, std::move(p));
  return ref;
}

GlRenderer::GpuMesh& GlRenderer::upload(const scene::DrawItem& item) {
  const auto key = std::make_tuple(item.mesh.get(), item.uvs1.get(), item.colors.get());
  auto it = m_meshes.find(key);
  if (it != m_meshes.end()) return it->second;
  const geometry::Mesh& m = *item.mesh;
  SHADELAB_ASSERT(m.normals.size() == m.positions.size() && m.tangents.size() == m.positions.size(),
                  "gl::GlRenderer::upload(): mesh lacks normals or tangents");
  const bool hasUvs = m.uvs.size() == m.positions.size();
  const bool hasUvs1 = item.uvs1 && item.uvs1->size() == m.positions.size();
  const bool hasColors = item.colors && item.colors->size() == m.positions.size();
  GpuMesh g;
  g.mesh = item.mesh;
  g.uvs1 = item.uvs1;
  g.colors = item.colors;
  g.indexCount = GLsizei(m.indices.size());
  glGenVertexArrays(1, &g.vao);
  glGenBuffers(2, g.buffers);
  glBindVertexArray(g.vao);
  // One buffer, tightly packed arrays: positions | normals | tangents | uvs | uvs1 | colours
  // (the UV sets and colours where present; a missing set reads the constant (0, 0), missing
  // colours (1, 1, 1, 1)).
  const std::size_t pBytes = m.positions.size() * sizeof(glm::vec3);
  const std::size_t nBytes = m.normals.size() * sizeof(glm::vec3);
  const std::size_t tBytes = m.tangents.size() * sizeof(glm::vec4);
  const std::size_t uBytes = hasUvs ? m.uvs.size() * sizeof(glm::vec2) : 0;
  const std::size_t u1Bytes = hasUvs1 ? item.uvs1->size() * sizeof(glm::vec2) : 0;
  const std::size_t cBytes = hasColors ? item.colors->size() * sizeof(glm::vec4) : 0;
  const std::size_t uOffset = pBytes + nBytes + tBytes, u1Offset = uOffset + uBytes, cOffset = u1Offset + u1Bytes;
  glBindBuffer(GL_ARRAY_BUFFER, g.buffers[0]);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(cOffset + cBytes), nullptr, GL_STATIC_DRAW);
  glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(pBytes), m.positions.data());
  glBufferSubData(GL_ARRAY_BUFFER, GLintptr(pBytes), GLsizeiptr(nBytes), m.normals.data());
  glBufferSubData(GL_ARRAY_BUFFER, GLintptr(pBytes + nBytes), GLsizeiptr(tBytes), m.tangents.data());
  if (hasUvs) glBufferSubData(GL_ARRAY_BUFFER, GLintptr(uOffset), GLsizeiptr(uBytes), m.uvs.data());
  if (hasUvs1) glBufferSubData(GL_ARRAY_BUFFER, GLintptr(u1Offset), GLsizeiptr(u1Bytes), item.uvs1->data());
  if (hasColors) glBufferSubData(GL_ARRAY_BUFFER, GLintptr(cOffset), GLsizeiptr(cBytes), item.colors->data());
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, reinterpret_cast<const void*>(pBytes));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, 0, reinterpret_cast<const void*>(pBytes + nBytes));
  if (hasUvs) {
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, 0, reinterpret_cast<const void*>(uOffset));
  }
  if (hasUvs1) {
    glEnableVertexAttribArray(4);
    glVertexAttribPointer(4, 2, GL_FLOAT, GL_FALSE, 0, reinterpret_cast<const void*>(u1Offset));
  }
  if (hasColors) {
    glEnableVertexAttribArray(5);
    glVertexAttribPointer(5, 4, GL_FLOAT, GL_FALSE, 0, reinterpret_cast<const void*>(cOffset));
  }
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.buffers[1]);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * sizeof(std::uint32_t)), m.indices.data(),
               GL_STATIC_DRAW);
  glBindVertexArray(0);
  // Disabled arrays read the current generic attribute: (0, 0) UVs, white colours.
  glVertexAttrib4f(3, 0.0f, 0.0f, 0.0f, 1.0f);
  glVertexAttrib4f(4, 0.0f, 0.0f, 0.0f, 1.0f);
  glVertexAttrib4f(5, 1.0f, 1.0f, 1.0f, 1.0f);
  return m_meshes.emplace(key, std::move(g)).first->second;
}

GLuint GlRenderer::uploadTexture(const std::shared_ptr<const Texture>& texture) {
  auto it = m_textures.find(texture.get());
  if (it != m_textures.end()) return it->second.id;
  const Texture& t = *texture;
  SHADELAB_ASSERT(!t.levels.empty(), "gl::GlRenderer::uploadTexture(): texture has no levels");
  GLint maxSize = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
  const MipLevel& base = t.levels[0];
  if (base.width > maxSize || base.height > maxSize)
    throw Error("a " + std::to_string(base.width) + "x" + std::to_string(base.height) +
                " texture exceeds this OpenGL implementation's limit of " + std::to_string(maxSize) +
                " (GL_MAX_TEXTURE_SIZE); use --backend cpu");
  GpuTexture g;
  g.texture = texture;
  glGenTextures(1, &g.id);
  glBindTexture(GL_TEXTURE_2D, g.id);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  // Our own box-filtered levels (core/texture.h), not glGenerateMipmap, so the CPU backend
  // filters the very same texels; RGBA32F keeps them exact. Row 0 (the image's top) goes
  // first: GL's t = 0 is then the top row, the UV convention of the importers.
  for (std::size_t i = 0; i < t.levels.size(); ++i) {
    const MipLevel& l = t.levels[i];
    glTexImage2D(GL_TEXTURE_2D, GLint(i), GL_RGBA32F, l.width, l.height, 0, GL_RGBA, GL_FLOAT, l.texels.data());
  }
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, GLint(t.levels.size()) - 1);
  glBindTexture(GL_TEXTURE_2D, 0);
  return m_textures.emplace(texture.get(), std::move(g)).first->second.id;
}

GLuint GlRenderer::sampler(Wrap wrapS, Wrap wrapT) {
  auto it = m_samplers.find({wrapS, wrapT});
  if (it != m_samplers.end()) return it->second;
  GLuint id = 0;
  glGenSamplers(1, &id);
  glSamplerParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glSamplerParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glSamplerParameteri(id, GL_TEXTURE_WRAP_S, glWrap(wrapS));
  glSamplerParameteri(id, GL_TEXTURE_WRAP_T, glWrap(wrapT));
  return m_samplers.emplace(std::make_pair(wrapS, wrapT), id).first->second;
}

void GlRenderer::setTextureUniforms(Program& p, const scene::MaterialTextures& textures) {
  for (std::size_t slotIndex = 0; slotIndex < std::size(kTextureSlots); ++slotIndex) {
    const TextureSlotInfo& info = kTextureSlots[slotIndex];
    const int unit = materialUnit(int(slotIndex));
    const std::optional<scene::TextureBinding>& b = textures.*info.binding;
    const std::string slot = info.slot;
    glActiveTexture(GLenum(GL_TEXTURE0 + unit));
    if (b && b->texture) {
      glBindTexture(GL_TEXTURE_2D, uploadTexture(b->texture));
      glBindSampler(GLuint(unit), sampler(b->wrapS, b->wrapT));
      glUniform1i(p.uniform(slot + "uvSet"), b->texCoord == 1 ? 1 : 0);
      // glm is column-major: row r is (m[0][r], m[1][r], m[2][r]).
      const glm::mat3& m = b->uvTransform;
      glUniform3f(p.uniform(slot + "row0"), m[0][0], m[1][0], m[2][0]);
      glUniform3f(p.uniform(slot + "row1"), m[0][1], m[1][1], m[2][1]);
      glUniform2f(p.uniform(slot + "size"), float(b->texture->levels[0].width), float(b->texture->levels[0].height));
    } else {
      glBindTexture(GL_TEXTURE_2D, 0);
      glBindSampler(GLuint(unit), 0);
      glUniform1i(p.uniform(slot + "uvSet"), -1);
    }
    glUniform1i(p.uniform(info.map), unit);
  }
  glActiveTexture(GL_TEXTURE0);
  glUniform1f(p.uniform("u_normalScale"), textures.normal ? textures.normal->scale : 1.0f);
  glUniform1f(p.uniform("u_clearcoatNormalScale"), textures.clearcoatNormal ? textures.clearcoatNormal->scale : 1.0f);
  glUniform1f(p.uniform("u_occlusionStrength"), textures.occlusion ? textures.occlusion->scale : 0.0f);
  glUniform1i(p.uniform("u_alphaMode"), int(textures.alphaMode));
  glUniform1f(p.uniform("u_alphaCutoff"), textures.alphaCutoff);
}

void GlRenderer::releaseUnusedMeshes() {
  m_backSides.prune();
  for (auto it = m_textures.begin(); it != m_textures.end();) {
    if (it->second.texture.use_count() == 1) {
      glDeleteTextures(1, &it->second.id);
      it = m_textures.erase(it);
    } else {
      ++it;
    }
  }
  for (auto it = m_meshes.begin(); it != m_meshes.end();) {
    if (it->second.mesh.use_count() == 1 && (!it->second.uvs1 || it->second.uvs1.use_count() == 1) &&
        (!it->second.colors || it->second.colors.use_count() == 1)) {
      glDeleteVertexArrays(1, &it->second.vao);
      glDeleteBuffers(2, it->second.buffers);
      it = m_meshes.erase(it);
    } else {
      ++it;
    }
  }
}

void GlRenderer::destroyTarget() {
  Target& t = m_target;
  glDeleteFramebuffers(1, &t.msFbo);
  glDeleteRenderbuffers(1, &t.msColor);
  glDeleteRenderbuffers(1, &t.msDepth);
  glDeleteFramebuffers(1, &t.fbo);
  glDeleteRenderbuffers(1, &t.color);
  glDeleteRenderbuffers(1, &t.depth);
  t = Target{};
}

void GlRenderer::ensureTarget(int width, int height, int samples) {
  if (m_target.width == width && m_target.height == height && m_target.samples == samples) return;
  destroyTarget();
  // What the driver says it can do, checked before asking; what it then cannot allocate
  // (llvmpipe refuses a render target above its memory limit with an incomplete status)
  // is refused alike: an input the OpenGL implementation cannot render, with advice.
  GLint maxRenderbuffer = 0, maxViewport[2] = {0, 0};
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &maxRenderbuffer);
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, maxViewport);
  const int maxWidth = std::min(maxRenderbuffer, maxViewport[0]), maxHeight = std::min(maxRenderbuffer, maxViewport[1]);
  const double bytes = double(width) * double(height) * (samples > 1 ? 20.0 * samples + 20.0 : 20.0);
  const std::string what = std::to_string(width) + "x" + std::to_string(height) + " image with " +
                           std::to_string(samples) + (samples == 1 ? " sample" : " samples");
  const std::string advice = "; use a smaller render.width/height (--width, --height)" +
                             std::string(samples > 1 ? " or fewer samples" : "") +
                             ", or --backend cpu (up to 16384x16384)";
  if (width > maxWidth || height > maxHeight)
    throw Error("render: a " + what + " exceeds this OpenGL implementation's limit of " + std::to_string(maxWidth) +
                    "x" + std::to_string(maxHeight) + " (GL_MAX_RENDERBUFFER_SIZE, GL_MAX_VIEWPORT_DIMS)" + advice,
                ErrorKind::BadInput);
  for (int i = 0; i < 16 && glGetError() != GL_NO_ERROR; ++i) {
  }  // drain earlier errors, so that the checks below see only the allocation's
  Target& t = m_target;
  t.width = width;
  t.height = height;
  t.samples = samples;
  auto makeFbo = [&](GLuint& fbo, GLuint& color, GLuint& depth, int s) {
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(1, &color);
    glBindRenderbuffer(GL_RENDERBUFFER, color);
    // Float colour so the resolve averages unclamped linear values, as the CPU backend does.
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_RGBA32F, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
    glGenRenderbuffers(1, &depth);
    glBindRenderbuffer(GL_RENDERBUFFER, depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, s, GL_DEPTH_COMPONENT32F, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
    const GLenum error = glGetError();
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (error == GL_NO_ERROR && status == GL_FRAMEBUFFER_COMPLETE) return;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    destroyTarget();
    throw Error("render: this OpenGL implementation could not allocate the framebuffers of a " + what + " (" +
                    scene::humanBytes(bytes) + " of RGBA32F colour and 32-bit depth; " +
                    (error != GL_NO_ERROR ? glCodeText(error) : "status " + glCodeText(status)) + ")" + advice,
                ErrorKind::BadInput);
  };
  if (samples > 1) makeFbo(t.msFbo, t.msColor, t.msDepth, samples);
  makeFbo(t.fbo, t.color, t.depth, 0);
}

void GlRenderer::readPixels(int width, int height, GLenum format, int channels, float* out) const {
  // In bands of rows: one glReadPixels of 2^31 bytes or more crashes in drivers that count
  // bytes in an int (llvmpipe, 16384x8192 RGBA32F).
  const std::size_t rowBytes = std::size_t(width) * std::size_t(channels) * sizeof(float);
  const int bandRows = int(std::clamp<std::size_t>(m_readbackBandBytes / rowBytes, 1, std::size_t(height)));
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  for (int y = 0; y < height; y += bandRows) {
    const int rows = std::min(bandRows, height - y);
    glReadPixels(0, y, width, rows, format, GL_FLOAT,
                 out + std::size_t(y) * std::size_t(width) * std::size_t(channels));
  }
}

void GlRenderer::destroyShadowMaps() {
  m_shadowMapsCurrent = false;
  glDeleteTextures(1, &m_shadowMaps.texture);
  glDeleteFramebuffers(1, &m_shadowMaps.fbo);
  glDeleteRenderbuffers(1, &m_shadowMaps.depth);
  m_shadowMaps = ShadowMaps{};
}

void GlRenderer::ensureShadowMaps(int size, int layers) {
  if (m_shadowMaps.size == size && m_shadowMaps.layers == layers) return;
  destroyShadowMaps();
  GLint maxSize = 0, maxLayers = 0;
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
  glGetIntegerv(GL_MAX_ARRAY_TEXTURE_LAYERS, &maxLayers);
  if (size > maxSize)
    throw Error("shadows: map_size " + std::to_string(size) + " exceeds this OpenGL implementation's limit of " +
                std::to_string(maxSize) + " (GL_MAX_TEXTURE_SIZE); use a smaller map_size or --backend cpu");
  if (layers > maxLayers)
    throw Error("shadows: " + std::to_string(layers) +
                " shadow map layers exceed this OpenGL implementation's limit of " + std::to_string(maxLayers) +
                " (GL_MAX_ARRAY_TEXTURE_LAYERS)");
  // Drain earlier errors so that the check below reports only the allocation's.
  for (int i = 0; i < 16 && glGetError() != GL_NO_ERROR; ++i) {
  }
  ShadowMaps& m = m_shadowMaps;
  m.size = size;
  m.layers = layers;
  glActiveTexture(GL_TEXTURE0 + kShadowMapUnit);
  glGenTextures(1, &m.texture);
  glBindTexture(GL_TEXTURE_2D_ARRAY, m.texture);
  glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_R32F, size, size, layers, 0, GL_RED, GL_FLOAT, nullptr);
  // Only texelFetch reads it; nearest and no mipmaps make the texture complete.
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glActiveTexture(GL_TEXTURE0);
  glGenRenderbuffers(1, &m.depth);
  glBindRenderbuffer(GL_RENDERBUFFER, m.depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, size, size);
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) {
    const double megabytes = double(size) * double(size) * 4.0 * double(layers + 1) / (1024.0 * 1024.0);
    destroyShadowMaps();
    throw Error("shadows: " + std::to_string(layers) + " shadow map layers of " + std::to_string(size) + "x" +
                std::to_string(size) + " (" + std::to_string(int(megabytes)) +
                " MiB) could not be allocated (OpenGL error " + glCodeText(err) + "); use a smaller map_size");
  }
  glGenFramebuffers(1, &m.fbo);
}

const scene::ShadowSetup& GlRenderer::cachedShadowSetup(const scene::PreparedScene& scene) {
  ShadowKey key;
  key.geometry.reserve(scene.items.size());
  for (const scene::DrawItem& item : scene.items) key.geometry.emplace_back(item.mesh, item.worldFromObject);
  key.lights.reserve(scene.lights.size());
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const scene::Light& l = scene.lights[i];
    const shading::PunctualLight& resolved = scene.shadingLights.at(i);
    key.lights.push_back({l.type, l.outerCone, l.shadows, resolved.position, resolved.direction});
  }
  if (m_shadowKey && *m_shadowKey == key) return m_shadowSetup;
  m_shadowKey.reset();  // computeShadowSetup may throw: no stale setup under a new key
  m_shadowMapsCurrent = false;
  m_shadowSetup = scene::computeShadowSetup(scene);
  m_shadowKey = std::move(key);
  return m_shadowSetup;
}

const scene::ShadowSetup& GlRenderer::shadowSetupFor(const scene::PreparedScene& scene) {
  const scene::ShadowSetup& setup = cachedShadowSetup(scene);
  for (const scene::LightShadow& ls : setup.lights)
    if (ls.settings.filter == scene::ShadowFilter::Exact)
      throw Error(filePrefix(scene) + "lights[" + std::to_string(ls.light) +
                      "].shadows.filter: filter 'exact' needs --backend cpu (it ray casts; the OpenGL "
                      "backend has 'hard', 'pcf' and 'pcss')",
                  ErrorKind::Usage);
  return setup;
}

void GlRenderer::renderShadowMaps(const scene::PreparedScene& scene, const scene::ShadowSetup& setup) {
  m_shadowMapsCurrent = false;  // until every layer is drawn
  GLint drawFbo = 0, readFbo = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &drawFbo);
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &readFbo);
  ensureShadowMaps(setup.layerSize, setup.layerCount);
  if (!m_shadowDepthProgram) {
    const std::vector<std::string> frag = {"shading/cube_face.glsl", "gl/shadow_maps.glsl", "shading/shadow.glsl",
                                           "gl/shadow_depth.frag"};
    m_shadowDepthProgram = std::make_unique<Program>(
        "shadow depth",
        std::vector<StageSource>{{GL_VERTEX_SHADER, {"gl/shadow_depth.vert"}}, {GL_FRAGMENT_SHADER, frag}},
        std::vector<std::string>{});
  }
  Program& p = *m_shadowDepthProgram;
  p.use();
  glBindFramebuffer(GL_FRAMEBUFFER, m_shadowMaps.fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m_shadowMaps.depth);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);  // both faces cast: open meshes (planes) too
  glDisable(GL_SCISSOR_TEST);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glClearColor(1.0f, 1.0f, 1.0f, 1.0f);
  glClearDepth(1.0);
  for (const scene::LightShadow& ls : setup.lights) {
    if (ls.layerCount == 0) continue;
    setShadowLight(p, "u_shadow.", ls.params);
    glViewport(0, 0, ls.settings.mapSize, ls.settings.mapSize);
    for (int i = 0; i < ls.layerCount; ++i) {
      glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, m_shadowMaps.texture, 0, ls.params.layer + i);
      const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
      if (status != GL_FRAMEBUFFER_COMPLETE)
        throw Error("OpenGL shadow map framebuffer is incomplete (status " + glCodeText(status) + ")",
                    ErrorKind::Internal);
      glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
      glUniformMatrix4fv(p.uniform("u_layerClipFromWorld"), 1, GL_FALSE,
                         glm::value_ptr(ls.layerClipFromWorld[std::size_t(i)]));
      for (const scene::DrawItem& item : scene.items) {
        GpuMesh& g = upload(item);
        glUniformMatrix4fv(p.uniform("u_worldFromObject"), 1, GL_FALSE, glm::value_ptr(item.worldFromObject));
        glBindVertexArray(g.vao);
        glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
      }
    }
  }
  glBindVertexArray(0);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, GLuint(drawFbo));
  glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(readFbo));
  m_shadowMapsCurrent = true;  // setup is m_shadowSetup (every caller passes the cached one)
}

void GlRenderer::setShadowUniforms(Program& p, const scene::ShadowSetup& setup) {
  glActiveTexture(GL_TEXTURE0 + kShadowMapUnit);
  glBindTexture(GL_TEXTURE_2D_ARRAY, m_shadowMaps.texture);
  glActiveTexture(GL_TEXTURE0);
  glUniform1i(p.uniform("u_shadowMaps"), kShadowMapUnit);
  const std::size_t count = std::min<std::size_t>(setup.lightShadow.size(), scene::kMaxLights);
  for (std::size_t i = 0; i < count; ++i)
    glUniform1i(p.uniform("u_lightShadow[" + std::to_string(i) + "]"), setup.lightShadow[i]);
  for (std::size_t k = 0; k < setup.lights.size(); ++k)
    setShadowLight(p, "u_shadows[" + std::to_string(k) + "].", setup.lights[k].params);
}

std::vector<Image> GlRenderer::shadowMapImages(const scene::PreparedScene& scene) {
  const scene::ShadowSetup& setup = cachedShadowSetup(scene);  // exact lights have no map
  if (!setup.hasMaps()) return {};
  if (!(m_reuseShadowMaps && m_shadowMapsCurrent)) renderShadowMaps(scene, setup);
  GLint readFbo = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &readFbo);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m_shadowMaps.fbo);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  std::vector<Image> images(std::size_t(setup.layerCount));
  std::vector<float> texels;
  for (const scene::LightShadow& ls : setup.lights) {
    const int n = ls.settings.mapSize;
    texels.resize(std::size_t(n) * std::size_t(n));
    for (int i = 0; i < ls.layerCount; ++i) {
      glFramebufferTextureLayer(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, m_shadowMaps.texture, 0,
                                ls.params.layer + i);
      readPixels(n, n, GL_RED, 1, texels.data());
      Image& img = images[std::size_t(ls.params.layer + i)];
      img = Image(n, n);
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const float d = texels[std::size_t(y) * std::size_t(n) + std::size_t(x)];
          img.at(x, n - 1 - y) = glm::vec4(d, d, d, 1.0f);
        }
    }
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, GLuint(readFbo));
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR)
    throw Error("OpenGL error " + glCodeText(err) + " while reading shadow maps", ErrorKind::Internal);
  return images;
}

void GlRenderer::setFrameUniforms(Program& p, const scene::PreparedScene& scene) {
  glUniformMatrix4fv(p.uniform("u_clipFromWorld"), 1, GL_FALSE, glm::value_ptr(scene.clipFromWorld));
  setVec3(p, "u_eye", scene.eye);
  setVec3(p, "u_towardCamera", scene.towardCamera);
  glUniform1i(p.uniform("u_orthographic"), scene.orthographic ? 1 : 0);
  const int count = int(std::min<std::size_t>(scene.shadingLights.size(), scene::kMaxLights));
  glUniform1i(p.uniform("u_lightCount"), count);
  for (int i = 0; i < count; ++i) {
    const shading::PunctualLight& l = scene.shadingLights[std::size_t(i)];
    const std::string base = "u_lights[" + std::to_string(i) + "].";
    glUniform1i(p.uniform(base + "type"), l.type);
    setVec3(p, base + "radiance", l.radiance);
    setVec3(p, base + "position", l.position);
    setVec3(p, base + "direction", l.direction);
    setVec3(p, base + "attenuation", l.attenuation);
    glUniform1f(p.uniform(base + "cosInner"), l.cosInner);
    glUniform1f(p.uniform(base + "cosOuter"), l.cosOuter);
  }
  m_environment->bindTables(p);
  if (scene.environment) m_environment->bindEnvironment(p, scene.environmentLighting);
}

void GlRenderer::setMaterialUniforms(Program& p, const scene::Material& material) {
  const shading::MaterialShading shading = material.shading();
  const shading::SurfaceMaterial& m = shading.surface;
  glUniform1i(p.uniform("u_material.model"), m.model);
  setVec3(p, "u_material.ambient", m.ambient);
  setVec3(p, "u_material.diffuse", m.diffuse);
  setVec3(p, "u_material.specular", m.specular);
  glUniform1f(p.uniform("u_material.shininess"), m.shininess);
  setVec3(p, "u_material.baseColor", m.baseColor);
  glUniform1f(p.uniform("u_material.metallic"), m.metallic);
  glUniform1f(p.uniform("u_material.roughness"), m.roughness);
  glUniform1f(p.uniform("u_material.reflectance"), m.reflectance);
  setVec3(p, "u_material.specularColor", m.specularColor);
  glUniform1f(p.uniform("u_material.specularWeight"), m.specularWeight);
  glUniform1f(p.uniform("u_material.clearcoat"), m.clearcoat);
  glUniform1f(p.uniform("u_material.clearcoatRoughness"), m.clearcoatRoughness);
  setVec3(p, "u_material.clearcoatNormal", m.clearcoatNormal);
  setVec3(p, "u_material.sheenColor", m.sheenColor);
  glUniform1f(p.uniform("u_material.sheenRoughness"), m.sheenRoughness);
  glUniform1f(p.uniform("u_material.anisotropy"), m.anisotropy);
  glUniform1f(p.uniform("u_material.alphaX"), m.alphaX);
  glUniform1f(p.uniform("u_material.alphaY"), m.alphaY);
  glUniform1f(p.uniform("u_material.energyCompensation"), 0.0f);
  glUniform1i(p.uniform("u_energyCompensation"), shading.energyCompensation ? 1 : 0);
  setVec3(p, "u_emissive", shading.emissive);
  glUniform2f(p.uniform("u_anisotropyRotation"), shading.cosRotation, shading.sinRotation);
  glUniform1f(p.uniform("u_opacity"), material.opacity);
}

RenderResult GlRenderer::render(const scene::PreparedScene& scene) {
  requireRasterShading(scene);
  const scene::RenderSettings& rs = scene.render;
  if (rs.samples > m_maxSamples)
    throw Error(filePrefix(scene) + "render.samples: " + std::to_string(rs.samples) +
                " samples requested; this OpenGL implementation supports at most " + std::to_string(m_maxSamples) +
                " (the CPU backend supports 8: --backend cpu)");
  ensureTarget(rs.width, rs.height, rs.samples);
  glBindFramebuffer(GL_FRAMEBUFFER, rs.samples > 1 ? m_target.msFbo : m_target.fbo);
  if (rs.samples > 1) glEnable(GL_MULTISAMPLE);
  else glDisable(GL_MULTISAMPLE);
  RenderResult result;
  result.stats = draw(scene, 0, 0, rs.width, rs.height);
  const auto finishStart = std::chrono::steady_clock::now();
  glFinish();  // the frame is done when the pixels are
  result.stats.frameMilliseconds +=
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - finishStart).count();

  if (rs.samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m_target.msFbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m_target.fbo);
    glBlitFramebuffer(0, 0, rs.width, rs.height, 0, 0, rs.width, rs.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m_target.fbo);
  result.image = Image(rs.width, rs.height, Image::kUninitialized);  // glReadPixels writes every pixel
  readPixels(rs.width, rs.height, GL_RGBA, 4, &result.image.pixels().data()->x);
  result.image.flipVertically();  // GL reads the bottom row first
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) throw Error("OpenGL error " + glCodeText(err) + " while rendering", ErrorKind::Internal);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return result;
}

RenderStats GlRenderer::draw(const scene::PreparedScene& input, int x, int y, int w, int h) {
  const scene::PreparedScene& scene = m_backSides.expand(input);
  const scene::RenderSettings& rs = scene.render;
  const scene::ShadowSetup& shadows = shadowSetupFor(scene);
  const bool environment = scene.environment != nullptr;
  m_environment->ensure(scene.environment);  // uploads a new map (a size past the limit throws)
  // Compiled (on first use) before the queries begin; a compile error throws from here.
  const bool anyTextured = std::any_of(scene.items.begin(), scene.items.end(),
                                       [](const scene::DrawItem& item) { return item.textures != nullptr; });
  const bool anyUntextured = std::any_of(scene.items.begin(), scene.items.end(),
                                         [](const scene::DrawItem& item) { return item.textures == nullptr; });
  if (anyUntextured) program(rs.shading, rs.interpolation, shadows.hasMaps(), false, environment);
  if (anyTextured) program(rs.shading, rs.interpolation, shadows.hasMaps(), true, environment);
  glViewport(x, y, w, h);
  glEnable(GL_SCISSOR_TEST);
  glScissor(x, y, w, h);
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDepthRange(0.0, 1.0);
  glFrontFace(GL_CCW);
  glClearColor(rs.background.x, rs.background.y, rs.background.z, 0.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);

  const auto wallStart = std::chrono::steady_clock::now();  // the frame, without compiling programs
  FrameQueries queries(m_queries, m_hasPipelineStatistics);
  if (shadows.hasMaps() && !(m_reuseShadowMaps && m_shadowMapsCurrent)) {
    renderShadowMaps(scene, shadows);  // restores the framebuffer binding
    glViewport(x, y, w, h);
  }
  if (environment && scene.lights.at(std::size_t(scene.environmentLight)).background)
    m_environment->drawBackground(scene, x, y, w, h);
  // Up to two programs per frame, untextured and textured; each gets the frame's uniforms
  // when first used.
  Program* current = nullptr;
  std::vector<Program*> prepared;
  auto useProgram = [&](bool textures) -> Program& {
    Program& p = program(rs.shading, rs.interpolation, shadows.hasMaps(), textures, environment);
    if (&p != current) {
      p.use();
      current = &p;
    }
    if (std::find(prepared.begin(), prepared.end(), &p) == prepared.end()) {
      setFrameUniforms(p, scene);
      if (shadows.hasMaps()) setShadowUniforms(p, shadows);
      prepared.push_back(&p);
    }
    return p;
  };
  const std::vector<DrawStep> steps = drawOrder(scene);
  for (const DrawStep& step : steps) {
    const scene::DrawItem& item = scene.items[step.item];
    const bool textured = item.textures != nullptr;
    Program& prog = useProgram(textured);
    GpuMesh& g = upload(item);
    setMaterialUniforms(prog, item.material);
    if (textured) setTextureUniforms(prog, *item.textures);
    glUniformMatrix4fv(prog.uniform("u_worldFromObject"), 1, GL_FALSE, glm::value_ptr(item.worldFromObject));
    glUniformMatrix3fv(prog.uniform("u_normalFromObject"), 1, GL_FALSE, glm::value_ptr(item.normalFromObject));
    if (step.cull == CullFace::None) {
      glDisable(GL_CULL_FACE);
    } else {
      glEnable(GL_CULL_FACE);
      glCullFace(step.cull == CullFace::Back ? GL_BACK : GL_FRONT);
    }
    if (step.blend) {
      glEnable(GL_BLEND);
      glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
    } else {
      glDisable(GL_BLEND);
      glDepthMask(GL_TRUE);
    }
    glBindVertexArray(g.vao);
    glDrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
  }
  glBindVertexArray(0);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glDepthMask(GL_TRUE);
  for (int slot = 0; slot < int(std::size(kTextureSlots)); ++slot) glBindSampler(GLuint(materialUnit(slot)), 0);

  queries.end();

  RenderStats stats;
  GLuint64 ns = 0;
  glGetQueryObjectui64v(m_queries[0], GL_QUERY_RESULT, &ns);
  if (m_timerMeasuresGpu && ns > 0) stats.gpuMilliseconds = double(ns) * 1e-6;
  if (m_hasPipelineStatistics) {
    GLuint64 v = 0;
    glGetQueryObjectui64v(m_queries[1], GL_QUERY_RESULT, &v);
    stats.vertexInvocations = v;
    glGetQueryObjectui64v(m_queries[2], GL_QUERY_RESULT, &v);
    stats.fragmentInvocations = v;
    glGetQueryObjectui64v(m_queries[3], GL_QUERY_RESULT, &v);
    stats.trianglesDrawn = v;
    stats.hasPipelineStatistics = true;
  }
  stats.frameMilliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wallStart).count();
  return stats;
}

}  // namespace shadelab::render::gl
