// The subpixel grid and the MSAA sample positions, part of the render contract
// (render/backend.h): the CPU backend rasterizes with them, and the lab's exact renderer
// casts its rays through the very same sample positions. Header-only.
#pragma once

#include <shadelab/core/error.h>

#include <glm/vec2.hpp>

#include <array>
#include <cstdint>
#include <initializer_list>

namespace shadelab::render {

// Window coordinates are snapped to 1/256 pixel, as llvmpipe does (FIXED_ORDER 8 in
// src/gallium/drivers/llvmpipe/lp_rast.h).
inline constexpr int kSubpixelBits = 8;
inline constexpr std::int32_t kSubpixelOne = 1 << kSubpixelBits;
inline constexpr int kMaxSamples = 8;

// MSAA sample positions in GL window coordinates (y up) relative to the pixel's
// bottom-left corner: the standard D3D11 / Vulkan patterns (D3D11_STANDARD_MULTISAMPLE
// _PATTERN, Vulkan spec "Standard sample locations"), which llvmpipe reports through
// glGetMultisamplefv. All are multiples of 1/16, hence exact in 1/256 fixed point.
struct SamplePattern {
  int count = 1;
  std::array<glm::vec2, kMaxSamples> positions{};
  std::array<glm::ivec2, kMaxSamples> fixed{};  // positions * 256
};

namespace detail {
// D3D's (x, y_down) listed as (x, 1 - y_down).
inline SamplePattern makeSamplePattern(std::initializer_list<glm::vec2> p) {
  SamplePattern s;
  s.count = int(p.size());
  int i = 0;
  for (glm::vec2 v : p) {
    s.positions[std::size_t(i)] = v;
    s.fixed[std::size_t(i)] = glm::ivec2(int(v.x * float(kSubpixelOne)), int(v.y * float(kSubpixelOne)));
    ++i;
  }
  return s;
}
inline const std::array<SamplePattern, 4> kSamplePatterns = {
    makeSamplePattern({{0.5f, 0.5f}}), makeSamplePattern({{0.75f, 0.75f}, {0.25f, 0.25f}}),
    makeSamplePattern({{0.375f, 0.125f}, {0.875f, 0.375f}, {0.125f, 0.625f}, {0.625f, 0.875f}}),
    makeSamplePattern({{0.5625f, 0.3125f},
                       {0.4375f, 0.6875f},
                       {0.8125f, 0.5625f},
                       {0.3125f, 0.1875f},
                       {0.1875f, 0.8125f},
                       {0.0625f, 0.4375f},
                       {0.6875f, 0.9375f},
                       {0.9375f, 0.0625f}})};
}  // namespace detail

// The pattern of 1, 2, 4 or 8 samples (any other count trips SHADELAB_ASSERT).
inline const SamplePattern& samplePattern(int samples) {
  SHADELAB_ASSERT(samples == 1 || samples == 2 || samples == 4 || samples == 8,
                  "render::samplePattern(): samples must be 1, 2, 4 or 8");
  return detail::kSamplePatterns[std::size_t(samples == 1 ? 0 : samples == 2 ? 1 : samples == 4 ? 2 : 3)];
}

}  // namespace shadelab::render
