// Vertices identified by value: N floats compared exactly, -0 equal to +0 (as float ==
// compares them), for welding (MikkTSpace's shared vertices, STL's repeated corners).
#pragma once

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>

namespace shadelab::geometry {

template <std::size_t N>
struct ExactKey {
  std::array<float, N> v;

  // -0 becomes +0, so that equal floats have equal bits.
  static ExactKey of(std::array<float, N> values) {
    for (float& f : values) f = f == 0.0f ? 0.0f : f;
    return ExactKey{values};
  }
  bool operator==(const ExactKey& o) const { return v == o.v; }

  struct Hash {  // FNV-1a over the bits
    std::size_t operator()(const ExactKey& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (float f : k.v) h = (h ^ std::bit_cast<std::uint32_t>(f)) * 1099511628211ull;
      return std::size_t(h);
    }
  };
};

}  // namespace shadelab::geometry
