#include <shadelab/lab/low_discrepancy.h>

#include <array>

namespace shadelab::lab {

namespace {

std::uint32_t reverseBits(std::uint32_t x) {
  x = (x << 16u) | (x >> 16u);
  x = ((x & 0x00ff00ffu) << 8u) | ((x & 0xff00ff00u) >> 8u);
  x = ((x & 0x0f0f0f0fu) << 4u) | ((x & 0xf0f0f0f0u) >> 4u);
  x = ((x & 0x33333333u) << 2u) | ((x & 0xccccccccu) >> 2u);
  x = ((x & 0x55555555u) << 1u) | ((x & 0xaaaaaaaau) >> 1u);
  return x;
}

// Burley 2020, listing 3 (after Laine & Karras 2011): a permutation of the bit-reversed
// integer that only mixes each bit with the bits below it, i.e. a random nested uniform
// (Owen) scramble once reversed back.
std::uint32_t laineKarras(std::uint32_t x, std::uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

std::uint32_t owenScramble(std::uint32_t x, std::uint32_t seed) {
  return reverseBits(laineKarras(reverseBits(x), seed));
}

// The second Sobol dimension's direction numbers (primitive polynomial x + 1, all m_k = 1):
// v_0 = 2^31, v_k = v_{k-1} ^ (v_{k-1} >> 1).
const std::array<std::uint32_t, 32> kSobol1 = [] {
  std::array<std::uint32_t, 32> v{};
  v[0] = 1u << 31u;
  for (std::size_t k = 1; k < 32; ++k) v[k] = v[k - 1] ^ (v[k - 1] >> 1u);
  return v;
}();

std::uint32_t sobol1(std::uint32_t index) {
  std::uint32_t x = 0;
  for (std::size_t k = 0; index != 0; index >>= 1u, ++k)
    if (index & 1u) x ^= kSobol1[k];
  return x;
}

float toUnit(std::uint32_t x) { return float(x >> 8u) * 0x1p-24f; }  // 24 bits: < 1 in float

}  // namespace

std::uint32_t hash32(std::uint32_t x) {
  x ^= x >> 16u;
  x *= 0x7feb352du;
  x ^= x >> 15u;
  x *= 0x846ca68bu;
  x ^= x >> 16u;
  return x;
}

OwenSobol::OwenSobol(std::uint32_t seed) {
  const std::uint32_t base = hash32(seed);
  for (int p = 0; p < kPairs; ++p) {
    const std::uint32_t s = hash32(base ^ hash32(std::uint32_t(p) * 0x9e3779b9u + 1u));
    m_pairs[p] = {s, hash32(s ^ 0x68bc21ebu), hash32(s ^ 0x02e5be93u)};
  }
}

glm::vec2 OwenSobol::point(std::uint32_t index, int pair) const {
  const PairSeeds& s = m_pairs[pair];
  const std::uint32_t shuffled = owenScramble(index, s.shuffle);
  // Dimension 0 (the bit-reversed index) scrambled is reverse(laineKarras(index)).
  const std::uint32_t x = reverseBits(laineKarras(shuffled, s.x));
  const std::uint32_t y = owenScramble(sobol1(shuffled), s.y);
  return {toUnit(x), toUnit(y)};
}

}  // namespace shadelab::lab
