#include <shadelab/geometry/mikktspace.h>

#include "support/tangent_reference.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <chrono>
#include <cmath>
#include <numbers>

namespace shadelab::geometry {
namespace {

void expectTangent(glm::vec4 got, glm::dvec4 want, double tol, const std::string& what) {
  EXPECT_LT(glm::length(glm::dvec3(got) - glm::dvec3(want)), tol)
      << what << ": got (" << got.x << ", " << got.y << ", " << got.z << ", " << got.w << "), want (" << want.x << ", "
      << want.y << ", " << want.z << ", " << want.w << ")";
  EXPECT_EQ(double(got.w), want.w) << what;
}

// A square in the xz-plane facing +y, its UVs the positions rotated by `degrees`.
Mesh rotatedQuad(float degrees) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 0, -1}, {0, 0, -1}};
  m.normals.assign(4, glm::vec3(0, 1, 0));
  const float c = std::cos(glm::radians(degrees)), s = std::sin(glm::radians(degrees));
  for (const glm::vec3& p : m.positions) m.uvs.push_back({c * p.x - s * p.z, s * p.x + c * p.z});
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

TEST(MikkTSpace, PlanarMappingGivesTheUDirectionAndGltfHandedness) {
  for (float deg : {0.0f, 30.0f, 90.0f, 200.0f}) {
    Mesh m = rotatedQuad(deg);
    const std::vector<glm::vec4> t = mikkTSpaceCornerTangents(m, m.uvs);
    // u = c x - s z, v = s x + c z: dP/du = (c, 0, -s), dP/dv = (s, 0, c).
    const double c = std::cos(glm::radians(double(deg))), s = std::sin(glm::radians(double(deg)));
    for (std::size_t k = 0; k < t.size(); ++k) {
      expectTangent(t[k], glm::dvec4(c, 0, -s, 1.0), 1e-6, "corner " + std::to_string(k));
      // glTF: the bitangent cross(n, t) w points toward decreasing v ("+Y up" in the image).
      const glm::vec3 b = glm::cross(m.normals[0], glm::vec3(t[k])) * t[k].w;
      EXPECT_NEAR(glm::dot(glm::dvec3(b), glm::dvec3(-s, 0, -c)), 1.0, 1e-6);
    }
    // With v up (a baking tool's coordinates) the handedness flips, the tangent stays.
    const std::vector<glm::vec4> up = mikkTSpaceCornerTangents(m, m.uvs, UvConvention::VUp);
    EXPECT_EQ(up[0].w, -1.0f);
    EXPECT_LT(glm::length(glm::vec3(up[0]) - glm::vec3(t[0])), 1e-6f);
  }
}

// The sides of a pyramid on a 2 x 1 rectangle with its apex off-centre, smooth normals and
// a top-down planar UV mapping: every vertex is shared by 2 (base corners) or 4 (apex) faces
// whose dP/du and angles at the vertex differ.
struct Pyramid {
  Mesh mesh;
  std::vector<test::ReferenceTriangle> triangles;
};

Pyramid pyramid(float height) {
  Pyramid out;
  Mesh& m = out.mesh;
  m.positions = {{-1, 0, -0.5f}, {1, 0, -0.5f}, {1, 0, 0.5f}, {-1, 0, 0.5f}, {0.3f, height, 0.1f}};
  for (const glm::vec3& p : m.positions) m.uvs.push_back({0.5f * (p.x + 1.0f), 0.5f * (p.z + 1.0f)});
  m.indices = {1, 0, 4, 2, 1, 4, 3, 2, 4, 0, 3, 4};  // counter-clockwise from outside
  m.normals.assign(5, glm::vec3(0.0f));
  for (std::size_t t = 0; t < 4; ++t) {
    const glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                    c = m.positions[m.indices[3 * t + 2]];
    const glm::vec3 n = glm::normalize(glm::cross(b - a, c - a));
    test::ReferenceTriangle r;
    for (int k = 0; k < 3; ++k) {
      m.normals[m.indices[3 * t + std::size_t(k)]] += n;
      r.p[k] = glm::dvec3(m.positions[m.indices[3 * t + std::size_t(k)]]);
      r.uv[k] = glm::dvec2(m.uvs[m.indices[3 * t + std::size_t(k)]]);
    }
    out.triangles.push_back(r);
  }
  for (glm::vec3& n : m.normals) n = glm::normalize(n);
  return out;
}

TEST(MikkTSpace, SharedVerticesAverageTheFacesAngleWeightedInTheNormalPlane) {
  for (float h : {0.5f, 1.0f, 3.0f}) {
    const Pyramid p = pyramid(h);
    const std::vector<glm::vec4> t = mikkTSpaceCornerTangents(p.mesh, p.mesh.uvs);
    for (std::size_t c = 0; c < t.size(); ++c) {
      const std::uint32_t v = p.mesh.indices[c];
      const glm::dvec4 want =
          test::mikkTSpaceTangentAt(p.triangles, glm::dvec3(p.mesh.positions[v]), glm::dvec3(p.mesh.normals[v]));
      ASSERT_NE(want.w, 0.0);
      expectTangent(t[c], want, 1e-5, "height " + std::to_string(h) + ", corner " + std::to_string(c));
    }
    // A base corner's tangent is not any one face's: the averaging is really exercised.
    EXPECT_GT(std::abs(t[0].y), 0.05f);
  }
}

TEST(MikkTSpace, WeldingByValueMakesTheIndexingIrrelevant) {
  const Pyramid p = pyramid(1.0f);
  Mesh flat;  // every corner its own vertex, the same values
  for (std::uint32_t i : p.mesh.indices) {
    flat.positions.push_back(p.mesh.positions[i]);
    flat.normals.push_back(p.mesh.normals[i]);
    flat.uvs.push_back(p.mesh.uvs[i]);
    flat.indices.push_back(std::uint32_t(flat.indices.size()));
  }
  EXPECT_EQ(mikkTSpaceCornerTangents(flat, flat.uvs), mikkTSpaceCornerTangents(p.mesh, p.mesh.uvs));
}

TEST(MikkTSpace, AMirroredSeamThroughSharedVerticesSplitsThem) {
  // Two quads side by side sharing the edge x = 1; the right one's UVs mirror the left's
  // (u = 2 - x), so the seam's vertices are shared with identical values but the two sides
  // have opposite orientations: two groups, tangents +x and -x, opposite handedness.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 0, -1}, {1, 0, -1}, {2, 0, -1}};
  m.normals.assign(6, glm::vec3(0, 1, 0));
  m.uvs = {{0, 0}, {1, 0}, {0, 0}, {0, 1}, {1, 1}, {0, 1}};
  m.indices = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
  const std::vector<glm::vec4> t = mikkTSpaceCornerTangents(m, m.uvs);
  for (std::size_t c = 0; c < 6; ++c) expectTangent(t[c], glm::dvec4(1, 0, 0, -1), 1e-6, "left " + std::to_string(c));
  for (std::size_t c = 6; c < 12; ++c) expectTangent(t[c], glm::dvec4(-1, 0, 0, 1), 1e-6, "right " + std::to_string(c));
  EXPECT_EQ(extraVerticesFor(m, t), 2u);  // vertices 1 and 4 need a copy each
  const std::vector<std::uint32_t> origin = applyCornerTangents(m, t);
  ASSERT_EQ(m.positions.size(), 8u);
  EXPECT_EQ(origin[6], 1u);
  EXPECT_EQ(origin[7], 4u);
  for (std::size_t c = 0; c < 12; ++c) EXPECT_EQ(m.tangents[m.indices[c]], t[c]) << c;
  EXPECT_EQ(m.positions[6], m.positions[1]);
  EXPECT_EQ(m.uvs[7], m.uvs[4]);
}

TEST(MikkTSpace, DegenerateAndZeroUvTrianglesBorrowTheirNeighboursTangent) {
  const double c = std::cos(glm::radians(30.0)), s = std::sin(glm::radians(30.0));
  const glm::dvec4 quad(c, 0, -s, 1.0);
  // A triangle with two welded corners equal takes, corner by corner, the tangent of the
  // first good triangle at the same vertex.
  Mesh d = rotatedQuad(30.0f);
  d.indices.insert(d.indices.end(), {0, 0, 1});
  const std::vector<glm::vec4> td = mikkTSpaceCornerTangents(d, d.uvs);
  for (std::size_t k = 6; k < 9; ++k) expectTangent(td[k], quad, 1e-6, "degenerate corner " + std::to_string(k));
  // A triangle (2, 1, 4) across the quad's edge 1-2 whose UVs have no area (vertex 4 has
  // vertex 1's UV): it joins the quad's groups at 1 and 2, taking their tangent; its corner
  // at 4 is in no group: the reference's (1, 0, 0) with handedness -1 (here a tangent of n).
  Mesh z = rotatedQuad(30.0f);
  z.positions.push_back({2, 0, -0.5f});
  z.normals.push_back({0, 1, 0});
  z.uvs.push_back(z.uvs[1]);
  z.indices.insert(z.indices.end(), {2, 1, 4});
  const std::vector<glm::vec4> tz = mikkTSpaceCornerTangents(z, z.uvs);
  expectTangent(tz[6], quad, 1e-6, "zero-area corner at 2");
  expectTangent(tz[7], quad, 1e-6, "zero-area corner at 1");
  expectTangent(tz[8], glm::dvec4(1, 0, 0, -1.0), 1e-6, "zero-area corner at 4");
}

TEST(MikkTSpace, WithoutUvsEveryCornerGetsAPerpendicularTangent) {
  Mesh m = rotatedQuad(0.0f);
  const std::vector<glm::vec4> t = mikkTSpaceCornerTangents(m, {});
  for (const glm::vec4& x : t) EXPECT_NEAR(glm::dot(glm::vec3(x), m.normals[0]), 0.0f, 1e-6f);
}

TEST(MikkTSpace, AHugeFanAroundOneVertexStaysLinear) {
  // 200 000 triangles around the apex of a cone: one group of that size. The pairwise
  // subgroup test would take ~10^10 steps; the cut-off keeps it well under a second.
  Mesh m;
  const int n = 200000;
  m.positions.push_back({0, 1, 0});
  m.normals.push_back({0, 1, 0});
  m.uvs.push_back({0.5f, 0.5f});
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n;
    m.positions.push_back({float(std::cos(a)), 0.0f, float(-std::sin(a))});
    m.normals.push_back(glm::normalize(glm::vec3(float(std::cos(a)), 1.0f, float(-std::sin(a)))));
    m.uvs.push_back({0.5f + 0.5f * float(std::cos(a)), 0.5f - 0.5f * float(std::sin(a))});
  }
  for (int i = 0; i < n; ++i)
    m.indices.insert(m.indices.end(), {0u, std::uint32_t(1 + i), std::uint32_t(1 + (i + 1) % n)});
  const auto start = std::chrono::steady_clock::now();
  const std::vector<glm::vec4> t = mikkTSpaceCornerTangents(m, m.uvs);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 30.0);  // a bound against the quadratic case, not a timing
  // At the apex, u = x / 2: the tangent is +x.
  expectTangent(t[0], glm::dvec4(1, 0, 0, 1), 1e-3, "apex");
}

}  // namespace
}  // namespace shadelab::geometry
