#include <shadelab/core/srgb8.h>

#include <shadelab/core/color.h>

#include <algorithm>
#include <array>
#include <cstring>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace shadelab {
namespace {

// Values below 2^-13 encode to 0 (12.92 * 2^-13 * 255 = 0.40) and are clamped to it; from
// there to 1, 32 secants per power of two, indexed by the float's exponent and top
// mantissa bits, each interpolated by the next kFractionBits bits.
constexpr int kLowestExponent = -13;
constexpr int kStepBits = 5;
constexpr int kFractionBits = 23 - kStepBits;
constexpr int kSegments = -kLowestExponent << kStepBits;
constexpr std::uint32_t kLowestBits = std::uint32_t(127 + kLowestExponent) << 23;
constexpr std::uint32_t kBelowOneBits = 0x3f7fffffu;
constexpr float kFractionScale = 1.0f / float(1u << kFractionBits);

struct Secants {
  alignas(64) std::array<float, kSegments> start;  // 255 * srgbEncode at the segment's start, + 0.5
  alignas(64) std::array<float, kSegments> rise;   // and its rise to the next segment's start
};

float fromBits(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

const Secants& secants() {
  static const Secants table = [] {
    Secants t{};
    for (int k = 0; k < kSegments; ++k) {
      const float x0 = fromBits(kLowestBits + (std::uint32_t(k) << kFractionBits));
      const float x1 = fromBits(kLowestBits + (std::uint32_t(k + 1) << kFractionBits));
      const float y0 = 255.0f * srgbEncode(x0), y1 = 255.0f * srgbEncode(x1);
      t.start[std::size_t(k)] = y0 + 0.5f;  // so that truncation rounds
      t.rise[std::size_t(k)] = y1 - y0;
    }
    return t;
  }();
  return table;
}

std::uint32_t clampedBits(float x) {
  // NaN fails both comparisons and takes the lowest value, as maxps does below.
  const float lowest = fromBits(kLowestBits), highest = fromBits(kBelowOneBits);
  const float c = x > lowest ? (x < highest ? x : highest) : lowest;
  std::uint32_t bits;
  std::memcpy(&bits, &c, sizeof bits);
  return bits;
}

std::uint8_t encodeClamped(const Secants& t, std::uint32_t bits) {
  const std::uint32_t k = (bits - kLowestBits) >> kFractionBits;
  const float fraction = float(bits & ((1u << kFractionBits) - 1u)) * kFractionScale;
  return std::uint8_t(t.start[k] + t.rise[k] * fraction);
}

void encodeScalar(const Secants& t, const glm::vec4* in, int count, float scale, std::uint8_t* out) {
  for (int i = 0; i < count; ++i) {
    for (int c = 0; c < 3; ++c) out[4 * i + c] = encodeClamped(t, clampedBits(in[i][c] * scale));
    out[4 * i + 3] = 255;
  }
}

#if defined(__x86_64__)
// Two pixels' eight channels: the same operations as encodeClamped, in the same order (no FMA).
__attribute__((target("avx2"))) __m256i encodeEightAvx2(const Secants& t, __m256 v) {
  v = _mm256_min_ps(_mm256_max_ps(v, _mm256_castsi256_ps(_mm256_set1_epi32(int(kLowestBits)))),
                    _mm256_castsi256_ps(_mm256_set1_epi32(int(kBelowOneBits))));
  const __m256i bits = _mm256_castps_si256(v);
  const __m256i k = _mm256_srli_epi32(_mm256_sub_epi32(bits, _mm256_set1_epi32(int(kLowestBits))), kFractionBits);
  const __m256 fraction =
      _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(bits, _mm256_set1_epi32((1 << kFractionBits) - 1))),
                    _mm256_set1_ps(kFractionScale));
  const __m256 y = _mm256_add_ps(_mm256_i32gather_ps(t.start.data(), k, 4),
                                 _mm256_mul_ps(_mm256_i32gather_ps(t.rise.data(), k, 4), fraction));
  return _mm256_cvttps_epi32(y);
}

__attribute__((target("avx2"))) void encodeAvx2(const Secants& t, const glm::vec4* in, int count, float scale,
                                                std::uint8_t* out) {
  const __m256 s = _mm256_set1_ps(scale);
  const __m256i order = _mm256_setr_epi32(0, 4, 1, 5, 0, 0, 0, 0);
  const __m128i opaque = _mm_set1_epi32(int(0xff000000u));
  int i = 0;
  for (; i + 4 <= count; i += 4) {
    // maxps returns its second operand when the first is NaN: NaN takes the lowest value.
    const __m256i a = encodeEightAvx2(t, _mm256_mul_ps(_mm256_loadu_ps(&in[i].x), s));
    const __m256i b = encodeEightAvx2(t, _mm256_mul_ps(_mm256_loadu_ps(&in[i + 2].x), s));
    // Dwords to words to bytes within each 128-bit half: pixels 0, 2 in the low half, 1, 3
    // in the high; the permutation puts them in order.
    const __m256i words = _mm256_packus_epi32(a, b);
    const __m256i bytes = _mm256_permutevar8x32_epi32(_mm256_packus_epi16(words, words), order);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 4 * i), _mm_or_si128(_mm256_castsi256_si128(bytes), opaque));
  }
  encodeScalar(t, in + i, count - i, scale, out + 4 * i);
}

bool hasAvx2() {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}
#endif

}  // namespace

void encodeSrgb8(const glm::vec4* in, int count, float scale, std::uint8_t* out) {
  const Secants& t = secants();
#if defined(__x86_64__)
  if (hasAvx2()) {
    encodeAvx2(t, in, count, scale, out);
    return;
  }
#endif
  encodeScalar(t, in, count, scale, out);
}

std::uint8_t encodeSrgb8Scalar(float linear) { return encodeClamped(secants(), clampedBits(linear)); }

}  // namespace shadelab
