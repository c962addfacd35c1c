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
// environmentRadiance, environmentSource and environmentBackground are its members. A texel's
// offset is computed in `Offset`: std::size_t (EnvironmentSampler) for maps of any size, or
// int for loops over many lookups (the form GCC vectorizes into gathers), which only maps of
// under 2^31 floats allow (fitsIntOffsets).
template <class Offset>
struct EnvironmentSamplerOf {
  const float* atlas = nullptr;
  int atlasWidth = 0;
  const float* source = nullptr;
  int sourceWidth = 0;

  vec3 environmentTexel(int x, int y) const {
    const Offset k = Offset(3) * (Offset(y) * Offset(atlasWidth) + Offset(x));
    return vec3(atlas[k], atlas[k + 1], atlas[k + 2]);
  }
  vec3 environmentSourceTexel(int x, int y) const {
    const Offset k = Offset(3) * (Offset(y) * Offset(sourceWidth) + Offset(x));
    return vec3(source[k], source[k + 1], source[k + 2]);
  }

#define SL_ENVIRONMENT_PART 2
#include "shading/environment.glsl"
#undef SL_ENVIRONMENT_PART
};

using EnvironmentSampler = EnvironmentSamplerOf<std::size_t>;

// The atlas rows of `e` (its last level, the irradiance, ends the atlas: environment.glsl).
inline int atlasHeight(const EnvironmentLight& e) { return e.levelY[e.levelCount] + e.levelSize[e.levelCount] + 2; }

// Whether every texel offset of s's maps fits an int, so that EnvironmentSamplerOf<int> may
// read them.
inline bool fitsIntOffsets(const EnvironmentSampler& s, const EnvironmentLight& e) {
  const long long limit = 0x7fffffffLL;
  return 3LL * s.atlasWidth * atlasHeight(e) <= limit && 3LL * s.sourceWidth * e.sourceHeight <= limit;
}

// s reading with int offsets (only where fitsIntOffsets).
inline EnvironmentSamplerOf<int> withIntOffsets(const EnvironmentSampler& s) {
  return {s.atlas, s.atlasWidth, s.source, s.sourceWidth};
}

// An environment light with its maps, as C++ callers light with it (shading::shadeAll, the
// CPU backend's kernels); environment::Environment::sampler and shadingLight fill it.
struct EnvironmentShading {
  EnvironmentLight light{};
  mutable EnvironmentSampler sampler{};  // its lookups are non-const members; they change nothing
};

}  // namespace shadelab::shading
