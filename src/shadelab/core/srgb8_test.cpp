#include <shadelab/core/srgb8.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace shadelab {
namespace {

// IEC 61966-2-1's curve in double precision, times 255: the reference, written apart from
// core's float srgbEncode, which the encoder's table is built from.
double srgbByteValue(double linear) {
  const double x = std::fmin(std::fmax(linear, 0.0), 1.0);
  return 255.0 * (x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055);
}

float fromBits(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

// Every 64th float from 0 to 1 and beyond: the byte is the correctly rounded one except
// within 0.01 of a half, and there one step off at most.
TEST(Srgb8, MatchesTheExactCurveRoundedExceptNextToHalves) {
  int checked = 0, offByOne = 0;
  for (std::uint32_t bits = 0; bits <= 0x3f900000u; bits += 64) {
    const float x = fromBits(bits);
    const double exact = srgbByteValue(x);
    const int rounded = int(std::lround(exact)), got = encodeSrgb8Scalar(x);
    ++checked;
    if (got == rounded) continue;
    ++offByOne;
    ASSERT_EQ(std::abs(got - rounded), 1) << "x = " << x;
    ASSERT_LT(std::abs(exact - std::floor(exact) - 0.5), 0.01) << "x = " << x << ", 255 * encoded = " << exact;
  }
  EXPECT_GT(checked, 16000000);
  EXPECT_LT(double(offByOne) / checked, 0.01) << offByOne << " of " << checked;
}

TEST(Srgb8, ClampsAndSendsNanToBlack) {
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(encodeSrgb8Scalar(0.0f), 0);
  EXPECT_EQ(encodeSrgb8Scalar(-0.0f), 0);
  EXPECT_EQ(encodeSrgb8Scalar(-3.0f), 0);
  EXPECT_EQ(encodeSrgb8Scalar(-inf), 0);
  EXPECT_EQ(encodeSrgb8Scalar(nan), 0);
  EXPECT_EQ(encodeSrgb8Scalar(1.0f), 255);
  EXPECT_EQ(encodeSrgb8Scalar(7.0f), 255);
  EXPECT_EQ(encodeSrgb8Scalar(inf), 255);
  EXPECT_EQ(encodeSrgb8Scalar(0.5f), 188);  // 255 * (1.055 * 0.5^(1/2.4) - 0.055) = 187.52
  EXPECT_EQ(encodeSrgb8Scalar(0.002f), 7);  // 255 * 12.92 * 0.002 = 6.59
}

// The rows the viewer encodes: every length (the vector form takes four pixels at a time,
// the rest one by one), every kind of value, the same bytes as one value at a time; alpha
// 255 whatever the input's.
TEST(Srgb8, RowsEqualTheScalarFormByteForByte) {
  const float specials[] = {0.0f,
                            -0.0f,
                            -1.0f,
                            1.0f,
                            2.0f,
                            0.5f,
                            1e-9f,
                            0.0031308f,
                            std::numeric_limits<float>::quiet_NaN(),
                            std::numeric_limits<float>::infinity(),
                            -std::numeric_limits<float>::infinity(),
                            std::numeric_limits<float>::denorm_min()};
  std::vector<glm::vec4> in;
  for (int i = 0; i < 4099; ++i) {
    const float t = float(i) / 4098.0f;
    in.push_back({t * t * 1.2f, t, 1.0f - t, t * 0.3f});
  }
  for (std::size_t i = 0; i < std::size(specials); ++i)
    in[37 * i] = glm::vec4(specials[i], specials[(i + 1) % 12], specials[(i + 5) % 12], 0.0f);
  for (float scale : {1.0f, 0.25f, 3.0f})
    for (int count : {0, 1, 3, 4, 5, 7, 8, 9, 4099}) {
      std::vector<std::uint8_t> out(std::size_t(count) * 4 + 4, 77);
      encodeSrgb8(in.data(), count, scale, out.data());
      for (int i = 0; i < count; ++i) {
        for (int c = 0; c < 3; ++c)
          ASSERT_EQ(out[std::size_t(4 * i + c)], encodeSrgb8Scalar(in[std::size_t(i)][c] * scale))
              << "pixel " << i << " of " << count << ", channel " << c << ", scale " << scale;
        ASSERT_EQ(out[std::size_t(4 * i + 3)], 255);
      }
      EXPECT_EQ(out[std::size_t(4 * count)], 77) << "wrote past the row";
    }
}

}  // namespace
}  // namespace shadelab
