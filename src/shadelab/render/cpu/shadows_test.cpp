// Shadows on the CPU backend (issue 5, docs/shadows.md): maps rendered by the CPU rasterizer
// against analytic depths and shadows, exact shadows (filter exact) against the maps and the
// analytic projection, shadows where the lighting is, determinism across strategies and
// threads. The agreement with the GL backend: tests/integration/shadows_cross_backend_test.cpp.
#include <shadelab/render/cpu/cpu_backend.h>
#include <shadelab/render/cpu/exact_shadows.h>

#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/core/error.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene_json.h>
#include <shadelab/scene/shadow_setup.h>

#include <glm/geometric.hpp>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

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

// The floor's shadow (under half its lit value) against the cube's analytic shadow, pixels
// within 1.5 pixels of the cube's footprint left out (its top hides them).
double cubeShadowIou(const scene::Scene& s, const Image& img) {
  const int n = s.render.width;
  const float pixel = s.camera.height / float(n);
  const float lit = glm::dot(glm::vec3(0.0f, 1.0f, 0.0f), -kCubeShadowSunDirection);
  std::vector<bool> rendered, analytic, domain;
  std::size_t shadowPixels = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const glm::vec3 q = topDownFloorPoint(s, x, y);
      domain.push_back(std::abs(q.x) > 0.5f + 1.5f * pixel || std::abs(q.z) > 0.5f + 1.5f * pixel);
      rendered.push_back(img.at(x, y).x < 0.5f * lit);
      analytic.push_back(test::rayHitsBox(q, -kCubeShadowSunDirection, std::numeric_limits<float>::infinity(),
                                         test::kFloorCubeMin, test::kFloorCubeMax));
      shadowPixels += domain.back() && analytic.back() ? 1 : 0;
    }
  EXPECT_GT(shadowPixels, 4000u);
  return intersectionOverUnion(rendered, analytic, domain);
}

TEST(CpuShadows, CubeShadowMatchesItsAnalyticProjection) {
  for (ShadowFilter filter : {ShadowFilter::Hard, ShadowFilter::Exact}) {
    const scene::Scene s = cubeOnAFloorFromAbove(shadowSettings(filter, 1024));
    const Image img = render(s);
    // Exact: one ray per pixel against the very box; the map: within its texels.
    EXPECT_GE(cubeShadowIou(s, img), filter == ShadowFilter::Exact ? 0.995 : 0.97) << scene::toString(filter);
    // No peter-panning: along rows crossing the footprint's +x edge, at most one lit pixel
    // between the cube and its shadow.
    const int n = s.render.width;
    int rows = 0;
    for (int y = 0; y < n; ++y) {
      if (std::abs(topDownFloorPoint(s, 0, y).z) >= 0.45f) continue;
      int x = 0;
      while (topDownFloorPoint(s, x, y).x <= 0.5f) ++x;
      int gap = 0;
      const float lit = -kCubeShadowSunDirection.y;
      while (x < n && img.at(x, y).x >= 0.5f * lit) ++gap, ++x;
      EXPECT_LE(gap, 1) << "row " << y;
      ++rows;
    }
    EXPECT_GT(rows, 50);
  }
}

// scenes/shadows.json, one light at a time: the CPU render's shadow mask with filter exact
// (a ray per shaded point) against that with the light's map (hard, pcf), IoU >= 0.97 over
// the surfaces that face the light (ng.l > 0.1: at the terminator of a smooth-shaded mesh a
// ray shadows facets that the map's bias keeps lit, docs/shadows.md).
TEST(CpuShadows, ExactShadowsAgreeWithShadowMapsOnTheShadowsScene) {
  scene::Scene file = test::shippedShadowsScene(200, 150);
  file.render.toneMap = ToneMap::Clamp;
  const scene::PreparedScene prepared = scene::prepareScene(file);
  const ExactShadows exact(prepared);
  const int w = file.render.width, h = file.render.height;
  const std::vector<std::optional<test::SurfaceHit>> seen = test::surfaceSeenByEachPixel(prepared, exact.bvh());
  int casters = 0;
  for (std::size_t light = 0; light < file.lights.size(); ++light) {
    if (!file.lights[light].shadows) continue;
    ++casters;
    scene::Scene one = file;
    one.lights = {file.lights[light]};
    scene::Scene open = one;
    open.lights[0].shadows.reset();
    const Image unshadowed = render(open);
    const shading::PunctualLight resolved = prepared.shadingLights[light];
    const auto mask = [&](const Image& img) {
      std::vector<bool> m;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const glm::vec4 c = img.at(x, y), u = unshadowed.at(x, y);
          m.push_back(c.x + c.y + c.z < 0.5f * (u.x + u.y + u.z));
        }
      return m;
    };
    std::vector<bool> domain;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const auto& s = seen[std::size_t(y * w + x)];
        const glm::vec4 u = unshadowed.at(x, y);
        domain.push_back(s && glm::dot(s->normal, shading::sampleLight(resolved, s->point).l) > 0.1f &&
                         u.x + u.y + u.z > 0.01f);
      }
    one.lights[0].shadows->filter = ShadowFilter::Exact;
    const std::vector<bool> reference = mask(render(one));
    std::size_t shadowPixels = 0;
    for (std::size_t i = 0; i < reference.size(); ++i) shadowPixels += domain[i] && reference[i] ? 1 : 0;
    EXPECT_GT(shadowPixels, 500u) << "lights[" << light << "]";
    for (ShadowFilter filter : {ShadowFilter::Hard, ShadowFilter::Pcf}) {
      one.lights[0].shadows->filter = filter;
      EXPECT_GE(intersectionOverUnion(mask(render(one)), reference, domain), 0.97)
          << "lights[" << light << "], " << scene::toString(filter);
    }
  }
  EXPECT_EQ(casters, 3);  // one light of each kind
}

// The maps the CPU rasterizer renders: a point light 2 above a unit cube's top on a floor.
// The -y face sees the cube's top (distance 2 at its centre) over exactly the texels whose
// centres' directions cross it, the floor (distance >= 3) around it; the +y face nothing.
TEST(CpuShadows, ShadowMapsHoldTheNearestSurfacesLightDepth) {
  scene::Scene s = cubeOnAFloorFromAbove(shadowSettings(ShadowFilter::Pcf, 128));
  scene::Light bulb;
  bulb.type = shading::LIGHT_POINT;
  bulb.position = {0.0f, 3.0f, 0.0f};
  bulb.shadows = shadowSettings(ShadowFilter::Hard, 64);
  s.lights.push_back(bulb);
  const scene::PreparedScene p = scene::prepareScene(s);
  CpuRenderer renderer;
  const std::vector<Image> maps = renderer.shadowMapImages(p, cpuOptions());
  ASSERT_EQ(maps.size(), 7u);
  EXPECT_EQ(maps[0].width(), 128);
  const scene::ShadowSetup setup = scene::computeShadowSetup(p);
  const float far = setup.lights[1].far;
  // Directional: depths in (0, 1) where the floor and the cube are; the box's margin clear.
  int clear = 0;
  float nearest = 1.0f;
  for (const glm::vec4& t : maps[0].pixels()) {
    clear += t.x == 1.0f ? 1 : 0;
    nearest = std::min(nearest, t.x);
  }
  EXPECT_GT(nearest, 0.0f);
  EXPECT_GE(clear, 4 * 127);
  EXPECT_LT(clear, 128 * 128 / 2);
  for (int i = 0; i < 128; ++i) EXPECT_EQ(maps[0].at(i, 0).x, 1.0f);
  for (std::size_t i = 1; i < 7; ++i) EXPECT_EQ(maps[i].width(), 64);
  for (const glm::vec4& t : maps[3].pixels()) EXPECT_EQ(t.x, 1.0f);  // +y: nothing above the light
  const Image& down = maps[4];
  int top = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      // The direction through the texel centre, in face coordinates (-1, 1) of the -y face.
      const float sx = (float(x) + 0.5f) / 32.0f - 1.0f, sy = (float(y) + 0.5f) / 32.0f - 1.0f;
      const float d = down.at(x, y).x * far;
      if (std::abs(sx) < 0.25f && std::abs(sy) < 0.25f) {
        ++top;
        EXPECT_NEAR(d, 2.0f * std::sqrt(1.0f + sx * sx + sy * sy), 1e-4f) << x << " " << y;
      } else {
        EXPECT_NEAR(d, 3.0f * std::sqrt(1.0f + sx * sx + sy * sy), 1e-4f) << x << " " << y;
      }
    }
  EXPECT_EQ(top, 256);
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

// On a two-triangle floor, flat shading evaluates the shadow once per triangle (the floor
// takes at most two values) and Gouraud once per vertex (its corners are all lit, so none);
// Phong shows the cube's shadow, also with filter exact.
TEST(CpuShadows, ShadowsAreEvaluatedWhereTheLightingIs) {
  for (ShadowFilter filter : {ShadowFilter::Hard, ShadowFilter::Exact}) {
    scene::Scene s = cubeOnAFloorFromAbove(shadowSettings(filter, 1024), 96);
    s.render.shading = scene::Shading::Phong;
    EXPECT_GT(test::floorValuesAroundTheCube(s, render(s)).size(), 1u);
    s.render.shading = scene::Shading::Flat;
    EXPECT_LE(test::floorValuesAroundTheCube(s, render(s)).size(), 2u);
    s.render.shading = scene::Shading::Gouraud;
    EXPECT_EQ(test::floorValuesAroundTheCube(s, render(s)).size(), 1u);
  }
}

// A surface nothing shadows looks the same with shadows on, bit for bit, for every filter.
TEST(CpuShadows, ShadowsOnAnUnshadowedSurfaceChangeNothing) {
  scene::Scene s = test::whitePlaneFromAbove(64);
  scene::Light sun;
  sun.type = shading::LIGHT_DIRECTIONAL;
  sun.direction = {0.3f, -1.0f, 0.2f};
  s.lights = {sun};
  const Image plain = render(s);
  for (ShadowFilter filter : {ShadowFilter::Hard, ShadowFilter::Pcf, ShadowFilter::Pcss, ShadowFilter::Exact}) {
    s.lights[0].shadows = shadowSettings(filter, 512);
    EXPECT_TRUE(identical(render(s), plain)) << scene::toString(filter);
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
  EXPECT_THAT([&] { render(s); }, ::testing::ThrowsMessage<Error>(::testing::HasSubstr("lights[8].shadows: at most 8")));
}

}  // namespace
}  // namespace shadelab::render::cpu
