#include <shadelab/geometry/subdivision.h>

#include <shadelab/core/error.h>
#include <shadelab/geometry/normals.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <numbers>
#include <unordered_map>

namespace shadelab::geometry {

namespace {

void checkIndices(const Mesh& mesh, const char* what) {
  SHADELAB_ASSERT(mesh.indices.size() % 3 == 0, what);
  for (std::uint32_t i : mesh.indices) SHADELAB_ASSERT(i < mesh.positions.size(), what);
}

std::uint64_t edgeKey(std::uint32_t a, std::uint32_t b) {
  return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
}

// Per undirected edge: its triangles' opposite corners (the first two) and how many there are.
struct EdgeInfo {
  std::uint32_t opposite[2] = {0, 0};
  int triangles = 0;
  std::uint32_t point = 0;  // the edge point's index in the subdivided mesh
};

using EdgeMap = std::unordered_map<std::uint64_t, EdgeInfo>;

EdgeMap edgesOf(const Mesh& mesh) {
  EdgeMap edges;
  edges.reserve(mesh.indices.size());
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = mesh.indices[3 * t + std::size_t(k)], b = mesh.indices[3 * t + std::size_t((k + 1) % 3)];
      EdgeInfo& e = edges[edgeKey(a, b)];
      if (e.triangles < 2) e.opposite[e.triangles] = mesh.indices[3 * t + std::size_t((k + 2) % 3)];
      ++e.triangles;
    }
  return edges;
}

// Per vertex: its neighbours and the other ends of its boundary (or non-manifold) edges.
struct Neighbourhood {
  std::vector<std::vector<std::uint32_t>> neighbours;
  std::vector<std::vector<std::uint32_t>> boundary;
};

Neighbourhood neighbourhoodOf(const Mesh& mesh, const EdgeMap& edges) {
  Neighbourhood n;
  n.neighbours.resize(mesh.positions.size());
  n.boundary.resize(mesh.positions.size());
  for (const auto& [key, e] : edges) {
    const auto a = std::uint32_t(key >> 32), b = std::uint32_t(key & 0xffffffffu);
    n.neighbours[a].push_back(b);
    n.neighbours[b].push_back(a);
    if (e.triangles != 2) {
      n.boundary[a].push_back(b);
      n.boundary[b].push_back(a);
    }
  }
  return n;
}

double loopBeta(std::size_t valence) {
  const double n = double(valence);
  const double c = 3.0 / 8.0 + std::cos(2.0 * std::numbers::pi / n) / 4.0;
  return (5.0 / 8.0 - c * c) / n;
}

glm::dvec3 sumOf(const Mesh& mesh, const std::vector<std::uint32_t>& vertices) {
  glm::dvec3 s(0.0);
  for (std::uint32_t v : vertices) s += glm::dvec3(mesh.positions[v]);
  return s;
}

}  // namespace

Mesh weldPositions(const Mesh& mesh) {
  checkIndices(mesh, "geometry::weldPositions(): 3 in-range indices per triangle");
  Mesh out;
  std::map<std::array<std::uint32_t, 3>, std::uint32_t> index;
  std::vector<std::uint32_t> remap(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    glm::vec3 p = mesh.positions[i] + glm::vec3(0.0f);  // -0 as +0
    std::array<std::uint32_t, 3> bits{};
    std::memcpy(bits.data(), &p, sizeof p);
    const auto [it, added] = index.emplace(bits, std::uint32_t(out.positions.size()));
    if (added) out.positions.push_back(p);
    remap[i] = it->second;
  }
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const std::uint32_t a = remap[mesh.indices[3 * t]], b = remap[mesh.indices[3 * t + 1]],
                        c = remap[mesh.indices[3 * t + 2]];
    if (a == b || b == c || c == a) continue;
    out.indices.insert(out.indices.end(), {a, b, c});
  }
  return out;
}

Mesh loopSubdivide(const Mesh& mesh) {
  checkIndices(mesh, "geometry::loopSubdivide(): 3 in-range indices per triangle");
  EdgeMap edges = edgesOf(mesh);
  const Neighbourhood hood = neighbourhoodOf(mesh, edges);
  Mesh out;
  out.positions.reserve(mesh.positions.size() + edges.size());
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const glm::dvec3 p(mesh.positions[v]);
    glm::dvec3 q = p;
    if (hood.boundary[v].size() == 2) {
      q = 0.75 * p + 0.125 * sumOf(mesh, hood.boundary[v]);
    } else if (hood.boundary[v].empty() && !hood.neighbours[v].empty()) {
      const double beta = loopBeta(hood.neighbours[v].size());
      q = (1.0 - double(hood.neighbours[v].size()) * beta) * p + beta * sumOf(mesh, hood.neighbours[v]);
    }
    out.positions.push_back(glm::vec3(q));
  }
  for (auto& [key, e] : edges) {
    const glm::dvec3 a(mesh.positions[key >> 32]), b(mesh.positions[key & 0xffffffffu]);
    const glm::dvec3 q = e.triangles == 2 ? 0.375 * (a + b) + 0.125 * (glm::dvec3(mesh.positions[e.opposite[0]]) +
                                                                       glm::dvec3(mesh.positions[e.opposite[1]]))
                                          : 0.5 * (a + b);
    e.point = std::uint32_t(out.positions.size());
    out.positions.push_back(glm::vec3(q));
  }
  out.indices.reserve(4 * mesh.indices.size());
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const std::uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1], c = mesh.indices[3 * t + 2];
    const std::uint32_t ab = edges.at(edgeKey(a, b)).point, bc = edges.at(edgeKey(b, c)).point,
                        ca = edges.at(edgeKey(c, a)).point;
    out.indices.insert(out.indices.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
  }
  return out;
}

LoopLimit loopLimit(const Mesh& mesh) {
  checkIndices(mesh, "geometry::loopLimit(): 3 in-range indices per triangle");
  const EdgeMap edges = edgesOf(mesh);
  const Neighbourhood hood = neighbourhoodOf(mesh, edges);
  const std::size_t n = mesh.positions.size();
  // The fallback normals, and each vertex's fan: for triangle (v, a, b), a -> b runs
  // counter-clockwise around v seen from the front.
  Mesh angle;
  angle.positions = mesh.positions;
  angle.indices = mesh.indices;
  generateVertexNormals(angle, NormalWeighting::Angle);
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> fan(n);
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k)
      fan[mesh.indices[3 * t + std::size_t(k)]].emplace_back(mesh.indices[3 * t + std::size_t((k + 1) % 3)],
                                                             mesh.indices[3 * t + std::size_t((k + 2) % 3)]);
  LoopLimit out;
  out.positions.resize(n);
  out.normals.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    const glm::dvec3 p(mesh.positions[v]);
    glm::dvec3 q = p;
    const std::size_t valence = hood.neighbours[v].size();
    const bool interior = hood.boundary[v].empty() && valence >= 3;
    if (hood.boundary[v].size() == 2) {
      q = (4.0 * p + sumOf(mesh, hood.boundary[v])) / 6.0;
    } else if (interior) {
      const double omega = 3.0 / (8.0 * loopBeta(valence));
      q = (omega * p + sumOf(mesh, hood.neighbours[v])) / (omega + double(valence));
    }
    out.positions[v] = glm::vec3(q);
    out.normals[v] = angle.normals[v];
    if (!interior || fan[v].size() != valence) continue;
    // Order the ring by following a -> b from the first triangle round to itself.
    std::vector<std::uint32_t> ring{fan[v][0].first};
    bool closed = false;
    while (ring.size() <= valence) {
      const std::uint32_t at = ring.back();
      const auto next = std::find_if(fan[v].begin(), fan[v].end(), [&](const auto& e) { return e.first == at; });
      if (next == fan[v].end()) break;
      if (next->second == ring.front()) {
        closed = true;
        break;
      }
      ring.push_back(next->second);
    }
    if (!closed || ring.size() != valence) continue;
    glm::dvec3 t1(0.0), t2(0.0);
    for (std::size_t i = 0; i < valence; ++i) {
      const double phi = 2.0 * std::numbers::pi * double(i) / double(valence);
      t1 += std::cos(phi) * glm::dvec3(mesh.positions[ring[i]]);
      t2 += std::sin(phi) * glm::dvec3(mesh.positions[ring[i]]);
    }
    const glm::dvec3 normal = glm::cross(t1, t2);
    const double length = glm::length(normal);
    if (!(length > 0.0) || !std::isfinite(length)) continue;
    out.normals[v] = glm::vec3(normal / length);
  }
  return out;
}

}  // namespace shadelab::geometry
