#include <shadelab/import/texture.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/core/image.h>
#include <shadelab/core/image_io.h>
#include <shadelab/scene/budget.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

namespace shadelab::import {
namespace {

std::vector<unsigned char> readAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Texture, DecodesSrgbPngsToLinearAndDataPngsAsStored) {
  test::TempDir dir;
  Image img(3, 2);
  // 8-bit codes 0, 64, 128, 255 (writePng quantizes round(v * 255)).
  img.at(0, 0) = glm::vec4(0.0f, 64.0f / 255.0f, 128.0f / 255.0f, 1.0f);
  img.at(2, 1) = glm::vec4(1.0f, 1.0f, 1.0f, 128.0f / 255.0f);
  writePng(dir / "t.png", img, true);
  const std::vector<unsigned char> bytes = readAll(dir / "t.png");
  const Texture srgb = decodeTexture(bytes, ColorSpace::Srgb, {}, "t.png", false);
  ASSERT_EQ(srgb.levels.size(), 1u);
  EXPECT_EQ(srgb.levels[0].width, 3);
  EXPECT_EQ(srgb.levels[0].height, 2);
  const glm::vec4 a = srgb.levels[0].at(0, 0);
  EXPECT_FLOAT_EQ(a.y, srgbDecode(64.0f / 255.0f));
  EXPECT_FLOAT_EQ(a.z, srgbDecode(128.0f / 255.0f));
  EXPECT_FLOAT_EQ(srgb.levels[0].at(2, 1).w, 128.0f / 255.0f);  // alpha is never decoded
  const Texture linear = decodeTexture(bytes, ColorSpace::Linear, {}, "t.png", false);
  EXPECT_FLOAT_EQ(linear.levels[0].at(0, 0).z, 128.0f / 255.0f);
}

TEST(Texture, RefusesCorruptAndOversizedImages) {
  test::TempDir dir;
  writePng(dir / "big.png", Image(64, 8));
  const std::vector<unsigned char> bytes = readAll(dir / "big.png");
  ImportLimits limits;
  limits.maxTextureSize = 32;
  try {
    decodeTexture(bytes, ColorSpace::Srgb, limits, "big.png");
    ADD_FAILURE() << "no Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "big.png: image is 64x8; the limit is 32 per side");
  }
  limits = {};
  limits.maxBytes = 1000;
  try {
    decodeTexture(bytes, ColorSpace::Srgb, limits, "big.png");
    ADD_FAILURE() << "no Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "big.png: decoding the 64x8 image needs 15 kB; the limit is 1 kB (raise it with --max-bytes)");
  }
  std::vector<unsigned char> cut(bytes.begin(), bytes.begin() + 40);
  try {
    decodeTexture(cut, ColorSpace::Srgb, {}, "cut.png");
    ADD_FAILURE() << "no Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cut.png: cannot decode the image", 0), 0u) << e.what();
  }
}

// A 16-bit grey PNM: stb 2.27 converted it to RGBA as if it had 8 bits, returning half the
// buffer it reported (texture_fuzz's first finding, a heap overflow). Each sample's two
// bytes are equal, so its value does not depend on the byte order stb reads.
TEST(Texture, DecodesSixteenBitGreyPnmsWithinTheirBuffer) {
  std::string pgm = "P5\n4 2\n65535\n";
  for (int i = 0; i < 8; ++i) pgm += std::string(2, char(0x10 * i + 0x08));
  const std::vector<unsigned char> bytes(pgm.begin(), pgm.end());
  const Texture t = decodeTexture(bytes, ColorSpace::Linear, {}, "g.pgm", false);
  ASSERT_EQ(t.levels[0].texels.size(), 8u);
  for (int i = 0; i < 8; ++i) {
    const float v = float((0x10 * i + 0x08) * 257) / 65535.0f;
    EXPECT_EQ(t.levels[0].texels[std::size_t(i)], glm::vec4(v, v, v, 1.0f)) << i;
  }
  // The fuzzer's input itself: maxval 2551, data cut short. Decodes or is refused, in bounds.
  const unsigned char found[] = {0x50, 0x35, 0x0a, 0x34, 0x20, 0x32, 0x0a, 0x32, 0x35, 0x35,
                                 0x31, 0x00, 0x1e, 0x3c, 0x5a, 0x07, 0x25, 0x43, 0x61};
  try {
    EXPECT_EQ(decodeTexture(found, ColorSpace::Srgb, {}, "found.pgm").levels[0].width, 4);
  } catch (const Error&) {
  }
}

// stb 2.27's Radiance decoder loops forever on a run-length count of 0, which it also reads
// past the end of the data (texture_fuzz's second finding, a timeout): refused first, also
// where the header ends in a line of NUL bytes, which stb reads as the blank line (its
// third). A well-formed run-length image still decodes.
TEST(Texture, RefusesRadianceImagesThatWouldHangTheDecoder) {
  const std::string header = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 16\n";
  std::string good = header + std::string("\x02\x02\x00\x10", 4);
  for (int channel = 0; channel < 4; ++channel) good += std::string{char(128 + 16), char(channel == 3 ? 129 : 64)};
  const std::vector<unsigned char> ok(good.begin(), good.end());
  const Texture t = decodeTexture(ok, ColorSpace::Linear, {}, "ok.hdr", false);
  ASSERT_EQ(t.levels[0].width, 16);
  EXPECT_FLOAT_EQ(t.levels[0].at(15, 0).x, std::ldexp(64.0f, 129 - 136));  // RGBE as stb reads it: m 2^(e - 136)
  const std::string nulHeader = std::string("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\0\0\0\n-Y 1 +X 16\n", 49);
  for (const std::string& bad : {header + std::string("\x02\x02\x00\x10\x00", 5),  // a count of 0
                                 good.substr(0, good.size() - 3),                  // cut short
                                 nulHeader + good.substr(header.size(), good.size() - header.size() - 3)}) {
    const std::vector<unsigned char> bytes(bad.begin(), bad.end());
    try {
      decodeTexture(bytes, ColorSpace::Linear, {}, "bad.hdr", false);
      ADD_FAILURE() << "no Error";
    } catch (const Error& e) {
      EXPECT_STREQ(e.what(), "bad.hdr: cannot decode the image: corrupt run-length data in the Radiance HDR image");
    }
  }
}

// Within a render the decoded texels are charged to its budget: exactly what the texture
// holds on success, nothing after a failure (a warning: the render goes on), and a budget
// too small is an error of its own kind.
TEST(Texture, ChargesTheRendersBudget) {
  test::TempDir dir;
  writePng(dir / "t.png", Image(16, 8));
  const std::vector<unsigned char> bytes = readAll(dir / "t.png");
  scene::RenderBudget render;
  ImportLimits limits;
  limits.render = &render;
  const Texture t = decodeTexture(bytes, ColorSpace::Srgb, limits, "t.png");
  EXPECT_EQ(render.bytes(), t.byteSize());
  const std::vector<unsigned char> cut(bytes.begin(), bytes.end() - 20);
  EXPECT_THROW(decodeTexture(cut, ColorSpace::Srgb, limits, "cut.png"), Error);
  EXPECT_EQ(render.bytes(), t.byteSize());
  scene::RenderBudget small(scene::RenderLimits{1000, t.byteSize()});
  limits.render = &small;
  EXPECT_THROW(decodeTexture(bytes, ColorSpace::Srgb, limits, "t.png"), scene::BudgetExceeded);
  EXPECT_EQ(small.bytes(), 0u);
}

}  // namespace
}  // namespace shadelab::import
