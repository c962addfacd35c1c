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

#include <algorithm>
#include <cmath>
#include <optional>

namespace shadelab::environment {

namespace {

int nextPowerOfTwo(double x) {
  int n = 1;
  while (double(n) < x && n < (1 << 20)) n *= 2;
  return n;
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

// The map as a cube with box-filtered mips, for the levels >= 1. Its base conserves the
// map's energy: every map texel adds its radiance times its solid angle to the cube texel
// its centre falls in, and each cube texel is that sum over the solid angle received (a
// texel that received none, at cube corners finer than the map, takes the bilinear lookup
// at its centre), so that a small bright light keeps its power whatever its position.
// Every mip's faces carry a one-texel border from their neighbours (as the atlas does), so
// that bilinear lookups are continuous across faces even in the coarsest mips.
class SourceCube {
 public:
  SourceCube(const EquirectMap& map, int size) {
    const SourceLookup lookup(map);
    m_mips.push_back({size, std::vector<float>(std::size_t(6 * (size + 2) * (size + 2) * 3))});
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
          base.set(face, x + 1, y + 1,
                   s[3] > 0.0 ? glm::vec3(float(s[0] / s[3]), float(s[1] / s[3]), float(s[2] / s[3]))
                              : lookup(cubeFaceDirection(face, (float(x) + 0.5f) / float(size),
                                                         (float(y) + 0.5f) / float(size))));
        }
    fillBorder(base);
    for (int s = size / 2; s >= 1; s /= 2) {
      Mip coarse{s, std::vector<float>(std::size_t(6 * (s + 2) * (s + 2) * 3))};
      const Mip& fine = m_mips.back();
      // Each coarse texel: its four texels' mean weighted by their solid angles.
      for (int face = 0; face < 6; ++face)
        for (int y = 0; y < s; ++y)
          for (int x = 0; x < s; ++x) {
            glm::vec3 c(0.0f);
            float w = 0.0f;
            for (int q = 0; q < 4; ++q) {
              const int fx = 2 * x + (q & 1), fy = 2 * y + (q >> 1);
              const float omega = cubeTexelSolidAngle(2 * s, fx, fy);
              c += omega * fine.at(face, fx + 1, fy + 1);
              w += omega;
            }
            coarse.set(face, x + 1, y + 1, c / w);
          }
      fillBorder(coarse);
      m_mips.push_back(std::move(coarse));
    }
  }

  int size() const { return m_mips.front().size; }

  // The texels of the mip whose side is `side` (a power of two <= size()), as directions
  // with their solid angles (the cube's area element at the texel centre) and radiance.
  struct Texels {
    std::vector<float> x, y, z, solidAngle, r, g, b;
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
          out.solidAngle.push_back(cubeTexelSolidAngle(m.size, j - 1, k - 1));
          out.r.push_back(c.x);
          out.g.push_back(c.y);
          out.b.push_back(c.z);
        }
    return out;
  }
  float maxMip() const { return float(m_mips.size() - 1); }

  // Trilinear: bilinear in the two mips around `mip`.
  glm::vec3 sample(glm::vec3 d, float mip) const {
    const int face = shading::cubeFaceOf(d);
    const glm::vec3 a = shading::cubeFaceAxes(face, d);
    const float s = a.x / a.z * 0.5f + 0.5f, t = a.y / a.z * 0.5f + 0.5f;
    const int m0 = std::min(int(mip), int(m_mips.size()) - 1);
    const float w = mip - float(m0);
    const glm::vec3 c0 = bilinear(m_mips[std::size_t(m0)], face, s, t);
    if (w <= 0.0f || m0 + 1 >= int(m_mips.size())) return c0;
    return glm::mix(c0, bilinear(m_mips[std::size_t(m0) + 1], face, s, t), w);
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
    std::vector<float> texels;  // 6 faces of (size + 2)^2 bordered RGB texels
    std::size_t index(int face, int j, int k) const {
      return 3 *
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

  // Bordered texel j has its centre at j + 0.5 in units of s N + 1 (environment.glsl).
  static glm::vec3 bilinear(const Mip& m, int face, float s, float t) {
    const float x = s * float(m.size) + 0.5f, y = t * float(m.size) + 0.5f;
    const float fx = std::floor(x), fy = std::floor(y);
    const float wx = x - fx, wy = y - fy;
    const int x0 = std::clamp(int(fx), 0, m.size), y0 = std::clamp(int(fy), 0, m.size);
    return glm::mix(glm::mix(m.at(face, x0, y0), m.at(face, x0 + 1, y0), wx),
                    glm::mix(m.at(face, x0, y0 + 1), m.at(face, x0 + 1, y0 + 1), wx), wy);
  }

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
constexpr int kQuadratureBatch = 32;

// The split sum's prefiltered radiance at d[j], j < count <= kQuadratureBatch, by quadrature:
// sum over the texels l of D(h) V (n.l) L(l) dl / sum of D(h) V (n.l) dl, with n = v = d,
// so that (n.h)^2 = (1 + n.l) / 2: what the sampled levels estimate.
void lobeQuadrature(const SourceCube::Texels& t, const glm::vec3* d, int count, float alpha, glm::vec3* out) {
  const float a2 = alpha * alpha;
  float dx[kQuadratureBatch], dy[kQuadratureBatch], dz[kQuadratureBatch];
  float wSum[kQuadratureBatch] = {}, r[kQuadratureBatch] = {}, g[kQuadratureBatch] = {}, b[kQuadratureBatch] = {};
  for (int j = 0; j < count; ++j) {
    dx[j] = d[j].x;
    dy[j] = d[j].y;
    dz[j] = d[j].z;
  }
  const std::size_t n = t.x.size();
  for (std::size_t i = 0; i < n; ++i) {
    const float tx = t.x[i], ty = t.y[i], tz = t.z[i], solidAngle = t.solidAngle[i];
    const float tr = t.r[i], tg = t.g[i], tb = t.b[i];
    for (int j = 0; j < count; ++j) {
      const float NoL = dx[j] * tx + dy[j] * ty + dz[j] * tz;
      const float c2 = 0.5f * (1.0f + NoL);
      const float den = (1.0f - c2) + c2 * a2;
      // D's a2 / pi cancels; V written out: 0.5 / (n.l + sqrt((n.l)^2 (1 - a2) + a2)).
      const float V = NoL > 0.0f ? 0.5f / (NoL + std::sqrt(NoL * NoL * (1.0f - a2) + a2)) : 0.0f;
      const float w = NoL > 0.0f ? V * NoL * solidAngle / (den * den) : 0.0f;
      wSum[j] += w;
      r[j] += w * tr;
      g[j] += w * tg;
      b[j] += w * tb;
    }
  }
  for (int j = 0; j < count; ++j) out[j] = glm::vec3(r[j], g[j], b[j]) / std::max(wSum[j], 1e-30f);
}

// E(n) / pi at n[j], j < count <= kQuadratureBatch: the mean of L weighted by (n.l), by quadrature.
void cosineQuadrature(const SourceCube::Texels& t, const glm::vec3* d, int count, glm::vec3* out) {
  float dx[kQuadratureBatch], dy[kQuadratureBatch], dz[kQuadratureBatch];
  float r[kQuadratureBatch] = {}, g[kQuadratureBatch] = {}, b[kQuadratureBatch] = {};
  for (int j = 0; j < count; ++j) {
    dx[j] = d[j].x;
    dy[j] = d[j].y;
    dz[j] = d[j].z;
  }
  float wSum = 0.0f;
  const std::size_t n = t.x.size();
  for (std::size_t i = 0; i < n; ++i) {
    const float tx = t.x[i], ty = t.y[i], tz = t.z[i], solidAngle = t.solidAngle[i];
    const float tr = t.r[i], tg = t.g[i], tb = t.b[i];
    wSum += solidAngle;
    for (int j = 0; j < count; ++j) {
      const float NoL = dx[j] * tx + dy[j] * ty + dz[j] * tz;
      const float w = std::max(NoL, 0.0f) * solidAngle;
      r[j] += w * tr;
      g[j] += w * tg;
      b[j] += w * tb;
    }
  }
  // The solid angles sum to 4 pi (checked below): dividing by their sum keeps the
  // discretization's few 1e-4 out of the result; the cosine's integral is pi = 4 pi / 4.
  for (int j = 0; j < count; ++j) out[j] = glm::vec3(r[j], g[j], b[j]) * (4.0f / std::max(wSum, 1e-30f));
}

// The irradiance level's side (a smooth function: 32 resolves it to 0.3%).
constexpr int kIrradianceSize = 32;

struct LobeSample {
  glm::vec3 l;   // about +Z
  float weight;  // lobeWeight
  float mip;
};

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

}  // namespace

glm::vec3 cubeFaceDirection(int face, float s, float t) {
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

PrefilteredRadiance prefilterRadiance(const EquirectMap& map, const PrefilterSettings& settings) {
  SHADELAB_ASSERT(settings.levelCount >= 2 && settings.levelCount < kMaxRadianceLevels,
                  "environment::prefilterRadiance(): levelCount must be in [2, 15]");
  SHADELAB_ASSERT(map.width > 0 && map.height > 0, "environment::prefilterRadiance(): empty map");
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
  out.atlas.assign(std::size_t(out.atlasWidth) * std::size_t(out.atlasHeight) * 3, 0.0f);

  const SourceLookup lookup(map);
  // Half the map's resolution (four faces span its width): coarse enough that nearly every
  // texel receives a map texel, fine enough for the sharpest sampled level.
  const SourceCube cube(map, std::clamp(nextPowerOfTwo(map.width / 8.0), 8, base));
  std::vector<std::vector<LobeSample>> samples(std::size_t(out.levelCount + 1));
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
    else  // wider lobes meet more of the map's bright spots: up to 4x the samples
      samples[std::size_t(i)] =
          lobeSamples(out.roughness(i), int(float(settings.samples) * std::clamp(alpha / (1.0f / 64.0f), 1.0f, 4.0f)),
                      cube, settings);
  }

  // One task per (level, face, bordered row).
  struct Row {
    int level, face, k;
  };
  std::vector<Row> rows;
  for (int i = 0; i <= out.levelCount; ++i)
    for (int face = 0; face < 6; ++face)
      for (int k = 0; k < out.levelSize[std::size_t(i)] + 2; ++k) rows.push_back({i, face, k});
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows.size(), 4), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t ri = r.begin(); ri != r.end(); ++ri) {
      const Row row = rows[ri];
      const int n = out.levelSize[std::size_t(row.level)];
      const float t = (float(row.k) - 0.5f) / float(n);
      float* dst = &out.atlas[3 * ((std::size_t(out.levelY[std::size_t(row.level)]) + std::size_t(row.k)) *
                                       std::size_t(out.atlasWidth) +
                                   std::size_t(row.face) * std::size_t(n + 2))];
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
      for (int j = 0; j < n + 2; ++j) {
        const float s = (float(j) - 0.5f) / float(n);
        glm::vec3 c(0.0f);
        if (row.level == 0) {
          const float h = 0.25f / float(n);
          for (int q = 0; q < 4; ++q)
            c += lookup(cubeFaceDirection(row.face, s + ((q & 1) ? h : -h), t + ((q & 2) ? h : -h)));
          c *= 0.25f;
        } else {
          const glm::vec3 d = cubeFaceDirection(row.face, s, t);
          const glm::vec3 up = std::abs(d.y) < 0.999f ? glm::vec3(0.0f, 1.0f, 0.0f) : glm::vec3(1.0f, 0.0f, 0.0f);
          const glm::vec3 tx = glm::normalize(glm::cross(up, d));
          const glm::vec3 ty = glm::cross(d, tx);
          float weight = 0.0f;
          for (const LobeSample& ls : samples[std::size_t(row.level)]) {
            c += ls.weight * cube.sample(tx * ls.l.x + ty * ls.l.y + d * ls.l.z, ls.mip);
            weight += ls.weight;
          }
          c /= std::max(weight, 1e-30f);
        }
        dst[3 * j] = c.x;
        dst[3 * j + 1] = c.y;
        dst[3 * j + 2] = c.z;
      }
    }
  });
  return out;
}

}  // namespace shadelab::environment
