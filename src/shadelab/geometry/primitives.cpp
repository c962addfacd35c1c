#include <shadelab/geometry/primitives.h>

#include <shadelab/core/error.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <unordered_map>

namespace shadelab::geometry {
namespace {

constexpr float kTwoPi = 2.0f * std::numbers::pi_v<float>;

bool positiveFinite(float x) { return std::isfinite(x) && x > 0.0f; }

// Appends vertices with all four attributes; reserves once so large meshes do not reallocate.
class MeshBuilder {
 public:
  MeshBuilder(std::size_t vertices, std::size_t triangles) {
    m_mesh.positions.reserve(vertices);
    m_mesh.normals.reserve(vertices);
    m_mesh.tangents.reserve(vertices);
    m_mesh.uvs.reserve(vertices);
    m_mesh.indices.reserve(3 * triangles);
  }
  std::uint32_t vertex(glm::vec3 p, glm::vec3 n, glm::vec3 t, glm::vec2 uv) {
    m_mesh.positions.push_back(p);
    m_mesh.normals.push_back(n);
    m_mesh.tangents.push_back(glm::vec4(t, 1.0f));
    m_mesh.uvs.push_back(uv);
    return static_cast<std::uint32_t>(m_mesh.positions.size() - 1);
  }
  void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    m_mesh.indices.push_back(a);
    m_mesh.indices.push_back(b);
    m_mesh.indices.push_back(c);
  }
  std::uint32_t nextIndex() const { return static_cast<std::uint32_t>(m_mesh.positions.size()); }
  Mesh take() { return std::move(m_mesh); }

 private:
  Mesh m_mesh;
};

// (sin phi, cos phi) at phi = 2 pi (j + offset) / n for j = 0..n. With offset 0 the last
// entry is a copy of the first, so seam vertices are bit-identical to the ones they repeat
// (sin(2 pi) is not 0 in float).
std::vector<glm::vec2> ringTable(int n, float offset = 0.0f) {
  std::vector<glm::vec2> table(static_cast<std::size_t>(n) + 1);
  for (int j = 0; j <= n; ++j) {
    const float phi = kTwoPi * (static_cast<float>(j) + offset) / static_cast<float>(n);
    table[static_cast<std::size_t>(j)] = {std::sin(phi), std::cos(phi)};
  }
  if (offset == 0.0f) table[static_cast<std::size_t>(n)] = table[0];
  return table;
}

// Point at angle phi (given as (sin, cos)) and distance r from the y axis, at height y.
glm::vec3 aroundY(glm::vec2 sc, float r, float y) { return {r * sc.x, y, r * sc.y}; }
// d/dphi of aroundY, normalized: the tangent along increasing u.
glm::vec3 tangentAroundY(glm::vec2 sc) { return {sc.y, 0.0f, -sc.x}; }

// Outward normal of a surface of revolution whose generator runs from (radial, -h/2) to
// (0, +h/2) in the (distance from axis, y) half-plane: perpendicular to (-radial, h), i.e.
// (h, radial), rotated to phi. Used by the cone (radial = radius) and by the pyramid's faces
// (radial = apothem).
glm::vec3 slantNormal(glm::vec2 sc, float radial, float height) {
  return glm::normalize(glm::vec3(height * sc.x, radial, height * sc.y));
}

// A flat disc cap at height y facing +Y (up) or -Y: centre vertex plus `n` rim vertices at
// the angles of `ring`, fanned. Tangent +X; v along cross(n, +X) (-Z up, +Z down).
void addCap(MeshBuilder& b, const std::vector<glm::vec2>& ring, int n, float radius, float y, bool up) {
  const glm::vec3 normal(0.0f, up ? 1.0f : -1.0f, 0.0f);
  const glm::vec3 tangent(1.0f, 0.0f, 0.0f);
  const float vSign = up ? -1.0f : 1.0f;
  const std::uint32_t centre = b.vertex({0.0f, y, 0.0f}, normal, tangent, {0.5f, 0.5f});
  for (int j = 0; j < n; ++j) {
    const glm::vec2 sc = ring[static_cast<std::size_t>(j)];
    b.vertex(aroundY(sc, radius, y), normal, tangent, {0.5f + 0.5f * sc.x, 0.5f + vSign * 0.5f * sc.y});
  }
  for (int j = 0; j < n; ++j) {
    const std::uint32_t a = centre + 1 + static_cast<std::uint32_t>(j);
    const std::uint32_t c = centre + 1 + static_cast<std::uint32_t>((j + 1) % n);
    // Increasing phi is counter-clockwise seen from +Y, so the bottom cap runs backwards.
    if (up) {
      b.triangle(centre, a, c);
    } else {
      b.triangle(centre, c, a);
    }
  }
}

}  // namespace

Mesh uvSphere(float radius, int stacks, int slices) {
  SHADELAB_ASSERT(positiveFinite(radius), "geometry::uvSphere(): radius must be finite and > 0");
  SHADELAB_ASSERT(stacks >= 2, "geometry::uvSphere(): stacks must be >= 2");
  SHADELAB_ASSERT(slices >= 3, "geometry::uvSphere(): slices must be >= 3");
  const auto ns = static_cast<std::uint32_t>(slices);
  const auto rings = static_cast<std::uint32_t>(stacks - 1);
  const std::uint32_t ringSize = ns + 1;
  MeshBuilder b(2 * ns + rings * ringSize, 2 * ns * rings);

  const std::vector<glm::vec2> ring = ringTable(slices);
  const std::vector<glm::vec2> mid = ringTable(slices, 0.5f);
  const float du = 1.0f / static_cast<float>(slices);

  const std::uint32_t south = b.nextIndex();
  for (std::uint32_t j = 0; j < ns; ++j) {
    b.vertex({0.0f, -radius, 0.0f}, {0.0f, -1.0f, 0.0f}, tangentAroundY(mid[j]),
             {(static_cast<float>(j) + 0.5f) * du, 0.0f});
  }
  const std::uint32_t firstRing = b.nextIndex();
  for (std::uint32_t i = 1; i <= rings; ++i) {
    const float v = static_cast<float>(i) / static_cast<float>(stacks);
    const float theta = std::numbers::pi_v<float> * v;
    const float ringRadius = std::sin(theta);
    const float y = -std::cos(theta);
    for (std::uint32_t j = 0; j <= ns; ++j) {
      const glm::vec3 n = aroundY(ring[j], ringRadius, y);
      b.vertex(radius * n, n, tangentAroundY(ring[j]), {static_cast<float>(j) * du, v});
    }
  }
  const std::uint32_t north = b.nextIndex();
  for (std::uint32_t j = 0; j < ns; ++j) {
    b.vertex({0.0f, radius, 0.0f}, {0.0f, 1.0f, 0.0f}, tangentAroundY(mid[j]),
             {(static_cast<float>(j) + 0.5f) * du, 1.0f});
  }

  // South cap: counter-clockwise seen from below means decreasing phi.
  for (std::uint32_t j = 0; j < ns; ++j) b.triangle(south + j, firstRing + j + 1, firstRing + j);
  for (std::uint32_t i = 0; i + 1 < rings; ++i) {
    const std::uint32_t lo = firstRing + i * ringSize;
    const std::uint32_t hi = lo + ringSize;
    for (std::uint32_t j = 0; j < ns; ++j) {
      b.triangle(lo + j, lo + j + 1, hi + j + 1);
      b.triangle(lo + j, hi + j + 1, hi + j);
    }
  }
  const std::uint32_t last = firstRing + (rings - 1) * ringSize;
  for (std::uint32_t j = 0; j < ns; ++j) b.triangle(last + j, last + j + 1, north + j);
  return b.take();
}

Mesh icosphere(float radius, int subdivisions) {
  SHADELAB_ASSERT(positiveFinite(radius), "geometry::icosphere(): radius must be finite and > 0");
  SHADELAB_ASSERT(subdivisions >= 0 && subdivisions <= 9, "geometry::icosphere(): subdivisions must be in 0..9");

  // Icosahedron after A. Kahler, "Creating an icosphere mesh in code" (2009): the 12
  // vertices are the cyclic permutations of (+-1, +-golden, 0); faces counter-clockwise.
  const float g = std::numbers::phi_v<float>;
  std::vector<glm::vec3> unit = {{-1, g, 0},  {1, g, 0},  {-1, -g, 0}, {1, -g, 0}, {0, -1, g},  {0, 1, g},
                                 {0, -1, -g}, {0, 1, -g}, {g, 0, -1},  {g, 0, 1},  {-g, 0, -1}, {-g, 0, 1}};
  for (glm::vec3& p : unit) p = glm::normalize(p);
  std::vector<std::uint32_t> tris = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                                     4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
                                     6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};

  for (int level = 0; level < subdivisions; ++level) {
    std::unordered_map<std::uint64_t, std::uint32_t> midpoints;
    midpoints.reserve(tris.size() / 2);
    const auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const std::uint64_t key = (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b);
      const auto [it, inserted] = midpoints.try_emplace(key, static_cast<std::uint32_t>(unit.size()));
      if (inserted) unit.push_back(glm::normalize(unit[a] + unit[b]));
      return it->second;
    };
    std::vector<std::uint32_t> next;
    next.reserve(tris.size() * 4);
    for (std::size_t t = 0; t < tris.size(); t += 3) {
      const std::uint32_t a = tris[t], b = tris[t + 1], c = tris[t + 2];
      const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      for (std::uint32_t idx : {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca}) next.push_back(idx);
    }
    tris = std::move(next);
  }

  // Equirectangular UVs, consistent with uvSphere: phi = atan2(x, z), v = acos(-y) / pi.
  const auto uOf = [](glm::vec3 p) {
    const float u = std::atan2(p.x, p.z) / kTwoPi;
    return u < 0.0f ? u + 1.0f : u;
  };
  const auto vOf = [](glm::vec3 p) { return std::acos(std::clamp(-p.y, -1.0f, 1.0f)) / std::numbers::pi_v<float>; };
  // On the axis atan2 is meaningless; such a vertex takes its u per triangle.
  const auto onAxis = [](glm::vec3 p) { return p.x * p.x + p.z * p.z < 1e-12f; };

  MeshBuilder b(unit.size() + unit.size() / 8 + 64, tris.size() / 3);
  // remap[wrapped][original]: the output vertex for an original one at u or u + 1.
  std::array<std::vector<std::uint32_t>, 2> remap;
  remap[0].assign(unit.size(), UINT32_MAX);
  remap[1].assign(unit.size(), UINT32_MAX);
  const auto emit = [&](std::uint32_t original, float u) {
    const glm::vec3 n = unit[original];
    const float phi = kTwoPi * u;
    const glm::vec3 t =
        onAxis(n) ? glm::vec3(std::cos(phi), 0.0f, -std::sin(phi)) : glm::normalize(glm::vec3(n.z, 0.0f, -n.x));
    return b.vertex(radius * n, n, t, {u, vOf(n)});
  };
  for (std::size_t t = 0; t < tris.size(); t += 3) {
    std::array<float, 3> u{};
    std::array<bool, 3> axis{};
    float uMin = 2.0f, uMax = -1.0f;
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 p = unit[tris[t + static_cast<std::size_t>(k)]];
      axis[k] = onAxis(p);
      if (axis[k]) continue;
      u[k] = uOf(p);
      uMin = std::min(uMin, u[k]);
      uMax = std::max(uMax, u[k]);
    }
    const bool straddles = uMax - uMin > 0.5f;
    std::array<bool, 3> wrapped{};
    float uSum = 0.0f;
    int uCount = 0;
    for (int k = 0; k < 3; ++k) {
      if (axis[k]) continue;
      wrapped[k] = straddles && u[k] < 0.5f;
      if (wrapped[k]) u[k] += 1.0f;
      uSum += u[k];
      ++uCount;
    }
    std::array<std::uint32_t, 3> out{};
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t original = tris[t + static_cast<std::size_t>(k)];
      if (axis[k]) {
        out[k] = emit(original, uSum / static_cast<float>(uCount));
        continue;
      }
      std::uint32_t& slot = remap[wrapped[k] ? 1 : 0][original];
      if (slot == UINT32_MAX) slot = emit(original, u[k]);
      out[k] = slot;
    }
    b.triangle(out[0], out[1], out[2]);
  }
  return b.take();
}

Mesh cube(float size, int subdivisions) {
  SHADELAB_ASSERT(positiveFinite(size), "geometry::cube(): size must be finite and > 0");
  SHADELAB_ASSERT(subdivisions >= 0, "geometry::cube(): subdivisions must be >= 0");
  const float h = 0.5f * size;
  struct Face {
    glm::vec3 n, t;
  };
  // Tangents: u to the right seen from outside with y up; on the +-Y faces +X.
  const std::array<Face, 6> faces = {{{{1, 0, 0}, {0, 0, -1}},
                                      {{-1, 0, 0}, {0, 0, 1}},
                                      {{0, 1, 0}, {1, 0, 0}},
                                      {{0, -1, 0}, {1, 0, 0}},
                                      {{0, 0, 1}, {1, 0, 0}},
                                      {{0, 0, -1}, {-1, 0, 0}}}};
  if (subdivisions == 0) {
    const std::array<glm::vec2, 4> corners = {{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
    MeshBuilder b(24, 12);
    for (const Face& f : faces) {
      const glm::vec3 bt = glm::cross(f.n, f.t);
      const std::uint32_t first = b.nextIndex();
      for (const glm::vec2 c : corners) {
        b.vertex(h * (f.n + c.x * f.t + c.y * bt), f.n, f.t, 0.5f * (c + 1.0f));
      }
      b.triangle(first, first + 1, first + 2);
      b.triangle(first, first + 2, first + 3);
    }
    return b.take();
  }
  const auto cells = static_cast<std::uint32_t>(subdivisions) + 1;
  const std::uint32_t side = cells + 1;
  MeshBuilder b(6 * std::size_t{side} * side, 12 * std::size_t{cells} * cells);
  for (const Face& f : faces) {
    const glm::vec3 bt = glm::cross(f.n, f.t);
    const std::uint32_t first = b.nextIndex();
    for (std::uint32_t row = 0; row < side; ++row)
      for (std::uint32_t col = 0; col < side; ++col) {
        const glm::vec2 uv(static_cast<float>(col) / static_cast<float>(cells),
                           static_cast<float>(row) / static_cast<float>(cells));
        // Each coordinate from its integer lattice index, the same expression on every face,
        // so that the faces' shared edge vertices are bit-for-bit equal (no cracks).
        glm::vec3 p;
        for (int a = 0; a < 3; ++a) {
          const float lattice = f.n[a] != 0.0f   ? (f.n[a] > 0.0f ? float(cells) : 0.0f)
                                : f.t[a] != 0.0f ? (f.t[a] > 0.0f ? float(col) : float(cells - col))
                                                 : (bt[a] > 0.0f ? float(row) : float(cells - row));
          p[a] = h * (2.0f * lattice / float(cells) - 1.0f);
        }
        b.vertex(p, f.n, f.t, uv);
      }
    for (std::uint32_t row = 0; row < cells; ++row)
      for (std::uint32_t col = 0; col < cells; ++col) {
        const std::uint32_t c0 = first + row * side + col, c1 = c0 + 1, c2 = c1 + side, c3 = c0 + side;
        b.triangle(c0, c1, c2);
        b.triangle(c0, c2, c3);
      }
  }
  return b.take();
}

Mesh pyramid(float radius, float height, int sides) {
  SHADELAB_ASSERT(positiveFinite(radius), "geometry::pyramid(): radius must be finite and > 0");
  SHADELAB_ASSERT(positiveFinite(height), "geometry::pyramid(): height must be finite and > 0");
  SHADELAB_ASSERT(sides >= 3, "geometry::pyramid(): sides must be >= 3");
  const auto n = static_cast<std::size_t>(sides);
  MeshBuilder b(4 * n + 1, 2 * n);
  const std::vector<glm::vec2> ring = ringTable(sides);
  const std::vector<glm::vec2> mid = ringTable(sides, 0.5f);
  const float apothem = radius * std::cos(std::numbers::pi_v<float> / static_cast<float>(sides));
  const float du = 1.0f / static_cast<float>(sides);
  const glm::vec3 apex(0.0f, 0.5f * height, 0.0f);
  for (std::size_t j = 0; j < n; ++j) {
    const glm::vec3 normal = slantNormal(mid[j], apothem, height);
    // The base edge runs along the face's middle direction's tangent.
    const glm::vec3 tangent = tangentAroundY(mid[j]);
    const float u0 = static_cast<float>(j) * du;
    const std::uint32_t a = b.vertex(aroundY(ring[j], radius, -0.5f * height), normal, tangent, {u0, 0.0f});
    const std::uint32_t c = b.vertex(aroundY(ring[j + 1], radius, -0.5f * height), normal, tangent, {u0 + du, 0.0f});
    const std::uint32_t top = b.vertex(apex, normal, tangent, {u0 + 0.5f * du, 1.0f});
    b.triangle(a, c, top);
  }
  addCap(b, ring, sides, radius, -0.5f * height, false);
  return b.take();
}

Mesh cone(float radius, float height, int segments) {
  SHADELAB_ASSERT(positiveFinite(radius), "geometry::cone(): radius must be finite and > 0");
  SHADELAB_ASSERT(positiveFinite(height), "geometry::cone(): height must be finite and > 0");
  SHADELAB_ASSERT(segments >= 3, "geometry::cone(): segments must be >= 3");
  const auto n = static_cast<std::uint32_t>(segments);
  MeshBuilder b(3 * n + 2, 2 * n);
  const std::vector<glm::vec2> ring = ringTable(segments);
  const std::vector<glm::vec2> mid = ringTable(segments, 0.5f);
  const float du = 1.0f / static_cast<float>(segments);
  const std::uint32_t base = b.nextIndex();
  for (std::uint32_t j = 0; j <= n; ++j) {
    b.vertex(aroundY(ring[j], radius, -0.5f * height), slantNormal(ring[j], radius, height), tangentAroundY(ring[j]),
             {static_cast<float>(j) * du, 0.0f});
  }
  const std::uint32_t apex = b.nextIndex();
  for (std::uint32_t j = 0; j < n; ++j) {
    b.vertex({0.0f, 0.5f * height, 0.0f}, slantNormal(mid[j], radius, height), tangentAroundY(mid[j]),
             {(static_cast<float>(j) + 0.5f) * du, 1.0f});
  }
  for (std::uint32_t j = 0; j < n; ++j) b.triangle(base + j, base + j + 1, apex + j);
  addCap(b, ring, segments, radius, -0.5f * height, false);
  return b.take();
}

Mesh cylinder(float radius, float height, int segments) {
  SHADELAB_ASSERT(positiveFinite(radius), "geometry::cylinder(): radius must be finite and > 0");
  SHADELAB_ASSERT(positiveFinite(height), "geometry::cylinder(): height must be finite and > 0");
  SHADELAB_ASSERT(segments >= 3, "geometry::cylinder(): segments must be >= 3");
  const auto n = static_cast<std::uint32_t>(segments);
  MeshBuilder b(4 * n + 4, 4 * n);
  const std::vector<glm::vec2> ring = ringTable(segments);
  const float du = 1.0f / static_cast<float>(segments);
  const std::uint32_t bottom = b.nextIndex();
  for (float v : {0.0f, 1.0f}) {
    for (std::uint32_t j = 0; j <= n; ++j) {
      b.vertex(aroundY(ring[j], radius, (v - 0.5f) * height), aroundY(ring[j], 1.0f, 0.0f), tangentAroundY(ring[j]),
               {static_cast<float>(j) * du, v});
    }
  }
  const std::uint32_t top = bottom + n + 1;
  for (std::uint32_t j = 0; j < n; ++j) {
    b.triangle(bottom + j, bottom + j + 1, top + j + 1);
    b.triangle(bottom + j, top + j + 1, top + j);
  }
  addCap(b, ring, segments, radius, 0.5f * height, true);
  addCap(b, ring, segments, radius, -0.5f * height, false);
  return b.take();
}

Mesh plane(float size, int subdivisions) {
  SHADELAB_ASSERT(positiveFinite(size), "geometry::plane(): size must be finite and > 0");
  SHADELAB_ASSERT(subdivisions >= 0, "geometry::plane(): subdivisions must be >= 0");
  const auto cells = static_cast<std::uint32_t>(subdivisions) + 1;
  const std::uint32_t side = cells + 1;
  MeshBuilder b(std::size_t{side} * side, 2 * std::size_t{cells} * cells);
  for (std::uint32_t row = 0; row < side; ++row) {
    const float v = static_cast<float>(row) / static_cast<float>(cells);
    for (std::uint32_t col = 0; col < side; ++col) {
      const float u = static_cast<float>(col) / static_cast<float>(cells);
      b.vertex({(u - 0.5f) * size, 0.0f, (0.5f - v) * size}, {0.0f, 1.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {u, v});
    }
  }
  for (std::uint32_t row = 0; row < cells; ++row) {
    for (std::uint32_t col = 0; col < cells; ++col) {
      const std::uint32_t a = row * side + col;
      b.triangle(a, a + 1, a + side + 1);
      b.triangle(a, a + side + 1, a + side);
    }
  }
  return b.take();
}

Mesh torus(float majorRadius, float minorRadius, int majorSegments, int minorSegments) {
  SHADELAB_ASSERT(positiveFinite(minorRadius) && std::isfinite(majorRadius) && majorRadius > minorRadius,
                  "geometry::torus(): radii must be finite with 0 < minorRadius < majorRadius");
  SHADELAB_ASSERT(majorSegments >= 3 && minorSegments >= 3,
                  "geometry::torus(): majorSegments and minorSegments must be >= 3");
  const auto nu = static_cast<std::uint32_t>(majorSegments);
  const auto nv = static_cast<std::uint32_t>(minorSegments);
  MeshBuilder b(std::size_t{nu + 1} * (nv + 1), 2 * std::size_t{nu} * nv);
  const std::vector<glm::vec2> major = ringTable(majorSegments);
  const std::vector<glm::vec2> minor = ringTable(minorSegments);
  for (std::uint32_t i = 0; i <= nu; ++i) {
    const glm::vec3 radial = aroundY(major[i], 1.0f, 0.0f);
    const glm::vec3 tangent = tangentAroundY(major[i]);
    for (std::uint32_t j = 0; j <= nv; ++j) {
      // minor[j] = (sin theta, cos theta).
      const glm::vec3 n = minor[j].y * radial + glm::vec3(0.0f, minor[j].x, 0.0f);
      b.vertex(majorRadius * radial + minorRadius * n, n, tangent,
               {static_cast<float>(i) / static_cast<float>(nu), static_cast<float>(j) / static_cast<float>(nv)});
    }
  }
  for (std::uint32_t i = 0; i < nu; ++i) {
    for (std::uint32_t j = 0; j < nv; ++j) {
      const std::uint32_t a = i * (nv + 1) + j;  // (u_i, v_j)
      const std::uint32_t c = a + nv + 1;        // (u_i+1, v_j)
      b.triangle(a, c, c + 1);
      b.triangle(a, c + 1, a + 1);
    }
  }
  return b.take();
}

}  // namespace shadelab::geometry
