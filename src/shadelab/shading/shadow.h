// Shadow-map lookup and filtering for C++: shaders/shading/shadow.glsl, shared with GLSL.
// Part 1 (ShadowLight, ShadowCoord, cubeFaceAxes, shadowDepth, ...) is included at namespace
// scope; part 2 (the filters) inside ShadowSampler, whose shadowTexel reads maps in memory.
#pragma once

#include <shadelab/shading/shading.h>  // cubeFaceAxes, cubeFaceOf (shading/cube_face.glsl)

#include <glm/mat4x4.hpp>

#include <cstddef>

namespace shadelab::shading {

using glm::abs;
using glm::ceil;
using glm::floor;
using glm::mat4;

#define SL_SHADOW_PART 1
#include "shading/shadow.glsl"
#undef SL_SHADOW_PART

// Reads shadow maps held in memory: `texels` holds layers of layerSize x layerSize floats,
// layer after layer, each row after row from y = 0 (the light's window bottom row) up, as
// the GL backend's texture array stores them. Not owning; the filters (shadowVisibility,
// shadowPcf, shadowPcss, shadowTap) are its (non-const) members.
struct ShadowSampler {
  const float* texels = nullptr;
  int layerSize = 0;

  float shadowTexel(int layer, int x, int y) const {
    return texels[(std::size_t(layer) * std::size_t(layerSize) + std::size_t(y)) * std::size_t(layerSize) +
                  std::size_t(x)];
  }

#define SL_SHADOW_PART 2
#include "shading/shadow.glsl"
#undef SL_SHADOW_PART
};

}  // namespace shadelab::shading
