// MikkTSpace's tangent at a vertex, written out in double precision for the simple meshes
// of the tests (independent of geometry/mikktspace.cpp's grouping machinery): where every
// triangle around a vertex has the same UV orientation and all are connected (one group),
// the tangent is normalize(sum over them of angle * normalize(P(dP/du))), P the projection
// into the plane of the vertex normal and angle the triangle's angle at the vertex between
// its projected edges (Mikkelsen 2008, and the reference implementation's EvalTspace); the
// sign makes cross(n, t) w point toward decreasing v (glTF's "+Y up" for v down the image).
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace shadelab::test {

struct ReferenceTriangle {
  glm::dvec3 p[3];
  glm::dvec2 uv[3];
};

// The tangent at the vertex at `position` (with unit normal n), over the triangles touching
// it. Returns w = 0 when the triangles' orientations disagree (not a single group).
inline glm::dvec4 mikkTSpaceTangentAt(const std::vector<ReferenceTriangle>& triangles, glm::dvec3 position,
                                      glm::dvec3 n) {
  auto project = [&](glm::dvec3 v) { return glm::normalize(v - n * glm::dot(n, v)); };
  glm::dvec3 sum(0.0);
  int orientation = 0;
  for (const ReferenceTriangle& t : triangles) {
    int k = -1;
    for (int i = 0; i < 3; ++i)
      if (t.p[i] == position) k = i;
    if (k < 0) continue;
    const glm::dvec3 e1 = t.p[1] - t.p[0], e2 = t.p[2] - t.p[0];
    const glm::dvec2 d1 = t.uv[1] - t.uv[0], d2 = t.uv[2] - t.uv[0];
    const double det = d1.x * d2.y - d2.x * d1.y;           // v down
    const glm::dvec3 dPdu = (e1 * d2.y - e2 * d1.y) / det;  // Lengyel's solve for dP/du
    const int o = det < 0.0 ? 1 : -1;                       // preserving for v up
    if (orientation != 0 && o != orientation) return glm::dvec4(0.0);
    orientation = o;
    const glm::dvec3 a = project(t.p[(k + 2) % 3] - t.p[k]), b = project(t.p[(k + 1) % 3] - t.p[k]);
    sum += std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0)) * project(dPdu);
  }
  return glm::dvec4(glm::normalize(sum), double(orientation));
}

}  // namespace shadelab::test
