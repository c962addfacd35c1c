// Shadow maps on the OpenGL backend (llvmpipe), what only it does: no acne on planes facing
// each kind of light, the six faces of a point light's cube map, spot cones, filters' edges,
// its map images, the refusal of filter exact, its cached shadow setup. The behaviour both
// backends share: render/shadows_test.cpp. Small images; each needs an EGL context and fails
// without one, unless SHADELAB_SKIP_GL=1 opts out.
#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/core/error.h>
#include <shadelab/render/gl/context_egl.h>
#include <shadelab/render/gl/gl_renderer.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/shadow_setup.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <set>

namespace shadelab {
namespace {

using scene::ShadowFilter;
using test::cubeOnAFloorFromAbove;
using test::directionalLight;
using test::intersectionOverUnion;
using test::kCubeShadowSunDirection;
using test::primitiveObject;
using test::shadowSettings;
using test::topDownCamera;
using test::whiteLambertScene;
using test::whitePlaneFromAbove;

class GlShadows : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (test::glTestsSkipped()) return;
    s_context = render::gl::HeadlessContext::create("auto");
    s_context->makeCurrent();
    s_renderer = std::make_unique<render::gl::GlRenderer>(s_context->info().maxSamples);
  }
  static void TearDownTestSuite() {
    if (!s_context) return;
    s_context->makeCurrent();
    s_renderer.reset();
    s_context.reset();
  }
  void SetUp() override {
    if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  }
  // The linear image (not tone mapped).
  static Image render(const scene::Scene& s) {
    s_context->makeCurrent();
    return s_renderer->render(scene::prepareScene(s)).image;
  }
  static std::vector<Image> shadowMaps(const scene::Scene& s) {
    s_context->makeCurrent();
    return s_renderer->shadowMapImages(scene::prepareScene(s));
  }

  static std::unique_ptr<render::gl::HeadlessContext> s_context;
  static std::unique_ptr<render::gl::GlRenderer> s_renderer;
};
std::unique_ptr<render::gl::HeadlessContext> GlShadows::s_context;
std::unique_ptr<render::gl::GlRenderer> GlShadows::s_renderer;

TEST_F(GlShadows, ExactFilterNeedsTheCpuBackend) {
  scene::Scene s = cubeOnAFloorFromAbove(shadowSettings(ShadowFilter::Exact, 256), 32);
  try {
    render(s);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("lights[0].shadows.filter: filter 'exact' needs --backend cpu"));
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
  }
  EXPECT_TRUE(shadowMaps(s).empty());  // no map to show
}

// The renderer keeps the shadow setup (and, when asked to, the maps) while the casters and
// lights stay; each change of what they depend on must show as a fresh renderer draws it.
TEST_F(GlShadows, TheCachedShadowSetupFollowsLightsMeshesAndPlacements) {
  for (const bool reuseMaps : {false, true}) {
    SCOPED_TRACE(reuseMaps ? "maps reused" : "maps rendered each draw");
    s_context->makeCurrent();
    render::gl::GlRenderer cached(s_context->info().maxSamples);
    cached.setReuseShadowMaps(reuseMaps);
    scene::PreparedScene p = scene::prepareScene(cubeOnAFloorFromAbove(shadowSettings(ShadowFilter::Hard, 256), 64));
    const scene::PreparedScene sphere = scene::prepareScene([] {
      scene::Scene s = cubeOnAFloorFromAbove(shadowSettings(ShadowFilter::Hard, 256), 64);
      s.objects[1] = primitiveObject("uv-sphere", {0.0f, 0.5f, 0.0f}, 0.5f, "white");
      return s;
    }());
    Image previous = cached.render(p).image;
    auto expectAsFresh = [&](const char* change) {
      SCOPED_TRACE(change);
      render::gl::GlRenderer fresh(s_context->info().maxSamples);
      const Image expected = fresh.render(p).image;
      const Image got = cached.render(p).image;
      EXPECT_EQ(test::compareImages(got, expected, 0.0).maxAbs, 0.0);
      EXPECT_GT(test::compareImages(got, previous, 0.0).maxAbs, 0.1);  // the shadow did move
      previous = got;
    };
    p.lights[0].direction = glm::normalize(glm::vec3(-1.0f, -1.2f, 0.4f));
    p.shadingLights[0] = scene::resolveLight(p.lights[0]);
    expectAsFresh("light direction");
    p.items[1].worldFromObject =
        glm::translate(glm::mat4(1.0f), glm::vec3(-0.6f, 0.0f, 0.3f)) * p.items[1].worldFromObject;
    expectAsFresh("caster moved");
    p.items[1].mesh = sphere.items[1].mesh;
    expectAsFresh("caster's mesh replaced");
    p.lights[0].shadows->mapSize = 16;
    expectAsFresh("map size");
    // Unchanged: the same picture again.
    EXPECT_EQ(test::compareImages(cached.render(p).image, previous, 0.0).maxAbs, 0.0);
  }
}

// A draw that throws (a shader of the shadow pass, or of the scene, that fails to compile)
// must not leave the GL timer and statistics queries active: the next draw of the same
// renderer works and draws what a fresh one does.
TEST_F(GlShadows, AFailedDrawLeavesNoQueryActive) {
  const scene::PreparedScene p = scene::prepareScene(cubeOnAFloorFromAbove(shadowSettings(ShadowFilter::Pcf, 256), 64));
  s_context->makeCurrent();
  const Image expected = s_renderer->render(p).image;
  for (const char* broken : {"gl/shadow_depth.frag", "gl/scene.frag"}) {
    SCOPED_TRACE(broken);
    test::TempDir dir;
    const std::filesystem::path shaders = dir / "shaders";
    std::filesystem::copy(std::filesystem::path(SHADELAB_SOURCE_DIR) / "shaders", shaders,
                          std::filesystem::copy_options::recursive);
    test::writeTextFile(shaders / broken, "void main() { this is not glsl }\n");
    render::gl::GlRenderer renderer(s_context->info().maxSamples);
    setenv("SHADELAB_SHADER_DIR", shaders.c_str(), 1);
    EXPECT_THROW(renderer.render(p), Error);
    unsetenv("SHADELAB_SHADER_DIR");
    EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
    try {
      const render::RenderResult r = renderer.render(p);  // throws on any GL error, e.g. a query begun twice
      EXPECT_EQ(test::compareImages(r.image, expected, 0.0).maxAbs, 0.0);
      EXPECT_GT(r.stats.frameMilliseconds, 0.0);
    } catch (const Error& e) {
      ADD_FAILURE() << e.what();
    }
  }
}

}  // namespace
}  // namespace shadelab
