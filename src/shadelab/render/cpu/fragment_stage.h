// The fragment stage (shaders/gl/scene.frag, shadow_depth.frag): a tile's sample buffers,
// where a triangle's varyings come from, the plane equations attributes are interpolated
// with, and one sink per shading path (ShadingPath) that takes what the rasterizers find:
// - fragments(n): a triangle's covered fragments in the tile (TileBuffer::frag*), depth
//   tested (and, unless the step defers depth, written) by the rasterizer;
// - span(row): with one sample and takesSpans(), a large triangle's covered run of a row with
//   its depths, which the sink tests and writes itself (no fragment list);
// - boxColor(): FlatSink's opaque colour, which the AVX-512 rows may store as they find the
//   pixels (avx512.h).
// Flat fragments take their triangle's colour (the triangle stage's), gouraud ones their
// interpolated vertex colours, and the shadow pass's their light depth, all written at once;
// phong fragments are gathered kLanes at a time (across triangles of one step), their shadows
// looked up and lit together by the lane kernel, then written in the order they were
// produced (flushPhongLanes). Depth is tested and written as fragments are produced, so
// deferring the colour write keeps GL's result; blended steps (render::drawOrder, opacity < 1)
// test depth without writing it and blend in order. Textured steps (textured.cpp) sample each
// fragment where it lies; their phong fragments join the lanes with their own materials.
//
// Interpolation runs in double precision and is rounded to float once: the plane equations
// (the tiled strategy's spans and both strategies' fragment lists) and the few-fragment sums
// of edge functions are the same linear function, and in double their results agree far
// below a float's rounding step.
// Internal.
#pragma once

#include <shadelab/render/cpu/pipeline.h>

#include <optional>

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
  std::vector<float> depth;      // [(y * kTileSize + x) * samples + s]
  std::vector<glm::vec4> color;  // same layout
  std::vector<std::uint16_t> writes;
  std::vector<std::uint8_t> mask;  // scanline: per pixel, samples covered by the current triangle
  std::uint64_t fragments = 0;
  // The current triangle's fragments: pixel, covered samples, and the pixel centre's offset
  // from the triangle's vertex 0 in 1/256 pixel; kTilePixels + kFragmentListSlack each.
  std::vector<std::uint16_t> fragPixel;
  std::vector<std::uint8_t> fragMask;
  std::vector<std::int32_t> fragDX, fragDY;
  // Phong fragments waiting to be lit (all of one step: the tile loop flushes them when the
  // step changes, flushPhongLanes).
  ShadeLanes lanes{};
  int laneCount = 0;
  std::array<std::uint16_t, kLanes> lanePixel{};
  std::array<std::uint8_t, kLanes> laneMask{};
  std::array<float, kLanes> laneAlpha{};  // textured lanes (StepShading::texturedLanes): the source alpha
  // The shadow pass writes its depths straight into the map layer: the tile's row y at
  // texels + y * texelStride (one sample; `color` is unused).
  float* texels = nullptr;
  std::size_t texelStride = 0;
  // A finished one-sample tile (its depths and colours, swapped out of `depth` and `color`)
  // whose resolve into the image is spread over the next tile's lighting (a row per batch
  // of lit lanes, flushPhongLanes), so that its streaming stores drain while the lanes are
  // lit instead of stalling the thread; what is left goes when the next tile is done.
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
  // Resolves up to `rows` more rows of `pending` (ShadeKernels::resolveRow; the caller fences).
  void resolvePending(const ShadeKernels& kernels, int rows) {
    if (pending.next < pending.rows) resolvePendingRows(kernels, rows);
  }
  void resolvePendingRows(const ShadeKernels& kernels, int rows);
  std::size_t index(int x, int y) const { return std::size_t(y) * kTileSize + std::size_t(x); }
  // Appends fragment list entry n: pixel (c, r) (GL window pixel), its covered samples, its
  // centre's offset from the triangle's vertex 0.
  void appendFragment(int n, const SetupTriangle& tri, int c, int r, unsigned sampleMask) {
    fragPixel[std::size_t(n)] = std::uint16_t(index(c - x0, r - y0));
    fragMask[std::size_t(n)] = std::uint8_t(sampleMask);
    fragDX[std::size_t(n)] = std::int32_t(std::int64_t(c) * kSubpixelOne + kHalfPixel - tri.x[0]);
    fragDY[std::size_t(n)] = std::int32_t(std::int64_t(r) * kSubpixelOne + kHalfPixel - tri.y[0]);
  }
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
  // order): in the vertex stage's output (FrameContext::vertexColors, vertexValues), in a
  // clipped triangle's own varyings, or else in `scratch`, which varyings() fills.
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
// The same into an existing object (a sink's planes, made at its first covered row:
// assigning a returned one would copy all of its planes).
void attributePlanesInto(const SetupTriangle& tri, const std::array<const float*, 3>& v, int count, bool perspective,
                         AttributePlanes& out);

// z_w at window position (X, Y) (1/256 pixel), linear in screen space.
struct DepthPlane {
  double z0 = 0.0, dzdX = 0.0, dzdY = 0.0;
  std::int64_t x0 = 0, y0 = 0;
  explicit DepthPlane(const SetupTriangle& t);
  float at(std::int64_t X, std::int64_t Y) const { return float(z0 + dzdX * double(X - x0) + dzdY * double(Y - y0)); }
};

// glBlendFuncSeparate(SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ONE, ONE_MINUS_SRC_ALPHA): `color` with
// source alpha `alpha` over `dst`.
inline glm::vec4 blendOver(glm::vec3 color, float alpha, glm::vec4 dst) {
  return glm::vec4(color * alpha + glm::vec3(dst) * (1.0f - alpha), alpha + dst.w * (1.0f - alpha));
}

// Writes (or, for a blended step, blends) `color` into the samples of `pixel` in `mask`.
// `alpha` is the source alpha a blended step blends with (untextured: the opacity).
inline void writeFragment(const FrameContext& frame, const StepShading& step, TileBuffer& tile, std::uint16_t pixel,
                          unsigned mask, glm::vec3 color, float alpha) {
  ++tile.fragments;
  if (step.replacesColor) {  // the common case
    tile.color[pixel] = glm::vec4(color, 1.0f);
    return;
  }
  const std::size_t base = std::size_t(pixel) * std::size_t(tile.samples);
  for (int s = 0; s < tile.samples; ++s) {
    if (!(mask & (1u << s))) continue;
    glm::vec4& d = tile.color[base + std::size_t(s)];
    // Source alpha = shaders/gl/scene.frag's (the opacity, times the base colour texel's alpha).
    d = step.blend ? blendOver(color, alpha, d) : glm::vec4(color, 1.0f);
    if (frame.countWrites) ++tile.writes[base + std::size_t(s)];
  }
}
inline void writeFragment(const FrameContext& frame, const StepShading& step, TileBuffer& tile, std::uint16_t pixel,
                          unsigned mask, glm::vec3 color) {
  writeFragment(frame, step, tile, pixel, mask, color, step.opacity);
}

// A covered run of one row that a sink tests and writes itself (takesSpans): pixels
// [first, first + count) of GL row `row`, their depths z (DepthPlane's), the window offset
// (1/256 pixel) of the first pixel's centre from the triangle's vertex 0, (dX0, dY).
struct SpanRow {
  int row = 0, first = 0, count = 0;
  const float* z = nullptr;
  std::int32_t dX0 = 0, dY = 0;
};

// How many of ShadeLanes::values a step's phong fragments interpolate: the tangent only
// for a model that reads it.
inline int phongValueCount(const StepShading& step) {
  return shading::usesTangentFrame(step.constants.surface) ? kLaneValues : kLaneValuesUntangented;
}

// The sinks' shared part: the frame, the triangle and the tile they write.
class SinkBase {
 public:
  SinkBase(const FrameContext& frame, const TriangleSource& source, const SetupTriangle& tri, TileBuffer& tile)
      : m_frame(frame), m_source(source), m_step(*source.step), m_tri(tri), m_tile(tile) {}
  // The AVX-512 rows' own colour store: none but FlatSink's.
  std::optional<glm::vec4> boxColor() const { return std::nullopt; }

 protected:
  // The tile's depths of span `s` (its first pixel's).
  float* spanDepth(const SpanRow& s) const {
    return &m_tile.depth[m_tile.index(s.first - m_tile.x0, s.row - m_tile.y0)];
  }
  std::uint16_t spanPixel(const SpanRow& s) const {
    return std::uint16_t(m_tile.index(s.first - m_tile.x0, s.row - m_tile.y0));
  }

  const FrameContext& m_frame;
  const TriangleSource& m_source;
  const StepShading& m_step;
  const SetupTriangle& m_tri;
  TileBuffer& m_tile;
};

// scene.frag with SHADING_FLAT: the triangle's one colour (flat.geom's g_color).
class FlatSink : public SinkBase {
 public:
  FlatSink(const FrameContext& frame, const TriangleSource& source, const SetupTriangle& tri, TileBuffer& tile)
      : SinkBase(frame, source, tri, tile), m_color(source.flatColor()) {}
  bool takesSpans() const { return m_step.replacesColor; }
  std::optional<glm::vec4> boxColor() const {
    return m_step.replacesColor ? std::optional<glm::vec4>(glm::vec4(m_color, 1.0f)) : std::nullopt;
  }
  void span(const SpanRow& s) {
    float* depth = spanDepth(s);
    glm::vec4* color = &m_tile.color[spanPixel(s)];
    const glm::vec4 c(m_color, 1.0f);
    for (int i = 0; i < s.count; ++i) {
      if (s.z[i] < depth[i]) {  // GL_LESS
        depth[i] = s.z[i];
        color[i] = c;
        ++m_tile.fragments;
      }
    }
  }
  void fragments(int n);

 private:
  glm::vec3 m_color;
};

// scene.frag with SHADING_GOURAUD: the vertices' lit colours, interpolated.
class GouraudSink : public SinkBase {
 public:
  using SinkBase::SinkBase;
  bool takesSpans() const { return m_step.replacesColor; }
  void span(const SpanRow& s);
  void fragments(int n);

 private:
  AttributePlanes m_planes;  // the colours, made at the first span
  bool m_planesReady = false;
};

// scene.frag with SHADING_PHONG: position, normal and tangent interpolated, lit per pixel in
// the tile's lanes.
class PhongSink : public SinkBase {
 public:
  using SinkBase::SinkBase;
  bool takesSpans() const { return m_step.replacesColor; }
  void span(const SpanRow& s);
  void fragments(int n);

 private:
  void prepare();  // the planes and the geometric normal, at the first span
  AttributePlanes m_planes;
  glm::vec3 m_geometricNormal{0.0f};  // with shadows: the triangle's face normal
  bool m_planesReady = false;
};

// shadow_depth.frag: shading::shadowDepth of the (perspective-correct) world position into
// the map layer (TileBuffer::texels).
class ShadowDepthSink : public SinkBase {
 public:
  using SinkBase::SinkBase;
  bool takesSpans() const { return true; }
  void span(const SpanRow& s);
  void fragments(int n);

 private:
  AttributePlanes m_planes;  // world positions, made at the first span
  bool m_planesReady = false;
};

// Both UV sets at a pixel and their derivatives along window x and y, and the vertex colour
// there (what multiplies the base colour texel: 1 without vertex colours).
struct UvFootprint {
  std::array<glm::vec2, 2> uv{};
  std::array<glm::vec2, 2> ddx{};
  std::array<glm::vec2, 2> ddy{};
  glm::vec4 vertexColor{1.0f};
};
// A textured triangle's planes (kTexturedPlanes, shade_kernel.h) start at kVaryingUv.
static_assert(kVaryingVertexColor == kVaryingUv + 4);
// From the planes of attributePlanes(tri, v, kVaryingUv, kTexturedPlanes) (q = value / w_clip
// and r = 1 / w_clip with `perspective`, else the values themselves), per 1/256 pixel, at
// window offset (dX, dY) from vertex 0.
UvFootprint uvFootprint(const AttributePlanes& uvPlanes, std::int32_t dX, std::int32_t dY);
// textures.glsl's sampleSlot: the slot's texture at the footprint, trilinear at the level of
// detail of its derivatives; an absent slot reads vec4(1).
glm::vec4 sampleSlot(const std::optional<scene::TextureBinding>& slot, const UvFootprint& footprint);
// scene.frag's textured material at a pixel: metallic-roughness (with the base colour texel
// `base`), the clearcoat and specular layers' maps, and the coat's normal (its own normal map
// about the interpolated unit normal n, else n: never the base's normal map).
shading::SurfaceMaterial texturedSurface(const shading::SurfaceMaterial& m, const scene::MaterialTextures& textures,
                                         const UvFootprint& footprint, glm::vec4 base, glm::vec3 n, glm::vec4 tangent);

// scene.frag with TEXTURES (textured.cpp): every fragment sampled and shaded where it lies.
// Mask cut-outs write their depths here (the rasterizer only tests them): discarded
// fragments write neither colour nor depth.
class TexturedSink : public SinkBase {
 public:
  using SinkBase::SinkBase;
  bool takesSpans() const { return false; }
  void span(const SpanRow&) {}
  void fragments(int n);
};

// Calls fn(Sink{}) (a default-constructed tag of the sink's type) for the sink of `path`.
template <class Sink>
struct SinkTag {};
template <class Fn>
void withSink(ShadingPath path, Fn&& fn) {
  switch (path) {
    case ShadingPath::Flat: return fn(SinkTag<FlatSink>{});
    case ShadingPath::Gouraud: return fn(SinkTag<GouraudSink>{});
    case ShadingPath::Phong: return fn(SinkTag<PhongSink>{});
    case ShadingPath::Textured: return fn(SinkTag<TexturedSink>{});
    case ShadingPath::ShadowDepth: return fn(SinkTag<ShadowDepthSink>{});
  }
}

// shading::triangleFaceNormal of the world positions (the first three floats) of a
// triangle's vertices, in its order: phong's geometric normal for the shadow lookup (GL: from
// dFdx and dFdy of the world position).
glm::vec3 faceNormal(const std::array<const float*, 3>& positions);
inline glm::vec3 faceNormal(const std::array<Varyings, 3>& v) {
  return faceNormal({&v[0][kVaryingPosition], &v[1][kVaryingPosition], &v[2][kVaryingPosition]});
}

// Lights and writes the phong fragments waiting in the tile's lanes, all of `step`.
void flushPhongLanes(const FrameContext& frame, const StepShading& step, TileBuffer& tile);

}  // namespace shadelab::render::cpu
