// Loop subdivision against the rules' closed forms: counts, Loop's masks on small fans, the
// invariance of limit positions under subdivision, and limit normals that symmetry fixes.
#include <shadelab/geometry/subdivision.h>

#include <shadelab/geometry/primitives.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

namespace shadelab::geometry {
namespace {

// A regular tetrahedron, counter-clockwise outside.
Mesh tetrahedron() {
  Mesh m;
  m.positions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  m.indices = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
  return m;
}

// A centre vertex at height 1 over a planar ring of `n` vertices on the unit circle.
Mesh fan(int n) {
  Mesh m;
  m.positions.push_back({0, 0, 1});
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n;
    m.positions.push_back(glm::vec3(float(std::cos(a)), float(std::sin(a)), 0.0f));
  }
  for (int i = 0; i < n; ++i)
    m.indices.insert(m.indices.end(), {0u, std::uint32_t(1 + i), std::uint32_t(1 + (i + 1) % n)});
  return m;
}

TEST(Subdivision, CountsAndOrientation) {
  const Mesh t = tetrahedron();
  const Mesh s = loopSubdivide(t);
  EXPECT_EQ(s.positions.size(), 4u + 6u);  // V + E
  EXPECT_EQ(s.triangleCount(), 16u);
  // Every triangle still faces outward (the tetrahedron is centred at the origin).
  for (std::size_t i = 0; i < s.triangleCount(); ++i) {
    const glm::vec3 a = s.positions[s.indices[3 * i]], b = s.positions[s.indices[3 * i + 1]],
                    c = s.positions[s.indices[3 * i + 2]];
    EXPECT_GT(glm::dot(glm::cross(b - a, c - a), a + b + c), 0.0f) << i;
  }
  // Valence 3: beta = (5/8 - (3/8 + cos(120 deg) / 4)^2) / 3 = (5/8 - 1/16) / 3 = 3/16, so each old
  // vertex becomes (1 - 9/16) v + 3/16 (the other three) = 7/16 v - 3/16 v = v / 4 here
  // (the other three sum to -v).
  for (int v = 0; v < 4; ++v)
    EXPECT_NEAR(glm::length(s.positions[std::size_t(v)] - 0.25f * t.positions[std::size_t(v)]), 0.0f, 1e-6f);
  // Edge (0, 1), opposite 2 and 3: 3/8 (v0 + v1) + 1/8 (v2 + v3).
  const glm::vec3 e01 = 0.375f * (t.positions[0] + t.positions[1]) + 0.125f * (t.positions[2] + t.positions[3]);
  bool found = false;
  for (std::size_t i = 4; i < s.positions.size(); ++i) found = found || glm::length(s.positions[i] - e01) < 1e-6f;
  EXPECT_TRUE(found);
}

TEST(Subdivision, LimitMasksOnAFan) {
  // The centre of a valence-6 fan is regular: beta = 1/16, omega = 6, limit = v/2 + sum/12;
  // the ring is a boundary: limit (a + 4 v + b) / 6 along it.
  const Mesh m = fan(6);
  const LoopLimit l = loopLimit(m);
  EXPECT_NEAR(glm::length(l.positions[0] - glm::vec3(0, 0, 0.5f)), 0.0f, 1e-6f);
  const glm::vec3 expected = (m.positions[6] + 4.0f * m.positions[1] + m.positions[2]) / 6.0f;
  EXPECT_NEAR(glm::length(l.positions[1] - expected), 0.0f, 1e-6f);
  // By symmetry the centre's limit normal is the axis, pointing out of the counter-clockwise fan.
  EXPECT_NEAR(glm::length(l.normals[0] - glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
}

TEST(Subdivision, LimitPositionsAndNormalsDoNotChangeUnderSubdivision) {
  Mesh m = weldPositions(icosphere(1.0f, 0));
  ASSERT_EQ(m.positions.size(), 12u);
  const LoopLimit before = loopLimit(m);
  const Mesh once = loopSubdivide(m), twice = loopSubdivide(once);
  const LoopLimit after = loopLimit(twice);
  for (std::size_t v = 0; v < 12; ++v) {
    EXPECT_NEAR(glm::length(after.positions[v] - before.positions[v]), 0.0f, 2e-6f) << v;
    // Five-fold symmetry about each original vertex: the normal is radial.
    EXPECT_NEAR(glm::length(before.normals[v] - glm::normalize(m.positions[v])), 0.0f, 1e-6f) << v;
    EXPECT_NEAR(glm::length(after.normals[v] - glm::normalize(m.positions[v])), 0.0f, 1e-5f) << v;
  }
  // And the limit surface of a closed convex mesh is smooth: neighbouring limit normals agree
  // better at every level.
  double worst[2] = {0, 0};
  int k = 0;
  for (const Mesh* level : {&once, &twice}) {
    const LoopLimit l = loopLimit(*level);
    for (std::size_t i = 0; i < level->indices.size(); i += 3)
      worst[k] =
          std::max(worst[k], double(glm::length(l.normals[level->indices[i]] - l.normals[level->indices[i + 1]])));
    ++k;
  }
  EXPECT_LT(worst[1], 0.6 * worst[0]);
}

TEST(Subdivision, WeldMergesEqualPositionsAndDropsCollapsedTriangles) {
  const Mesh cube24 = cube(2.0f);
  const Mesh w = weldPositions(cube24);
  EXPECT_EQ(w.positions.size(), 8u);
  EXPECT_EQ(w.triangleCount(), 12u);
  Mesh sliver;
  sliver.positions = {{0, 0, 0}, {1, 0, 0}, {0, 0, 0}, {0, 1, 0}};
  sliver.indices = {0, 1, 2, 0, 1, 3};
  EXPECT_EQ(weldPositions(sliver).triangleCount(), 1u);
}

}  // namespace
}  // namespace shadelab::geometry
