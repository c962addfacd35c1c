// The GL backend at the edges of what the driver can do (issue 23): images read back in
// bands, sizes the driver refuses turned into input errors with advice, status codes in hex.
// Every test needs an EGL context: without one it fails, unless SHADELAB_SKIP_GL=1 opts out.
#include "support/render_support.h"

#include <shadelab/render/gl/context_egl.h>
#include <shadelab/render/gl/gl_renderer.h>
#include <shadelab/render/gl/gl_status.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/prepared_scene.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace shadelab {
namespace {

using testing::HasSubstr;

class GlLimits : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
    m_context = render::gl::HeadlessContext::create("auto");
    m_context->makeCurrent();
    m_renderer = std::make_unique<render::gl::GlRenderer>(m_context->info().maxSamples);
  }
  void TearDown() override {
    if (!m_context) return;
    m_context->makeCurrent();
    m_renderer.reset();
  }
  std::unique_ptr<render::gl::HeadlessContext> m_context;
  std::unique_ptr<render::gl::GlRenderer> m_renderer;
};

// The default scene at an odd size, read back in one piece and in bands of 1, 3 and 64
// rows (the last band shorter): the same image to the bit, rows in the same order.
TEST_F(GlLimits, BandedReadbackGivesTheSameImage) {
  scene::Scene s = scene::defaultScene();
  s.render.width = 97;
  s.render.height = 61;
  s.render.samples = 4;
  const scene::PreparedScene p = scene::prepareScene(s);
  const Image whole = m_renderer->render(p).image;
  for (int rows : {1, 3, 64}) {
    m_renderer->setReadbackBandBytes(std::size_t(rows) * 97 * 16);
    const Image banded = m_renderer->render(p).image;
    EXPECT_EQ(test::compareImages(whole, banded, 0.0).maxAbs, 0.0) << rows << " rows per band";
  }
  // Not an empty image: the background corner has alpha 0, the objects cover a good part.
  EXPECT_EQ(whole.at(0, 0).w, 0.0f);
  int covered = 0;
  for (const glm::vec4& px : whole.pixels()) covered += px.w > 0.5f;
  EXPECT_GT(covered, 97 * 61 / 10);
}

// llvmpipe refuses a render target above its memory limit with an incomplete framebuffer:
// 12000x12000 (2.9 GB) and 8192x8192 with 4 samples were internal errors with the status
// printed as a decimal after "0x". Now they are input errors (exit 3) with advice and the
// status named in hex; the renderer renders the next scene normally.
TEST_F(GlLimits, SizesTheDriverCannotAllocateAreInputErrorsWithAdvice) {
  if (m_context->info().glRenderer.find("llvmpipe") == std::string::npos)
    GTEST_SKIP() << "another driver may allocate these: " << m_context->info().glRenderer;
  for (auto [w, h, samples] : {std::tuple{12000, 12000, 1}, std::tuple{8192, 8192, 4}}) {
    scene::Scene s = scene::cubeScene();
    s.render.width = w;
    s.render.height = h;
    s.render.samples = samples;
    try {
      m_renderer->render(scene::prepareScene(s));
      ADD_FAILURE() << "no error for " << w << "x" << h;
    } catch (const Error& e) {
      EXPECT_EQ(e.exitCode(), ExitCode::BadInput);
      EXPECT_THAT(e.what(), HasSubstr("could not allocate the framebuffers of a " + std::to_string(w) + "x" +
                                      std::to_string(h) + " image"));
      EXPECT_THAT(e.what(), HasSubstr("GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT (0x8CD6)"));
      EXPECT_THAT(e.what(), HasSubstr("--backend cpu"));
    }
  }
  scene::Scene small = scene::cubeScene();
  small.render.width = 32;
  small.render.height = 32;
  EXPECT_EQ(m_renderer->render(scene::prepareScene(small)).image.width(), 32);
}

TEST(GlStatus, CodesAreNamedInHex) {
  EXPECT_EQ(render::gl::glCodeText(0x8CD6), "GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT (0x8CD6)");
  EXPECT_EQ(render::gl::glCodeText(GL_OUT_OF_MEMORY), "GL_OUT_OF_MEMORY (0x0505)");
  EXPECT_EQ(render::gl::glCodeText(0x1234), "0x1234");
}

}  // namespace
}  // namespace shadelab
