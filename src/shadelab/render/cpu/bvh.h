// A bounding volume hierarchy over world-space triangles, for shadow rays (exact shadows,
// filter "exact") and the lab's ray queries: binned SAH build, any-hit and closest-hit
// traversal. Triangles are two-sided. No GL, no threads.
#pragma once

#include <shadelab/scene/prepared_scene.h>

#include <glm/vec3.hpp>

#include <cstdint>
#include <optional>
#include <vector>

namespace shadelab::render::cpu {

struct TriangleHit {
  bool hit = false;
  float t = 0.0f;
  float u = 0.0f, v = 0.0f;  // barycentrics of the second and third vertex
};

// Moller & Trumbore 1997, "Fast, Minimum Storage Ray/Triangle Intersection": the hit of
// origin + t dir with triangle (v0, v0 + e1, v0 + e2) for 0 < t < tMax, either side; a
// ray in the triangle's plane and a degenerate triangle never hit.
TriangleHit intersectTriangle(glm::vec3 origin, glm::vec3 dir, glm::vec3 v0, glm::vec3 e1, glm::vec3 e2, float tMax);

struct BvhHit {
  float t = 0.0f;
  std::uint32_t triangle = 0;  // in input order
  float u = 0.0f, v = 0.0f;    // barycentrics of its second and third vertex
};

class Bvh {
 public:
  Bvh() = default;
  // `vertices`: three per triangle (a, b, c), world space. Triangles keep their input index.
  // Binned surface area heuristic (Wald 2007, "On fast Construction of SAH-based Bounding
  // Volume Hierarchies"): 16 bins per axis on the centroids. Nodes of at most 4 triangles
  // are leaves, of 5 to 8 when no cut pays; larger ones are cut (in half by index when
  // their centroids coincide). Nodes at depth 60 are leaves (traversal stacks hold 64).
  explicit Bvh(const std::vector<glm::vec3>& vertices);
  // Every draw item's triangles (their mesh indices), transformed by worldFromObject; the
  // triangle index counts through the items in scene order.
  static Bvh fromScene(const scene::PreparedScene& scene);

  // Whether any triangle is hit at 0 < t < tMax along origin + t dir (dir need not be
  // unit; t is in its units). The caller lifts origins off surfaces (offsetRayOrigin).
  bool occluded(glm::vec3 origin, glm::vec3 dir, float tMax) const;
  // The nearest hit with 0 < t < tMax.
  std::optional<BvhHit> intersect(glm::vec3 origin, glm::vec3 dir, float tMax) const;

  std::size_t triangleCount() const { return m_triangles.size(); }
  // The diagonal of the box around every triangle (0 when empty).
  float extent() const;
  std::size_t nodeCount() const { return m_nodes.size(); }
  // Corner k (0..2) of triangle `triangle` (input order).
  glm::vec3 vertex(std::uint32_t triangle, int k) const;

 private:
  struct Node {
    glm::vec3 lo;
    std::uint32_t first;  // inner: left child (the right is first + 1); leaf: first triangle
    glm::vec3 hi;
    std::uint32_t count;  // 0: inner node
  };
  struct Triangle {
    glm::vec3 v0, e1, e2;
    std::uint32_t index;  // input order
  };
  template <bool AnyHit>
  std::optional<BvhHit> traverse(glm::vec3 origin, glm::vec3 dir, float tMax) const;

  std::vector<Node> m_nodes;
  std::vector<Triangle> m_triangles;      // in leaf order
  std::vector<std::uint32_t> m_position;  // input index -> position in m_triangles
};

}  // namespace shadelab::render::cpu
