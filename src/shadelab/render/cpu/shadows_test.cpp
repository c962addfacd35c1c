// Shadows on the CPU backend (docs/shadows.md), what only it does: determinism across
// strategies and threads, the exact filter's BVH across frames,
// the shadow pass in the statistics, the limit on shadow-casting lights. The behaviour both
// backends share: render/shadows_test.cpp; their agreement:
// tests/integration/shadows_cross_backend_test.cpp.
#include <shadelab/render/cpu/cpu_backend.h>
#include <shadelab/render/cpu/exact_shadows.h>

#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/core/error.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene_json.h>
#include <shadelab/scene/shadow_setup.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>
#include <limits>

namespace shadelab::render::cpu {
namespace {

using scene::ShadowFilter;
using test::cubeOnAFloorFromAbove;
using test::intersectionOverUnion;
using test::kCubeShadowSunDirection;
using test::shadowSettings;
using test::topDownFloorPoint;

RenderOptions cpuOptions(int threads = 2, RasterStrategy strategy = RasterStrategy::Tiled) {
  RenderOptions o;
  o.backend = BackendKind::Cpu;
  o.threads = threads;
  o.strategy = strategy;
  return o;
}

Image render(const scene::Scene& s, const RenderOptions& o = cpuOptions()) {
  return renderCPU(scene::prepareScene(s), o).image;
}

bool identical(const Image& a, const Image& b) {
  return a.width() == b.width() && a.height() == b.height() &&
         std::memcmp(a.pixels().data(), b.pixels().data(), a.pixels().size() * sizeof(glm::vec4)) == 0;
}

// With every filter, shading and light kind at once (and an exact light), the image is the
// same bit for bit for both strategies and for 1, 2 and 8 threads.
TEST(CpuShadows, SameImageForBothStrategiesAndAnyThreadCount) {
  scene::Scene s = scene::loadSceneFile(SHADELAB_SCENES_DIR "/shadows.json");
  s.render.width = 96;
  s.render.height = 72;
  for (scene::Light& l : s.lights)
    if (l.shadows) l.shadows->mapSize = 256;
  scene::Light exactSun;
  exactSun.type = shading::LIGHT_DIRECTIONAL;
  exactSun.direction = {0.5f, -1.0f, -0.4f};
  exactSun.intensity = 0.3f;
  exactSun.shadows = shadowSettings(ShadowFilter::Exact, 256);
  s.lights.push_back(exactSun);
  for (scene::Shading shading : {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong}) {
    for (int samples : {1, 4}) {
      s.render.shading = shading;
      s.render.samples = samples;
      const scene::PreparedScene p = scene::prepareScene(s);
      const Image one = renderCPU(p, cpuOptions(1)).image;
      const std::string what = std::string(scene::toString(shading)) + " x" + std::to_string(samples);
      EXPECT_TRUE(identical(one, renderCPU(p, cpuOptions(2)).image)) << what;
      EXPECT_TRUE(identical(one, renderCPU(p, cpuOptions(8)).image)) << what;
      EXPECT_TRUE(identical(one, renderCPU(p, cpuOptions(1, RasterStrategy::Scanline)).image)) << what;
      EXPECT_TRUE(identical(one, renderCPU(p, cpuOptions(8, RasterStrategy::Scanline)).image)) << what;
    }
  }
}

// One renderer across frames keeps the exact filter's BVH while the geometry is unchanged,
// and rebuilds it when an object moves: its images are those of fresh renderers.
TEST(CpuShadows, ExactShadowsFollowTheSceneAcrossFrames) {
  scene::Scene s = cubeOnAFloorFromAbove(shadowSettings(ShadowFilter::Exact, 256), 64);
  scene::Scene moved = s;
  moved.objects[1].transform.translate = {0.4f, 0.5f, -0.3f};
  const scene::PreparedScene a = scene::prepareScene(s), b = scene::prepareScene(moved);
  const Image freshA = renderCPU(a, cpuOptions()).image, freshB = renderCPU(b, cpuOptions()).image;
  ASSERT_FALSE(identical(freshA, freshB));
  CpuRenderer renderer;
  EXPECT_TRUE(identical(renderer.render(a, cpuOptions()).image, freshA));
  EXPECT_TRUE(identical(renderer.render(a, cpuOptions()).image, freshA));
  EXPECT_TRUE(identical(renderer.render(b, cpuOptions()).image, freshB));
  EXPECT_TRUE(identical(renderer.render(a, cpuOptions()).image, freshA));
}

// The statistics count the shadow pass's work too, as GL's queries do.
TEST(CpuShadows, StatisticsIncludeTheShadowPass) {
  scene::Scene s = cubeOnAFloorFromAbove(std::nullopt, 64);
  const RenderResult plain = renderCPU(scene::prepareScene(s), cpuOptions());
  s.lights[0].shadows = shadowSettings(ShadowFilter::Pcf, 128);
  const RenderResult shadowed = renderCPU(scene::prepareScene(s), cpuOptions());
  EXPECT_EQ(shadowed.stats.vertexInvocations, 2 * plain.stats.vertexInvocations);  // every vertex, once more
  // Half the map's texels at least (the floor's projection) are written.
  EXPECT_GT(shadowed.stats.fragmentInvocations, plain.stats.fragmentInvocations + 128u * 128u / 2);
}

TEST(CpuShadows, AtMostEightLightsCastShadows) {
  scene::Scene s = cubeOnAFloorFromAbove(shadowSettings(ShadowFilter::Hard, 64), 32);
  s.lights.assign(9, s.lights[0]);
  EXPECT_THAT([&] { render(s); },
              ::testing::ThrowsMessage<Error>(::testing::HasSubstr("lights[8].shadows: at most 8")));
}

}  // namespace
}  // namespace shadelab::render::cpu
