#include <shadelab/render/cpu/exact_shadows.h>

#include <limits>

namespace shadelab::render::cpu {

ExactShadows::ExactShadows(const scene::PreparedScene& scene)
    : m_bvh(Bvh::fromScene(scene)), m_lift(shadowRayLift(scene)) {}

float ExactShadows::visibility(const shading::PunctualLight& light, glm::vec3 p, glm::vec3 ng) const {
  if (light.type == shading::LIGHT_AMBIENT) return 1.0f;
  const glm::vec3 origin = shadowRayOrigin(p, ng, m_lift);
  if (light.type == shading::LIGHT_DIRECTIONAL)
    return m_bvh.occluded(origin, -light.direction, std::numeric_limits<float>::infinity()) ? 0.0f : 1.0f;
  return m_bvh.occluded(origin, light.position - origin, 1.0f) ? 0.0f : 1.0f;
}

}  // namespace shadelab::render::cpu
