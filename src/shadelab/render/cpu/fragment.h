// The fragment stage both rasterization strategies share: a tile's sample buffers, where a
// triangle's varyings come from, the plane equations the tiled strategy interpolates with,
// and the fragment sink: flat and gouraud colours (and the shadow pass's depths) are written
// at once, phong fragments are gathered kLanes at a time (across triangles), their shadows
// looked up and lit together by shade_kernel.h's kernel, then written in the order they
// were produced. Depth is tested and written as
// fragments are produced, so deferring the colour write keeps GL's result; blended steps
// (render::drawOrder, opacity < 1) test depth without writing it and blend in that order.
//
// Interpolation runs in double precision and is rounded to float once: the tiled strategy's
// plane equations and the scanline strategy's edge-then-span lerps (thesis eqs.
// 4-17..4-19, 4-21..4-23) are the same linear function, and in double their results agree
// far below a float's rounding step, so both strategies hand the same floats to shading.
// Internal.
#pragma once

#include <shadelab/render/cpu/pipeline.h>

namespace shadelab::render::cpu {

// Entries of room past kTilePixels in a tile's fragment lists (TileBuffer::frag*): the vector
// rasterizer stores whole 16-entry blocks, and gouraud's lists are interpolated in whole
// blocks of this many fragments.
inline constexpr int kFragmentListSlack = 16;

// One tile's sample buffers and fragment scratch, owned by a worker thread and reused from
// tile to tile and frame to frame.
struct TileBuffer {
  int x0 = 0, y0 = 0;  // pixel origin (GL rows)
  int w = 0, h = 0;
  int samples = 1;
  std::vector<float> depth;        // [(y * kTileSize + x) * samples + s]
  std::vector<glm::vec4> color;    // same layout
  std::vector<std::uint16_t> writes;
  std::vector<std::uint8_t> mask;  // scanline: per pixel, samples covered by the current triangle
  std::uint64_t fragments = 0;
  // The current triangle's fragments (tiled): pixel, covered samples, and the pixel centre's
  // offset from the triangle's vertex 0 in 1/256 pixel; kTilePixels + kFragmentListSlack each.
  std::vector<std::uint16_t> fragPixel;
  std::vector<std::uint8_t> fragMask;
  std::vector<std::int32_t> fragDX, fragDY;
  // Phong fragments waiting to be lit.
  ShadeLanes lanes{};
  int laneCount = 0;
  const StepShading* laneStep = nullptr;
  std::array<std::uint16_t, kLanes> lanePixel{};
  std::array<std::uint8_t, kLanes> laneMask{};
  // The shadow pass writes its depths straight into the map layer: the tile's row y at
  // texels + y * texelStride (one sample; `color` is unused).
  float* texels = nullptr;
  std::size_t texelStride = 0;
  // A finished one-sample tile (its depths and colours, swapped out of `depth` and `color`)
  // whose resolve into the image is spread over the next tile's lighting (a row per batch
  // of lit lanes, flushFragments), so that its streaming stores drain while the lanes are
  // lit instead of stalling the thread; what is left goes when the next tile is done. (A
  // row per few triangles for flat and gouraud measured no gain.)
  struct PendingResolve {
    std::vector<float> depth;
    std::vector<glm::vec4> color;
    glm::vec4* out = nullptr;       // the image row of tile row 0
    std::ptrdiff_t outStride = 0;   // from one tile row's image row to the next, in pixels
    int w = 0, rows = 0, next = 0;  // rows [next, rows) are still to be resolved
    bool byDepth = false;           // colour where the depth is below the cleared 1, else background
    glm::vec4 background{0.0f};
  } pending;

  void allocate(int sampleCount, bool countWrites);
  // Resolves up to `rows` more rows of `pending` (resolveRow; the caller fences).
  void resolvePending(const ShadeKernels& kernels, int rows) {
    if (pending.next < pending.rows) resolvePendingRows(kernels, rows);
  }
  void resolvePendingRows(const ShadeKernels& kernels, int rows);
  std::size_t index(int x, int y) const { return std::size_t(y) * kTileSize + std::size_t(x); }
};

// Where a binned triangle's data lives.
struct TriangleSource {
  const FrameContext* frame = nullptr;
  const Chunk* chunk = nullptr;
  const StepShading* step = nullptr;
  std::uint32_t survivor = 0;  // index into chunk->survivors

  const SetupTriangle& setup() const { return chunk->setups[survivor]; }
  // The varyings of the setup triangle's vertices, in its order (gouraud colour included).
  std::array<Varyings, 3> varyings(const SetupTriangle& tri) const;
  // Where the values from varying `offset` on of the setup triangle's vertices are (its
  // order): in the frame's per-vertex data where the setup stage stored them
  // (FrameContext::vertexColors, vertexValues), in a clipped triangle's own varyings, or
  // else in `scratch`, which varyings() fills.
  std::array<const float*, 3> vertexData(const SetupTriangle& tri, int offset, std::array<Varyings, 3>& scratch) const;
  glm::vec3 flatColor() const { return chunk->flatColors[survivor]; }
  bool clipped() const { return (chunk->survivors[survivor] & kClippedBit) != 0; }
};

// Planes over the window offset from vertex 0 (1/256 pixel) of `count` varyings from
// `offset` (times 1/w_clip, plus 1/w_clip itself, when `perspective`).
AttributePlanes attributePlanes(const SetupTriangle& tri, const std::array<Varyings, 3>& v, int offset, int count,
                                bool perspective);
// The same from `count` consecutive floats of each vertex (the setup triangle's order).
AttributePlanes attributePlanes(const SetupTriangle& tri, const std::array<const float*, 3>& v, int count,
                                bool perspective);
// The same into an existing object (the rasterizer's planes, made at the first covered row:
// assigning a returned one would copy all of its planes).
void attributePlanesInto(const SetupTriangle& tri, const std::array<const float*, 3>& v, int count, bool perspective,
                         AttributePlanes& out);

// z_w at window position (X, Y) (1/256 pixel), linear in screen space.
struct DepthPlane {
  double z0 = 0.0, dzdX = 0.0, dzdY = 0.0;
  std::int64_t x0 = 0, y0 = 0;
  explicit DepthPlane(const SetupTriangle& t);
  float at(std::int64_t X, std::int64_t Y) const {
    return float(z0 + dzdX * double(X - x0) + dzdY * double(Y - y0));
  }
};

// Whether a fragment of `step` just replaces its pixel's colour (one sample, opaque, no
// write counts): writeFragment's common case, which the batched paths take directly.
inline bool replacesColor(const FrameContext& frame, const StepShading& step, const TileBuffer& tile) {
  return tile.samples == 1 && !step.blend && !frame.countWrites;
}
// Writes (or, for a blended step, blends) `color` into the samples of `pixel` in `mask`.
// `alpha` is the source alpha a blended step blends with (untextured: the opacity).
inline void writeFragment(const FrameContext& frame, const StepShading& step, TileBuffer& tile, std::uint16_t pixel,
                   unsigned mask, glm::vec3 color, float alpha) {
  ++tile.fragments;
  if (replacesColor(frame, step, tile)) {  // the common case
    tile.color[pixel] = glm::vec4(color, 1.0f);
    return;
  }
  const std::size_t base = std::size_t(pixel) * std::size_t(tile.samples);
  for (int s = 0; s < tile.samples; ++s) {
    if (!(mask & (1u << s))) continue;
    glm::vec4& d = tile.color[base + std::size_t(s)];
    if (step.blend) {
      // glBlendFuncSeparate(SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ONE, ONE_MINUS_SRC_ALPHA), source
      // alpha = shaders/gl/scene.frag's (the opacity, times the base colour texel's alpha).
      const float a = alpha;
      d = glm::vec4(color * a + glm::vec3(d) * (1.0f - a), a + d.w * (1.0f - a));
    } else {
      d = glm::vec4(color, 1.0f);
    }
    if (frame.countWrites) ++tile.writes[base + std::size_t(s)];
  }
}
inline void writeFragment(const FrameContext& frame, const StepShading& step, TileBuffer& tile, std::uint16_t pixel,
                          unsigned mask, glm::vec3 color) {
  writeFragment(frame, step, tile, pixel, mask, color, step.opacity);
}
// The shadow pass's write: `value` (shading::shadowDepth) into the map texel of `pixel`.
inline void writeDepthTexel(TileBuffer& tile, std::uint16_t pixel, float value) {
  ++tile.fragments;
  tile.texels[std::size_t(pixel / kTileSize) * tile.texelStride + std::size_t(pixel % kTileSize)] = value;
}
// Emits the tiled strategy's fragments of one triangle (tile.frag*, n of them); in the
// shadow pass (frame.depthLight) their shadow depths.
void emitFragments(const FrameContext& frame, const TriangleSource& source, const SetupTriangle& tri,
                   TileBuffer& tile, int n);
// The main pass's fragments of a textured step (StepShading::textures; textured.cpp), every
// shading frequency: sampled and shaded one at a time at the pixel centre, as
// shaders/gl/scene.frag does with TEXTURES. Mask cut-outs write their depths here (the
// rasterizer only tests them): discarded fragments write neither colour nor depth.
void emitTexturedFragments(const FrameContext& frame, const TriangleSource& source, const SetupTriangle& tri,
                           TileBuffer& tile, int n);
// Whether the rasterizer leaves a step's depth writes to the fragment stage.
inline bool defersDepth(const FrameContext& frame, const StepShading& step) {
  return step.blend ||
         (step.textures && !frame.depthLight && step.textures->alphaMode == scene::AlphaMode::Mask);
}
// How many of ShadeLanes::values a step's phong fragments interpolate: the tangent only
// for a model that reads it.
inline int phongValueCount(const StepShading& step) {
  return shading::usesTangentFrame(step.constants.surface) ? kLaneValues : kLaneValuesUntangented;
}
// The phong fragments of the fragment list (tile.frag*, n of them, from a triangle whose
// planes are `planes`), into the lanes: covered samples from `masks` (null: one sample).
// The caller has set tile.laneStep to the fragments' step.
void pushPhongFragmentList(const FrameContext& frame, TileBuffer& tile, const AttributePlanes& planes, int n,
                           const std::uint8_t* masks, glm::vec3 faceNormal);
// One phong fragment with its interpolated values (rows of ShadeLanes::values) and its
// triangle's face normal (faceNormal; used with shadows).
void pushPhongFragment(const FrameContext& frame, const StepShading& step, TileBuffer& tile, std::uint16_t pixel,
                       unsigned mask, const std::array<float, kLaneValues>& values, glm::vec3 faceNormal);
// The unit normal of the plane through the varyings' world positions, zero when they are
// collinear: phong's geometric normal for the shadow lookup (GL: from dFdx, dFdy).
glm::vec3 faceNormal(const std::array<Varyings, 3>& v);
glm::vec3 faceNormal(glm::vec3 p0, glm::vec3 p1, glm::vec3 p2);  // the same from the positions
glm::vec3 faceNormal(const std::array<const float*, 3>& positions);  // from TriangleSource::vertexData
// Lights and writes the waiting phong fragments.
void flushFragments(const FrameContext& frame, TileBuffer& tile);

// Edge coefficients of a setup triangle: E_i(X, Y) = a[i] X + b[i] Y + c[i] (fixed point).
struct EdgeEquations {
  std::array<std::int64_t, 3> a{}, b{}, c{};
  explicit EdgeEquations(const SetupTriangle& t) {
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t j = (i + 1) % 3, k = (i + 2) % 3;
      const std::int64_t dx = std::int64_t(t.x[k]) - t.x[j];
      const std::int64_t dy = std::int64_t(t.y[k]) - t.y[j];
      a[i] = -dy;
      b[i] = dx;
      c[i] = dy * t.x[j] - dx * t.y[j];
    }
  }
  std::int64_t at(std::size_t i, std::int64_t X, std::int64_t Y) const { return a[i] * X + b[i] * Y + c[i]; }
};

void rasterizeTiled(const FrameContext& frame, const TriangleSource& source, const SetupTriangle& tri,
                    TileBuffer& tile);
void rasterizeScanline(const FrameContext& frame, const TriangleSource& source, const SetupTriangle& tri,
                       TileBuffer& tile);

}  // namespace shadelab::render::cpu
