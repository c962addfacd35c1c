#include <shadelab/geometry/mesh.h>

#include <glm/common.hpp>

namespace shadelab::geometry {

std::size_t Mesh::byteSize() const {
  return positions.size() * sizeof(glm::vec3) + normals.size() * sizeof(glm::vec3) +
         tangents.size() * sizeof(glm::vec4) + uvs.size() * sizeof(glm::vec2) + indices.size() * sizeof(std::uint32_t);
}

void Bounds::extend(glm::vec3 p) {
  min = glm::min(min, p);
  max = glm::max(max, p);
}

void Bounds::extend(const Bounds& b) {
  if (b.empty()) return;
  extend(b.min);
  extend(b.max);
}

Bounds computeBounds(const Mesh& mesh) {
  Bounds b;
  for (const glm::vec3& p : mesh.positions) b.extend(p);
  return b;
}

}  // namespace shadelab::geometry
