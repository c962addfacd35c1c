// Image-based lighting for C++: shaders/shading/environment.glsl, shared with GLSL. Part 1
// (EnvironmentLight, equirectUv, shIrradiance, environmentLobes, ...) comes with
// shading/shading.h; part 2 (the lookups, shadeEnvironment, environmentBackground) is
// included here inside EnvironmentSampler, whose texel functions read the maps in memory.
// environment::Environment (src/shadelab/environment/environment.h) owns those maps and
// makes a sampler over them.
#pragma once

#include <shadelab/shading/shading.h>

#include <cstddef>

namespace shadelab::shading {

// Reads an environment's maps held in memory, as the GL backend's textures hold them:
// `atlas` is atlasWidth x atlasHeight RGB triples, row y = 0 first (the layout at the top of
// environment.glsl); `source` is sourceWidth x sourceHeight RGB triples, row 0 the map's top
// row (light.sourceWidth, light.sourceHeight). Not owning; shadeEnvironment,
// environmentRadiance, environmentSource and environmentBackground are its members.
struct EnvironmentSampler {
  const float* atlas = nullptr;
  int atlasWidth = 0;
  const float* source = nullptr;
  int sourceWidth = 0;

  vec3 environmentTexel(int x, int y) const {
    const float* p = atlas + 3 * (std::size_t(y) * std::size_t(atlasWidth) + std::size_t(x));
    return vec3(p[0], p[1], p[2]);
  }
  vec3 environmentSourceTexel(int x, int y) const {
    const float* p = source + 3 * (std::size_t(y) * std::size_t(sourceWidth) + std::size_t(x));
    return vec3(p[0], p[1], p[2]);
  }

#define SL_ENVIRONMENT_PART 2
#include "shading/environment.glsl"
#undef SL_ENVIRONMENT_PART
};

// An environment light with its maps, as C++ callers light with it (shading::shadeAll, the
// CPU backend's kernels); environment::Environment::sampler and shadingLight fill it.
struct EnvironmentShading {
  EnvironmentLight light{};
  mutable EnvironmentSampler sampler{};  // its lookups are non-const members; they change nothing
};

}  // namespace shadelab::shading
