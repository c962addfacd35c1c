// Linear RGBA floats to sRGB-encoded 8-bit RGBA for display, fast: the viewer encodes every
// frame of the CPU backend with it. Each channel's sRGB curve (srgbEncode) is a table of
// secants, 32 per power of two: at most 0.01 of a byte's step from the exact curve, so a
// byte differs from round(255 * srgbEncode(x)) only where that value is within 0.01 of a
// half. The same arithmetic on every instruction set: the vector form's bytes equal the
// scalar form's.
#pragma once

#include <glm/vec4.hpp>

#include <cstdint>

namespace shadelab {

// out[4 i + c] = the byte of in[i][c] * scale for c < 3 (below 0 and NaN: 0, above 1: 255);
// out[4 i + 3] = 255.
void encodeSrgb8(const glm::vec4* in, int count, float scale, std::uint8_t* out);

// The same, one value at a time, without the vector form (for tests).
std::uint8_t encodeSrgb8Scalar(float linear);

}  // namespace shadelab
