#include <shadelab/environment/equirect.h>

#include <shadelab/shading/shading.h>

#include <cmath>

namespace shadelab::environment {

glm::vec3 equirectDirection(float u, float v) {
  const double phi = 2.0 * M_PI * (double(u) - 0.5);
  const double beta = M_PI * (double(v) - 0.5);
  return glm::vec3(float(std::cos(phi) * std::cos(beta)), float(std::sin(beta)), float(std::sin(phi) * std::cos(beta)));
}

glm::vec3 texelDirection(const EquirectMap& map, int x, int y) {
  return equirectDirection((float(x) + 0.5f) / float(map.width), 1.0f - (float(y) + 0.5f) / float(map.height));
}

EquirectAngles::EquirectAngles(const EquirectMap& map) {
  // texelDirection's u and v (floats), then equirectDirection's angles (doubles).
  for (int x = 0; x < map.width; ++x) {
    const double phi = 2.0 * M_PI * (double((float(x) + 0.5f) / float(map.width)) - 0.5);
    m_cosPhi.push_back(std::cos(phi));
    m_sinPhi.push_back(std::sin(phi));
  }
  for (int y = 0; y < map.height; ++y) {
    const double beta = M_PI * (double(1.0f - (float(y) + 0.5f) / float(map.height)) - 0.5);
    m_cosBeta.push_back(std::cos(beta));
    m_sinBeta.push_back(std::sin(beta));
  }
}

double texelSolidAngle(const EquirectMap& map, int y) {
  const double top = M_PI * (0.5 - double(y) / double(map.height));
  const double bottom = M_PI * (0.5 - double(y + 1) / double(map.height));
  return 2.0 * M_PI / double(map.width) * (std::sin(top) - std::sin(bottom));
}

}  // namespace shadelab::environment
