#include <shadelab/import/model.h>

#include <shadelab/core/error.h>
#include <shadelab/geometry/mikktspace.h>
#include <shadelab/geometry/normals.h>
#include <shadelab/geometry/tangents.h>
#include <shadelab/import/budget.h>
#include <shadelab/import/gltf.h>
#include <shadelab/import/obj.h>
#include <shadelab/import/off.h>
#include <shadelab/import/paths.h>
#include <shadelab/import/ply.h>
#include <shadelab/import/stl.h>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace shadelab::import {

namespace fs = std::filesystem;

glm::mat3 TextureTransform::matrix() const {
  // KHR_texture_transform README: translation * rotation * scale, with the rotation matrix
  // (cos r, sin r; -sin r, cos r) written row by row there (column-major here).
  const float c = std::cos(rotation), s = std::sin(rotation);
  const glm::mat3 t(1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, offset.x, offset.y, 1.0f);
  const glm::mat3 r(c, -s, 0.0f, s, c, 0.0f, 0.0f, 0.0f, 1.0f);
  const glm::mat3 sc(scale.x, 0.0f, 0.0f, 0.0f, scale.y, 0.0f, 0.0f, 0.0f, 1.0f);
  return t * r * sc;
}

float roughnessFromShininess(float n) { return std::sqrt(std::sqrt(2.0f / (std::max(n, 0.0f) + 2.0f))); }

float shininessFromRoughness(float r) {
  const float alpha = std::max(r, 0.01f) * std::max(r, 0.01f);
  return std::max(2.0f / (alpha * alpha) - 2.0f, 0.0f);
}

namespace {

// The bytes of a mesh's arrays beside geometry::Mesh's: the second UV set and the colours.
std::size_t extraBytes(const ImportedMesh& m) {
  return m.uvs1.size() * sizeof(glm::vec2) + m.colors.size() * sizeof(glm::vec4);
}

}  // namespace

std::size_t ImportedModel::triangleCount() const {
  std::size_t n = 0;
  for (const ImportedMesh& m : meshes) n += m.mesh.triangleCount();
  return n;
}

std::size_t ImportedModel::byteSize() const {
  std::size_t n = 0;
  for (const ImportedMesh& m : meshes) n += m.mesh.byteSize() + extraBytes(m);
  return n;
}

void addWarning(ImportedModel& model, std::string message) {
  if (std::find(model.warnings.begin(), model.warnings.end(), message) != model.warnings.end()) return;
  if (model.warnings.size() == kMaxWarnings) {
    model.warnings.push_back("further warnings suppressed");
    return;
  }
  if (model.warnings.size() > kMaxWarnings) return;
  model.warnings.push_back(std::move(message));
}

namespace {

// Every corner its own vertex (positions, normals, tangents, uvs, uvs1 and colours copied),
// as generateFaceNormals() does, so that uvs1 and colours follow the same layout.
void deindex(ImportedMesh& m) {
  geometry::Mesh& mesh = m.mesh;
  auto spread = [&](auto& array) {
    if (array.empty()) return;
    std::remove_reference_t<decltype(array)> out;
    out.reserve(mesh.indices.size());
    for (std::uint32_t i : mesh.indices) out.push_back(array[i]);
    array.swap(out);
  };
  spread(mesh.positions);
  spread(mesh.normals);
  spread(mesh.tangents);
  spread(mesh.uvs);
  spread(m.uvs1);
  spread(m.colors);
  for (std::size_t i = 0; i < mesh.indices.size(); ++i) mesh.indices[i] = std::uint32_t(i);
}

bool hasExtras(const ImportedMesh& m) { return !m.uvs1.empty() || !m.colors.empty(); }

void faceNormals(ImportedMesh& m) {
  if (hasExtras(m)) deindex(m);
  geometry::generateFaceNormals(m.mesh);
}

void vertexNormals(ImportedMesh& m, geometry::NormalWeighting w, float crease) {
  if (hasExtras(m)) {
    // generateVertexNormals() splits and appends vertices from positions and indices alone,
    // so running it on a copy whose uvs carry each vertex's index (in two 16-bit halves,
    // exact in float) gives every new vertex its origin, for uvs1 and the colours.
    geometry::Mesh copy;
    copy.positions = m.mesh.positions;
    copy.indices = m.mesh.indices;
    copy.uvs.resize(copy.positions.size());
    for (std::size_t v = 0; v < copy.uvs.size(); ++v) copy.uvs[v] = glm::vec2(float(v & 0xffffu), float(v >> 16));
    geometry::generateVertexNormals(copy, w, crease);
    const std::size_t vertices = m.mesh.positions.size();
    for (std::size_t v = vertices; v < copy.uvs.size(); ++v) {
      const std::size_t origin = std::size_t(copy.uvs[v].x) | (std::size_t(copy.uvs[v].y) << 16);
      if (m.uvs1.size() >= vertices) m.uvs1.push_back(m.uvs1[origin]);
      if (m.colors.size() >= vertices) m.colors.push_back(m.colors[origin]);
    }
  }
  geometry::generateVertexNormals(m.mesh, w, crease);
}

// The bytes a mesh will hold once every corner has its own vertex with a tangent.
std::uint64_t deindexedBytes(const ImportedMesh& m) {
  const std::uint64_t corners = m.mesh.indices.size();
  return corners *
         (sizeof(glm::vec3) * 2 + sizeof(glm::vec4) + sizeof(glm::vec2) + (m.uvs1.empty() ? 0 : sizeof(glm::vec2)) +
          (m.colors.empty() ? 0 : sizeof(glm::vec4)) + sizeof(std::uint32_t));
}

}  // namespace

void completeMesh(ImportedMesh& m, const ImportOptions& options, bool flatWhenMissing, bool tangentsFromUvs1,
                  Budget& budget) {
  using geometry::NormalWeighting;
  using scene::NormalMode;
  const std::string where = "mesh '" + m.name + "'";
  const bool haveNormals = m.mesh.normals.size() == m.mesh.positions.size();
  NormalMode mode = options.normals;
  if (mode == NormalMode::Analytic && !haveNormals) mode = flatWhenMissing ? NormalMode::Face : NormalMode::Angle;
  const std::size_t before = m.mesh.byteSize() + extraBytes(m);
  std::uint64_t charged = 0;  // bytes charged here beyond `before` already
  if (mode == NormalMode::Face) {
    // Charged before allocating: flat normals give every corner its own vertex.
    const std::uint64_t after = deindexedBytes(m);
    budget.chargeBytes(after > before ? after - before : 0, where + ": flat normals");
    faceNormals(m);
  } else if (mode != NormalMode::Analytic) {
    const NormalWeighting w = mode == NormalMode::Mean   ? NormalWeighting::Mean
                              : mode == NormalMode::Area ? NormalWeighting::Area
                                                         : NormalWeighting::Angle;
    vertexNormals(m, w, options.creaseAngle);
  }
  if (m.mesh.tangents.size() != m.mesh.positions.size()) {
    // MikkTSpace (glTF 2.0 3.7.2.1) on the UV set the normal map uses; vertices whose corners
    // get different tangents (mirrored UVs through shared vertices) are split, charged first.
    const bool onUvs1 = tangentsFromUvs1 && m.uvs1.size() == m.mesh.positions.size();
    const std::vector<glm::vec4> corners = geometry::mikkTSpaceCornerTangents(m.mesh, onUvs1 ? m.uvs1 : m.mesh.uvs);
    const std::size_t perVertex = sizeof(glm::vec3) * 2 + sizeof(glm::vec4) +
                                  (m.mesh.uvs.empty() ? 0 : sizeof(glm::vec2)) +
                                  (m.uvs1.empty() ? 0 : sizeof(glm::vec2)) + (m.colors.empty() ? 0 : sizeof(glm::vec4));
    const std::uint64_t split = std::uint64_t(geometry::extraVerticesFor(m.mesh, corners)) * perVertex;
    budget.chargeBytes(split, where + ": tangents");
    charged += split;
    const std::size_t vertices = m.mesh.positions.size();
    const std::vector<std::uint32_t> origin = geometry::applyCornerTangents(m.mesh, corners);
    if (m.uvs1.size() == vertices)
      for (std::size_t v = vertices; v < origin.size(); ++v) m.uvs1.push_back(m.uvs1[origin[v]]);
    if (m.colors.size() == vertices)
      for (std::size_t v = vertices; v < origin.size(); ++v) m.colors.push_back(m.colors[origin[v]]);
  }
  const std::size_t after = m.mesh.byteSize() + extraBytes(m);
  if (mode != NormalMode::Face && after > before + charged)
    budget.chargeBytes(after - before - charged, where + ": normals and tangents");
}

void finishModel(ImportedModel& model, const std::string& fileName) {
  model.bounds = geometry::Bounds{};
  for (const ImportedMesh& m : model.meshes)
    for (const glm::vec3& p : m.mesh.positions) model.bounds.extend(glm::vec3(m.worldFromObject * glm::vec4(p, 1.0f)));
  if (model.triangleCount() == 0) throw Error(fileName + ": the model has no triangles");
  const geometry::Bounds& b = model.bounds;
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(b.min[i]) || !std::isfinite(b.max[i]))
      throw Error(fileName + ": the transformed positions overflow the float range");
}

ImportedModel loadModel(const fs::path& file, const ImportOptions& options) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext != ".obj" && ext != ".gltf" && ext != ".glb" && ext != ".ply" && ext != ".stl" && ext != ".off")
    throw Error(file.string() + ": unknown model format '" + ext + "'; expected .obj, .gltf, .glb, .ply, .stl or .off");
  const std::string data = readFileLimited(file, options.limits.maxBytes);
  if (ext == ".obj") return parseObj(data, file, options);
  if (ext == ".ply") return parsePly(data, file, options);
  if (ext == ".stl") return parseStl(data, file, options);
  if (ext == ".off") return parseOff(data, file, options);
  return parseGltf(std::as_bytes(std::span(data.data(), data.size())), file, options);
}

}  // namespace shadelab::import
