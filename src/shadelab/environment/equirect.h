// An equirectangular environment map: radiance over the sphere of directions, in three.js's
// mapping (shading::equirectUv in shaders/shading/environment.glsl): column x covers
// u in [x, x + 1) / width, row y covers v in (1 - (y + 1) / height, 1 - y / height], row 0
// being the top (v = 1, +Y). Linear RGB radiance, >= 0 and finite.
#pragma once

#include <glm/vec3.hpp>

#include <cstddef>
#include <vector>

namespace shadelab::environment {

struct EquirectMap {
  int width = 0;
  int height = 0;
  std::vector<float> texels;  // width x height RGB triples, row 0 first

  EquirectMap() = default;
  EquirectMap(int w, int h) : width(w), height(h), texels(std::size_t(w) * std::size_t(h) * 3, 0.0f) {}

  glm::vec3 at(int x, int y) const {
    const float* p = &texels[3 * (std::size_t(y) * std::size_t(width) + std::size_t(x))];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, glm::vec3 c) {
    float* p = &texels[3 * (std::size_t(y) * std::size_t(width) + std::size_t(x))];
    p[0] = c.x;
    p[1] = c.y;
    p[2] = c.z;
  }
};

// The unit direction at map coordinates (u, v): the inverse of shading::equirectUv,
// (cos(phi) cos(beta), sin(beta), sin(phi) cos(beta)) with phi = 2 pi (u - 0.5) and
// beta = pi (v - 0.5).
glm::vec3 equirectDirection(float u, float v);

// The direction through the centre of texel (x, y).
glm::vec3 texelDirection(const EquirectMap& map, int x, int y);

// texelDirection for every texel of a map, from one sine and cosine per column and per row
// (the same values, without four calls to the trigonometric functions per texel).
class EquirectAngles {
 public:
  explicit EquirectAngles(const EquirectMap& map);
  glm::vec3 direction(int x, int y) const {
    const std::size_t i = std::size_t(x), j = std::size_t(y);
    return glm::vec3(float(m_cosPhi[i] * m_cosBeta[j]), float(m_sinBeta[j]), float(m_sinPhi[i] * m_cosBeta[j]));
  }

 private:
  std::vector<double> m_cosPhi, m_sinPhi, m_cosBeta, m_sinBeta;
};

// The solid angle of one texel of row y (every texel of a row has the same):
// (2 pi / width) (sin(beta_top) - sin(beta_bottom)); the rows' sum over the map is 4 pi.
double texelSolidAngle(const EquirectMap& map, int y);

}  // namespace shadelab::environment
