// The specular half of the split sum (Karis 2013, "Real Shading in Unreal Engine 4"): the
// map's radiance prefiltered with GGX lobes of increasing roughness, one cube per level,
// under the split sum's assumption n = v = r, in the atlas layout shaders/shading/
// environment.glsl documents and samples. Computed once on the CPU; both backends sample
// the same texels.
#pragma once

#include <shadelab/environment/equirect.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace shadelab::environment {

inline constexpr int kMaxRadianceLevels = 16;  // shading::ENVIRONMENT_MAX_LEVELS

struct PrefilterSettings {
  int levelCount = 9;                  // levels of PrefilteredRadiance::roughness(i); [2, 15]
  int baseSize = 0;                    // level 0's cube side; 0: nextpow2(width / 4) in [8, 512]
  float texelsPerAlpha = 4.0f;         // level i's side: the power of two >= this / alpha_i,
  float sampledTexelsPerAlpha = 2.0f;  // (this for sampled levels), in [smallestLevel, baseSize]
  int smallestLevel = 16;
  float sourceTexelsPerAlpha = 3.14159265f;  // quadrature levels read the source mip of side >= this / alpha
  int samples = 64;                          // GGX samples per texel of sampled levels: this x max(1, 64 alpha)^1.5
  float mipBias = 0.0f;                      // added to the source mip a sample's solid angle selects
  int coarsestMip = 8;                       // the smallest source cube side read
};

struct PrefilteredRadiance {
  int levelCount = 0;                               // radiance levels; [levelCount] is the irradiance
  std::array<int, kMaxRadianceLevels> levelSize{};  // cube side N of each level
  std::array<int, kMaxRadianceLevels> levelY{};     // the atlas row where each level starts
  int atlasWidth = 0;
  int atlasHeight = 0;
  std::vector<float> atlas;  // atlasWidth x atlasHeight RGB triples, row 0 first

  // The perceptual roughness of a level: the inverse of shading::environmentLevelOfRoughness,
  // 1 - sqrt(1 - level / (levelCount - 1)).
  float roughness(int level) const {
    return 1.0f - std::sqrt(std::max(1.0f - float(level) / float(levelCount - 1), 0.0f));
  }
};

// Level 0 (roughness 0) is the map itself resampled: each texel the mean of 2 x 2 bilinear
// lookups (shading::environmentSource) at the quarter points of its face square. Level
// i >= 1 is the mean of L under the cook-torrance lobe D(h) V (n.l) with n = v = d, the
// texel's direction, computed in one of two ways:
// - narrow lobes (alpha < 0.1): importance sampled, sum over GGX half vectors h (Hammersley
//   points, Walter et al. 2007's sampling, about d) of V (n.l) L(l) / sum of V (n.l),
//   l = reflect(-d, h), each L read from a cube of the map at the mip whose texel solid
//   angle matches the sample's, 1 / (samples pdf(l)) with pdf(l) = D(h) / 4 (the
//   source-mip selection of Colbert & Krivanek 2007, GPU Gems 3 chapter 20, which keeps
//   bright spots from breaking into points; their + 1 in `mipBias` blurs the lobe past its
//   width: on the studio preset the levels' mean erred by 2.6% at roughness 0.125 with it,
//   1.5% without), more samples for wider lobes (sampledLevelSamples). Each texel's sample
//   pattern is rotated into a frame about d whose tangent follows +Y, smooth everywhere but
//   at the poles.
// - wide lobes: by quadrature over every texel of the cube's mip whose texels are at most
//   alpha / pi wide. A few dozen samples of a wide lobe meet a probe's bright lamps at
//   random (on royal_esplanade they erred by up to 40% at roughness 1); the levels are small
//   there, so summing over a mip that resolves the lobe costs less than enough samples.
// After the last level, one more: the irradiance E(d) / pi, the mean of L weighted by
// (n.l) (a quadrature over the cube's 16 x 16 mip), 32 texels a side.
// The cube is built by splatting the map's texels with their solid angles (each cube texel
// the mean of the map texels whose centres it holds) at the map's resolution; each coarser
// mip's texel is likewise the mean of every map texel its four texels received, so that a
// bright light keeps its power in the mips the quadratures read; every face bordered.
PrefilteredRadiance prefilterRadiance(const EquirectMap& map, const PrefilterSettings& settings = {});

// How the sampled levels read the source cube: four bilinear lookups to a vector register
// (what prefilterRadiance does), or one at a time, the reference those equal bit for bit.
enum class SampledLookups { FourAtATime, OneAtATime };
PrefilteredRadiance prefilterRadiance(const EquirectMap& map, const PrefilterSettings& settings,
                                      SampledLookups lookups);

// The level sizes and atlas layout prefilterRadiance(map, settings) has, without the atlas.
PrefilteredRadiance prefilterLayout(const EquirectMap& map, const PrefilterSettings& settings = {});

// The unit direction of face coordinates (s, t) in [0, 1] of cube face `face`: the inverse
// of shading::cubeFaceAxes (s = (sc / ma + 1) / 2, t = (tc / ma + 1) / 2).
glm::vec3 cubeFaceDirection(int face, float s, float t);

}  // namespace shadelab::environment
