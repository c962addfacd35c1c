// The viewer's framebuffers. The scene renderer writes linear light (render/gl), so the
// viewer draws every viewport into one linear float target of the window's framebuffer
// size (multisampled when MSAA is on), resolves it, and presents it: exposure and clamp in
// shaders/viewer/present.frag into a GL_SRGB8_ALPHA8 target with GL_FRAMEBUFFER_SRGB on,
// so OpenGL applies the exact sRGB curve, the same encoding `shadelab render` writes. That
// target is then copied byte for byte into the window, where the UI is drawn on top.
#pragma once

#include <shadelab/core/image.h>
#include <shadelab/viewer/layout.h>

#include <epoxy/gl.h>

#include <cstdint>
#include <memory>
#include <vector>

namespace shadelab::render::gl {
class Program;
}

namespace shadelab::viewer {

class FrameTargets {
 public:
  FrameTargets();  // compiles the present program; throws Error on a shader failure
  ~FrameTargets();
  FrameTargets(const FrameTargets&) = delete;
  FrameTargets& operator=(const FrameTargets&) = delete;

  // (Re)creates the targets when the size or sample count changed. Throws Error(Internal)
  // when the implementation cannot make them (e.g. an unsupported sample count).
  void ensure(int width, int height, int samples);
  // Binds the linear target that viewports draw into.
  void bindScene();
  // The CPU backend's way: writes its frame (linear RGBA, row 0 at the top, the viewport's
  // size) at `viewport` as present() would encode it (exposure, clamp, sRGB bytes:
  // encodeSrgb8), encoded on the CPU straight into the output target, which skips the upload
  // of floats and the present pass; leaves the output target bound with GL_FRAMEBUFFER_SRGB
  // on, for the overlays (their colours times the exposure). Needs a single-sampled target.
  void writeEncodedViewport(const Image& image, const ViewRect& viewport, float exposure);
  // Clears the output target's depth at `viewport`, for the overlays that test against the
  // scene's depth (OverlayRenderer::drawDepth, then draw); the others need none.
  void clearEncodedViewportDepth(const ViewRect& viewport);
  // Copies the output target into the window's back buffer (bound afterwards as the draw
  // framebuffer): after writeEncodedViewport, instead of present().
  void presentEncoded();
  // Resolves, encodes with `exposure`, and copies into the window's back buffer (bound
  // afterwards as the draw framebuffer).
  void present(float exposure);

  int width() const { return m_width; }
  int height() const { return m_height; }
  int samples() const { return m_samples; }

 private:
  void destroy();

  int m_width = 0, m_height = 0, m_samples = 0;
  GLuint m_msFbo = 0, m_msColor = 0, m_msDepth = 0;              // samples > 1
  GLuint m_linearFbo = 0, m_linearColor = 0, m_linearDepth = 0;  // texture, resolved
  GLuint m_outputFbo = 0, m_outputColor = 0;                     // sRGB-encoded bytes
  GLuint m_emptyVao = 0;
  std::unique_ptr<render::gl::Program> m_present;
  std::vector<std::uint8_t> m_encoded;  // writeEncodedViewport's bytes, bottom row first
};

// The window's back buffer as shown (scene and UI) inside `rect` (framebuffer pixels, GL
// origin), as an Image with row 0 at the top and the already display-encoded bytes / 255 in
// RGB (alpha 1), ready for writePng.
Image readWindowPixels(const ViewRect& rect);

}  // namespace shadelab::viewer
