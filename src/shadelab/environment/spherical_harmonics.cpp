#include <shadelab/environment/spherical_harmonics.h>

#include <cmath>

namespace shadelab::environment {

std::array<double, 9> shBasis(glm::dvec3 d) {
  // sqrt(1 / 4 pi), sqrt(3 / 4 pi), sqrt(15 / 4 pi), sqrt(5 / 16 pi), sqrt(15 / 16 pi)
  const double c0 = 0.5 * std::sqrt(1.0 / M_PI), c1 = std::sqrt(3.0 / (4.0 * M_PI));
  const double c2 = std::sqrt(15.0 / (4.0 * M_PI)), c20 = std::sqrt(5.0 / (16.0 * M_PI));
  const double c22 = std::sqrt(15.0 / (16.0 * M_PI));
  return {c0,
          c1 * d.y,
          c1 * d.z,
          c1 * d.x,
          c2 * d.x * d.y,
          c2 * d.y * d.z,
          c20 * (3.0 * d.z * d.z - 1.0),
          c2 * d.x * d.z,
          c22 * (d.x * d.x - d.y * d.y)};
}

std::array<glm::dvec3, 9> projectRadiance(const EquirectMap& map) {
  const EquirectAngles angles(map);
  std::array<glm::dvec3, 9> sum{};
  for (int y = 0; y < map.height; ++y) {
    const double omega = texelSolidAngle(map, y);
    std::array<glm::dvec3, 9> row{};
    for (int x = 0; x < map.width; ++x) {
      const glm::dvec3 c(map.at(x, y));
      const std::array<double, 9> basis = shBasis(glm::dvec3(angles.direction(x, y)));
      for (int i = 0; i < 9; ++i) row[std::size_t(i)] += c * basis[std::size_t(i)];
    }
    for (int i = 0; i < 9; ++i) sum[std::size_t(i)] += row[std::size_t(i)] * omega;
  }
  return sum;
}

std::array<glm::vec3, 9> irradianceCoefficients(const std::array<glm::dvec3, 9>& radiance) {
  // A_l / pi per band: 1, 2/3, 1/4.
  constexpr double band[9] = {1.0, 2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.25, 0.25, 0.25, 0.25, 0.25};
  std::array<glm::vec3, 9> out{};
  for (std::size_t i = 0; i < 9; ++i) out[i] = glm::vec3(radiance[i] * band[i]);
  return out;
}

}  // namespace shadelab::environment
