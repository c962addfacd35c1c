// Randomized quasi-Monte Carlo points for the exact renderer: the first two dimensions of
// the Sobol sequence, Owen-scrambled by hashing and shuffled per pair of dimensions (Burley
// 2020, "Practical Hash-based Owen Scrambling", JCGT 9(4)), so that each pair of a pixel's
// points is a (0, 2)-sequence (stratified at every power of two) and the pairs, and the
// pixels, are independent randomizations. Deterministic: a point depends only on the seed
// and its index.
#pragma once

#include <glm/vec2.hpp>

#include <cstdint>

namespace shadelab::lab {

// A 32-bit integer hash (Wellons's "lowbias32", from his hash-prospector, 2020).
std::uint32_t hash32(std::uint32_t x);

class OwenSobol {
 public:
  static constexpr int kPairs = 4;

  explicit OwenSobol(std::uint32_t seed = 0);
  // Point `index` of the pair of dimensions `pair` (< kPairs), in [0, 1)^2.
  glm::vec2 point(std::uint32_t index, int pair) const;

 private:
  struct PairSeeds {
    std::uint32_t shuffle, x, y;
  };
  PairSeeds m_pairs[kPairs]{};
};

}  // namespace shadelab::lab
