#include <shadelab/geometry/normals.h>

#include <shadelab/core/error.h>
#include <shadelab/core/work_count.h>
#include <shadelab/geometry/tangents.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numbers>
#include <numeric>
#include <vector>

namespace shadelab::geometry {
namespace {

// (b-a) x (c-a), or the zero vector when the triangle is degenerate: when |cross| is within
// the rounding error of computing it, 8 eps (|e1| |e2| + m (|e1| + |e2|)), the first term
// from the product itself, the second from positions of magnitude m being rounded to
// eps m. Below that the plane is noise, e.g. for a vertex at the rounded midpoint of two.
glm::vec3 faceCross(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
  const glm::vec3 e1 = b - a;
  const glm::vec3 e2 = c - a;
  const glm::vec3 cr = glm::cross(e1, e2);
  const float len = glm::length(cr);
  const glm::vec3 m = glm::max(glm::abs(a), glm::max(glm::abs(b), glm::abs(c)));
  const float l1 = glm::length(e1), l2 = glm::length(e2);
  const float tolerance =
      8.0f * std::numeric_limits<float>::epsilon() * (l1 * l2 + std::max({m.x, m.y, m.z}) * (l1 + l2));
  if (!std::isfinite(len) || !(len > tolerance)) return glm::vec3(0.0f);
  return cr;
}

void checkMesh(const Mesh& mesh, const char* what) {
  const std::size_t n = mesh.positions.size();
  SHADELAB_ASSERT(mesh.indices.size() % 3 == 0, what);
  SHADELAB_ASSERT(mesh.normals.empty() || mesh.normals.size() == n, what);
  SHADELAB_ASSERT(mesh.uvs.empty() || mesh.uvs.size() == n, what);
  SHADELAB_ASSERT(mesh.tangents.empty() || mesh.tangents.size() == n, what);
  for (std::uint32_t i : mesh.indices) SHADELAB_ASSERT(i < n, what);
}

// Per triangle: unit normal (zero if degenerate) and the weight vector each of its three
// corners adds to a vertex normal.
struct FaceWeights {
  std::vector<glm::vec3> normal;
  std::vector<glm::vec3> corner;  // 3 per triangle
};

FaceWeights faceWeights(const Mesh& mesh, NormalWeighting weighting) {
  const std::size_t triangles = mesh.triangleCount();
  FaceWeights f;
  f.normal.resize(triangles);
  f.corner.resize(3 * triangles);
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::uint32_t* idx = &mesh.indices[3 * t];
    const glm::vec3 p[3] = {mesh.positions[idx[0]], mesh.positions[idx[1]], mesh.positions[idx[2]]};
    const glm::vec3 cr = faceCross(p[0], p[1], p[2]);
    if (cr == glm::vec3(0.0f)) {
      f.normal[t] = glm::vec3(0.0f);
      for (int k = 0; k < 3; ++k) f.corner[3 * t + k] = glm::vec3(0.0f);
      continue;
    }
    const glm::vec3 n = glm::normalize(cr);
    f.normal[t] = n;
    for (int k = 0; k < 3; ++k) {
      glm::vec3 w;
      switch (weighting) {
        case NormalWeighting::Mean: w = n; break;
        // |cross| is twice the area; the common factor 2 drops out in the normalization.
        case NormalWeighting::Area: w = cr; break;
        case NormalWeighting::Angle: w = cornerAngle(p[k], p[(k + 1) % 3], p[(k + 2) % 3]) * n; break;
      }
      f.corner[3 * t + k] = w;
    }
  }
  return f;
}

glm::vec3 normalizeOrFallback(glm::vec3 v) {
  const float len = glm::length(v);
  return std::isfinite(len) && len > 0.0f ? v / len : kFallbackNormal;
}

// Weld groups: vertices with equal positions share a group id. Ids are dense (0..count-1)
// and numbered in order of first appearance, so arrays indexed by group are walked in about
// the order of the vertices (meshes are mostly coherent in index order).
struct Welding {
  std::vector<std::uint32_t> group;  // per vertex
  std::uint32_t count = 0;
};

Welding weldPositions(const std::vector<glm::vec3>& positions) {
  struct Key {
    glm::vec3 p;
    std::uint32_t vertex;
  };
  // -0 and +0 compare equal, so they weld.
  const auto less = [](const glm::vec3& p, const glm::vec3& q) {
    if (p.x != q.x) return p.x < q.x;
    if (p.y != q.y) return p.y < q.y;
    return p.z < q.z;
  };
  std::vector<Key> keys(positions.size());
  for (std::size_t v = 0; v < positions.size(); ++v) {
    keys[v] = {positions[v], static_cast<std::uint32_t>(v)};
  }
  // Ties broken by vertex index: the first key of each run is its smallest vertex.
  std::sort(keys.begin(), keys.end(), [&](const Key& a, const Key& b) {
    if (less(a.p, b.p)) return true;
    if (less(b.p, a.p)) return false;
    return a.vertex < b.vertex;
  });
  std::vector<std::uint32_t> representative(positions.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const bool newRun = i == 0 || less(keys[i - 1].p, keys[i].p);
    representative[keys[i].vertex] = newRun ? keys[i].vertex : representative[keys[i - 1].vertex];
  }
  Welding w;
  w.group.resize(positions.size());
  for (std::size_t v = 0; v < positions.size(); ++v) {
    const std::uint32_t r = representative[v];
    w.group[v] = r == v ? w.count++ : w.group[r];
  }
  return w;
}

// Compressed lists: the corners (3 * triangle + k) of each key, keys given per corner.
struct CornerLists {
  std::vector<std::uint32_t> start;  // key -> first entry; size keys + 1
  std::vector<std::uint32_t> corners;
};

template <typename KeyOf>
CornerLists cornerLists(std::size_t keys, std::size_t cornerCount, KeyOf keyOf) {
  CornerLists l;
  l.start.assign(keys + 1, 0);
  for (std::size_t c = 0; c < cornerCount; ++c) ++l.start[keyOf(c) + 1];
  std::partial_sum(l.start.begin(), l.start.end(), l.start.begin());
  l.corners.resize(cornerCount);
  std::vector<std::uint32_t> fill(l.start.begin(), l.start.end() - 1);
  for (std::size_t c = 0; c < cornerCount; ++c) {
    l.corners[fill[keyOf(c)]++] = static_cast<std::uint32_t>(c);
  }
  return l;
}

void reorthonormalizeTangents(Mesh& mesh) {
  if (mesh.tangents.size() != mesh.positions.size()) return;
  for (std::size_t v = 0; v < mesh.tangents.size(); ++v) {
    mesh.tangents[v] = orthonormalizeTangent(mesh.tangents[v], mesh.normals[v]);
  }
}

// The distinct normals of one fan (a welded position's faces, a vertex's corners) and a
// 32-bit value for each. A fan of at most kLinearFan corners is searched by comparison
// (the common case: a handful of faces per vertex); a larger one through this map, open
// addressing with linear probing sized to the fan (reset() per fan, O(fan)), so a fan of k
// corners costs O(k) either way and the memory stays that of the largest fan. -0 and +0 are
// one key, as they compare equal.
constexpr std::size_t kLinearFan = 16;

class NormalKeyMap {
 public:
  void reset(std::size_t entries) {
    std::size_t capacity = 16;
    while (capacity < 2 * entries) capacity *= 2;
    m_slots.assign(capacity, Slot{});
  }

  // The value of (id, n), `value` stored first when the key is new; second: it was new.
  std::pair<std::uint32_t, bool> insert(std::uint32_t id, glm::vec3 n, std::uint32_t value) {
    const std::array<std::uint32_t, 4> key = {id, bits(n.x), bits(n.y), bits(n.z)};
    std::uint64_t h = mix((std::uint64_t(key[0]) << 32 | key[1]) ^ mix(std::uint64_t(key[2]) << 32 | key[3]));
    const std::size_t mask = m_slots.size() - 1;
    for (std::size_t i = std::size_t(h) & mask;; i = (i + 1) & mask) {
      Slot& s = m_slots[i];
      if (!s.used) {
        s = {key, value, true};
        return {value, true};
      }
      if (s.key == key) return {s.value, false};
    }
  }

 private:
  struct Slot {
    std::array<std::uint32_t, 4> key{};
    std::uint32_t value = 0;
    bool used = false;
  };
  static std::uint32_t bits(float x) {
    std::uint32_t b;
    const float canonical = x + 0.0f;  // -0 + 0 = +0
    std::memcpy(&b, &canonical, sizeof b);
    return b;
  }
  static std::uint64_t mix(std::uint64_t x) {  // splitmix64's finalizer
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebull;
    return x ^ (x >> 31);
  }
  std::vector<Slot> m_slots;
};

// Weight sums in fixed point: integer addition is associative, so a sum over a set of faces
// is bit-identical however it is grouped (a tree node's subtotal or face by face), and
// corners whose contributing faces are the same set get the same normal exactly.
struct FixedSum {
  std::int64_t v[3] = {0, 0, 0};
  FixedSum& operator+=(const FixedSum& o) {
    for (int i = 0; i < 3; ++i) v[i] += o.v[i];
    return *this;
  }
};

// The creased sums of one welded position: for each of its distinct face normals a, the
// sum of the weights of the distinct normals b with dot(a, b) >= cosCrease (the very test
// of every corner against every other, made once per distinct normal). Up to kBruteForce
// normals pair by pair; above, through a k-d tree whose nodes hold their subtotal: a node
// that lies inside the crease cone (or outside it) by a margin is added (or skipped) whole,
// and only the normals near the cone's boundary are tested one by one. The normals around
// a vertex of a mesh form a closed curve on the sphere, which the boundary crosses a few
// times: O(log d) nodes per query instead of d.
class CreaseCone {
 public:
  static constexpr std::size_t kBruteForce = 16;
  static constexpr std::size_t kLeafSize = 8;
  static constexpr float kMargin = 1e-5f;  // well above the float error of the bounds' dots

  CreaseCone(const glm::vec3* normals, const FixedSum* weights, std::size_t count, float cosCrease)
      : m_normals(normals), m_weights(weights), m_count(count), m_cos(cosCrease) {
    if (count > kBruteForce) {
      m_order.resize(count);
      std::iota(m_order.begin(), m_order.end(), 0u);
      m_nodes.resize(1);
      build(0, 0, std::uint32_t(count));
    }
  }

  std::uint64_t buildWork() const { return m_buildWork; }

  FixedSum sumAround(glm::vec3 a, std::uint64_t& workUnits) const {
    FixedSum sum;
    if (m_count <= kBruteForce) {
      workUnits += m_count;
      for (std::size_t b = 0; b < m_count; ++b)
        if (glm::dot(a, m_normals[b]) >= m_cos) sum += m_weights[b];
      return sum;
    }
    std::uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& node = m_nodes[stack[--top]];
      ++workUnits;
      float lo = 0.0f, hi = 0.0f;  // the range of dot(a, x) over the node's box
      for (int i = 0; i < 3; ++i) {
        const float p = a[i] * node.lo[i], q = a[i] * node.hi[i];
        lo += std::min(p, q);
        hi += std::max(p, q);
      }
      if (hi + kMargin < m_cos) continue;
      if (lo - kMargin >= m_cos) {
        sum += node.sum;
        continue;
      }
      if (node.left == 0) {
        workUnits += node.end - node.begin;
        for (std::uint32_t i = node.begin; i < node.end; ++i) {
          const std::uint32_t b = m_order[i];
          if (glm::dot(a, m_normals[b]) >= m_cos) sum += m_weights[b];
        }
        continue;
      }
      stack[top++] = node.left;
      stack[top++] = node.left + 1;
    }
    return sum;
  }

 private:
  struct Node {
    glm::vec3 lo, hi;
    FixedSum sum;
    std::uint32_t begin = 0, end = 0;
    std::uint32_t left = 0;  // children at left and left + 1; 0: a leaf
  };

  // Fills node `index` with m_order[begin, end), split at the median of its box's longest
  // axis into two adjacent children down to kLeafSize; the depth is at most
  // log2(count / kLeafSize) + 1, well inside the query's stack.
  void build(std::uint32_t index, std::uint32_t begin, std::uint32_t end) {
    Node node;
    node.begin = begin;
    node.end = end;
    m_buildWork += end - begin;
    node.lo = node.hi = m_normals[m_order[begin]];
    for (std::uint32_t i = begin; i < end; ++i) {
      const glm::vec3 n = m_normals[m_order[i]];
      node.lo = glm::min(node.lo, n);
      node.hi = glm::max(node.hi, n);
      node.sum += m_weights[m_order[i]];
    }
    if (end - begin > kLeafSize) {
      const glm::vec3 extent = node.hi - node.lo;
      const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
      const std::uint32_t mid = begin + (end - begin) / 2;
      std::nth_element(m_order.begin() + begin, m_order.begin() + mid, m_order.begin() + end,
                       [&](std::uint32_t p, std::uint32_t q) { return m_normals[p][axis] < m_normals[q][axis]; });
      node.left = std::uint32_t(m_nodes.size());
      m_nodes.resize(m_nodes.size() + 2);
      m_nodes[index] = node;
      build(node.left, begin, mid);
      build(node.left + 1, mid, end);
      return;
    }
    m_nodes[index] = node;
  }

  const glm::vec3* m_normals;
  const FixedSum* m_weights;
  std::size_t m_count;
  float m_cos;
  std::vector<std::uint32_t> m_order;
  std::vector<Node> m_nodes;
  std::uint64_t m_buildWork = 0;
};

// Above this many distinct face normals at one position, the exact cone is given
// kWorkPerNormal units of work per normal before the octahedral cells take over.
constexpr std::uint32_t kExactFan = 4096;
constexpr std::uint64_t kWorkPerNormal = 128;
constexpr std::uint32_t kOctahedralCells = 64;  // per side: 4096 directions, about 2.8 degrees apart

// The cell of unit vector n in the octahedral map (Meyer et al. 2010, "On Floating-Point
// Normal Vectors"): the octahedron |x| + |y| + |z| = 1 unfolded onto a square.
std::uint32_t octahedralCell(glm::vec3 n) {
  const float l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  float u = n.x / l1, v = n.y / l1;
  if (n.z < 0.0f) {
    const float fu = (1.0f - std::abs(v)) * (u >= 0.0f ? 1.0f : -1.0f);
    const float fv = (1.0f - std::abs(u)) * (v >= 0.0f ? 1.0f : -1.0f);
    u = fu;
    v = fv;
  }
  const auto cell = [](float x) {
    return std::min(kOctahedralCells - 1, std::uint32_t(std::max(0.0f, (x + 1.0f) * 0.5f * float(kOctahedralCells))));
  };
  return cell(u) * kOctahedralCells + cell(v);
}

}  // namespace

float cornerAngle(glm::vec3 p, glm::vec3 q, glm::vec3 r) {
  const glm::vec3 e1 = q - p;
  const glm::vec3 e2 = r - p;
  return std::atan2(glm::length(glm::cross(e1, e2)), glm::dot(e1, e2));
}

glm::vec3 faceNormal(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
  const glm::vec3 cr = faceCross(a, b, c);
  return cr == glm::vec3(0.0f) ? cr : glm::normalize(cr);
}

glm::vec3 quadNormal(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
  const glm::vec3 sum = faceNormal(a, b, c) + faceNormal(a, c, d);
  const float len = glm::length(sum);
  // Opposite halves (a folded-over quad) cancel: no meaningful normal.
  return len > 1e-6f ? sum / len : glm::vec3(0.0f);
}

void generateFaceNormals(Mesh& mesh) {
  checkMesh(mesh,
            "geometry::generateFaceNormals(): inconsistent mesh (index count not a "
            "multiple of 3, index out of range, or attribute count != position count)");
  const std::size_t corners = mesh.indices.size();
  Mesh out;
  out.positions.resize(corners);
  out.normals.resize(corners);
  if (!mesh.uvs.empty()) out.uvs.resize(corners);
  if (!mesh.tangents.empty()) out.tangents.resize(corners);
  out.indices.resize(corners);
  for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
    const std::uint32_t* idx = &mesh.indices[3 * t];
    const glm::vec3 n = faceNormal(mesh.positions[idx[0]], mesh.positions[idx[1]], mesh.positions[idx[2]]);
    const glm::vec3 normal = n == glm::vec3(0.0f) ? kFallbackNormal : n;
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t c = 3 * t + k;
      out.positions[c] = mesh.positions[idx[k]];
      out.normals[c] = normal;
      if (!out.uvs.empty()) out.uvs[c] = mesh.uvs[idx[k]];
      if (!out.tangents.empty()) {
        out.tangents[c] = orthonormalizeTangent(mesh.tangents[idx[k]], normal);
      }
      out.indices[c] = static_cast<std::uint32_t>(c);
    }
  }
  mesh = std::move(out);
}

void generateVertexNormals(Mesh& mesh, NormalWeighting weighting, float creaseAngleDegrees) {
  checkMesh(mesh,
            "geometry::generateVertexNormals(): inconsistent mesh (index count not a "
            "multiple of 3, index out of range, or attribute count != position count)");
  for (const glm::vec3& p : mesh.positions) {
    SHADELAB_ASSERT(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z),
                    "geometry::generateVertexNormals(): positions must be finite");
  }
  SHADELAB_ASSERT(!std::isnan(creaseAngleDegrees), "geometry::generateVertexNormals(): crease angle is NaN");

  const std::size_t vertexCount = mesh.positions.size();
  const std::size_t cornerCount = mesh.indices.size();
  const FaceWeights faces = faceWeights(mesh, weighting);
  const Welding weld = weldPositions(mesh.positions);
  const auto groupOfCorner = [&](std::size_t c) { return weld.group[mesh.indices[c]]; };

  // Uncreased normal of every welded position: the sum over all its corners.
  std::vector<glm::vec3> groupSum(weld.count, glm::vec3(0.0f));
  for (std::size_t c = 0; c < cornerCount; ++c) groupSum[groupOfCorner(c)] += faces.corner[c];
  std::vector<glm::vec3> groupNormal(weld.count);
  for (std::uint32_t g = 0; g < weld.count; ++g) groupNormal[g] = normalizeOrFallback(groupSum[g]);

  mesh.normals.resize(vertexCount);
  if (creaseAngleDegrees >= 180.0f) {
    for (std::size_t v = 0; v < vertexCount; ++v) mesh.normals[v] = groupNormal[weld.group[v]];
    reorthonormalizeTangents(mesh);
    return;
  }

  // Creased: each corner sums only the faces around its position that lie within the crease
  // angle of its own face. Summing in the same order for every corner of a position makes
  // corners with the same set of contributing faces bit-identical, so equal normals are
  // recognized exactly below and a vertex is split only where the normals really differ.
  //
  // A position of at most kLinearFan corners (every ordinary mesh) tests each corner against
  // each other, summing in group order. A larger one (a vertex shared by 20,000 copies of
  // one quad, OBJ "f 1 2 3 4", cost every corner a test of every other: 5.4 s, quadratic)
  // first merges its corners per distinct face normal, since the faces a corner takes
  // depend only on its face's normal: each distinct normal asks once, through CreaseCone,
  // with the sums in fixed point (FixedSum) so that equal sets still give equal normals.
  const float cosCrease = std::cos(creaseAngleDegrees * std::numbers::pi_v<float> / 180.0f);
  const CornerLists byGroup = cornerLists(weld.count, cornerCount, groupOfCorner);
  std::vector<glm::vec3> cornerNormal(cornerCount);
  std::uint64_t workUnits = 0;
  NormalKeyMap classes;
  std::vector<glm::vec3> classNormal;  // of the current large fan
  std::vector<FixedSum> classWeight;
  std::vector<std::uint32_t> cornerClass;
  std::vector<glm::vec3> classResult;
  const auto toNormal = [](const FixedSum& sum, double unit) {
    return normalizeOrFallback(
        glm::vec3(float(double(sum.v[0]) * unit), float(double(sum.v[1]) * unit), float(double(sum.v[2]) * unit)));
  };
  for (std::uint32_t g = 0; g < weld.count; ++g) {
    const std::uint32_t begin = byGroup.start[g], end = byGroup.start[g + 1];
    const std::size_t fan = end - begin;
    if (fan <= kLinearFan) {
      workUnits += fan * fan;
      for (std::uint32_t i = begin; i < end; ++i) {
        const std::uint32_t c = byGroup.corners[i];
        const glm::vec3 own = faces.normal[c / 3];
        if (own == glm::vec3(0.0f)) continue;  // degenerate: its corners take any normal, below
        glm::vec3 sum(0.0f);
        for (std::uint32_t j = begin; j < end; ++j) {
          const std::uint32_t other = byGroup.corners[j];
          if (glm::dot(own, faces.normal[other / 3]) >= cosCrease) sum += faces.corner[other];
        }
        cornerNormal[c] = normalizeOrFallback(sum);
      }
      continue;
    }
    // The scale that keeps every sum of this position's weights below 2^62 in magnitude.
    double total = 0.0;
    for (std::uint32_t i = begin; i < end; ++i) {
      const glm::vec3 w = faces.corner[byGroup.corners[i]];
      total = std::max({total, std::abs(double(w.x)), std::abs(double(w.y)), std::abs(double(w.z))});
    }
    total *= double(fan);
    const double scale = total > 0.0 ? std::ldexp(1.0, 62 - std::max(std::ilogb(total) + 1, -900)) : 1.0;
    const double unit = 1.0 / scale;
    classes.reset(fan);
    classNormal.clear();
    classWeight.clear();
    cornerClass.assign(fan, 0);
    for (std::uint32_t i = begin; i < end; ++i) {
      const std::uint32_t c = byGroup.corners[i];
      const glm::vec3 n = faces.normal[c / 3];
      if (n == glm::vec3(0.0f)) continue;
      const auto [k, added] = classes.insert(g, n, std::uint32_t(classNormal.size()));
      if (added) {
        classNormal.push_back(n);
        classWeight.emplace_back();
      }
      cornerClass[i - begin] = k;
      const glm::vec3 w = faces.corner[c];
      for (int j = 0; j < 3; ++j) classWeight[k].v[j] += std::llround(double(w[j]) * scale);
    }
    workUnits += fan;
    const std::uint32_t count = std::uint32_t(classNormal.size());
    classResult.assign(count, glm::vec3(0.0f));
    const CreaseCone cone(classNormal.data(), classWeight.data(), count, cosCrease);
    std::uint64_t fanWork = cone.buildWork();
    const std::uint64_t limit = count > kExactFan ? std::uint64_t(kWorkPerNormal) * count : ~std::uint64_t(0);
    std::uint32_t k = 0;
    for (; k < count && fanWork <= limit; ++k) classResult[k] = toNormal(cone.sumAround(classNormal[k], fanWork), unit);
    workUnits += fanWork;
    if (k < count) {
      // Thousands of face directions in no coherent order around one position (hostile
      // input; a mesh's fan traces a curve): each normal asks a cone over the at most
      // kOctahedralCells^2 cells of the octahedral map instead, the faces of a cell summed
      // and tested as one at their mean direction, so the work stays bounded per corner.
      // Faces within about a cell (2.8 degrees) of the crease angle may then be taken or
      // left otherwise than the exact test would.
      std::vector<std::int32_t> cellOf(std::size_t(kOctahedralCells) * kOctahedralCells, -1);
      std::vector<glm::vec3> cellNormal;
      std::vector<FixedSum> cellWeight;
      for (std::uint32_t i = 0; i < count; ++i) {
        const std::uint32_t cell = octahedralCell(classNormal[i]);
        if (cellOf[cell] < 0) {
          cellOf[cell] = std::int32_t(cellNormal.size());
          cellNormal.emplace_back(0.0f);
          cellWeight.emplace_back();
        }
        cellNormal[std::size_t(cellOf[cell])] += classNormal[i];
        cellWeight[std::size_t(cellOf[cell])] += classWeight[i];
      }
      for (glm::vec3& n : cellNormal) n = normalizeOrFallback(n);
      const CreaseCone cells(cellNormal.data(), cellWeight.data(), cellNormal.size(), cosCrease);
      std::uint64_t cellWork = cells.buildWork() + count;
      for (std::uint32_t i = 0; i < count; ++i)
        classResult[i] = toNormal(cells.sumAround(classNormal[i], cellWork), unit);
      workUnits += cellWork;
    }
    for (std::uint32_t i = begin; i < end; ++i) {
      const std::uint32_t c = byGroup.corners[i];
      if (faces.normal[c / 3] != glm::vec3(0.0f)) cornerNormal[c] = classResult[cornerClass[i - begin]];
    }
  }

  // Split: a vertex keeps its index for the normal of its first non-degenerate corner; each
  // further distinct normal gets a copy of the vertex appended at the end (found through a
  // map from (vertex, normal), not by comparing with each copy so far). Corners of
  // degenerate triangles cover no pixels, so they stay on the vertex and never split it;
  // a vertex with no other corner takes the uncreased normal of its position.
  const CornerLists byVertex = cornerLists(vertexCount, cornerCount, [&](std::size_t c) { return mesh.indices[c]; });
  NormalKeyMap copyMap;
  std::vector<std::uint32_t> copies;  // v and its copies so far (small fans)
  for (std::size_t v = 0; v < vertexCount; ++v) {
    bool placed = false;
    const std::size_t fan = byVertex.start[v + 1] - byVertex.start[v];
    if (fan > kLinearFan) copyMap.reset(fan);
    copies.clear();
    for (std::uint32_t i = byVertex.start[v]; i < byVertex.start[v + 1]; ++i) {
      const std::uint32_t c = byVertex.corners[i];
      if (faces.normal[c / 3] == glm::vec3(0.0f)) continue;
      const glm::vec3 n = cornerNormal[c];
      const auto next = static_cast<std::uint32_t>(placed ? mesh.positions.size() : v);
      std::pair<std::uint32_t, bool> found{next, true};
      if (fan > kLinearFan) {
        found = copyMap.insert(static_cast<std::uint32_t>(v), n, next);
      } else {
        for (std::uint32_t k : copies)
          if (mesh.normals[k] == n) found = {k, false};
        workUnits += copies.size();
        if (found.second) copies.push_back(next);
      }
      const auto [k, added] = found;
      mesh.indices[c] = k;
      if (!added) continue;
      if (!placed) {
        mesh.normals[v] = n;
        placed = true;
        continue;
      }
      mesh.positions.push_back(mesh.positions[v]);
      mesh.normals.push_back(n);
      if (!mesh.uvs.empty()) mesh.uvs.push_back(mesh.uvs[v]);
      if (!mesh.tangents.empty()) mesh.tangents.push_back(mesh.tangents[v]);
    }
    if (!placed) mesh.normals[v] = groupNormal[weld.group[v]];
  }
  work::add(workUnits + cornerCount);
  reorthonormalizeTangents(mesh);
}

}  // namespace shadelab::geometry
