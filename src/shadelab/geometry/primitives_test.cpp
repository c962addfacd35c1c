#include <shadelab/geometry/primitives.h>

#include <shadelab/geometry/normals.h>
#include <shadelab/geometry/tangents.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <set>
#include <string>

namespace shadelab::geometry {
namespace {

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Direction from the shape's interior to p, for the "outward" check: for the convex shapes
// the origin is inside, so p itself.
using InsidePoint = std::function<glm::vec3(glm::vec3)>;
glm::vec3 origin(glm::vec3) { return glm::vec3(0.0f); }

// Properties every primitive promises (primitives.h): complete attributes, unit outward
// normals, unit tangents perpendicular to them along increasing u with w = +1, no
// degenerate triangle, and counter-clockwise winding (face normal agrees with the vertex
// normals at all three corners and points away from the interior).
// minTangentAgreement: the least cosine between a tangent and the one derived from the UVs
// (coarse curved meshes interpolate the UV map badly, so they get a looser bound).
void expectValidPrimitive(const Mesh& mesh, const InsidePoint& inside, float minTangentAgreement = 0.5f) {
  const std::size_t n = mesh.vertexCount();
  ASSERT_GT(n, 0u);
  ASSERT_EQ(mesh.normals.size(), n);
  ASSERT_EQ(mesh.tangents.size(), n);
  ASSERT_EQ(mesh.uvs.size(), n);
  ASSERT_EQ(mesh.indices.size() % 3, 0u);
  for (std::uint32_t i : mesh.indices) ASSERT_LT(i, n);
  int bad = 0;
  for (std::size_t v = 0; v < n && bad < 5; ++v) {
    const glm::vec3 p = mesh.positions[v], nrm = mesh.normals[v];
    const glm::vec4 t = mesh.tangents[v];
    const bool ok = finite(p) && finite(nrm) && finite(glm::vec3(t)) && std::abs(glm::length(nrm) - 1.0f) < 1e-5f &&
                    std::abs(glm::length(glm::vec3(t)) - 1.0f) < 1e-5f &&
                    std::abs(glm::dot(nrm, glm::vec3(t))) < 1e-5f && t.w == 1.0f &&
                    glm::dot(nrm, p - inside(p)) > 0.0f && std::isfinite(mesh.uvs[v].x) && std::isfinite(mesh.uvs[v].y);
    if (!ok) {
      ++bad;
      ADD_FAILURE() << "vertex " << v << " p=(" << p.x << "," << p.y << "," << p.z << ") n=(" << nrm.x << "," << nrm.y
                    << "," << nrm.z << ") t=(" << t.x << "," << t.y << "," << t.z << "," << t.w << ")";
    }
  }
  for (std::size_t tri = 0; tri < mesh.triangleCount() && bad < 5; ++tri) {
    const std::uint32_t* idx = &mesh.indices[3 * tri];
    const glm::vec3 a = mesh.positions[idx[0]], b = mesh.positions[idx[1]], c = mesh.positions[idx[2]];
    const glm::vec3 fn = faceNormal(a, b, c);
    const glm::vec3 centroid = (a + b + c) / 3.0f;
    bool ok = fn != glm::vec3(0.0f) && glm::dot(fn, centroid - inside(centroid)) > 0.0f;
    for (int k = 0; k < 3; ++k) ok = ok && glm::dot(fn, mesh.normals[idx[k]]) > 0.0f;
    if (!ok) {
      ++bad;
      ADD_FAILURE() << "triangle " << tri << " is degenerate or not counter-clockwise outward";
    }
  }
  // "Along increasing u": the tangents derived from the UVs point the same way.
  Mesh fromUv = mesh;
  generateTangents(fromUv);
  for (std::size_t v = 0; v < n && bad < 5; ++v) {
    if (glm::dot(glm::vec3(fromUv.tangents[v]), glm::vec3(mesh.tangents[v])) < minTangentAgreement ||
        fromUv.tangents[v].w != mesh.tangents[v].w) {
      ++bad;
      ADD_FAILURE() << "vertex " << v << ": tangent does not follow the UVs";
    }
  }
}

float area(const Mesh& mesh) {
  float sum = 0.0f;
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const std::uint32_t* idx = &mesh.indices[3 * t];
    sum += 0.5f * glm::length(glm::cross(mesh.positions[idx[1]] - mesh.positions[idx[0]],
                                         mesh.positions[idx[2]] - mesh.positions[idx[0]]));
  }
  return sum;
}

TEST(UvSphere, CountsLayoutAndAnalyticFrame) {
  const float r = 2.0f;
  const int stacks = 8, slices = 12;
  const Mesh m = uvSphere(r, stacks, slices);
  EXPECT_EQ(m.triangleCount(), 2u * slices * (stacks - 1));
  EXPECT_EQ(m.vertexCount(), 2u * slices + (stacks - 1u) * (slices + 1u));
  expectValidPrimitive(m, origin);
  for (std::size_t v = 0; v < m.vertexCount(); ++v) {
    const glm::vec3 p = m.positions[v];
    EXPECT_NEAR(glm::length(p), r, 1e-5f);
    EXPECT_NEAR(glm::distance(m.normals[v], p / r), 0.0f, 1e-6f);
    // Tangent along the circle of latitude, u counter-clockwise seen from +Y: Y x n.
    if (std::abs(m.normals[v].y) < 0.999f) {
      const glm::vec3 expected = glm::normalize(glm::cross(glm::vec3(0, 1, 0), m.normals[v]));
      EXPECT_NEAR(glm::distance(glm::vec3(m.tangents[v]), expected), 0.0f, 1e-5f) << v;
    }
    EXPECT_NEAR(m.uvs[v].y, std::acos(-p.y / r) / std::numbers::pi_v<float>, 1e-5f);
  }
  const Bounds b = computeBounds(m);
  EXPECT_EQ(b.min.y, -r);
  EXPECT_EQ(b.max.y, r);
  EXPECT_NEAR(b.max.x, r, 1e-6f);  // 12 slices put a meridian at +X
  EXPECT_NEAR(b.min.z, -r, 1e-6f);
  // u = 0 at +Z, u = 0.25 at +X on the equator: ring 4 (v = 0.5), after the south pole's
  // `slices` vertices and rings 1..3.
  const std::size_t equator = slices + 3 * (slices + 1);
  EXPECT_NEAR(glm::distance(m.positions[equator], glm::vec3(0, 0, r)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::distance(m.positions[equator + 3], glm::vec3(r, 0, 0)), 0.0f, 1e-6f);
  EXPECT_FLOAT_EQ(m.uvs[equator + 3].x, 0.25f);
}

TEST(UvSphere, SeamVerticesAreBitIdenticalAndPolesAreOneRing) {
  const int stacks = 5, slices = 7;
  const Mesh m = uvSphere(1.0f, stacks, slices);
  for (int i = 0; i < stacks - 1; ++i) {
    const std::size_t first = static_cast<std::size_t>(slices + i * (slices + 1));
    EXPECT_EQ(std::memcmp(&m.positions[first], &m.positions[first + slices], sizeof(glm::vec3)), 0);
    EXPECT_EQ(m.uvs[first].x, 0.0f);
    EXPECT_EQ(m.uvs[first + slices].x, 1.0f);
  }
  int southPole = 0, northPole = 0;
  for (std::size_t v = 0; v < m.vertexCount(); ++v) {
    if (m.positions[v] == glm::vec3(0, -1, 0)) ++southPole;
    if (m.positions[v] == glm::vec3(0, 1, 0)) ++northPole;
  }
  EXPECT_EQ(southPole, slices);
  EXPECT_EQ(northPole, slices);
}

TEST(UvSphere, TwoMillionTrianglesBuild) {
  const Mesh m = uvSphere(1.0f, 1000, 1000);
  EXPECT_EQ(m.triangleCount(), 2u * 1000u * 999u);
  EXPECT_EQ(m.vertexCount(), 2000u + 999u * 1001u);
  EXPECT_NEAR(glm::length(m.positions[m.vertexCount() / 2]), 1.0f, 1e-6f);
}

TEST(Icosphere, CountsRadiusAndUvsWithoutWrap) {
  const float r = 1.5f;
  for (int s = 0; s <= 3; ++s) {
    SCOPED_TRACE(s);
    const Mesh m = icosphere(r, s);
    EXPECT_EQ(m.triangleCount(), 20u << (2 * s));
    // The 20 faces of the bare icosahedron span up to half the circle in u.
    expectValidPrimitive(m, origin, s == 0 ? 0.0f : 0.5f);
    int poles = 0;
    for (std::size_t v = 0; v < m.vertexCount(); ++v) {
      EXPECT_NEAR(glm::length(m.positions[v]), r, 1e-5f);
      EXPECT_NEAR(glm::distance(m.normals[v], m.positions[v] / r), 0.0f, 1e-6f);
      if (std::abs(m.normals[v].y) > 0.999999f) ++poles;
    }
    // From one subdivision on, the midpoints of the top edge (-1, g, 0)-(1, g, 0) and the
    // bottom one are the poles: valence 6, duplicated per triangle.
    EXPECT_EQ(poles, s == 0 ? 0 : 12);
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
      float uMin = 10.0f, uMax = -10.0f;
      for (int k = 0; k < 3; ++k) {
        uMin = std::min(uMin, m.uvs[m.indices[3 * t + k]].x);
        uMax = std::max(uMax, m.uvs[m.indices[3 * t + k]].x);
      }
      // A wrapped triangle would span nearly 1; the bare icosahedron's spans at most 0.5.
      EXPECT_LE(uMax - uMin, s == 0 ? 0.5f : 0.25f) << "triangle " << t << " wraps the seam";
    }
  }
}

TEST(Icosphere, AreaApproachesSphere) {
  // Inscribed polyhedra: area below 4 pi r^2 and approaching it.
  const float sphere = 4.0f * std::numbers::pi_v<float>;
  const float a2 = area(icosphere(1.0f, 2)), a4 = area(icosphere(1.0f, 4));
  EXPECT_LT(a2, sphere);
  EXPECT_LT(a4, sphere);
  EXPECT_GT(a4, a2);
  EXPECT_NEAR(a4, sphere, 0.01f * sphere);
}

TEST(Cube, HardEdgesCountsAndBounds) {
  const Mesh m = cube(2.0f);
  EXPECT_EQ(m.vertexCount(), 24u);
  EXPECT_EQ(m.triangleCount(), 12u);
  expectValidPrimitive(m, origin);
  const Bounds b = computeBounds(m);
  EXPECT_EQ(b.min, glm::vec3(-1.0f));
  EXPECT_EQ(b.max, glm::vec3(1.0f));
  EXPECT_FLOAT_EQ(area(m), 24.0f);
  int perAxis[6] = {};
  for (std::size_t v = 0; v < 24; ++v) {
    const glm::vec3 n = m.normals[v];
    // Exactly one axis, and the vertex lies in that face's plane.
    EXPECT_EQ(std::abs(n.x) + std::abs(n.y) + std::abs(n.z), 1.0f);
    EXPECT_EQ(glm::dot(n, m.positions[v]), 1.0f);
    const int axis = n.x != 0 ? 0 : n.y != 0 ? 1 : 2;
    ++perAxis[2 * axis + (n[axis] > 0 ? 0 : 1)];
  }
  for (int f = 0; f < 6; ++f) EXPECT_EQ(perAxis[f], 4);
  for (std::size_t t = 0; t < 12; ++t) {
    const std::uint32_t* idx = &m.indices[3 * t];
    EXPECT_EQ(faceNormal(m.positions[idx[0]], m.positions[idx[1]], m.positions[idx[2]]), m.normals[idx[0]]);
  }
}

TEST(Cube, SubdividedFacesKeepTheSurfaceNormalsAndTangents) {
  const Mesh plain = cube(2.0f);
  const Mesh m = cube(2.0f, 3);  // 4 x 4 quads per face
  EXPECT_EQ(m.vertexCount(), 6u * 5u * 5u);
  EXPECT_EQ(m.triangleCount(), 12u * 16u);
  expectValidPrimitive(m, origin);
  EXPECT_FLOAT_EQ(area(m), 24.0f);
  const Bounds b = computeBounds(m);
  EXPECT_EQ(b.min, glm::vec3(-1.0f));
  EXPECT_EQ(b.max, glm::vec3(1.0f));
  for (std::size_t t = 0; t < m.triangleCount(); ++t) {
    const std::uint32_t* idx = &m.indices[3 * t];
    const glm::vec3 n = faceNormal(m.positions[idx[0]], m.positions[idx[1]], m.positions[idx[2]]);
    EXPECT_NEAR(glm::length(n - m.normals[idx[0]]), 0.0f, 1e-6f) << t;
    EXPECT_NEAR(glm::dot(n, m.positions[idx[0]]), 1.0f, 1e-6f);
    // The face's tangent is the unsubdivided cube's (one face of 25 vertices after another).
    EXPECT_EQ(glm::vec3(m.tangents[idx[0]]), glm::vec3(plain.tangents[4 * (idx[0] / 25)]));
  }
  // Adjacent faces share their edge vertices bit for bit (no cracks between them): welded,
  // the cube has the (s + 2)^3 - s^3 points of the lattice's surface.
  for (int s = 1; s <= 40; ++s) {
    std::set<std::array<float, 3>> points;
    for (const glm::vec3& p : cube(1.6f, s).positions) points.insert({p.x, p.y, p.z});
    const std::size_t n = std::size_t(s + 2);
    EXPECT_EQ(points.size(), n * n * n - std::size_t(s * s * s)) << s;
  }
  // The UVs run across each face: its corners carry the unsubdivided corners' UVs.
  EXPECT_EQ(m.uvs[0], plain.uvs[0]);
  EXPECT_EQ(m.uvs[24], plain.uvs[2]);
}

TEST(Pyramid, FacetsApexAndBase) {
  const float r = 1.0f, h = 2.0f;
  const int sides = 6;
  const Mesh m = pyramid(r, h, sides);
  EXPECT_EQ(m.triangleCount(), 2u * sides);
  EXPECT_EQ(m.vertexCount(), 4u * sides + 1u);
  expectValidPrimitive(m, origin);
  const Bounds b = computeBounds(m);
  EXPECT_FLOAT_EQ(b.min.y, -1.0f);
  EXPECT_FLOAT_EQ(b.max.y, 1.0f);
  int apices = 0;
  for (std::size_t t = 0; t < m.triangleCount(); ++t) {
    const std::uint32_t* idx = &m.indices[3 * t];
    const glm::vec3 fn = faceNormal(m.positions[idx[0]], m.positions[idx[1]], m.positions[idx[2]]);
    for (int k = 0; k < 3; ++k) {
      // Hard edges: every corner carries the face's exact normal.
      EXPECT_NEAR(glm::distance(m.normals[idx[k]], fn), 0.0f, 1e-6f);
      if (m.positions[idx[k]] == glm::vec3(0, 1, 0)) ++apices;
    }
  }
  EXPECT_EQ(apices, sides);
  // Side normal tilt: tan(elevation) = apothem / height.
  const float apothem = r * std::cos(std::numbers::pi_v<float> / sides);
  EXPECT_NEAR(m.normals[0].y, apothem / std::hypot(apothem, h), 1e-6f);
}

TEST(Cone, SmoothSideNormalsArePerpendicularToTheGenerators) {
  const float r = 1.0f, h = 2.0f;
  const int segments = 16;
  const Mesh m = cone(r, h, segments);
  EXPECT_EQ(m.triangleCount(), 2u * segments);
  expectValidPrimitive(m, origin);
  const glm::vec3 apex(0, 1, 0);
  int apexVertices = 0;
  for (std::size_t v = 0; v < m.vertexCount(); ++v) {
    const glm::vec3 p = m.positions[v], n = m.normals[v];
    if (n.y < 0.0f) {  // base cap
      EXPECT_EQ(n, glm::vec3(0, -1, 0));
      EXPECT_FLOAT_EQ(p.y, -1.0f);
      continue;
    }
    EXPECT_NEAR(n.y, r / std::hypot(r, h), 1e-6f);
    if (p == apex) {
      ++apexVertices;
    } else {
      EXPECT_NEAR(glm::dot(n, glm::normalize(apex - p)), 0.0f, 1e-6f);
      // The normal lies in the meridian plane of its vertex.
      EXPECT_NEAR(glm::dot(glm::cross(glm::vec3(0, 1, 0), p), n), 0.0f, 1e-6f);
    }
  }
  EXPECT_EQ(apexVertices, segments);
}

TEST(Cylinder, SideCapsAndAxis) {
  const float r = 0.5f, h = 3.0f;
  const int segments = 16;
  const Mesh m = cylinder(r, h, segments);
  EXPECT_EQ(m.triangleCount(), 4u * segments);
  expectValidPrimitive(m, origin);
  const Bounds b = computeBounds(m);
  EXPECT_FLOAT_EQ(b.min.y, -1.5f);
  EXPECT_FLOAT_EQ(b.max.y, 1.5f);
  EXPECT_NEAR(b.max.x, r, 1e-6f);
  EXPECT_NEAR(b.max.z, r, 1e-6f);
  int caps = 0;
  for (std::size_t v = 0; v < m.vertexCount(); ++v) {
    const glm::vec3 p = m.positions[v], n = m.normals[v];
    if (n.y != 0.0f) {
      ++caps;
      EXPECT_EQ(std::abs(n.y), 1.0f);
      EXPECT_EQ(p.y, n.y * 1.5f);
      EXPECT_EQ(glm::vec3(m.tangents[v]), glm::vec3(1, 0, 0));
    } else {
      EXPECT_NEAR(glm::distance(n, glm::vec3(p.x, 0, p.z) / r), 0.0f, 1e-6f);
      EXPECT_EQ(std::abs(p.y), 1.5f);
    }
  }
  EXPECT_EQ(caps, 2 * (segments + 1));
}

TEST(Plane, GridInXzFacingUp) {
  for (int k : {0, 1, 3}) {
    SCOPED_TRACE(k);
    const Mesh m = plane(2.0f, k);
    EXPECT_EQ(m.triangleCount(), 2u * (k + 1) * (k + 1));
    EXPECT_EQ(m.vertexCount(), static_cast<std::size_t>((k + 2) * (k + 2)));
    expectValidPrimitive(m, [](glm::vec3 p) { return p - glm::vec3(0, 1, 0); });
    for (std::size_t v = 0; v < m.vertexCount(); ++v) {
      EXPECT_EQ(m.positions[v].y, 0.0f);
      EXPECT_EQ(m.normals[v], glm::vec3(0, 1, 0));
      EXPECT_EQ(m.tangents[v], glm::vec4(1, 0, 0, 1));
      EXPECT_FLOAT_EQ(m.uvs[v].x, 0.5f + m.positions[v].x / 2.0f);
      EXPECT_FLOAT_EQ(m.uvs[v].y, 0.5f - m.positions[v].z / 2.0f);
    }
    const Bounds b = computeBounds(m);
    EXPECT_EQ(b.min, glm::vec3(-1, 0, -1));
    EXPECT_EQ(b.max, glm::vec3(1, 0, 1));
    EXPECT_FLOAT_EQ(area(m), 4.0f);
  }
}

TEST(Torus, NormalsPointAwayFromTheTubeCentre) {
  const float big = 2.0f, small = 0.5f;
  const Mesh m = torus(big, small, 24, 12);
  EXPECT_EQ(m.triangleCount(), 2u * 24 * 12);
  EXPECT_EQ(m.vertexCount(), 25u * 13u);
  const auto tubeCentre = [&](glm::vec3 p) { return big * glm::normalize(glm::vec3(p.x, 0.0f, p.z)); };
  expectValidPrimitive(m, tubeCentre);
  for (std::size_t v = 0; v < m.vertexCount(); ++v) {
    const glm::vec3 p = m.positions[v];
    EXPECT_NEAR(glm::distance(m.normals[v], (p - tubeCentre(p)) / small), 0.0f, 1e-5f);
  }
  const Bounds b = computeBounds(m);
  EXPECT_NEAR(b.max.x, big + small, 1e-5f);
  EXPECT_NEAR(b.max.y, small, 1e-6f);
  EXPECT_NEAR(b.min.y, -small, 1e-6f);
}

TEST(PrimitivesDeathTest, InvalidParametersAssertNamingTheFunction) {
  EXPECT_DEATH(uvSphere(0.0f, 8, 8), "geometry::uvSphere\\(\\): radius");
  EXPECT_DEATH(uvSphere(1.0f, 1, 8), "geometry::uvSphere\\(\\): stacks");
  EXPECT_DEATH(icosphere(1.0f, -1), "geometry::icosphere\\(\\): subdivisions");
  EXPECT_DEATH(cube(std::nanf("")), "geometry::cube\\(\\): size");
  EXPECT_DEATH(pyramid(1.0f, 1.0f, 2), "geometry::pyramid\\(\\): sides");
  EXPECT_DEATH(cone(1.0f, -1.0f, 8), "geometry::cone\\(\\): height");
  EXPECT_DEATH(cylinder(1.0f, 1.0f, 2), "geometry::cylinder\\(\\): segments");
  EXPECT_DEATH(plane(1.0f, -1), "geometry::plane\\(\\): subdivisions");
  EXPECT_DEATH(torus(1.0f, 1.0f, 8, 8), "geometry::torus\\(\\): radii");
}

}  // namespace
}  // namespace shadelab::geometry
