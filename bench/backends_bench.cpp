// The CPU backend against the GL backend (Mesa llvmpipe on a machine without a GPU), side by
// side in one run: the same PreparedScene, resolution and output for flat, gouraud and phong
// shading on UV spheres of ~2k, 20k, 200k and 2M triangles and on a full-screen quad, at
// 1920x1080 with one sample, Blinn-Phong under one point light; and a textured sphere, cook-torrance
// with a glTF model's five maps (phong shading only: flat and gouraud sample the base colour alone). Frames alternate GL, CPU,
// GL, CPU, ... after a warm-up; each time is the median of --frames frames.
//
// GL is timed two ways: wall time around Renderer::render (draw, glReadPixels into a new
// float image, flip), and the GL timer query (RenderStats::frameMilliseconds; on llvmpipe
// the time from glBeginQuery to glEndQuery as its rasterizer threads see it). CPU: wall time
// around CpuRenderer::render returning a new RenderResult (as GL does), and with the image
// of the previous frame reused.
//
// Usage: shadelab_backends_bench [--threads N] [--frames N] [--width W --height H] [--only TEXT]
//        [--cpu-only] [--model NAME] [--map-size N]
// --threads sets the CPU backend's threads and llvmpipe's (LP_NUM_THREADS, read when the GL
// context is created); 0 (default) is every hardware thread. --only runs the rows whose
// "scene/shading" contains TEXT; --cpu-only skips GL and the CPU frames with a new image (for
// profiling). --model shades with another reflection model (a scene-format name such as
// "cook-torrance"; default "blinn-phong") with the material's default parameters.
// --map-size sets the textured sphere's maps' side (default 1024). Prints Markdown.
#include <shadelab/core/texture.h>
#include <shadelab/geometry/primitives.h>
#include <shadelab/render/cpu/cpu_backend.h>
#include <shadelab/render/cpu/isa.h>
#include <shadelab/render/gl/context_egl.h>
#include <shadelab/render/renderer.h>

#include "timing.h"

#include <glm/gtc/matrix_inverse.hpp>

#include <tbb/info.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace shadelab;
using bench::median;
using bench::processCpuMs;
using bench::wallMs;

struct MeshCase {
  const char* name;
  int segments;           // uvSphere stacks = slices; 0: the quad
  bool textured = false;  // cook-torrance with five 1024 x 1024 maps, as a glTF model's
};

// uvSphere(r, n, n) has 2 n (n - 1) triangles.
const MeshCase kMeshes[] = {{"sphere 2k", 32},   {"sphere 20k", 100},     {"sphere 200k", 316},
                            {"sphere 2M", 1000}, {"full-screen quad", 0}, {"textured sphere 20k", 100, true}};

// A 1024 x 1024 map with its mip chain: texel (x, y) = f(x, y) (linear RGBA).
int gMapSize = 1024;  // --map-size

template <class F>
std::shared_ptr<const Texture> makeMap(F f) {
  MipLevel level;
  level.width = level.height = gMapSize;
  level.texels.resize(std::size_t(level.width) * std::size_t(level.height));
  for (int y = 0; y < level.height; ++y)
    for (int x = 0; x < level.width; ++x) level.texels[std::size_t(y) * std::size_t(gMapSize) + std::size_t(x)] = f(x, y);
  auto t = std::make_shared<Texture>();
  t->levels = buildMipChain(std::move(level));
  return t;
}

// The five maps of a glTF metallic-roughness material (DamagedHelmet's set): base colour,
// metallic-roughness, normal, occlusion and emissive, each a pattern that varies per texel.
std::shared_ptr<const scene::MaterialTextures> fiveMaps() {
  const auto bind = [](std::shared_ptr<const Texture> t) {
    scene::TextureBinding b;
    b.texture = std::move(t);
    return b;
  };
  const auto wave = [](int x, int y, int k) {
    return 0.5f + 0.5f * std::sin(0.05f * 1024.0f / float(gMapSize) * float(x * k + y * (k + 1)));
  };
  auto m = std::make_shared<scene::MaterialTextures>();
  m->baseColor = bind(makeMap([&](int x, int y) { return glm::vec4(wave(x, y, 1), wave(x, y, 2), wave(x, y, 3), 1); }));
  m->metallicRoughness = bind(makeMap([&](int x, int y) { return glm::vec4(0, wave(x, y, 4), wave(x, y, 5), 1); }));
  m->normal = bind(makeMap([&](int x, int y) { return glm::vec4(0.4f + 0.2f * wave(x, y, 6), 0.5f, 0.9f, 1.0f); }));
  m->occlusion = bind(makeMap([&](int x, int y) { return glm::vec4(wave(x, y, 7), 0, 0, 1); }));
  m->emissive = bind(makeMap([&](int x, int y) { return glm::vec4(0.1f * wave(x, y, 8), 0, 0, 1); }));
  return m;
}
const scene::Shading kShadings[] = {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong};

scene::PreparedScene makeScene(const MeshCase& mc, scene::Shading shading, int model, int width, int height) {
  scene::PreparedScene s;
  s.render.width = width;
  s.render.height = height;
  s.render.shading = shading;
  s.render.samples = 1;
  s.camera.position = glm::vec3(0.0f, 0.0f, 3.0f);
  s.viewFromWorld = s.camera.viewFromWorld();
  s.clipFromView = s.camera.clipFromView(float(width) / float(height));
  s.clipFromWorld = s.clipFromView * s.viewFromWorld;
  s.eye = s.camera.position;
  s.towardCamera = glm::vec3(0.0f, 0.0f, 1.0f);
  scene::DrawItem item;
  geometry::Mesh m;
  if (mc.segments > 0) {
    m = geometry::uvSphere(1.0f, mc.segments, mc.segments);
  } else {
    // Facing the camera and larger than the view at z = 0 (half-height 3 tan 22.5 = 1.24).
    m = geometry::plane(6.0f, 0);
    item.worldFromObject =
        glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, 0, 1, 0), glm::vec4(0, -1, 0, 0), glm::vec4(0, 0, 0, 1));
  }
  item.mesh = std::make_shared<const geometry::Mesh>(std::move(m));
  item.normalFromObject = glm::inverseTranspose(glm::mat3(item.worldFromObject));
  item.material.model = model;
  if (mc.textured) {
    item.material.model = shading::MODEL_COOK_TORRANCE;
    item.material.emissive = glm::vec3(1.0f);
    item.textures = fiveMaps();
  }
  s.items.push_back(std::move(item));
  scene::Light light;
  light.type = shading::LIGHT_POINT;
  light.position = glm::vec3(2.0f, 2.0f, 3.0f);
  s.lights.push_back(light);
  s.shadingLights.push_back(scene::resolveLight(light));
  return s;
}

// Largest absolute difference of two linear images, for the "same output" check.
double maxDiff(const Image& a, const Image& b) {
  if (a.width() != b.width() || a.height() != b.height()) return 1e30;
  double d = 0.0;
  for (std::size_t i = 0; i < a.pixels().size(); ++i)
    for (int c = 0; c < 4; ++c) d = std::max(d, double(std::abs(a.pixels()[i][c] - b.pixels()[i][c])));
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  int threads = 0, frames = 7, width = 1920, height = 1080;
  std::string only;
  bool cpuOnly = false;
  int model = shading::MODEL_BLINN_PHONG;
  for (int i = 1; i < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--cpu-only") {
      cpuOnly = true;
      --i;
      continue;
    }
    const bool hasValue = i + 1 < argc;
    const int v = hasValue ? std::atoi(argv[i + 1]) : 0;
    if (a == "--only" && hasValue) only = argv[i + 1];
    else if (a == "--model" && hasValue && shading::parseModel(argv[i + 1])) model = *shading::parseModel(argv[i + 1]);
    else if (a == "--threads" && hasValue) threads = v;
    else if (a == "--frames" && hasValue) frames = std::max(1, v);
    else if (a == "--width" && hasValue) width = v;
    else if (a == "--height" && hasValue) height = v;
    else if (a == "--map-size" && hasValue) gMapSize = std::max(1, v);
    else {
      std::fprintf(
          stderr,
          "usage: %s [--threads N] [--frames N] [--width W --height H] [--only TEXT] [--cpu-only] [--model NAME] [--map-size N]\n",
          argv[0]);
      return 2;
    }
  }
  const int cpuThreads = threads > 0 ? threads : tbb::info::default_concurrency();
  setenv("LP_NUM_THREADS", std::to_string(cpuThreads).c_str(), 1);

  render::Renderer renderer;  // GL (owns the context)
  const render::gl::ContextInfo info = cpuOnly ? render::gl::ContextInfo{} : renderer.glContext().info();
  render::cpu::CpuRenderer cpu;
  render::RenderOptions glOptions;
  glOptions.backend = render::BackendKind::Gl;
  render::RenderOptions cpuOptions;
  cpuOptions.backend = render::BackendKind::Cpu;
  cpuOptions.threads = cpuThreads;

  std::printf(
      "GL: %s | %s; CPU kernels: %s; %d thread(s) each (LP_NUM_THREADS=%d); %dx%d, 1 sample; median of %d "
      "frames, alternating GL and CPU, after 2 warm-up frames each.\n\n",
      info.glRenderer.c_str(), info.glVersion.c_str(), std::string(render::toString(render::cpu::widestIsa())).c_str(),
      cpuThreads, cpuThreads, width, height, frames);
  std::printf(
      "| scene | shading | triangles | fragments | GL wall ms | GL query ms | GL CPU-time ms | CPU ms | "
      "CPU ms (image reused) | CPU CPU-time ms (reused) | GL wall / CPU | Mpixel/s CPU | Mtri/s CPU | "
      "max abs diff |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const MeshCase& mc : kMeshes) {
    for (scene::Shading shading : kShadings) {
      const std::string label = std::string(mc.name) + "/" + std::string(scene::toString(shading));
      if (label.find(only) == std::string::npos) continue;
      if (mc.textured && shading != scene::Shading::Phong) continue;
      const scene::PreparedScene s = makeScene(mc, shading, model, width, height);
      std::vector<double> glWall, glQuery, glCpu, cpuWall, cpuReuse, cpuCpu;
      render::RenderResult glResult, cpuResult, reused;
      for (int f = 0; f < frames + 2; ++f) {
        const double g0 = processCpuMs();
        const double gw = cpuOnly ? 0.0 : wallMs([&] { glResult = renderer.render(s, glOptions); });
        const double g1 = processCpuMs();
        const double cw = cpuOnly ? 0.0 : wallMs([&] { cpuResult = cpu.render(s, cpuOptions); });
        const double c0 = processCpuMs();
        const double cr = wallMs([&] { cpu.render(s, cpuOptions, reused); });
        const double c1 = processCpuMs();
        if (f < 2) continue;
        glWall.push_back(gw);
        glQuery.push_back(glResult.stats.frameMilliseconds);
        glCpu.push_back(g1 - g0);
        cpuWall.push_back(cw);
        cpuReuse.push_back(cr);
        cpuCpu.push_back(c1 - c0);
      }
      // With --cpu-only the rates are the reused frame's and the GL columns are empty.
      const double cpuMs = cpuOnly ? median(cpuReuse) : median(cpuWall);
      const double triangles = double(s.triangleCount());
      const double fragments = double(reused.stats.fragmentInvocations);
      const auto gl = [&](const char* format, double value) {
        char text[32] = "-";
        if (!cpuOnly) std::snprintf(text, sizeof text, format, value);
        return std::string(text);
      };
      std::printf("| %s | %s | %.0f | %.0f | %s | %s | %s | %s | %.2f | %.2f | %s | %.0f | %.1f | %s |\n", mc.name,
                  std::string(scene::toString(shading)).c_str(), triangles, fragments,
                  gl("%.2f", median(glWall)).c_str(), gl("%.2f", median(glQuery)).c_str(),
                  gl("%.2f", median(glCpu)).c_str(), gl("%.2f", cpuMs).c_str(), median(cpuReuse), median(cpuCpu),
                  gl("%.2fx", median(glWall) / cpuMs).c_str(), fragments / cpuMs * 1e-3, triangles / cpuMs * 1e-3,
                  gl("%.3g", cpuOnly ? 0.0 : maxDiff(glResult.image, cpuResult.image)).c_str());
      std::fflush(stdout);
    }
  }
  return 0;
}
