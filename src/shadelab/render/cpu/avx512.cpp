// The hand-written AVX-512 code of avx512.h. Each function is compiled for AVX-512 (F, VL,
// BW, DQ) whatever the build's baseline, and never contracted into FMAs (GCC contracts
// intrinsics too), so that it rounds as the portable code it stands in for: functions take
// SHADELAB_AVX512_ATTRIBUTES and open their body with SHADELAB_AVX512_EXACT_BODY (clang's
// contraction is a pragma). Explicit FMA intrinsics are FMAs either way.
#include <shadelab/render/cpu/avx512.h>

#include <shadelab/core/error.h>

#include <algorithm>
#include <cstddef>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>

#if defined(__clang__)
#define SHADELAB_AVX512_ATTRIBUTES target("avx512f,avx512vl,avx512bw,avx512dq"), min_vector_width(512)
#define SHADELAB_AVX512_EXACT_BODY _Pragma("clang fp contract(off)")
#else
#define SHADELAB_AVX512_ATTRIBUTES target("avx512f,avx512vl,avx512bw,avx512dq"), optimize("fp-contract=off")
#define SHADELAB_AVX512_EXACT_BODY
// GCC 12's AVX-512 headers give the unmasked builtins an undefined vector as their unused
// source, which these warnings report at every use.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#define SHADELAB_AVX512_FUNCTION __attribute__((SHADELAB_AVX512_ATTRIBUTES))

namespace shadelab::render::cpu::avx512 {

namespace {

// The 16-float store mask of four RGBA32F pixels from four pixels' bits (bit i spread to bits
// 4i..4i+3): the masked stores of four pixels.
constexpr std::array<std::uint16_t, 16> kFourPixelMask = [] {
  std::array<std::uint16_t, 16> m{};
  for (int b = 0; b < 16; ++b)
    for (int i = 0; i < 4; ++i)
      if (b & (1 << i)) m[std::size_t(b)] = std::uint16_t(m[std::size_t(b)] | (0xf << (4 * i)));
  return m;
}();

}  // namespace

// windowVertices: the same operations in the same order. (The compiler leaves the portable
// loop's loads of the 12-byte positions, its guard-band tests and its 16-byte stores scalar.)
SHADELAB_AVX512_FUNCTION std::size_t windowVertices(const glm::vec3* positions, std::size_t count, const glm::mat4& m,
                                                    const glm::mat4& c, const Viewport& vp, WindowVertex* out) {
  SHADELAB_AVX512_EXACT_BODY
  static_assert(sizeof(glm::vec3) == 12 && sizeof(WindowVertex) == 16);
  // Element 3 l + k of the 48 floats of 16 positions: permutation indices into two vectors.
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i three = _mm512_mullo_epi32(lane, _mm512_set1_epi32(3));
  const float guard = kGuardBandPixels;
  const std::size_t full = count / 16 * 16;
  for (std::size_t first = 0; first < full; first += 16) {
    const float* f = &positions[first].x;
    const __m512 a = _mm512_loadu_ps(f), b = _mm512_loadu_ps(f + 16), d = _mm512_loadu_ps(f + 32);
    __m512 p[3];
    for (int k = 0; k < 3; ++k) {
      // Elements 3 l + k below 32 come from (a, b), the others from d at 3 l + k - 32.
      const __m512i e = _mm512_add_epi32(three, _mm512_set1_epi32(k));
      const __m512 ab = _mm512_permutex2var_ps(a, e, b);
      const __mmask16 fromD = _mm512_cmpge_epi32_mask(e, _mm512_set1_epi32(32));
      p[k] = _mm512_mask_permutexvar_ps(ab, fromD, _mm512_sub_epi32(e, _mm512_set1_epi32(32)), d);
    }
    __m512 world[4], clip[4];
    for (int r = 0; r < 4; ++r)
      world[r] = _mm512_add_ps(
          _mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(m[0][r]), p[0]), _mm512_mul_ps(_mm512_set1_ps(m[1][r]), p[1])),
          _mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(m[2][r]), p[2]),
                        _mm512_mul_ps(_mm512_set1_ps(m[3][r]), _mm512_set1_ps(1.0f))));
    for (int r = 0; r < 4; ++r)
      clip[r] = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(c[0][r]), world[0]),
                                            _mm512_mul_ps(_mm512_set1_ps(c[1][r]), world[1])),
                              _mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(c[2][r]), world[2]),
                                            _mm512_mul_ps(_mm512_set1_ps(c[3][r]), world[3])));
    const __m512 invW = _mm512_div_ps(_mm512_set1_ps(1.0f), clip[3]);
    const __m512 xw =
        _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(clip[0], invW), _mm512_set1_ps(vp.sx)), _mm512_set1_ps(vp.sx));
    const __m512 yw =
        _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(clip[1], invW), _mm512_set1_ps(vp.sy)), _mm512_set1_ps(vp.sy));
    __mmask16 inside = _mm512_cmp_ps_mask(clip[2], _mm512_sub_ps(_mm512_setzero_ps(), clip[3]), _CMP_GE_OQ);
    inside &= _mm512_cmp_ps_mask(clip[3], _mm512_setzero_ps(), _CMP_GT_OQ);
    inside &= _mm512_cmp_ps_mask(xw, _mm512_set1_ps(-guard), _CMP_GE_OQ) &
              _mm512_cmp_ps_mask(xw, _mm512_set1_ps(vp.maxX), _CMP_LE_OQ);
    inside &= _mm512_cmp_ps_mask(yw, _mm512_set1_ps(-guard), _CMP_GE_OQ) &
              _mm512_cmp_ps_mask(yw, _mm512_set1_ps(vp.maxY), _CMP_LE_OQ);
    // snapToSubpixel: round to nearest even (the default rounding mode, as cvtss2si).
    const __m512i x =
        _mm512_mask_blend_epi32(inside, _mm512_set1_epi32(kOutsideWindow),
                                _mm512_cvtps_epi32(_mm512_mul_ps(xw, _mm512_set1_ps(float(kSubpixelOne)))));
    const __m512i y =
        _mm512_maskz_mov_epi32(inside, _mm512_cvtps_epi32(_mm512_mul_ps(yw, _mm512_set1_ps(float(kSubpixelOne)))));
    const __m512 z = _mm512_maskz_mov_ps(
        inside, _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(clip[2], invW), _mm512_set1_ps(0.5f)), _mm512_set1_ps(0.5f)));
    const __m512 w = _mm512_maskz_mov_ps(inside, invW);
    // Transposed into 16-byte vertices: (x, y, z, w) per lane.
    const __m512i xi = x, yi = y, zi = _mm512_castps_si512(z), wi = _mm512_castps_si512(w);
    const __m512i xy0 = _mm512_unpacklo_epi32(xi, yi), xy1 = _mm512_unpackhi_epi32(xi, yi);
    const __m512i zw0 = _mm512_unpacklo_epi32(zi, wi), zw1 = _mm512_unpackhi_epi32(zi, wi);
    // Per 128-bit lane q: vertices 4q, 4q+1 (r0), 4q+2, 4q+3 (r2) ...
    const __m512i r0 = _mm512_unpacklo_epi64(xy0, zw0), r1 = _mm512_unpackhi_epi64(xy0, zw0);
    const __m512i r2 = _mm512_unpacklo_epi64(xy1, zw1), r3 = _mm512_unpackhi_epi64(xy1, zw1);
    // r0 holds vertex 4q in 128-bit lane q, r1 4q+1, r2 4q+2, r3 4q+3.
    const __m512i s0 = _mm512_shuffle_i32x4(r0, r1, 0x88), s1 = _mm512_shuffle_i32x4(r2, r3, 0x88);
    const __m512i s2 = _mm512_shuffle_i32x4(r0, r1, 0xdd), s3 = _mm512_shuffle_i32x4(r2, r3, 0xdd);
    // s0 = (v0, v8, v1, v9)... reorder to (v0, v1, v2, v3):
    const __m512i o0 = _mm512_shuffle_i32x4(s0, s1, 0x88), o2 = _mm512_shuffle_i32x4(s0, s1, 0xdd);
    const __m512i o1 = _mm512_shuffle_i32x4(s2, s3, 0x88), o3 = _mm512_shuffle_i32x4(s2, s3, 0xdd);
    __m512i* dst = reinterpret_cast<__m512i*>(out + first);
    _mm512_storeu_si512(dst, o0);
    _mm512_storeu_si512(dst + 1, o1);
    _mm512_storeu_si512(dst + 2, o2);
    _mm512_storeu_si512(dst + 3, o3);
  }
  return full;
}

// setupTriangles' lanes between its steps, in registers once its helpers are inlined.
struct SetupLanes {
  __m512i vertex[3], x[3], y[3], z[3], invW[3];
  __m512i areaLo, areaHi, colMin, colMax, rowMin, rowMax, columns, rows;  // columns, rows: less one
  __m512i dx[3], dy[3], threshold[3], coverage;
  __mmask16 tiny = 0, large = 0, culled = 0;
};

namespace {

// The 16 triangles' frame vertex indices and window vertices; returns the lanes with a vertex
// outside the window (or behind the near plane).
__attribute__((always_inline, SHADELAB_AVX512_ATTRIBUTES)) inline __mmask16 loadTriangles(const FrameContext& frame,
                                                                                          const std::uint32_t* indices,
                                                                                          std::uint32_t base,
                                                                                          SetupLanes& t) {
  SHADELAB_AVX512_EXACT_BODY
  const WindowVertex* window = frame.window.data();
  // The three corners' frame indices: elements 3 l + k of the 48, as windowVertices deinterleaves.
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i three = _mm512_mullo_epi32(lane, _mm512_set1_epi32(3));
  const __m512i ia = _mm512_loadu_si512(indices), ib = _mm512_loadu_si512(indices + 16),
                ic = _mm512_loadu_si512(indices + 32);
  __mmask16 outside = 0;
  for (int k = 0; k < 3; ++k) {
    const __m512i e = _mm512_add_epi32(three, _mm512_set1_epi32(k));
    const __m512i ab = _mm512_permutex2var_epi32(ia, e, ib);
    const __mmask16 fromC = _mm512_cmpge_epi32_mask(e, _mm512_set1_epi32(32));
    t.vertex[k] =
        _mm512_add_epi32(_mm512_mask_permutexvar_epi32(ab, fromC, _mm512_sub_epi32(e, _mm512_set1_epi32(32)), ic),
                         _mm512_set1_epi32(std::int32_t(base)));
    // The 16 window vertices, four to a vector (no gathers: they cost about 50 cycles each):
    // q[j] holds the vertex of triangle 4 L + j in its 128-bit lane L, so that the transpose
    // below puts triangle l's in lane l.
    __m512i q[4];
    for (int j = 0; j < 4; ++j) {
      const auto at = [&](int l) {
        return _mm_loadu_si128(reinterpret_cast<const __m128i*>(&window[base + indices[3 * l + k]]));
      };
      q[j] = _mm512_castsi128_si512(at(j));
      q[j] = _mm512_inserti32x4(q[j], at(4 + j), 1);
      q[j] = _mm512_inserti32x4(q[j], at(8 + j), 2);
      q[j] = _mm512_inserti32x4(q[j], at(12 + j), 3);
    }
    const __m512i t0 = _mm512_unpacklo_epi32(q[0], q[1]), t1 = _mm512_unpackhi_epi32(q[0], q[1]);
    const __m512i t2 = _mm512_unpacklo_epi32(q[2], q[3]), t3 = _mm512_unpackhi_epi32(q[2], q[3]);
    t.x[k] = _mm512_unpacklo_epi64(t0, t2);
    t.y[k] = _mm512_unpackhi_epi64(t0, t2);
    t.z[k] = _mm512_unpacklo_epi64(t1, t3);
    t.invW[k] = _mm512_unpackhi_epi64(t1, t3);
    outside |= _mm512_cmpeq_epi32_mask(t.x[k], _mm512_set1_epi32(kOutsideWindow));
  }
  return outside;
}

// setupTriangle's area, culling and box, and which lanes are tiny or large (t.tiny,
// t.large) or culled; the lanes left for setupTriangle are those in none of the three.
__attribute__((always_inline, SHADELAB_AVX512_ATTRIBUTES)) inline void classifyTriangles(const FrameContext& frame,
                                                                                         CullFace cull,
                                                                                         __mmask16 outside,
                                                                                         SetupLanes& t) {
  SHADELAB_AVX512_EXACT_BODY
  const __m512i zero = _mm512_setzero_si512(), one = _mm512_set1_epi32(1);
  const __m512i* x = t.x;
  const __m512i* y = t.y;
  // area2 = (x1 - x0)(y2 - y0) - (x2 - x0)(y1 - y0) in 64 bits (the guard band keeps the
  // differences below 2^23): even lanes from the even words, odd from the odd ones; then its
  // low and high words, lane by lane.
  const __m512i ax = _mm512_sub_epi32(x[1], x[0]), ay = _mm512_sub_epi32(y[2], y[0]);
  const __m512i bx = _mm512_sub_epi32(x[2], x[0]), by = _mm512_sub_epi32(y[1], y[0]);
  const __m512i even = _mm512_sub_epi64(_mm512_mul_epi32(ax, ay), _mm512_mul_epi32(bx, by));
  const __m512i odd = _mm512_sub_epi64(_mm512_mul_epi32(_mm512_srli_epi64(ax, 32), _mm512_srli_epi64(ay, 32)),
                                       _mm512_mul_epi32(_mm512_srli_epi64(bx, 32), _mm512_srli_epi64(by, 32)));
  t.areaLo = _mm512_mask_blend_epi32(0xaaaa, even, _mm512_slli_epi64(odd, 32));
  t.areaHi = _mm512_mask_blend_epi32(0xaaaa, _mm512_srli_epi64(even, 32), odd);
  const __mmask16 inside = ~outside;
  const __mmask16 negative = _mm512_cmplt_epi32_mask(t.areaHi, zero);
  const __mmask16 nonZero = _mm512_cmpneq_epi32_mask(_mm512_or_si512(t.areaLo, t.areaHi), zero);
  const __mmask16 front = nonZero & ~negative, back = negative;
  __mmask16 culled = inside & ~nonZero;
  if (cull == CullFace::Back) culled |= inside & back;
  if (cull == CullFace::Front) culled |= inside & front;
  __mmask16 candidate = cull == CullFace::Front ? 0 : __mmask16(inside & front);
  // The box of pixels whose sample may be covered.
  const __m512i xmin = _mm512_min_epi32(_mm512_min_epi32(x[0], x[1]), x[2]);
  const __m512i xmax = _mm512_max_epi32(_mm512_max_epi32(x[0], x[1]), x[2]);
  const __m512i ymin = _mm512_min_epi32(_mm512_min_epi32(y[0], y[1]), y[2]);
  const __m512i ymax = _mm512_max_epi32(_mm512_max_epi32(y[0], y[1]), y[2]);
  t.colMin = _mm512_max_epi32(
      zero,
      _mm512_srai_epi32(_mm512_add_epi32(xmin, _mm512_set1_epi32(kSubpixelOne - 1 - frame.sampleMaxX)), kSubpixelBits));
  t.colMax =
      _mm512_min_epi32(_mm512_set1_epi32(frame.width - 1),
                       _mm512_srai_epi32(_mm512_sub_epi32(xmax, _mm512_set1_epi32(frame.sampleMinX)), kSubpixelBits));
  t.rowMin = _mm512_max_epi32(
      zero,
      _mm512_srai_epi32(_mm512_add_epi32(ymin, _mm512_set1_epi32(kSubpixelOne - 1 - frame.sampleMaxY)), kSubpixelBits));
  t.rowMax =
      _mm512_min_epi32(_mm512_set1_epi32(frame.height - 1),
                       _mm512_srai_epi32(_mm512_sub_epi32(ymax, _mm512_set1_epi32(frame.sampleMinY)), kSubpixelBits));
  const __mmask16 empty = _mm512_cmpgt_epi32_mask(t.colMin, t.colMax) | _mm512_cmpgt_epi32_mask(t.rowMin, t.rowMax);
  culled |= candidate & empty;
  candidate &= ~empty;
  t.columns = _mm512_sub_epi32(t.colMax, t.colMin);
  t.rows = _mm512_sub_epi32(t.rowMax, t.rowMin);
  const __m512i extent = _mm512_set1_epi32(kTinyExtent), boxLimit = _mm512_set1_epi32(kTinyBox);
  t.tiny = candidate & _mm512_cmplt_epi32_mask(_mm512_sub_epi32(xmax, xmin), extent) &
           _mm512_cmplt_epi32_mask(_mm512_sub_epi32(ymax, ymin), extent) &
           _mm512_cmplt_epi32_mask(t.columns, boxLimit) & _mm512_cmplt_epi32_mask(t.rows, boxLimit);
  const __m512i boxPixels = _mm512_mullo_epi32(_mm512_add_epi32(t.columns, one), _mm512_add_epi32(t.rows, one));
  t.large = candidate & ~t.tiny & _mm512_cmpgt_epi32_mask(boxPixels, _mm512_set1_epi32(8));
  t.culled = culled;
}

// The top-left rule (setupTriangle): threshold 0 on left (dy < 0) and top (dy == 0, dx < 0)
// edges, else 1. Edge i runs from vertex i+1 to vertex i+2.
__attribute__((always_inline, SHADELAB_AVX512_ATTRIBUTES)) inline void edgeThresholds(SetupLanes& t) {
  SHADELAB_AVX512_EXACT_BODY
  const __m512i zero = _mm512_setzero_si512(), one = _mm512_set1_epi32(1);
  for (int i = 0; i < 3; ++i) {
    t.dx[i] = _mm512_sub_epi32(t.x[(i + 2) % 3], t.x[(i + 1) % 3]);
    t.dy[i] = _mm512_sub_epi32(t.y[(i + 2) % 3], t.y[(i + 1) % 3]);
    const __mmask16 topLeft = _mm512_cmplt_epi32_mask(t.dy[i], zero) |
                              (_mm512_cmpeq_epi32_mask(t.dy[i], zero) & _mm512_cmplt_epi32_mask(t.dx[i], zero));
    t.threshold[i] = _mm512_maskz_mov_epi32(~topLeft, one);
  }
}

// The tiny lanes' coverage (setupTriangle's tinyCoverage): E_i at each of the 4 x 4 pixels
// from (colMin, rowMin), exact in 32 bits as there.
__attribute__((always_inline, SHADELAB_AVX512_ATTRIBUTES)) inline __m512i tinyCoverage(const FrameContext& frame,
                                                                                       const SetupLanes& t) {
  SHADELAB_AVX512_EXACT_BODY
  const __m512i zero = _mm512_setzero_si512(), one = _mm512_set1_epi32(1);
  const __m512i X0 = _mm512_add_epi32(_mm512_slli_epi32(t.colMin, kSubpixelBits), _mm512_set1_epi32(frame.sampleMinX));
  const __m512i Y0 = _mm512_add_epi32(_mm512_slli_epi32(t.rowMin, kSubpixelBits), _mm512_set1_epi32(frame.sampleMinY));
  __m512i rowE[3], a[3], b[3];
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    rowE[i] = _mm512_sub_epi32(_mm512_sub_epi32(_mm512_mullo_epi32(t.dx[i], _mm512_sub_epi32(Y0, t.y[j])),
                                                _mm512_mullo_epi32(t.dy[i], _mm512_sub_epi32(X0, t.x[j]))),
                               t.threshold[i]);  // covered iff >= 0
    a[i] = _mm512_slli_epi32(_mm512_sub_epi32(zero, t.dy[i]), kSubpixelBits);
    b[i] = _mm512_slli_epi32(t.dx[i], kSubpixelBits);
  }
  // The bits of pixels outside: where E_0 | E_1 | E_2 is negative.
  __m512i outsideBits = zero;
  for (int r = 0; r < kTinyBox; ++r) {
    __m512i e[3] = {rowE[0], rowE[1], rowE[2]};
    for (int c = 0; c < kTinyBox; ++c) {
      const __mmask16 uncovered = _mm512_movepi32_mask(_mm512_ternarylogic_epi32(e[0], e[1], e[2], 0xfe));
      outsideBits =
          _mm512_mask_or_epi32(outsideBits, uncovered, outsideBits, _mm512_set1_epi32(1 << (kTinyBox * r + c)));
      for (int i = 0; i < 3; ++i) e[i] = _mm512_add_epi32(e[i], a[i]);
    }
    for (int i = 0; i < 3; ++i) rowE[i] = _mm512_add_epi32(rowE[i], b[i]);
  }
  // The box's columns in each of its rows: ((1 << w) - 1) * (0x1111 & ((1 << 4 h) - 1)).
  const __m512i columnBits = _mm512_sub_epi32(_mm512_sllv_epi32(one, _mm512_add_epi32(t.columns, one)), one);
  const __m512i rowBits = _mm512_and_si512(
      _mm512_set1_epi32(0x1111),
      _mm512_sub_epi32(_mm512_sllv_epi32(one, _mm512_slli_epi32(_mm512_add_epi32(t.rows, one), 2)), one));
  return _mm512_maskz_andnot_epi32(t.tiny, outsideBits, _mm512_mullo_epi32(columnBits, rowBits));
}

// The lanes' setup triangles into out.piece (SetupTriangle's words, transposed), their
// vertices and tile rectangles.
__attribute__((always_inline, SHADELAB_AVX512_ATTRIBUTES)) inline void storeSetups(const SetupLanes& t,
                                                                                   SetupBlock& out) {
  SHADELAB_AVX512_EXACT_BODY
  const __m512i zero = _mm512_setzero_si512();
  const __m512i thresholds = _mm512_or_si512(_mm512_or_si512(t.threshold[0], _mm512_slli_epi32(t.threshold[1], 8)),
                                             _mm512_slli_epi32(t.threshold[2], 16));
  const __m512i word[24] = {t.x[0],     t.x[1],     t.x[2],      t.y[0],      t.y[1],      t.y[2],
                            thresholds, t.coverage, t.areaLo,    t.areaHi,    t.colMin,    t.colMax,
                            t.rowMin,   t.rowMax,   t.z[0],      t.z[1],      t.z[2],      t.invW[0],
                            t.invW[1],  t.invW[2],  t.vertex[0], t.vertex[1], t.vertex[2], zero};
  for (int g = 0; g < 6; ++g) {
    // A 4 x 4 transpose in each 128-bit lane L: p[j] holds words 4 g .. 4 g + 3 of triangle 4 L + j.
    const __m512i t0 = _mm512_unpacklo_epi32(word[4 * g], word[4 * g + 1]);
    const __m512i t1 = _mm512_unpackhi_epi32(word[4 * g], word[4 * g + 1]);
    const __m512i t2 = _mm512_unpacklo_epi32(word[4 * g + 2], word[4 * g + 3]);
    const __m512i t3 = _mm512_unpackhi_epi32(word[4 * g + 2], word[4 * g + 3]);
    _mm512_store_si512(out.piece[g][0], _mm512_unpacklo_epi64(t0, t2));
    _mm512_store_si512(out.piece[g][1], _mm512_unpackhi_epi64(t0, t2));
    _mm512_store_si512(out.piece[g][2], _mm512_unpacklo_epi64(t1, t3));
    _mm512_store_si512(out.piece[g][3], _mm512_unpackhi_epi64(t1, t3));
  }
  for (int k = 0; k < 3; ++k) _mm512_store_si512(out.vertex[k], t.vertex[k]);
  static_assert(kTileSize == 64);
  const __m512i tileColMin = _mm512_srli_epi32(t.colMin, 6),
                tileColMax = _mm512_srli_epi32(t.colMax, 6);  // pixels >= 0
  const __m512i tileRowMin = _mm512_srli_epi32(t.rowMin, 6), tileRowMax = _mm512_srli_epi32(t.rowMax, 6);
  _mm512_store_si512(out.tileRect, _mm512_or_si512(_mm512_or_si512(tileColMin, _mm512_slli_epi32(tileColMax, 8)),
                                                   _mm512_or_si512(_mm512_slli_epi32(tileRowMin, 16),
                                                                   _mm512_slli_epi32(tileRowMax, 24))));
}

}  // namespace

// SetupTriangle's words, as SetupBlock holds them.
static_assert(offsetof(SetupTriangle, x) == 0 && offsetof(SetupTriangle, y) == 12 &&
              offsetof(SetupTriangle, threshold) == 24 && offsetof(SetupTriangle, coverage) == 28 &&
              offsetof(SetupTriangle, area2) == 32 && offsetof(SetupTriangle, colMin) == 40 &&
              offsetof(SetupTriangle, colMax) == 44 && offsetof(SetupTriangle, rowMin) == 48 &&
              offsetof(SetupTriangle, rowMax) == 52 && offsetof(SetupTriangle, z) == 56 &&
              offsetof(SetupTriangle, invW) == 68 && offsetof(SetupTriangle, vertex) == 80);

SHADELAB_AVX512_FUNCTION void setupTriangles(const FrameContext& frame, const std::uint32_t* indices,
                                             std::uint32_t base, CullFace cull, SetupBlock& out) {
  SHADELAB_AVX512_EXACT_BODY
  SetupLanes t;
  classifyTriangles(frame, cull, loadTriangles(frame, indices, base, t), t);
  out.scalar = ~(t.tiny | t.large | t.culled) & 0xffffu;
  out.kept = t.large;
  if ((t.tiny | t.large) == 0) return;
  edgeThresholds(t);
  t.coverage = _mm512_setzero_si512();
  if (t.tiny != 0) {
    t.coverage = tinyCoverage(frame, t);
    out.kept |=
        t.tiny & _mm512_cmpneq_epi32_mask(t.coverage, _mm512_setzero_si512());  // the others cover no sample: dropped
  }
  if (out.kept == 0) return;
  storeSetups(t, out);
}

namespace {

// What the rows do with the pixels that pass: append them to the fragment list, or write an
// opaque flat triangle's colour into the tile (FlatSink::fragments' result).
enum class BoxOutput { FragmentList, FlatColor };

static_assert(kFragmentListSlack >= 16, "the vector rows store 16 fragment-list entries at a time");

// Appends the lanes of `pass` (in lane order) to the fragment list from entry n: their tile
// pixel indices, centre offsets from vertex 0 and one sample each; returns the new length.
// The compressed vectors are stored whole: the lists have room past their last entry.
__attribute__((always_inline, SHADELAB_AVX512_ATTRIBUTES)) inline int appendFragments(TileBuffer& tile, int n,
                                                                                      __mmask16 pass, __m512i pixel,
                                                                                      __m512i dX, __m512i dY) {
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
__attribute__((hot, SHADELAB_AVX512_ATTRIBUTES)) int boxRowsFragments(const SetupTriangle& tri, const EdgeEquations& e,
                                                                      const DepthPlane& zPlane, std::int64_t sampleX,
                                                                      std::int64_t sampleY, int c0, int c1, int r0,
                                                                      int r1, bool writeDepth, glm::vec4 flatColor,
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
    const __m512i sampleDX =
        _mm512_add_epi32(_mm512_set1_epi32(std::int32_t(X0 - zPlane.x0)), _mm512_slli_epi32(column, kSubpixelBits));
    zX[v][0] = _mm512_add_pd(z0, _mm512_mul_pd(dzdX, _mm512_cvtepi32_pd(_mm512_castsi512_si256(sampleDX))));
    zX[v][1] = _mm512_add_pd(z0, _mm512_mul_pd(dzdX, _mm512_cvtepi32_pd(_mm512_extracti64x4_epi64(sampleDX, 1))));
    pixel0[v] = _mm512_add_epi32(_mm512_set1_epi32(c0 - tile.x0), column);
    centreDX[v] =
        _mm512_add_epi32(_mm512_set1_epi32(std::int32_t(std::int64_t(c0) * kSubpixelOne + kHalfPixel - tri.x[0])),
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
      const __m256 zLo = _mm512_cvtpd_ps(_mm512_add_pd(zX[v][0], zY)),
                   zHi = _mm512_cvtpd_ps(_mm512_add_pd(zX[v][1], zY));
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
__attribute__((hot, SHADELAB_AVX512_ATTRIBUTES)) int boxStackedRowsFragments(
    const SetupTriangle& tri, const EdgeEquations& e, const DepthPlane& zPlane, std::int64_t sampleX,
    std::int64_t sampleY, int c0, int c1, int r0, int r1, bool writeDepth, glm::vec4 flatColor, TileBuffer& tile) {
  SHADELAB_AVX512_EXACT_BODY
  static_assert(Rows == 2 || Rows == 4);
  constexpr int W = 16 / Rows;
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i column = _mm512_and_si512(lane, _mm512_set1_epi32(W - 1));  // from c0
  const __m512i sub = _mm512_srli_epi32(lane, Rows == 2 ? 3 : 2);           // row from r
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
  const __m512i sampleDX =
      _mm512_add_epi32(_mm512_set1_epi32(std::int32_t(X0 - zPlane.x0)), _mm512_slli_epi32(column, kSubpixelBits));
  const __m512i subY = _mm512_slli_epi32(sub, kSubpixelBits);  // the lane's row from r, 1/256 pixel
  const __m512d zX[2] = {
      _mm512_add_pd(z0, _mm512_mul_pd(dzdX, _mm512_cvtepi32_pd(_mm512_castsi512_si256(sampleDX)))),
      _mm512_add_pd(z0, _mm512_mul_pd(dzdX, _mm512_cvtepi32_pd(_mm512_extracti64x4_epi64(sampleDX, 1))))};
  const __m512d subYd[2] = {_mm512_cvtepi32_pd(_mm512_castsi512_si256(subY)),
                            _mm512_cvtepi32_pd(_mm512_extracti64x4_epi64(subY, 1))};
  const __m512i pixel0 =
      _mm512_add_epi32(_mm512_set1_epi32(c0 - tile.x0), _mm512_add_epi32(column, _mm512_slli_epi32(sub, 6)));
  static_assert(kTileSize == 64, "a lane's row offset in the tile is sub << 6");
  const __m512i centreDX =
      _mm512_add_epi32(_mm512_set1_epi32(std::int32_t(std::int64_t(c0) * kSubpixelOne + kHalfPixel - tri.x[0])),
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
      const __m512 mid =
          _mm512_insertf32x4(lo, _mm_maskz_loadu_ps(__mmask8((covered >> 8) & 0xf), depth + 2 * kTileSize), 2);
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
    const __m512i dYCentre =
        _mm512_add_epi32(_mm512_set1_epi32(std::int32_t(std::int64_t(r) * kSubpixelOne + kHalfPixel - tri.y[0])), subY);
    n = appendFragments(tile, n, pass, _mm512_add_epi32(pixel0, _mm512_set1_epi32(row)), centreDX, dYCentre);
  }
  return n;
}

// boxRowsFragments or boxStackedRowsFragments, whichever takes the fewest row steps.
template <BoxOutput Output>
int boxRows(const SetupTriangle& tri, const EdgeEquations& e, glm::ivec2 sample, const TileBox& box, bool writeDepth,
            glm::vec4 flatColor, TileBuffer& tile) {
  const DepthPlane zPlane(tri);
  const std::int64_t sampleX = sample.x, sampleY = sample.y;
  const int c0 = box.c0, c1 = box.c1, r0 = box.r0, r1 = box.r1;
  const int width = c1 - c0 + 1;
  if (width <= 4 && r1 - r0 >= 2)
    return boxStackedRowsFragments<4, Output>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, writeDepth, flatColor,
                                              tile);
  if (width <= 8 && r1 > r0)
    return boxStackedRowsFragments<2, Output>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, writeDepth, flatColor,
                                              tile);
  if (width <= 16)
    return boxRowsFragments<1, Output>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, writeDepth, flatColor, tile);
  if (width <= 32)
    return boxRowsFragments<2, Output>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, writeDepth, flatColor, tile);
  return boxRowsFragments<4, Output>(tri, e, zPlane, sampleX, sampleY, c0, c1, r0, r1, writeDepth, flatColor, tile);
}

}  // namespace

int boxFragments(const SetupTriangle& tri, const EdgeEquations& e, glm::ivec2 sample, const TileBox& box,
                 bool writeDepth, TileBuffer& tile) {
  return boxRows<BoxOutput::FragmentList>(tri, e, sample, box, writeDepth, glm::vec4(0.0f), tile);
}

void boxFlatColor(const SetupTriangle& tri, const EdgeEquations& e, glm::ivec2 sample, const TileBox& box,
                  glm::vec4 color, TileBuffer& tile) {
  boxRows<BoxOutput::FlatColor>(tri, e, sample, box, true, color, tile);
}

SHADELAB_AVX512_FUNCTION void resolveRow(const glm::vec4* colors, const float* depths, int w, glm::vec4 background,
                                         glm::vec4* out) {
  const __m128 bg = _mm_loadu_ps(&background.x);
  const auto pixel = [&](int x) {
    _mm_stream_ps(&out[x].x, depths && !(depths[x] < 1.0f) ? bg : _mm_loadu_ps(&colors[x].x));
  };
  const __m512 bg4 = _mm512_maskz_broadcast_f32x4(0xffff, bg);  // (not the unmasked form: GCC 12 warns of it)
  int x = 0;
  for (; x < w && (reinterpret_cast<std::uintptr_t>(out + x) & 63) != 0; ++x) pixel(x);
  for (; x + 4 <= w; x += 4) {
    // Per pixel, all ones where its colour was written; the written pixels' four floats over
    // the background.
    const __m128i written =
        depths ? _mm_castps_si128(_mm_cmplt_ps(_mm_loadu_ps(depths + x), _mm_set1_ps(1.0f))) : _mm_set1_epi32(-1);
    const __mmask16 m = kFourPixelMask[std::size_t(_mm_movemask_ps(_mm_castsi128_ps(written)))];
    _mm512_stream_ps(&out[x].x, _mm512_mask_blend_ps(m, bg4, _mm512_loadu_ps(&colors[x].x)));
  }
  for (; x < w; ++x) pixel(x);
}

SHADELAB_AVX512_FUNCTION int storeConsecutiveLanes(const float (*color)[kLanes], const std::uint16_t* pixels, int n,
                                                   glm::vec4* out) {
  int l = 0;
  // Transposed with 16 shuffles (four lanes at a time take 32 and 16 stores).
  const __m256i step = _mm256_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (; l + 16 <= n; l += 16) {
    const __m256i p = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(pixels + l));
    const __m256i consecutive = _mm256_add_epi16(_mm256_set1_epi16(std::int16_t(pixels[l])), step);
    if (_mm256_cmpeq_epi16_mask(p, consecutive) != 0xffff) break;  // the rest go four at a time
    const __m512 r = _mm512_loadu_ps(&color[0][l]), g = _mm512_loadu_ps(&color[1][l]);
    const __m512 b = _mm512_loadu_ps(&color[2][l]), one = _mm512_set1_ps(1.0f);
    // In each 128-bit lane k (lanes 4k..4k+3): pj holds pixel 4k + j as (r, g, b, 1).
    const __m512 rg0 = _mm512_unpacklo_ps(r, g), rg1 = _mm512_unpackhi_ps(r, g);
    const __m512 b0 = _mm512_unpacklo_ps(b, one), b1 = _mm512_unpackhi_ps(b, one);
    const __m512 p0 = _mm512_shuffle_ps(rg0, b0, _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 p1 = _mm512_shuffle_ps(rg0, b0, _MM_SHUFFLE(3, 2, 3, 2));
    const __m512 p2 = _mm512_shuffle_ps(rg1, b1, _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 p3 = _mm512_shuffle_ps(rg1, b1, _MM_SHUFFLE(3, 2, 3, 2));
    // The 4x4 transpose of 128-bit lanes: output k holds lane k of p0..p3.
    const __m512 t0 = _mm512_shuffle_f32x4(p0, p1, _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 t1 = _mm512_shuffle_f32x4(p2, p3, _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 t2 = _mm512_shuffle_f32x4(p0, p1, _MM_SHUFFLE(3, 2, 3, 2));
    const __m512 t3 = _mm512_shuffle_f32x4(p2, p3, _MM_SHUFFLE(3, 2, 3, 2));
    float* o = &out[pixels[l]].x;
    _mm512_storeu_ps(o, _mm512_shuffle_f32x4(t0, t1, _MM_SHUFFLE(2, 0, 2, 0)));
    _mm512_storeu_ps(o + 16, _mm512_shuffle_f32x4(t0, t1, _MM_SHUFFLE(3, 1, 3, 1)));
    _mm512_storeu_ps(o + 32, _mm512_shuffle_f32x4(t2, t3, _MM_SHUFFLE(2, 0, 2, 0)));
    _mm512_storeu_ps(o + 48, _mm512_shuffle_f32x4(t2, t3, _MM_SHUFFLE(3, 1, 3, 1)));
  }
  return l;
}

SHADELAB_AVX512_FUNCTION void storeGouraudColors(const AttributePlanes& a, const std::int32_t* dX,
                                                 const std::int32_t* dY, int computed, int n,
                                                 const std::uint16_t* pixels, glm::vec4* out) {
  (void)computed;
  const __m128 one = _mm_set1_ps(1.0f);
  for (int first = 0; first < n; first += 8) {
    const int count = std::min(8, n - first);
    const __mmask8 m = __mmask8((1u << count) - 1);
    const __m512d x = _mm512_cvtepi32_pd(_mm256_maskz_loadu_epi32(m, dX + first));
    const __m512d y = _mm512_cvtepi32_pd(_mm256_maskz_loadu_epi32(m, dY + first));
    // (No lambda here: clang compiles one without the kernel's target.)
    __m512d value[4];
    for (int k = 0; k < (a.perspective ? 4 : 3); ++k)
      value[k] = _mm512_fmadd_pd(_mm512_set1_pd(a.dqdY[k]), y,
                                 _mm512_fmadd_pd(_mm512_set1_pd(a.dqdX[k]), x, _mm512_set1_pd(a.q0[k])));
    __m256 rgb[3];
    if (a.perspective) {
      const __m512d inv = _mm512_div_pd(_mm512_set1_pd(1.0), value[3]);  // the unused lanes' x = y = 0: q0 = 1/w_0 > 0
      for (int k = 0; k < 3; ++k) rgb[k] = _mm512_cvtpd_ps(_mm512_mul_pd(value[k], inv));
    } else {
      for (int k = 0; k < 3; ++k) rgb[k] = _mm512_cvtpd_ps(value[k]);
    }
    // Four pixels at a time from rows of r, g, b (storeColors).
    for (int half = 0; half < 2 && 4 * half < count; ++half) {
      __m128 r = half ? _mm256_extractf128_ps(rgb[0], 1) : _mm256_castps256_ps128(rgb[0]);
      __m128 g = half ? _mm256_extractf128_ps(rgb[1], 1) : _mm256_castps256_ps128(rgb[1]);
      __m128 b = half ? _mm256_extractf128_ps(rgb[2], 1) : _mm256_castps256_ps128(rgb[2]);
      __m128 w = one;
      _MM_TRANSPOSE4_PS(r, g, b, w);
      const std::uint16_t* p = pixels + first + 4 * half;
      const int left = count - 4 * half;
      _mm_storeu_ps(&out[p[0]].x, r);
      if (left > 1) _mm_storeu_ps(&out[p[1]].x, g);
      if (left > 2) _mm_storeu_ps(&out[p[2]].x, b);
      if (left > 3) _mm_storeu_ps(&out[p[3]].x, w);
    }
  }
}

}  // namespace shadelab::render::cpu::avx512

#else  // not x86-64 with GCC or clang: never called (no CPU there runs CpuIsa::Avx512)

namespace shadelab::render::cpu::avx512 {

#define SHADELAB_NO_AVX512 SHADELAB_ASSERT(false, "render::cpu::avx512: this build has no AVX-512 code")
std::size_t windowVertices(const glm::vec3*, std::size_t, const glm::mat4&, const glm::mat4&, const Viewport&,
                           WindowVertex*) {
  SHADELAB_NO_AVX512;
  return 0;
}
void setupTriangles(const FrameContext&, const std::uint32_t*, std::uint32_t, CullFace, SetupBlock&) {
  SHADELAB_NO_AVX512;
}
int boxFragments(const SetupTriangle&, const EdgeEquations&, glm::ivec2, const TileBox&, bool, TileBuffer&) {
  SHADELAB_NO_AVX512;
  return 0;
}
void boxFlatColor(const SetupTriangle&, const EdgeEquations&, glm::ivec2, const TileBox&, glm::vec4, TileBuffer&) {
  SHADELAB_NO_AVX512;
}
void resolveRow(const glm::vec4*, const float*, int, glm::vec4, glm::vec4*) { SHADELAB_NO_AVX512; }
int storeConsecutiveLanes(const float (*)[kLanes], const std::uint16_t*, int, glm::vec4*) {
  SHADELAB_NO_AVX512;
  return 0;
}
void storeGouraudColors(const AttributePlanes&, const std::int32_t*, const std::int32_t*, int, int,
                        const std::uint16_t*, glm::vec4*) {
  SHADELAB_NO_AVX512;
}

}  // namespace shadelab::render::cpu::avx512

#endif
