#include <shadelab/environment/presets.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace shadelab::environment {

namespace {

// A rectangle on one wall of the room [-1, 1]^3: the wall's axis (0 x, 1 y, 2 z) and side
// (+1, -1), the rectangle's extent in the wall's two other coordinates (in axis order),
// and its radiance.
struct Panel {
  int axis;
  float side;
  float lo0, hi0, lo1, hi1;
  glm::vec3 radiance;
};

constexpr float kEdge = 0.04f;

const Panel kPanels[] = {
    {1, +1.0f, -0.45f, 0.45f, -0.45f, 0.45f, glm::vec3(5.0f)},              // ceiling: x, z
    {2, +1.0f, -0.95f, -0.15f, 0.15f, 0.85f, glm::vec3(9.0f, 8.8f, 8.4f)},  // key, front: x, y
    {0, -1.0f, 0.0f, 0.7f, -0.7f, 0.3f, glm::vec3(3.2f, 3.3f, 3.5f)},       // fill, -X: y, z
    {2, -1.0f, -0.8f, 0.8f, 0.35f, 0.6f, glm::vec3(4.0f)},                  // rim, back: x, y
    {0, +1.0f, -0.3f, 0.65f, -0.12f, 0.12f, glm::vec3(2.5f)},               // strip, +X: y, z
};

float soft(float x, float lo, float hi) {
  const auto step = [](float a) {
    const float t = std::clamp(a / kEdge + 0.5f, 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
  };
  return step(x - lo) * step(hi - x);
}

glm::vec3 studioRadiance(glm::vec3 d) {
  const glm::vec3 a = glm::abs(d);
  const int axis = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
  const glm::vec3 p = d / a[axis];  // on the wall
  const float side = p[axis];
  // Grey walls: a darker floor, a brighter ceiling, in between a gradient with height.
  glm::vec3 c = axis == 1 ? glm::vec3(side > 0.0f ? 0.62f : 0.2f) : glm::vec3(0.3f + 0.18f * (p.y + 1.0f) * 0.5f);
  for (const Panel& panel : kPanels) {
    if (panel.axis != axis || panel.side != side) continue;
    const int i0 = axis == 0 ? 1 : 0;
    const int i1 = axis == 2 ? 1 : 2;
    const float w = soft(p[i0], panel.lo0, panel.hi0) * soft(p[i1], panel.lo1, panel.hi1);
    c = glm::mix(c, panel.radiance, w);
  }
  return c;
}

}  // namespace

EquirectMap uniformEnvironment() {
  // Fine enough that the spherical harmonics' quadrature over texel centres is exact to 1e-4.
  EquirectMap map(256, 128);
  std::fill(map.texels.begin(), map.texels.end(), 1.0f);
  return map;
}

EquirectMap studioEnvironment() {
  constexpr int kSamples = 4;
  EquirectMap map(512, 256);
  // equirectDirection(u, v) at every sample's u and v, from one sine and cosine per sample
  // column and per sample row (the same doubles).
  std::vector<double> cosPhi, sinPhi, cosBeta, sinBeta;
  for (int x = 0; x < map.width; ++x)
    for (int i = 0; i < kSamples; ++i) {
      const float u = (float(x) + (float(i) + 0.5f) / kSamples) / float(map.width);
      const double phi = 2.0 * M_PI * (double(u) - 0.5);
      cosPhi.push_back(std::cos(phi));
      sinPhi.push_back(std::sin(phi));
    }
  for (int y = 0; y < map.height; ++y)
    for (int j = 0; j < kSamples; ++j) {
      const float v = 1.0f - (float(y) + (float(j) + 0.5f) / kSamples) / float(map.height);
      const double beta = M_PI * (double(v) - 0.5);
      cosBeta.push_back(std::cos(beta));
      sinBeta.push_back(std::sin(beta));
    }
  tbb::parallel_for(0, map.height, [&](int y) {
    for (int x = 0; x < map.width; ++x) {
      glm::vec3 sum(0.0f);
      for (int j = 0; j < kSamples; ++j)
        for (int i = 0; i < kSamples; ++i) {
          const std::size_t c = std::size_t(x * kSamples + i), r = std::size_t(y * kSamples + j);
          sum += studioRadiance(
              glm::vec3(float(cosPhi[c] * cosBeta[r]), float(sinBeta[r]), float(sinPhi[c] * cosBeta[r])));
        }
      map.set(x, y, sum / float(kSamples * kSamples));
    }
  });
  return map;
}

std::optional<EquirectMap> environmentPreset(std::string_view name) {
  if (name == "uniform") return uniformEnvironment();
  if (name == "studio") return studioEnvironment();
  return std::nullopt;
}

std::vector<std::string> environmentPresetNames() { return {"uniform", "studio"}; }

}  // namespace shadelab::environment
