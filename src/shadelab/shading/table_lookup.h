// The bilinear lookup shared by the tables over (n.v, roughness) that both backends read:
// the GGX albedo (energy.h) and the split sum's DFG terms (dfg.h).
#pragma once

#include <algorithm>

namespace shadelab::shading {

// A size x size table of entries at (n.v, roughness) = (i / (size - 1), j / (size - 1)), read
// by at(i, j), interpolated bilinearly at (NoV, roughness), both clamped to [0, 1]. A NaN
// reads entry 0 (and gives NaN): the CPU backend's lane loops look up every lane, whatever it
// holds (a lane past the fragments in use, a degenerate normal), and must read inside the
// table, which int(NaN) alone would not.
template <class At>
auto bilinearTableLookup(int size, float NoV, float roughness, const At& at) {
  const float x = std::clamp(NoV, 0.0f, 1.0f) * float(size - 1);
  const float y = std::clamp(roughness, 0.0f, 1.0f) * float(size - 1);
  const int i0 = std::clamp(int(x), 0, size - 2);
  const int j0 = std::clamp(int(y), 0, size - 2);
  const float fx = x - float(i0);
  const float fy = y - float(j0);
  const auto bottom = at(i0, j0) + (at(i0 + 1, j0) - at(i0, j0)) * fx;
  const auto top = at(i0, j0 + 1) + (at(i0 + 1, j0 + 1) - at(i0, j0 + 1)) * fx;
  return bottom + (top - bottom) * fy;
}

}  // namespace shadelab::shading
