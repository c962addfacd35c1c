// Double-sided materials (glTF 2.0 specification 3.9.6 `doubleSided`; the scene format's
// `double_sided`): "back-face culling is disabled and double-sided lighting is enabled. The
// back-face must have its normals reversed before the lighting equation is evaluated."
//
// Both backends draw such an item as two: the item and its back side, a copy whose triangles
// wind the other way and whose normals and tangents (xyz and handedness) are negated, each
// with back faces culled (render::drawOrder). Where the item shows its back, the
// copy shows its front: the same coverage, depths and interpolation, lit with the reversed
// shading frame (-t, -b, -n) that the glTF Sample Viewer uses for back faces, by every
// shading frequency unchanged (flat's face normal of the reversed winding is the reversed
// face normal). A blended double-sided item composites its back side before its front.
#pragma once

#include <shadelab/scene/prepared_scene.h>

#include <map>
#include <memory>
#include <utility>

namespace shadelab::scene {

// The back side of `mesh`: indices (a, b, c) become (a, c, b), normals and tangents negated
// (tangent.w too, so that the bitangent cross(n, t) w is negated as well); positions and UVs
// unchanged.
geometry::Mesh backSideOf(const geometry::Mesh& mesh);

// What a backend draws for a prepared scene: its back sides made, and kept from frame to
// frame while their front meshes live, so that a backend's caches keyed by mesh (GL buffers,
// the BVH of exact shadows) keep hitting.
class BackSides {
 public:
  // `scene` itself when no item's material is double-sided; otherwise a copy, valid until the
  // next call, in which each double-sided item has its back side (named "<name> (back
  // side)", the same material, textures and transform) next to it: after an opaque item
  // (the depth test then rejects a closed mesh's insides before they are shaded), before a
  // blended one (composited first).
  const PreparedScene& expand(const PreparedScene& scene);
  // Drops the back sides of meshes that no longer live (expand does so too).
  void prune();

 private:
  PreparedScene m_expanded;
  std::map<const geometry::Mesh*, std::pair<std::weak_ptr<const geometry::Mesh>, std::shared_ptr<const geometry::Mesh>>>
      m_meshes;
};

}  // namespace shadelab::scene
