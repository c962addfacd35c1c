// Exact hard shadows, the ground truth for shadow maps (filter "exact"): one shadow ray per
// shaded point against every triangle of the scene (a Bvh). docs/shadows.md.
#pragma once

#include <shadelab/render/cpu/bvh.h>
#include <shadelab/render/shadow_ray.h>
#include <shadelab/shading/shading.h>

#include <glm/vec3.hpp>

namespace shadelab::render::cpu {

class ExactShadows {
 public:
  // Builds the BVH over the scene's world-space triangles (every item casts, transparent
  // ones as if opaque, as with shadow maps).
  explicit ExactShadows(const scene::PreparedScene& scene);

  // 1 when nothing lies between p and the light, else 0. The ray starts at
  // shadowRayOrigin(p, ng, lift()), ng the unit geometric normal on the side of the shading
  // normal; it runs to the light's position (point, spot) or to infinity against
  // `direction` (directional). Ambient: 1.
  float visibility(const shading::PunctualLight& light, glm::vec3 p, glm::vec3 ng) const;

  float lift() const { return m_lift; }  // the scene's shadowRayLift
  const Bvh& bvh() const { return m_bvh; }

 private:
  Bvh m_bvh;
  float m_lift = 0.0f;
};

}  // namespace shadelab::render::cpu
