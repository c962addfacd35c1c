#include <shadelab/viewer/frame_targets.h>

#include <shadelab/core/error.h>
#include <shadelab/core/srgb8.h>
#include <shadelab/render/gl/gl_status.h>
#include <shadelab/render/gl/program.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace shadelab::viewer {

namespace {

void checkComplete(const char* what, int width, int height, int samples) {
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw Error(std::string("viewer: the ") + what + " framebuffer " + std::to_string(width) + "x" +
                    std::to_string(height) + " with " + std::to_string(samples) + " samples is incomplete (status " +
                    render::gl::glCodeText(status) + ")",
                ErrorKind::Internal);
}

GLuint makeTexture(GLenum internalFormat, GLenum format, GLenum type, int width, int height) {
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glTexImage2D(GL_TEXTURE_2D, 0, GLint(internalFormat), width, height, 0, format, type, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  glBindTexture(GL_TEXTURE_2D, 0);
  return t;
}

GLuint makeRenderbuffer(GLenum format, int samples, int width, int height) {
  GLuint r = 0;
  glGenRenderbuffers(1, &r);
  glBindRenderbuffer(GL_RENDERBUFFER, r);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, width, height);
  return r;
}

}  // namespace

FrameTargets::FrameTargets() {
  m_present = std::make_unique<render::gl::Program>("viewer present", "viewer/present.vert", "viewer/present.frag");
  glGenVertexArrays(1, &m_emptyVao);  // core profile draws need a bound VAO
}

FrameTargets::~FrameTargets() {
  destroy();
  glDeleteVertexArrays(1, &m_emptyVao);
}

void FrameTargets::destroy() {
  glDeleteFramebuffers(1, &m_msFbo);
  glDeleteRenderbuffers(1, &m_msColor);
  glDeleteRenderbuffers(1, &m_msDepth);
  glDeleteFramebuffers(1, &m_linearFbo);
  glDeleteTextures(1, &m_linearColor);
  glDeleteRenderbuffers(1, &m_linearDepth);
  glDeleteFramebuffers(1, &m_outputFbo);
  glDeleteTextures(1, &m_outputColor);
  m_msFbo = m_msColor = m_msDepth = m_linearFbo = m_linearColor = m_linearDepth = m_outputFbo = m_outputColor = 0;
  m_width = m_height = m_samples = 0;
}

void FrameTargets::ensure(int width, int height, int samples) {
  if (width == m_width && height == m_height && samples == m_samples) return;
  destroy();
  if (samples > 1) {
    glGenFramebuffers(1, &m_msFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, m_msFbo);
    m_msColor = makeRenderbuffer(GL_RGBA16F, samples, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m_msColor);
    m_msDepth = makeRenderbuffer(GL_DEPTH_COMPONENT24, samples, width, height);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m_msDepth);
    checkComplete("multisampled scene", width, height, samples);
  }
  glGenFramebuffers(1, &m_linearFbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m_linearFbo);
  m_linearColor = makeTexture(GL_RGBA16F, GL_RGBA, GL_FLOAT, width, height);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m_linearColor, 0);
  m_linearDepth = makeRenderbuffer(GL_DEPTH_COMPONENT24, 0, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m_linearDepth);
  checkComplete("scene", width, height, 1);

  glGenFramebuffers(1, &m_outputFbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m_outputFbo);
  m_outputColor = makeTexture(GL_SRGB8_ALPHA8, GL_RGBA, GL_UNSIGNED_BYTE, width, height);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, m_outputColor, 0);
  // Shared with the linear target: overlays over CPU frames test against it here.
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m_linearDepth);
  checkComplete("output", width, height, 1);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  m_width = width;
  m_height = height;
  m_samples = samples;
}

void FrameTargets::bindScene() {
  glBindFramebuffer(GL_FRAMEBUFFER, m_samples > 1 ? m_msFbo : m_linearFbo);
  if (m_samples > 1) glEnable(GL_MULTISAMPLE);
  else glDisable(GL_MULTISAMPLE);
}

void FrameTargets::writeEncodedViewport(const Image& image, const ViewRect& viewport, float exposure) {
  SHADELAB_ASSERT(m_samples == 1 && image.width() == viewport.width && image.height() == viewport.height,
                  "viewer::FrameTargets::writeEncodedViewport(): the image must be the viewport's size, the target "
                  "single-sampled");
  const int w = image.width(), h = image.height();
  m_encoded.resize(std::size_t(w) * std::size_t(h) * 4);
  tbb::parallel_for(0, h, [&](int y) {  // GL's rows go up
    encodeSrgb8(&image.at(0, h - 1 - y), w, exposure, &m_encoded[std::size_t(y) * std::size_t(w) * 4]);
  });
  glBindTexture(GL_TEXTURE_2D, m_outputColor);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  glTexSubImage2D(GL_TEXTURE_2D, 0, viewport.x, viewport.y, w, h, GL_RGBA, GL_UNSIGNED_BYTE, m_encoded.data());
  glBindTexture(GL_TEXTURE_2D, 0);
  glBindFramebuffer(GL_FRAMEBUFFER, m_outputFbo);
  glViewport(viewport.x, viewport.y, w, h);
  glEnable(GL_FRAMEBUFFER_SRGB);
}

void FrameTargets::clearEncodedViewportDepth(const ViewRect& viewport) {
  glEnable(GL_SCISSOR_TEST);
  glScissor(viewport.x, viewport.y, viewport.width, viewport.height);
  glDepthMask(GL_TRUE);
  glClearDepth(1.0);
  glClear(GL_DEPTH_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
}

void FrameTargets::presentEncoded() {
  glDisable(GL_FRAMEBUFFER_SRGB);
  glDisable(GL_SCISSOR_TEST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m_outputFbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, m_width, m_height, 0, 0, m_width, m_height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void FrameTargets::present(float exposure) {
  glDisable(GL_SCISSOR_TEST);
  if (m_samples > 1) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m_msFbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m_linearFbo);
    glBlitFramebuffer(0, 0, m_width, m_height, 0, 0, m_width, m_height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, m_outputFbo);
  glViewport(0, 0, m_width, m_height);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);
  glEnable(GL_FRAMEBUFFER_SRGB);
  m_present->use();
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, m_linearColor);
  glUniform1i(m_present->uniform("u_scene"), 0);
  glUniform1f(m_present->uniform("u_exposure"), exposure);
  glBindVertexArray(m_emptyVao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  // With GL_FRAMEBUFFER_SRGB off a blit neither decodes nor encodes (the rule since GL 4.4,
  // which Mesa applies to 3.3 contexts too): the encoded bytes reach the window unchanged.
  // The viewer tests compare the window with `shadelab render`'s output to hold this.
  presentEncoded();
}

Image readWindowPixels(const ViewRect& rect) {
  const int width = rect.width, height = rect.height;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  std::vector<std::uint8_t> bytes(std::size_t(width) * std::size_t(height) * 4);
  glReadPixels(rect.x, rect.y, width, height, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
  Image image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t* p = &bytes[(std::size_t(height - 1 - y) * std::size_t(width) + std::size_t(x)) * 4];
      image.at(x, y) = glm::vec4(float(p[0]) / 255.0f, float(p[1]) / 255.0f, float(p[2]) / 255.0f, 1.0f);
    }
  return image;
}

}  // namespace shadelab::viewer
