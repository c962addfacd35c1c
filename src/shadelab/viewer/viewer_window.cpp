#include <shadelab/viewer/viewer_window.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/render/gl/gl_renderer.h>
#include <shadelab/scene/framing.h>
#include <shadelab/scene/scene_json.h>
#include <shadelab/scene/shadow_setup.h>
#include <shadelab/shading/shading.h>
#include <shadelab/viewer/scene_edits.h>

#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <numeric>

namespace shadelab::viewer {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double millisecondsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// GLFW reports errors through a callback; the last one explains a failed call.
std::string& lastGlfwError() {
  static std::string message;
  return message;
}

ViewerWindow& self(GLFWwindow* w) { return *static_cast<ViewerWindow*>(glfwGetWindowUserPointer(w)); }

bool hasDisplay() {
  const char* x11 = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  return (x11 && *x11) || (wayland && *wayland);
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

}  // namespace

ViewerWindow::ViewerWindow(const ViewerOptions& options) : m_options(options) {
  if (!hasDisplay()) throw Error(kNoDisplayMessage, ErrorKind::NoOpenGL);
  glfwSetErrorCallback([](int code, const char* description) {
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%08X", unsigned(code));
    lastGlfwError() = std::string(description) + " (GLFW error " + hex + ")";
  });
  if (!glfwInit()) throw Error(std::string(kNoDisplayMessage) + " (" + lastGlfwError() + ")", ErrorKind::NoOpenGL);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_TRUE);  // HiDPI: the size is in logical units
  glfwWindowHint(GLFW_SAMPLES, 0);                   // MSAA happens in the viewer's own target
  glfwWindowHint(GLFW_DEPTH_BITS, 0);
  const std::string title = "shadelab view";
  m_window = glfwCreateWindow(options.width, options.height, title.c_str(), nullptr, nullptr);
  if (!m_window) {
    const std::string why = lastGlfwError();
    glfwTerminate();
    throw Error("the viewer needs an OpenGL 3.3 core context, which the display does not offer (" + why +
                    "); to render without a display use `shadelab render`",
                ErrorKind::NoOpenGL);
  }
  glfwMakeContextCurrent(m_window);
  glfwSwapInterval(options.benchmarkFrames > 0 ? 0 : 1);
  glfwSetWindowUserPointer(m_window, this);

  // Ours first: ImGui's backend chains to the callbacks installed before it.
  glfwSetKeyCallback(m_window, [](GLFWwindow* w, int key, int, int action, int mods) {
    if (action != GLFW_RELEASE) self(w).onKey(key, mods);
    self(w).m_pendingFrames = 2;
  });
  glfwSetMouseButtonCallback(
      m_window, [](GLFWwindow* w, int button, int action, int mods) { self(w).onMouseButton(button, action, mods); });
  glfwSetCursorPosCallback(m_window, [](GLFWwindow* w, double x, double y) { self(w).onCursor(x, y); });
  glfwSetScrollCallback(m_window, [](GLFWwindow* w, double, double dy) { self(w).onScroll(dy); });
  glfwSetDropCallback(m_window, [](GLFWwindow* w, int count, const char** paths) { self(w).onDrop(count, paths); });
  // Sizes are cached from these callbacks: asking GLFW on X11 is a round trip to the server.
  glfwGetFramebufferSize(m_window, &m_geometry.framebufferWidth, &m_geometry.framebufferHeight);
  glfwGetWindowSize(m_window, &m_geometry.windowWidth, &m_geometry.windowHeight);
  glfwSetFramebufferSizeCallback(m_window, [](GLFWwindow* w, int width, int height) {
    self(w).m_geometry.framebufferWidth = width;
    self(w).m_geometry.framebufferHeight = height;
    self(w).applyUiScale();  // the framebuffer scale is part of it
    self(w).m_pendingFrames = 2;
  });
  glfwSetWindowSizeCallback(m_window, [](GLFWwindow* w, int width, int height) {
    self(w).m_geometry.windowWidth = width;
    self(w).m_geometry.windowHeight = height;
    self(w).applyUiScale();
    self(w).m_pendingFrames = 2;
  });
  // Moved to a monitor of another pixel density: the UI follows (whichever of this and the
  // size callbacks comes first).
  glfwSetWindowContentScaleCallback(m_window, [](GLFWwindow* w, float, float scaleY) {
    self(w).m_contentScale = scaleY;
    self(w).applyUiScale();
    self(w).m_pendingFrames = 2;
  });
  glfwSetWindowRefreshCallback(m_window, [](GLFWwindow* w) { self(w).m_pendingFrames = 2; });
  glfwSetCharCallback(m_window, [](GLFWwindow* w, unsigned int) { self(w).m_pendingFrames = 2; });

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // no imgui.ini in the user's folder; every start looks the same
  float scaleX = 1.0f;
  glfwGetWindowContentScale(m_window, &scaleX, &m_contentScale);
  applyUiScale();
  ImGui_ImplGlfw_InitForOpenGL(m_window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  m_imguiReady = true;

  glGetIntegerv(GL_MAX_SAMPLES, &m_glMaxSamples);
  m_glRenderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  m_renderer = std::make_unique<render::gl::GlRenderer>(m_glMaxSamples);
  m_cpu = std::make_unique<render::Renderer>();
  m_backend = options.backend;
  m_renderer->setReuseShadowMaps(true);  // a camera move does not change them
  try {
    m_overlayRenderer = std::make_unique<OverlayRenderer>();
    m_targets = std::make_unique<FrameTargets>();
    m_uiLayer = std::make_unique<UiLayer>();
  } catch (const Error& e) {
    // A broken viewer shader (SHADELAB_SHADER_DIR) cannot show anything: say so and stop.
    throw Error(std::string("viewer: ") + e.what(), ErrorKind::Internal);
  }

  m_showPanel = !options.hidePanel;
  m_shadowMapLight = options.shadowMapLight - 1;
  if (options.shading) m_singleSettings.shading = *options.shading;
  m_singleSettings.model = options.model;
  load(options.file, false);
  if (options.samples) {
    if (*options.samples > maxSamples())
      reportError("--samples " + std::to_string(*options.samples) + ": this OpenGL implementation (" + m_glRenderer +
                  ") supports at most " + std::to_string(m_glMaxSamples) + "; showing " +
                  std::to_string(m_glMaxSamples) + " (the CPU backend supports 8: --backend cpu)");
    m_samples = std::min(*options.samples, maxSamples());
  }
  setSplit(options.split);
  for (ViewportSettings& v : m_viewports) v.model = options.model;
}

ViewerWindow::~ViewerWindow() {
  // GL objects go while the context is still current.
  glDeleteTextures(GLsizei(m_shadowMapTextures.size()), m_shadowMapTextures.data());
  m_uiLayer.reset();
  m_cpu.reset();
  m_targets.reset();
  m_overlayRenderer.reset();
  m_renderer.reset();
  if (m_imguiReady) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
  if (m_window) glfwDestroyWindow(m_window);
  glfwTerminate();
}

void ViewerWindow::applyUiScale() {
  if (!ImGui::GetCurrentContext() || !m_geometry.drawable()) return;  // before ImGui; minimized
  const float scale = m_geometry.uiScale(m_contentScale);
  if (scale == m_uiScale) return;
  m_uiScale = scale;
  // ScaleAllSizes multiplies what is there: start from the unscaled style each time.
  ImGuiStyle style;
  ImGui::StyleColorsDark(&style);
  style.ScaleAllSizes(scale);
  ImGui::GetStyle() = style;
  ImGui::GetIO().FontGlobalScale = scale;
}

void ViewerWindow::reportError(const std::string& message) {
  std::fprintf(stderr, "shadelab: view: %s\n", message.c_str());
  if (std::find(m_errors.begin(), m_errors.end(), message) == m_errors.end()) m_errors.push_back(message);
  m_pendingFrames = 2;
}

void ViewerWindow::load(const fs::path& path, bool keepCamera) {
  const bool first = m_viewports.empty();
  std::vector<std::string> warnings;
  try {
    // A new library each time: a reload must read the model file again, not its cache.
    import::ModelLibrary library({}, [&](const std::string& w) {
      std::fprintf(stderr, "shadelab: warning: %s\n", w.c_str());
    warnings.push_back(w);
  });
  // A model is framed for the window's (first) view; a scene file keeps its own camera.
  const ViewRect view = m_geometry.viewports(std::max(1, int(m_viewports.size()))).front();
  scene::Scene s = loadViewerScene(path, library, std::max(view.width, 1), std::max(view.height, 1));
  scene::PreparedScene p = library.prepare(s);
  m_scene = std::move(s);
  m_prepared = std::move(p);
  m_errors.clear();
  m_warnings = std::move(warnings);
  m_fileLoaded = true;
  std::fprintf(stderr, "shadelab: view: opened %s (%zu triangles)\n", path.empty() ? "the default scene" : path.c_str(),
               m_prepared.triangleCount());
}
catch (const Error& e) {
  reportError(e.what());
  m_fileLoaded = false;
  if (!first) return;  // keep showing (and watching) what was there
  // Nothing shown yet: an empty scene, so the window opens and the file is watched until
  // it can be loaded.
  m_scene = scene::Scene{};
  m_scene.sourceFile = path;
  m_prepared = scene::prepareScene(m_scene);
  m_warnings.clear();
}
m_loadedMaterials.clear();
for (const scene::DrawItem& item : m_prepared.items) m_loadedMaterials.push_back(item.material);
if (const scene::Light* env = environmentLight(m_prepared); env && !env->file.empty()) m_environmentFile = env->file;
m_file = path;
m_watch = FileWatch(path);
m_triangles = m_prepared.triangleCount();
m_bounds = scene::worldBounds(m_prepared);
m_center = m_bounds.empty() ? glm::vec3(0.0f) : m_bounds.center();
m_radius = m_bounds.empty() ? 1.0f : std::max(0.5f * glm::length(m_bounds.extent()), 1e-4f);
if (!keepCamera) {
  m_samples = std::clamp(m_scene.render.samples, 1, maxSamples());
  m_exposure = m_scene.render.exposure;
  m_camera = OrbitCamera(m_scene.camera);
  m_camera.setSceneRadius(m_radius);
}
// The file decides the single view's shading; the exact ground truth is the lab's (ray
// cast), so the rasterizing viewer shows its closest, Phong.
if (!m_options.shading || keepCamera) {
  m_singleSettings.shading =
      m_scene.render.shading == scene::Shading::Exact ? scene::Shading::Phong : m_scene.render.shading;
  m_singleSettings.interpolation = m_scene.render.interpolation;
}
if (m_viewports.size() <= 1) m_viewports.assign(1, m_singleSettings);
m_renderer->releaseUnusedMeshes();
m_overlayRenderer->releaseUnusedMeshes();
if (m_shadowMapLight >= int(m_prepared.lights.size())) m_shadowMapLight = -1;
m_shadowMapDirty = true;
m_pendingFrames = 2;
}  // namespace shadelab::viewer

void ViewerWindow::checkFileWatch() {
  const double now = glfwGetTime();
  if (now - m_lastWatchCheck < 0.25) return;
  m_lastWatchCheck = now;
  if (m_watch.changed()) {
    std::fprintf(stderr, "shadelab: view: %s changed, reloading\n", m_file.c_str());
    const std::vector<ViewportSettings> kept = m_viewports;
    load(m_file, true);
    if (kept.size() > 1) m_viewports = kept;
  }
}

void ViewerWindow::refreshLights() {
  m_shadowMapDirty = true;
  refreshResolvedLights(m_prepared);
  m_pendingFrames = 2;
}

void ViewerWindow::chooseEnvironment(EnvironmentChoice choice, const fs::path& file) {
  m_pendingFrames = 2;
  const std::string before = m_prepared.environment ? m_prepared.environment->name() : "none";
  try {
    const Clock::time_point start = Clock::now();
    const std::vector<std::string> warnings = setEnvironment(m_prepared, choice, file);
    const double ms = millisecondsSince(start);
    for (const std::string& w : warnings) {
      std::fprintf(stderr, "shadelab: warning: %s\n", w.c_str());
      if (std::find(m_warnings.begin(), m_warnings.end(), w) == m_warnings.end()) m_warnings.push_back(w);
    }
    if (m_prepared.environment) {
      const environment::EquirectMap& map = m_prepared.environment->map();
      std::fprintf(stderr, "shadelab: view: environment %s (%d x %d), ready in %.1f ms\n",
                   m_prepared.environment->name().c_str(), map.width, map.height, ms);
    } else {
      std::fprintf(stderr, "shadelab: view: environment none\n");
    }
    if (choice == EnvironmentChoice::File) m_environmentFile = file;
    m_shadowMapDirty = true;  // the shadow map overlay's list of lights
  } catch (const Error& e) {
    reportError(std::string(e.what()) + "; the environment stays " + before);
  }
}

void ViewerWindow::environmentEdited() {
  scene::updateEnvironmentLighting(m_prepared);
  m_pendingFrames = 2;
}

void ViewerWindow::setSplit(int count) {
  count = std::clamp(count, 1, kMaxViewports);
  if (count == int(m_viewports.size())) return;
  if (m_viewports.size() == 1) m_singleSettings = m_viewports[0];
  if (count == 1) {
    m_viewports.assign(1, m_singleSettings);
  } else {
    std::vector<ViewportSettings> v;
    for (int i = 0; i < count; ++i) v.push_back(defaultSplitSettings(i));
    m_viewports = v;
  }
  m_pendingFrames = 2;
}

scene::PreparedScene ViewerWindow::viewScene(const ViewportSettings& settings, float aspect) const {
  scene::PreparedScene view = m_prepared;
  view.render.shading = settings.shading;
  view.render.interpolation = settings.interpolation;
  if (settings.model)
    for (scene::DrawItem& item : view.items) item.material.model = *settings.model;
  // The same matrices prepareScene() computes, from the orbit camera and this viewport, which
  // shows at least the width the scene was framed for.
  const float framedAspect = float(m_scene.render.width) / float(m_scene.render.height);
  scene::setCamera(view, fitToAspect(m_camera.camera(), framedAspect, aspect), aspect);
  return view;
}

void ViewerWindow::drawViewports(FrameTiming& timing) {
  // The CPU backend resolves its own samples: its frames go into a single-sampled target.
  const bool cpu = m_backend == render::BackendKind::Cpu;
  try {
    m_targets->ensure(m_geometry.framebufferWidth, m_geometry.framebufferHeight, cpu ? 1 : m_samples);
  } catch (const Error& e) {
    reportError(std::string(e.what()) + "; MSAA turned off");
    m_samples = 1;
    m_targets->ensure(m_geometry.framebufferWidth, m_geometry.framebufferHeight, 1);
  }
  m_targets->bindScene();
  const bool overlaysNeedDepth = m_overlays.wireframe || m_overlays.faceNormals || m_overlays.vertexNormals;
  const std::vector<ViewRect> rects = viewportRects();
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const ViewRect& r = rects[i];
    if (r.width <= 0 || r.height <= 0) continue;
    scene::PreparedScene view = viewScene(m_viewports[i], r.aspect());
    try {
      if (cpu) {
        view.render.width = r.width;
        view.render.height = r.height;
        view.render.samples = m_samples;
        render::RenderOptions options;
        options.backend = render::BackendKind::Cpu;
        options.threads = m_options.threads;
        const Clock::time_point renderStart = Clock::now();
        const render::RenderResult frame = m_cpu->render(view, options);
        timing.cpuRender += millisecondsSince(renderStart);
        m_targets->writeEncodedViewport(frame.image, r, m_exposure);
        if (overlaysNeedDepth) {
          m_targets->clearEncodedViewportDepth(r);
          m_overlayRenderer->drawDepth(view);
        }
        m_overlayRenderer->draw(view, m_overlays, m_center, m_radius, m_exposure);
      } else {
        const render::RenderStats stats = m_renderer->draw(view, r.x, r.y, r.width, r.height);
        if (stats.gpuMilliseconds) timing.gpu = timing.gpu.value_or(0.0) + *stats.gpuMilliseconds;
        m_overlayRenderer->draw(view, m_overlays, m_center, m_radius);
      }
    } catch (const Error& e) {
      reportError(e.what());
      // draw() ends its queries on every path; what remains is a failed call's error flag.
      while (glGetError() != GL_NO_ERROR) {
      }
      m_targets->bindScene();
    }
  }
  if (cpu) m_targets->presentEncoded();
  else m_targets->present(m_exposure);
  glViewport(0, 0, m_geometry.framebufferWidth, m_geometry.framebufferHeight);
}

void ViewerWindow::setBackend(render::BackendKind backend) {
  m_backend = backend;
  m_samples = std::min(m_samples, maxSamples());
  m_pendingFrames = 2;
}

void ViewerWindow::saveScene() {
  if (!m_fileLoaded) {
    // What is shown is not the file on disk (it changed and does not load, or never did):
    // writing over it would lose the user's own edits there.
    reportError("not saved: " + m_file.string() + " does not load (see above); fix it there, or open another file");
    return;
  }
  ViewState view;
  view.camera = m_camera.camera();
  view.background = m_prepared.render.background;
  view.exposure = m_exposure;
  view.samples = m_samples;
  view.shading = m_viewports.size() == 1 ? m_viewports[0].shading : m_singleSettings.shading;
  view.interpolation = m_viewports.size() == 1 ? m_viewports[0].interpolation : m_singleSettings.interpolation;
  SceneToSave out = sceneWithEdits(m_scene, m_loadedMaterials, m_prepared, view);
  std::string ext = m_file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  const fs::path target = ext == ".json"   ? m_file
                          : m_file.empty() ? m_options.screenshotDir / "shadelab-scene.json"
                                           : m_file.parent_path() / (m_file.stem().string() + ".scene.json");
  out.scene.sourceFile = target;  // "file" paths are written relative to its folder
  const std::string text = scene::sceneToJsonText(out.scene) + "\n";
  try {
    writeFile(target, text);  // atomically: a failed save leaves the old file as it was
  } catch (const Error& e) {
    reportError(std::string("could not save the scene: ") + e.what());  // "cannot write 'x': reason"
    return;
  }
  std::fprintf(stderr, "shadelab: view: saved %s\n", target.c_str());
  // The saved file is what is shown now: later saves and the watch go to it, and the edits
  // are what was loaded.
  m_scene = std::move(out.scene);
  m_file = target;
  m_watch = FileWatch(target);
  m_loadedMaterials.clear();
  for (const scene::DrawItem& item : m_prepared.items) m_loadedMaterials.push_back(item.material);
  m_notices = {"saved " + target.string()};
  for (const std::string& u : out.unsaved) {
    m_notices.push_back("not saved: " + u);
    std::fprintf(stderr, "shadelab: view: not saved: %s\n", u.c_str());
  }
  m_pendingFrames = 2;
}

FrameTiming ViewerWindow::frame(bool finish) {
  FrameTiming timing;
  if (!m_geometry.drawable()) return timing;  // minimized: nothing to draw into
  const Clock::time_point start = Clock::now();
  if (m_shadowMapLight >= 0 && m_shadowMapDirty) updateShadowMapOverlay();
  drawViewports(timing);
  if (finish) glFinish();
  timing.scene = millisecondsSince(start);

  const Clock::time_point uiStart = Clock::now();
  drawUi(timing);
  if (finish) glFinish();
  timing.ui = millisecondsSince(uiStart);

  // A screenshot waits for a frame whose UI did not change, and at least one frame after the
  // one that handled the request: a window ImGui shows for the first time is hidden on its
  // first frame (to measure itself) and appears on the next. A UI that never settles is
  // taken after kMaxSettleFrames.
  const bool capture = m_screenshotRequested && ++m_screenshotFramesWaited >= 2 &&
                       (!timing.uiRedrawn || m_screenshotFramesWaited > kMaxSettleFrames);
  Image shot;
  if (capture) shot = readWindowPixels(m_geometry.framebufferRect());
  glfwSwapBuffers(m_window);
  timing.total = millisecondsSince(start);
  // Written after the swap: once the file exists, the window shows the same frame.
  if (capture) {
    m_screenshotRequested = false;
    writeScreenshot(shot);
  }
  // The first frames compile the shaders: they say nothing about the frame rate.
  if (++m_framesDrawn > 2) m_frameHistory.push_back(timing.total);
  if (m_frameHistory.size() > 60) m_frameHistory.pop_front();
  const double now = glfwGetTime();
  // Every quarter second, or every four frames' time when the frames are slower; on demand,
  // the first frame after a pause renews them.
  if (m_shownAt < 0.0 || now - m_shownAt >= std::max(0.25, 4.0e-3 * timing.total)) {
    m_shownAt = now;
    m_shownTiming = timing;
    const double meanMs = m_frameHistory.empty() ? 0.0 : mean({m_frameHistory.begin(), m_frameHistory.end()});
    m_shownFps = meanMs > 0.0 ? 1000.0 / meanMs : 0.0;
  }
  return timing;
}

void ViewerWindow::drawUi(FrameTiming& timing) {
  const Clock::time_point start = Clock::now();
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  if (m_viewports.size() > 1) drawLabels();
  if (m_showPanel) drawPanel();
  if (m_shadowMapLight >= 0) drawShadowMapOverlay();
  drawMessages();
  ImGui::Render();
  timing.uiBuild = millisecondsSince(start);
  if (m_uiDirect) m_uiLayer->drawDirect(*ImGui::GetDrawData());
  else timing.uiRedrawn = m_uiLayer->draw(*ImGui::GetDrawData());
}

void ViewerWindow::drawLabels() {
  if (!m_geometry.drawable()) return;
  ImDrawList* list = ImGui::GetForegroundDrawList();
  const std::vector<ViewRect> rects = viewportRects();
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const auto [left, top, right, bottom] = m_geometry.toWindow(rects[i]);
    const std::string text = m_viewports[i].label();
    const ImVec2 size = ImGui::CalcTextSize(text.c_str());
    const float pad = 6.0f * ImGui::GetIO().FontGlobalScale;
    // Bottom-left, clear of the panel (which sits at the top left).
    const ImVec2 at(left + pad, bottom - size.y - 3.0f * pad);
    list->AddRectFilled(ImVec2(at.x - pad, at.y - pad), ImVec2(at.x + size.x + pad, at.y + size.y + pad),
                        IM_COL32(0, 0, 0, 255));
    list->AddText(at, IM_COL32(255, 255, 255, 255), text.c_str());
    if (i > 0) list->AddRect(ImVec2(left, top), ImVec2(right, bottom), IM_COL32(96, 96, 96, 255));
  }
}

void ViewerWindow::updateShadowMapOverlay() {
  m_shadowMapDirty = false;
  m_shadowMapNote.clear();
  glDeleteTextures(GLsizei(m_shadowMapTextures.size()), m_shadowMapTextures.data());
  m_shadowMapTextures.clear();
  m_uiLayer->invalidate();  // new textures may get the old names
  const std::string light = "light " + std::to_string(m_shadowMapLight + 1);
  try {
    const scene::ShadowSetup setup = scene::computeShadowSetup(m_prepared);
    const int index = setup.lightShadow.at(std::size_t(m_shadowMapLight));
    if (index < 0) {
      m_shadowMapNote = light + " casts no shadows (turn them on in Lights)";
      return;
    }
    const scene::LightShadow& ls = setup.lights[std::size_t(index)];
    if (ls.layerCount == 0) {
      m_shadowMapNote = light + ": filter 'exact' has no map (the CPU backend ray casts it)";
      return;
    }
    // The maps depend on the lights and the geometry, not on the camera: any view will do.
    const std::vector<Image> layers = m_renderer->shadowMapImages(m_prepared);
    for (int i = 0; i < ls.layerCount; ++i) {
      const Image& img = layers.at(std::size_t(ls.params.layer + i));
      // Shown at most 256 texels wide: nearest samples are enough to judge a map by eye.
      const int n = std::min(img.width(), 256);
      std::vector<std::uint8_t> bytes(std::size_t(n) * std::size_t(n) * 4);
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const float d = img.at(x * img.width() / n, y * img.height() / n).x;
          const auto v = std::uint8_t(std::clamp(d, 0.0f, 1.0f) * 255.0f + 0.5f);
          std::uint8_t* p = &bytes[(std::size_t(y) * std::size_t(n) + std::size_t(x)) * 4];
          p[0] = p[1] = p[2] = v;
          p[3] = 255;
        }
      GLuint t = 0;
      glGenTextures(1, &t);
      glBindTexture(GL_TEXTURE_2D, t);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, n, n, 0, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glBindTexture(GL_TEXTURE_2D, 0);
      m_shadowMapTextures.push_back(t);
    }
  } catch (const Error& e) {
    m_shadowMapNote = light + ": " + e.what();
  }
}

void ViewerWindow::drawShadowMapOverlay() {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - 10.0f, 10.0f), ImGuiCond_Always, ImVec2(1.0f, 0.0f));
  const std::string title = "shadow map of light " + std::to_string(m_shadowMapLight + 1);
  ImGui::Begin(title.c_str(), nullptr,
               ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing);
  if (!m_shadowMapNote.empty()) ImGui::TextUnformatted(m_shadowMapNote.c_str());
  // A cube map's six faces in two rows: +x -x +y / -y +z -z.
  const float side = (m_shadowMapTextures.size() > 1 ? 128.0f : 256.0f) * io.FontGlobalScale;
  for (std::size_t i = 0; i < m_shadowMapTextures.size(); ++i) {
    if (i % 3 != 0) ImGui::SameLine();
    ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(m_shadowMapTextures[i])), ImVec2(side, side));
  }
  if (!m_shadowMapTextures.empty()) ImGui::TextDisabled("light depth: black near, white far");
  ImGui::End();
}

void ViewerWindow::drawMessages() {
  if (m_errors.empty() && m_warnings.empty() && m_notices.empty()) return;
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(0.5f * io.DisplaySize.x, io.DisplaySize.y - 10.0f), ImGuiCond_Always,
                          ImVec2(0.5f, 1.0f));
  ImGui::SetNextWindowSizeConstraints(ImVec2(0, 0), ImVec2(io.DisplaySize.x * 0.9f, io.DisplaySize.y * 0.5f));
  // Red while there are errors; the loader's warnings and notices alone on dark amber.
  ImGui::PushStyleColor(ImGuiCol_WindowBg,
                        m_errors.empty() ? ImVec4(0.35f, 0.25f, 0.05f, 1.0f) : ImVec4(0.55f, 0.08f, 0.08f, 1.0f));
  ImGui::Begin("messages", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing);
  ImGui::PushTextWrapPos(io.DisplaySize.x * 0.85f);
  for (const std::string& e : m_errors) ImGui::TextUnformatted(e.c_str());
  for (const std::string& w : m_warnings) ImGui::Text("warning: %s", w.c_str());
  for (const std::string& n : m_notices) ImGui::TextUnformatted(n.c_str());
  ImGui::PopTextWrapPos();
  if (ImGui::Button("Dismiss")) {
    m_errors.clear();
    m_warnings.clear();
    m_notices.clear();
  }
  ImGui::End();
  ImGui::PopStyleColor();
}

void ViewerWindow::writeScreenshot(const Image& image) {
  std::error_code ec;
  fs::create_directories(m_options.screenshotDir, ec);
  fs::path path;
  do {
    char name[64];
    std::snprintf(name, sizeof name, "shadelab-view-%04d.png", ++m_screenshotCounter);
    path = m_options.screenshotDir / name;
  } while (fs::exists(path, ec));
  try {
    writePng(path, image);
    std::fprintf(stderr, "shadelab: view: wrote %s (%dx%d)\n", path.c_str(), image.width(), image.height());
  } catch (const Error& e) {
    reportError(e.what());
  }
}

int ViewerWindow::viewportAt(double windowX, double windowY) const {
  return m_geometry.viewportAt(int(m_viewports.size()), windowX, windowY);
}

std::vector<int> ViewerWindow::keyTargets() const {
  const int hovered = viewportAt(m_cursorX, m_cursorY);
  if (hovered >= 0) return {hovered};
  std::vector<int> all(m_viewports.size());
  std::iota(all.begin(), all.end(), 0);
  return all;
}

void ViewerWindow::onKey(int key, int mods) {
  // Keys go to the panel only while one of its text fields is being typed in: ImGui (without
  // keyboard navigation) uses no other keys, and WantCaptureKeyboard, computed a frame ago,
  // would swallow a key pressed just after a drag in the panel ended.
  if (m_imguiReady && ImGui::GetIO().WantTextInput) return;
  auto setShading = [&](scene::Shading s) {
    for (int i : keyTargets()) m_viewports[std::size_t(i)].shading = s;
  };
  switch (key) {
    case GLFW_KEY_1:
    case GLFW_KEY_KP_1: setShading(scene::Shading::Flat); break;
    case GLFW_KEY_2:
    case GLFW_KEY_KP_2: setShading(scene::Shading::Gouraud); break;
    case GLFW_KEY_3:
    case GLFW_KEY_KP_3: setShading(scene::Shading::Phong); break;
    case GLFW_KEY_TAB: {
      // Cycles the materials' own models, then each model in turn (Shift: backwards).
      const int step = (mods & GLFW_MOD_SHIFT) ? -1 : 1;
      for (int i : keyTargets()) {
        std::optional<int>& m = m_viewports[std::size_t(i)].model;
        const int index = (m ? *m + 1 : 0) + step;  // 0 = own materials
        const int wrapped =
            (index % (shading::kModelCount + 1) + shading::kModelCount + 1) % (shading::kModelCount + 1);
        m = wrapped == 0 ? std::nullopt : std::optional<int>(wrapped - 1);
      }
      break;
    }
    case GLFW_KEY_H: m_showPanel = !m_showPanel; break;
    case GLFW_KEY_F: {
      m_camera.frame(m_bounds, viewportRects().front().aspect());
      break;
    }
    case GLFW_KEY_O:
      m_camera.setProjection(m_camera.projection() == scene::Projection::Perspective ? scene::Projection::Orthographic
                                                                                     : scene::Projection::Perspective);
      break;
    case GLFW_KEY_W: m_overlays.wireframe = !m_overlays.wireframe; break;
    case GLFW_KEY_N: m_overlays.vertexNormals = !m_overlays.vertexNormals; break;
    case GLFW_KEY_P:
      m_screenshotRequested = true;
      m_screenshotFramesWaited = 0;
      break;
    case GLFW_KEY_E: {
      // The next environment: none, studio, uniform, the last file (when there was one).
      const auto* first = std::begin(kEnvironmentChoices);
      const auto* at = std::find(first, std::end(kEnvironmentChoices), environmentChoice(m_prepared));
      EnvironmentChoice next = first[(at - first + 1) % std::size(kEnvironmentChoices)];
      if (next == EnvironmentChoice::File && m_environmentFile.empty()) next = EnvironmentChoice::None;
      chooseEnvironment(next, m_environmentFile);
      break;
    }
    case GLFW_KEY_LEFT_BRACKET:
    case GLFW_KEY_RIGHT_BRACKET:
      if (scene::Light* env = environmentLight(m_prepared)) {
        env->rotation = addRotation(env->rotation, key == GLFW_KEY_RIGHT_BRACKET ? 15.0f : -15.0f);
        environmentEdited();
      }
      break;
    case GLFW_KEY_B:
      if (scene::Light* env = environmentLight(m_prepared)) {
        env->background = !env->background;
        environmentEdited();
      }
      break;
    case GLFW_KEY_S:
      if (mods & GLFW_MOD_CONTROL) saveScene();
      break;
    case GLFW_KEY_ESCAPE: glfwSetWindowShouldClose(m_window, GLFW_TRUE); break;
    default: break;
  }
}

void ViewerWindow::onMouseButton(int button, int action, int mods) {
  m_pendingFrames = 2;
  if (action == GLFW_RELEASE) {
    if (button == m_dragButton) m_dragButton = -1;
    return;
  }
  if (m_dragButton >= 0 || (m_imguiReady && ImGui::GetIO().WantCaptureMouse)) return;
  // The position of the last cursor event, not glfwGetCursorPos(): queued motion may
  // already have moved the pointer on, and each delta must come from the event stream.
  if (m_cursorX < 0.0) glfwGetCursorPos(m_window, &m_cursorX, &m_cursorY);
  m_dragViewport = std::max(viewportAt(m_cursorX, m_cursorY), 0);
  m_dragButton = button;
  // Right or middle pans; so does Shift + left, for touchpads.
  m_dragPans = button != GLFW_MOUSE_BUTTON_LEFT || (mods & GLFW_MOD_SHIFT);
}

void ViewerWindow::onCursor(double x, double y) {
  const double dx = x - m_cursorX, dy = y - m_cursorY;
  m_cursorX = x;
  m_cursorY = y;
  if (m_dragButton < 0) {
    if (m_showPanel) m_pendingFrames = 2;  // hover highlights in the panel
    return;
  }
  const std::vector<ViewRect> rects = viewportRects();
  // The drag is measured in window coordinates, so is the viewport's height.
  const float height = m_geometry.heightInWindowUnits(rects[std::size_t(m_dragViewport) % rects.size()]);
  if (m_dragPans) m_camera.pan(float(dx), float(dy), height);
  else m_camera.orbit(float(dx), float(dy), height);
  m_pendingFrames = 2;
}

void ViewerWindow::onScroll(double dy) {
  m_pendingFrames = 2;
  if (m_imguiReady && ImGui::GetIO().WantCaptureMouse) return;
  m_camera.zoom(float(dy));
}

void ViewerWindow::onDrop(int count, const char** paths) {
  // An .hdr or .exr lights the scene shown (after a scene or model dropped with it opens);
  // anything else is opened, as a scene or a model.
  std::vector<fs::path> maps, others;
  for (int i = 0; i < count; ++i) (isEnvironmentFile(paths[i]) ? maps : others).emplace_back(paths[i]);
  if (others.size() > 1)
    reportError("dropped " + std::to_string(others.size()) + " scenes or models; opening the first, " +
                others[0].string());
  if (maps.size() > 1)
    reportError("dropped " + std::to_string(maps.size()) + " environment maps; using the first, " + maps[0].string());
  if (!others.empty()) load(others[0], false);
  if (!maps.empty()) chooseEnvironment(EnvironmentChoice::File, maps[0]);
}

void ViewerWindow::run() {
  while (!glfwWindowShouldClose(m_window)) {
    // Draw on demand: an idle viewer waits for input or the next file check.
    if (m_pendingFrames > 0) glfwPollEvents();
    else glfwWaitEventsTimeout(0.25);
    checkFileWatch();
    if (m_pendingFrames <= 0 && !m_screenshotRequested) continue;
    if (m_pendingFrames >= 2) m_settleFrames = 0;  // an event asked for them
    --m_pendingFrames;
    // Finished between the parts, so the panel's scene and UI times are each their own (the
    // GPU would otherwise bill the scene's last work to the UI's first wait).
    const FrameTiming t = frame(true);
    // Until the UI has settled: a frame whose draw data differ from the last one's asks for
    // the next (an opened section or a new text resizes the panel over several frames).
    if (t.uiRedrawn && m_pendingFrames <= 0 && m_settleFrames < kMaxSettleFrames) {
      m_pendingFrames = 1;
      ++m_settleFrames;
    } else if (!t.uiRedrawn) {
      m_settleFrames = 0;
    }
    if (m_screenshotRequested) m_pendingFrames = std::max(m_pendingFrames, 1);
  }
}

void ViewerWindow::runBenchmark(int frames) {
  // Three ways in alternating blocks, so that all of them see the same load on a shared
  // machine: the panel through the UI layer (as the viewer draws it), the panel drawn by
  // ImGui's backend straight into the window (without the layer), and no panel. The first
  // frames of each block are not counted: ImGui sizes a window that appears over two
  // frames, and the layer is then drawn anew.
  // With an environment light, a fourth way: as the first, the environment rotated by one
  // degree before each frame, as a drag of the panel's slider does (the update is timed).
  constexpr int kWarmUp = 5, kBlock = 10, kSettle = 3;
  enum Mode { Layer, Direct, None, Rotating };
  struct Samples {
    std::vector<double> total, scene, cpuRender, ui, uiBuild, uiShare, update;
    int redrawn = 0;
  };
  Samples s[4];
  std::vector<Mode> modes = {Layer, Direct, None};
  if (m_prepared.environment) modes.push_back(Rotating);
  std::size_t rects = 0, pixels = 0;
  for (int i = 0; i < kWarmUp; ++i) frame(true);
  while (int(s[None].total.size()) < frames) {
    for (Mode mode : modes) {
      m_showPanel = mode != None;
      m_uiDirect = mode == Direct;
      Samples& out = s[mode];
      for (int i = 0; i < kSettle + kBlock && int(out.total.size()) < frames; ++i) {
        glfwPollEvents();
        if (glfwWindowShouldClose(m_window)) return;
        if (mode == Rotating) {
          const Clock::time_point updateStart = Clock::now();
          scene::Light& env = m_prepared.lights.at(std::size_t(m_prepared.environmentLight));
          env.rotation = addRotation(env.rotation, 1.0f);
          environmentEdited();
          if (i >= kSettle) out.update.push_back(millisecondsSince(updateStart));
        }
        const FrameTiming t = frame(true);
        if (i < kSettle) continue;
        out.total.push_back(t.total);
        out.scene.push_back(t.scene);
        out.cpuRender.push_back(t.cpuRender);
        out.ui.push_back(t.ui);
        out.uiBuild.push_back(t.uiBuild);
        out.uiShare.push_back(t.ui / t.total);
        out.redrawn += t.uiRedrawn;
        if (mode == Layer) {
          rects = m_uiLayer->compositeRects().size();
          pixels = 0;
          for (const ViewRect& r : m_uiLayer->compositeRects()) pixels += std::size_t(r.width) * std::size_t(r.height);
        }
      }
    }
  }
  m_uiDirect = false;
  const bool cpu = m_backend == render::BackendKind::Cpu;
  std::printf(
      "viewer benchmark: %d frames each, %dx%d framebuffer, %zu viewport(s), %zu triangles per viewport, "
      "%d sample(s), %s%s\n",
      frames, m_geometry.framebufferWidth, m_geometry.framebufferHeight, m_viewports.size(), m_triangles, m_samples,
      cpu ? "CPU backend, shown through " : "", m_glRenderer.c_str());
  if (m_prepared.environment)
    std::printf("environment %s (%d x %d), prefiltered once in %.1f ms\n", m_prepared.environment->name().c_str(),
                m_prepared.environment->map().width, m_prepared.environment->map().height,
                m_prepared.environment->prefilterMilliseconds());
  const char* names[4] = {"panel (UI layer)", "panel (direct)  ", "no panel        ", "env. rotating   "};
  for (Mode mode : modes) {
    const Samples& x = s[mode];
    std::printf(
        "%s: frame mean %.2f ms, median %.2f ms (%.1f fps); median scene %.2f ms, UI %.2f ms (building %.2f ms), "
        "UI share %.1f%%\n",
        names[mode], mean(x.total), median(x.total), 1000.0 / median(x.total), median(x.scene), median(x.ui),
        median(x.uiBuild), 100.0 * median(x.uiShare));
    if (cpu)
      std::printf("                  of the scene: the CPU backend's rendering %.2f ms (median)\n",
                  median(x.cpuRender));
    if (mode == Rotating)
      std::printf("                  the rotation's update before the frame %.4f ms (median), max %.4f ms\n",
                  median(x.update), *std::max_element(x.update.begin(), x.update.end()));
  }
  for (Mode mode : {Layer, Direct})
    std::printf("%s vs no panel: %+.1f%% of the frame (medians)\n", names[mode],
                100.0 * (median(s[mode].total) - median(s[None].total)) / median(s[mode].total));
  if (m_prepared.environment)
    std::printf("%s vs panel (UI layer): %+.1f%% of the frame (medians)\n", names[Rotating],
                100.0 * (median(s[Rotating].total) - median(s[Layer].total)) / median(s[Layer].total));
  std::printf("UI layer redrawn in %d of %d frames, composited in %zu rectangle(s), %.1f%% of the framebuffer\n",
              s[Layer].redrawn, frames, rects,
              100.0 * double(pixels) / (double(m_geometry.framebufferWidth) * double(m_geometry.framebufferHeight)));
}

void runViewer(const ViewerOptions& options) {
  ViewerWindow window(options);
  if (options.benchmarkFrames > 0) window.runBenchmark(options.benchmarkFrames);
  else window.run();
}

}  // namespace shadelab::viewer
