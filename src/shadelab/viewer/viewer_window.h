// The viewer's window and everything it owns; private to the viewer layer (runViewer() in
// viewer.h is the entry point). The panel code lives in viewer_panel.cpp.
#pragma once

#include <shadelab/geometry/mesh.h>
#include <shadelab/render/backend.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/viewer/environment_controls.h>
#include <shadelab/viewer/frame_targets.h>
#include <shadelab/viewer/layout.h>
#include <shadelab/viewer/orbit_camera.h>
#include <shadelab/viewer/overlays.h>
#include <shadelab/viewer/scene_source.h>
#include <shadelab/viewer/ui_layer.h>
#include <shadelab/viewer/viewer.h>

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <array>
#include <deque>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace shadelab::render::gl {
class GlRenderer;
}

namespace shadelab::viewer {

// How long one frame took, split into its parts (milliseconds, wall time, each part
// finished with glFinish).
struct FrameTiming {
  double total = 0.0;      // input to swap
  double scene = 0.0;      // viewports and overlays (the CPU backend: rendering and the upload)
  double cpuRender = 0.0;  // of which the CPU backend's rendering (Renderer::render)
  double ui = 0.0;         // building and drawing the panel, labels and errors
  double uiBuild = 0.0;    // of which building (ImGui's CPU side, before drawing)
  // The GL renderer's GPU time over all viewports, where the driver's timer query measures
  // the GPU (render::RenderStats::gpuMilliseconds; not on llvmpipe, not for the CPU backend).
  std::optional<double> gpu;
  bool uiRedrawn = false;  // the UI's cached layer was drawn anew (ui_layer.h)
};

class ViewerWindow {
 public:
  explicit ViewerWindow(const ViewerOptions& options);  // throws Error(NoOpenGL)
  ~ViewerWindow();
  ViewerWindow(const ViewerWindow&) = delete;
  ViewerWindow& operator=(const ViewerWindow&) = delete;

  void run();
  void runBenchmark(int frames);

 private:
  // Loading; errors go to the error area and leave the current scene in place.
  void load(const std::filesystem::path& path, bool keepCamera);
  void checkFileWatch();
  void reportError(const std::string& message);
  // Ctrl+S: the scene with the edits (scene_edits.h) into the opened .json, or for a model or
  // the default scene a new one (MODEL.scene.json beside the model, shadelab-scene.json in
  // the screenshot folder), which is then the viewer's file.
  void saveScene();
  int maxSamples() const { return m_backend == render::BackendKind::Cpu ? 8 : m_glMaxSamples; }
  void setBackend(render::BackendKind backend);
  void refreshLights();
  // The environment (environment_controls.h): a new source is loaded (a bad file is reported
  // and the environment shown stays); a parameter edit only updates the shading parameters.
  void chooseEnvironment(EnvironmentChoice choice, const std::filesystem::path& file = {});
  void environmentEdited();
  void setSplit(int count);

  FrameTiming frame(bool finish);
  void drawViewports(FrameTiming& timing);
  scene::PreparedScene viewScene(const ViewportSettings& settings, float aspect) const;
  void drawUi(FrameTiming& timing);
  void drawPanel();  // viewer_panel.cpp
  void drawMaterialEditor(scene::Material& material);
  void drawLightEditor();
  void drawEnvironmentEditor();
  void drawLabels();
  void updateShadowMapOverlay();
  void drawShadowMapOverlay();
  void drawMessages();  // errors, the loader's warnings and notices, at the bottom
  void writeScreenshot(const Image& image);

  // Input, from GLFW's callbacks.
  void onKey(int key, int mods);
  void onMouseButton(int button, int action, int mods);
  void onCursor(double x, double y);
  void onScroll(double dy);
  void onDrop(int count, const char** paths);
  int viewportAt(double windowX, double windowY) const;
  std::vector<int> keyTargets() const;  // the viewports a shading/model key changes
  std::vector<ViewRect> viewportRects() const { return m_geometry.viewports(int(m_viewports.size())); }
  // ImGui's style and font scale from the content scale and the framebuffer scale.
  void applyUiScale();

  ViewerOptions m_options;
  GLFWwindow* m_window = nullptr;
  bool m_imguiReady = false;
  std::unique_ptr<render::gl::GlRenderer> m_renderer;
  render::BackendKind m_backend = render::BackendKind::Gl;
  std::unique_ptr<render::Renderer> m_cpu;  // the CPU backend's frame buffers, kept between frames
  std::unique_ptr<OverlayRenderer> m_overlayRenderer;
  std::unique_ptr<FrameTargets> m_targets;
  std::unique_ptr<UiLayer> m_uiLayer;
  // Framebuffer pixels and screen coordinates, cached from GLFW's callbacks (asking GLFW on
  // X11 is a round trip to the server).
  WindowGeometry m_geometry;
  float m_contentScale = 1.0f;  // GLFW's, of the window's monitor
  float m_uiScale = 0.0f;       // the ImGui style and font scale applied
  int m_glMaxSamples = 1;
  std::string m_glRenderer;

  // The scene as loaded and as drawn (edits go to m_prepared directly), and its items'
  // materials as loaded (what Ctrl+S compares the edits with).
  scene::Scene m_scene;
  scene::PreparedScene m_prepared;
  std::vector<scene::Material> m_loadedMaterials;
  std::filesystem::path m_file;
  bool m_fileLoaded = true;  // the file's last (re)load worked: Ctrl+S may write over it
  FileWatch m_watch;
  double m_lastWatchCheck = 0.0;
  geometry::Bounds m_bounds;
  glm::vec3 m_center{0.0f};
  float m_radius = 1.0f;

  OrbitCamera m_camera;
  std::vector<ViewportSettings> m_viewports;
  ViewportSettings m_singleSettings;  // restored when the split view closes
  OverlaySettings m_overlays;
  int m_shadowMapLight = -1;                // the light whose shadow map is shown, -1: none
  bool m_shadowMapDirty = true;             // lights or geometry changed since the maps were read
  std::vector<GLuint> m_shadowMapTextures;  // one per layer of that light (cube: six)
  std::string m_shadowMapNote;              // why there is no map to show
  int m_samples = 1;
  float m_exposure = 1.0f;
  bool m_showPanel = true;
  bool m_uiDirect = false;  // the benchmark's comparison: ImGui drawn without the cached layer
  int m_newLightType = 2;   // shading::LIGHT_POINT
  // The last environment file shown (E and the panel come back to it) and the panel's path field.
  std::filesystem::path m_environmentFile;
  std::array<char, 4096> m_environmentPath{};

  std::vector<std::string> m_errors;
  std::vector<std::string> m_warnings;  // the loader's, for the file shown
  std::vector<std::string> m_notices;   // what Ctrl+S did

  // Drag state; positions in window (screen) coordinates.
  int m_dragButton = -1;
  bool m_dragPans = false;
  int m_dragViewport = 0;
  double m_cursorX = -1.0, m_cursorY = -1.0;

  // Frames still to draw after an event; then more while the UI's draw data still change
  // from one frame to the next (an opened section resizes the panel over a few frames), at
  // most kMaxSettleFrames in a row.
  static constexpr int kMaxSettleFrames = 30;
  int m_pendingFrames = 2;
  int m_settleFrames = 0;
  // P asks for a screenshot; it is taken from a settled frame (the capture in frame()) so that
  // what a key pressed just before it changed in the UI is in the picture.
  bool m_screenshotRequested = false;
  int m_screenshotFramesWaited = 0;
  int m_screenshotCounter = 0;
  int m_framesDrawn = 0;
  std::deque<double> m_frameHistory;  // the last frames' totals, for the FPS shown
  // The times the panel shows, renewed four times a second, or every four frames' time when
  // the frames are slower: readable, and a panel that does not change every frame lets the
  // UI layer's cache hit.
  FrameTiming m_shownTiming;
  double m_shownFps = 0.0;
  double m_shownAt = -1.0;  // glfwGetTime() of the last renewal
  std::size_t m_triangles = 0;
};

}  // namespace shadelab::viewer
