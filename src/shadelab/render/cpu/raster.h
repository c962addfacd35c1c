// The rasterizers: which samples of a tile a setup triangle covers, and the depth test
// (GL_LESS, early: before the fragment stage, which never changes depth except for a
// deferring step, StepShading::deferDepth). What they find goes to the step's sink
// (fragment_stage.h) as fragment lists or, with one sample, spans. Two strategies:
// - tiled (raster_tiled.cpp): integer edge functions over the triangle's box in the tile;
// - scanline (raster_scanline.cpp): the thesis's edge walk from scanline to scanline, with
//   depth interpolated bilinearly along the edges and the span.
// Both cover the same samples (the top-left rule on the same fixed-point edges) and compute
// the same depths, so they give the same image. Internal.
#pragma once

#include <shadelab/render/cpu/fragment_stage.h>

namespace shadelab::render::cpu {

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

// The pixels of a triangle's box within a tile, inclusive (GL rows); empty when c0 > c1 or
// r0 > r1.
struct TileBox {
  int c0, c1, r0, r1;
  TileBox(const SetupTriangle& tri, const TileBuffer& tile)
      : c0(std::max(tri.colMin, tile.x0)),
        c1(std::min(tri.colMax, tile.x0 + tile.w - 1)),
        r0(std::max(tri.rowMin, tile.y0)),
        r1(std::min(tri.rowMax, tile.y0 + tile.h - 1)) {}
  bool empty() const { return c0 > c1 || r0 > r1; }
};

// Calls rasterizeTriangle(SinkTag<Sink>{}, source, setupTriangle) for every triangle of
// `chunk` binned to tile `tileIndex`, in submission order, Sink the sink of the chunk's step's
// shading path: a rasterizer's loop over a bin, the path chosen once for it.
template <class RasterizeTriangle>
void forEachBinnedTriangle(const FrameContext& frame, const Chunk& chunk, std::size_t tileIndex,
                           RasterizeTriangle&& rasterizeTriangle) {
  const TriangleSource base{&frame, &chunk, &frame.steps[chunk.step], 0};
  withSink(base.step->path, [&]<class Sink>(SinkTag<Sink> sink) {
    TriangleSource source = base;
    for (std::uint32_t k = chunk.binOffsets[tileIndex]; k < chunk.binOffsets[tileIndex + 1]; ++k) {
      source.survivor = chunk.binTriangles[k];
      rasterizeTriangle(sink, source, source.setup());
    }
  });
}

// The triangles of `chunk` binned to tile `tileIndex`, in submission order, through the
// sink of their step's shading path, with one strategy's rasterizer.
void rasterizeBinTiled(const FrameContext& frame, const Chunk& chunk, std::size_t tileIndex, TileBuffer& tile);
void rasterizeBinScanline(const FrameContext& frame, const Chunk& chunk, std::size_t tileIndex, TileBuffer& tile);

}  // namespace shadelab::render::cpu
