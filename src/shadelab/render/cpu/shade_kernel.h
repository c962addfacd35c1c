// The CPU backend's two hot loops, over kLanes fragments (or vertices, or triangles) at a
// time in structure-of-arrays form: attribute interpolation from plane equations, and the
// lighting sum emissive + sum of shading::shadeLight (shaders/shading/brdf.glsl, the one
// definition of the formulas, inlined here and vectorized by the compiler across lanes).
// shade_kernel.cpp compiles them for AVX-512, AVX2+FMA and baseline x86-64, one table of
// kernels per instruction set (ShadeKernels); a renderer runs the table of its CpuIsa (isa.h),
// so the binary runs on any x86-64 CPU. Internal.
#pragma once

#include <shadelab/core/texture.h>
#include <shadelab/render/backend.h>
#include <shadelab/scene/shadow_setup.h>
#include <shadelab/shading/lighting.h>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <array>
#include <cstddef>
#include <cstdint>

namespace shadelab::render::cpu {

// 64 lanes = four AVX-512 (eight AVX2) vectors per loop: the lighting is chains of square
// roots and divisions, and one vector per loop (16 lanes) left the core waiting on each
// chain's latency; four independent chains overlap.
inline constexpr int kLanes = 64;

// Rows of ShadeLanes::values: world position, normal, tangent (xyz, handedness w).
inline constexpr int kLaneP = 0;
inline constexpr int kLaneN = 3;
inline constexpr int kLaneT = 6;
inline constexpr int kLaneValues = 10;
// Position and normal only: what a model that reads no tangent frame needs
// (shading::usesTangentFrame); the tangent rows are then left as they are.
inline constexpr int kLaneValuesUntangented = 6;
// Rows of ShadeLanes::visibility: one per shadow-casting light.
inline constexpr int kShadowRows = scene::kMaxShadowLights;

// Per frame: the view and the lights.
struct ShadeFrameConstants {
  glm::vec3 eye{0.0f};
  glm::vec3 towardCamera{0.0f, 0.0f, 1.0f};
  bool orthographic = false;
  const shading::PunctualLight* lights = nullptr;
  int lightCount = 0;
  // Per light: its row of ShadeLanes::visibility, or -1 (unshadowed); nullptr: no shadows.
  const int* lightShadow = nullptr;
  // The environment light, after the lights (shadeEnvironment), times environmentScale (a
  // texture's occlusion: lightOcclusion as for ambient light); nullptr: none.
  const shading::EnvironmentShading* environment = nullptr;
  float environmentScale = 1.0f;
};

// Per material: the constants of shaders/gl/lighting.glsl's shadeAll.
using ShadeConstants = shading::MaterialShading;

// A textured step's material, lane by lane (ShadeLanes::textured): what each fragment's
// textures give, to be applied to the step's constant material by shading/texture.glsl's
// texturedMaterial in the kernel's loops. Only for materials without layers (a coat or a
// sheen, textured or not, is lit one fragment at a time: textured.cpp).
struct LaneTextures {
  float base[3][kLanes];               // the base colour texel's RGB (times the vertex colour)
  float metallicRoughness[2][kLanes];  // the metallic-roughness texel's G (roughness) and B (metallic)
  float emissive[3][kLanes];           // the lane's emission, instead of ShadeConstants::emissive
  float occlusion[kLanes];             // lightOcclusion(LIGHT_AMBIENT, ...): ambient and environment light
};

struct alignas(64) ShadeLanes {
  float values[kLaneValues][kLanes];  // in: p, n, tangent (n and t are rewritten)
  float color[3][kLanes];             // out
  // Shadows (when ShadeFrameConstants::lightShadow is set): in, the visibility of each
  // shadow-casting light; the face normal, phong's input to shadowLanes (pipeline.h).
  float visibility[kShadowRows][kLanes];
  float geometricNormal[3][kLanes];
  // The lanes in use, from the first: the loops that light one lane at a time (ambientLanes,
  // environmentLanes' texel reads, the coat's emission) stop there; the vector loops compute
  // every lane whatever it holds. A caller that shades fewer fragments sets it (textured
  // fragments: 1).
  int count = kLanes;
  // Whether `textures` holds each lane's material inputs (else the constants alone).
  bool textured = false;
  LaneTextures textures;
};

// One triangle's attributes as planes over window position: value k at window offset (dX,
// dY) (1/256 pixel, from the triangle's vertex 0) is q0[k] + dqdX[k] dX + dqdY[k] dY, in
// double. With `perspective` the last of count + 1 planes is 1/w_clip and every value is
// divided by it (the perspective-correct rule of the GL spec, section 14.6.1, eq. 14.9).
inline constexpr int kMaxPlanes = kLaneValues + 1;
struct AttributePlanes {
  int count = 0;  // values written: kLaneValues or kLaneValuesUntangented (phong), or 3 (a colour, a position)
  bool perspective = true;
  // Not initialized (attributePlanes writes the planes in use): a triangle's planes are made
  // once per triangle, where zeroing all of them cost as much as computing them.
  double q0[kMaxPlanes];
  double dqdX[kMaxPlanes];
  double dqdY[kMaxPlanes];
};

// Textured lanes' lookups (textured.cpp, SlotSampler), kLanes fragments side by side: the
// footprints, levels of detail and taps that uvFootprint, textureLodFromDerivatives and
// trilinearTaps give one fragment at a time, the same values in the same operations (without
// contraction into FMAs), so that the texels read are those.
//
// A textured triangle's planes (attributePlanes from kVaryingUv): the two UV sets and the
// vertex colour.
inline constexpr int kTexturedPlanes = 8;
// Both UV sets of each lane, their derivatives along window x and y and the vertex colour:
// uvFootprint's UvFootprint (fragment_stage.h), lane by lane.
struct UvLanes {
  float uv[2][2][kLanes];  // [set][u, v]
  float ddx[2][2][kLanes];
  float ddy[2][2][kLanes];
  float vertexColor[4][kLanes];
};
// Maps read alike (SlotSampler's group): the UV set, the rows of KHR_texture_transform's
// matrix, level 0's size and the wrap modes. The levels must have GL's sizes (max(1, floor(size /
// 2)) per axis and level, as buildMipChain makes them).
struct TapGroup {
  int set = 0;
  glm::vec3 row0{1.0f, 0.0f, 0.0f}, row1{0.0f, 1.0f, 0.0f};
  glm::vec2 size{1.0f};
  int last = 0;  // the last level
  Wrap wrapS = Wrap::Repeat, wrapT = Wrap::Repeat;
};
// trilinearTaps of each lane (TrilinearTaps's members as rows: [k] the level + k's taps).
// `outside` marks the lanes whose taps the kernel leaves to trilinearTaps: a tap that wraps
// (outside its level) or a coordinate of 2^24 or more.
struct TapLanes {
  float lod[kLanes];    // in: the level of detail
  float uv[2][kLanes];  // the transformed UV
  std::int32_t level[kLanes];
  std::int32_t two[kLanes];
  float t[kLanes];
  std::int32_t i0[2][kLanes], i1[2][kLanes], j0[2][kLanes], j1[2][kLanes];
  float ax[2][kLanes], ay[2][kLanes];
  std::int32_t outside[kLanes];
};

// The maps a textured lane samples, indices of MaterialTextures::kSlots.
inline constexpr std::size_t kBaseColorSlot = 0, kMetallicRoughnessSlot = 1, kNormalSlot = 2, kOcclusionSlot = 3,
                             kEmissiveSlot = 4, kLaneSlots = 5;
// What a textured step's lanes take from their texels (appendTexturedLanes, textured.cpp):
// the normal map's normal and the lane's LaneTextures.
struct TexturedLaneInputs {
  const float (*texels[kLaneSlots])[kLanes];  // per slot, RGBA rows of its texels (ones: no map)
  glm::vec3 emissive{0.0f};                   // the material's emissive factor
  glm::vec3 baseColor{1.0f};                  // the unlit model's emission: its base colour factor
  bool unlit = false;                         // MODEL_UNLIT
  bool normalMap = false;
  float normalScale = 1.0f;
  float occlusionStrength = 0.0f;  // 0 without an occlusion map (its rows are ones)
};

// The kernels of one instruction set (shadeKernels): what every stage of a frame calls for
// its batched work. A frame takes one table (FrameContext::kernels) for all of its stages.
struct ShadeKernels {
  // Lights all kLanes lanes (the caller fills unused lanes with copies of a used one): the
  // shading frame of each lane (n re-normalized first when `normalizeNormal`: phong's
  // interpolated normal), V, then color = emissive + sum over lights of shadeLight, with the
  // light's visibility row where frame.lightShadow gives one (else 1), in light order as
  // shadeAll sums them, then frame.environment's light.
  void (*shade)(const ShadeFrameConstants& frame, const ShadeConstants& material, ShadeLanes& lanes,
                bool normalizeNormal);
  // Writes value k of fragment i (offsets dX[i], dY[i]) to out[k * kLanes + i], rounded to
  // float once, for i < n <= kLanes.
  void (*interpolate)(const AttributePlanes& planes, const std::int32_t* dX, const std::int32_t* dY, int n, float* out);
  // interpolate for fragments of one row (every dY the same), in fewer operations; the values
  // differ from interpolate's by the rounding of a double.
  void (*interpolateRow)(const AttributePlanes& planes, const std::int32_t* dX, std::int32_t dY, int n, float* out);
  // z[i] = float(z0 + dzdX (dX0 + 256 i) + zY) for i < count: a row of a depth plane
  // (fragment.h's DepthPlane, zY its dzdY term), rounded exactly as DepthPlane::at rounds.
  void (*spanDepths)(double z0, double dzdX, double zY, std::int32_t dX0, int count, float* z);
  // A span's depth test (GL_LESS) for count <= kTileSize pixels from dX0 (1/256 pixel) and
  // tile pixel firstPixel on: where z[i] < depth[i], depth[i] = z[i] and the pixel's centre
  // offset and index are appended to dX and pixels, in order. Returns how many passed.
  int (*depthTestSpan)(const float* z, float* depth, int count, std::int32_t dX0, std::uint16_t firstPixel,
                       std::int32_t* dX, std::uint16_t* pixels);
  // One row of a one-sample tile into the image with streaming stores (the image is not read
  // back here; writing around the caches saves reading its lines in first): pixel x is
  // colors[x] where depths[x] < 1 (a fragment was written over the cleared depth), else
  // `background`; every colors[x] when depths is null. `out` is 16-byte aligned; 64-byte
  // aligned rows take one store per four pixels. Callers issue _mm_sfence before the pixels
  // are read on another thread.
  void (*resolveRow)(const glm::vec4* colors, const float* depths, int w, glm::vec4 background, glm::vec4* out);
  // out[pixels[l]] = (color[0][l], color[1][l], color[2][l], 1) for l < n <= kLanes: the lit
  // lanes into a tile's colours, one 16-byte store per pixel.
  void (*storeLaneColors)(const float (*color)[kLanes], const std::uint16_t* pixels, int n, glm::vec4* out);
  // Gouraud's fragment list into a tile in one call: interpolate of three colour planes, then
  // storeLaneColors of fragments [0, n). A kernel may interpolate up to `computed` fragments
  // (n <= computed <= kLanes; dX and dY must be readable that far), so that it can work in
  // whole vectors; only the first n are stored.
  void (*storeGouraudColors)(const AttributePlanes& planes, const std::int32_t* dX, const std::int32_t* dY,
                             int computed, int n, const std::uint16_t* pixels, glm::vec4* out);
  // uvFootprint of fragments [0, n) (offsets dX[i], dY[i]) from a textured triangle's planes
  // (kTexturedPlanes of them).
  void (*uvLanes)(const AttributePlanes& planes, const std::int32_t* dX, const std::int32_t* dY, int n, UvLanes& out);
  // textureFootprintSquared of the group's transformed derivatives, lanes [0, n).
  void (*footprintLanes)(const TapGroup& group, const UvLanes& uv, int n, float* rho2);
  // trilinearTaps at taps.lod for lanes [0, n), but for the lanes it marks `outside`.
  void (*tapLanes)(const TapGroup& group, const UvLanes& uv, int n, TapLanes& taps);
  // Lanes [first, first + n) of `lanes` (their interpolated values there; texels and UVs from
  // 0): n normalized and, with a normal map, perturbed (shading::perturbNormal), and the
  // lanes' textures (base colour times the vertex colour, metallic-roughness, emission,
  // occlusion).
  void (*texturedLaneInputs)(const TexturedLaneInputs& inputs, const UvLanes& uv, int n, ShadeLanes& lanes, int first);
};

// The kernels compiled for `isa` (not Auto; the CPU must have it: cpuHas, isa.h).
const ShadeKernels& shadeKernels(CpuIsa isa);

}  // namespace shadelab::render::cpu
