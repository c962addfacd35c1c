#include <shadelab/lab/shadow_sweep.h>

#include <shadelab/core/error.h>
#include <shadelab/lab/exact.h>
#include <shadelab/scene/prepared_scene.h>

#include <support/test_support.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>

namespace shadelab::lab {
namespace {

// A ramp from 0 at column 10 to 1 at column 20, rows alike: 7 columns of penumbra (v = 0.2 ..
// 0.8), the outline one column (14, the last with v < 0.5) per row.
ExactShadow ramp(int w, int h) {
  ExactShadow e;
  e.width = w;
  e.height = h;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      e.visibility.push_back(std::clamp(float(x - 10) / 10.0f, 0.0f, 1.0f));
      e.occluderDistance.push_back(x < 10 ? (x < 5 ? 0.1f : 5.0f) : INFINITY);
      e.contactRadius.push_back(1.0f);
      e.facing.push_back(1.0f);
    }
  return e;
}

TEST(ShadowMeasures, KnownAnswersOnConstructedMaps) {
  const int w = 40, h = 10;
  const ExactShadow e = ramp(w, h);
  const Mask all(std::size_t(w * h), 1);
  // The reference itself: IoU 1, no acne or leaks, its width 7 / 1 = 7 px.
  ShadowMeasures m = measureShadow(e, e.visibility, all);
  EXPECT_EQ(m.iou, 1.0);
  EXPECT_DOUBLE_EQ(m.penumbraReference, 7.0);
  EXPECT_DOUBLE_EQ(m.penumbra, 7.0);
  EXPECT_EQ(m.acne, 0.0);
  EXPECT_EQ(m.peterPanning, 0.0);
  EXPECT_EQ(m.contactPixels, 5.0 * h);  // v = 0 and the occluder within reach: columns 0..4
  // A hard step two columns late: shadow columns 0..16 against 0..14, no penumbra.
  std::vector<float> step(std::size_t(w * h));
  for (int i = 0; i < w * h; ++i) step[std::size_t(i)] = i % w < 17 ? 0.0f : 1.0f;
  m = measureShadow(e, step, all);
  EXPECT_DOUBLE_EQ(m.iou, 15.0 / 17.0);
  EXPECT_EQ(m.penumbra, 0.0);
  // Acne: two lit columns (30, 31 of the 20 with v_ref >= 0.95) darkened to 0.5;
  // peter-panning: two contact columns (0, 1 of 5) lit.
  std::vector<float> t = e.visibility;
  for (int y = 0; y < h; ++y) {
    t[std::size_t(y * w + 30)] = t[std::size_t(y * w + 31)] = 0.5f;
    t[std::size_t(y * w + 0)] = t[std::size_t(y * w + 1)] = 1.0f;
  }
  m = measureShadow(e, t, all);
  EXPECT_DOUBLE_EQ(m.acne, 2.0 / 20.0);
  EXPECT_DOUBLE_EQ(m.peterPanning, 2.0 / 5.0);
  // Pixels outside `compared` do not count.
  Mask left(std::size_t(w * h), 0);
  for (int i = 0; i < w * h; ++i) left[std::size_t(i)] = i % w < 25 ? 1 : 0;
  EXPECT_EQ(measureShadow(e, t, left).acne, 0.0);
}

// A sphere of radius r centred at height c over the plane y = 0, a point light at height H on
// its axis, the camera looking down from above the light: the hard shadow on the plane is
// the disc of radius H tan(asin(r / (H - c))) (the cone tangent to the sphere from the light).
scene::PreparedScene sphereOverPlane(float lightSize) {
  scene::Scene s;
  s.camera.position = {0.0f, 9.0f, 0.0f};
  s.camera.up = {0.0f, 0.0f, -1.0f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.fovY = 40.0f;
  scene::Light l;
  l.type = shading::LIGHT_POINT;
  l.position = {0.0f, 4.0f, 0.0f};
  scene::ShadowSettings shadows;
  shadows.lightSize = lightSize;
  l.shadows = shadows;
  s.lights.push_back(l);
  scene::Object plane;
  scene::PrimitiveSpec p;
  p.primitive = "plane";
  p.size = 8.0f;
  plane.mesh = p;
  s.objects.push_back(plane);
  scene::Object sphere;
  scene::PrimitiveSpec q;
  q.primitive = "uv-sphere";
  q.radius = 0.5f;
  sphere.mesh = q;
  sphere.transform.translate = {0.0f, 2.0f, 0.0f};
  s.objects.push_back(sphere);
  s.render.width = s.render.height = 96;
  return scene::prepareScene(s);
}

TEST(ExactShadow, HardShadowOfASphereIsItsTangentConesDisc) {
  const scene::PreparedScene scene = sphereOverPlane(1e-5f);
  const ExactShadow e = exactShadow(scene, 1, 2);
  const double radius = 4.0 * std::tan(std::asin(0.5 / 2.0));
  int inside = 0, outside = 0;
  for (int r = 0; r < e.height; ++r)
    for (int x = 0; x < e.width; ++x) {
      const auto hit = primaryHit(scene, x + 0.5, e.height - r - 0.5);
      const std::size_t i = std::size_t(r * e.width + x);
      if (!hit) {
        EXPECT_TRUE(std::isnan(e.visibility[i]));
        continue;
      }
      if (hit->item != 0) continue;  // the plane only
      const double d = std::hypot(double(hit->position.x), double(hit->position.z));
      if (d < 0.97 * radius) {
        EXPECT_EQ(e.visibility[i], 0.0f) << d;
        // The sphere (1.5 to 2.5 above the plane), along a ray at most 15 degrees off vertical.
        EXPECT_GT(e.occluderDistance[i], 1.45f);
        EXPECT_LT(e.occluderDistance[i], 2.6f);
        ++inside;
      } else if (d > 1.03 * radius) {
        EXPECT_EQ(e.visibility[i], 1.0f) << d;
        ++outside;
      }
      EXPECT_NEAR(e.facing[i], 4.0 / std::hypot(4.0, d), 1e-4);
    }
  EXPECT_GT(inside, 40);  // the ring the sphere leaves visible from above
  EXPECT_GT(outside, 1000);
}

TEST(ExactShadow, AnAreaLightHasAPenumbraAroundTheSameOutline) {
  const scene::PreparedScene scene = sphereOverPlane(0.3f);
  const ExactShadow e = exactShadow(scene, 8, 2);
  const double radius = 4.0 * std::tan(std::asin(0.5 / 2.0));
  // Similar triangles through the sphere's outline (about 2 above the plane, the light 2
  // above it): a penumbra about 2 light_size wide across the hard edge, v about 1/2 on it.
  int partial = 0;
  for (int r = 0; r < e.height; ++r)
    for (int x = 0; x < e.width; ++x) {
      const auto hit = primaryHit(scene, x + 0.5, e.height - r - 0.5);
      if (!hit || hit->item != 0) continue;
      const float v = e.visibility[std::size_t(r * e.width + x)];
      const double d = std::hypot(double(hit->position.x), double(hit->position.z));
      if (std::abs(d - radius) < 0.05) {
        EXPECT_NEAR(v, 0.5, 0.2) << d;
      }
      if (d > radius + 0.45) {
        EXPECT_EQ(v, 1.0f) << d;
      }
      partial += v > 0.0f && v < 1.0f ? 1 : 0;
    }
  EXPECT_GT(partial, 50);
}

TEST(ExactShadow, NeedsExactlyOneShadowedLight) {
  scene::PreparedScene scene = sphereOverPlane(0.1f);
  scene.lights.push_back(scene.lights[0]);
  scene.shadingLights.push_back(scene.shadingLights[0]);
  EXPECT_THROW(exactShadow(scene, 1, 1), Error);
}

TEST(ShadowSweep, CiSizedSweepMeasuresEveryFilter) {
  test::TempDir dir;
  SweepConfig c = defaultSweep(SweepKind::Shadows);
  c.subjects = {shadowSubjects()[0]};
  c.backends = {render::BackendKind::Cpu};
  c.shadowFilters = {"hard", "pcf7", "pcss"};
  c.shadowMapSizes = {512};
  c.shadowBiases = {"default"};
  c.shadowLightSamples = 6;
  c.minTriangles = c.maxTriangles = 2000;
  c.size = 96;
  c.timingRepeats = 0;
  c.threads = 2;
  const SweepOutcome out = runSweep(c, dir.path());
  ASSERT_EQ(out.results.size(), 3u);
  std::map<std::string, const CellResult*> by;
  for (const CellResult& r : out.results) by[r.cell.variantValue("filter")] = &r;
  for (const auto& [filter, r] : by) {
    EXPECT_GT(r->measure("iou"), 0.85) << filter;
    EXPECT_LT(r->measure("acne"), 0.01) << filter;
    EXPECT_GT(r->measure("penumbra_reference_px"), 0.5);
  }
  // Hard shadows have no penumbra; PCSS's is the widest, closest to the area light's.
  EXPECT_LT(by["hard"]->measure("penumbra_px"), 0.2);
  EXPECT_GT(by["pcss"]->measure("penumbra_px"), by["pcf7"]->measure("penumbra_px"));
  EXPECT_LT(std::abs(by["pcss"]->measure("penumbra_px") - by["pcss"]->measure("penumbra_reference_px")),
            std::abs(by["hard"]->measure("penumbra_px") - by["hard"]->measure("penumbra_reference_px")));
  // The JSON keeps the measures.
  const std::vector<CellResult> back = readResults(dir.path());
  ASSERT_EQ(back.size(), 3u);
  EXPECT_EQ(back[0].measure("iou"), out.results[0].measure("iou"));
  EXPECT_EQ(back[0].cell.variantValue("map"), "512");
}

}  // namespace
}  // namespace shadelab::lab
