// The `tiled` strategy: integer edge functions (Pineda 1988, "A Parallel Algorithm for
// Polygon Rasterization") over the triangle's bounding box within the tile. With one sample
// per pixel:
// - a tiny triangle's covered pixels come from setup (SetupTriangle::coverage): only their
//   depths are tested here (tinyFragments);
// - a triangle spanning under 64 pixels is tested a row of up to 64 pixels (or two rows of up
//   to 8, four of up to 4) at a time in AVX-512 vectors when the frame runs AVX-512
//   (avx512::boxFragments);
// - else, in a box of more than 64 pixels, each row's covered span is solved from the three
//   edge functions exactly (one integer division per edge and row) instead of testing every
//   pixel, and handed to the sink whole (boxSpans): the pixel-bound case then costs a depth
//   test per pixel;
// - smaller boxes test each pixel, a row's coverage as a bit mask (smallBoxFragments).
// With more samples every sample of the box is tested (sampleFragments).
#include <shadelab/render/cpu/avx512.h>
#include <shadelab/render/cpu/raster.h>

#include <algorithm>

namespace shadelab::render::cpu {

namespace {

inline constexpr int kSpanMinPixels = 64;  // smaller boxes: per-pixel tests
static_assert(kSpanMinPixels <= 64, "a small box's row is a 64-bit coverage mask");

// A tiny triangle (SetupTriangle::coverage): the depths of its covered pixels in this tile,
// in column order within each row as the other loops; returns the fragment list's length.
int tinyFragments(const FrameContext& frame, const SetupTriangle& tri, const TileBox& box, bool deferDepth,
                  TileBuffer& tile) {
  const DepthPlane zPlane(tri);
  const std::int64_t sampleX = frame.samples->fixed[0].x, sampleY = frame.samples->fixed[0].y;
  // The box's pixels in this tile: columns c0..c1, rows r0..r1 of the 4 x 4 grid.
  const unsigned columns = ((1u << (box.c1 - box.c0 + 1)) - 1) << (box.c0 - tri.colMin);
  unsigned inTile = 0;
  for (int r = box.r0; r <= box.r1; ++r) inTile |= columns << (kTinyBox * (r - tri.rowMin));
  int n = 0;
  for (unsigned bits = tri.coverage & inTile; bits != 0; bits &= bits - 1) {
    const int k = __builtin_ctz(bits);
    const int c = tri.colMin + k % kTinyBox, r = tri.rowMin + k / kTinyBox;
    float& depth = tile.depth[tile.index(c - tile.x0, r - tile.y0)];
    const float z = zPlane.at(std::int64_t(c) * kSubpixelOne + sampleX, std::int64_t(r) * kSubpixelOne + sampleY);
    if (z < depth) {  // GL_LESS
      if (!deferDepth) depth = z;
      tile.appendFragment(n++, tri, c, r, 1u);
    }
  }
  return n;
}

// A small box with one sample per pixel (most triangles of a dense mesh): the three edge
// functions at the pixel's sample, stepped from column to column; the row's coverage as a
// bit mask first (no branch per pixel: whether a pixel of a tiny triangle is covered is
// unpredictable), then its covered pixels in order.
int smallBoxFragments(const FrameContext& frame, const SetupTriangle& tri, const EdgeEquations& e, const TileBox& box,
                      bool deferDepth, TileBuffer& tile) {
  const DepthPlane zPlane(tri);
  const std::int64_t sampleX = frame.samples->fixed[0].x, sampleY = frame.samples->fixed[0].y;
  const std::array<std::int64_t, 3> thr = {tri.threshold[0], tri.threshold[1], tri.threshold[2]};
  const std::array<std::int64_t, 3> stepX = {e.a[0] * kSubpixelOne, e.a[1] * kSubpixelOne, e.a[2] * kSubpixelOne};
  const std::int64_t X0 = std::int64_t(box.c0) * kSubpixelOne + sampleX;
  int n = 0;
  for (int r = box.r0; r <= box.r1; ++r) {
    const std::int64_t Y = std::int64_t(r) * kSubpixelOne + sampleY;
    std::int64_t e0 = e.at(0, X0, Y), e1 = e.at(1, X0, Y), e2 = e.at(2, X0, Y);
    float* depth = &tile.depth[tile.index(0, r - tile.y0)] - tile.x0;
    std::uint64_t covered = 0;  // the box has at most kSpanMinPixels columns
    for (int k = 0; k <= box.c1 - box.c0; ++k, e0 += stepX[0], e1 += stepX[1], e2 += stepX[2])
      covered |= std::uint64_t(int(e0 >= thr[0]) & int(e1 >= thr[1]) & int(e2 >= thr[2])) << k;
    for (; covered != 0; covered &= covered - 1) {
      const int c = box.c0 + __builtin_ctzll(covered);
      const float z = zPlane.at(std::int64_t(c) * kSubpixelOne + sampleX, Y);
      if (z < depth[c]) {  // GL_LESS
        if (!deferDepth) depth[c] = z;
        tile.appendFragment(n++, tri, c, r, 1u);
      }
    }
  }
  return n;
}

// Every sample of every pixel of the box (MSAA); a pixel with a covered sample that passes
// is a fragment with those samples. Its attributes are taken at the pixel centre,
// extrapolated when the centre is outside (as GL does without `centroid`).
int sampleFragments(const FrameContext& frame, const SetupTriangle& tri, const EdgeEquations& e, const TileBox& box,
                    bool deferDepth, TileBuffer& tile) {
  const DepthPlane zPlane(tri);
  const SamplePattern& pattern = *frame.samples;
  const int samples = pattern.count;
  const std::array<std::int64_t, 3> thr = {tri.threshold[0], tri.threshold[1], tri.threshold[2]};
  // Edge function offsets from the pixel's corner to each sample.
  std::array<std::array<std::int64_t, 3>, kMaxSamples> sampleOffset{};
  for (std::size_t i = 0; i < 3; ++i)
    for (int s = 0; s < samples; ++s)
      sampleOffset[std::size_t(s)][i] =
          e.a[i] * pattern.fixed[std::size_t(s)].x + e.b[i] * pattern.fixed[std::size_t(s)].y;
  const std::array<std::int64_t, 3> stepX = {e.a[0] * kSubpixelOne, e.a[1] * kSubpixelOne, e.a[2] * kSubpixelOne};
  int n = 0;
  for (int r = box.r0; r <= box.r1; ++r) {
    std::array<std::int64_t, 3> row{};
    for (std::size_t i = 0; i < 3; ++i)
      row[i] = e.at(i, std::int64_t(box.c0) * kSubpixelOne, std::int64_t(r) * kSubpixelOne);
    for (int c = box.c0; c <= box.c1; ++c) {
      float* depth = &tile.depth[tile.index(c - tile.x0, r - tile.y0) * std::size_t(samples)];
      unsigned mask = 0;
      for (int s = 0; s < samples; ++s) {
        const auto& off = sampleOffset[std::size_t(s)];
        if (row[0] + off[0] < thr[0] || row[1] + off[1] < thr[1] || row[2] + off[2] < thr[2]) continue;
        const float z = zPlane.at(std::int64_t(c) * kSubpixelOne + pattern.fixed[std::size_t(s)].x,
                                  std::int64_t(r) * kSubpixelOne + pattern.fixed[std::size_t(s)].y);
        if (z < depth[s]) {  // GL_LESS
          if (!deferDepth) depth[s] = z;
          mask |= 1u << s;
        }
      }
      if (mask) tile.appendFragment(n++, tri, c, r, mask);
      for (std::size_t i = 0; i < 3; ++i) row[i] += stepX[i];
    }
  }
  return n;
}

// A box of more than kSpanMinPixels pixels with one sample: each row's covered span solved
// from the edge functions at the pixel centres, E_i(c) = E_i(c0) + a_i 256 (c - c0) >= thr_i,
// its depths computed first (a kernel), then handed to the sink whole (takesSpans) or tested
// pixel by pixel into the fragment list. Returns the list's length.
template <class Sink>
int boxSpans(const FrameContext& frame, const SetupTriangle& tri, const EdgeEquations& e, const TileBox& box,
             bool deferDepth, TileBuffer& tile, Sink& sink) {
  const DepthPlane zPlane(tri);
  const bool spans = sink.takesSpans();
  const std::array<std::int64_t, 3> thr = {tri.threshold[0], tri.threshold[1], tri.threshold[2]};
  const std::int64_t X0 = std::int64_t(box.c0) * kSubpixelOne + kHalfPixel;
  int n = 0;
  for (int r = box.r0; r <= box.r1; ++r) {
    const std::int64_t Y = std::int64_t(r) * kSubpixelOne + kHalfPixel;
    std::int64_t lo = box.c0, hi = box.c1;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::int64_t need = thr[i] - e.at(i, X0, Y);  // E_i(c) - E_i(c0) >= need
      const std::int64_t step = e.a[i] * kSubpixelOne;
      if (step > 0) lo = std::max(lo, box.c0 + ceilDiv(need, step));
      else if (step < 0) hi = std::min(hi, box.c0 + floorDiv(-need, -step));
      else if (need > 0) hi = lo - 1;
    }
    if (lo > hi) continue;
    float z[kTileSize];
    SpanRow span;
    span.row = r;
    span.first = int(lo);
    span.count = int(hi - lo) + 1;
    span.z = z;
    span.dX0 = std::int32_t(std::int64_t(span.first) * kSubpixelOne + kHalfPixel - zPlane.x0);
    span.dY = std::int32_t(Y - tri.y[0]);
    frame.kernels->spanDepths(zPlane.z0, zPlane.dzdX, zPlane.dzdY * double(Y - zPlane.y0), span.dX0, span.count, z);
    if (spans) {
      sink.span(span);
      continue;
    }
    float* depth = &tile.depth[tile.index(0, r - tile.y0)] - tile.x0;
    for (int i = 0; i < span.count; ++i) {
      if (z[i] < depth[span.first + i]) {  // GL_LESS
        if (!deferDepth) depth[span.first + i] = z[i];
        tile.appendFragment(n++, tri, span.first + i, r, 1u);
      }
    }
  }
  return n;
}

// Whether the AVX-512 rows take a one-sample triangle: the frame runs AVX-512 and the
// triangle spans under 64 pixels both ways (their 32-bit edge functions are exact then).
bool takesVectorRows(const FrameContext& frame, const SetupTriangle& tri, const TileBox& box) {
  const auto extent = [](const std::array<std::int32_t, 3>& v) {
    return std::max({v[0], v[1], v[2]}) - std::min({v[0], v[1], v[2]});
  };
  return frame.isa == CpuIsa::Avx512 && box.c1 - box.c0 < 64 && extent(tri.x) < 64 * kSubpixelOne &&
         extent(tri.y) < 64 * kSubpixelOne;
}

// One triangle in one tile: its coverage and depth test by the first of the loops above that
// applies, its fragments to the step's sink.
template <class Sink>
__attribute__((hot)) void rasterizeTriangle(const FrameContext& frame, const TriangleSource& source,
                                            const SetupTriangle& tri, TileBuffer& tile) {
  const TileBox box(tri, tile);
  if (box.empty()) return;
  Sink sink(frame, source, tri, tile);
  const bool deferDepth = source.step->deferDepth;
  int n = 0;
  if (tri.coverage != 0) {
    n = tinyFragments(frame, tri, box, deferDepth, tile);
  } else if (frame.samples->count > 1) {
    n = sampleFragments(frame, tri, EdgeEquations(tri), box, deferDepth, tile);
  } else if (takesVectorRows(frame, tri, box)) {
    if (const std::optional<glm::vec4> color = sink.boxColor()) {
      avx512::boxFlatColor(tri, EdgeEquations(tri), frame.samples->fixed[0], box, *color, tile);
      return;
    }
    n = avx512::boxFragments(tri, EdgeEquations(tri), frame.samples->fixed[0], box, !deferDepth, tile);
  } else if ((box.c1 - box.c0 + 1) * (box.r1 - box.r0 + 1) > kSpanMinPixels) {
    n = boxSpans(frame, tri, EdgeEquations(tri), box, deferDepth, tile, sink);
  } else {
    n = smallBoxFragments(frame, tri, EdgeEquations(tri), box, deferDepth, tile);
  }
  if (n > 0) sink.fragments(n);
}

}  // namespace

void rasterizeBinTiled(const FrameContext& frame, const Chunk& chunk, std::size_t tileIndex, TileBuffer& tile) {
  forEachBinnedTriangle(frame, chunk, tileIndex,
                        [&]<class Sink>(SinkTag<Sink>, const TriangleSource& source, const SetupTriangle& tri) {
                          rasterizeTriangle<Sink>(frame, source, tri, tile);
                        });
}

}  // namespace shadelab::render::cpu
