#include <shadelab/app/commands.h>

#include <shadelab/app/camera_flags.h>
#include <shadelab/app/compare_command.h>
#include <shadelab/app/figure.h>
#include <shadelab/app/flags.h>
#include <shadelab/app/scene_input.h>
#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/import/model_library.h>
#include <shadelab/lab/exact.h>
#include <shadelab/render/backend.h>
#include <shadelab/render/gl/context_egl.h>
#include <shadelab/render/output_image.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/messages.h>
#include <shadelab/scene/presets.h>
#include <shadelab/scene/scene_json.h>
#include <shadelab/scene/shadow_setup.h>

#if SHADELAB_HAVE_VIEWER
#include <shadelab/app/view_command.h>
#endif

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace shadelab::app {

namespace fs = std::filesystem;

namespace {

// Options shared by render and figure.
struct BackendFlags {
  std::string backend = "gl";
  int threads = 0;
  std::string strategy = "tiled";
  std::string isa = "auto";
  std::string eglPlatform = "auto";

  void add(CLI::App& cmd) {
    cmd.add_option("--backend", backend, "Renderer: gl (OpenGL 3.3 core, headless EGL) or cpu (reference rasterizer)")
        ->check(choice({"gl", "cpu"}))
        ->capture_default_str();
    cmd.add_option("--threads", threads, "CPU backend threads (0: all; at most 256)")
        ->check(CLI::Range(0, render::kMaxThreads));
    cmd.add_option("--strategy", strategy,
                   "CPU backend rasterization: tiled (edge functions) or scanline (the thesis's DDA)")
        ->check(choice({"tiled", "scanline"}))
        ->capture_default_str();
    cmd.add_option("--isa", isa,
                   "CPU backend instruction set: auto (the widest this CPU has), x86-64, avx2, avx512, or scalar "
                   "(the reference path: plain per-pixel code on one thread)")
        ->check(CLI::IsMember({"auto", "scalar", "x86-64", "avx2", "avx512"}))
        ->capture_default_str();
    cmd.add_option("--egl-platform", eglPlatform, "EGL platform: auto, device (GPU) or surfaceless (Mesa)")
        ->check(choice({"auto", "device", "surfaceless"}))
        ->capture_default_str();
  }
  render::RenderOptions options() const {
    render::RenderOptions o;
    o.backend = *render::parseBackend(backend);
    o.threads = threads;
    o.strategy = strategy == "scanline" ? render::RasterStrategy::Scanline : render::RasterStrategy::Tiled;
    o.isa = *render::parseCpuIsa(isa);
    o.eglPlatform = eglPlatform;
    return o;
  }
};

void addRender(CLI::App& app) {
  auto* cmd = app.add_subcommand("render",
                                 "Render a scene (or the built-in default scene) to PNG, PFM, OpenEXR or Radiance HDR");
  auto input = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto ov = std::make_shared<SceneOverrides>();
  auto flags = std::make_shared<BackendFlags>();
  auto importFlags = std::make_shared<ImportFlags>();
  auto cameraFlags = std::make_shared<CameraFlags>();
  auto stats = std::make_shared<bool>(false);
  cmd->add_option("scene", *input,
                  "Scene file (.json) or model (.obj, .gltf, .glb, .ply, .stl, .off); omitted: the default scene");
  cmd->add_option("-o,--output", *out,
                  "Output image: .png (display-encoded, 8-bit), .pfm (linear float RGB), .exr (linear RGBA OpenEXR) "
                  "or .hdr (linear Radiance RGBE)")
      ->required();
  auto exrType = std::make_shared<std::string>("half");
  cmd->add_option("--exr-type", *exrType, "OpenEXR pixel type: half (16-bit float) or float (32-bit)")
      ->check(CLI::IsMember({"half", "float"}))
      ->capture_default_str();
  ov->add(*cmd);
  flags->add(*cmd);
  importFlags->add(*cmd);
  cameraFlags->add(*cmd);
  cmd->add_flag("--stats", *stats, "Print frame time and invocation counts");
  auto debug = std::make_shared<std::string>();
  cmd->add_option("--debug", *debug,
                  "shadow-map: also write each shadow map layer as OUT-<light>.png (grey = stored depth)")
      ->check(choice({"shadow-map"}));
  cmd->callback([=] {
    const fs::path outPath = *out;
    render::checkOutputPath(outPath);
    (void)cameraFlags->request(*ov);  // a malformed camera flag fails before anything loads
    import::ModelLibrary models = importFlags->library();
    scene::Scene s = loadSceneInput(*input, models);
    ov->apply(s);
    scene::PreparedScene prepared = models.prepare(s);
    ov->applyToMaterials(prepared);
    const std::vector<Shot> shots = chooseShots(*cameraFlags, *ov, *input, models, prepared);
    render::Renderer renderer;
    const bool exact = prepared.render.shading == scene::Shading::Exact;
    if (exact) lab::checkExactSupported(prepared);  // before any output
    if (!exact && ov->samples && flags->options().backend == render::BackendKind::Gl) {
      const render::gl::ContextInfo& gl = renderer.glContext(flags->eglPlatform).info();
      if (*ov->samples > gl.maxSamples)
        throw Error("--samples " + std::to_string(*ov->samples) + ": " + gl.glRenderer + " supports at most " +
                        std::to_string(gl.maxSamples) +
                        " samples per pixel; the CPU backend supports 1, 2, 4 and 8 "
                        "(add --backend cpu)",
                    ErrorKind::Usage);
    }
    for (std::size_t shot = 0; shot < shots.size(); ++shot) {
      applyShot(prepared, shots[shot]);
      const fs::path shotOut = shotPath(outPath, shot, shots.size());
      render::RenderResult r =
          exact ? lab::renderExact(prepared, flags->threads) : renderer.render(prepared, flags->options());
      render::writeOutputImage(shotOut, render::exposedImage(std::move(r.image), prepared.render), prepared.render,
                               render::describeRender(prepared, exact ? "exact" : flags->backend),
                               *exrType == "float" ? ExrPixelType::Float : ExrPixelType::Half);
      if (*debug == "shadow-map") {
        const std::vector<Image> maps = renderer.shadowMapImages(prepared, flags->options());
        const std::vector<std::string> names = scene::shadowLayerNames(scene::computeShadowSetup(prepared));
        if (maps.empty()) std::fprintf(stderr, "shadelab: no light casts shadows: no shadow maps to write\n");
        for (std::size_t i = 0; i < maps.size(); ++i) {
          fs::path p = shotOut;
          p.replace_filename(shotOut.stem().string() + "-" + (i < names.size() ? names[i] : std::to_string(i)) +
                             ".png");
          writePng(p, maps[i]);
          std::fprintf(stderr, "shadelab: wrote %s (%dx%d)\n", p.c_str(), maps[i].width(), maps[i].height());
        }
      }
      if (*stats) {
        std::printf("frame: %.3f ms wall (%s)", r.stats.frameMilliseconds,
                    exact ? "exact: ray cast on the CPU" : (flags->backend + " backend").c_str());
        if (r.stats.gpuMilliseconds) std::printf(", GPU %.3f ms (timer query)", *r.stats.gpuMilliseconds);
        else if (!exact && flags->options().backend == render::BackendKind::Gl)
          std::printf(", no GPU time (a software rasterizer: its timer query does not measure the drawing)");
        std::printf("\n");
        if (exact) {
          std::printf("shaded samples: %llu (rays to the exact surfaces)\n",
                      static_cast<unsigned long long>(r.stats.fragmentInvocations));
        } else {
          std::printf("triangles: %zu in scene, %llu drawn\n", prepared.triangleCount(),
                      static_cast<unsigned long long>(r.stats.trianglesDrawn));
          std::printf("vertex invocations: %llu\nfragment invocations: %llu\n",
                      static_cast<unsigned long long>(r.stats.vertexInvocations),
                      static_cast<unsigned long long>(r.stats.fragmentInvocations));
        }
      }
      std::fprintf(stderr, "shadelab: wrote %s (%dx%d)\n", shotOut.c_str(), prepared.render.width,
                   prepared.render.height);
    }
  });
}

void addFigure(CLI::App& app) {
  auto* cmd = app.add_subcommand("figure",
                                 "Render the comparison figure: columns flat, Gouraud, Phong; rows sphere and cube, "
                                 "or your scene or model");
  auto input = std::make_shared<std::string>();
  auto importFlags = std::make_shared<ImportFlags>();
  auto out = std::make_shared<std::string>();
  auto flags = std::make_shared<BackendFlags>();
  auto panel = std::make_shared<int>(256);
  auto samples = std::make_shared<int>(4);
  auto materials = std::make_shared<bool>(false);
  auto shadows = std::make_shared<bool>(false);
  cmd->add_option("scene", *input,
                  "Scene file (.json) or model (.obj, .gltf, .glb) to show in flat, Gouraud and Phong shading; "
                  "omitted: the sphere and the cube");
  cmd->add_option("-o,--output", *out, "Output PNG")->required();
  cmd->add_flag("--materials", *materials,
                "Render the material chart instead (roughness x metallic, anisotropy, surfaces, metals)");
  cmd->add_flag("--shadows", *shadows,
                "Render the shadow filters side by side instead (hard, PCF, PCSS, exact; exact needs the CPU backend)");
  cmd->add_option("--panel-size", *panel, "Panel size in pixels")->check(CLI::Range(32, 4096))->capture_default_str();
  cmd->add_option("--samples", *samples, "MSAA samples per pixel")
      ->check(choice({"1", "2", "4", "8"}))
      ->capture_default_str();
  auto images = std::make_shared<std::vector<std::string>>();
  auto panelWidth = std::make_shared<int>(0);
  auto columns = std::make_shared<int>(4);
  auto title = std::make_shared<std::string>();
  cmd->add_option(
      "--image", *images,
      "A contact sheet of images instead: LABEL=FILE (PNG or JPEG; LABEL= for an empty panel), repeated, each "
      "scaled to fit its panel");
  cmd->add_option("--panel-width", *panelWidth, "Contact sheet: panel width in pixels (default: --panel-size)")
      ->check(CLI::Range(32, 4096));
  cmd->add_option("--columns", *columns, "Contact sheet: panels per row")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--title", *title, "Contact sheet: a title line");
  flags->add(*cmd);
  importFlags->add(*cmd);
  cmd->callback([=] {
    const fs::path outPath = *out;
    render::checkOutputPath(outPath);
    if (!input->empty() && (*materials || *shadows))
      throw Error(
          std::string(*materials ? "--materials" : "--shadows") + " draws built-in scenes; give it no scene file",
          ErrorKind::Usage);
    if (!images->empty()) {
      FigureLayout layout;
      layout.panelSize = *panel;
      layout.panelWidth = *panelWidth;
      layout.columns = *columns;
      layout.title = *title;
      layout.textScale = 1;  // sample names are long
      std::vector<LabelledImage> panels;
      for (const std::string& item : *images) {
        const std::size_t eq = item.find('=');
        if (eq == std::string::npos) throw Error("--image: expected LABEL=FILE, got '" + item + "'", ErrorKind::Usage);
        const fs::path file = item.substr(eq + 1);
        const int w = *panelWidth > 0 ? *panelWidth : *panel;
        if (file.empty()) {  // LABEL= : a panel with its label only
          panels.push_back({Image(1, 1, glm::vec4(1.0f)), item.substr(0, eq)});
          continue;
        }
        if (!fs::exists(file)) throw Error("--image: '" + file.string() + "': no such file");
        panels.push_back({fitImage(readImage(file), w, *panel), item.substr(0, eq)});
      }
      const Image sheet = composeFigure(layout, panels);
      writeImage(outPath, sheet);
      std::fprintf(stderr, "shadelab: wrote %s (%dx%d)\n", outPath.c_str(), sheet.width(), sheet.height());
      return;
    }
    render::Renderer renderer;
    import::ModelLibrary models = importFlags->library();
    const Image fig = *materials ? materialChart(renderer, flags->options(), std::min(*panel, 160), *samples)
                      : *shadows ? shadowFigure(renderer, flags->options(), *samples)
                      : !input->empty()
                          ? sceneFigure(renderer, flags->options(), loadSceneInput(*input, models),
                                        fs::path(*input).filename().string(), models.loader(), *panel, *samples)
                          : comparisonFigure(renderer, flags->options(), *panel, *samples);
    writeImage(outPath, fig);
    std::fprintf(stderr, "shadelab: wrote %s (%dx%d)\n", outPath.c_str(), fig.width(), fig.height());
  });
}

void addScene(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "scene",
      "Print a built-in scene, or the scene shadelab builds for a model file, as JSON: a starting point for your own");
  auto name = std::make_shared<std::string>("default");
  auto importFlags = std::make_shared<ImportFlags>();
  const std::vector<std::string> names = scene::builtInSceneNames();
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  cmd->add_option(
         "name", *name,
         "A built-in scene (" + list + ") or a model (.obj, .gltf, .glb, .ply, .stl, .off) or scene (.json) file")
      ->capture_default_str();
  importFlags->add(*cmd);
  cmd->callback([=] {
    scene::Scene s;
    if (std::find(names.begin(), names.end(), *name) != names.end()) {
      s = *scene::builtInScene(*name);
    } else if (fs::exists(*name)) {
      import::ModelLibrary models = importFlags->library();
      s = loadSceneInput(*name, models);
      models.prepare(s);     // every file it names loads (and warns) now, not when it is rendered
      s.sourceFile.clear();  // "file" paths as given: relative to where the command runs
    } else {
      const std::string guess = scene::closestName(*name, {names.begin(), names.end()});
      throw Error("scene '" + *name + "': no such built-in scene or file" +
                      (guess.empty() ? "" : "; did you mean '" + guess + "'?") + " (built-in: " + list + ")",
                  ErrorKind::Usage);
    }
    std::cout << scene::sceneToJsonText(s) << "\n";
  });
  auto* presets = app.add_subcommand("presets", "List the material presets");
  presets->callback([] {
    for (const std::string& n : scene::presetNames()) std::cout << n << "\n";
  });
}

void addInfo(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Print the EGL platform and the OpenGL vendor, renderer and version");
  auto platform = std::make_shared<std::string>("auto");
  cmd->add_option("--egl-platform", *platform, "EGL platform: auto, device or surfaceless")
      ->check(choice({"auto", "device", "surfaceless"}));
  cmd->callback([=] {
    auto ctx = render::gl::HeadlessContext::create(*platform);
    const render::gl::ContextInfo& i = ctx->info();
    std::printf("shadelab %s\n", SHADELAB_VERSION);
    std::printf("EGL platform:   %s\n", i.platform.c_str());
    std::printf("EGL vendor:     %s (EGL %s)\n", i.eglVendor.c_str(), i.eglVersion.c_str());
    std::printf("GL vendor:      %s\n", i.glVendor.c_str());
    std::printf("GL renderer:    %s\n", i.glRenderer.c_str());
    std::printf("GL version:     %s\n", i.glVersion.c_str());
    std::printf("GLSL version:   %s\n", i.glslVersion.c_str());
    std::printf("max MSAA:       %d samples\n", i.maxSamples);
  });
}

}  // namespace

void registerCommands(CLI::App& app) {
  addRender(app);
  addFigure(app);
  addScene(app);
  addCompareCommand(app);
#if SHADELAB_HAVE_VIEWER
  addViewCommand(app);
#endif
  addInfo(app);
}

}  // namespace shadelab::app
