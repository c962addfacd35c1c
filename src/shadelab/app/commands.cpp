#include <shadelab/app/commands.h>

#include <shadelab/app/compare_command.h>
#include <shadelab/app/figure.h>
#include <shadelab/app/scene_input.h>
#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/import/model_library.h>
#include <shadelab/render/renderer.h>
#include <shadelab/render/gl/context_egl.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/presets.h>
#include <shadelab/scene/shadow_setup.h>
#include <shadelab/scene/scene_json.h>

#if SHADELAB_HAVE_VIEWER
#include <shadelab/viewer/view_command.h>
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
        ->check(CLI::IsMember({"gl", "cpu"}))
        ->capture_default_str();
    cmd.add_option("--threads", threads, "CPU backend threads (0: all)")->check(CLI::NonNegativeNumber);
    cmd.add_option("--strategy", strategy, "CPU backend rasterization: tiled (edge functions) or scanline (the thesis's DDA)")
        ->check(CLI::IsMember({"tiled", "scanline"}))
        ->capture_default_str();
    cmd.add_option("--isa", isa,
                   "CPU backend instruction set: auto (the widest this CPU has), x86-64, avx2, avx512, or scalar "
                   "(the reference path: plain per-pixel code on one thread)")
        ->check(CLI::IsMember({"auto", "scalar", "x86-64", "avx2", "avx512"}))
        ->capture_default_str();
    cmd.add_option("--egl-platform", eglPlatform, "EGL platform: auto, device (GPU) or surfaceless (Mesa)")
        ->check(CLI::IsMember({"auto", "device", "surfaceless"}))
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

void checkOutput(const fs::path& out) {
  imageFormatFor(out);  // throws Usage for an unknown extension
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(dir))
    throw Error("output '" + out.string() + "': folder '" + dir.string() + "' does not exist", ErrorKind::Usage);
}

void addRender(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Render a scene (or the built-in default scene) to PNG or PFM");
  auto input = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto ov = std::make_shared<SceneOverrides>();
  auto flags = std::make_shared<BackendFlags>();
  auto importFlags = std::make_shared<ImportFlags>();
  auto stats = std::make_shared<bool>(false);
  cmd->add_option("scene", *input, "Scene file (.json) or model (.obj, .gltf, .glb); omitted: the default scene");
  cmd->add_option("-o,--output", *out, "Output image: .png (display-encoded, 8-bit) or .pfm (linear float RGB)")->required();
  ov->add(*cmd);
  flags->add(*cmd);
  importFlags->add(*cmd);
  cmd->add_flag("--stats", *stats, "Print frame time and invocation counts");
  auto debug = std::make_shared<std::string>();
  cmd->add_option("--debug", *debug,
                  "shadow-map: also write each shadow map layer as OUT-<light>.png (grey = stored depth)")
      ->check(CLI::IsMember({"shadow-map"}));
  cmd->callback([=] {
    const fs::path outPath = *out;
    checkOutput(outPath);
    import::ModelLibrary models = importFlags->library();
    scene::Scene s = loadSceneInput(*input, models);
    ov->apply(s);
    scene::PreparedScene prepared = models.prepare(s);
    ov->applyToMaterials(prepared);
    render::Renderer renderer;
    render::RenderResult r = renderer.render(prepared, flags->options());
    Image image = std::move(r.image);
    if (imageFormatFor(outPath) == ImageFormat::Pfm) {
      // Linear float output: exposure applied, no tone mapping or encoding.
      for (glm::vec4& p : image.pixels()) p = glm::vec4(glm::vec3(p) * s.render.exposure, p.w);
      writePfm(outPath, image);
    } else {
      applyOutputTransform(image, s.render.toneMap, s.render.exposure, s.render.encoding);
      writePng(outPath, image);
    }
    if (*debug == "shadow-map") {
      const std::vector<Image> maps = renderer.shadowMapImages(prepared, flags->options());
      const std::vector<std::string> names = scene::shadowLayerNames(scene::computeShadowSetup(prepared));
      if (maps.empty()) std::fprintf(stderr, "shadelab: no light casts shadows: no shadow maps to write\n");
      for (std::size_t i = 0; i < maps.size(); ++i) {
        fs::path p = outPath;
        p.replace_filename(outPath.stem().string() + "-" + (i < names.size() ? names[i] : std::to_string(i)) + ".png");
        writePng(p, maps[i]);
        std::fprintf(stderr, "shadelab: wrote %s (%dx%d)\n", p.c_str(), maps[i].width(), maps[i].height());
      }
    }
    if (*stats) {
      std::printf("frame: %.3f ms (%s)\n", r.stats.frameMilliseconds, flags->backend.c_str());
      std::printf("triangles: %zu in scene, %llu drawn\n", prepared.triangleCount(),
                  static_cast<unsigned long long>(r.stats.trianglesDrawn));
      std::printf("vertex invocations: %llu\nfragment invocations: %llu\n",
                  static_cast<unsigned long long>(r.stats.vertexInvocations),
                  static_cast<unsigned long long>(r.stats.fragmentInvocations));
    }
    std::fprintf(stderr, "shadelab: wrote %s (%dx%d)\n", outPath.c_str(), s.render.width, s.render.height);
  });
}

void addFigure(CLI::App& app) {
  auto* cmd = app.add_subcommand("figure", "Render the comparison figure: rows sphere and cube, columns flat, Gouraud, Phong");
  auto out = std::make_shared<std::string>();
  auto flags = std::make_shared<BackendFlags>();
  auto panel = std::make_shared<int>(256);
  auto samples = std::make_shared<int>(4);
  auto materials = std::make_shared<bool>(false);
  auto shadows = std::make_shared<bool>(false);
  cmd->add_option("-o,--output", *out, "Output PNG")->required();
  cmd->add_flag("--materials", *materials, "Render the material chart instead (roughness x metallic, anisotropy, surfaces, metals)");
  cmd->add_flag("--shadows", *shadows, "Render the shadow filters side by side instead (hard, PCF, PCSS, exact; exact needs the CPU backend)");
  cmd->add_option("--panel-size", *panel, "Panel size in pixels")->check(CLI::Range(32, 4096))->capture_default_str();
  cmd->add_option("--samples", *samples, "MSAA samples per pixel")->check(CLI::IsMember({1, 2, 4, 8}))->capture_default_str();
  flags->add(*cmd);
  cmd->callback([=] {
    const fs::path outPath = *out;
    checkOutput(outPath);
    render::Renderer renderer;
    const Image fig = *materials ? materialChart(renderer, flags->options(), std::min(*panel, 160), *samples)
                      : *shadows ? shadowFigure(renderer, flags->options(), *samples)
                                 : comparisonFigure(renderer, flags->options(), *panel, *samples);
    writeImage(outPath, fig);
    std::fprintf(stderr, "shadelab: wrote %s (%dx%d)\n", outPath.c_str(), fig.width(), fig.height());
  });
}

void addScene(CLI::App& app) {
  auto* cmd = app.add_subcommand("scene", "Print a built-in scene as JSON, a starting point for your own");
  auto name = std::make_shared<std::string>("default");
  std::vector<std::string> names = {"default", "sphere", "cube"};
  for (const std::string& n : scene::shippedSceneNames()) names.push_back(n);
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  cmd->add_option("name", *name, list)->check(CLI::IsMember(names))->capture_default_str();
  cmd->callback([=] {
    const scene::Scene s = *name == "default" ? scene::defaultScene()
                           : *name == "sphere" ? scene::sphereScene()
                           : *name == "cube"   ? scene::cubeScene()
                                               : *scene::shippedScene(*name);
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
      ->check(CLI::IsMember({"auto", "device", "surfaceless"}));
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
  viewer::addViewCommand(app);
#endif
  addInfo(app);
}

}  // namespace shadelab::app
