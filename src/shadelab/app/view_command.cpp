#if SHADELAB_HAVE_VIEWER

#include <shadelab/app/view_command.h>

#include <shadelab/app/flags.h>
#include <shadelab/render/backend.h>
#include <shadelab/scene/scene.h>
#include <shadelab/shading/shading.h>
#include <shadelab/viewer/viewer.h>

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace shadelab::app {

void addViewCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("view", "Open the interactive viewer (a window: X11 or Wayland)");
  struct Flags {
    std::string file, screenshotDir = ".", shading, model, backend = "gl";
    int width = 1280, height = 720, split = 1, benchmarkFrames = 0, shadowMap = 0, threads = 0;
    std::optional<int> samples;
    bool hidePanel = false;
  };
  auto f = std::make_shared<Flags>();
  cmd->add_option("file", f->file,
                  "Scene (.json) or model (.obj, .gltf, .glb, .ply, .stl, .off); omitted: the default scene");
  cmd->add_option("--width", f->width, "Window width (screen coordinates)")
      ->check(CLI::Range(64, 16384))
      ->capture_default_str();
  cmd->add_option("--height", f->height, "Window height (screen coordinates)")
      ->check(CLI::Range(64, 16384))
      ->capture_default_str();
  cmd->add_option("--split", f->split,
                  "Viewports side by side with linked cameras: 1 to 4 (flat, gouraud, phong, phong/screen)")
      ->check(CLI::Range(1, 4))
      ->capture_default_str();
  cmd->add_option("--backend", f->backend,
                  "Renderer of the viewports: gl (OpenGL, in the window's context) or cpu (the reference rasterizer, "
                  "its frames shown through a texture)")
      ->check(choice({"gl", "cpu"}))
      ->capture_default_str();
  cmd->add_option("--threads", f->threads, "CPU backend threads (0: all)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--screenshot-dir", f->screenshotDir, "Folder for the screenshots the P key takes")
      ->capture_default_str();
  cmd->add_option("--shading", f->shading, "Starting shading: flat, gouraud or phong (default: the scene's)")
      ->check(choice({"flat", "gouraud", "phong"}));
  cmd->add_option("--model", f->model, "One reflection model for every material (default: each material's own)")
      ->check(choice({"lambert", "phong", "blinn-phong", "blinn-phong-normalized", "cook-torrance", "ward",
                      "ashikhmin-shirley", "kajiya-kay", "oren-nayar"}));
  cmd->add_option("--samples", f->samples, "MSAA samples per pixel: 1, 2, 4 or 8 (default: the scene's)")
      ->check(choice({"1", "2", "4", "8"}));
  cmd->add_flag("--hide-panel", f->hidePanel, "Start with the panel hidden (H shows it)");
  cmd->add_option("--shadow-map", f->shadowMap, "Show the shadow map of light N (1 = the scene's first light)")
      ->check(CLI::Range(1, 32));
  cmd->add_option("--benchmark-frames", f->benchmarkFrames,
                  "Draw N frames with the panel and N without, print the frame times and the UI's share, and exit")
      ->check(CLI::Range(1, 100000));
  cmd->callback([f] {
    viewer::ViewerOptions o;
    o.file = f->file;
    o.width = f->width;
    o.height = f->height;
    o.split = f->split;
    o.backend = *render::parseBackend(f->backend);
    o.threads = f->threads;
    o.screenshotDir = f->screenshotDir;
    if (!f->shading.empty()) o.shading = scene::parseShading(f->shading);
    if (!f->model.empty()) o.model = shading::parseModel(f->model);
    o.samples = f->samples;
    o.hidePanel = f->hidePanel;
    o.shadowMapLight = f->shadowMap;
    o.benchmarkFrames = f->benchmarkFrames;
    viewer::runViewer(o);
  });
}

}  // namespace shadelab::app

#endif  // SHADELAB_HAVE_VIEWER
