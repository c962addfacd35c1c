// Headless OpenGL 3.3 core contexts through EGL, with no display server: the EGL device
// platform (EGL_EXT_platform_device: an NVIDIA GPU) or Mesa's surfaceless platform
// (llvmpipe). The renderer never creates contexts; the app (or a test) makes one current.
#pragma once

#include <memory>
#include <optional>
#include <string>

namespace shadelab::render::gl {

struct ContextInfo {
  std::string platform;  // "device" or "surfaceless"
  std::string eglVendor;
  std::string eglVersion;
  std::string glVendor;
  std::string glRenderer;
  std::string glVersion;
  std::string glslVersion;
  int maxSamples = 0;
};

class HeadlessContext {
 public:
  // platform: "auto" (device first when a non-software EGL device exists, then
  // surfaceless), "device" or "surfaceless". On failure returns nullopt and, when `tried`
  // is given, a line per attempt saying what failed and why, EGL errors in words.
  static std::unique_ptr<HeadlessContext> tryCreate(const std::string& platform, std::string* tried = nullptr);
  // As tryCreate, but throws Error(NoOpenGL) listing what was tried.
  static std::unique_ptr<HeadlessContext> create(const std::string& platform);

  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  void makeCurrent();
  const ContextInfo& info() const { return m_info; }

 private:
  HeadlessContext() = default;
  void* m_display = nullptr;
  void* m_context = nullptr;
  ContextInfo m_info;
};

// EGL error codes in words, e.g. "EGL_BAD_MATCH (0x3009)".
std::string eglErrorString(int error);

}  // namespace shadelab::render::gl
