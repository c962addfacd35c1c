// What each instruction set's kernels of shade_kernel.h (shade_kernel_<isa>.cpp, one
// translation unit each, so that a build compiles them side by side, and texture_lanes.cpp)
// share, included first there and nowhere else. How they vectorize (GCC 12, checked with
// -fopt-info-vec-optimized):
// - every loop runs over a fixed kLanes lanes of structure-of-arrays data, so there is no
//   remainder loop and a lane's result does not depend on its position;
// - the branches of shadeLight on the material's model and the light's type are taken out
//   of the lane loop by instantiating it per (model, light type): the loop's copy of the
//   material and light gets the constant model/type, so only that path is compiled; the
//   data-dependent branches that remain (n.l <= 0, x > 0 ? pow : 0, ...) are if-converted;
// - pow, exp, exp2 and log2 call glibc's vector math library (libmvec, declared below as
//   bits/math-vector.h declares them under -ffast-math), which the linker's libm.so
//   script pulls in as needed;
// - sqrt and the libmvec calls are vectorizable only when the compiler may assume that
//   math functions do not set errno: -fno-math-errno on this file (see docs/benchmarks.md).
//   Without it every loop still runs, one lane at a time: the same formulas, slower.
//   -fno-trapping-math (speculating a division that a branch guards) is set below.
// Neither option changes a result's value; the FMA contraction of the AVX2/AVX-512
// variants does, by an ulp here and there (the agreement with GL is unaffected).
// The AVX-512 table takes three kernels written by hand (avx512.h): the resolve's and the
// lane colours' 64-byte stores, and gouraud's colours eight fragments a vector.
// (GCC's pragma and simd attribute; clang, which the sanitizer builds use, has neither.)
#pragma once

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math")
#endif

#include <algorithm>
#include <array>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#if defined(__x86_64__) && defined(__GLIBC__) && !defined(__clang__)
extern "C" {
__attribute__((simd("notinbranch"))) float powf(float, float) noexcept;
__attribute__((simd("notinbranch"))) float expf(float) noexcept;
__attribute__((simd("notinbranch"))) float exp2f(float) noexcept;
__attribute__((simd("notinbranch"))) float log2f(float) noexcept;
}
#endif

#include <shadelab/render/cpu/shade_kernel.h>

#include <shadelab/core/error.h>
#include <shadelab/render/cpu/avx512.h>
#include <shadelab/render/sample_pattern.h>
#include <shadelab/shading/dfg.h>
#include <shadelab/shading/energy.h>
#include <shadelab/shading/frame.h>
#include <shadelab/shading/texture.h>

namespace shadelab::render::cpu {

namespace {

using shading::PunctualLight;
using shading::SurfaceMaterial;

// The visibility row of an unshadowed light.
alignas(64) const std::array<float, kLanes> kUnshadowed = [] {
  std::array<float, kLanes> a{};
  a.fill(1.0f);
  return a;
}();

// Zero rows: b of the models without a tangent frame (frameLanes writes zeros there,
// frameAndLightLanes nothing), and each lane's energy compensation where there is none.
alignas(64) const float kZeroLanes[3][kLanes] = {};

// Specializes a lane loop's copies of the material and the light to the model and light type
// it is instantiated for (-1: as the data says): with them constant, GCC compiles only that
// path of shadeLight. Cook-torrance without `Anisotropic` is the isotropic lobe. In place,
// and the loops' loads written out: GCC 12 leaves the tangent-frame models' loops scalar when
// the copies are returned or a lane's vectors are loaded through a helper
// (scripts/check-vectorization.sh lists the loops it leaves scalar).
template <int Model, bool Anisotropic>
inline void specializeMaterial(SurfaceMaterial& m, float compensation) {
  if constexpr (Model >= 0) m.model = Model;
  if constexpr (Model == shading::MODEL_COOK_TORRANCE && !Anisotropic) m.anisotropy = 0.0f;
  // Coated or sheened materials take Model -1 (shadeLanesBody, environmentLanes): a per-lane
  // layer test leaves cook-torrance's loops scalar.
  if constexpr (Model == shading::MODEL_COOK_TORRANCE) {
    m.clearcoat = 0.0f;
    m.sheenColor = glm::vec3(0.0f);
  }
  m.energyCompensation = compensation;
}

// A textured lane's material: the step's constants with the lane's texels applied
// (LaneTextures, shading/texture.glsl's texturedMaterial); in place, as specializeMaterial.
template <bool Textured>
inline void textureLane(SurfaceMaterial& m, const ShadeLanes& s, int i) {
  if constexpr (Textured) {
    const LaneTextures& t = s.textures;
    m = shading::texturedMaterial(m, glm::vec4(t.base[0][i], t.base[1][i], t.base[2][i], 1.0f),
                                  glm::vec4(0.0f, t.metallicRoughness[0][i], t.metallicRoughness[1][i], 0.0f));
  }
}

template <int Model, bool Anisotropic, int LightType>
inline void specializeLane(SurfaceMaterial& m, PunctualLight& l, float compensation) {
  specializeMaterial<Model, Anisotropic>(m, compensation);
  if constexpr (LightType >= 0) l.type = LightType;
}

// Light `light`'s visibility row in `s` (all ones where it casts no shadow).
inline const float* visibilityRow(const ShadeFrameConstants& f, const ShadeLanes& s, int light) {
  const int row = f.lightShadow ? f.lightShadow[light] : -1;
  return row >= 0 ? s.visibility[row] : kUnshadowed.data();
}

// One byte per lane, all ones, by which lightLanes multiplies each lane's visibility (v * 1
// is v). GCC sizes a loop's vectors by its narrowest type: with a byte in it, the loop runs
// 64 lanes an iteration, four AVX-512 vectors (eight AVX2) per operation side by side,
// instead of 16. An iteration is a chain of square roots, divisions and libmvec calls that
// waits on their latency; four such chains interleaved overlap. (Only the light loop: the
// frame loop has no such chain, and its wider form is the slower.)
alignas(64) const std::array<std::uint8_t, kLanes> kByteLaneOnes = [] {
  std::array<std::uint8_t, kLanes> a{};
  a.fill(1);
  return a;
}();

// Without contraction into FMAs (spanDepthsBody): GCC's optimize attribute; clang ignores it
// and takes a pragma in the function's body.
#if defined(__clang__)
#define SHADELAB_NO_CONTRACT
#else
#define SHADELAB_NO_CONTRACT __attribute__((optimize("fp-contract=off")))
#endif

}  // namespace

// texture_lanes.cpp's kernels for each instruction set, in its tables.
#define SHADELAB_TEXTURE_LANE_KERNELS                                                                          \
  void uvLanes(const AttributePlanes& a, const std::int32_t* dX, const std::int32_t* dY, int n, UvLanes& out); \
  void footprintLanes(const TapGroup& g, const UvLanes& in, int n, float* rho2);                               \
  void tapLanes(const TapGroup& g, const UvLanes& in, int n, TapLanes& t);                                     \
  void texturedLaneInputs(const TexturedLaneInputs& c, const UvLanes& uv, int n, ShadeLanes& s, int first);
namespace kernelsTextureBaseline {
SHADELAB_TEXTURE_LANE_KERNELS
}
namespace kernelsTextureAvx2 {
SHADELAB_TEXTURE_LANE_KERNELS
}
namespace kernelsTextureAvx512 {
SHADELAB_TEXTURE_LANE_KERNELS
}
#undef SHADELAB_TEXTURE_LANE_KERNELS

// Each instruction set's table (shadeKernels dispatches to them).
const ShadeKernels& baselineShadeKernels();
const ShadeKernels& avx2ShadeKernels();
const ShadeKernels& avx512ShadeKernels();

}  // namespace shadelab::render::cpu
