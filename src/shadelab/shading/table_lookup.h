// The bilinear lookup shared by the tables over (n.v, roughness) that both backends read:
// the GGX albedo (energy.h) and the split sum's DFG terms (dfg.h).
#pragma once

#include <algorithm>

namespace shadelab::shading {

// A size x size table of entries at (n.v, roughness) = (i / (size - 1), j / (size - 1)), read
// by at(i, j), interpolated bilinearly at (NoV, roughness), both clamped to [0, 1].
template <class At>
auto bilinearTableLookup(int size, float NoV, float roughness, const At& at) {
  const float x = std::clamp(NoV, 0.0f, 1.0f) * float(size - 1);
  const float y = std::clamp(roughness, 0.0f, 1.0f) * float(size - 1);
  const int i0 = std::min(int(x), size - 2);
  const int j0 = std::min(int(y), size - 2);
  const float fx = x - float(i0);
  const float fy = y - float(j0);
  const auto bottom = at(i0, j0) + (at(i0 + 1, j0) - at(i0, j0)) * fx;
  const auto top = at(i0, j0 + 1) + (at(i0 + 1, j0 + 1) - at(i0, j0 + 1)) * fx;
  return bottom + (top - bottom) * fy;
}

}  // namespace shadelab::shading
