#include <shadelab/geometry/tangents.h>

#include <shadelab/core/error.h>
#include <shadelab/geometry/normals.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

namespace shadelab::geometry {

glm::vec3 anyPerpendicular(glm::vec3 n) {
  // Gram-Schmidt of the axis least aligned with n: |axis - n (n . axis)|^2 >= 2/3, so the
  // division is well conditioned; +Y gives +X, +Z gives +X, +X gives +Y.
  const glm::vec3 a = glm::abs(n);
  const glm::vec3 axis = a.x <= a.y && a.x <= a.z ? glm::vec3(1, 0, 0)
                         : a.y <= a.z             ? glm::vec3(0, 1, 0)
                                                  : glm::vec3(0, 0, 1);
  return glm::normalize(axis - n * glm::dot(n, axis));
}

glm::vec4 orthonormalizeTangent(glm::vec4 t, glm::vec3 n) {
  const glm::vec3 txyz(t);
  const glm::vec3 v = txyz - n * glm::dot(n, txyz);
  const float len = glm::length(v);
  // Parallel to n within ~0.006 degrees: the direction is lost to rounding.
  if (!std::isfinite(len) || !(len > 1e-4f * glm::length(txyz))) {
    return glm::vec4(anyPerpendicular(n), 1.0f);
  }
  return glm::vec4(v / len, t.w < 0.0f ? -1.0f : 1.0f);
}

void generateTangents(Mesh& mesh) {
  const std::size_t n = mesh.positions.size();
  SHADELAB_ASSERT(mesh.normals.size() == n, "geometry::generateTangents(): needs one normal per position");
  SHADELAB_ASSERT(mesh.indices.size() % 3 == 0, "geometry::generateTangents(): index count not a multiple of 3");
  for (std::uint32_t i : mesh.indices) {
    SHADELAB_ASSERT(i < n, "geometry::generateTangents(): index out of range");
  }
  std::vector<glm::vec3> sSum(n, glm::vec3(0.0f));  // accumulated dP/du
  std::vector<glm::vec3> tSum(n, glm::vec3(0.0f));  // accumulated dP/dv
  if (mesh.uvs.size() == n) {
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
      const std::uint32_t* idx = &mesh.indices[3 * t];
      const glm::vec3 p[3] = {mesh.positions[idx[0]], mesh.positions[idx[1]], mesh.positions[idx[2]]};
      if (faceNormal(p[0], p[1], p[2]) == glm::vec3(0.0f)) continue;
      const glm::vec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
      const glm::vec2 d1 = mesh.uvs[idx[1]] - mesh.uvs[idx[0]];
      const glm::vec2 d2 = mesh.uvs[idx[2]] - mesh.uvs[idx[0]];
      // Lengyel's system [e1 e2] = [dP/du dP/dv] [d1 d2]; r is the UV determinant. Only the
      // directions are kept, so dividing by r reduces to its sign.
      const float r = d1.x * d2.y - d2.x * d1.y;
      if (!(std::abs(r) > 1e-6f * glm::length(d1) * glm::length(d2))) continue;
      const float sign = r < 0.0f ? -1.0f : 1.0f;
      const glm::vec3 s = glm::normalize(sign * (e1 * d2.y - e2 * d1.y));
      const glm::vec3 b = glm::normalize(sign * (e2 * d1.x - e1 * d2.x));
      for (int k = 0; k < 3; ++k) {
        const float angle = cornerAngle(p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
        sSum[idx[k]] += angle * s;
        tSum[idx[k]] += angle * b;
      }
    }
  }
  mesh.tangents.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    const glm::vec3 normal = mesh.normals[v];
    glm::vec4 t = orthonormalizeTangent(glm::vec4(sSum[v], 1.0f), normal);
    if (glm::dot(glm::cross(normal, glm::vec3(t)), tSum[v]) < 0.0f) t.w = -1.0f;
    mesh.tangents[v] = t;
  }
}

}  // namespace shadelab::geometry
