// Image-based light (docs/environment.md), the three costs issue 18 sets targets for, in one
// run:
//  1. Prefiltering a 1024x512 probe: the spherical harmonics and every radiance level, the
//     median of --repeats fresh Environment constructions (decoding the file not counted),
//     and the same data read back from the prefilter's disk cache (a fresh temporary
//     folder: a miss writes it, then --repeats hits).
//  2. A 1920x1080 frame of the accuracy chart (12 cook-torrance spheres, orthographic) lit by
//     the environment alone (with its background, as a user sees it, and without) against
//     the same frame lit by one directional light, on both backends, after a warm-up; each
//     the median of --frames frames.
//  3. The exact reference of the chart at --exact-size a side: samples per second and the
//     time until every pixel's standard error is below 0.5/255 after encoding.
//
// Usage: shadelab_environment_bench [--probe FILE.hdr|exr] [--threads N] [--frames N]
//        [--repeats N] [--exact-size N] [--no-exact] [--no-frames] [--cpu-only]
// Without --probe the studio preset, resampled to 1024x512, stands in for a probe (the
// prefilter's cost depends on the map's size, not its content; the exact renderer's does
// depend on the content: try a probe with a sun). --cpu-only leaves out the GL backend's
// frames. Prints Markdown.
#include <shadelab/environment/environment.h>
#include <shadelab/environment/environment_file.h>
#include <shadelab/environment/prefilter_cache.h>
#include <shadelab/environment/presets.h>
#include <shadelab/lab/environment_sweep.h>
#include <shadelab/lab/exact.h>
#include <shadelab/render/gl/context_egl.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/prepared_scene.h>

#include "timing.h"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <glm/geometric.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

namespace {

using namespace shadelab;
using bench::median;
using bench::processCpuMs;
using bench::wallMs;

// The studio preset at twice its resolution (each texel 2 x 2), a map of the probes' size.
environment::EquirectMap studioAt1024() {
  const environment::EquirectMap s = environment::studioEnvironment();
  environment::EquirectMap m(2 * s.width, 2 * s.height);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      const glm::vec3 c = s.at(x / 2, y / 2);
      float* p = &m.texels[3 * (std::size_t(y) * std::size_t(m.width) + std::size_t(x))];
      p[0] = c.x;
      p[1] = c.y;
      p[2] = c.z;
    }
  return m;
}

// The lab's accuracy chart (lab/environment_sweep.h: grey, gold and blue rows at roughness
// 0.05, 0.3, 0.6 and 1, compensation off) lit by `light` alone, width x height, phong
// shading.
scene::PreparedScene chart(const scene::Light& light, int width, int height) {
  scene::Scene s;
  for (const lab::Subject& subject : lab::environmentSubjects())
    if (subject.name == lab::kChartSubject) s = subject.scene;
  // 16k triangles a sphere (the sweep tessellates its subjects per level; here a fixed count).
  for (scene::Object& o : s.objects) {
    scene::PrimitiveSpec& p = std::get<scene::PrimitiveSpec>(o.mesh);
    p.stacks = 64;
    p.slices = 128;
  }
  s.lights = {light};
  s.render.width = width;
  s.render.height = height;
  s.render.shading = scene::Shading::Phong;
  s.render.samples = 1;
  return scene::prepareScene(s);
}

}  // namespace

int main(int argc, char** argv) {
  std::string probe;
  int threads = 0, frames = 7, repeats = 5, exactSize = 512;
  bool exact = true, frameRows = true, gl = true;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool hasValue = i + 1 < argc;
    if (a == "--no-exact") exact = false;
    else if (a == "--no-frames") frameRows = false;
    else if (a == "--cpu-only") gl = false;
    else if (a == "--probe" && hasValue) probe = argv[++i];
    else if (a == "--threads" && hasValue) threads = std::atoi(argv[++i]);
    else if (a == "--frames" && hasValue) frames = std::max(1, std::atoi(argv[++i]));
    else if (a == "--repeats" && hasValue) repeats = std::max(1, std::atoi(argv[++i]));
    else if (a == "--exact-size" && hasValue) exactSize = std::max(16, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr,
                   "usage: %s [--probe FILE] [--threads N] [--frames N] [--repeats N] [--exact-size N] [--no-exact] "
                   "[--no-frames] [--cpu-only]\n",
                   argv[0]);
      return 2;
    }
  }
  const int n = threads > 0 ? threads : tbb::info::default_concurrency();
  setenv("LP_NUM_THREADS", std::to_string(n).c_str(), 1);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(n));

  // 1. Prefiltering.
  environment::EquirectMap map;
  if (probe.empty()) {
    map = studioAt1024();
  } else {
    const std::vector<unsigned char> bytes = environment::readEnvironmentBytes(probe);
    map = environment::decodeEnvironment(bytes.data(), bytes.size(), probe).map;
  }
  std::vector<double> wall, cpu;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = processCpuMs();
    wall.push_back(wallMs([&] { environment::Environment e("bench", map, {}); }));
    cpu.push_back(processCpuMs() - c0);
  }
  const std::string source = probe.empty() ? "the studio preset at 1024x512" : probe;
  std::printf("%d thread(s) (TBB and LP_NUM_THREADS).\n\n", n);
  std::printf("| prefilter (SH + radiance levels) | map | wall ms | CPU-time ms |\n|---|---|---:|---:|\n");
  std::printf("| median of %d | %s, %dx%d | %.1f | %.1f |\n", repeats, source.c_str(), map.width, map.height,
              median(wall), median(cpu));
  const std::filesystem::path cacheDir =
      std::filesystem::temp_directory_path() / ("shadelab-bench-cache-" + std::to_string(getpid()));
  environment::cachedPrefilterEnvironment(map, {}, cacheDir);  // the miss that writes the file
  std::vector<double> hitWall, hitCpu;
  bool hit = true;
  for (int r = 0; r < repeats; ++r) {
    bool h = false;
    const double c0 = processCpuMs();
    hitWall.push_back(wallMs([&] { environment::cachedPrefilterEnvironment(map, {}, cacheDir, &h); }));
    hitCpu.push_back(processCpuMs() - c0);
    hit &= h;
  }
  std::error_code ec;
  std::filesystem::remove_all(cacheDir, ec);
  std::printf("| from the disk cache%s, median of %d | %s, %dx%d | %.1f | %.1f |\n\n", hit ? "" : " (MISSED)", repeats,
              source.c_str(), map.width, map.height, median(hitWall), median(hitCpu));
  std::fflush(stdout);
  if (!frameRows) return 0;

  // 2. A 1080p frame: environment against one directional light, both backends.
  scene::Light envLight;
  envLight.type = shading::LIGHT_ENVIRONMENT;
  if (probe.empty()) envLight.preset = "studio";
  else envLight.file = std::filesystem::absolute(probe);
  scene::Light hidden = envLight;
  hidden.background = false;
  scene::Light sunLight;
  sunLight.type = shading::LIGHT_DIRECTIONAL;
  sunLight.direction = glm::normalize(glm::vec3(-1.0f));
  sunLight.intensity = 3.0f;
  const scene::PreparedScene withEnv = chart(envLight, 1920, 1080);
  const scene::PreparedScene withEnvOnly = chart(hidden, 1920, 1080);
  const scene::PreparedScene withSun = chart(sunLight, 1920, 1080);
  render::Renderer renderer;
  const render::gl::ContextInfo info = gl ? renderer.glContext().info() : render::gl::ContextInfo{};
  if (gl) std::printf("GL: %s | %s. ", info.glRenderer.c_str(), info.glVersion.c_str());
  std::printf(
      "1920x1080, the lab's chart (12 spheres, %zu triangles), phong shading, 1 sample; median of %d "
      "frames "
      "after 2 warm-up frames%s.\n\n",
      withEnv.triangleCount(), frames, gl ? ", alternating GL and CPU" : "");
  std::printf(
      "| backend | directional ms | environment ms | environment / directional | environment, no background, ms | "
      "its ratio |\n|---|---:|---:|---:|---:|---:|\n");
  for (render::BackendKind backend : {render::BackendKind::Gl, render::BackendKind::Cpu}) {
    if (backend == render::BackendKind::Gl && !gl) continue;
    render::RenderOptions options;
    options.backend = backend;
    options.threads = n;
    std::vector<double> sun, env, envOnly;
    for (int f = 0; f < frames + 2; ++f) {
      const double s = wallMs([&] { renderer.render(withSun, options); });
      const double e = wallMs([&] { renderer.render(withEnv, options); });
      const double o = wallMs([&] { renderer.render(withEnvOnly, options); });
      if (f < 2) continue;
      sun.push_back(s);
      env.push_back(e);
      envOnly.push_back(o);
    }
    std::printf("| %s | %.1f | %.1f | %.2fx | %.1f | %.2fx |\n",
                backend == render::BackendKind::Gl ? "gl (llvmpipe)" : "cpu", median(sun), median(env),
                median(env) / median(sun), median(envOnly), median(envOnly) / median(sun));
    std::fflush(stdout);
  }

  // 3. The exact reference to the noise target.
  if (exact) {
    const scene::PreparedScene small = chart(envLight, exactSize, exactSize);
    lab::ExactOptions options;
    options.threads = n;
    const double c0 = processCpuMs();
    lab::ExactRender r;
    const double ms = wallMs([&] { r = lab::renderExactWithCoverage(small, options); });
    const double cpuMs = processCpuMs() - c0;
    const lab::MonteCarloStats& mc = r.monteCarlo;
    std::printf(
        "\n| exact, %dx%d chart, to 0.5/255 | seconds | CPU-time s | samples | samples/s | mean per pixel | "
        "max per pixel | mean error (1/255) | converged |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        exactSize, exactSize);
    std::printf("| %s | %.1f | %.1f | %.3g | %.3g | %.0f | %d | %.3f | %.4f |\n", source.c_str(), ms * 1e-3,
                cpuMs * 1e-3, double(mc.samples), double(mc.samples) / (ms * 1e-3), mc.meanSamples, mc.maxSamples,
                double(mc.meanError) * 255.0, mc.converged);
  }
  return 0;
}
