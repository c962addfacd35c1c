#include <shadelab/render/cpu/bvh.h>

#include <shadelab/core/error.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace shadelab::render::cpu {

namespace {

constexpr int kBins = 16;
constexpr std::uint32_t kLeafSize = 4;     // split larger nodes when the SAH finds a better cut
constexpr std::uint32_t kMaxLeafSize = 8;  // split larger nodes even when it does not
constexpr int kMaxDepth = 60;              // traversal stacks hold 64 entries

struct Box {
  glm::vec3 lo{std::numeric_limits<float>::max()};
  glm::vec3 hi{-std::numeric_limits<float>::max()};
  void extend(glm::vec3 p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void extend(const Box& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  float halfArea() const {
    if (lo.x > hi.x) return 0.0f;
    const glm::vec3 e = hi - lo;
    return e.x * e.y + e.y * e.z + e.z * e.x;
  }
};

struct BuildItem {
  Box box;
  glm::vec3 centroid;
  std::uint32_t triangle;
};

// Slab test (Kay & Kajiya 1986): the entry distance of the ray into the box if it enters it
// before tMax. invDir has no infinities (see traverse), so no 0 * inf NaN arises.
inline bool hitsBox(glm::vec3 lo, glm::vec3 hi, glm::vec3 origin, glm::vec3 invDir, float tMax, float& tEntry) {
  const glm::vec3 ta = (lo - origin) * invDir;
  const glm::vec3 tb = (hi - origin) * invDir;
  const glm::vec3 tNear = glm::min(ta, tb), tFar = glm::max(ta, tb);
  const float t0 = std::max(std::max(tNear.x, tNear.y), std::max(tNear.z, 0.0f));
  const float t1 = std::min(std::min(tFar.x, tFar.y), std::min(tFar.z, tMax));
  tEntry = t0;
  return t0 <= t1;
}

// The best binned SAH cut over the three axes of items [first, first + count): the axis and
// the bin after which to cut, and its cost halfArea(L) nL + halfArea(R) nR; axis -1 when
// every axis' centroids coincide.
struct SahCut {
  float cost = std::numeric_limits<float>::max();
  int axis = -1, bin = 0;
};
SahCut bestSahCut(const std::vector<BuildItem>& items, std::uint32_t first, std::uint32_t count, const Box& centroids) {
  SahCut best;
  for (int axis = 0; axis < 3; ++axis) {
    const float lo = centroids.lo[axis], extent = centroids.hi[axis] - lo;
    if (!(extent > 0.0f)) continue;
    std::array<Box, kBins> binBox;
    std::array<std::uint32_t, kBins> binCount{};
    const float scale = float(kBins) / extent;
    for (std::uint32_t i = first; i < first + count; ++i) {
      const int b = std::min(kBins - 1, int((items[i].centroid[axis] - lo) * scale));
      binBox[std::size_t(b)].extend(items[i].box);
      ++binCount[std::size_t(b)];
    }
    std::array<float, kBins> rightCost{};
    Box right;
    std::uint32_t rightCount = 0;
    for (int b = kBins - 1; b > 0; --b) {
      right.extend(binBox[std::size_t(b)]);
      rightCount += binCount[std::size_t(b)];
      rightCost[std::size_t(b)] = right.halfArea() * float(rightCount);
    }
    Box left;
    std::uint32_t leftCount = 0;
    for (int b = 0; b < kBins - 1; ++b) {
      left.extend(binBox[std::size_t(b)]);
      leftCount += binCount[std::size_t(b)];
      if (leftCount == 0 || leftCount == count) continue;
      const float cost = left.halfArea() * float(leftCount) + rightCost[std::size_t(b + 1)];
      if (cost < best.cost) best = {cost, axis, b};
    }
  }
  return best;
}

}  // namespace

TriangleHit intersectTriangle(glm::vec3 origin, glm::vec3 dir, glm::vec3 v0, glm::vec3 e1, glm::vec3 e2, float tMax) {
  TriangleHit h;
  const glm::vec3 pvec = glm::cross(dir, e2);
  const float det = glm::dot(e1, pvec);
  if (det == 0.0f || !std::isfinite(det)) return h;
  const float invDet = 1.0f / det;
  const glm::vec3 tvec = origin - v0;
  const float u = glm::dot(tvec, pvec) * invDet;
  if (u < 0.0f || u > 1.0f) return h;
  const glm::vec3 qvec = glm::cross(tvec, e1);
  const float v = glm::dot(dir, qvec) * invDet;
  if (v < 0.0f || u + v > 1.0f) return h;
  const float t = glm::dot(e2, qvec) * invDet;
  if (!(t > 0.0f && t < tMax)) return h;
  h.hit = true;
  h.t = t;
  h.u = u;
  h.v = v;
  return h;
}

Bvh::Bvh(const std::vector<glm::vec3>& vertices) {
  SHADELAB_ASSERT(vertices.size() % 3 == 0, "cpu::Bvh::Bvh(): vertex count not divisible by 3");
  SHADELAB_ASSERT(vertices.size() / 3 < std::numeric_limits<std::uint32_t>::max(),
                  "cpu::Bvh::Bvh(): more than 2^32 - 1 triangles");
  const std::uint32_t n = std::uint32_t(vertices.size() / 3);
  std::vector<BuildItem> items(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    BuildItem& it = items[i];
    for (int k = 0; k < 3; ++k) it.box.extend(vertices[3 * std::size_t(i) + std::size_t(k)]);
    it.centroid = 0.5f * (it.box.lo + it.box.hi);
    it.triangle = i;
  }
  m_nodes.reserve(n > 0 ? 2 * std::size_t(n) : 1);
  m_nodes.push_back(Node{});

  struct Task {
    std::uint32_t node, first, count;
    int depth;
  };
  std::vector<Task> tasks = {{0, 0, n, 0}};
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    Box bounds, centroids;
    for (std::uint32_t i = task.first; i < task.first + task.count; ++i) {
      bounds.extend(items[i].box);
      centroids.extend(items[i].centroid);
    }
    Node& node = m_nodes[task.node];
    node.lo = bounds.lo;
    node.hi = bounds.hi;
    node.first = task.first;
    node.count = task.count;
    if (task.count <= kLeafSize || task.depth >= kMaxDepth) continue;

    const SahCut cut = bestSahCut(items, task.first, task.count, centroids);
    // A leaf costs a triangle test per triangle, a split a box test (about as dear) plus
    // its children's expected tests.
    const float leafCost = bounds.halfArea() * float(task.count);
    const float splitCost = bounds.halfArea() + cut.cost;
    if (task.count <= kMaxLeafSize && (cut.axis < 0 || splitCost >= leafCost)) continue;

    std::uint32_t mid;
    if (cut.axis >= 0) {
      const float lo = centroids.lo[cut.axis];
      const float scale = float(kBins) / (centroids.hi[cut.axis] - lo);
      auto* split =
          std::partition(items.data() + task.first, items.data() + task.first + task.count, [&](const BuildItem& it) {
            return std::min(kBins - 1, int((it.centroid[cut.axis] - lo) * scale)) <= cut.bin;
          });
      mid = std::uint32_t(split - items.data());
    } else {
      mid = task.first + task.count / 2;  // coincident centroids: halve, so leaves stay small
    }
    const std::uint32_t leftIndex = std::uint32_t(m_nodes.size());
    m_nodes.push_back(Node{});
    m_nodes.push_back(Node{});
    Node& parent = m_nodes[task.node];  // push_back may have moved it
    parent.first = leftIndex;
    parent.count = 0;
    tasks.push_back({leftIndex, task.first, mid - task.first, task.depth + 1});
    tasks.push_back({leftIndex + 1, mid, task.first + task.count - mid, task.depth + 1});
  }

  m_triangles.resize(n);
  m_position.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t t = items[i].triangle;
    const glm::vec3 a = vertices[3 * std::size_t(t)];
    m_triangles[i] = {a, vertices[3 * std::size_t(t) + 1] - a, vertices[3 * std::size_t(t) + 2] - a, t};
    m_position[t] = i;
  }
}

float Bvh::extent() const { return m_nodes.empty() ? 0.0f : glm::length(m_nodes[0].hi - m_nodes[0].lo); }

Bvh Bvh::fromScene(const scene::PreparedScene& scene) {
  std::vector<glm::vec3> vertices;
  vertices.reserve(scene.triangleCount() * 3);
  for (const scene::DrawItem& item : scene.items) {
    const geometry::Mesh& m = *item.mesh;
    std::vector<glm::vec3> world(m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i)
      world[i] = glm::vec3(item.worldFromObject * glm::vec4(m.positions[i], 1.0f));
    for (std::uint32_t index : m.indices) vertices.push_back(world[index]);
  }
  return Bvh(vertices);
}

glm::vec3 Bvh::vertex(std::uint32_t triangle, int k) const {
  SHADELAB_ASSERT(triangle < m_position.size() && k >= 0 && k < 3, "cpu::Bvh::vertex(): index out of range");
  const Triangle& t = m_triangles[m_position[triangle]];
  return k == 0 ? t.v0 : k == 1 ? t.v0 + t.e1 : t.v0 + t.e2;
}

template <bool AnyHit>
std::optional<BvhHit> Bvh::traverse(glm::vec3 origin, glm::vec3 dir, float tMax) const {
  if (m_triangles.empty()) return std::nullopt;
  // A zero component becomes a tiny one of the same sign: 1/dir stays finite, and the slabs
  // of that axis still bound the ray (to within 1e-30 of parallel).
  glm::vec3 invDir;
  for (int a = 0; a < 3; ++a) invDir[a] = 1.0f / (dir[a] != 0.0f ? dir[a] : std::copysign(1e-30f, dir[a]));
  std::optional<BvhHit> best;
  float tBest = tMax;
  struct Entry {
    std::uint32_t node;
    float t;  // where the ray enters its box
  };
  std::array<Entry, 64> stack;
  int top = 0;
  float tRoot = 0.0f;
  if (!hitsBox(m_nodes[0].lo, m_nodes[0].hi, origin, invDir, tBest, tRoot)) return std::nullopt;
  stack[std::size_t(top++)] = {0, tRoot};
  while (top > 0) {
    const Entry e = stack[std::size_t(--top)];
    if (e.t > tBest) continue;  // a nearer hit was found meanwhile
    const Node& node = m_nodes[e.node];
    if (node.count > 0) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Triangle& t = m_triangles[i];
        const TriangleHit h = intersectTriangle(origin, dir, t.v0, t.e1, t.e2, tBest);
        if (!h.hit) continue;
        best = BvhHit{h.t, t.index, h.u, h.v};
        if (AnyHit) return best;
        tBest = h.t;
      }
      continue;
    }
    // Visit the nearer child first: push it last.
    const Node& left = m_nodes[node.first];
    const Node& right = m_nodes[node.first + 1];
    float tLeft = 0.0f, tRight = 0.0f;
    const bool hitLeft = hitsBox(left.lo, left.hi, origin, invDir, tBest, tLeft);
    const bool hitRight = hitsBox(right.lo, right.hi, origin, invDir, tBest, tRight);
    if (hitLeft && hitRight) {
      const bool leftFirst = tLeft <= tRight;
      stack[std::size_t(top++)] = leftFirst ? Entry{node.first + 1, tRight} : Entry{node.first, tLeft};
      stack[std::size_t(top++)] = leftFirst ? Entry{node.first, tLeft} : Entry{node.first + 1, tRight};
    } else if (hitLeft) {
      stack[std::size_t(top++)] = {node.first, tLeft};
    } else if (hitRight) {
      stack[std::size_t(top++)] = {node.first + 1, tRight};
    }
  }
  return best;
}

bool Bvh::occluded(glm::vec3 origin, glm::vec3 dir, float tMax) const {
  return traverse<true>(origin, dir, tMax).has_value();
}

std::optional<BvhHit> Bvh::intersect(glm::vec3 origin, glm::vec3 dir, float tMax) const {
  return traverse<false>(origin, dir, tMax);
}

}  // namespace shadelab::render::cpu
