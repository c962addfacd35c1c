// An indexed triangle mesh: plain data, no GL. Triangles are counter-clockwise seen from
// the front (outside), so the outward face normal of (a, b, c) is (b-a) x (c-a).
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <vector>

namespace shadelab::geometry {

struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;      // unit length, one per position (may be empty)
  std::vector<glm::vec4> tangents;     // xyz unit tangent along +u, w = handedness (+-1); may be empty
  std::vector<glm::vec2> uvs;          // may be empty
  std::vector<std::uint32_t> indices;  // 3 per triangle

  std::size_t vertexCount() const { return positions.size(); }
  std::size_t triangleCount() const { return indices.size() / 3; }
  // Bytes held by the arrays (what the mesh costs in memory).
  std::size_t byteSize() const;
};

// Axis-aligned bounds of the positions; min > max when empty.
struct Bounds {
  glm::vec3 min{1e30f};
  glm::vec3 max{-1e30f};
  bool empty() const { return min.x > max.x; }
  glm::vec3 center() const { return 0.5f * (min + max); }
  glm::vec3 extent() const { return max - min; }
  void extend(glm::vec3 p);
  void extend(const Bounds& b);
};

Bounds computeBounds(const Mesh& mesh);

}  // namespace shadelab::geometry
