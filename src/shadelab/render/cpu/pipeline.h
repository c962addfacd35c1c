// The CPU backend's stages and the data a frame passes between them. Each stage is named
// after the GL stage file it stands for (docs/ARCHITECTURE.md, "The CPU backend"):
// - vertex stage (vertex_stage.cpp, shaders/gl/scene.vert): window positions of every
//   vertex; after setup, what scene.vert outputs for the vertices that surviving triangles
//   use (StepShading::vertexOutput);
// - primitive setup (primitive_setup.cpp, GL's fixed function): near-plane clipping,
//   culling, triangle setup, binning into tiles;
// - triangle stage (triangle_stage.cpp, shaders/gl/flat.geom): flat's colour per triangle;
// - rasterizers (raster_tiled.cpp, raster_scanline.cpp): coverage and the depth test over
//   one tile, handing covered spans or fragment lists to the step's fragment sink;
// - fragment stage (fragment_stage.h, shaders/gl/scene.frag and shadow_depth.frag): one sink
//   per shading path, lighting through the batched kernels (shade_kernel.h);
// - resolve (cpu_backend.cpp): the tile's samples into the image.
// Which code of each stage a draw step runs is its ShadingPath, chosen once per step
// (chooseShadingPath), as the GL backend composes one program per step. The shadow pass runs
// the same stages once per map layer (FrameContext::depthLight, ShadingPath::ShadowDepth),
// before the frame; shadow_lookup.cpp feeds the maps' (or shadow rays') visibility to the
// kernel. Internal: only src/shadelab/render/cpu includes it.
//
// Memory: a frame owns the output image; per worker thread a tile of sample buffers and, for
// one sample, a second tile's depths and colours being resolved while the next is drawn;
// per vertex 16 bytes of window position, a byte saying whether a surviving triangle uses it
// and what the fragments read of it (gouraud: 12 bytes of colour; flat, phong: 40 bytes of
// world position, normal and tangent; computed after setup for the used vertices only); and
// per setup chunk the triangles that survive culling and the sample test (an index each,
// binned by tile) and, in the arena of the thread that built the chunk, their 96-byte setup
// triangles. Every buffer lives in a FrameContext or TileBuffer that CpuRenderer keeps from
// frame to frame, so a steady stream of frames allocates nothing; nothing is allocated per
// triangle or per pixel.
#pragma once

#include <shadelab/core/memory.h>
#include <shadelab/core/texture.h>
#include <shadelab/render/backend.h>
#include <shadelab/render/cpu/shade_kernel.h>
#include <shadelab/render/draw_order.h>
#include <shadelab/render/sample_pattern.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/shadow_setup.h>
#include <shadelab/shading/shadow.h>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <array>
#include <climits>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <memory>
#include <type_traits>
#include <vector>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace shadelab::render::cpu {

// The subpixel grid (sample_pattern.h: 1/256 pixel, llvmpipe's FIXED_ORDER 8 in
// src/gallium/drivers/llvmpipe/lp_rast.h) makes coverage exact integer arithmetic.
inline constexpr std::int32_t kHalfPixel = kSubpixelOne / 2;
inline constexpr int kTileSize = 64;  // pixels per side of a tile (the unit of parallelism)
inline constexpr int kTilePixels = kTileSize * kTileSize;
inline constexpr int kMaxViewport = 16384;
// Triangles reaching further than this many pixels outside the viewport are clipped to it
// in clip space, so that fixed-point edge functions stay below 2^48: exact in an int64 and
// in a double (whose 53-bit mantissa then holds every product and sum exactly).
inline constexpr float kGuardBandPixels = 8192.0f;
// Input triangles per setup chunk (setup runs in parallel over chunks).
inline constexpr std::size_t kChunkTriangles = 8192;

// The attributes a vertex carries to the rasterizer, as floats: world position, world
// normal, world tangent (xyz, handedness w), the gouraud colour and, for textured items, both
// UV sets (uv0 xy, uv1 xy; zero otherwise) and the vertex colour (RGBA; 1 without one).
inline constexpr int kVaryingPosition = 0;
inline constexpr int kVaryingNormal = 3;
inline constexpr int kVaryingTangent = 6;
inline constexpr int kVaryingColor = 10;
inline constexpr int kVaryingUv = 13;
inline constexpr int kVaryingVertexColor = 17;
inline constexpr int kVaryingCount = 21;
using Varyings = std::array<float, kVaryingCount>;
// A vertex's varyings up to the colour (position, normal, tangent): the rows of ShadeLanes::values.
using VertexValues = std::array<float, kLaneValues>;
static_assert(kVaryingColor == kLaneValues);

// A vertex's window position: snapped x, y (1/256 pixel, y up), z_w and 1/w_clip. x is
// kOutsideWindow when the vertex lies behind the near plane or outside the guard band: its
// triangles go through clipping.
struct WindowVertex {
  std::int32_t x = 0;
  std::int32_t y = 0;
  float z = 0.0f;
  float invW = 0.0f;
};
inline constexpr std::int32_t kOutsideWindow = INT32_MIN;

// The viewport transform as llvmpipe applies it (ndc * scale + translate, scale = translate)
// and the far edges of the guard band.
struct Viewport {
  float sx, sy, maxX, maxY;
};

// A triangle ready to rasterize: counter-clockwise in window coordinates (back faces kept
// with `cull: none` have two vertices swapped; their normals are not flipped).
// Edge i is the one opposite vertex i, from v[i+1] to v[i+2]; its edge function
// E_i(X, Y) = dx_i (Y - y_{i+1}) - dy_i (X - x_{i+1}) is > 0 inside, E_0 + E_1 + E_2 =
// area2, and the barycentric coordinate of vertex i is E_i / area2.
//
// A tiny triangle (one sample per pixel, its vertices within 8 pixels of each other, a box of
// at most 4 x 4 pixels: most triangles of a dense mesh) has its coverage found in setup:
// bit 4 r + c of `coverage` is the pixel (colMin + c, rowMin + r), and the rasterizer tests
// only the depths of those. Otherwise coverage is 0 and the rasterizer finds it.
//
// Trivial (no member initializers): setup writes every member of a triangle it keeps, in
// place in its arena, which then grows without a fill.
inline constexpr int kTinyBox = 4;                    // pixels per side of a tiny triangle's box at most
inline constexpr std::int32_t kTinyExtent = 8 * 256;  // the most its vertices span, 1/256 pixel (exclusive)
struct SetupTriangle {
  std::array<std::int32_t, 3> x, y;      // snapped window coordinates (1/256 pixel, y up)
  std::array<std::int8_t, 3> threshold;  // covered iff E_i >= threshold_i: 0 on top/left edges, 1 otherwise
  std::uint16_t coverage;                // a tiny triangle's covered pixels (above)
  std::int64_t area2;
  std::int32_t colMin, colMax;          // pixels whose samples may be covered, inclusive
  std::int32_t rowMin, rowMax;          // GL rows (0 = bottom)
  std::array<float, 3> z;               // z_w
  std::array<float, 3> invW;            // 1 / w_clip
  std::array<std::uint32_t, 3> vertex;  // unclipped: frame vertex indices, in this order
};
static_assert(sizeof(SetupTriangle) == 96, "a survivor's setup triangle is 96 bytes (the memory note above)");
static_assert(std::is_trivially_default_constructible_v<SetupTriangle>);

// What a step's vertex stage stores for the vertices that surviving triangles use, of what
// scene.vert outputs: gouraud's lit colours, or the world position, normal and tangent (the
// triangle stage's input for flat, the fragments' for untextured phong); None where the
// fragment stage recomputes what it needs per triangle (textured phong, the shadow pass).
enum class VertexOutput : std::uint8_t { None, Colors, Attributes };

// The code a draw step runs in the fragment stage (fragment_stage.h), as GlRenderer::program
// picks a program for it: the shading frequency's, the textured one for a step with textures
// (any frequency: flat and gouraud modulate their lit colour by the base colour texel), or the
// shadow pass's depth writes.
enum class ShadingPath : std::uint8_t { Flat, Gouraud, Phong, Textured, ShadowDepth };

// Per draw step: what the step draws, the constants of the lighting sum, and the decisions
// every stage reads, made once per step (chooseShadingPath).
struct UvFootprint;
// The maps of a textured material without layers (StepShading::texturedLanes) sampled at a
// footprint (fragment_stage.h), as sampleSlot samples each, the level of detail and taps
// computed once for the maps that read alike (one UV set and transform, level sizes and
// wrap modes: a glTF model's maps usually do); the slots are shade_kernel.h's kBaseColorSlot...
class SlotSampler {
 public:
  SlotSampler() = default;  // no maps
  explicit SlotSampler(const scene::MaterialTextures& textures);
  // Whether the lanes' kernels take the maps (ShadeKernels::tapLanes): every level of GL's
  // size, as buildMipChain makes them.
  static bool takes(const scene::MaterialTextures& textures);
  // Where each group of maps reads, lane by lane.
  struct Taps {
    TapLanes group[kLaneSlots];
  };
  // The taps of fragments [0, n) of `uv` (the kernels', then trilinearTaps for the lanes they
  // leave); the texels they read are prefetched (into L2), so that a fragment list's taps are
  // taken first and read after, the reads no longer waiting on memory one fragment at a time.
  void taps(const ShadeKernels& kernels, const UvLanes& uv, int n, Taps& out) const;
  // The texels of lanes [0, n) of each present map, as rows of its slot in `texels`; and
  // where the textured lanes' kernel reads them (TexturedLaneInputs::texels: an absent map's
  // texel is vec4(1), rows of ones).
  void read(const Taps& taps, int n, float (*texels)[4][kLanes]) const;
  void point(const float (*texels)[4][kLanes], TexturedLaneInputs& inputs) const;

 private:
  struct Map {
    std::size_t slot;
    int group;
    const Texture* texture;
  };
  std::array<Map, kLaneSlots> m_maps{};
  int m_mapCount = 0;
  std::array<const scene::TextureBinding*, kLaneSlots> m_first{};  // each group's first map
  std::array<TapGroup, kLaneSlots> m_tapGroups{};
  int m_groups = 0;
};

struct StepShading {
  std::size_t item = 0;
  std::size_t vertexBase = 0;  // the item's first vertex in FrameContext::window
  CullFace cull = CullFace::Back;
  bool blend = false;
  float opacity = 1.0f;
  ShadeConstants constants{};
  // The item's material textures (null: none, or all slots empty); the main pass samples them
  // per pixel (textured.cpp), the shadow pass ignores them.
  const scene::MaterialTextures* textures = nullptr;
  SlotSampler slots;  // the textures' (textured lanes only)
  ShadingPath path = ShadingPath::Phong;
  // Textured phong fragments gathered kLanes at a time with their materials per lane
  // (ShadeLanes::textured), for a material without layers or their maps; else each is
  // lit alone (textured.cpp).
  bool texturedLanes = false;
  VertexOutput vertexOutput = VertexOutput::None;
  bool flatColors = false;     // the triangle stage lights each surviving triangle (flat)
  bool deferDepth = false;     // blended, or a mask cut-out: the fragment stage writes depth
  bool replacesColor = false;  // one sample, opaque, no write counts: a fragment overwrites its pixel
};

// A triangle made by clipping: its vertices' varyings (gouraud colour included), in its setup
// triangle's order.
struct ClippedTriangle {
  std::array<Varyings, 3> varyings{};
  std::uint32_t original = 0;  // the mesh's triangle index
};

// A buffer written before it is read: not zero-filled when it grows, and a large one on huge
// pages (core/memory.h): a new large mesh's first frame would otherwise spend most of its
// time faulting in the per-vertex arrays 4 KiB at a time.
template <class T>
using LargeArray = std::vector<T, DefaultInitAllocator<T>>;

// A setup chunk: up to kChunkTriangles consecutive triangles of one step. `survivors` are the
// triangles that may cover a sample, in submission order: the mesh's triangle index, or
// kClippedBit | index into `clipped`; `setups` their setup triangles, made once for every
// tile that a survivor is binned to (not rebuilt per tile from its vertices). They lie in the setup arena of the thread that built the chunk
// (FrameContext::setupArenas, from setupOffset); `setups` points there once the setup stage
// is done. `bins` lists, per tile, indices into `survivors`.
inline constexpr std::uint32_t kClippedBit = 0x80000000u;
struct Chunk {
  std::uint32_t step = 0;
  std::size_t firstTriangle = 0;
  std::size_t triangleCount = 0;
  std::vector<std::uint32_t> survivors;
  const SetupTriangle* setups = nullptr;  // per survivor
  std::size_t setupArena = 0, setupOffset = 0;
  std::vector<glm::vec3> flatColors;  // flat: per survivor
  std::vector<ClippedTriangle> clipped;
  std::vector<std::uint32_t> tileRects;    // per survivor: tile rectangle, 4 x 8 bits
  std::vector<std::uint32_t> binOffsets;   // per tile, into binTriangles; tileCount + 1 entries
  LargeArray<std::uint32_t> binTriangles;  // written whole before it is read
};

class ExactShadows;

// The setup triangles of the chunks one thread built, one chunk's after another's: densely,
// so that a large arena is on huge pages without committing memory that no survivor uses
// (not a block per chunk, which would be faulted 4 KiB at a time). A cache line of its own:
// the threads' vectors grow at once, and must not share a line (false sharing).
struct alignas(64) SetupArena {
  LargeArray<SetupTriangle> triangles;
};

// A frame's shadows (docs/shadows.md): the maps the shadow pass rendered and what the
// lookup reads. Built by CpuRenderer only when some light casts shadows.
struct FrameShadows {
  scene::ShadowSetup setup;
  // The map layers in shading::ShadowSampler's layout. Not initialized: the shadow pass
  // writes (and the lookup reads) only each light's [0, map_size)^2 of its layers, so the
  // rest of a larger layer is never touched (nor, by the OS, allocated).
  std::unique_ptr<float[]> texels;
  std::size_t texelCount = 0;
  std::vector<int> lightShadow;         // per shading light: index into setup.lights, or -1
  const ExactShadows* exact = nullptr;  // when some light uses filter "exact"
};

struct FrameContext {
  const scene::PreparedScene* scene = nullptr;
  int width = 0;
  int height = 0;
  int tilesX = 0;
  int tilesY = 0;
  const SamplePattern* samples = nullptr;
  std::int32_t sampleMinX = 0, sampleMaxX = 0, sampleMinY = 0, sampleMaxY = 0;  // over the pattern, 1/256
  scene::Shading shading = scene::Shading::Phong;
  bool perspective = true;  // interpolation
  RasterStrategy strategy = RasterStrategy::Tiled;
  bool countWrites = false;
  CpuIsa isa = CpuIsa::X86_64;            // every stage's instruction set (isa.h; never Auto)
  const ShadeKernels* kernels = nullptr;  // shadeKernels(isa)
  ShadeFrameConstants view{};
  shading::EnvironmentShading environment{};  // the scene's environment light: view.environment
  glm::mat4 clipFromWorld{1.0f};              // the camera's, or a shadow layer's
  glm::vec4 clearColor{0.0f};                 // the background (alpha 0); shadow pass: depth 1
  const FrameShadows* shadows = nullptr;      // main pass with shadows: visibility per light
  // The shadow pass (ShadingPath::ShadowDepth for every step): fragments store
  // shading::shadowDepth(*depthLight, world position), the position perspective-correct,
  // straight into the map layer (TileBuffer::texels); one sample, no culling, no lighting.
  bool shadowPass = false;
  const shading::ShadowLight* depthLight = nullptr;  // per layer
  std::vector<StepShading> steps;                    // render::drawOrder's steps
  std::vector<std::size_t> itemVertexBase;           // per item: first vertex in `window` (SIZE_MAX: not drawn)
  std::vector<std::size_t> itemStep;                 // per drawn item: its first step
  // Per vertex; written before they are read (LargeArray).
  LargeArray<WindowVertex> window;
  // The vertices of surviving unclipped triangles (1), marked by the setup stage where
  // usedVertexData says so; then shadeUsedVertices computes their data.
  LargeArray<std::uint8_t> vertexUsed;
  LargeArray<glm::vec3> vertexColors;     // gouraud
  LargeArray<VertexValues> vertexValues;  // flat; phong's untextured steps
  std::vector<Chunk> chunks;
  std::vector<SetupArena> setupArenas;  // per worker thread (arena slot)
  std::size_t chunkCount = 0;           // chunks in use this frame (the vector only grows)
};

// The vertex shader of shaders/gl/scene.vert for one vertex of a step's item: world
// position, normal and tangent (no colour). Used wherever a vertex's varyings are needed.
Varyings vertexVaryings(const FrameContext& frame, const StepShading& step, std::uint32_t vertex);
// clipFromWorld * worldFromObject * p, as scene.vert.
glm::vec4 vertexClip(const FrameContext& frame, const StepShading& step, std::uint32_t vertex);

// Shadows where the lighting is (docs/shadows.md): visibility[k] of every light k of
// frame.shadows->setup.lights at p, from its map (shading::ShadowSampler::shadowVisibility)
// or its shadow ray (filter exact), ng the unit geometric normal on the shading normal's
// side (flat: the face normal; gouraud: the vertex normal; phong: phongShadowNormal). Points
// outside a spot's cone get 1 (their light is 0 there anyway).
void shadowVisibility(const FrameContext& frame, shading::ShadowSampler& sampler, glm::vec3 p, glm::vec3 ng,
                      float* visibility);
// The lookup's sampler over frame.shadows' maps (its filters are non-const members: one per
// caller and thread).
shading::ShadowSampler shadowSampler(const FrameContext& frame);
// Phong's geometric normal for the lookup: the triangle's face normal (faceNormal,
// fragment_stage.h) turned to the side of the interpolated normal n.
glm::vec3 phongShadowNormal(glm::vec3 n, glm::vec3 faceNormal);
// shadowVisibility for lanes [0, count) of `lanes` (p and n in its values) into its
// visibility rows; ng is n or, with `phong`, phongShadowNormal of n and the lane's
// geometricNormal. Lanes from count on copy lane count - 1.
void shadowLanes(const FrameContext& frame, ShadeLanes& lanes, int count, bool phong);

// Gouraud: the colours of `count` (<= kLanes) vertices of a step, lit together.
void lightVertices(const FrameContext& frame, const StepShading& step, const std::uint32_t* vertices, int count,
                   glm::vec3* colors);

// The shading path of a step and what follows from it (StepShading's last members), from the
// frame's shading frequency, pass and sample count and the step's blending and textures.
void chooseShadingPath(const FrameContext& frame, StepShading& step);

// The stages, in order (CpuRenderer runs them; the rasterizers and the fragment stage per
// tile, raster.h).
void runVertexStage(FrameContext& frame);
// Fills the chunks (survivors and bins), marking the vertices whose output a step's
// vertexOutput names; then runs the vertex stage's second half (shadeUsedVertices) and the
// triangle stage (runTriangleStage).
void runSetupStage(FrameContext& frame);
void shadeUsedVertices(FrameContext& frame);
void runTriangleStage(FrameContext& frame);

// A polygon vertex in clipping: its clip position and varyings. At most 3 + 5 of them after
// clipping a triangle against 5 planes.
struct ClipVertex {
  glm::vec4 clip;
  Varyings varyings;
};
inline constexpr int kMaxPolygon = 8;

// Clips the triangle poly[0..3) against the planes it crosses of the near plane (z >= -w)
// and the guard band (Sutherland & Hodgman), then divides and maps to the viewport: the
// polygon's vertices in poly and their window positions in `window`; returns their count
// (0: nothing to draw). A triangle inside every plane keeps its vertices, which then snap
// where the vertex stage's do.
int clipToWindow(const FrameContext& frame, std::array<ClipVertex, kMaxPolygon>& poly,
                 std::array<WindowVertex, kMaxPolygon>& window);

// Triangle setup from three window vertices. Returns false for triangles that are culled,
// have zero area or cover no pixel's samples. `indices` are the vertices' frame indices
// (reordered with them).
bool setupTriangle(const FrameContext& frame, std::array<WindowVertex, 3> w, std::array<std::uint32_t, 3> indices,
                   CullFace cull, SetupTriangle& out);

// A window coordinate (pixels) snapped to the subpixel grid, rounded to nearest even as
// lrint does in the default rounding mode; inlined (lrintf is a libm call unless math
// functions may skip errno).
inline std::int32_t snapToSubpixel(float pixels) {
#if defined(__SSE2__)
  return _mm_cvtss_si32(_mm_set_ss(pixels * float(kSubpixelOne)));
#else
  return std::int32_t(std::lrint(pixels * float(kSubpixelOne)));
#endif
}

// Floor and ceiling of a / b for b > 0, exact for negative a.
inline std::int64_t floorDiv(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
inline std::int64_t ceilDiv(std::int64_t a, std::int64_t b) { return -floorDiv(-a, b); }

}  // namespace shadelab::render::cpu
