// The `tiled` strategy: integer edge functions (Pineda 1988, "A Parallel Algorithm for
// Polygon Rasterization") over the triangle's bounding box within the tile, attributes from
// plane equations. With one sample per pixel:
// - a tiny triangle's covered pixels come from setup (SetupTriangle::coverage): only their
//   depths are tested here;
// - a triangle spanning under 64 pixels is tested a row of up to 64 pixels (or two rows of up
//   to 8, four of up to 4) at a time in AVX-512 vectors where the CPU has them (boxFragments);
// - else, in a box of more than 64 pixels, each row's covered span is solved from the three
//   edge functions exactly (one integer division per edge and row) instead of testing every
//   pixel: the pixel-bound case then costs a depth test per pixel;
// - smaller boxes test each pixel, a row's coverage as a bit mask.
#include <shadelab/render/cpu/fragment.h>
#include <shadelab/shading/shadow.h>

#include <algorithm>

namespace shadelab::render::cpu {

namespace {

inline constexpr int kSpanMinPixels = 64;  // smaller boxes: per-pixel tests
static_assert(kSpanMinPixels <= 64, "a small box's row is a 64-bit coverage mask");
// Gouraud spans of at least this many pixels that all pass the depth test store their
// colours four at a time; shorter ones (a dense mesh's) are cheaper one by one.
inline constexpr int kBatchedSpanMinPixels = 32;

// Below this many fragments a triangle's values come from interpolateFew rather than planes.
inline constexpr int kFewFragments = 3;

// The linear function the attribute planes describe, evaluated at one fragment (window offset
// dX, dY from vertex 0) from its edge functions instead: value = sum_i E_i q_i / sum_i E_i w_i
// (q_i the vertex value times w_i = 1/w_clip with perspective, else w_i = 1 and the sum of
// E_i is area2). For a triangle with a fragment or two this is less work than making the
// planes; it runs in double like them, so it rounds to the same floats (fragment.h).
// Writes value k to out[k * kLanes].
template <int Count>
void interpolateFew(const SetupTriangle& t, const std::array<const float*, 3>& v, bool perspective, std::int32_t dX,
                    std::int32_t dY, float* out) {
  const std::int64_t X = std::int64_t(t.x[0]) + dX, Y = std::int64_t(t.y[0]) + dY;
  double w[3];
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t j = (i + 1) % 3, k = (i + 2) % 3;
    const double e = double((std::int64_t(t.x[k]) - t.x[j]) * (Y - t.y[j]) - (std::int64_t(t.y[k]) - t.y[j]) * (X - t.x[j]));
    w[i] = perspective ? e * double(t.invW[i]) : e;
  }
  const double inv = 1.0 / (perspective ? w[0] + w[1] + w[2] : double(t.area2));
  for (int k = 0; k < Count; ++k)
    out[k * kLanes] = float((double(v[0][k]) * w[0] + double(v[1][k]) * w[1] + double(v[2][k]) * w[2]) * inv);
}

// The n > 0 fragments of a one-sample small box. Those of an opaque, untextured, unclipped
// triangle in the main pass (no write counts; most triangles of a dense mesh, with a
// fragment or two) below kFewFragments take their values from interpolateFew and the
// vertices' stored data (TriangleSource::vertexData); the others go through emitFragments.
void emitFewFragments(const FrameContext& frame, const TriangleSource& source, const SetupTriangle& tri,
                      TileBuffer& tile, int n) {
  const StepShading& step = *source.step;
  if (n >= kFewFragments || frame.shading == scene::Shading::Flat || !replacesColor(frame, step, tile) ||
      step.textures || frame.depthLight || source.clipped()) {
    emitFragments(frame, source, tri, tile, n);
    return;
  }
  std::array<Varyings, 3> scratch;
  if (frame.shading == scene::Shading::Gouraud) {
    const std::array<const float*, 3> v = source.vertexData(tri, kVaryingColor, scratch);
    float rgb[3][kLanes];
    for (int i = 0; i < n; ++i) {
      interpolateFew<3>(tri, v, frame.perspective, tile.fragDX[std::size_t(i)], tile.fragDY[std::size_t(i)], &rgb[0][0]);
      writeFragment(frame, step, tile, tile.fragPixel[std::size_t(i)], 1u, glm::vec3(rgb[0][0], rgb[1][0], rgb[2][0]));
    }
    return;
  }
  // Phong: into the lanes waiting to be lit, as emitFragments feeds them.
  if (tile.laneStep != &step) {
    flushFragments(frame, tile);
    tile.laneStep = &step;
  }
  const std::array<const float*, 3> v = source.vertexData(tri, kVaryingPosition, scratch);
  const glm::vec3 ng = frame.shadows ? faceNormal(v) : glm::vec3(0.0f);
  for (int i = 0; i < n; ++i) {
    const int l = tile.laneCount;
    interpolateFew<kLaneValues>(tri, v, frame.perspective, tile.fragDX[std::size_t(i)], tile.fragDY[std::size_t(i)],
                                &tile.lanes.values[0][l]);
    tile.lanePixel[std::size_t(l)] = tile.fragPixel[std::size_t(i)];
    tile.laneMask[std::size_t(l)] = 1u;
    if (frame.shadows)
      for (int k = 0; k < 3; ++k) tile.lanes.geometricNormal[k][l] = ng[k];
    if (++tile.laneCount == kLanes) flushFragments(frame, tile);
  }
}

// A phong span's depth test, and its passing fragments into the tile's lanes (what
// emitFragments does with the fragment list): `count` pixels from window offset dX0 (from
// vertex 0, 1/256 pixel) on row offset dY, depths z against spanDepth, tile pixel indices
// from firstPixel.
void pushPhongSpan(const FrameContext& frame, TileBuffer& tile, const AttributePlanes& planes, const float* z,
                   float* spanDepth, int count, std::int32_t dX0, std::int32_t dY, std::uint16_t firstPixel,
                   glm::vec3 geometricNormal) {
  std::int32_t dX[kTileSize];
  std::uint16_t pixel[kTileSize];
  const int passed = frame.kernels->depthTestSpan(z, spanDepth, count, dX0, firstPixel, dX, pixel);
  for (int j = 0; j < passed;) {
    const int l = tile.laneCount, n = std::min(kLanes - l, passed - j);
    frame.kernels->interpolateRow(planes, dX + j, dY, n, &tile.lanes.values[0][l]);
    std::copy_n(pixel + j, n, &tile.lanePixel[std::size_t(l)]);
    std::fill_n(&tile.laneMask[std::size_t(l)], n, std::uint8_t(1));
    if (frame.shadows)
      for (int k = 0; k < 3; ++k) std::fill_n(&tile.lanes.geometricNormal[k][l], n, geometricNormal[k]);
    tile.laneCount += n;
    j += n;
    if (tile.laneCount == kLanes) flushFragments(frame, tile);
  }
}

#if defined(SHADELAB_AVX512_PATHS)
SHADELAB_AVX512_BEGIN
// What the vector rows do with the pixels that pass: append them to the fragment list, or
// write an opaque flat triangle's colour into the tile (what emitFragments would do with the
// list). (Gouraud colours computed in the rows, all 16 lanes, measured slower than the
// list's compacted lanes: 20k gouraud 9%.)
enum class BoxOutput { FragmentList, FlatColor };

static_assert(kFragmentListSlack >= 16, "the vector rows store 16 fragment-list entries at a time");

// Appends the lanes of `pass` (in lane order) to the fragment list from entry n: their tile
// pixel indices, centre offsets from vertex 0 and one sample each; returns the new length.
// The compressed vectors are stored whole: the lists have room past their last entry.
__attribute__((always_inline, SHADELAB_AVX512_EXACT)) inline int appendFragments(TileBuffer& tile, int n, __mmask16 pass,
                                                                                __m512i pixel, __m512i dX, __m512i dY) {
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(&tile.fragPixel[std::size_t(n)]),
                      _mm512_cvtepi32_epi16(_mm512_maskz_compress_epi32(pass, pixel)));
  _mm512_storeu_si512(&tile.fragDX[std::size_t(n)], _mm512_maskz_compress_epi32(pass, dX));
  _mm512_storeu_si512(&tile.fragDY[std::size_t(n)], _mm512_maskz_compress_epi32(pass, dY));
  _mm_storeu_si128(reinterpret_cast<__m128i*>(&tile.fragMask[std::size_t(n)]), _mm_set1_epi8(1));
  return n + __builtin_popcount(pass);
}

// The fragments of a one-sample box of at most 64 columns, a row as one, two or four 16-lane
// AVX-512 vectors: coverage from the three edge functions, the depth test against the tile
// row, and the passing pixels appended to the fragment list in order, without a branch per
// column or per covered pixel (whose counts a small triangle makes unpredictable) and without
// the span path's divisions. The edge functions are stepped in 32-bit lanes: exact while the
// triangle's vertices span under 64 pixels (2^14 subpixels), since then at every lane's
// sample |E| = |dx (Y - y_j) - dy (X - x_j)| < 2^14 (2^14 + 2^8) + 2^14 (2^15 + 2^8) < 2^30.
// Depths are rounded as DepthPlane::at rounds them (no contraction into FMAs): the image is
// the scalar loops' bit for bit. Returns the fragment list's length (0 when the rows write
// the colours).
template <int Vectors, BoxOutput Output>
__attribute__((hot, SHADELAB_AVX512_EXACT)) int boxRowsFragments(const SetupTriangle& tri, const EdgeEquations& e,
                                                                const DepthPlane& zPlane, std::int64_t sampleX,
                                                                std::int64_t sampleY, int c0, int c1, int r0, int r1,
                                                                bool writeDepth, glm::vec4 flatColor,
                                                                TileBuffer& tile) {
  SHADELAB_AVX512_EXACT_BODY
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const std::int64_t X0 = std::int64_t(c0) * kSubpixelOne + sampleX;
  // Per vector v (columns c0 + 16 v + lane): the columns in the box, E_i at row r0 (stepped
  // per row), the depth's dzdX term, the fragment list's pixel index and centre offset.
  __mmask16 columns[Vectors];
  __m512i edge[Vectors][3], pixel0[Vectors], centreDX[Vectors];
  __m512d zX[Vectors][2];
  __m512i threshold[3], rowStep[3];
  const __m512d z0 = _mm512_set1_pd(zPlane.z0), dzdX = _mm512_set1_pd(zPlane.dzdX);
  for (int i = 0; i < 3; ++i) {
    threshold[i] = _mm512_set1_epi32(tri.threshold[std::size_t(i)]);
    rowStep[i] = _mm512_set1_epi32(std::int32_t(e.b[i] * kSubpixelOne));
  }
  for (int v = 0; v < Vectors; ++v) {
    const int width = std::clamp(c1 - c0 + 1 - 16 * v, 0, 16);
    columns[v] = __mmask16((1u << width) - 1);
    const __m512i column = _mm512_add_epi32(lane, _mm512_set1_epi32(16 * v));  // from c0
    for (int i = 0; i < 3; ++i) {
      const std::int32_t first = std::int32_t(e.at(std::size_t(i), X0, std::int64_t(r0) * kSubpixelOne + sampleY));
      edge[v][i] = _mm512_add_epi32(_mm512_set1_epi32(first),
                                    _mm512_mullo_epi32(column, _mm512_set1_epi32(std::int32_t(e.a[i] * kSubpixelOne))));
    }
    const __m512i sampleDX = _mm512_add_epi32(_mm512_set1_epi32(std::int32_t(X0 - zPlane.x0)),
                                              _mm512_slli_epi32(column, kSubpixelBits));
    zX[v][0] = _mm512_add_pd(z0, _mm512_mul_pd(dzdX, _mm512_cvtepi32_pd(_mm512_castsi512_si256(sampleDX))));
    zX[v][1] = _mm512_add_pd(z0, _mm512_mul_pd(dzdX, _mm512_cvtepi32_pd(_mm512_extracti64x4_epi64(sampleDX, 1))));
    pixel0[v] = _mm512_add_epi32(_mm512_set1_epi32(c0 - tile.x0), column);
    centreDX[v] = _mm512_add_epi32(_mm512_set1_epi32(std::int32_t(std::int64_t(c0) * kSubpixelOne + kHalfPixel - tri.x[0])),
                                   _mm512_slli_epi32(column, kSubpixelBits));
  }
  const __m512 flat = _mm512_broadcast_f32x4(_mm_loadu_ps(&flatColor.x));  // four pixels
  int n = 0;
  for (int r = r0; r <= r1; ++r) {
    const std::int64_t Y = std::int64_t(r) * kSubpixelOne + sampleY;
    const __m512d zY = _mm512_set1_pd(zPlane.dzdY * double(Y - zPlane.y0));
    const __m512i dY = _mm512_set1_epi32(std::int32_t(std::int64_t(r) * kSubpixelOne + kHalfPixel - tri.y[0]));
    const int row = (r - tile.y0) * kTileSize;
    for (int v = 0; v < Vectors; ++v) {
      __mmask16 covered = columns[v];
      for (int i = 0; i < 3; ++i) {
        covered = _mm512_mask_cmpge_epi32_mask(covered, edge[v][i], threshold[i]);
        edge[v][i] = _mm512_add_epi32(edge[v][i], rowStep[i]);
      }
      if (covered == 0) continue;
      const __m256 zLo = _mm512_cvtpd_ps(_mm512_add_pd(zX[v][0], zY)), zHi = _mm512_cvtpd_ps(_mm512_add_pd(zX[v][1], zY));
      const __m512 z = _mm512_insertf32x8(_mm512_castps256_ps512(zLo), zHi, 1);
      float* depth = &tile.depth[std::size_t(row + c0 - tile.x0 + 16 * v)];
      const __mmask16 pass = _mm512_mask_cmp_ps_mask(covered, z, _mm512_maskz_loadu_ps(covered, depth), _CMP_LT_OQ);
      if (pass == 0) continue;
      if (writeDepth) _mm512_mask_storeu_ps(depth, pass, z);
      if constexpr (Output == BoxOutput::FlatColor) {
        glm::vec4* out = &tile.color[std::size_t(row + c0 - tile.x0 + 16 * v)];
        for (int j = 0; j < 4; ++j)
          if (const unsigned four = (pass >> (4 * j)) & 0xfu; four != 0)
            _mm512_mask_storeu_ps(&out[4 * j].x, kFourPixelMask[four], flat);
        tile.fragments += std::uint64_t(__builtin_popcount(pass));
        continue;
      }
      n = appendFragments(tile, n, pass, _mm512_add_epi32(pixel0[v], _mm512_set1_epi32(row)), centreDX[v], dY);
    }
  }
  return n;
}

// boxRowsFragments for a box of at most 16 / Rows columns: Rows consecutive rows a vector
// (lane l is column l % W of row l / W, W = 16 / Rows), so that a narrow box takes a half or
// a quarter of the row steps. The same tests, the same depths and the fragments in the
// same order (row by row, in column order).
template <int Rows, BoxOutput Output>
__attribute__((hot, SHADELAB_AVX512_EXACT)) int boxStackedRowsFragments(const SetupTriangle& tri,
                                                                      const EdgeEquations& e,
                                                                      const DepthPlane& zPlane, std::int64_t sampleX,
                                                                      std::int64_t sampleY, int c0, int c1, int r0,
                                                                      int r1, bool writeDepth, glm::vec4 flatColor,
                                                                      TileBuffer& tile) {
  SHADELAB_AVX512_EXACT_BODY
  static_assert(Rows == 2 || Rows == 4);
  constexpr int W = 16 / Rows;
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i column = _mm512_and_si512(lane, _mm512_set1_epi32(W - 1));           // from c0
  const __m512i sub = _mm512_srli_epi32(lane, Rows == 2 ? 3 : 2);                     // row from r
  const std::int64_t X0 = std::int64_t(c0) * kSubpixelOne + sampleX;
  const std::int64_t Y0 = std::int64_t(r0) * kSubpixelOne + sampleY;
  const __mmask16 columns = _mm512_cmplt_epi32_mask(column, _mm512_set1_epi32(c1 - c0 + 1));
  __m512i edge[3], threshold[3], rowStep[3];
  for (int i = 0; i < 3; ++i) {
    threshold[i] = _mm512_set1_epi32(tri.threshold[std::size_t(i)]);
    const std::int32_t a = std::int32_t(e.a[i] * kSubpixelOne), b = std::int32_t(e.b[i] * kSubpixelOne);
    edge[i] = _mm512_add_epi32(_mm512_set1_epi32(std::int32_t(e.at(std::size_t(i), X0, Y0))),
                               _mm512_add_epi32(_mm512_mullo_epi32(column, _mm512_set1_epi32(a)),
                                                _mm512_mullo_epi32(sub, _mm512_set1_epi32(b))));
    rowStep[i] = _mm512_set1_epi32(b * Rows);
  }
  const __m512d z0 = _mm512_set1_pd(zPlane.z0), dzdX = _mm512_set1_pd(zPlane.dzdX), dzdY = _mm512_set1_pd(zPlane.dzdY);
  const __m512i sampleDX = _mm512_add_epi32(_mm512_set1_epi32(std::int32_t(X0 - zPlane.x0)),
                                            _mm512_slli_epi32(column, kSubpixelBits));
  const __m512i subY = _mm512_slli_epi32(sub, kSubpixelBits);  // the lane's row from r, 1/256 pixel
  const __m512d zX[2] = {
      _mm512_add_pd(z0, _mm512_mul_pd(dzdX, _mm512_cvtepi32_pd(_mm512_castsi512_si256(sampleDX)))),
      _mm512_add_pd(z0, _mm512_mul_pd(dzdX, _mm512_cvtepi32_pd(_mm512_extracti64x4_epi64(sampleDX, 1))))};
  const __m512d subYd[2] = {_mm512_cvtepi32_pd(_mm512_castsi512_si256(subY)),
                            _mm512_cvtepi32_pd(_mm512_extracti64x4_epi64(subY, 1))};
  const __m512i pixel0 = _mm512_add_epi32(_mm512_set1_epi32(c0 - tile.x0),
                                          _mm512_add_epi32(column, _mm512_slli_epi32(sub, 6)));
  static_assert(kTileSize == 64, "a lane's row offset in the tile is sub << 6");
  const __m512i centreDX = _mm512_add_epi32(
      _mm512_set1_epi32(std::int32_t(std::int64_t(c0) * kSubpixelOne + kHalfPixel - tri.x[0])),
      _mm512_slli_epi32(column, kSubpixelBits));
  const __m512 flat = _mm512_broadcast_f32x4(_mm_loadu_ps(&flatColor.x));  // four pixels
  int n = 0;
  for (int r = r0; r <= r1; r += Rows) {
    const std::int64_t Y = std::int64_t(r) * kSubpixelOne + sampleY;
    __mmask16 covered = columns & _mm512_cmplt_epi32_mask(sub, _mm512_set1_epi32(r1 - r + 1));
    for (int i = 0; i < 3; ++i) {
      covered = _mm512_mask_cmpge_epi32_mask(covered, edge[i], threshold[i]);
      edge[i] = _mm512_add_epi32(edge[i], rowStep[i]);
    }
    if (covered == 0) continue;
    // z as DepthPlane::at: (z0 + dzdX dX) + dzdY dY, dY = (Y - y0) + the lane's rows.
    const __m512d dY = _mm512_set1_pd(double(Y - zPlane.y0));
    const __m256 zLo = _mm512_cvtpd_ps(_mm512_add_pd(zX[0], _mm512_mul_pd(dzdY, _mm512_add_pd(dY, subYd[0]))));
    const __m256 zHi = _mm512_cvtpd_ps(_mm512_add_pd(zX[1], _mm512_mul_pd(dzdY, _mm512_add_pd(dY, subYd[1]))));
    const __m512 z = _mm512_insertf32x8(_mm512_castps256_ps512(zLo), zHi, 1);
    const int row = (r - tile.y0) * kTileSize;
    float* depth = &tile.depth[std::size_t(row + c0 - tile.x0)];
    // The lanes' depths: W of each of the Rows rows, one tile row (64 floats) apart.
    __m512 d;
    if constexpr (Rows == 2) {
      d = _mm512_insertf32x8(_mm512_castps256_ps512(_mm256_maskz_loadu_ps(__mmask8(covered), depth)),
                             _mm256_maskz_loadu_ps(__mmask8(covered >> 8), depth + kTileSize), 1);
    } else {
      const __m512 lo = _mm512_insertf32x4(_mm512_castps128_ps512(_mm_maskz_loadu_ps(__mmask8(covered & 0xf), depth)),
                                           _mm_maskz_loadu_ps(__mmask8((covered >> 4) & 0xf), depth + kTileSize), 1);
      const __m512 mid = _mm512_insertf32x4(lo, _mm_maskz_loadu_ps(__mmask8((covered >> 8) & 0xf), depth + 2 * kTileSize), 2);
      d = _mm512_insertf32x4(mid, _mm_maskz_loadu_ps(__mmask8(covered >> 12), depth + 3 * kTileSize), 3);
    }
    const __mmask16 pass = _mm512_mask_cmp_ps_mask(covered, z, d, _CMP_LT_OQ);
    if (pass == 0) continue;
    if (writeDepth) {
      if constexpr (Rows == 2) {
        _mm256_mask_storeu_ps(depth, __mmask8(pass), _mm512_castps512_ps256(z));
        _mm256_mask_storeu_ps(depth + kTileSize, __mmask8(pass >> 8), _mm512_extractf32x8_ps(z, 1));
      } else {
        _mm_mask_storeu_ps(depth, __mmask8(pass & 0xf), _mm512_castps512_ps128(z));
        _mm_mask_storeu_ps(depth + kTileSize, __mmask8((pass >> 4) & 0xf), _mm512_extractf32x4_ps(z, 1));
        _mm_mask_storeu_ps(depth + 2 * kTileSize, __mmask8((pass >> 8) & 0xf), _mm512_extractf32x4_ps(z, 2));
        _mm_mask_storeu_ps(depth + 3 * kTileSize, __mmask8(pass >> 12), _mm512_extractf32x4_ps(z, 3));
      }
    }
    if constexpr (Output == BoxOutput::FlatColor) {
      glm::vec4* out = &tile.color[std::size_t(row + c0 - tile.x0)];
      for (int j = 0; j < 4; ++j)  // lanes 4j..4j+3: row 4j / W, columns 4j % W..
        if (const unsigned four = (pass >> (4 * j)) & 0xfu; four != 0)
          _mm512_mask_storeu_ps(&out[(4 * j / W) * kTileSize + 4 * j % W].x, kFourPixelMask[four], flat);
      tile.fragments += std::uint64_t(__builtin_popcount(pass));
      continue;
    }
    const __m512i dYCentre = _mm512_add_epi32(
        _mm512_set1_epi32(std::int32_t(std::int64_t(r) * kSubpixelOne + kHalfPixel - tri.y[0])), subY);
    n = appendFragments(tile, n, pass, _mm512_add_epi32(pixel0, _mm512_set1_epi32(row)), centreDX, dYCentre);
  }
  return n;
}

// boxRowsFragments for a box of at most 64 columns.
template <BoxOutput Output>
int boxFragments(const SetupTriangle& tri, const EdgeEquations& e, const DepthPlane& zPlane, std::int64_t sampleX,
                 std::int64_t sampleY, int c0, int c1, int r0, int r1, bool writeDepth, glm::vec4 flatColor,
                 TileBuffer& tile) {
  const int width = c1 - c0 + 1;
  if (width <= 4 && r1 - r0 >= 2)
    return boxStackedRowsFragments<4, Output>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, writeDepth, flatColor, tile);
  if (width <= 8 && r1 > r0)
    return boxStackedRowsFragments<2, Output>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, writeDepth, flatColor, tile);
  if (width <= 16)
    return boxRowsFragments<1, Output>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, writeDepth, flatColor, tile);
  if (width <= 32)
    return boxRowsFragments<2, Output>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, writeDepth, flatColor, tile);
  return boxRowsFragments<4, Output>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, writeDepth, flatColor, tile);
}
SHADELAB_AVX512_END
#endif

}  // namespace

__attribute__((hot)) void rasterizeTiled(const FrameContext& frame, const TriangleSource& source,
                                         const SetupTriangle& tri, TileBuffer& tile) {
  const int c0 = std::max(tri.colMin, tile.x0), c1 = std::min(tri.colMax, tile.x0 + tile.w - 1);
  const int r0 = std::max(tri.rowMin, tile.y0), r1 = std::min(tri.rowMax, tile.y0 + tile.h - 1);
  if (c0 > c1 || r0 > r1) return;

  const bool deferDepth = defersDepth(frame, *source.step);
  const bool textured = source.step->textures != nullptr && !frame.depthLight;
  const DepthPlane zPlane(tri);
  const SamplePattern& pattern = *frame.samples;
  const int samples = pattern.count;
  int n = 0;
  const auto record = [&](int c, int r, unsigned mask) {
    tile.fragPixel[std::size_t(n)] = std::uint16_t(tile.index(c - tile.x0, r - tile.y0));
    tile.fragMask[std::size_t(n)] = std::uint8_t(mask);
    tile.fragDX[std::size_t(n)] = std::int32_t(std::int64_t(c) * kSubpixelOne + kHalfPixel - tri.x[0]);
    tile.fragDY[std::size_t(n)] = std::int32_t(std::int64_t(r) * kSubpixelOne + kHalfPixel - tri.y[0]);
    ++n;
  };

  if (tri.coverage != 0) {
    // A tiny triangle (SetupTriangle::coverage): only the depths of its covered pixels in
    // this tile, in column order within each row as the loops below.
    const std::int64_t sampleX = pattern.fixed[0].x, sampleY = pattern.fixed[0].y;
    // The box's pixels in this tile: columns c0..c1, rows r0..r1 of the 4 x 4 grid.
    const unsigned columns = ((1u << (c1 - c0 + 1)) - 1) << (c0 - tri.colMin);
    unsigned inTile = 0;
    for (int r = r0; r <= r1; ++r) inTile |= columns << (kTinyBox * (r - tri.rowMin));
    for (unsigned bits = tri.coverage & inTile; bits != 0; bits &= bits - 1) {
      const int k = __builtin_ctz(bits);
      const int c = tri.colMin + k % kTinyBox, r = tri.rowMin + k / kTinyBox;
      float& depth = tile.depth[tile.index(c - tile.x0, r - tile.y0)];
      const float z = zPlane.at(std::int64_t(c) * kSubpixelOne + sampleX, std::int64_t(r) * kSubpixelOne + sampleY);
      if (z < depth) {  // GL_LESS
        if (!deferDepth) depth = z;
        record(c, r, 1u);
      }
    }
    if (n > 0) emitFewFragments(frame, source, tri, tile, n);
    return;
  }

  const EdgeEquations e(tri);
  const std::array<std::int64_t, 3> thr = {tri.threshold[0], tri.threshold[1], tri.threshold[2]};
#if defined(SHADELAB_AVX512_PATHS)
  const auto extent = [](const std::array<std::int32_t, 3>& v) {
    return std::max({v[0], v[1], v[2]}) - std::min({v[0], v[1], v[2]});
  };
  const bool vectorBox = frame.isa == CpuIsa::Avx512 && samples == 1 && c1 - c0 < 64 && extent(tri.x) < 64 * kSubpixelOne &&
                         extent(tri.y) < 64 * kSubpixelOne;
#else
  constexpr bool vectorBox = false;
#endif
  if (samples == 1 && (c1 - c0 + 1) * (r1 - r0 + 1) > kSpanMinPixels && !vectorBox) {
    // Opaque flat and gouraud triangles (and the shadow pass's) write their colours (depths)
    // as they go (what emitFragments and writeFragment would do, without the fragment list).
    const bool direct = replacesColor(frame, *source.step, tile) && !textured;
    const bool directFlat = direct && frame.shading == scene::Shading::Flat;
    const bool directGouraud = direct && frame.shading == scene::Shading::Gouraud;
    const bool directDepth = frame.depthLight != nullptr;  // the shadow pass: never blended
    // Opaque phong fragments go from the depth test straight into the tile's lanes (what
    // emitFragments does with the fragment list).
    const bool directPhong = direct && !directDepth && frame.shading == scene::Shading::Phong;
    AttributePlanes planes;  // gouraud: colours; phong: position, normal (tangent); shadow pass: world positions
    bool planesReady = false;
    glm::vec3 geometricNormal(0.0f);  // phong with shadows
    const glm::vec4 flatColor = directFlat ? glm::vec4(source.flatColor(), 1.0f) : glm::vec4(0.0f);
    // E_i(c) = E_i(c0) + a_i 256 (c - c0) >= thr_i at the pixel centres of row r.
    const std::int64_t X0 = std::int64_t(c0) * kSubpixelOne + kHalfPixel;
    for (int r = r0; r <= r1; ++r) {
      const std::int64_t Y = std::int64_t(r) * kSubpixelOne + kHalfPixel;
      std::int64_t lo = c0, hi = c1;
      for (std::size_t i = 0; i < 3; ++i) {
        const std::int64_t need = thr[i] - e.at(i, X0, Y);  // E_i(c) - E_i(c0) >= need
        const std::int64_t step = e.a[i] * kSubpixelOne;
        if (step > 0) lo = std::max(lo, c0 + ceilDiv(need, step));
        else if (step < 0) hi = std::min(hi, c0 + floorDiv(-need, -step));
        else if (need > 0) hi = lo - 1;
      }
      if (lo > hi) continue;
      // Depths of the span first (a loop the compiler vectorizes), then the test.
      float* depth = &tile.depth[tile.index(0, r - tile.y0)];
      float z[kTileSize];
      const int first = int(lo), count = int(hi - lo) + 1;
      const std::int32_t dX0 = std::int32_t(std::int64_t(first) * kSubpixelOne + kHalfPixel - zPlane.x0);
      frame.kernels->spanDepths(zPlane.z0, zPlane.dzdX, zPlane.dzdY * double(Y - zPlane.y0), dX0, count, z);
      if (directFlat) {
        glm::vec4* color = &tile.color[tile.index(0, r - tile.y0)];
        for (int i = 0; i < count; ++i) {
          float& d = depth[first + i - tile.x0];
          if (z[i] < d) {  // GL_LESS
            d = z[i];
            color[first + i - tile.x0] = flatColor;
            ++tile.fragments;
          }
        }
        continue;
      }
      if (directDepth) {
        // As emitFragments: world positions (perspective-correct) to shading::shadowDepth.
        if (!planesReady) {
          std::array<Varyings, 3> scratch;
          attributePlanesInto(tri, source.vertexData(tri, kVaryingPosition, scratch), 3, true, planes);
          planesReady = true;
        }
        float* texels = tile.texels + std::size_t(r - tile.y0) * tile.texelStride;
        std::int32_t dX[kLanes];
        float p[3][kLanes];
        for (int i0 = 0; i0 < count; i0 += kLanes) {
          const int lanes = std::min(kLanes, count - i0);
          for (int j = 0; j < lanes; ++j) dX[j] = dX0 + (i0 + j) * kSubpixelOne;
          frame.kernels->interpolateRow(planes, dX, std::int32_t(Y - tri.y[0]), lanes, &p[0][0]);
          for (int j = 0; j < lanes; ++j) {
            float& d = depth[first + i0 + j - tile.x0];
            if (z[i0 + j] < d) {  // GL_LESS
              d = z[i0 + j];
              texels[first + i0 + j - tile.x0] =
                  shading::shadowDepth(*frame.depthLight, glm::vec3(p[0][j], p[1][j], p[2][j]));
              ++tile.fragments;
            }
          }
        }
        continue;
      }
      if (directGouraud) {
        if (!planesReady) {
          std::array<Varyings, 3> scratch;
          attributePlanesInto(tri, source.vertexData(tri, kVaryingColor, scratch), 3, frame.perspective, planes);
          planesReady = true;
        }
        glm::vec4* color = &tile.color[tile.index(0, r - tile.y0)];
        std::int32_t dX[kLanes];
        std::uint16_t pixel[kLanes];
        float rgb[3][kLanes];
        const std::uint16_t firstPixel = std::uint16_t(tile.index(first - tile.x0, r - tile.y0));
        for (int i0 = 0; i0 < count; i0 += kLanes) {
          const int lanes = std::min(kLanes, count - i0);
          for (int j = 0; j < lanes; ++j) dX[j] = dX0 + (i0 + j) * kSubpixelOne;
          frame.kernels->interpolateRow(planes, dX, std::int32_t(Y - tri.y[0]), lanes, &rgb[0][0]);
          float* spanDepth = depth + (first + i0 - tile.x0);
          int failed = 0;  // none, the common case
          if (lanes >= kBatchedSpanMinPixels)
            for (int j = 0; j < lanes; ++j) failed += z[i0 + j] < spanDepth[j] ? 0 : 1;
          if (lanes >= kBatchedSpanMinPixels && failed == 0) {
            for (int j = 0; j < lanes; ++j) {
              spanDepth[j] = z[i0 + j];
              pixel[j] = std::uint16_t(firstPixel + i0 + j);
            }
            frame.kernels->storeLaneColors(rgb, pixel, lanes, tile.color.data());
            tile.fragments += std::uint64_t(lanes);
            continue;
          }
          for (int j = 0; j < lanes; ++j) {
            float& d = depth[first + i0 + j - tile.x0];
            if (z[i0 + j] < d) {  // GL_LESS
              d = z[i0 + j];
              color[first + i0 + j - tile.x0] = glm::vec4(rgb[0][j], rgb[1][j], rgb[2][j], 1.0f);
              ++tile.fragments;
            }
          }
        }
        continue;
      }
      if (directPhong) {
        if (!planesReady) {
          std::array<Varyings, 3> scratch;
          const std::array<const float*, 3> v = source.vertexData(tri, kVaryingPosition, scratch);
          attributePlanesInto(tri, v, phongValueCount(*source.step), frame.perspective, planes);
          if (frame.shadows) geometricNormal = faceNormal(v);
          if (tile.laneStep != source.step) {
            flushFragments(frame, tile);
            tile.laneStep = source.step;
          }
          planesReady = true;
        }
        pushPhongSpan(frame, tile, planes, z, depth + (first - tile.x0), count, dX0, std::int32_t(Y - tri.y[0]),
                      std::uint16_t(tile.index(first - tile.x0, r - tile.y0)), geometricNormal);
        continue;
      }
      for (int i = 0; i < count; ++i) {
        float& d = depth[first + i - tile.x0];
        if (z[i] < d) {  // GL_LESS
          if (!deferDepth) d = z[i];
          record(first + i, r, 1u);
        }
      }
    }
  } else if (samples == 1) {
    // A small box with one sample per pixel (most triangles of a dense mesh): the three edge
    // functions at the pixel's sample, stepped from column to column.
    const std::int64_t sampleX = pattern.fixed[0].x, sampleY = pattern.fixed[0].y;
#if defined(SHADELAB_AVX512_PATHS)
    if (vectorBox) {
      if (replacesColor(frame, *source.step, tile) && !textured && !frame.depthLight &&
          frame.shading == scene::Shading::Flat) {
        boxFragments<BoxOutput::FlatColor>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, true,
                                           glm::vec4(source.flatColor(), 1.0f), tile);
        return;
      }
      n = boxFragments<BoxOutput::FragmentList>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, !deferDepth,
                                                glm::vec4(0.0f), tile);
    } else
#endif
    {
      const std::array<std::int64_t, 3> stepX = {e.a[0] * kSubpixelOne, e.a[1] * kSubpixelOne, e.a[2] * kSubpixelOne};
      const std::int64_t X0 = std::int64_t(c0) * kSubpixelOne + sampleX;
      for (int r = r0; r <= r1; ++r) {
        const std::int64_t Y = std::int64_t(r) * kSubpixelOne + sampleY;
        std::int64_t e0 = e.at(0, X0, Y), e1 = e.at(1, X0, Y), e2 = e.at(2, X0, Y);
        float* depth = &tile.depth[tile.index(0, r - tile.y0)] - tile.x0;
        // The row's coverage as a bit mask first (no branch per pixel: whether a pixel of a
        // tiny triangle is covered is unpredictable), then its covered pixels in order.
        std::uint64_t covered = 0;  // the box has at most kSpanMinPixels columns
        for (int k = 0; k <= c1 - c0; ++k, e0 += stepX[0], e1 += stepX[1], e2 += stepX[2])
          covered |= std::uint64_t(int(e0 >= thr[0]) & int(e1 >= thr[1]) & int(e2 >= thr[2])) << k;
        for (; covered != 0; covered &= covered - 1) {
          const int c = c0 + __builtin_ctzll(covered);
          const float z = zPlane.at(std::int64_t(c) * kSubpixelOne + sampleX, Y);
          if (z < depth[c]) {  // GL_LESS
            if (!deferDepth) depth[c] = z;
            record(c, r, 1u);
          }
        }
      }
    }
    if (n > 0) emitFewFragments(frame, source, tri, tile, n);
    return;
  } else {
    // Edge function offsets from the pixel's corner to each sample.
    std::array<std::array<std::int64_t, 3>, kMaxSamples> sampleOffset{};
    for (std::size_t i = 0; i < 3; ++i)
      for (int s = 0; s < samples; ++s)
        sampleOffset[std::size_t(s)][i] =
            e.a[i] * pattern.fixed[std::size_t(s)].x + e.b[i] * pattern.fixed[std::size_t(s)].y;
    const std::array<std::int64_t, 3> stepX = {e.a[0] * kSubpixelOne, e.a[1] * kSubpixelOne, e.a[2] * kSubpixelOne};
    for (int r = r0; r <= r1; ++r) {
      std::array<std::int64_t, 3> row{};
      for (std::size_t i = 0; i < 3; ++i) row[i] = e.at(i, std::int64_t(c0) * kSubpixelOne, std::int64_t(r) * kSubpixelOne);
      for (int c = c0; c <= c1; ++c) {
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
        // Attributes at the pixel centre, extrapolated when the centre is outside (as GL
        // does without `centroid`).
        if (mask) record(c, r, mask);
        for (std::size_t i = 0; i < 3; ++i) row[i] += stepX[i];
      }
    }
  }
  if (n > 0) emitFragments(frame, source, tri, tile, n);
}

}  // namespace shadelab::render::cpu
