#include <shadelab/scene/back_sides.h>

#include <algorithm>

namespace shadelab::scene {

geometry::Mesh backSideOf(const geometry::Mesh& mesh) {
  geometry::Mesh back = mesh;
  for (std::size_t i = 0; i + 2 < back.indices.size(); i += 3) std::swap(back.indices[i + 1], back.indices[i + 2]);
  for (glm::vec3& n : back.normals) n = -n;
  for (glm::vec4& t : back.tangents) t = -t;
  return back;
}

void BackSides::prune() {
  std::erase_if(m_meshes, [](const auto& entry) { return entry.second.first.expired(); });
}

const PreparedScene& BackSides::expand(const PreparedScene& scene) {
  prune();
  const auto doubleSided = [](const DrawItem& item) { return item.material.doubleSided; };
  if (std::none_of(scene.items.begin(), scene.items.end(), doubleSided)) return scene;
  m_expanded = scene;
  m_expanded.items.clear();
  m_expanded.items.reserve(2 * scene.items.size());
  for (const DrawItem& item : scene.items) {
    if (item.material.doubleSided) {
      auto& cached = m_meshes[item.mesh.get()];
      if (cached.first.lock() != item.mesh) {
        cached.first = item.mesh;
        cached.second = std::make_shared<const geometry::Mesh>(backSideOf(*item.mesh));
      }
      DrawItem back = item;
      back.name += " (back side)";
      back.mesh = cached.second;
      back.primitive.reset();  // not the analytic surface: its normals point inward
      // Blended: the back side composites first. Opaque: after the item, so that the insides
      // of a closed mesh fail the depth test instead of being shaded and then covered.
      if (!isBlended(item)) m_expanded.items.push_back(item);
      m_expanded.items.push_back(std::move(back));
      if (isBlended(item)) m_expanded.items.push_back(item);
      continue;
    }
    m_expanded.items.push_back(item);
  }
  return m_expanded;
}

}  // namespace shadelab::scene
