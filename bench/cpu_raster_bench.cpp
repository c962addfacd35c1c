// Milliseconds per 1920x1080 frame of the CPU rasterizer (tiled strategy, 1 sample):
// flat / gouraud / phong on UV spheres of ~2k, 20k, 200k and 2M triangles (geometry-bound)
// and a full-screen quad (pixel-bound), on 1 and 2 threads. Blinn-Phong, one point light.
// One CpuRenderer renders every frame (its buffers persist); the image is reused. For the
// side-by-side comparison with the GL backend see backends_bench.cpp.
#include <shadelab/geometry/primitives.h>
#include <shadelab/render/cpu/cpu_backend.h>

#include <benchmark/benchmark.h>

#include <glm/gtc/matrix_inverse.hpp>

#include <map>
#include <memory>

namespace {

using namespace shadelab;

// mesh: 0..3 spheres of (stacks, slices) (32, 32) (100, 100) (316, 316) (1000, 1000); 4 quad.
const scene::PreparedScene& benchScene(int mesh, scene::Shading shading) {
  static std::map<std::pair<int, int>, std::unique_ptr<scene::PreparedScene>> cache;
  auto& slot = cache[{mesh, int(shading)}];
  if (slot) return *slot;
  auto s = std::make_unique<scene::PreparedScene>();
  s->render.width = 1920;
  s->render.height = 1080;
  s->render.shading = shading;
  s->camera.position = glm::vec3(0.0f, 0.0f, 3.0f);
  s->viewFromWorld = s->camera.viewFromWorld();
  s->clipFromView = s->camera.clipFromView(1920.0f / 1080.0f);
  s->clipFromWorld = s->clipFromView * s->viewFromWorld;
  s->eye = s->camera.position;
  s->towardCamera = glm::vec3(0.0f, 0.0f, 1.0f);
  scene::DrawItem item;
  static const int kSegments[] = {32, 100, 316, 1000};
  geometry::Mesh m;
  if (mesh < 4) {
    m = geometry::uvSphere(1.0f, kSegments[mesh], kSegments[mesh]);
  } else {
    // Facing the camera and larger than the view at z = 0 (half-height 3 tan 22.5 = 1.24).
    m = geometry::plane(6.0f, 0);
    item.worldFromObject =
        glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, 0, 1, 0), glm::vec4(0, -1, 0, 0), glm::vec4(0, 0, 0, 1));
  }
  item.mesh = std::make_shared<const geometry::Mesh>(std::move(m));
  item.normalFromObject = glm::inverseTranspose(glm::mat3(item.worldFromObject));
  item.material.model = shading::MODEL_BLINN_PHONG;
  s->items.push_back(std::move(item));
  scene::Light light;
  light.type = shading::LIGHT_POINT;
  light.position = glm::vec3(2.0f, 2.0f, 3.0f);
  s->shadingLights.push_back(scene::resolveLight(light));
  slot = std::move(s);
  return *slot;
}

void BM_CpuFrame(benchmark::State& state) {
  const int mesh = int(state.range(0));
  const auto shading = scene::Shading(state.range(1));
  render::RenderOptions options;
  options.backend = render::BackendKind::Cpu;
  options.threads = int(state.range(2));
  const scene::PreparedScene& s = benchScene(mesh, shading);
  static render::cpu::CpuRenderer renderer;
  render::RenderResult r;
  for (auto _ : state) {
    renderer.render(s, options, r);
    benchmark::DoNotOptimize(r.image.pixels().data());
  }
  const std::uint64_t fragments = r.stats.fragmentInvocations;
  static const char* kMeshes[] = {"sphere2k", "sphere20k", "sphere200k", "sphere2M", "quad"};
  static const char* kShadings[] = {"flat", "gouraud", "phong"};
  state.SetLabel(std::string(kMeshes[mesh]) + "/" + kShadings[state.range(1)] + "/t" + std::to_string(options.threads));
  state.counters["fragments"] = double(fragments);
}

void frameArgs(benchmark::internal::Benchmark* b) {
  for (int mesh = 0; mesh < 5; ++mesh)
    for (int shading = 0; shading < 3; ++shading)
      for (int threads : {1, 2}) b->Args({mesh, shading, threads});
}

BENCHMARK(BM_CpuFrame)->Apply(frameArgs)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
