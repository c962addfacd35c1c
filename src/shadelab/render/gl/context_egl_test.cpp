#include <shadelab/render/gl/context_egl.h>

#include "support/test_support.h"

#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include <memory>

namespace shadelab::render::gl {
namespace {

// Every context of a process shares its EGL display; closing one context must not
// terminate the display under another (a renderer made before another was destroyed).
TEST(HeadlessContext, ClosingOneContextLeavesAnotherWorking) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  std::unique_ptr<HeadlessContext> kept = HeadlessContext::create("auto");
  std::unique_ptr<HeadlessContext> closed = HeadlessContext::create("auto");
  ASSERT_TRUE(kept && closed);
  closed.reset();
  kept->makeCurrent();
  GLuint fbo = 0, color = 0;
  glGenRenderbuffers(1, &color);
  glBindRenderbuffer(GL_RENDERBUFFER, color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, 4, 4);
  glGenFramebuffers(1, &fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
  ASSERT_EQ(glCheckFramebufferStatus(GL_FRAMEBUFFER), GLenum(GL_FRAMEBUFFER_COMPLETE));
  glClearColor(0.0f, 1.0f, 0.0f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT);
  unsigned char pixel[4] = {};
  glReadPixels(1, 1, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, pixel);
  EXPECT_EQ(glGetError(), GLenum(GL_NO_ERROR));
  EXPECT_EQ(pixel[0], 0);
  EXPECT_EQ(pixel[1], 255);
  EXPECT_EQ(pixel[3], 255);
  glDeleteFramebuffers(1, &fbo);
  glDeleteRenderbuffers(1, &color);
}

}  // namespace
}  // namespace shadelab::render::gl
