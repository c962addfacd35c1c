// The `scanline` strategy, the thesis's own: each edge walked from scanline to scanline with
// an exact integer DDA (the x where it crosses the scanline kept as quotient and remainder,
// so spans agree with the edge functions of the tiled strategy sample for sample), spans
// walked pixel by pixel, and depth interpolated bilinearly: first along the two edges
// bounding the span, z_a = z_1 + (z_2 - z_1)(y_s - y_1)/(y_2 - y_1), then along the span,
// z_p = z_a + (z_b - z_a)(x_p - x_a)/(x_b - x_a) (the thesis's eqs. 4-17..4-19, which it
// writes for intensities; in double, the same linear function as the tiled strategy's depth
// plane to far below a float's rounding step). The covered pixels go to the step's sink as
// a fragment list, whose attributes the fragment stage interpolates.
#include <shadelab/render/cpu/raster.h>

#include <algorithm>

namespace shadelab::render::cpu {

namespace {

// One edge's crossing of successive scanlines, Y = Y0 + 256 k. A left edge (dy < 0) bounds
// covered samples from below, X >= x_j + ceil(N / D); a right edge (dy > 0) from above,
// X <= x_j + floor(N / D); floor(N / D) is carried as quotient and remainder.
struct EdgeWalk {
  int side = 0;  // -1 left, +1 right, 0 horizontal
  std::int64_t xj = 0;
  std::int64_t d = 1, q = 0, rem = 0, stepQ = 0, stepRem = 0;
  // Horizontal edges: E_i = dx (Y - y_j) does not depend on X.
  std::int64_t hdx = 0, hyj = 0, hthr = 0;
  bool horizontalInside = false;

  void init(const SetupTriangle& t, std::size_t i, std::int64_t y0) {
    const std::size_t j = (i + 1) % 3, k = (i + 2) % 3;
    const std::int64_t dx = std::int64_t(t.x[k]) - t.x[j];
    const std::int64_t dy = std::int64_t(t.y[k]) - t.y[j];
    const std::int64_t thr = t.threshold[i];
    xj = t.x[j];
    if (dy == 0) {
      side = 0;
      hdx = dx;
      hyj = t.y[j];
      hthr = thr;
      horizontalInside = hdx * (y0 - hyj) >= hthr;
      return;
    }
    std::int64_t n, step;
    if (dy < 0) {  // E_i >= thr  <=>  X - x_j >= (thr - dx (Y - y_j)) / -dy
      side = -1;
      d = -dy;
      n = thr - dx * (y0 - t.y[j]);
      step = -dx * kSubpixelOne;
    } else {  // E_i >= thr  <=>  X - x_j <= (dx (Y - y_j) - thr) / dy
      side = 1;
      d = dy;
      n = dx * (y0 - t.y[j]) - thr;
      step = dx * kSubpixelOne;
    }
    q = floorDiv(n, d);
    rem = n - q * d;
    stepQ = floorDiv(step, d);
    stepRem = step - stepQ * d;
  }
  // Narrows [lo, hi] (pixel columns whose sample at offset ox is covered) on this scanline.
  void clamp(int& lo, int& hi, std::int64_t ox) const {
    if (side < 0) {
      const std::int64_t bound = xj + q + (rem != 0 ? 1 : 0);
      lo = int(std::max<std::int64_t>(lo, ceilDiv(bound - ox, kSubpixelOne)));
    } else if (side > 0) {
      hi = int(std::min<std::int64_t>(hi, floorDiv(xj + q - ox, kSubpixelOne)));
    } else if (!horizontalInside) {
      hi = lo - 1;
    }
  }
  void next(std::int64_t y) {
    if (side == 0) {
      horizontalInside = hdx * (y - hyj) >= hthr;
      return;
    }
    q += stepQ;
    rem += stepRem;
    if (rem >= d) {
      rem -= d;
      ++q;
    }
  }
};

// The triangle in pixel units with its vertices ordered by height, for the edge lerps.
struct ScanGeometry {
  std::array<double, 3> x{}, y{};
  std::array<int, 3> order{};  // lowest, middle, highest y
  explicit ScanGeometry(const SetupTriangle& t) {
    for (std::size_t i = 0; i < 3; ++i) {
      x[i] = double(t.x[i]) / kSubpixelOne;
      y[i] = double(t.y[i]) / kSubpixelOne;
    }
    order = {0, 1, 2};
    std::sort(order.begin(), order.end(), [&](int a, int b) { return y[std::size_t(a)] < y[std::size_t(b)]; });
  }
};

// The two edges bounding the span at height ys: the long edge (lowest to highest vertex)
// and the short edge that spans ys (extended past its end when ys lies outside the
// triangle, for MSAA's extrapolated pixel centres). `a` is the left one.
struct SpanEdges {
  std::array<int, 2> a{}, b{};
  double ta = 0.0, tb = 0.0;  // (y_s - y_1) / (y_2 - y_1) along each
  double xa = 0.0, xb = 0.0;
};

SpanEdges spanEdges(const ScanGeometry& g, double ys) {
  const int lo = g.order[0], mid = g.order[1], hi = g.order[2];
  const auto lerpT = [&](std::array<int, 2> e) {
    return (ys - g.y[std::size_t(e[0])]) / (g.y[std::size_t(e[1])] - g.y[std::size_t(e[0])]);
  };
  const auto xAt = [&](std::array<int, 2> e, double t) {
    return g.x[std::size_t(e[0])] + (g.x[std::size_t(e[1])] - g.x[std::size_t(e[0])]) * t;
  };
  const std::array<int, 2> longEdge = {lo, hi};
  const std::array<int, 2> lower = {lo, mid}, upper = {mid, hi};
  const bool lowerFlat = g.y[std::size_t(lo)] == g.y[std::size_t(mid)];
  const bool upperFlat = g.y[std::size_t(mid)] == g.y[std::size_t(hi)];
  std::array<int, 2> shortEdge = (ys < g.y[std::size_t(mid)] && !lowerFlat) || upperFlat ? lower : upper;
  SpanEdges s;
  const double tl = lerpT(longEdge);
  const double xl = xAt(longEdge, tl);
  double ts = lerpT(shortEdge);
  double xs = xAt(shortEdge, ts);
  if (xs == xl) {  // ys at the vertex where the two meet: the other short edge, extended
    shortEdge = shortEdge == lower ? upper : lower;
    ts = lerpT(shortEdge);
    xs = xAt(shortEdge, ts);
  }
  if (xl <= xs) {
    s.a = longEdge;
    s.ta = tl;
    s.xa = xl;
    s.b = shortEdge;
    s.tb = ts;
    s.xb = xs;
  } else {
    s.a = shortEdge;
    s.ta = ts;
    s.xa = xs;
    s.b = longEdge;
    s.tb = tl;
    s.xb = xl;
  }
  return s;
}

template <int N>
using ValueArray = std::array<double, std::size_t(N)>;

// The span's end values, eq. 4-17 (4-21 for normals) on each bounding edge.
template <int N>
void edgeValues(const SpanEdges& s, const std::array<ValueArray<N>, 3>& v, ValueArray<N>& ia, ValueArray<N>& ib) {
  const auto& a1 = v[std::size_t(s.a[0])];
  const auto& a2 = v[std::size_t(s.a[1])];
  const auto& b1 = v[std::size_t(s.b[0])];
  const auto& b2 = v[std::size_t(s.b[1])];
  for (std::size_t k = 0; k < std::size_t(N); ++k) {
    ia[k] = a1[k] + (a2[k] - a1[k]) * s.ta;
    ib[k] = b1[k] + (b2[k] - b1[k]) * s.tb;
  }
}

// Eq. 4-18/4-19 (4-22/4-23): along the span.
template <int N>
void spanValues(const SpanEdges& s, const ValueArray<N>& ia, const ValueArray<N>& ib, double xp, ValueArray<N>& out) {
  const double f = s.xb != s.xa ? (xp - s.xa) / (s.xb - s.xa) : 0.0;
  for (std::size_t k = 0; k < std::size_t(N); ++k) out[k] = ia[k] + (ib[k] - ia[k]) * f;
}

// Pass 1, per sample position: coverage by the edge walk, depth by the bilinear lerp; the
// covered samples that pass the depth test into tile.mask. Returns the columns used, [lo, hi]
// (lo > hi: none).
std::pair<int, int> coverSamples(const FrameContext& frame, const SetupTriangle& tri, const TileBox& box,
                                 bool deferDepth, TileBuffer& tile) {
  const SamplePattern& pattern = *frame.samples;
  const int samples = pattern.count;
  const ScanGeometry geom(tri);
  const std::array<ValueArray<1>, 3> depthValues = {ValueArray<1>{double(tri.z[0])}, ValueArray<1>{double(tri.z[1])},
                                                    ValueArray<1>{double(tri.z[2])}};
  int usedLo = box.c1 + 1, usedHi = box.c0 - 1;
  for (int s = 0; s < samples; ++s) {
    const std::int64_t ox = pattern.fixed[std::size_t(s)].x;
    const std::int64_t oy = pattern.fixed[std::size_t(s)].y;
    std::array<EdgeWalk, 3> walk;
    for (std::size_t i = 0; i < 3; ++i) walk[i].init(tri, i, std::int64_t(box.r0) * kSubpixelOne + oy);
    for (int r = box.r0; r <= box.r1; ++r) {
      int lo = box.c0, hi = box.c1;
      for (const EdgeWalk& w : walk) w.clamp(lo, hi, ox);
      if (lo <= hi) {
        const double ys = double(std::int64_t(r) * kSubpixelOne + oy) / kSubpixelOne;
        const SpanEdges span = spanEdges(geom, ys);
        ValueArray<1> za{}, zb{}, zp{};
        edgeValues<1>(span, depthValues, za, zb);
        for (int c = lo; c <= hi; ++c) {
          spanValues<1>(span, za, zb, double(std::int64_t(c) * kSubpixelOne + ox) / kSubpixelOne, zp);
          const float z = float(zp[0]);
          const std::size_t px = tile.index(c - tile.x0, r - tile.y0);
          float& depth = tile.depth[px * std::size_t(samples) + std::size_t(s)];
          if (z < depth) {  // GL_LESS
            if (!deferDepth) depth = z;
            tile.mask[px] = std::uint8_t(tile.mask[px] | (1u << s));
          }
        }
        usedLo = std::min(usedLo, lo);
        usedHi = std::max(usedHi, hi);
      }
      const std::int64_t nextY = std::int64_t(r + 1) * kSubpixelOne + oy;
      for (EdgeWalk& w : walk) w.next(nextY);
    }
  }
  return {usedLo, usedHi};
}

// Pass 2: the pixels with a covered sample, row by row, into the fragment list (clearing
// tile.mask for the next triangle). Returns the list's length.
int collectFragments(const SetupTriangle& tri, const TileBox& box, int usedLo, int usedHi, TileBuffer& tile) {
  int n = 0;
  for (int r = box.r0; r <= box.r1; ++r) {
    for (int c = usedLo; c <= usedHi; ++c) {
      const std::size_t px = tile.index(c - tile.x0, r - tile.y0);
      if (!tile.mask[px]) continue;
      tile.appendFragment(n++, tri, c, r, tile.mask[px]);
      tile.mask[px] = 0;
    }
  }
  return n;
}

template <class Sink>
void rasterizeTriangle(const FrameContext& frame, const TriangleSource& source, const SetupTriangle& tri,
                       TileBuffer& tile) {
  const TileBox box(tri, tile);
  if (box.empty()) return;
  const auto [usedLo, usedHi] = coverSamples(frame, tri, box, source.step->deferDepth, tile);
  if (usedLo > usedHi) return;
  const int n = collectFragments(tri, box, usedLo, usedHi, tile);
  if (n > 0) Sink(frame, source, tri, tile).fragments(n);
}

}  // namespace

void rasterizeBinScanline(const FrameContext& frame, const Chunk& chunk, std::size_t tileIndex, TileBuffer& tile) {
  forEachBinnedTriangle(frame, chunk, tileIndex,
                        [&]<class Sink>(SinkTag<Sink>, const TriangleSource& source, const SetupTriangle& tri) {
                          rasterizeTriangle<Sink>(frame, source, tri, tile);
                        });
}

}  // namespace shadelab::render::cpu
