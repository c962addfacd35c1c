#include <shadelab/geometry/mikktspace.h>

#include <shadelab/core/error.h>
#include <shadelab/geometry/exact_key.h>
#include <shadelab/geometry/tangents.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cfloat>
#include <cmath>
#include <tuple>
#include <unordered_map>

namespace shadelab::geometry {

namespace {

constexpr std::uint8_t kOrientPreserving = 1;
constexpr std::uint8_t kGroupWithAny = 2;  // no usable derivatives: joins any group
constexpr std::uint8_t kDegenerate = 4;    // two welded corners equal

// The reference's tests for zero: |x| > FLT_MIN.
bool notZero(float x) { return std::abs(x) > FLT_MIN; }
bool notZero(glm::vec3 v) { return notZero(v.x) || notZero(v.y) || notZero(v.z); }
glm::vec3 normalizedIfNotZero(glm::vec3 v) { return notZero(v) ? v * (1.0f / std::sqrt(glm::dot(v, v))) : v; }
glm::vec3 projected(glm::vec3 v, glm::vec3 n) { return normalizedIfNotZero(v - n * glm::dot(n, v)); }

// Step 1: one id per distinct (position, normal, uv) value. -0 and +0 compare equal, as
// floats do in the reference's comparison.
std::vector<std::uint32_t> weld(const Mesh& mesh, std::span<const glm::vec2> uvs) {
  using Key = ExactKey<8>;
  std::unordered_map<Key, std::uint32_t, Key::Hash> ids;
  ids.reserve(mesh.positions.size());
  std::vector<std::uint32_t> out(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::vec3 p = mesh.positions[i], n = mesh.normals[i];
    const glm::vec2 t = uvs[i];
    const Key k = Key::of({p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y});
    out[i] = ids.emplace(k, std::uint32_t(ids.size())).first->second;
  }
  return out;
}

struct Triangle {
  glm::vec3 os{0.0f}, ot{0.0f};  // normalized dP/du and dP/dv with the UV area's sign
  std::uint8_t flags = kGroupWithAny;
  std::int32_t neighbour[3] = {-1, -1, -1};  // across edge k (corner k to k + 1)
  std::int32_t group[3] = {-1, -1, -1};      // the group of corner k
};

struct Group {
  std::uint32_t vertex = 0;  // welded id
  bool orientPreserving = false;
  std::size_t first = 0, count = 0;  // its triangles in the members array
};

struct TangentSpace {
  glm::vec3 os{1.0f, 0.0f, 0.0f};  // the reference's initial value
  bool orientPreserving = false;
};

// Groups above this size skip the pairwise subgroup test (quadratic in the group): with the
// 180 degree threshold it only removes members whose projected derivatives are exactly
// opposite, and a hostile fan of a million triangles around one vertex must not cost 10^12.
constexpr std::size_t kMaxPairwiseGroup = 64;

}  // namespace

std::vector<glm::vec4> mikkTSpaceCornerTangents(const Mesh& mesh, std::span<const glm::vec2> uvs,
                                                UvConvention convention) {
  const std::size_t nv = mesh.positions.size();
  SHADELAB_ASSERT(mesh.normals.size() == nv, "geometry::mikkTSpaceCornerTangents(): needs one normal per position");
  SHADELAB_ASSERT(mesh.indices.size() % 3 == 0,
                  "geometry::mikkTSpaceCornerTangents(): index count not a multiple of 3");
  for (std::uint32_t i : mesh.indices)
    SHADELAB_ASSERT(i < nv, "geometry::mikkTSpaceCornerTangents(): index out of range");
  const std::size_t corners = mesh.indices.size();
  std::vector<glm::vec4> out(corners);
  if (uvs.size() != nv) {
    for (std::size_t c = 0; c < corners; ++c) out[c] = glm::vec4(anyPerpendicular(mesh.normals[mesh.indices[c]]), 1.0f);
    return out;
  }
  const float vSign = convention == UvConvention::VDown ? -1.0f : 1.0f;
  const std::vector<std::uint32_t> welded = weld(mesh, uvs);
  const std::size_t nt = corners / 3;
  auto w = [&](std::size_t t, int k) { return welded[mesh.indices[3 * t + std::size_t(k)]]; };

  // Steps 2 and 3: degenerate triangles, derivatives and orientation.
  std::vector<Triangle> tris(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    Triangle& tri = tris[t];
    if (w(t, 0) == w(t, 1) || w(t, 0) == w(t, 2) || w(t, 1) == w(t, 2)) {
      tri.flags |= kDegenerate;
      continue;
    }
    const std::uint32_t* idx = &mesh.indices[3 * t];
    const glm::vec3 d1 = mesh.positions[idx[1]] - mesh.positions[idx[0]];
    const glm::vec3 d2 = mesh.positions[idx[2]] - mesh.positions[idx[0]];
    const glm::vec2 t1(uvs[idx[0]].x, vSign * uvs[idx[0]].y), t2(uvs[idx[1]].x, vSign * uvs[idx[1]].y),
        t3(uvs[idx[2]].x, vSign * uvs[idx[2]].y);
    const glm::vec2 t21 = t2 - t1, t31 = t3 - t1;
    const float area = t21.x * t31.y - t21.y * t31.x;  // twice the signed UV area
    const glm::vec3 os = t31.y * d1 - t21.y * d2;
    const glm::vec3 ot = -t31.x * d1 + t21.x * d2;
    if (area > 0.0f) tri.flags |= kOrientPreserving;
    if (notZero(area)) {
      const float absArea = std::abs(area), lenOs = glm::length(os), lenOt = glm::length(ot);
      const float s = area > 0.0f ? 1.0f : -1.0f;
      if (notZero(lenOs)) tri.os = (s / lenOs) * os;
      if (notZero(lenOt)) tri.ot = (s / lenOt) * ot;
      if (notZero(lenOs / absArea) && notZero(lenOt / absArea)) tri.flags &= std::uint8_t(~kGroupWithAny);
    }
  }

  // Edge neighbours among the good triangles: an edge a -> b meets b -> a.
  struct Edge {
    std::uint32_t lo, hi, tri;
    std::uint8_t k;
  };
  std::vector<Edge> edges;
  edges.reserve(corners);
  for (std::size_t t = 0; t < nt; ++t) {
    if (tris[t].flags & kDegenerate) continue;
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = w(t, k), b = w(t, (k + 1) % 3);
      edges.push_back({std::min(a, b), std::max(a, b), std::uint32_t(t), std::uint8_t(k)});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return std::tie(x.lo, x.hi, x.tri, x.k) < std::tie(y.lo, y.hi, y.tri, y.k);
  });
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const Edge& e = edges[i];
    if (tris[e.tri].neighbour[e.k] >= 0) continue;
    const std::uint32_t a = w(e.tri, e.k);
    for (std::size_t j = i + 1; j < edges.size() && edges[j].lo == e.lo && edges[j].hi == e.hi; ++j) {
      const Edge& f = edges[j];
      if (tris[f.tri].neighbour[f.k] >= 0 || w(f.tri, f.k) == a) continue;  // taken, or the same direction
      tris[e.tri].neighbour[e.k] = std::int32_t(f.tri);
      tris[f.tri].neighbour[f.k] = std::int32_t(e.tri);
      break;
    }
  }

  // Step 4: groups. Each grows depth first from an unassigned corner of a good triangle,
  // through the two edges at the group's vertex, in the reference's order (left, then
  // right), which decides the orientation "group with any" triangles take.
  std::vector<Group> groups;
  std::vector<std::uint32_t> members;
  members.reserve(corners);
  std::vector<std::uint32_t> stack;
  auto cornerOf = [&](std::size_t t, std::uint32_t vertex) {
    return w(t, 0) == vertex ? 0 : w(t, 1) == vertex ? 1 : 2;
  };
  for (std::size_t f = 0; f < nt; ++f) {
    if (tris[f].flags & (kDegenerate | kGroupWithAny)) continue;
    for (int i = 0; i < 3; ++i) {
      if (tris[f].group[i] >= 0) continue;
      Group g;
      g.vertex = w(f, i);
      g.orientPreserving = (tris[f].flags & kOrientPreserving) != 0;
      g.first = members.size();
      const std::int32_t gi = std::int32_t(groups.size());
      tris[f].group[i] = gi;
      members.push_back(std::uint32_t(f));
      stack.clear();
      if (tris[f].neighbour[(i + 2) % 3] >= 0) stack.push_back(std::uint32_t(tris[f].neighbour[(i + 2) % 3]));
      if (tris[f].neighbour[i] >= 0) stack.push_back(std::uint32_t(tris[f].neighbour[i]));
      while (!stack.empty()) {
        const std::uint32_t t = stack.back();
        stack.pop_back();
        Triangle& tri = tris[t];
        const int k = cornerOf(t, g.vertex);
        if (tri.group[k] >= 0) continue;  // this group's already, or another's
        if ((tri.flags & kGroupWithAny) && tri.group[0] < 0 && tri.group[1] < 0 && tri.group[2] < 0) {
          tri.flags = std::uint8_t((tri.flags & ~kOrientPreserving) | (g.orientPreserving ? kOrientPreserving : 0));
        }
        if (((tri.flags & kOrientPreserving) != 0) != g.orientPreserving) continue;
        tri.group[k] = gi;
        members.push_back(t);
        if (tri.neighbour[(k + 2) % 3] >= 0) stack.push_back(std::uint32_t(tri.neighbour[(k + 2) % 3]));
        if (tri.neighbour[k] >= 0) stack.push_back(std::uint32_t(tri.neighbour[k]));
      }
      g.count = members.size() - g.first;
      groups.push_back(g);
    }
  }

  // Step 5: each group's tangent space, per subgroup of triangles whose projected
  // derivatives are not opposite (with the 180 degree threshold: nearly always all, which
  // is checked first so that the common case costs one evaluation a group).
  std::vector<TangentSpace> space(corners);
  std::vector<std::uint32_t> sub, order;
  std::vector<glm::vec3> os, ot;                 // the members' projected derivatives
  std::vector<std::uint32_t> subStart, subSize;  // the group's distinct subgroups in subPool
  std::vector<std::uint32_t> subPool;
  std::vector<glm::vec3> subTangent;
  for (const Group& g : groups) {
    const std::uint32_t* m = members.data() + g.first;
    const glm::vec3 n = mesh.normals[mesh.indices[3 * m[0] + std::size_t(cornerOf(m[0], g.vertex))]];
    os.resize(g.count);
    ot.resize(g.count);
    for (std::size_t a = 0; a < g.count; ++a) {
      os[a] = projected(tris[m[a]].os, n);
      ot[a] = projected(tris[m[a]].ot, n);
    }
    // The angle-weighted sum over `faces` (positions into m, in ascending triangle order).
    auto evaluate = [&](const std::uint32_t* faces, std::size_t count) {
      glm::vec3 sum(0.0f);
      for (std::size_t i = 0; i < count; ++i) {
        const std::uint32_t t = m[faces[i]];
        if (tris[t].flags & kGroupWithAny) continue;  // only valid triangles contribute
        const int k = cornerOf(t, g.vertex);
        const std::uint32_t* idx = &mesh.indices[3 * t];
        const glm::vec3 p0 = mesh.positions[idx[(k + 2) % 3]], p1 = mesh.positions[idx[k]],
                        p2 = mesh.positions[idx[(k + 1) % 3]];
        const glm::vec3 v1 = projected(p0 - p1, n), v2 = projected(p2 - p1, n);
        const float angle = std::acos(std::clamp(glm::dot(v1, v2), -1.0f, 1.0f));
        sum += angle * os[faces[i]];
      }
      return normalizedIfNotZero(sum);
    };
    auto joins = [&](std::size_t a, std::size_t b) {
      return a == b || ((tris[m[a]].flags | tris[m[b]].flags) & kGroupWithAny) != 0 ||
             (glm::dot(os[a], os[b]) > -1.0f && glm::dot(ot[a], ot[b]) > -1.0f);
    };
    // The members in ascending triangle order (the reference sorts each subgroup).
    order.resize(g.count);
    for (std::size_t a = 0; a < g.count; ++a) order[a] = std::uint32_t(a);
    std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) { return m[x] < m[y]; });
    bool oneSubgroup = true;
    if (g.count <= kMaxPairwiseGroup)
      for (std::size_t a = 0; a < g.count && oneSubgroup; ++a)
        for (std::size_t b = a + 1; b < g.count && oneSubgroup; ++b) oneSubgroup = joins(a, b);
    if (oneSubgroup) {
      const glm::vec3 tangent = evaluate(order.data(), g.count);
      for (std::size_t a = 0; a < g.count; ++a) {
        TangentSpace& s = space[3 * m[a] + std::size_t(cornerOf(m[a], g.vertex))];
        s.os = tangent;
        s.orientPreserving = g.orientPreserving;
      }
      continue;
    }
    subStart.clear();
    subSize.clear();
    subPool.clear();
    subTangent.clear();
    for (std::size_t a = 0; a < g.count; ++a) {
      sub.clear();
      for (std::uint32_t b : order)
        if (joins(a, b)) sub.push_back(b);
      std::size_t u = 0;
      while (u < subStart.size() &&
             !(subSize[u] == sub.size() && std::equal(sub.begin(), sub.end(), subPool.begin() + subStart[u])))
        ++u;
      if (u == subStart.size()) {
        subStart.push_back(std::uint32_t(subPool.size()));
        subSize.push_back(std::uint32_t(sub.size()));
        subPool.insert(subPool.end(), sub.begin(), sub.end());
        subTangent.push_back(evaluate(sub.data(), sub.size()));
      }
      TangentSpace& s = space[3 * m[a] + std::size_t(cornerOf(m[a], g.vertex))];
      s.os = subTangent[u];
      s.orientPreserving = g.orientPreserving;
    }
  }

  // Step 2's corners: the tangent space of the first good corner at the same welded vertex.
  std::unordered_map<std::uint32_t, std::size_t> firstGood;
  bool anyDegenerate = false;
  for (std::size_t t = 0; t < nt; ++t) anyDegenerate = anyDegenerate || (tris[t].flags & kDegenerate);
  if (anyDegenerate) {
    for (std::size_t t = 0; t < nt; ++t)
      if (!(tris[t].flags & kDegenerate))
        for (int k = 0; k < 3; ++k) firstGood.emplace(w(t, k), 3 * t + std::size_t(k));
    for (std::size_t t = 0; t < nt; ++t)
      if (tris[t].flags & kDegenerate)
        for (int k = 0; k < 3; ++k)
          if (const auto it = firstGood.find(w(t, k)); it != firstGood.end())
            space[3 * t + std::size_t(k)] = space[it->second];
  }

  for (std::size_t c = 0; c < corners; ++c)
    out[c] = orthonormalizeTangent(glm::vec4(space[c].os, space[c].orientPreserving ? 1.0f : -1.0f),
                                   mesh.normals[mesh.indices[c]]);
  return out;
}

namespace {

// Which vertex each corner ends up on: its own while the tangents agree, else a copy (one
// per distinct tangent of that vertex). `copies` receives each new vertex's source.
std::vector<std::uint32_t> planVertices(const Mesh& mesh, std::span<const glm::vec4> tangents,
                                        std::vector<std::uint32_t>& copies) {
  SHADELAB_ASSERT(tangents.size() == mesh.indices.size(), "geometry::applyCornerTangents(): one tangent per corner");
  const std::size_t nv = mesh.positions.size();
  std::vector<std::int64_t> firstCorner(nv, -1);
  std::unordered_map<std::uint32_t, std::vector<std::pair<std::size_t, std::uint32_t>>>
      extra;  // vertex -> (corner, copy)
  std::vector<std::uint32_t> vertexOf(mesh.indices.size());
  copies.clear();
  for (std::size_t c = 0; c < mesh.indices.size(); ++c) {
    const std::uint32_t v = mesh.indices[c];
    if (firstCorner[v] < 0 || tangents[std::size_t(firstCorner[v])] == tangents[c]) {
      if (firstCorner[v] < 0) firstCorner[v] = std::int64_t(c);
      vertexOf[c] = v;
      continue;
    }
    auto& list = extra[v];
    auto it = std::find_if(list.begin(), list.end(), [&](const auto& e) { return tangents[e.first] == tangents[c]; });
    if (it == list.end()) {
      list.emplace_back(c, std::uint32_t(nv + copies.size()));
      copies.push_back(v);
      it = list.end() - 1;
    }
    vertexOf[c] = it->second;
  }
  return vertexOf;
}

}  // namespace

std::size_t extraVerticesFor(const Mesh& mesh, std::span<const glm::vec4> cornerTangents) {
  std::vector<std::uint32_t> copies;
  planVertices(mesh, cornerTangents, copies);
  return copies.size();
}

std::vector<std::uint32_t> applyCornerTangents(Mesh& mesh, std::span<const glm::vec4> cornerTangents) {
  std::vector<std::uint32_t> copies;
  const std::vector<std::uint32_t> vertexOf = planVertices(mesh, cornerTangents, copies);
  const std::size_t nv = mesh.positions.size();
  std::vector<std::uint32_t> origin(nv + copies.size());
  for (std::size_t v = 0; v < nv; ++v) origin[v] = std::uint32_t(v);
  for (std::size_t i = 0; i < copies.size(); ++i) origin[nv + i] = copies[i];
  auto grow = [&](auto& attribute) {
    if (attribute.size() != nv) return;
    attribute.reserve(origin.size());
    for (std::size_t i = nv; i < origin.size(); ++i) attribute.push_back(attribute[origin[i]]);
  };
  grow(mesh.positions);
  grow(mesh.normals);
  grow(mesh.uvs);
  mesh.tangents.assign(origin.size(), glm::vec4(0.0f));
  for (std::size_t c = 0; c < mesh.indices.size(); ++c) {
    mesh.indices[c] = vertexOf[c];
    mesh.tangents[vertexOf[c]] = cornerTangents[c];
  }
  // A vertex no triangle uses keeps a valid tangent.
  for (std::size_t v = 0; v < origin.size(); ++v)
    if (mesh.tangents[v] == glm::vec4(0.0f)) mesh.tangents[v] = glm::vec4(anyPerpendicular(mesh.normals[v]), 1.0f);
  return origin;
}

}  // namespace shadelab::geometry
