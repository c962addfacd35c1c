// Light-space shadow maps fitted to a prepared scene: which lights cast shadows, which map
// layers they use, the matrices that render each layer and the parameters the lookup
// (shaders/shading/shadow.glsl) reads. Pure math on the PreparedScene, shared by both
// backends so that they render and sample the very same maps (docs/shadows.md).
#pragma once

#include <shadelab/scene/prepared_scene.h>
#include <shadelab/shading/shadow.h>

#include <glm/mat4x4.hpp>

#include <array>
#include <string>
#include <vector>

namespace shadelab::scene {

// At most this many lights cast shadows (the GL backend's uniform arrays).
inline constexpr int kMaxShadowLights = 8;
// A spot whose outer cone is wider than this (half-angle, degrees) gets a cube map, as a
// point light does: one perspective map would spend its texels at the rim.
inline constexpr float kMaxPerspectiveSpotCone = 60.0f;

struct LightShadow {
  std::size_t light = 0;  // index into PreparedScene::lights
  ShadowSettings settings;
  shading::ShadowLight params{};  // what the lookup reads; params.layer is the first layer
  int layerCount = 0;             // 1 (directional, spot), 6 (point: +x -x +y -y +z -z), 0 (exact)
  // Renders layer params.layer + i (i < layerCount): world -> clip, GL conventions, drawn
  // into the texels [0, mapSize)^2 of that layer, storing shading::shadowDepth().
  std::array<glm::mat4, 6> layerClipFromWorld{};
  float near = 0.0f, far = 0.0f;  // the fitted depth range, world units (orthographic: along the direction)
};

struct ShadowSetup {
  std::vector<LightShadow> lights;  // in scene light order
  std::vector<int> lightShadow;     // per PreparedScene light: index into `lights`, or -1
  int layerCount = 0;               // map layers in all (exact lights have none)
  int layerSize = 0;                // the largest map_size: every layer is layerSize^2 texels
  bool hasMaps() const { return layerCount > 0; }
  bool hasExact() const;  // some light uses filter "exact"
};

// Fits every shadow-casting light's map to the scene's geometry (all items' world-space
// vertices; every item casts, transparent ones as if opaque):
// - directional: an orthographic box aligned with the light, its x, y and depth ranges the
//   extremes of the vertices' projections, widened by a texel on each side (and the depth
//   range by 1% of the box's size) so nothing lies on its boundary;
// - spot (outer cone <= kMaxPerspectiveSpotCone): a square perspective frustum along the
//   spot's axis whose inscribed cone is the outer cone, widened by a texel;
// - point (and wider spots): six 90-degree cube faces.
// Perspective and cube maps: far = 1.01 x the largest vertex distance from the light,
// near = far / 1000 (casters nearer the light than that are clipped).
// Ambient lights and lights without `shadows` get none. An empty scene gets a unit box.
// Throws Error(BadInput) "<file>: lights[i].shadows: at most 8 lights may cast shadows ..."
// when more than kMaxShadowLights lights have shadows.
ShadowSetup computeShadowSetup(const PreparedScene& scene);

// A name per map layer, for debug images: "light1" (lights[1]), "light2-px" .. "light2-nz"
// for a cube's faces +x -x +y -y +z -z.
std::vector<std::string> shadowLayerNames(const ShadowSetup& setup);

}  // namespace shadelab::scene
