// Primitive setup, GL's fixed function between the vertex and fragment stages: near-plane
// (and guard-band) clipping in clip space, perspective divide and viewport for clipped
// vertices, culling, triangle setup, the rejection of triangles that cover no sample, and
// binning into tiles.
#include <shadelab/core/error.h>
#include <shadelab/render/cpu/avx512.h>
#include <shadelab/shading/frame.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstring>

namespace shadelab::render::cpu {

namespace {

// SetupTriangle::coverage of a tiny triangle with its sample at (sampleX, sampleY) in the
// pixel: the 4 x 4 pixels from (colMin, rowMin) tested at once, E_i stepped by adding a_i
// and b_i (times 256) from the first; bits outside the box cleared. Exact in 32 bits: the
// vertices span under 8 pixels and the samples lie within 4 pixels of them, so
// |E_i| = |dx (Y - y_j) - dy (X - x_j)| < 2 * 2^11 * 2^12 = 2^24. No branch per pixel (which a
// tiny triangle makes unpredictable), four pixels a vector with SSE2.
inline std::uint16_t tinyCoverage(const SetupTriangle& t, std::int32_t sampleX, std::int32_t sampleY) {
  const std::int32_t X0 = t.colMin * kSubpixelOne + sampleX, Y0 = t.rowMin * kSubpixelOne + sampleY;
  std::int32_t e0[3], a[3], b[3];
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t j = (i + 1) % 3, k = (i + 2) % 3;
    const std::int32_t dx = t.x[k] - t.x[j], dy = t.y[k] - t.y[j];
    e0[i] = dx * (Y0 - t.y[j]) - dy * (X0 - t.x[j]) - t.threshold[i];  // covered iff >= 0
    a[i] = -dy * kSubpixelOne;
    b[i] = dx * kSubpixelOne;
  }
  unsigned mask = 0;
#if defined(__SSE2__)
  __m128i row[3];  // E_i at columns 0..3 of the row
  for (int i = 0; i < 3; ++i) row[i] = _mm_setr_epi32(e0[i], e0[i] + a[i], e0[i] + 2 * a[i], e0[i] + 3 * a[i]);
  const __m128i minusOne = _mm_set1_epi32(-1);
  for (int r = 0; r < kTinyBox; ++r) {
    const __m128i inside =
        _mm_and_si128(_mm_and_si128(_mm_cmpgt_epi32(row[0], minusOne), _mm_cmpgt_epi32(row[1], minusOne)),
                      _mm_cmpgt_epi32(row[2], minusOne));
    mask |= unsigned(_mm_movemask_ps(_mm_castsi128_ps(inside))) << (4 * r);
    for (int i = 0; i < 3; ++i) row[i] = _mm_add_epi32(row[i], _mm_set1_epi32(b[i]));
  }
#else
  for (int r = 0; r < kTinyBox; ++r)
    for (int c = 0; c < kTinyBox; ++c) {
      bool inside = true;
      for (int i = 0; i < 3; ++i) inside &= e0[i] + a[i] * c + b[i] * r >= 0;
      mask |= unsigned(inside) << (4 * r + c);
    }
#endif
  const int w = t.colMax - t.colMin + 1, h = t.rowMax - t.rowMin + 1;
  const unsigned columns = (1u << w) - 1;
  const unsigned box = columns * (0x1111u & ((1u << (4 * h)) - 1));  // the box's w columns in each of its h rows
  return std::uint16_t(mask & box);
}

// setupTriangle's body, inlined into the setup loop (a call per triangle of every mesh).
__attribute__((always_inline)) inline bool setupTriangleInline(const FrameContext& frame, std::array<WindowVertex, 3> w,
                                                               std::array<std::uint32_t, 3> indices, CullFace cull,
                                                               SetupTriangle& t) {
  std::int64_t area2 = (std::int64_t(w[1].x) - w[0].x) * (std::int64_t(w[2].y) - w[0].y) -
                       (std::int64_t(w[2].x) - w[0].x) * (std::int64_t(w[1].y) - w[0].y);
  if (area2 == 0) return false;
  const bool front = area2 > 0;  // counter-clockwise in window coordinates (y up)
  if ((cull == CullFace::Back && !front) || (cull == CullFace::Front && front)) return false;
  if (!front) {
    std::swap(w[1], w[2]);
    std::swap(indices[1], indices[2]);
    area2 = -area2;
  }
  for (std::size_t i = 0; i < 3; ++i) {
    t.x[i] = w[i].x;
    t.y[i] = w[i].y;
    t.z[i] = w[i].z;
    t.invW[i] = w[i].invW;
    t.vertex[i] = indices[i];
  }
  const std::int32_t xmin = std::min({t.x[0], t.x[1], t.x[2]}), xmax = std::max({t.x[0], t.x[1], t.x[2]});
  const std::int32_t ymin = std::min({t.y[0], t.y[1], t.y[2]}), ymax = std::max({t.y[0], t.y[1], t.y[2]});
  // Floor and ceiling divisions by the power of two kSubpixelOne as arithmetic shifts (the
  // coordinates and sample offsets stay far below 2^31).
  t.colMin = std::max(0, (xmin - frame.sampleMaxX + kSubpixelOne - 1) >> kSubpixelBits);
  t.colMax = std::min(frame.width - 1, (xmax - frame.sampleMinX) >> kSubpixelBits);
  t.rowMin = std::max(0, (ymin - frame.sampleMaxY + kSubpixelOne - 1) >> kSubpixelBits);
  t.rowMax = std::min(frame.height - 1, (ymax - frame.sampleMinY) >> kSubpixelBits);
  if (t.colMin > t.colMax || t.rowMin > t.rowMax) return false;
  // Top-left rule in GL window coordinates (y up), counter-clockwise: a left edge runs
  // downward (dy < 0), a top edge is horizontal with the interior below (dx < 0). Samples
  // exactly on such an edge are inside, on any other edge outside.
  for (std::size_t i = 0; i < 3; ++i) {
    const std::int32_t dx = t.x[(i + 2) % 3] - t.x[(i + 1) % 3];
    const std::int32_t dy = t.y[(i + 2) % 3] - t.y[(i + 1) % 3];
    t.threshold[i] = std::int8_t((dy < 0 || (dy == 0 && dx < 0)) ? 0 : 1);
  }
  t.area2 = area2;
  t.coverage = 0;
  // Small triangles (most of a dense mesh): test their few candidate samples here, so that
  // one covering none is neither binned nor rasterized; a tiny one's mask is kept.
  const SamplePattern& pattern = *frame.samples;
  if (pattern.count == 1 && t.colMax - t.colMin < kTinyBox && t.rowMax - t.rowMin < kTinyBox &&
      xmax - xmin < kTinyExtent && ymax - ymin < kTinyExtent) {
    t.coverage = tinyCoverage(t, pattern.fixed[0].x, pattern.fixed[0].y);
    return t.coverage != 0;
  }
  if (std::int64_t(t.colMax - t.colMin + 1) * (t.rowMax - t.rowMin + 1) * pattern.count <= 8) {
    for (std::int32_t r = t.rowMin; r <= t.rowMax; ++r)
      for (std::int32_t c = t.colMin; c <= t.colMax; ++c)
        for (int s = 0; s < pattern.count; ++s) {
          const std::int64_t X = std::int64_t(c) * kSubpixelOne + pattern.fixed[std::size_t(s)].x;
          const std::int64_t Y = std::int64_t(r) * kSubpixelOne + pattern.fixed[std::size_t(s)].y;
          bool inside = true;
          for (std::size_t i = 0; i < 3 && inside; ++i) {
            const std::size_t j = (i + 1) % 3, k = (i + 2) % 3;
            const std::int64_t e =
                (std::int64_t(t.x[k]) - t.x[j]) * (Y - t.y[j]) - (std::int64_t(t.y[k]) - t.y[j]) * (X - t.x[j]);
            inside = e >= t.threshold[i];
          }
          if (inside) return true;
        }
    return false;
  }
  return true;
}

}  // namespace

bool setupTriangle(const FrameContext& frame, std::array<WindowVertex, 3> w, std::array<std::uint32_t, 3> indices,
                   CullFace cull, SetupTriangle& t) {
  return setupTriangleInline(frame, w, indices, cull, t);
}

namespace {

// Signed distances to the clip planes; inside where >= 0. Plane 0 is the near plane
// z >= -w (GL's clip volume); 1..4 the guard band |x|, |y| <= g w.
float planeDistance(const glm::vec4& c, int plane, float gx, float gy) {
  switch (plane) {
    case 0: return c.z + c.w;
    case 1: return gx * c.w - c.x;
    case 2: return gx * c.w + c.x;
    case 3: return gy * c.w - c.y;
    default: return gy * c.w + c.y;
  }
}

// Sutherland & Hodgman 1974, "Reentrant Polygon Clipping", one plane. New vertices lerp
// every varying at the clip-space parameter t (perspective-correct), or for `screen`
// interpolation at the parameter of the new vertex's projection along the projected edge,
// as Mesa's draw module does for noperspective attributes (draw_pipe_clip.c, interp()).
int clipPolygon(const std::array<ClipVertex, kMaxPolygon>& in, int count, int plane, float gx, float gy,
                bool perspective, std::array<ClipVertex, kMaxPolygon>& out) {
  int n = 0;
  for (int i = 0; i < count; ++i) {
    const ClipVertex& a = in[std::size_t(i)];
    const ClipVertex& b = in[std::size_t((i + 1) % count)];
    const float da = planeDistance(a.clip, plane, gx, gy);
    const float db = planeDistance(b.clip, plane, gx, gy);
    if (da >= 0.0f) out[std::size_t(n++)] = a;
    if ((da >= 0.0f) != (db >= 0.0f)) {
      // Computed from the inside vertex, so shared edges of neighbours clip identically.
      const bool aInside = da >= 0.0f;
      const ClipVertex& p = aInside ? a : b;
      const ClipVertex& q = aInside ? b : a;
      const float dp = aInside ? da : db, dq = aInside ? db : da;
      const float t = dp / (dp - dq);
      ClipVertex& v = out[std::size_t(n++)];
      v.clip = p.clip + (q.clip - p.clip) * t;
      float tv = t;
      if (!perspective) {
        for (int k = 0; k < 2; ++k) {
          if (p.clip[k] != q.clip[k]) {
            const float pc = p.clip[k] / p.clip.w, qc = q.clip[k] / q.clip.w, vc = v.clip[k] / v.clip.w;
            tv = (vc - pc) / (qc - pc);
            break;
          }
        }
      }
      for (std::size_t k = 0; k < std::size_t(kVaryingCount); ++k)
        v.varyings[k] = p.varyings[k] + (q.varyings[k] - p.varyings[k]) * tv;
    }
  }
  return n;
}

}  // namespace

int clipToWindow(const FrameContext& frame, std::array<ClipVertex, kMaxPolygon>& poly,
                 std::array<WindowVertex, kMaxPolygon>& window) {
  const float gx = 1.0f + 2.0f * kGuardBandPixels / float(frame.width);
  const float gy = 1.0f + 2.0f * kGuardBandPixels / float(frame.height);
  // Trivially outside one plane: nothing to draw.
  for (int plane = 0; plane < 5; ++plane) {
    int outside = 0;
    for (int k = 0; k < 3; ++k) outside += planeDistance(poly[std::size_t(k)].clip, plane, gx, gy) < 0.0f ? 1 : 0;
    if (outside == 3) return 0;
  }
  std::array<ClipVertex, kMaxPolygon> tmp{};
  int count = 3;
  for (int plane = 0; plane < 5 && count >= 3; ++plane) {
    bool needed = false;
    for (int k = 0; k < count; ++k) needed |= planeDistance(poly[std::size_t(k)].clip, plane, gx, gy) < 0.0f;
    if (!needed) continue;
    count = clipPolygon(poly, count, plane, gx, gy, frame.perspective, tmp);
    poly = tmp;
  }
  if (count < 3) return 0;
  // Divide and viewport, as the vertex stage does.
  const float sx = 0.5f * float(frame.width), sy = 0.5f * float(frame.height);
  for (int k = 0; k < count; ++k) {
    const glm::vec4& c = poly[std::size_t(k)].clip;
    const float invW = 1.0f / c.w;
    const float xw = c.x * invW * sx + sx;
    const float yw = c.y * invW * sy + sy;
    window[std::size_t(k)] = {snapToSubpixel(xw), snapToSubpixel(yw), c.z * invW * 0.5f + 0.5f, invW};
  }
  return count;
}

namespace {

class ChunkBuilder {
 public:
  ChunkBuilder(FrameContext& frame, Chunk& chunk, std::size_t arena)
      : m_frame(frame), m_chunk(chunk), m_step(frame.steps[chunk.step]), m_setups(frame.setupArenas[arena].triangles) {
    m_chunk.setupArena = arena;
    m_chunk.setupOffset = m_setups.size();
    if (m_step.vertexOutput != VertexOutput::None) m_vertexUsed = frame.vertexUsed.data();
  }

  void build() {
    const std::vector<std::uint32_t>& indices = m_frame.scene->items[m_step.item].mesh->indices;
    const std::uint32_t base = std::uint32_t(m_step.vertexBase);
    m_chunk.survivors.clear();
    m_chunk.tileRects.clear();
    m_chunk.clipped.clear();
    m_chunk.survivors.reserve(m_chunk.triangleCount);
    m_chunk.tileRects.reserve(m_chunk.triangleCount);
    const std::size_t end = m_chunk.firstTriangle + m_chunk.triangleCount;
    std::size_t tri = m_chunk.firstTriangle;
    if (m_frame.isa == CpuIsa::Avx512 && m_frame.samples->count == 1) {
      avx512::SetupBlock block;
      for (; tri + 16 <= end; tri += 16) {
        avx512::setupTriangles(m_frame, &indices[3 * tri], base, m_step.cull, block);
        // In submission order: the lanes set up there, and the scalar path's.
        for (std::uint32_t lanes = block.kept | block.scalar; lanes != 0; lanes &= lanes - 1) {
          const int l = __builtin_ctz(lanes);
          if (block.scalar >> l & 1u) setupOne(indices, base, tri + std::size_t(l));
          else keepBlockLane(block, l, std::uint32_t(tri + std::size_t(l) - m_chunk.firstTriangle));
        }
      }
    }
    for (; tri < end; ++tri) setupOne(indices, base, tri);
    bin();
  }

 private:
  void setupOne(const std::vector<std::uint32_t>& indices, std::uint32_t base, std::size_t tri) {
    const WindowVertex* window = m_frame.window.data();
    const std::array<std::uint32_t, 3> v = {base + indices[3 * tri], base + indices[3 * tri + 1],
                                            base + indices[3 * tri + 2]};
    const std::array<WindowVertex, 3> w = {window[v[0]], window[v[1]], window[v[2]]};
    if (w[0].x == kOutsideWindow || w[1].x == kOutsideWindow || w[2].x == kOutsideWindow) {
      clip(std::uint32_t(tri), v);
      return;
    }
    // Set up in place (a copy of a triangle just written is a store-forwarding stall).
    SetupTriangle& t = m_setups.emplace_back();
    if (!setupTriangleInline(m_frame, w, v, m_step.cull, t)) {
      m_setups.pop_back();
      return;
    }
    keepLast(std::uint32_t(tri - m_chunk.firstTriangle));
    markUsed(v);
  }

  void keepBlockLane(const avx512::SetupBlock& block, int l, std::uint32_t survivor) {
    auto* t = reinterpret_cast<unsigned char*>(&m_setups.emplace_back());
    static_assert(sizeof(SetupTriangle) == 6 * 16);
    for (int g = 0; g < 6; ++g) std::memcpy(t + 16 * g, &block.piece[g][l & 3][4 * (l >> 2)], 16);
    m_chunk.survivors.push_back(survivor);
    m_chunk.tileRects.push_back(block.tileRect[l]);
    markUsed(block.vertex[0][l], block.vertex[1][l], block.vertex[2][l]);
  }

  // Records a survivor whose setup triangle is the arena's last.
  void keepLast(std::uint32_t survivor) {
    const SetupTriangle& t = m_setups.back();
    m_chunk.survivors.push_back(survivor);
    const auto tile = [](std::int32_t pixel) { return std::uint32_t(pixel) / std::uint32_t(kTileSize); };  // pixel >= 0
    m_chunk.tileRects.push_back(tile(t.colMin) | tile(t.colMax) << 8 | tile(t.rowMin) << 16 | tile(t.rowMax) << 24);
  }

  // Concurrent chunks may mark a shared vertex: relaxed atomic stores of the same value.
  void markUsed(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (std::uint8_t* used = m_vertexUsed) {  // a copy: the byte stores could alias the member
      std::atomic_ref<std::uint8_t>(used[a]).store(1, std::memory_order_relaxed);
      std::atomic_ref<std::uint8_t>(used[b]).store(1, std::memory_order_relaxed);
      std::atomic_ref<std::uint8_t>(used[c]).store(1, std::memory_order_relaxed);
    }
  }
  void markUsed(const std::array<std::uint32_t, 3>& v) { markUsed(v[0], v[1], v[2]); }

  void clip(std::uint32_t triangle, const std::array<std::uint32_t, 3>& v) {
    std::array<ClipVertex, kMaxPolygon> poly{};
    std::array<glm::vec3, 3> colors{};  // gouraud: lit here (the vertex stage's colours come after setup)
    if (m_step.vertexOutput == VertexOutput::Colors) lightVertices(m_frame, m_step, v.data(), 3, colors.data());
    for (std::size_t k = 0; k < 3; ++k) {
      poly[k].clip = vertexClip(m_frame, m_step, v[k]);
      poly[k].varyings = vertexVaryings(m_frame, m_step, v[k]);
      if (m_step.vertexOutput == VertexOutput::Colors)
        for (int i = 0; i < 3; ++i) poly[k].varyings[std::size_t(kVaryingColor + i)] = colors[k][i];
    }
    std::array<WindowVertex, kMaxPolygon> w{};
    const int count = clipToWindow(m_frame, poly, w);
    // The fan's vertices are numbered by their polygon index; setupTriangle reorders them.
    for (int k = 1; k + 1 < count; ++k) {
      ClippedTriangle ct;
      SetupTriangle t;
      const std::array<std::uint32_t, 3> p = {0u, std::uint32_t(k), std::uint32_t(k + 1)};
      if (!setupTriangle(m_frame, {w[0], w[std::size_t(k)], w[std::size_t(k + 1)]}, p, m_step.cull, t)) continue;
      for (std::size_t i = 0; i < 3; ++i) ct.varyings[i] = poly[t.vertex[i]].varyings;
      ct.original = triangle;
      m_setups.push_back(t);
      keepLast(kClippedBit | std::uint32_t(m_chunk.clipped.size()));
      m_chunk.clipped.push_back(ct);
      // Flat shading reads the original triangle's vertices (the others, harmlessly, shade them too).
      markUsed(v);
    }
  }

  // Counting sort of the survivors by tile, keeping their order within each tile.
  void bin() {
    const std::size_t tileCount = std::size_t(m_frame.tilesX) * std::size_t(m_frame.tilesY);
    std::vector<std::uint32_t>& offsets = m_chunk.binOffsets;
    offsets.assign(tileCount + 1, 0);
    const auto forTiles = [&](std::uint32_t rect, auto&& fn) {
      const std::uint32_t tx0 = rect & 0xff, tx1 = (rect >> 8) & 0xff, ty0 = (rect >> 16) & 0xff, ty1 = rect >> 24;
      if (tx0 == tx1 && ty0 == ty1) {  // within one tile: most triangles of a dense mesh
        fn(std::size_t(ty0) * std::size_t(m_frame.tilesX) + tx0);
        return;
      }
      for (std::uint32_t ty = ty0; ty <= ty1; ++ty)
        for (std::uint32_t tx = tx0; tx <= tx1; ++tx) fn(std::size_t(ty) * std::size_t(m_frame.tilesX) + tx);
    };
    for (std::uint32_t rect : m_chunk.tileRects) forTiles(rect, [&](std::size_t tile) { ++offsets[tile + 1]; });
    for (std::size_t i = 0; i < tileCount; ++i) offsets[i + 1] += offsets[i];
    m_chunk.binTriangles.resize(offsets[tileCount]);
    // Scatter with offsets[tile] as the cursor, then shift the advanced cursors back.
    for (std::size_t i = 0; i < m_chunk.tileRects.size(); ++i)
      forTiles(m_chunk.tileRects[i],
               [&](std::size_t tile) { m_chunk.binTriangles[offsets[tile]++] = std::uint32_t(i); });
    for (std::size_t i = tileCount; i > 0; --i) offsets[i] = offsets[i - 1];
    offsets[0] = 0;
  }

  const FrameContext& m_frame;
  Chunk& m_chunk;
  const StepShading& m_step;
  LargeArray<SetupTriangle>& m_setups;   // this thread's arena
  std::uint8_t* m_vertexUsed = nullptr;  // gouraud
};

}  // namespace

void runSetupStage(FrameContext& frame) {
  const std::size_t arenas = std::size_t(tbb::this_task_arena::max_concurrency());
  if (frame.setupArenas.size() < arenas) frame.setupArenas.resize(arenas);
  // Room for each thread's share of the triangles (the rest grows as needed): reserved, not
  // touched, so it costs address space only.
  std::size_t triangles = 0;
  for (std::size_t c = 0; c < frame.chunkCount; ++c) triangles += frame.chunks[c].triangleCount;
  for (SetupArena& a : frame.setupArenas) {
    a.triangles.clear();
    a.triangles.reserve(triangles / arenas);
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, frame.chunkCount, 1),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      const std::size_t arena = std::size_t(tbb::this_task_arena::current_thread_index());
                      for (std::size_t c = range.begin(); c != range.end(); ++c)
                        ChunkBuilder(frame, frame.chunks[c], arena).build();
                    });
  for (std::size_t c = 0; c < frame.chunkCount; ++c) {
    Chunk& chunk = frame.chunks[c];
    chunk.setups = frame.setupArenas[chunk.setupArena].triangles.data() + chunk.setupOffset;
  }
  if (frame.vertexUsed.empty()) return;
  shadeUsedVertices(frame);
  runTriangleStage(frame);
}

}  // namespace shadelab::render::cpu
