// Where a shadow ray starts, part of the render contract (render/backend.h): the CPU
// backend's exact shadows (render/cpu/exact_shadows.h) and the lab's ground truth
// (lab/exact.h) cast theirs from the same point. Header-only.
#pragma once

#include <shadelab/scene/prepared_scene.h>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace shadelab::render {

// How far shadow rays start above the surface, as a fraction of the scene's extent
// (shadowRayLift). Where two facets of a tessellated curved surface meet in a concave edge
// and the light grazes them, the flat facets really do shadow each other within about a
// thousandth of a unit of the edge, which the smooth shading normals do not show (the
// facets' own "shadow terminator"): dotted lines along the edges of a torus. The few-ulp
// offset of offsetRayOrigin cannot clear that; renderers' shadow epsilons work as this lift
// does. Occluders nearer than the lift are missed.
inline constexpr float kFacetLift = 1e-4f;

// Wachter & Binder 2019, "A Fast and Robust Method for Avoiding Self-Intersection" (Ray
// Tracing Gems, ch. 6): p moved along n by 256 units in the last place of each coordinate
// (1/65536 absolute near the origin), so a ray from it does not hit the surface p lies on.
inline glm::vec3 offsetRayOrigin(glm::vec3 p, glm::vec3 n) {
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

// kFacetLift of the diagonal of the scene's world-space bounds (every item's vertices).
inline float shadowRayLift(const scene::PreparedScene& scene) {
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (const scene::DrawItem& item : scene.items)
    for (const glm::vec3& p : item.mesh->positions) {
      const glm::vec3 world(item.worldFromObject * glm::vec4(p, 1.0f));
      lo = glm::min(lo, world);
      hi = glm::max(hi, world);
    }
  return lo.x <= hi.x ? kFacetLift * glm::length(hi - lo) : 0.0f;
}

// The origin of a shadow ray from surface point p: lifted by `lift` (shadowRayLift) along
// ng, the unit geometric normal on the side of the shading normal (so that a surface facing
// away from the light shadows itself), then offsetRayOrigin.
inline glm::vec3 shadowRayOrigin(glm::vec3 p, glm::vec3 ng, float lift) { return offsetRayOrigin(p + lift * ng, ng); }

}  // namespace shadelab::render
