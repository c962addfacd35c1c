// Exact hard shadows, the ground truth for shadow maps (filter "exact"): one shadow ray per
// shaded point against every triangle of the scene (a Bvh). docs/shadows.md.
#pragma once

#include <shadelab/render/cpu/bvh.h>
#include <shadelab/shading/shading.h>

#include <glm/vec3.hpp>

namespace shadelab::render::cpu {

// Wachter & Binder 2019, "A Fast and Robust Method for Avoiding Self-Intersection" (Ray
// Tracing Gems, ch. 6): p moved along n by 256 units in the last place of each coordinate
// (1/65536 absolute near the origin), so a ray from it does not hit the surface p lies on.
glm::vec3 offsetRayOrigin(glm::vec3 p, glm::vec3 n);

class ExactShadows {
 public:
  // Builds the BVH over the scene's world-space triangles (every item casts, transparent
  // ones as if opaque, as with shadow maps).
  explicit ExactShadows(const scene::PreparedScene& scene);

  // 1 when nothing lies between p and the light, else 0. The ray starts at
  // offsetRayOrigin(p + lift() ng, ng), ng the unit geometric normal on the side of the
  // shading normal (so a surface facing away from the light shadows itself); it runs to the
  // light's position (point, spot) or to infinity against `direction` (directional).
  // Ambient: 1.
  float visibility(const shading::PunctualLight& light, glm::vec3 p, glm::vec3 ng) const;

  // How far shadow rays start above the surface: kFacetLift of the scene's extent. Where
  // two facets of a tessellated curved surface meet in a concave edge and the light grazes
  // them, the flat facets really do shadow each other within about a thousandth of a unit
  // of the edge, which the smooth shading normals do not show (the facets' own "shadow
  // terminator"): dotted lines along the edges of a torus. The few-ulp offset of
  // offsetRayOrigin cannot clear that; renderers' shadow epsilons work as this lift does.
  // Occluders nearer than the lift are missed.
  static constexpr float kFacetLift = 1e-4f;
  float lift() const { return m_lift; }

  const Bvh& bvh() const { return m_bvh; }

 private:
  Bvh m_bvh;
  float m_lift = 0.0f;
};

}  // namespace shadelab::render::cpu
