// The BVH against brute force, and exact shadows against analytic shadow volumes.
#include <shadelab/render/cpu/bvh.h>
#include <shadelab/render/cpu/exact_shadows.h>

#include <shadelab/scene/prepared_scene.h>

#include "support/scenes.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace shadelab::render::cpu {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(IntersectTriangle, HitsFromEitherSideWithItsBarycentrics) {
  const glm::vec3 a(0.0f), e1(1.0f, 0.0f, 0.0f), e2(0.0f, 1.0f, 0.0f);
  TriangleHit h = intersectTriangle({0.2f, 0.3f, 1.0f}, {0.0f, 0.0f, -1.0f}, a, e1, e2, kInf);
  ASSERT_TRUE(h.hit);
  EXPECT_FLOAT_EQ(h.t, 1.0f);
  EXPECT_FLOAT_EQ(h.u, 0.2f);
  EXPECT_FLOAT_EQ(h.v, 0.3f);
  h = intersectTriangle({0.2f, 0.3f, -2.0f}, {0.0f, 0.0f, 4.0f}, a, e1, e2, kInf);  // from behind, t in dir's units
  ASSERT_TRUE(h.hit);
  EXPECT_FLOAT_EQ(h.t, 0.5f);
  EXPECT_FALSE(intersectTriangle({0.6f, 0.6f, 1.0f}, {0.0f, 0.0f, -1.0f}, a, e1, e2, kInf).hit);         // u + v > 1
  EXPECT_FALSE(intersectTriangle({0.2f, 0.3f, 1.0f}, {0.0f, 0.0f, -1.0f}, a, e1, e2, 1.0f).hit);         // t = tMax
  EXPECT_FALSE(intersectTriangle({0.2f, 0.3f, 1.0f}, {0.0f, 0.0f, 1.0f}, a, e1, e2, kInf).hit);          // behind
  EXPECT_FALSE(intersectTriangle({-1.0f, 0.3f, 0.0f}, {1.0f, 0.0f, 0.0f}, a, e1, e2, kInf).hit);         // in its plane
  EXPECT_FALSE(intersectTriangle({0.0f, 0.0f, 1.0f}, {0.0f, 0.0f, -1.0f}, a, e1, 2.0f * e1, kInf).hit);  // degenerate
}

std::vector<glm::vec3> randomTriangles(int count, std::mt19937& rng) {
  std::uniform_real_distribution<float> centre(-1.0f, 1.0f), corner(-0.15f, 0.15f);
  std::vector<glm::vec3> v;
  for (int i = 0; i < count; ++i) {
    const glm::vec3 c(centre(rng), centre(rng), centre(rng));
    for (int k = 0; k < 3; ++k) v.push_back(c + glm::vec3(corner(rng), corner(rng), corner(rng)));
  }
  return v;
}

TEST(Bvh, AgreesWithBruteForceOnRandomRays) {
  std::mt19937 rng(42);
  const std::vector<glm::vec3> tris = randomTriangles(3000, rng);
  const Bvh bvh(tris);
  EXPECT_EQ(bvh.triangleCount(), 3000u);
  EXPECT_LT(bvh.nodeCount(), 2u * 3000u);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f), len(0.2f, 4.0f);
  int hits = 0, misses = 0;
  for (int i = 0; i < 5000; ++i) {
    const glm::vec3 o(u(rng), u(rng), u(rng));
    glm::vec3 d(u(rng), u(rng), u(rng));
    if (i % 10 == 0) d = glm::vec3(0.0f, 0.0f, d.z);  // axis-parallel rays: zero direction components
    if (glm::length(d) == 0.0f) continue;
    const float tMax = i % 3 == 0 ? kInf : len(rng);
    float bestT = kInf;
    for (std::uint32_t t = 0; t < tris.size() / 3; ++t) {
      const TriangleHit h =
          intersectTriangle(o, d, tris[3 * t], tris[3 * t + 1] - tris[3 * t], tris[3 * t + 2] - tris[3 * t], tMax);
      if (h.hit) bestT = std::min(bestT, h.t);
    }
    const bool any = bestT < kInf;
    ASSERT_EQ(bvh.occluded(o, d, tMax), any) << "ray " << i;
    const std::optional<BvhHit> hit = bvh.intersect(o, d, tMax);
    ASSERT_EQ(hit.has_value(), any) << "ray " << i;
    if (hit) {
      EXPECT_EQ(hit->t, bestT) << "ray " << i;
      // The reported triangle is hit there, with those barycentrics.
      const glm::vec3 p = bvh.vertex(hit->triangle, 0) * (1.0f - hit->u - hit->v) +
                          bvh.vertex(hit->triangle, 1) * hit->u + bvh.vertex(hit->triangle, 2) * hit->v;
      EXPECT_NEAR(glm::distance(p, o + hit->t * d), 0.0f, 1e-5f);
      ++hits;
    } else {
      ++misses;
    }
  }
  EXPECT_GT(hits, 1000);  // both outcomes well represented
  EXPECT_GT(misses, 1000);
}

TEST(Bvh, KeepsInputOrderAndHandlesCoincidentAndEmptyInput) {
  std::vector<glm::vec3> same;
  for (int i = 0; i < 100; ++i) same.insert(same.end(), {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
  same.insert(same.end(), {{5, 5, 5}, {6, 5, 5}, {5, 6, 5}});
  const Bvh bvh(same);
  EXPECT_EQ(bvh.vertex(100, 1), glm::vec3(6, 5, 5));
  const std::optional<BvhHit> h = bvh.intersect({5.2f, 5.2f, 9.0f}, {0, 0, -1}, kInf);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->triangle, 100u);
  EXPECT_TRUE(bvh.occluded({0.2f, 0.2f, 1.0f}, {0, 0, -1}, kInf));
  const Bvh empty(std::vector<glm::vec3>{});
  EXPECT_FALSE(empty.occluded({0, 0, 0}, {0, 0, 1}, kInf));
  EXPECT_FALSE(empty.intersect({0, 0, 0}, {0, 0, 1}, kInf));
}

// A unit cube resting on an 8 x 8 floor (its base [-0.5, 0.5]^2 at y = 0), no materials.
scene::Scene cubeOnAFloor() {
  scene::Scene s;
  s.objects = {test::primitiveObject("plane", {0.0f, 0.0f, 0.0f}, 8.0f, ""),
               test::primitiveObject("cube", {0.0f, 0.5f, 0.0f}, 1.0f, "")};
  return s;
}

TEST(Bvh, FromSceneHoldsTheWorldSpaceTriangles) {
  const scene::PreparedScene p = scene::prepareScene(cubeOnAFloor());
  const Bvh bvh = Bvh::fromScene(p);
  EXPECT_EQ(bvh.triangleCount(), 2u + 12u);
  const std::optional<BvhHit> top = bvh.intersect({0.1f, 3.0f, 0.2f}, {0, -1, 0}, kInf);
  ASSERT_TRUE(top);
  EXPECT_NEAR(top->t, 2.0f, 1e-6f);  // the cube's top at y = 1
  EXPECT_GE(top->triangle, 2u);      // the cube's triangles follow the floor's
  const std::optional<BvhHit> floor = bvh.intersect({3.0f, 3.0f, 0.2f}, {0, -1, 0}, kInf);
  ASSERT_TRUE(floor);
  EXPECT_NEAR(floor->t, 3.0f, 1e-6f);
  EXPECT_LT(floor->triangle, 2u);
}

// Whether the segment from q toward the light (to `to`, or along `dir` forever) crosses the
// box [-0.5, 0.5] x [0, 1] x [-0.5, 0.5]: slabs, analytically.
bool segmentHitsUnitCube(glm::vec3 q, glm::vec3 dir, float tMax) {
  return test::rayHitsBox(q, dir, tMax, test::kFloorCubeMin, test::kFloorCubeMax);
}

TEST(ExactShadows, FloorShadowOfACubeIsItsAnalyticShadowVolume) {
  scene::Scene s = cubeOnAFloor();
  const scene::Light sun = test::directionalLight(test::kCubeShadowSunDirection, std::nullopt);
  scene::Light bulb;
  bulb.type = shading::LIGHT_POINT;
  bulb.position = {-1.0f, 2.5f, 0.7f};
  s.lights = {sun, bulb};
  const scene::PreparedScene p = scene::prepareScene(s);
  const ExactShadows exact(p);
  const glm::vec3 up(0.0f, 1.0f, 0.0f);
  for (const shading::PunctualLight& light : p.shadingLights) {
    int shadowed = 0, checked = 0;
    for (int i = 0; i < 160; ++i) {
      for (int j = 0; j < 160; ++j) {
        const glm::vec3 q(-3.0f + 6.0f * (float(i) + 0.5f) / 160.0f, 0.0f, -3.0f + 6.0f * (float(j) + 0.5f) / 160.0f);
        if (std::abs(q.x) <= 0.5f && std::abs(q.z) <= 0.5f) continue;  // under the cube
        const bool directional = light.type == shading::LIGHT_DIRECTIONAL;
        const glm::vec3 dir = directional ? -light.direction : light.position - q;
        const bool inShadow = segmentHitsUnitCube(q, dir, directional ? kInf : 1.0f);
        // Skip points within 1e-3 of the shadow's boundary, where the two may round apart.
        bool nearEdge = false;
        for (glm::vec3 e :
             {glm::vec3(1e-3f, 0, 0), glm::vec3(-1e-3f, 0, 0), glm::vec3(0, 0, 1e-3f), glm::vec3(0, 0, -1e-3f)}) {
          const glm::vec3 d2 = directional ? dir : light.position - (q + e);
          nearEdge = nearEdge || segmentHitsUnitCube(q + e, d2, directional ? kInf : 1.0f) != inShadow;
        }
        if (nearEdge) continue;
        ++checked;
        shadowed += inShadow ? 1 : 0;
        ASSERT_EQ(exact.visibility(light, q, up), inShadow ? 0.0f : 1.0f) << q.x << " " << q.z;
      }
    }
    EXPECT_GT(shadowed, 500);
    EXPECT_GT(checked, 20000);
  }
  scene::Light ambient;
  ambient.type = shading::LIGHT_AMBIENT;
  EXPECT_EQ(exact.visibility(scene::resolveLight(ambient), {0.0f, 0.5f, 0.0f}, up), 1.0f);
}

// A big triangle far from the origin: rays leaving its surface hit it again at t ~ 0 when
// they start on it, and never when they start at offsetRayOrigin.
TEST(ExactShadows, OffsetOriginsDoNotHitTheirOwnSurface) {
  const glm::vec3 a(1000.0f, 1000.0f, 1000.0f), b(1100.0f, 1003.0f, 1001.0f), c(1002.0f, 1097.0f, 1010.0f);
  const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
  const Bvh bvh(std::vector<glm::vec3>{a, b, c});
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.05f, 0.45f), d(-1.0f, 1.0f);
  int selfHitsRaw = 0;
  for (int i = 0; i < 2000; ++i) {
    const glm::vec3 p = a + u(rng) * (b - a) + u(rng) * (c - a);
    glm::vec3 dir(d(rng), d(rng), d(rng));
    if (glm::dot(dir, n) < 0.0f) dir = -dir;
    selfHitsRaw += bvh.occluded(p, dir, kInf) ? 1 : 0;
    const glm::vec3 o = offsetRayOrigin(p, n);
    ASSERT_FALSE(bvh.occluded(o, dir, kInf)) << i;
    EXPECT_LT(glm::distance(o, p), 0.2f);  // 256 ulps of ~1000
    EXPECT_GT(glm::dot(o - p, n), 0.0f);
  }
  EXPECT_GT(selfHitsRaw, 100);  // the problem the offset solves
  EXPECT_NEAR(glm::distance(offsetRayOrigin(glm::vec3(0.0f), n), glm::vec3(0.0f)), 1.0f / 65536.0f, 1e-9f);
}

}  // namespace
}  // namespace shadelab::render::cpu
