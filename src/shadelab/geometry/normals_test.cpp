#include <shadelab/geometry/normals.h>

#include <shadelab/core/work_count.h>
#include <shadelab/geometry/primitives.h>

#include <gtest/gtest.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <tuple>

namespace shadelab::geometry {
namespace {

constexpr std::array<NormalWeighting, 3> kWeightings = {NormalWeighting::Mean, NormalWeighting::Area,
                                                        NormalWeighting::Angle};

// Angle between unit vectors in degrees; atan2 resolves small angles that acos rounds away.
double angleDeg(glm::vec3 a, glm::vec3 b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) * 180.0 / std::numbers::pi;
}

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void expectNear(glm::vec3 actual, glm::vec3 expected, float tolerance) {
  EXPECT_NEAR(actual.x, expected.x, tolerance);
  EXPECT_NEAR(actual.y, expected.y, tolerance);
  EXPECT_NEAR(actual.z, expected.z, tolerance);
}

// The cube with its 24 vertices merged into 8 (one per corner), attributes dropped.
Mesh weldedCube() {
  const Mesh hard = cube(2.0f);
  Mesh m;
  std::map<std::tuple<float, float, float>, std::uint32_t> ids;
  for (std::uint32_t i : hard.indices) {
    const glm::vec3 p = hard.positions[i];
    const auto [it, inserted] = ids.try_emplace({p.x, p.y, p.z}, m.positions.size());
    if (inserted) m.positions.push_back(p);
    m.indices.push_back(it->second);
  }
  return m;
}

TEST(FaceNormal, KnownTrianglesAndOrientation) {
  EXPECT_EQ(faceNormal({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), glm::vec3(0, 0, 1));
  // Clockwise order flips it.
  EXPECT_EQ(faceNormal({0, 0, 0}, {0, 1, 0}, {1, 0, 0}), glm::vec3(0, 0, -1));
  // Independent of size and position.
  EXPECT_EQ(faceNormal({5, 5, 5}, {5, 5, 105}, {105, 5, 5}), glm::vec3(0, 1, 0));
  expectNear(faceNormal({1, 0, 0}, {0, 1, 0}, {0, 0, 1}), glm::vec3(1.0f / std::sqrt(3.0f)), 1e-7f);
}

TEST(FaceNormal, DegenerateTrianglesGiveTheZeroVector) {
  EXPECT_EQ(faceNormal({1, 2, 3}, {1, 2, 3}, {4, 5, 6}), glm::vec3(0));  // repeated vertex
  EXPECT_EQ(faceNormal({0, 0, 0}, {1, 1, 1}, {3, 3, 3}), glm::vec3(0));  // collinear
  EXPECT_EQ(faceNormal({0, 0, 0}, {0, 0, 0}, {0, 0, 0}), glm::vec3(0));  // a point
  // Collinear up to rounding: 0.1 and 0.3 are not exact in binary, the cross is noise.
  EXPECT_EQ(faceNormal({0.1f, 0.1f, 0.1f}, {0.2f, 0.2f, 0.2f}, {0.3f, 0.3f, 0.3f}), glm::vec3(0));
  // A thin but real sliver keeps its normal.
  EXPECT_EQ(faceNormal({0, 0, 0}, {1, 0, 0}, {0.5f, 1e-3f, 0}), glm::vec3(0, 0, 1));
}

TEST(QuadNormal, PlanarAndNonPlanar) {
  EXPECT_EQ(quadNormal({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}), glm::vec3(0, 0, 1));
  // Lifting c: halves (0,0,0)(1,0,0)(1,1,1) -> (0,-1,1)/sqrt2 and (0,0,0)(1,1,1)(0,1,0) ->
  // (-1,0,1)/sqrt2; their normalized mean is (-1,-1,2)/sqrt6 (thesis eq. 4-11).
  const glm::vec3 n = quadNormal({0, 0, 0}, {1, 0, 0}, {1, 1, 1}, {0, 1, 0});
  expectNear(n, glm::vec3(-1, -1, 2) / std::sqrt(6.0f), 1e-6f);
  const glm::vec3 mean =
      0.5f * (faceNormal({0, 0, 0}, {1, 0, 0}, {1, 1, 1}) + faceNormal({0, 0, 0}, {1, 1, 1}, {0, 1, 0}));
  expectNear(n, glm::normalize(mean), 1e-7f);
  // A quad folded flat onto itself has no normal.
  EXPECT_EQ(quadNormal({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}), glm::vec3(0));
}

TEST(CornerAngle, KnownAngles) {
  EXPECT_FLOAT_EQ(cornerAngle({0, 0, 0}, {1, 0, 0}, {0, 3, 0}), std::numbers::pi_v<float> / 2);
  EXPECT_FLOAT_EQ(cornerAngle({0, 0, 0}, {1, 0, 0}, {0.5f, std::sqrt(0.75f), 0}), std::numbers::pi_v<float> / 3);
  EXPECT_EQ(cornerAngle({0, 0, 0}, {0, 0, 0}, {1, 0, 0}), 0.0f);
}

TEST(GenerateFaceNormals, UnweldsWithOneNormalPerTriangle) {
  Mesh m = uvSphere(1.0f, 6, 8);
  const Mesh original = m;
  generateFaceNormals(m);
  ASSERT_EQ(m.vertexCount(), 3 * original.triangleCount());
  ASSERT_EQ(m.triangleCount(), original.triangleCount());
  ASSERT_EQ(m.uvs.size(), m.vertexCount());
  ASSERT_EQ(m.tangents.size(), m.vertexCount());
  for (std::size_t c = 0; c < m.indices.size(); ++c) {
    ASSERT_EQ(m.indices[c], c);
    EXPECT_EQ(m.positions[c], original.positions[original.indices[c]]);
    EXPECT_EQ(m.uvs[c], original.uvs[original.indices[c]]);
    const std::size_t t = c / 3;
    EXPECT_EQ(m.normals[c], faceNormal(m.positions[3 * t], m.positions[3 * t + 1], m.positions[3 * t + 2]));
    EXPECT_NEAR(glm::dot(glm::vec3(m.tangents[c]), m.normals[c]), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(glm::vec3(m.tangents[c])), 1.0f, 1e-6f);
  }
}

TEST(GenerateFaceNormals, DegenerateTriangleGetsTheFallback) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 0, -1}};
  m.indices = {0, 1, 2, 0, 1, 3};
  generateFaceNormals(m);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(m.normals[k], kFallbackNormal);
  for (int k = 3; k < 6; ++k) EXPECT_EQ(m.normals[k], glm::vec3(0, 1, 0));
  EXPECT_TRUE(m.tangents.empty());
  EXPECT_TRUE(m.uvs.empty());
}

// Two triangles at the origin: +Z with area 2 and a 90 degree corner, +X with area 1/2 and a
// 45 degree corner. Mean (1,0,1)/sqrt2, Area (1/2,0,2) -> (1,0,4)/sqrt17, Angle
// (pi/4,0,pi/2) -> (1,0,2)/sqrt5.
TEST(GenerateVertexNormals, WeightingsOnAKnownFan) {
  Mesh fan;
  fan.positions = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 1, 0}, {0, 1, 1}};
  fan.indices = {0, 1, 2, 0, 3, 4};
  Mesh m = fan;
  generateVertexNormals(m, NormalWeighting::Mean);
  expectNear(m.normals[0], glm::vec3(1, 0, 1) / std::sqrt(2.0f), 1e-6f);
  m = fan;
  generateVertexNormals(m, NormalWeighting::Area);
  expectNear(m.normals[0], glm::vec3(1, 0, 4) / std::sqrt(17.0f), 1e-6f);
  m = fan;
  generateVertexNormals(m, NormalWeighting::Angle);
  expectNear(m.normals[0], glm::vec3(1, 0, 2) / std::sqrt(5.0f), 1e-6f);
  // Vertices of one face only take that face's normal.
  EXPECT_EQ(m.normals[1], glm::vec3(0, 0, 1));
  EXPECT_EQ(m.normals[4], glm::vec3(1, 0, 0));
}

// Generated normals converge to the analytic ones: the max angular error over all vertices
// (seams and poles included, which welding smooths) falls with every refinement.
TEST(GenerateVertexNormals, UvSphereErrorFallsWithTessellation) {
  for (NormalWeighting w : kWeightings) {
    SCOPED_TRACE(static_cast<int>(w));
    double previous = 180.0;
    for (int level : {8, 16, 32}) {
      const Mesh analytic = uvSphere(1.0f, level, 2 * level);
      Mesh m = analytic;
      generateVertexNormals(m, w);
      ASSERT_EQ(m.vertexCount(), analytic.vertexCount());
      double worst = 0.0;
      for (std::size_t v = 0; v < m.vertexCount(); ++v) {
        worst = std::max(worst, angleDeg(m.normals[v], analytic.normals[v]));
      }
      // Measured (degrees) at 8/16/32 stacks: Mean 2.59/1.18/0.57, Area 4.13/1.93/0.95,
      // Angle 1.27/0.34/0.09: first order in the step for Mean and Area.
      EXPECT_LT(worst, previous) << "level " << level;
      EXPECT_LT(worst, 5.0 * 8.0 / level) << "level " << level;
      previous = worst;
    }
  }
}

TEST(GenerateVertexNormals, UvSphereSeamAndPoleVerticesAgree) {
  Mesh m = uvSphere(1.0f, 6, 10);
  generateVertexNormals(m, NormalWeighting::Angle);
  for (std::size_t a = 0; a < m.vertexCount(); ++a) {
    for (std::size_t b = a + 1; b < m.vertexCount(); ++b) {
      if (m.positions[a] == m.positions[b]) {
        EXPECT_EQ(m.normals[a], m.normals[b]);
      }
    }
  }
  // The poles see a symmetric fan: exactly the axis.
  expectNear(m.normals[0], glm::vec3(0, -1, 0), 1e-6f);
  expectNear(m.normals.back(), glm::vec3(0, 1, 0), 1e-6f);
}

// A corner of the 24-vertex cube, welded: each of its three faces meets it with 90 degrees,
// split over one or two triangles (corners c0 and c2 of a face's quad touch both).
TEST(GenerateVertexNormals, WeldedCubeCornerByWeighting) {
  const Mesh hard = cube(2.0f);
  // Triangles of each face touching each corner position: the Mean and Area weights.
  std::map<std::tuple<float, float, float>, glm::vec3> countWeighted;
  for (std::size_t c = 0; c < hard.indices.size(); ++c) {
    const glm::vec3 p = hard.positions[hard.indices[c]];
    countWeighted[{p.x, p.y, p.z}] += hard.normals[hard.indices[c]];
  }
  Mesh angle = hard;
  generateVertexNormals(angle, NormalWeighting::Angle);
  ASSERT_EQ(angle.vertexCount(), 24u);
  int asymmetricCorners = 0;
  for (NormalWeighting w : {NormalWeighting::Mean, NormalWeighting::Area}) {
    // All triangles have the same area, so Area weights equal Mean weights here.
    Mesh m = hard;
    generateVertexNormals(m, w);
    for (std::size_t v = 0; v < 24; ++v) {
      const glm::vec3 p = hard.positions[v];
      const glm::vec3 symmetric = glm::sign(p) / std::sqrt(3.0f);
      expectNear(angle.normals[v], symmetric, 1e-6f);
      const glm::vec3 expected = glm::normalize(countWeighted.at({p.x, p.y, p.z}));
      expectNear(m.normals[v], expected, 1e-6f);
      if (glm::distance(expected, symmetric) > 1e-3f) {
        ++asymmetricCorners;
        EXPECT_GT(glm::distance(m.normals[v], angle.normals[v]), 1e-3f);
      }
    }
  }
  EXPECT_GT(asymmetricCorners, 0);
  // Corner (1,1,1): +Z's quad touches it with its corner c2 (two triangles), +X's and +Y's
  // with c3 and c1 (one each).
  Mesh mean = hard;
  generateVertexNormals(mean, NormalWeighting::Mean);
  for (std::size_t v = 0; v < 24; ++v) {
    if (hard.positions[v] == glm::vec3(1, 1, 1)) {
      expectNear(mean.normals[v], glm::vec3(1, 1, 2) / std::sqrt(6.0f), 1e-6f);
    }
  }
}

TEST(GenerateVertexNormals, CreaseAngleKeepsCubeFacesAndSmoothsAt180) {
  const Mesh hard = cube(2.0f);
  for (NormalWeighting w : kWeightings) {
    SCOPED_TRACE(static_cast<int>(w));
    Mesh m = hard;
    generateVertexNormals(m, w, 30.0f);
    ASSERT_EQ(m.vertexCount(), 24u);
    EXPECT_EQ(m.indices, hard.indices);
    for (std::size_t v = 0; v < 24; ++v) EXPECT_EQ(m.normals[v], hard.normals[v]);
    Mesh smooth = hard;
    generateVertexNormals(smooth, w, 180.0f);
    for (std::size_t v = 0; v < 24; ++v) {
      const glm::vec3 n = smooth.normals[v];
      // Pointing into the corner's octant, no longer along an axis.
      EXPECT_GT(std::min({n.x * hard.positions[v].x, n.y * hard.positions[v].y, n.z * hard.positions[v].z}), 0.3f);
    }
  }
}

TEST(GenerateVertexNormals, CreaseSplitsTheWeldedCubeInto24Vertices) {
  for (NormalWeighting w : kWeightings) {
    SCOPED_TRACE(static_cast<int>(w));
    const Mesh welded = weldedCube();
    ASSERT_EQ(welded.vertexCount(), 8u);
    Mesh m = welded;
    generateVertexNormals(m, w, 30.0f);
    EXPECT_EQ(m.vertexCount(), 24u);  // each corner once per face
    ASSERT_EQ(m.triangleCount(), 12u);
    for (std::size_t t = 0; t < 12; ++t) {
      const std::uint32_t* idx = &m.indices[3 * t];
      const glm::vec3 fn = faceNormal(m.positions[idx[0]], m.positions[idx[1]], m.positions[idx[2]]);
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(m.normals[idx[k]], fn);
        EXPECT_EQ(m.positions[idx[k]], welded.positions[welded.indices[3 * t + k]]);
      }
    }
    Mesh smooth = welded;
    generateVertexNormals(smooth, w);
    EXPECT_EQ(smooth.vertexCount(), 8u);
  }
}

// The creased normal of every corner the direct way, in double precision: the weights of
// all corners at the same position whose face normal is within the crease angle of this
// corner's (the test in float, as the generator makes it), normalized.
// (Only every `stride`-th corner is computed; the others stay zero.)
std::vector<glm::dvec3> creasedReference(const Mesh& mesh, NormalWeighting w, float crease, std::size_t stride = 1) {
  const float cosCrease = std::cos(crease * std::numbers::pi_v<float> / 180.0f);
  std::vector<glm::vec3> normal(mesh.indices.size());
  std::vector<glm::dvec3> weight(mesh.indices.size());
  for (std::size_t c = 0; c < mesh.indices.size(); ++c) {
    const std::size_t t = c / 3, k = c % 3;
    const glm::vec3 p[3] = {mesh.positions[mesh.indices[3 * t]], mesh.positions[mesh.indices[3 * t + 1]],
                            mesh.positions[mesh.indices[3 * t + 2]]};
    normal[c] = faceNormal(p[0], p[1], p[2]);
    const glm::vec3 cr = glm::cross(p[1] - p[0], p[2] - p[0]);
    weight[c] = w == NormalWeighting::Mean ? glm::dvec3(normal[c])
                : w == NormalWeighting::Area
                    ? glm::dvec3(cr)
                    : double(cornerAngle(p[k], p[(k + 1) % 3], p[(k + 2) % 3])) * glm::dvec3(normal[c]);
  }
  std::vector<glm::dvec3> out(mesh.indices.size());
  for (std::size_t c = 0; c < mesh.indices.size(); c += stride) {
    glm::dvec3 sum(0.0);
    for (std::size_t o = 0; o < mesh.indices.size(); ++o)
      if (mesh.positions[mesh.indices[o]] == mesh.positions[mesh.indices[c]] &&
          glm::dot(normal[c], normal[o]) >= cosCrease)
        sum += weight[o];
    out[c] = glm::normalize(sum);
  }
  return out;
}

// A fan of n triangles around one apex vertex, the rim wobbling up and down so that every
// face has its own normal (the apex sees n distinct normals: the k-d tree path).
Mesh wobblyFan(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> height(-0.6f, 0.6f);
  Mesh m;
  m.positions.push_back({0.0f, 1.0f, 0.0f});
  for (int i = 0; i < n; ++i) {
    const float a = 2.0f * std::numbers::pi_v<float> * float(i) / float(n);
    m.positions.push_back({std::cos(a), height(rng), -std::sin(a)});
  }
  for (int i = 0; i < n; ++i) {
    m.indices.insert(m.indices.end(), {0u, std::uint32_t(1 + i), std::uint32_t(1 + (i + 1) % n)});
  }
  return m;
}

TEST(GenerateVertexNormals, CreasedNormalsMatchTheDirectSumOnLargeFans) {
  for (NormalWeighting w : kWeightings) {
    for (float crease : {10.0f, 45.0f, 120.0f}) {
      SCOPED_TRACE(std::to_string(static_cast<int>(w)) + " crease " + std::to_string(crease));
      const Mesh fan = wobblyFan(300, 7);
      Mesh m = fan;
      generateVertexNormals(m, w, crease);
      const std::vector<glm::dvec3> expected = creasedReference(fan, w, crease);
      double worst = 0.0;
      for (std::size_t c = 0; c < fan.indices.size(); ++c) {
        ASSERT_EQ(m.positions[m.indices[c]], fan.positions[fan.indices[c]]);
        worst = std::max(worst, angleDeg(m.normals[m.indices[c]], glm::vec3(expected[c])));
      }
      EXPECT_LT(worst, 1e-3);
      // Corners with the same set of faces share one vertex: the apex is split into as many
      // copies as there are distinct reference normals there, no more.
      std::vector<glm::dvec3> apex;
      for (std::size_t c = 0; c < fan.indices.size(); c += 3)
        if (std::none_of(apex.begin(), apex.end(), [&](glm::dvec3 a) { return glm::length(a - expected[c]) < 1e-9; }))
          apex.push_back(expected[c]);
      std::set<std::uint32_t> apexCopies;
      for (std::size_t c = 0; c < fan.indices.size(); c += 3) apexCopies.insert(m.indices[c]);
      EXPECT_EQ(apexCopies.size(), apex.size());
    }
  }
}

// Thousands of normals in no order around one position: face normals are rounded to the
// octahedral map's 4096 directions for the crease test, so faces near the crease angle may
// be taken or left; the normals stay close to the exact ones.
TEST(GenerateVertexNormals, ScatteredFansStayCloseToTheDirectSum) {
  const Mesh fan = wobblyFan(6000, 3);
  Mesh m = fan;
  generateVertexNormals(m, NormalWeighting::Angle, 45.0f);
  const std::vector<glm::dvec3> expected = creasedReference(fan, NormalWeighting::Angle, 45.0f, 3);
  std::vector<double> errors;
  for (std::size_t c = 0; c < fan.indices.size(); c += 3)  // the apex corners
    errors.push_back(angleDeg(m.normals[m.indices[c]], glm::vec3(expected[c])));
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 1.0);  // measured: median 0.53, largest 2.7 degrees
  EXPECT_LT(errors.back(), 3.0);
}

// The work of creased normals, counted (core/work_count.h): linear in the corners. Four
// vertices and n copies of one quad (OBJ's "f 1 2 3 4" n times) took 5.4 s for n = 20,000
// and 150 s for 100,000: every corner of a vertex tested every other.
std::uint64_t creaseWork(const Mesh& mesh) {
  Mesh m = mesh;
  work::reset();
  generateVertexNormals(m, NormalWeighting::Angle, 60.0f);
  return work::count();
}

TEST(GenerateVertexNormals, CreasesCostLinearWork) {
  auto repeatedQuad = [](int n) {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    for (int i = 0; i < n; ++i) m.indices.insert(m.indices.end(), {0u, 1u, 2u, 0u, 2u, 3u});
    return m;
  };
  const double q1 = double(creaseWork(repeatedQuad(2500))), q8 = double(creaseWork(repeatedQuad(20000)));
  EXPECT_GT(q1, 2500.0 * 6);
  EXPECT_NEAR(q8 / q1, 8.0, 0.05);
  Mesh quads = repeatedQuad(3);
  generateVertexNormals(quads, NormalWeighting::Angle, 60.0f);
  EXPECT_EQ(quads.vertexCount(), 4u);  // one plane: nothing to split
  for (const glm::vec3& n : quads.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  // One apex with n distinct face normals along a curve, as around a cone's apex (the k-d
  // tree): n log n to build, about log n per corner to query; far from the 64x of pairwise
  // tests.
  auto coneApex = [](int n) {
    Mesh m = cone(1.0f, 2.0f, n);
    for (glm::vec3& p : m.positions) p.y = p.y > 0.0f ? 1.0f : p.y;  // one apex position
    return m;
  };
  const double c1 = double(creaseWork(coneApex(4000))), c8 = double(creaseWork(coneApex(32000)));
  EXPECT_LT(c8 / c1, 8.0 * 1.35) << c8 / c1;
  EXPECT_GT(c8 / c1, 7.0);
  // Normals scattered at random around one apex (hostile): bounded work per corner.
  const double f1 = double(creaseWork(wobblyFan(8000, 1))), f8 = double(creaseWork(wobblyFan(64000, 1)));
  EXPECT_LT(f8 / f1, 8.0 * 1.1) << f8 / f1;
  EXPECT_GT(f8 / f1, 6.0);
  EXPECT_LT(f8 / (64000 * 3), 400.0);
}

TEST(GenerateVertexNormals, CylinderCreaseSeparatesCapsFromTheSide) {
  const Mesh analytic = cylinder(1.0f, 2.0f, 32);
  Mesh creased = analytic;
  generateVertexNormals(creased, NormalWeighting::Angle, 45.0f);
  ASSERT_EQ(creased.vertexCount(), analytic.vertexCount());
  double worst = 0.0;
  for (std::size_t v = 0; v < analytic.vertexCount(); ++v) {
    worst = std::max(worst, angleDeg(creased.normals[v], analytic.normals[v]));
  }
  EXPECT_LT(worst, 1e-3);
  // Without a crease the rim vertices (side and cap share positions) bend towards 45 degrees.
  Mesh smooth = analytic;
  generateVertexNormals(smooth, NormalWeighting::Angle);
  for (std::size_t v = 0; v < analytic.vertexCount(); ++v) {
    if (glm::length(glm::vec2(analytic.positions[v].x, analytic.positions[v].z)) > 0.99f) {
      EXPECT_GT(angleDeg(smooth.normals[v], analytic.normals[v]), 30.0);
    }
  }
}

// Three degenerate triangles added to a torus: a repeated index, two distinct vertices at
// one position (the seam), and a new vertex on the straight segment between two others.
// No NaN, no vertex split, every old normal bit-identical, the new vertex on the fallback.
TEST(GenerateVertexNormals, DegenerateTrianglesChangeNothing) {
  for (NormalWeighting w : kWeightings) {
    for (float crease : {180.0f, 30.0f}) {
      SCOPED_TRACE(testing::Message() << static_cast<int>(w) << " crease " << crease);
      const int nu = 32, nv = 24;
      Mesh clean = torus(2.0f, 0.5f, nu, nv);
      Mesh dirty = clean;
      const auto mid = static_cast<std::uint32_t>(dirty.vertexCount());
      dirty.positions.push_back(0.5f * (dirty.positions[0] + dirty.positions[1]));
      dirty.normals.push_back(dirty.normals[0]);
      dirty.tangents.push_back(dirty.tangents[0]);
      dirty.uvs.push_back(dirty.uvs[0]);
      const std::uint32_t seam = nu * (nv + 1);  // same position as vertex 0
      ASSERT_EQ(dirty.positions[seam], dirty.positions[0]);
      dirty.indices.insert(dirty.indices.end(), {3, 3, 10, 0, seam, 5, 0, mid, 1});
      generateVertexNormals(clean, w, crease);
      generateVertexNormals(dirty, w, crease);
      ASSERT_EQ(dirty.vertexCount(), clean.vertexCount() + 1);
      for (std::size_t v = 0; v < clean.vertexCount(); ++v) {
        ASSERT_TRUE(finite(dirty.normals[v]));
        EXPECT_EQ(dirty.normals[v], clean.normals[v]) << v;
      }
      EXPECT_EQ(dirty.normals[mid], kFallbackNormal);
    }
  }
}

TEST(GenerateVertexNormals, OnlyDegenerateInputFallsBack) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {5, 0, 0}};  // vertex 3 unreferenced
  m.indices = {0, 1, 2, 1, 1, 0};
  for (NormalWeighting w : kWeightings) {
    for (float crease : {180.0f, 10.0f}) {
      generateVertexNormals(m, w, crease);
      ASSERT_EQ(m.normals.size(), 4u);
      for (const glm::vec3& n : m.normals) EXPECT_EQ(n, kFallbackNormal);
    }
  }
}

TEST(GenerateVertexNormals, TangentsStayPerpendicular) {
  Mesh m = uvSphere(1.0f, 4, 6);  // coarse: the new normals differ from the analytic ones
  generateVertexNormals(m, NormalWeighting::Area);
  for (std::size_t v = 0; v < m.vertexCount(); ++v) {
    EXPECT_NEAR(glm::dot(glm::vec3(m.tangents[v]), m.normals[v]), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(glm::vec3(m.tangents[v])), 1.0f, 1e-6f);
    EXPECT_EQ(m.tangents[v].w, 1.0f);
  }
}

TEST(NormalsDeathTest, InconsistentMeshAsserts) {
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.indices = {0, 1, 3};
  EXPECT_DEATH(generateVertexNormals(m, NormalWeighting::Mean),
               "geometry::generateVertexNormals\\(\\): inconsistent mesh");
  EXPECT_DEATH(generateFaceNormals(m), "geometry::generateFaceNormals\\(\\): inconsistent mesh");
  m.indices = {0, 1, 2};
  m.positions[1].x = std::nanf("");
  EXPECT_DEATH(generateVertexNormals(m, NormalWeighting::Mean), "positions must be finite");
}

}  // namespace
}  // namespace shadelab::geometry
