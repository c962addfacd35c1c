// The OpenGL 3.3 core backend: draws a PreparedScene into an offscreen framebuffer (MSAA
// resolved) and reads it back as linear float RGBA. Needs a current context; creates none.
// Lights with shadows get shadow maps (scene/shadow_setup.h, docs/shadows.md), rendered
// before each draw (the viewer: only when their setup changed, setReuseShadowMaps) into one
// R32F texture array and sampled by shaders/shading/shadow.glsl. The setup itself is
// computed again only when the casters or lights changed.
// Items with MaterialTextures draw with a TEXTURES program: each texture's mip chain is
// uploaded as given (RGBA32F, top row first) and sampled with GL_LINEAR_MIPMAP_LINEAR at the
// level of detail of shaders/shading/texture.glsl (docs/import.md, "Rendering textures").
#pragma once

#include <shadelab/render/backend.h>
#include <shadelab/scene/back_sides.h>
#include <shadelab/scene/shadow_setup.h>

#include <epoxy/gl.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace shadelab::render::gl {

class Program;
class EnvironmentTextures;

class GlRenderer {
 public:
  explicit GlRenderer(int maxSamples);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  // Renders offscreen (MSAA resolved) and reads the image back. Throws Error(Usage) when a
  // light's shadow filter is "exact" (ray cast: the CPU backend's).
  RenderResult render(const scene::PreparedScene& scene);

  // Draws into the currently bound draw framebuffer, inside the viewport (x, y, w, h) in
  // its pixels (GL window coordinates), clearing that rectangle first (scissored). For the
  // viewer, which draws straight into a window. Returns GL time and statistics; the scene's
  // width/height are ignored in favour of w/h (the aspect ratio comes from the caller's
  // PreparedScene matrices).
  RenderStats draw(const scene::PreparedScene& scene, int x, int y, int w, int h);

  // The program used for a shading frequency and interpolation, with or without shadow
  // lookups, material textures and an environment light (compiled on first use). Scenes
  // without shadows use the shadowless one; items without textures the untextured one.
  Program& program(scene::Shading shading, scene::Interpolation interpolation, bool shadows = false,
                   bool textures = false, bool environment = false);

  // The scene's shadow maps, rendered as for a frame and read back: one image per layer in
  // scene::shadowLayerNames order, each mapSize x mapSize of its light, grey = the stored
  // light depth (shading::shadowDepth: 0 near, 1 far or nothing), alpha 1, row 0 the top
  // (the light's window row mapSize - 1). Empty when no light has a map. For
  // `shadelab render --debug shadow-map`.
  std::vector<Image> shadowMapImages(const scene::PreparedScene& scene);

  // Drops uploaded meshes and textures that no scene references any more.
  void releaseUnusedMeshes();

  // Off (the default): every draw renders the shadow maps, so each draw's GL time and
  // statistics are the whole frame's (`shadelab render`, the lab's sweeps). On (the viewer):
  // the maps are rendered again only when what they depend on changed (the shadow setup's
  // key, below), as a camera move does not change them.
  void setReuseShadowMaps(bool reuse) { m_reuseShadowMaps = reuse; }

  // How many textures are uploaded (for tests of the cache).
  std::size_t uploadedTextureCount() const { return m_textures.size(); }

  // Images are read back in bands of at most this many bytes (at least one row each); for
  // tests of the banding.
  void setReadbackBandBytes(std::size_t bytes) { m_readbackBandBytes = bytes; }

 private:
  struct GpuMesh {
    std::shared_ptr<const geometry::Mesh> mesh;            // keeps the key alive
    std::shared_ptr<const std::vector<glm::vec2>> uvs1;    // likewise (may be null)
    std::shared_ptr<const std::vector<glm::vec4>> colors;  // likewise (may be null)
    GLuint vao = 0;
    GLuint buffers[2] = {0, 0};
    GLsizei indexCount = 0;
  };
  struct GpuTexture {
    std::shared_ptr<const Texture> texture;  // keeps the key alive
    GLuint id = 0;
  };
  struct Target {
    int width = 0, height = 0, samples = 0;
    GLuint msFbo = 0, msColor = 0, msDepth = 0;  // multisampled (samples > 1)
    GLuint fbo = 0, color = 0, depth = 0;        // single-sampled, read back
  };

  GpuMesh& upload(const scene::DrawItem& item);
  GLuint uploadTexture(const std::shared_ptr<const Texture>& texture);
  GLuint sampler(Wrap wrapS, Wrap wrapT);
  void setTextureUniforms(Program& p, const scene::MaterialTextures& textures);
  // Throws Error(BadInput) with advice when the size exceeds the driver's reported limits
  // or the driver cannot allocate it.
  void ensureTarget(int width, int height, int samples);
  // glReadPixels of the bound read framebuffer's (0, 0, width, height), in bands.
  void readPixels(int width, int height, GLenum format, int channels, float* out) const;
  void destroyTarget();
  void setFrameUniforms(Program& p, const scene::PreparedScene& scene);
  void setMaterialUniforms(Program& p, const scene::Material& material);
  // What scene::computeShadowSetup reads that can change between frames: each item's mesh
  // (held, so the key stays alive; meshes are immutable) and placement, and each light's
  // type, outer cone, shadow settings and resolved position and direction.
  struct ShadowLightKey {
    int type = 0;
    float outerCone = 0.0f;
    std::optional<scene::ShadowSettings> shadows;
    glm::vec3 position{0.0f}, direction{0.0f};
    bool operator==(const ShadowLightKey&) const = default;
  };
  struct ShadowKey {
    std::vector<std::pair<std::shared_ptr<const geometry::Mesh>, glm::mat4>> geometry;
    std::vector<ShadowLightKey> lights;
    bool operator==(const ShadowKey&) const = default;
  };
  // The scene's shadow setup, computed again only when its key changed (a walk over every
  // caster's vertices, which the viewer would otherwise pay each frame on large meshes).
  const scene::ShadowSetup& cachedShadowSetup(const scene::PreparedScene& scene);
  // The same for a scene about to be drawn; throws for filter "exact".
  const scene::ShadowSetup& shadowSetupFor(const scene::PreparedScene& scene);
  void ensureShadowMaps(int size, int layers);
  void destroyShadowMaps();
  // Renders every layer; restores the draw framebuffer binding it found.
  void renderShadowMaps(const scene::PreparedScene& scene, const scene::ShadowSetup& setup);
  void setShadowUniforms(Program& p, const scene::ShadowSetup& setup);

  int m_maxSamples;
  std::map<std::string, std::unique_ptr<Program>> m_programs;
  std::map<std::tuple<const geometry::Mesh*, const std::vector<glm::vec2>*, const std::vector<glm::vec4>*>, GpuMesh>
      m_meshes;
  std::map<const Texture*, GpuTexture> m_textures;
  std::map<std::pair<Wrap, Wrap>, GLuint> m_samplers;  // sampler objects per wrap pair
  Target m_target;
  struct ShadowMaps {
    int size = 0, layers = 0;
    GLuint texture = 0;  // GL_TEXTURE_2D_ARRAY, R32F, size^2 x layers
    GLuint fbo = 0, depth = 0;
  };
  ShadowMaps m_shadowMaps;
  std::optional<ShadowKey> m_shadowKey;  // of m_shadowSetup
  scene::ShadowSetup m_shadowSetup;
  bool m_shadowMapsCurrent = false;  // m_shadowMaps hold the maps of m_shadowSetup
  bool m_reuseShadowMaps = false;
  scene::BackSides m_backSides;  // double-sided items' back sides (scene/back_sides.h)
  std::unique_ptr<Program> m_shadowDepthProgram;
  std::unique_ptr<EnvironmentTextures> m_environment;  // the DFG table, the environment's maps
  GLuint m_queries[4] = {0, 0, 0, 0};
  bool m_hasPipelineStatistics = false;
  bool m_timerMeasuresGpu = false;  // a hardware GPU: the timer query is the frame's GPU time
  std::size_t m_readbackBandBytes = std::size_t(64) << 20;
};

}  // namespace shadelab::render::gl
