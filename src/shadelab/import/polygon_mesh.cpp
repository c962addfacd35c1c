#include <shadelab/import/polygon_mesh.h>

#include <shadelab/core/error.h>

#include <glm/geometric.hpp>

#include <cmath>

namespace shadelab::import {

void appendFan(std::vector<std::uint32_t>& indices, std::span<const std::uint32_t> corners, Budget& budget,
               const std::string& where) {
  if (corners.size() < 3) return;
  const std::size_t triangles = corners.size() - 2;
  budget.chargeTriangles(triangles, where);
  budget.chargeBytes(3 * triangles * sizeof(std::uint32_t), where);
  for (std::size_t i = 1; i + 1 < corners.size(); ++i)
    indices.insert(indices.end(), {corners[0], corners[i], corners[i + 1]});
}

void normalizeFileNormals(ImportedMesh& mesh, ImportedModel& model, const std::string& where) {
  for (glm::vec3& n : mesh.mesh.normals) {
    const float len = glm::length(n);
    if (!(len > 0.0f) || !std::isfinite(len)) {
      addWarning(model, where + " has zero-length normals; normals are generated instead");
      mesh.mesh.normals.clear();
      return;
    }
    n /= len;
  }
  mesh.hadNormals = !mesh.mesh.normals.empty();
}

ImportedModel finishPolygonModel(ImportedModel model, ImportedMesh mesh, const ImportOptions& options, Budget& budget,
                                 const std::string& file) {
  if (!mesh.mesh.indices.empty()) {
    completeMesh(mesh, options, false, false, budget);
    model.meshes.push_back(std::move(mesh));
  }
  finishModel(model, file);
  return model;
}

}  // namespace shadelab::import
