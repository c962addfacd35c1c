// `shadelab view`: the interactive viewer. A GLFW window with an OpenGL 3.3 core context,
// the scene drawn into one to four linked viewports by render/gl's GlRenderer or by the CPU
// backend (its frames shown through a texture), a Dear ImGui panel to switch everything
// live, overlays, screenshots, a file watch and saving the edited scene. docs/viewer.md
// describes its controls.
#pragma once

#include <shadelab/render/backend.h>
#include <shadelab/scene/scene.h>

#include <filesystem>
#include <optional>

namespace shadelab::viewer {

struct ViewerOptions {
  std::filesystem::path file;  // empty: the default scene
  int width = 1280;            // window size in screen coordinates
  int height = 720;
  int split = 1;                                          // viewports, 1..4
  render::BackendKind backend = render::BackendKind::Gl;  // what draws the viewports
  int threads = 0;                                        // the CPU backend's (0: all hardware threads)
  std::filesystem::path screenshotDir = ".";
  std::optional<scene::Shading> shading;  // the single view's (default: the scene's)
  std::optional<int> model;               // one reflection model for every material
  std::optional<int> samples;             // MSAA (default: the scene's)
  bool hidePanel = false;
  int shadowMapLight = 0;  // > 0: show the shadow map of lights[shadowMapLight - 1]
  // > 0: draw this many frames with the panel and as many without, print the frame times
  // and the UI's share, and exit (docs/viewer.md, "Speed").
  int benchmarkFrames = 0;
};

// Opens the window and runs until it is closed. Throws Error(NoOpenGL) when there is no
// display or no OpenGL 3.3 core context; every later error (a bad file, a shader failure)
// is shown in the window instead.
void runViewer(const ViewerOptions& options);

// The message of that Error(NoOpenGL), naming the headless alternative.
inline constexpr const char* kNoDisplayMessage =
    "no display: the viewer needs a window (X11 or Wayland); to render without a display use `shadelab render`";

}  // namespace shadelab::viewer
