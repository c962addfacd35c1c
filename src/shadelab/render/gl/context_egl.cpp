#include <shadelab/render/gl/context_egl.h>

#include <shadelab/core/error.h>

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <vector>

namespace shadelab::render::gl {

std::string eglErrorString(int error) {
  const char* name = "unknown EGL error";
  switch (error) {
    case EGL_SUCCESS: name = "EGL_SUCCESS"; break;
    case EGL_NOT_INITIALIZED: name = "EGL_NOT_INITIALIZED"; break;
    case EGL_BAD_ACCESS: name = "EGL_BAD_ACCESS"; break;
    case EGL_BAD_ALLOC: name = "EGL_BAD_ALLOC"; break;
    case EGL_BAD_ATTRIBUTE: name = "EGL_BAD_ATTRIBUTE"; break;
    case EGL_BAD_CONTEXT: name = "EGL_BAD_CONTEXT"; break;
    case EGL_BAD_CONFIG: name = "EGL_BAD_CONFIG"; break;
    case EGL_BAD_CURRENT_SURFACE: name = "EGL_BAD_CURRENT_SURFACE"; break;
    case EGL_BAD_DISPLAY: name = "EGL_BAD_DISPLAY"; break;
    case EGL_BAD_SURFACE: name = "EGL_BAD_SURFACE"; break;
    case EGL_BAD_MATCH: name = "EGL_BAD_MATCH"; break;
    case EGL_BAD_PARAMETER: name = "EGL_BAD_PARAMETER"; break;
    case EGL_BAD_NATIVE_PIXMAP: name = "EGL_BAD_NATIVE_PIXMAP"; break;
    case EGL_BAD_NATIVE_WINDOW: name = "EGL_BAD_NATIVE_WINDOW"; break;
    case EGL_CONTEXT_LOST: name = "EGL_CONTEXT_LOST"; break;
    default: break;
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "%s (0x%04x)", name, unsigned(error));
  return buf;
}

namespace {

bool hasClientExtension(const char* name) {
  const char* exts = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!exts) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = exts; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == exts || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

struct Attempt {
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string label;
};

// Displays to try, in order, for the requested platform.
std::vector<Attempt> candidateDisplays(const std::string& platform, std::string& log) {
  std::vector<Attempt> out;
  const bool wantDevice = platform == "auto" || platform == "device";
  const bool wantSurfaceless = platform == "auto" || platform == "surfaceless";
  if (wantDevice) {
    if (!hasClientExtension("EGL_EXT_platform_device") || !hasClientExtension("EGL_EXT_device_enumeration")) {
      log += "  device: EGL_EXT_platform_device / EGL_EXT_device_enumeration not offered by libEGL\n";
    } else {
      EGLDeviceEXT devices[16];
      EGLint count = 0;
      if (!eglQueryDevicesEXT(16, devices, &count)) {
        log += "  device: eglQueryDevicesEXT failed: " + eglErrorString(eglGetError()) + "\n";
      }
      int hardware = 0;
      for (EGLint i = 0; i < count; ++i) {
        const char* exts = eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS);
        // Mesa exposes llvmpipe as a "software" device too; in auto mode prefer
        // surfaceless for it and take real GPUs (e.g. NVIDIA) here.
        const bool software = exts && std::strstr(exts, "EGL_MESA_device_software");
        if (software && platform == "auto") continue;
        EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        if (d != EGL_NO_DISPLAY) {
          out.push_back({d, "device " + std::to_string(i)});
          ++hardware;
        }
      }
      if (hardware == 0)
        log += "  device: no usable EGL device (" + std::to_string(count) +
               " enumerated, software ones skipped in auto mode)\n";
    }
  }
  if (wantSurfaceless) {
    if (!hasClientExtension("EGL_MESA_platform_surfaceless")) {
      log += "  surfaceless: EGL_MESA_platform_surfaceless not offered (is Mesa's libegl-mesa0 installed?)\n";
    } else {
      EGLDisplay d = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (d == EGL_NO_DISPLAY)
        log += "  surfaceless: eglGetPlatformDisplay failed: " + eglErrorString(eglGetError()) + "\n";
      else out.push_back({d, "surfaceless"});
    }
  }
  return out;
}

// EGL hands every caller in the process the same display for a platform and device, and
// eglTerminate on it destroys every context on it, another renderer's too. So the display is
// terminated only when the last of this process's contexts on it goes.
// Never destroyed: a context held by a static (a test's shared renderer) closes during
// static destruction, possibly after these would have been.
std::mutex& displayMutex() {
  static std::mutex* m = new std::mutex;
  return *m;
}
std::map<EGLDisplay, int>& liveContexts() {
  static auto* m = new std::map<EGLDisplay, int>;
  return *m;
}
void terminateIfUnused(EGLDisplay display) {
  const std::lock_guard<std::mutex> lock(displayMutex());
  if (liveContexts().count(display) == 0) eglTerminate(display);
}

std::string glString(GLenum name) {
  const GLubyte* s = glGetString(name);
  return s ? reinterpret_cast<const char*>(s) : "";
}

}  // namespace

std::unique_ptr<HeadlessContext> HeadlessContext::tryCreate(const std::string& platform, std::string* tried) {
  std::string log;
  if (platform != "auto" && platform != "device" && platform != "surfaceless") {
    if (tried) *tried = "  unknown EGL platform '" + platform + "' (expected auto, device or surfaceless)\n";
    return nullptr;
  }
  if (!epoxy_has_egl()) {
    if (tried) *tried = "  libEGL could not be loaded (install libegl1 and libegl-mesa0)\n";
    return nullptr;
  }
  for (const Attempt& a : candidateDisplays(platform, log)) {
    EGLint major = 0, minor = 0;
    if (!eglInitialize(a.display, &major, &minor)) {
      log += "  " + a.label + ": eglInitialize failed: " + eglErrorString(eglGetError()) + "\n";
      continue;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
      log += "  " + a.label + ": eglBindAPI(EGL_OPENGL_API) failed: " + eglErrorString(eglGetError()) + "\n";
      terminateIfUnused(a.display);
      continue;
    }
    const EGLint configAttribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint numConfigs = 0;
    // Surfaceless contexts need no surface; accept any OpenGL config when none has pbuffers.
    if (!eglChooseConfig(a.display, configAttribs, &config, 1, &numConfigs) || numConfigs == 0) {
      const EGLint anyGl[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
      if (!eglChooseConfig(a.display, anyGl, &config, 1, &numConfigs) || numConfigs == 0) config = nullptr;
    }
    const EGLint contextAttribs[] = {
        EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
        EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    EGLContext ctx = eglCreateContext(a.display, config, EGL_NO_CONTEXT, contextAttribs);
    if (ctx == EGL_NO_CONTEXT) {
      log += "  " + a.label + ": eglCreateContext(OpenGL 3.3 core) failed: " + eglErrorString(eglGetError()) + "\n";
      terminateIfUnused(a.display);
      continue;
    }
    if (!eglMakeCurrent(a.display, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
      log += "  " + a.label + ": eglMakeCurrent without a surface failed: " + eglErrorString(eglGetError()) + "\n";
      eglDestroyContext(a.display, ctx);
      terminateIfUnused(a.display);
      continue;
    }
    {
      const std::lock_guard<std::mutex> lock(displayMutex());
      ++liveContexts()[a.display];
    }
    std::unique_ptr<HeadlessContext> c(new HeadlessContext());
    c->m_display = a.display;
    c->m_context = ctx;
    c->m_info.platform = a.label.rfind("device", 0) == 0 ? "device" : "surfaceless";
    const char* vendor = eglQueryString(a.display, EGL_VENDOR);
    c->m_info.eglVendor = vendor ? vendor : "";
    c->m_info.eglVersion = std::to_string(major) + "." + std::to_string(minor);
    c->m_info.glVendor = glString(GL_VENDOR);
    c->m_info.glRenderer = glString(GL_RENDERER);
    c->m_info.glVersion = glString(GL_VERSION);
    c->m_info.glslVersion = glString(GL_SHADING_LANGUAGE_VERSION);
    glGetIntegerv(GL_MAX_SAMPLES, &c->m_info.maxSamples);
    return c;
  }
  if (tried) *tried = log;
  return nullptr;
}

std::unique_ptr<HeadlessContext> HeadlessContext::create(const std::string& platform) {
  std::string tried;
  auto c = tryCreate(platform, &tried);
  if (!c)
    throw Error("no OpenGL 3.3 core context could be created (EGL platform '" + platform + "'); tried:\n" + tried +
                    "the CPU backend needs no OpenGL: --backend cpu",
                ErrorKind::NoOpenGL);
  return c;
}

void HeadlessContext::makeCurrent() { eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, m_context); }

HeadlessContext::~HeadlessContext() {
  if (m_display) {
    eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (m_context) eglDestroyContext(m_display, m_context);
    const std::lock_guard<std::mutex> lock(displayMutex());
    auto live = liveContexts().find(m_display);
    if (live != liveContexts().end() && --live->second == 0) {
      liveContexts().erase(live);
      eglTerminate(m_display);
    }
  }
}

}  // namespace shadelab::render::gl
