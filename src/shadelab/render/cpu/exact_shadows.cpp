#include <shadelab/render/cpu/exact_shadows.h>

#include <glm/geometric.hpp>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace shadelab::render::cpu {

glm::vec3 offsetRayOrigin(glm::vec3 p, glm::vec3 n) {
  constexpr float kOrigin = 1.0f / 32.0f;
  constexpr float kFloatScale = 1.0f / 65536.0f;
  constexpr float kIntScale = 256.0f;
  glm::vec3 out;
  for (int a = 0; a < 3; ++a) {
    const std::int32_t offset = std::int32_t(kIntScale * n[a]);
    const std::int32_t bits = std::bit_cast<std::int32_t>(p[a]);
    const float moved = std::bit_cast<float>(bits + (p[a] < 0.0f ? -offset : offset));
    out[a] = std::abs(p[a]) < kOrigin ? p[a] + kFloatScale * n[a] : moved;
  }
  return out;
}

ExactShadows::ExactShadows(const scene::PreparedScene& scene)
    : m_bvh(Bvh::fromScene(scene)), m_lift(kFacetLift * m_bvh.extent()) {}

float ExactShadows::visibility(const shading::PunctualLight& light, glm::vec3 p, glm::vec3 ng) const {
  if (light.type == shading::LIGHT_AMBIENT) return 1.0f;
  const glm::vec3 origin = offsetRayOrigin(p + m_lift * ng, ng);
  if (light.type == shading::LIGHT_DIRECTIONAL)
    return m_bvh.occluded(origin, -light.direction, std::numeric_limits<float>::infinity()) ? 0.0f : 1.0f;
  return m_bvh.occluded(origin, light.position - origin, 1.0f) ? 0.0f : 1.0f;
}

}  // namespace shadelab::render::cpu
