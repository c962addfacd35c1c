// The quadratures' conditional divisions may be computed in every lane (no value changes).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math")
#endif

#include <shadelab/environment/prefilter.h>

#include <shadelab/core/error.h>
#include <shadelab/shading/environment.h>
#include <shadelab/shading/sampling.h>

#include <glm/geometric.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

namespace shadelab::environment {

namespace {

// The loops that run over many texels, also compiled for AVX2 and AVX-512 and chosen at load
// time where the CPU has them: two and four times the lanes, the same IEEE operations (no
// FMA: this file is compiled with -ffp-contract=off), so the same results.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SHADELAB_PREFILTER_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define SHADELAB_PREFILTER_CLONES
#endif

int nextPowerOfTwo(double x) {
  int n = 1;
  while (double(n) < x && n < (1 << 20)) n *= 2;
  return n;
}

// cubeFaceDirection, inlined into the loops that call it for every texel.
inline __attribute__((always_inline)) glm::vec3 faceDirection(int face, float s, float t) {
  const float sc = 2.0f * s - 1.0f, tc = 2.0f * t - 1.0f;
  glm::vec3 d;
  switch (face) {
    case 0: d = {1.0f, -tc, -sc}; break;
    case 1: d = {-1.0f, -tc, sc}; break;
    case 2: d = {sc, 1.0f, tc}; break;
    case 3: d = {sc, -1.0f, -tc}; break;
    case 4: d = {sc, -tc, 1.0f}; break;
    default: d = {-sc, -tc, -1.0f}; break;
  }
  return glm::normalize(d);
}

// A sampler over the map alone (no rotation), for its bilinear lookup.
struct SourceLookup {
  shading::EnvironmentLight light{};
  mutable shading::EnvironmentSampler sampler{};  // its lookups are non-const members; they change nothing

  explicit SourceLookup(const EquirectMap& map) {
    light.cosRotation = 1.0f;
    light.sinRotation = 0.0f;
    light.sourceWidth = map.width;
    light.sourceHeight = map.height;
    sampler.source = map.texels.data();
    sampler.sourceWidth = map.width;
  }
  glm::vec3 operator()(glm::vec3 d) const { return sampler.environmentSource(light, d); }
};

// Four floats in one vector register: an RGB texel and a padding lane, so that the sampled
// levels' bilinear lookups take one load and one vector operation where three would do.
typedef float Rgba __attribute__((vector_size(16)));

Rgba load(const float* p) {
  Rgba v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
// glm::mix's arithmetic, x (1 - a) + y a, in every lane.
Rgba mix(Rgba x, Rgba y, float a) { return x * (1.0f - a) + y * a; }

// Four Rgba side by side (one AVX-512 register), for four lookups at once; and two. No
// function takes or returns them (the clones' argument passing would differ, which clang
// refuses): they are loaded and stored with memcpy where they are used.
typedef float Rgba4 __attribute__((vector_size(64)));
typedef float Rgba2 __attribute__((vector_size(32)));

// The map as a cube with mips, for the levels >= 1. Every map texel adds its radiance
// times its solid angle to the base texel its centre falls in, and each texel of every mip
// is the sum its map texels made over the solid angle they cover (a texel that received
// none, at cube corners finer than the map, takes the bilinear lookup at its centre, or
// in a coarser mip its texels' mean), so that a small bright light keeps its power, to the
// few map texels a base texel holds, whatever its position.
// Every mip's faces carry a one-texel border from their neighbours (as the atlas does), so
// that bilinear lookups are continuous across faces even in the coarsest mips.
class SourceCube {
 public:
  SourceCube(const EquirectMap& map, int size) {
    const SourceLookup lookup(map);
    m_mips.push_back({size, std::vector<float>(std::size_t(6 * (size + 2) * (size + 2) * 4)),
                      std::vector<float>(std::size_t(6 * size * size))});
    Mip& base = m_mips.back();
    std::vector<double> sums(std::size_t(6 * size * size) * 4, 0.0);  // radiance x solid angle, solid angle
    std::vector<float> cosPhi(std::size_t(map.width)), sinPhi(std::size_t(map.width));
    for (int x = 0; x < map.width; ++x) {
      const double phi = 2.0 * M_PI * ((double(x) + 0.5) / double(map.width) - 0.5);
      cosPhi[std::size_t(x)] = float(std::cos(phi));
      sinPhi[std::size_t(x)] = float(std::sin(phi));
    }
    for (int y = 0; y < map.height; ++y) {
      const double beta = M_PI * (0.5 - (double(y) + 0.5) / double(map.height));
      const float cb = float(std::cos(beta)), sb = float(std::sin(beta));
      const double omega = texelSolidAngle(map, y);
      for (int x = 0; x < map.width; ++x) {
        const glm::vec3 d(cosPhi[std::size_t(x)] * cb, sb, sinPhi[std::size_t(x)] * cb);  // equirectDirection
        const int face = shading::cubeFaceOf(d);
        const glm::vec3 a = shading::cubeFaceAxes(face, d);
        const int i = std::clamp(int((a.x / a.z * 0.5f + 0.5f) * float(size)), 0, size - 1);
        const int j = std::clamp(int((a.y / a.z * 0.5f + 0.5f) * float(size)), 0, size - 1);
        double* s =
            &sums[4 * ((std::size_t(face) * std::size_t(size) + std::size_t(j)) * std::size_t(size) + std::size_t(i))];
        const glm::vec3 c = map.at(x, y);
        s[0] += double(c.x) * omega;
        s[1] += double(c.y) * omega;
        s[2] += double(c.z) * omega;
        s[3] += omega;
      }
    }
    for (int face = 0; face < 6; ++face)
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
          const double* s = &sums[4 * ((std::size_t(face) * std::size_t(size) + std::size_t(y)) * std::size_t(size) +
                                       std::size_t(x))];
          base.received[(std::size_t(face) * std::size_t(size) + std::size_t(y)) * std::size_t(size) + std::size_t(x)] =
              float(s[3]);
          base.set(face, x + 1, y + 1,
                   s[3] > 0.0 ? glm::vec3(float(s[0] / s[3]), float(s[1] / s[3]), float(s[2] / s[3]))
                              : lookup(cubeFaceDirection(face, (float(x) + 0.5f) / float(size),
                                                         (float(y) + 0.5f) / float(size))));
        }
    fillBorder(base);
    // Each coarse texel: the mean radiance of the map texels whose centres fall in it (the
    // sums of its four texels' sums), or where it received none, its four texels' mean
    // weighted by their solid angles. Not the mean of the four texels' means: a base texel
    // is worth the few map texels it received, whose solid angle differs from its own by up
    // to a half, and the errors of a bright light's texels do not cancel (on venice_sunset
    // that made the irradiance 1.3% too red; summed, 0.25% at 16 a side).
    for (int s = size / 2; s >= 1; s /= 2) {
      Mip coarse{s, std::vector<float>(std::size_t(6 * (s + 2) * (s + 2) * 4)),
                 std::vector<float>(std::size_t(6 * s * s))};
      const Mip& fine = m_mips.back();
      std::vector<double> coarseSums(std::size_t(6 * s * s) * 4, 0.0);
      const auto sumsAt = [](std::vector<double>& v, int side, int face, int x, int y) {
        return &v[4 * ((std::size_t(face) * std::size_t(side) + std::size_t(y)) * std::size_t(side) + std::size_t(x))];
      };
      for (int face = 0; face < 6; ++face)
        for (int y = 0; y < s; ++y)
          for (int x = 0; x < s; ++x) {
            double* cs = sumsAt(coarseSums, s, face, x, y);
            glm::vec3 c(0.0f);
            float w = 0.0f;
            for (int q = 0; q < 4; ++q) {
              const int fx = 2 * x + (q & 1), fy = 2 * y + (q >> 1);
              const double* fs = sumsAt(sums, 2 * s, face, fx, fy);
              for (int k = 0; k < 4; ++k) cs[k] += fs[k];
              const float omega = cubeTexelSolidAngle(2 * s, fx, fy);
              c += omega * fine.at(face, fx + 1, fy + 1);
              w += omega;
            }
            coarse.received[(std::size_t(face) * std::size_t(s) + std::size_t(y)) * std::size_t(s) + std::size_t(x)] =
                float(cs[3]);
            coarse.set(
                face, x + 1, y + 1,
                cs[3] > 0.0 ? glm::vec3(float(cs[0] / cs[3]), float(cs[1] / cs[3]), float(cs[2] / cs[3])) : c / w);
          }
      fillBorder(coarse);
      m_mips.push_back(std::move(coarse));
      sums = std::move(coarseSums);
    }
  }

  int size() const { return m_mips.front().size; }

  // The texels of the mip whose side is `side` (a power of two <= size()), as directions
  // with their radiance and the solid angle of the map texels they hold (0 where none), so
  // that a quadrature's sum of radiance x solid angle is the map's own, texel for texel.
  // Consecutive runs of kChunk texels carry a cone that holds their directions (axis c,
  // sine of its half angle), so that a quadrature skips the runs where every texel has
  // n.l <= 0 for every output direction: their terms are exactly 0.
  static constexpr std::size_t kChunk = 8;
  struct Texels {
    std::vector<float> x, y, z, solidAngle, r, g, b;
    std::vector<float> cx, cy, cz, sinHalfAngle;  // per run of kChunk texels
    float solidAngleSum = 0.0f;                   // summed in the texels' order
  };
  Texels texels(int side) const {
    const Mip& m = m_mips[std::size_t(std::log2(double(size() / side)) + 0.5)];
    Texels out;
    for (int face = 0; face < 6; ++face)
      for (int k = 1; k <= m.size; ++k)
        for (int j = 1; j <= m.size; ++j) {
          const float s = (float(j) - 0.5f) / float(m.size), t = (float(k) - 0.5f) / float(m.size);
          const glm::vec3 d = cubeFaceDirection(face, s, t);
          const glm::vec3 c = m.at(face, j, k);
          out.x.push_back(d.x);
          out.y.push_back(d.y);
          out.z.push_back(d.z);
          out.solidAngle.push_back(
              m.received[(std::size_t(face) * std::size_t(m.size) + std::size_t(k - 1)) * std::size_t(m.size) +
                         std::size_t(j - 1)]);
          out.r.push_back(c.x);
          out.g.push_back(c.y);
          out.b.push_back(c.z);
          out.solidAngleSum += out.solidAngle.back();
        }
    for (std::size_t i0 = 0; i0 < out.x.size(); i0 += kChunk) {
      const std::size_t i1 = std::min(out.x.size(), i0 + kChunk);
      glm::dvec3 sum(0.0);
      for (std::size_t i = i0; i < i1; ++i) sum += glm::dvec3(out.x[i], out.y[i], out.z[i]);
      const glm::dvec3 c = glm::normalize(sum);
      double minCos = 1.0;
      for (std::size_t i = i0; i < i1; ++i)
        minCos = std::min(minCos, glm::dot(c, glm::dvec3(out.x[i], out.y[i], out.z[i])));
      out.cx.push_back(float(c.x));
      out.cy.push_back(float(c.y));
      out.cz.push_back(float(c.z));
      // A wide margin for the floats' rounding; a cone past a hemisphere is never skipped.
      out.sinHalfAngle.push_back(minCos > 0.0 ? float(std::sqrt(1.0 - minCos * minCos)) + 1e-3f : 2.0f);
    }
    return out;
  }
  float maxMip() const { return float(m_mips.size() - 1); }
  int mipCount() const { return int(m_mips.size()); }

  // Trilinear lookups, one direction per vector lane: the face and face coordinates of each
  // direction (x[j], y[j], z[j]), j < count, then each mip's bilinearTaps and tapValue.
  static void faceCoordinates(const float* x, const float* y, const float* z, int count, int* face, float* s,
                              float* t) {
    for (int j = 0; j < count; ++j) {
      // shading::cubeFaceOf and cubeFaceAxes written out without branches.
      const float ax = std::abs(x[j]), ay = std::abs(y[j]), az = std::abs(z[j]);
      const int isX = (ax >= ay) & (ax >= az), isY = (1 - isX) & (ay >= az), isZ = 1 - isX - isY;
      const int nx = x[j] < 0.0f, ny = y[j] < 0.0f, nz = z[j] < 0.0f;
      face[j] = isX * nx + isY * (2 + ny) + isZ * (4 + nz);
      const float sx = nx ? z[j] : -z[j], sz = nz ? -x[j] : x[j], ty = ny ? -z[j] : z[j];
      const float sa = isX ? sx : (isY ? x[j] : sz);
      const float ta = isY ? ty : -y[j];
      const float ma = isX ? ax : (isY ? ay : az);
      s[j] = sa / ma * 0.5f + 0.5f;
      t[j] = ta / ma * 0.5f + 0.5f;
    }
  }

  // The bilinear taps in mip `mip` at each face[j], s[j], t[j]: the offset of the first of
  // the 2 x 2 texels, and the weights wx, wy. Bordered texel j has its centre at j + 0.5 in
  // units of s N + 1 (environment.glsl).
  void bilinearTaps(int mip, const int* face, const float* s, const float* t, int count, int* offset, float* wx,
                    float* wy) const {
    const int n = m_mips[std::size_t(mip)].size;
    for (int j = 0; j < count; ++j) {
      // s, t are in [0, 1], so x, y >= 0.5 and truncation is floor.
      const float x = s[j] * float(n) + 0.5f, y = t[j] * float(n) + 0.5f;
      const int ix = int(x), iy = int(y);
      wx[j] = x - float(ix);
      wy[j] = y - float(iy);
      const int x0 = std::min(ix, n), y0 = std::min(iy, n);
      offset[j] = 4 * ((face[j] * (n + 2) + y0) * (n + 2) + x0);
    }
  }
  // The bilinear lookup at one of bilinearTaps's taps, in the first three lanes (each lane
  // the arithmetic of glm::mix on one component).
  Rgba tapValue(int mip, int offset, float wx, float wy) const {
    const Mip& m = m_mips[std::size_t(mip)];
    const float* p = &m.texels[std::size_t(offset)];
    const float* q = p + 4 * (m.size + 2);
    return mix(mix(load(p), load(p + 4), wx), mix(load(q), load(q + 4), wx), wy);
  }
  // tapValue at taps j .. j + 3 (offset[j], wx[j], wy[j]), side by side, to out[0 .. 15]:
  // the same operations on the same values, four lookups to a register. Reads wx and wy up
  // to j + 15 (a whole register: widening a smaller one goes through memory).
  __attribute__((always_inline)) void tapValues(int mip, const int* offset, const float* wx, const float* wy,
                                                float* out) const {
    const Mip& m = m_mips[std::size_t(mip)];
    const float* texels = m.texels.data();
    const std::size_t rowStep = std::size_t(4 * (m.size + 2));
    Rgba4 ax, ay;  // wx[0] in the first four lanes, wx[1] in the next four, and so on
    std::memcpy(&ax, wx, sizeof ax);
    std::memcpy(&ay, wy, sizeof ay);
    ax = __builtin_shufflevector(ax, ax, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3);
    ay = __builtin_shufflevector(ay, ay, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3);
    const Rgba4 bx = 1.0f - ax, by = 1.0f - ay;
    Rgba4 rows[2];
    for (std::size_t r = 0; r < 2; ++r) {
      // Each lookup's two neighbouring texels, [x0 | x0 + 1], then the four x0 and the four x0 + 1.
      Rgba2 p[4];
      for (std::size_t q = 0; q < 4; ++q)
        std::memcpy(&p[q], texels + std::size_t(offset[q]) + r * rowStep, sizeof p[q]);
      const Rgba4 a = __builtin_shufflevector(p[0], p[1], 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
      const Rgba4 b = __builtin_shufflevector(p[2], p[3], 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
      const Rgba4 left = __builtin_shufflevector(a, b, 0, 1, 2, 3, 8, 9, 10, 11, 16, 17, 18, 19, 24, 25, 26, 27);
      const Rgba4 right = __builtin_shufflevector(a, b, 4, 5, 6, 7, 12, 13, 14, 15, 20, 21, 22, 23, 28, 29, 30, 31);
      rows[r] = left * bx + right * ax;
    }
    const Rgba4 v = rows[0] * by + rows[1] * ay;
    std::memcpy(out, &v, sizeof v);
  }

 private:
  // The solid angle of texel (x, y) of a face of side n: the cube's area element
  // (2 / n)^2 / (1 + sc^2 + tc^2)^(3/2) at its centre.
  static float cubeTexelSolidAngle(int n, int x, int y) {
    const float sc = 2.0f * (float(x) + 0.5f) / float(n) - 1.0f, tc = 2.0f * (float(y) + 0.5f) / float(n) - 1.0f;
    return 4.0f / float(n * n) / std::pow(1.0f + sc * sc + tc * tc, 1.5f);
  }

  struct Mip {
    int size;
    std::vector<float> texels;    // 6 faces of (size + 2)^2 bordered RGB texels, each padded to 4 floats
    std::vector<float> received;  // 6 faces of size^2: the solid angle of the map texels each holds
    std::size_t index(int face, int j, int k) const {
      return 4 *
             ((std::size_t(face) * std::size_t(size + 2) + std::size_t(k)) * std::size_t(size + 2) + std::size_t(j));
    }
    glm::vec3 at(int face, int j, int k) const {
      const float* p = &texels[index(face, j, k)];
      return {p[0], p[1], p[2]};
    }
    void set(int face, int j, int k, glm::vec3 c) {
      float* p = &texels[index(face, j, k)];
      p[0] = c.x;
      p[1] = c.y;
      p[2] = c.z;
    }
  };

  // Each border texel: the interior of the face its direction falls on, bilinearly (clamped
  // to that face's interior).
  static void fillBorder(Mip& m) {
    const int n = m.size;
    for (int face = 0; face < 6; ++face)
      for (int k = 0; k < n + 2; ++k)
        for (int j = 0; j < n + 2; ++j) {
          if (j >= 1 && j <= n && k >= 1 && k <= n) continue;
          const glm::vec3 d = cubeFaceDirection(face, (float(j) - 0.5f) / float(n), (float(k) - 0.5f) / float(n));
          const int f = shading::cubeFaceOf(d);
          const glm::vec3 a = shading::cubeFaceAxes(f, d);
          const float x = std::clamp((a.x / a.z * 0.5f + 0.5f) * float(n) + 0.5f, 1.0f, float(n));
          const float y = std::clamp((a.y / a.z * 0.5f + 0.5f) * float(n) + 0.5f, 1.0f, float(n));
          const int x0 = std::min(int(x), std::max(n - 1, 1)), y0 = std::min(int(y), std::max(n - 1, 1));
          const int x1 = std::min(x0 + 1, n), y1 = std::min(y0 + 1, n);
          const float wx = x - float(x0), wy = y - float(y0);
          m.set(face, j, k,
                glm::mix(glm::mix(m.at(f, x0, y0), m.at(f, x1, y0), wx), glm::mix(m.at(f, x0, y1), m.at(f, x1, y1), wx),
                         wy));
        }
  }

  std::vector<Mip> m_mips;
};

// Levels this rough are summed over every texel of a source mip (quadrature), not sampled.
constexpr float kQuadratureAlpha = 0.1f;

// The lobe's weight relative to the density D(h) / 4 its directions are sampled with:
// V(n.l, 1) (n.l) 4, V the height-correlated Smith visibility seen from n = v (the split
// sum's assumption), so that the level is the cook-torrance lobe's own mean of L at normal
// incidence, D V (n.l) (Karis's weight, n.l alone, omits V: at alpha = 1 it gives the
// grazing directions half the weight the lobe does).
float lobeWeight(float NoL, float alpha) { return 4.0f * shading::V_SmithGGXCorrelated(1.0f, NoL, alpha) * NoL; }

// Quadrature outputs computed side by side: each output direction's sums run over the
// texels in the same order, one output per vector lane (the same arithmetic as one output
// at a time, so the same result); -fno-math-errno on this file lets sqrt vectorize.
constexpr int kQuadratureBatch = 16;

// Whether run `chunk` of t faces away from all of d[0 .. count - 1]: each direction is at
// least 90 degrees plus the run's half angle from its axis, so n.l <= 0 for its texels.
bool facesAway(const SourceCube::Texels& t, std::size_t chunk, const float* dx, const float* dy, const float* dz,
               int count) {
  bool away = true;
  for (int j = 0; j < count; ++j)
    away &= dx[j] * t.cx[chunk] + dy[j] * t.cy[chunk] + dz[j] * t.cz[chunk] <= -t.sinHalfAngle[chunk];
  return away;
}

// The sums over the texels l of w = weight(n.l, dl) and of w L(l) for each d[j], j < count
// <= kQuadratureBatch, with weight 0 where n.l <= 0 (the runs facing away from every d[j]
// are skipped). Inlined into each instruction set's quadrature.
struct QuadratureSums {
  float w[kQuadratureBatch] = {}, r[kQuadratureBatch] = {}, g[kQuadratureBatch] = {}, b[kQuadratureBatch] = {};
};
template <class Weight>
inline __attribute__((always_inline)) void quadratureSums(const SourceCube::Texels& t, const glm::vec3* d, int count,
                                                          Weight weight, QuadratureSums& sums) {
  float dx[kQuadratureBatch], dy[kQuadratureBatch], dz[kQuadratureBatch];
  for (int j = 0; j < count; ++j) {
    dx[j] = d[j].x;
    dy[j] = d[j].y;
    dz[j] = d[j].z;
  }
  const std::size_t n = t.x.size();
  for (std::size_t i0 = 0; i0 < n; i0 += SourceCube::kChunk) {
    if (facesAway(t, i0 / SourceCube::kChunk, dx, dy, dz, count)) continue;
    for (std::size_t i = i0; i < std::min(n, i0 + SourceCube::kChunk); ++i) {
      const float tx = t.x[i], ty = t.y[i], tz = t.z[i], solidAngle = t.solidAngle[i];
      const float tr = t.r[i], tg = t.g[i], tb = t.b[i];
      for (int j = 0; j < count; ++j) {
        const float w = weight(dx[j] * tx + dy[j] * ty + dz[j] * tz, solidAngle);
        sums.w[j] += w;
        sums.r[j] += w * tr;
        sums.g[j] += w * tg;
        sums.b[j] += w * tb;
      }
    }
  }
}

// The split sum's prefiltered radiance at d[j], j < count <= kQuadratureBatch, by quadrature:
// sum over the texels l of D(h) V (n.l) L(l) dl / sum of D(h) V (n.l) dl, with n = v = d,
// so that (n.h)^2 = (1 + n.l) / 2: what the sampled levels estimate.
SHADELAB_PREFILTER_CLONES void lobeQuadrature(const SourceCube::Texels& t, const glm::vec3* d, int count, float alpha,
                                              glm::vec3* out) {
  const float a2 = alpha * alpha;
  QuadratureSums sums;
  quadratureSums(
      t, d, count,
      [a2](float NoL, float solidAngle) {
        const float c2 = 0.5f * (1.0f + NoL);
        const float den = (1.0f - c2) + c2 * a2;
        // D's a2 / pi cancels; V written out: 0.5 / (n.l + sqrt((n.l)^2 (1 - a2) + a2)).
        const float V = NoL > 0.0f ? 0.5f / (NoL + std::sqrt(NoL * NoL * (1.0f - a2) + a2)) : 0.0f;
        return NoL > 0.0f ? V * NoL * solidAngle / (den * den) : 0.0f;
      },
      sums);
  for (int j = 0; j < count; ++j) out[j] = glm::vec3(sums.r[j], sums.g[j], sums.b[j]) / std::max(sums.w[j], 1e-30f);
}

// E(n) / pi at n[j], j < count <= kQuadratureBatch: the mean of L weighted by (n.l), by quadrature.
SHADELAB_PREFILTER_CLONES void cosineQuadrature(const SourceCube::Texels& t, const glm::vec3* d, int count,
                                                glm::vec3* out) {
  QuadratureSums sums;
  quadratureSums(
      t, d, count, [](float NoL, float solidAngle) { return std::max(NoL, 0.0f) * solidAngle; }, sums);
  // The solid angles sum to 4 pi (checked below): dividing by their sum keeps the
  // discretization's few 1e-4 out of the result; the cosine's integral is pi = 4 pi / 4.
  const float wSum = t.solidAngleSum;
  for (int j = 0; j < count; ++j) out[j] = glm::vec3(sums.r[j], sums.g[j], sums.b[j]) * (4.0f / std::max(wSum, 1e-30f));
}

// The irradiance level's side (a smooth function: 32 resolves it to 0.3%).
constexpr int kIrradianceSize = 32;

struct LobeSample {
  glm::vec3 l;   // about +Z
  float weight;  // lobeWeight
  float mip;
};

// GGX samples per texel of a sampled level of width alpha: settings.samples times
// max(1, 64 alpha)^1.5. Each sample reads the source mip its solid angle selects, so a
// sample's footprint is about 1 / samples of the lobe whatever its width; but a lobe of
// about a source texel (alpha <= 1/64) is integrated by its samples' bilinear lookups
// alone, and wider lobes meet more of a probe's bright spots at random. Measured against
// the lobe's direct sum over the map (64 samples at alpha 1/64): 300 samples at alpha 0.044
// and 825 at 0.086 keep the mean within 1.6% on royal_esplanade, where 179 and 256 erred
// by 7% and 5.5%.
int sampledLevelSamples(const PrefilterSettings& settings, float alpha) {
  return int(std::lround(double(settings.samples) * std::pow(std::max(1.0, 64.0 * double(alpha)), 1.5)));
}

std::vector<LobeSample> lobeSamples(float roughness, int count, const SourceCube& cube,
                                    const PrefilterSettings& settings) {
  const float alpha = shading::ggxAlpha(roughness);
  const double texelSolidAngle = 4.0 * M_PI / (6.0 * double(cube.size()) * double(cube.size()));
  std::vector<LobeSample> out;
  for (int k = 0; k < count; ++k) {
    const glm::vec3 h =
        shading::sampleGgxHalfVector(shading::hammersley(std::uint32_t(k), std::uint32_t(count)), alpha);
    const glm::vec3 l = 2.0f * h.z * h - glm::vec3(0.0f, 0.0f, 1.0f);
    if (l.z <= 0.0f) continue;
    const double pdf = double(shading::D_GGX(h.z, alpha)) / 4.0;
    const double sampleSolidAngle = 1.0 / (double(count) * pdf);
    const double coarsest = std::max(0.0, std::log2(double(cube.size()) / double(settings.coarsestMip)));
    const float mip = float(std::clamp(0.5 * std::log2(sampleSolidAngle / texelSolidAngle) + double(settings.mipBias),
                                       0.0, std::min(coarsest, double(cube.maxMip()))));
    out.push_back({glm::normalize(l), lobeWeight(l.z, alpha), mip});
  }
  return out;
}

// Sampled-level texels computed side by side: each sample's lookup direction, face and taps
// for kSampledBatch texels at once (vector lanes), then the texel reads; each texel's sum
// runs over the samples in the same order, with the same arithmetic, as one at a time.
constexpr int kSampledBatch = 64;

struct SampledLevel {
  std::vector<LobeSample> samples;
  float weightSum = 0.0f;  // of the samples' weights, in their order
};

// Texels j0 .. j0 + count - 1 of bordered row k of `face` of a sampled level of side n:
// the lobe's samples rotated into each texel's frame (tangent along +Y x d), read from
// the cube at each sample's mip, weighted.
SHADELAB_PREFILTER_CLONES void sampledTexels(const SourceCube& cube, const SampledLevel& level, int face, int n, int k,
                                             int j0, int count, SampledLookups lookups, glm::vec3* out) {
  float dx[kSampledBatch], dy[kSampledBatch], dz[kSampledBatch];
  float txx[kSampledBatch], txy[kSampledBatch], txz[kSampledBatch];
  Rgba sum[kSampledBatch];
  float tyx[kSampledBatch], tyy[kSampledBatch], tyz[kSampledBatch];
  const float t = (float(k) - 0.5f) / float(n);
  for (int j = 0; j < count; ++j) {
    const glm::vec3 d = faceDirection(face, (float(j0 + j) - 0.5f) / float(n), t);
    const glm::vec3 up = std::abs(d.y) < 0.999f ? glm::vec3(0.0f, 1.0f, 0.0f) : glm::vec3(1.0f, 0.0f, 0.0f);
    const glm::vec3 tx = glm::normalize(glm::cross(up, d));
    const glm::vec3 ty = glm::cross(d, tx);
    dx[j] = d.x, dy[j] = d.y, dz[j] = d.z;
    txx[j] = tx.x, txy[j] = tx.y, txz[j] = tx.z;
    tyx[j] = ty.x, tyy[j] = ty.y, tyz[j] = ty.z;
    sum[j] = Rgba{};
  }
  float lx[kSampledBatch], ly[kSampledBatch], lz[kSampledBatch], s[kSampledBatch], tc[kSampledBatch];
  int faces[kSampledBatch], offset0[kSampledBatch], offset1[kSampledBatch];
  // tapValues reads 12 past the last four (zeros, unused).
  float wx0[kSampledBatch + 12] = {}, wy0[kSampledBatch + 12] = {}, wx1[kSampledBatch + 12] = {},
                            wy1[kSampledBatch + 12] = {};
  for (const LobeSample& ls : level.samples) {
    for (int j = 0; j < count; ++j) {  // tx * l.x + ty * l.y + d * l.z
      lx[j] = txx[j] * ls.l.x + tyx[j] * ls.l.y + dx[j] * ls.l.z;
      ly[j] = txy[j] * ls.l.x + tyy[j] * ls.l.y + dy[j] * ls.l.z;
      lz[j] = txz[j] * ls.l.x + tyz[j] * ls.l.y + dz[j] * ls.l.z;
    }
    SourceCube::faceCoordinates(lx, ly, lz, count, faces, s, tc);
    // Trilinear: bilinear in the two mips around ls.mip.
    const int m0 = std::min(int(ls.mip), cube.mipCount() - 1);
    const float w = ls.mip - float(m0);
    cube.bilinearTaps(m0, faces, s, tc, count, offset0, wx0, wy0);
    // Four texels at a time (tapValues), then one at a time.
    const int count4 = lookups == SampledLookups::FourAtATime ? count & ~3 : 0;
    float* sum4 = reinterpret_cast<float*>(sum);  // read and written by memcpy
    float tap0[16], tap1[16];
    Rgba4 acc, v0, v1;
    if (w <= 0.0f || m0 + 1 >= cube.mipCount()) {
      for (int j = 0; j < count4; j += 4) {
        cube.tapValues(m0, offset0 + j, wx0 + j, wy0 + j, tap0);
        std::memcpy(&acc, sum4 + 4 * j, sizeof acc);
        std::memcpy(&v0, tap0, sizeof v0);
        acc += ls.weight * v0;
        std::memcpy(sum4 + 4 * j, &acc, sizeof acc);
      }
      for (int j = count4; j < count; ++j) sum[j] += ls.weight * cube.tapValue(m0, offset0[j], wx0[j], wy0[j]);
      continue;
    }
    cube.bilinearTaps(m0 + 1, faces, s, tc, count, offset1, wx1, wy1);
    const float v = 1.0f - w;
    for (int j = 0; j < count4; j += 4) {
      cube.tapValues(m0, offset0 + j, wx0 + j, wy0 + j, tap0);
      cube.tapValues(m0 + 1, offset1 + j, wx1 + j, wy1 + j, tap1);
      std::memcpy(&acc, sum4 + 4 * j, sizeof acc);
      std::memcpy(&v0, tap0, sizeof v0);
      std::memcpy(&v1, tap1, sizeof v1);
      acc += ls.weight * (v0 * v + v1 * w);
      std::memcpy(sum4 + 4 * j, &acc, sizeof acc);
    }
    for (int j = count4; j < count; ++j)
      sum[j] += ls.weight * mix(cube.tapValue(m0, offset0[j], wx0[j], wy0[j]),
                                cube.tapValue(m0 + 1, offset1[j], wx1[j], wy1[j]), w);
  }
  for (int j = 0; j < count; ++j)
    out[j] = glm::vec3(sum[j][0], sum[j][1], sum[j][2]) / std::max(level.weightSum, 1e-30f);
}

// Bordered row k of `face` of level 0 (side n): each texel the mean of the map's bilinear
// lookups at the quarter points of its face square, to dst.
SHADELAB_PREFILTER_CLONES void mapRow(const SourceLookup& lookup, int face, int n, int k, float* dst) {
  const float t = (float(k) - 0.5f) / float(n);
  const float h = 0.25f / float(n);
  for (int j = 0; j < n + 2; ++j) {
    const float s = (float(j) - 0.5f) / float(n);
    glm::vec3 c(0.0f);
    for (int q = 0; q < 4; ++q) c += lookup(faceDirection(face, s + ((q & 1) ? h : -h), t + ((q & 2) ? h : -h)));
    c *= 0.25f;
    dst[3 * j] = c.x;
    dst[3 * j + 1] = c.y;
    dst[3 * j + 2] = c.z;
  }
}

// Bordered row k of `face` of `level`, in the atlas.
float* atlasRow(PrefilteredRadiance& out, int level, int face, int k) {
  const int n = out.levelSize[std::size_t(level)];
  return &out.atlas[3 * ((std::size_t(out.levelY[std::size_t(level)]) + std::size_t(k)) * std::size_t(out.atlasWidth) +
                         std::size_t(face) * std::size_t(n + 2))];
}

// Levels 1 and up of `out` (laid out, its atlas allocated): the levels that read the
// source cube, built first.
void prefilterCubeLevels(const EquirectMap& map, const PrefilterSettings& settings, SampledLookups lookups,
                         PrefilteredRadiance& out) {
  const int base = out.levelSize[0];
  // The map's resolution (four faces span its width), as level 0's: the sharpest sampled
  // level's lobe is about a map texel wide (at half the resolution, the radiance at
  // roughness 0.05 erred by 1.7% on the studio preset, 1.2% at this one); texels that
  // receive no map texel take its bilinear lookup.
  const SourceCube cube(map, std::clamp(nextPowerOfTwo(map.width / 4.0), 8, base));
  std::vector<SampledLevel> sampled(std::size_t(out.levelCount + 1));
  // Quadrature levels: the source mip whose texels are at most about alpha / 2 wide (a cube
  // texel spans about (pi / 2) / side), at least 16 a side.
  std::vector<std::optional<SourceCube::Texels>> quadrature(std::size_t(out.levelCount + 1));
  quadrature[std::size_t(out.levelCount)] = cube.texels(std::min(16, cube.size()));
  for (int i = 1; i < out.levelCount; ++i) {
    const float alpha = shading::ggxAlpha(out.roughness(i));
    if (alpha >= kQuadratureAlpha)
      quadrature[std::size_t(i)] =
          cube.texels(std::clamp(nextPowerOfTwo(double(settings.sourceTexelsPerAlpha) / double(alpha)),
                                 std::min(16, cube.size()), cube.size()));
    else {
      SampledLevel& level = sampled[std::size_t(i)];
      level.samples = lobeSamples(out.roughness(i), sampledLevelSamples(settings, alpha), cube, settings);
      for (const LobeSample& ls : level.samples) level.weightSum += ls.weight;
    }
  }

  // One task per (level, face, bordered row).
  struct Row {
    int level, face, k;
  };
  std::vector<Row> rows;
  for (int i = 1; i <= out.levelCount; ++i)
    for (int face = 0; face < 6; ++face)
      for (int k = 0; k < out.levelSize[std::size_t(i)] + 2; ++k) rows.push_back({i, face, k});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows.size(), 4), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t ri = r.begin(); ri != r.end(); ++ri) {
      const Row row = rows[ri];
      const int n = out.levelSize[std::size_t(row.level)];
      const float t = (float(row.k) - 0.5f) / float(n);
      float* dst = atlasRow(out, row.level, row.face, row.k);
      const auto& texels = quadrature[std::size_t(row.level)];
      if (texels) {  // the quadrature levels and the irradiance: kQuadratureBatch texels at a time
        glm::vec3 d[kQuadratureBatch], c[kQuadratureBatch];
        for (int j0 = 0; j0 < n + 2; j0 += kQuadratureBatch) {
          const int count = std::min(kQuadratureBatch, n + 2 - j0);
          for (int j = 0; j < count; ++j) d[j] = cubeFaceDirection(row.face, (float(j0 + j) - 0.5f) / float(n), t);
          if (row.level == out.levelCount) cosineQuadrature(*texels, d, count, c);
          else lobeQuadrature(*texels, d, count, shading::ggxAlpha(out.roughness(row.level)), c);
          for (int j = 0; j < count; ++j) {
            dst[3 * (j0 + j)] = c[j].x;
            dst[3 * (j0 + j) + 1] = c[j].y;
            dst[3 * (j0 + j) + 2] = c[j].z;
          }
        }
        continue;
      }
      glm::vec3 c[kSampledBatch];
      for (int j0 = 0; j0 < n + 2; j0 += kSampledBatch) {
        const int count = std::min(kSampledBatch, n + 2 - j0);
        sampledTexels(cube, sampled[std::size_t(row.level)], row.face, n, row.k, j0, count, lookups, c);
        for (int j = 0; j < count; ++j) {
          dst[3 * (j0 + j)] = c[j].x;
          dst[3 * (j0 + j) + 1] = c[j].y;
          dst[3 * (j0 + j) + 2] = c[j].z;
        }
      }
    }
  });
}

}  // namespace

glm::vec3 cubeFaceDirection(int face, float s, float t) { return faceDirection(face, s, t); }

PrefilteredRadiance prefilterLayout(const EquirectMap& map, const PrefilterSettings& settings) {
  SHADELAB_ASSERT(settings.levelCount >= 2 && settings.levelCount < kMaxRadianceLevels,
                  "environment::prefilterLayout(): levelCount must be in [2, 15]");
  SHADELAB_ASSERT(map.width > 0 && map.height > 0, "environment::prefilterLayout(): empty map");
  const int base = settings.baseSize > 0 ? settings.baseSize : std::clamp(nextPowerOfTwo(map.width / 4.0), 8, 512);
  PrefilteredRadiance out;
  out.levelCount = settings.levelCount;
  for (int i = 0; i < out.levelCount; ++i) {
    const float alpha = shading::ggxAlpha(out.roughness(i));
    const float k = alpha >= kQuadratureAlpha ? settings.texelsPerAlpha : settings.sampledTexelsPerAlpha;
    out.levelSize[std::size_t(i)] =
        i == 0 ? base
               : std::clamp(nextPowerOfTwo(double(k) / double(alpha)), std::min(settings.smallestLevel, base), base);
  }
  out.levelSize[std::size_t(out.levelCount)] = std::min(kIrradianceSize, base);  // the irradiance level
  for (int i = 0; i <= out.levelCount; ++i) {
    out.levelY[std::size_t(i)] = out.atlasHeight;
    out.atlasHeight += out.levelSize[std::size_t(i)] + 2;
    out.atlasWidth = std::max(out.atlasWidth, 6 * (out.levelSize[std::size_t(i)] + 2));
  }
  return out;
}

PrefilteredRadiance prefilterRadiance(const EquirectMap& map, const PrefilterSettings& settings,
                                      SampledLookups lookups) {
  PrefilteredRadiance out = prefilterLayout(map, settings);
  const int base = out.levelSize[0];
  out.atlas.assign(std::size_t(out.atlasWidth) * std::size_t(out.atlasHeight) * 3, 0.0f);
  // Level 0 reads the map alone, so its rows run beside the source cube's construction
  // (serial) and the levels that read the cube.
  tbb::parallel_invoke(
      [&] {
        const SourceLookup lookup(map);
        const int n = base;
        tbb::parallel_for(tbb::blocked_range<int>(0, 6 * (n + 2), 4), [&](const tbb::blocked_range<int>& r) {
          for (int ri = r.begin(); ri != r.end(); ++ri)
            mapRow(lookup, ri / (n + 2), n, ri % (n + 2), atlasRow(out, 0, ri / (n + 2), ri % (n + 2)));
        });
      },
      [&] { prefilterCubeLevels(map, settings, lookups, out); });
  return out;
}

PrefilteredRadiance prefilterRadiance(const EquirectMap& map, const PrefilterSettings& settings) {
  return prefilterRadiance(map, settings, SampledLookups::FourAtATime);
}

}  // namespace shadelab::environment
