// The order in which both backends draw a scene's items, so they blend identically: opaque
// items first in scene order; then items with opacity < 1 (or glTF alpha mode BLEND; MASK
// counts as opaque) sorted back to front by the eye
// distance of their world-space bounds' centre, each drawn back faces first, then front
// faces (with culling on), so a closed transparent shape composites its far side first.
// Double-sided items (scene/back_sides.h: a blended one follows its back side, at the same
// distance) cull back faces whatever the render's cull mode.
// Header-only: both backends include it without linking each other.
#pragma once

#include <shadelab/scene/prepared_scene.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <vector>

namespace shadelab::render {

enum class CullFace { None, Back, Front };

struct DrawStep {
  std::size_t item = 0;
  CullFace cull = CullFace::Back;
  bool blend = false;
};

inline std::vector<DrawStep> drawOrder(const scene::PreparedScene& scene) {
  const CullFace sceneCull = scene.render.cull == scene::CullMode::Back ? CullFace::Back : CullFace::None;
  std::vector<DrawStep> steps;
  std::vector<std::pair<float, std::size_t>> transparent;
  for (std::size_t i = 0; i < scene.items.size(); ++i) {
    const scene::DrawItem& item = scene.items[i];
    if (!scene::isBlended(item)) {
      steps.push_back({i, item.material.doubleSided ? CullFace::Back : sceneCull, false});
    } else {
      const glm::vec3 centre =
          glm::vec3(item.worldFromObject * glm::vec4(geometry::computeBounds(*item.mesh).center(), 1.0f));
      transparent.emplace_back(glm::distance(centre, scene.eye), i);
    }
  }
  // Farthest first; ties keep scene order (stable).
  std::stable_sort(transparent.begin(), transparent.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  for (const auto& [distance, i] : transparent) {
    if (scene.items[i].material.doubleSided) {
      steps.push_back({i, CullFace::Back, true});
    } else if (sceneCull == CullFace::Back) {
      steps.push_back({i, CullFace::Front, true});
      steps.push_back({i, CullFace::Back, true});
    } else {
      steps.push_back({i, CullFace::None, true});
    }
  }
  return steps;
}

}  // namespace shadelab::render
