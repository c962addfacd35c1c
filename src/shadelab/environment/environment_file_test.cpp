// Reading .hdr and .exr environment maps: orientation and values of files written here by
// stb_image_write and OpenEXR, and every kind of bad input named in the message.
#include <shadelab/environment/environment_file.h>

#include <shadelab/core/error.h>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <stb/stb_image_write.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <support/test_support.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

namespace shadelab::environment {
namespace {

using testing::HasSubstr;

// Texel (x, y) of the test maps: distinct per texel and channel, within RGBE's precision.
glm::vec3 pattern(int x, int y) { return glm::vec3(float(x + 1), float(y + 1) * 0.5f, float(x * y) * 0.25f + 0.125f); }

std::vector<unsigned char> writeHdr(int w, int h) {
  std::vector<float> rgb;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::vec3 c = pattern(x, y);
      rgb.insert(rgb.end(), {c.x, c.y, c.z});
    }
  std::vector<unsigned char> out;
  const auto append = [](void* context, void* data, int size) {
    auto* v = static_cast<std::vector<unsigned char>*>(context);
    v->insert(v->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
  };
  EXPECT_NE(stbi_write_hdr_to_func(append, &out, w, h, 3, rgb.data()), 0);
  return out;
}

std::vector<unsigned char> readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// An EXR of `channels` ("RGB" or "Y") as float, with texel (x, y) = pattern or `value`.
std::vector<unsigned char> writeExr(const std::filesystem::path& p, int w, int h, const std::string& channels,
                                    float value = std::numeric_limits<float>::quiet_NaN(), int badX = -1,
                                    int badY = -1) {
  Imf::Header header(w, h);
  for (char c : channels) header.channels().insert(std::string(1, c), Imf::Channel(Imf::FLOAT));
  std::vector<float> planes(channels.size() * std::size_t(w * h));
  for (std::size_t c = 0; c < channels.size(); ++c)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const glm::vec3 t = pattern(x, y);
        float v = c == 0 ? t.x : c == 1 ? t.y : t.z;
        if (x == badX && y == badY) v = value;
        planes[(c * std::size_t(h) + std::size_t(y)) * std::size_t(w) + std::size_t(x)] = v;
      }
  Imf::FrameBuffer frame;
  for (std::size_t c = 0; c < channels.size(); ++c)
    frame.insert(std::string(1, channels[c]),
                 Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(&planes[c * std::size_t(w * h)]), sizeof(float),
                            sizeof(float) * std::size_t(w)));
  {
    Imf::OutputFile file(p.c_str(), header);
    file.setFrameBuffer(frame);
    file.writePixels(h);
  }
  return readFile(p);
}

std::string decodeError(const std::vector<unsigned char>& bytes, const EnvironmentLimits& limits = {}) {
  try {
    decodeEnvironment(bytes.data(), bytes.size(), "probe.x", limits);
  } catch (const Error& e) {
    EXPECT_EQ(e.exitCode(), ExitCode::BadInput);
    return e.what();
  }
  return "no error";
}

TEST(EnvironmentFile, ReadsRadianceTopRowFirst) {
  for (int w : {5, 40}) {  // stb writes flat scanlines below 8 texels, run-length encoded above
    const std::vector<unsigned char> bytes = writeHdr(w, 6);
    const DecodedEnvironment d = decodeEnvironment(bytes.data(), bytes.size(), "a.hdr");
    ASSERT_EQ(d.map.width, w);
    ASSERT_EQ(d.map.height, 6);
    EXPECT_TRUE(d.warnings.empty());
    for (int y : {0, 3, 5})
      for (int x : {0, w - 1}) {
        // RGBE keeps 8 bits of mantissa under a shared exponent: 1/128 of the largest channel.
        const glm::vec3 want = pattern(x, y), got = d.map.at(x, y);
        const float tol = std::max({want.x, want.y, want.z}) / 128.0f;
        EXPECT_NEAR(got.x, want.x, tol);
        EXPECT_NEAR(got.y, want.y, tol);
        EXPECT_NEAR(got.z, want.z, tol);
      }
  }
}

TEST(EnvironmentFile, ReadsOpenExrRgbAndLuminance) {
  const test::TempDir dir;
  const std::vector<unsigned char> rgb = writeExr(dir.path() / "a.exr", 7, 4, "RGB");
  const DecodedEnvironment d = decodeEnvironment(rgb.data(), rgb.size(), "a.exr");
  ASSERT_EQ(d.map.width, 7);
  ASSERT_EQ(d.map.height, 4);
  EXPECT_EQ(d.map.at(6, 0), pattern(6, 0));  // float channels: exact; row 0 the top
  EXPECT_EQ(d.map.at(2, 3), pattern(2, 3));
  const std::vector<unsigned char> y = writeExr(dir.path() / "y.exr", 3, 2, "Y");
  const DecodedEnvironment g = decodeEnvironment(y.data(), y.size(), "y.exr");
  EXPECT_EQ(g.map.at(2, 1), glm::vec3(pattern(2, 1).x));
}

TEST(EnvironmentFile, TruncatedFilesAreRefused) {
  const std::vector<unsigned char> hdr = writeHdr(40, 6);
  for (std::size_t keep : {hdr.size() - 1, hdr.size() / 2, std::size_t(80)}) {
    const std::vector<unsigned char> cut(hdr.begin(), hdr.begin() + std::ptrdiff_t(keep));
    EXPECT_THAT(decodeError(cut), HasSubstr("probe.x: truncated")) << keep;
  }
  const std::vector<unsigned char> flat = writeHdr(5, 6);
  EXPECT_THAT(decodeError({flat.begin(), flat.end() - 3}), HasSubstr("truncated"));
  const test::TempDir dir;
  const std::vector<unsigned char> exr = writeExr(dir.path() / "a.exr", 7, 4, "RGB");
  EXPECT_THAT(decodeError({exr.begin(), exr.end() - 20}), HasSubstr("probe.x: cannot read the OpenEXR data"));
  EXPECT_THAT(decodeError({exr.begin(), exr.begin() + 30}), HasSubstr("probe.x"));
}

TEST(EnvironmentFile, MalformedInputNamesTheProblem) {
  EXPECT_THAT(decodeError({}), HasSubstr("probe.x: is empty"));
  const std::string png = "\x89PNG\r\n\x1a\n....";
  EXPECT_THAT(decodeError({png.begin(), png.end()}), HasSubstr("is neither a Radiance .hdr"));
  const std::string noSize = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n+Y 4 -X 8\n";
  EXPECT_THAT(decodeError({noSize.begin(), noSize.end()}), HasSubstr("resolution line"));
  const std::string noBlank = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n-Y 4 +X 8\n";
  EXPECT_THAT(decodeError({noBlank.begin(), noBlank.end()}), HasSubstr("malformed Radiance header"));
  // A run of length 0 would never end a scanline (stb_image loops on it).
  std::vector<unsigned char> zeroRun = writeHdr(40, 6);
  const std::string resolution = "-Y 6 +X 40\n";
  const auto at = std::search(zeroRun.begin(), zeroRun.end(), resolution.begin(), resolution.end());
  ASSERT_NE(at, zeroRun.end());
  const std::size_t firstCount = std::size_t(at - zeroRun.begin()) + resolution.size() + 4;
  ASSERT_EQ(zeroRun[firstCount - 4], 2);  // a run-length scanline
  zeroRun[firstCount] = 0;
  EXPECT_THAT(decodeError(zeroRun), HasSubstr("probe.x: malformed Radiance data: scanline 0 has a run of 0 texels"));
  const test::TempDir dir;
  const std::vector<unsigned char> ga = writeExr(dir.path() / "ga.exr", 2, 2, "GA");
  EXPECT_THAT(decodeError(ga), HasSubstr("neither R, G, B channels nor a Y channel"));
}

TEST(EnvironmentFile, SizesPastTheLimitAreRefusedBeforeDecoding) {
  // A header declaring 100000 x 50000 texels followed by no data: refused for its size,
  // not as truncated (and nothing allocated for it).
  const std::string big = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 50000 +X 100000\n";
  EXPECT_THAT(decodeError({big.begin(), big.end()}), HasSubstr("100000 x 50000 texels exceed the limit"));
  EnvironmentLimits small;
  small.maxTexels = 100;
  EXPECT_THAT(decodeError(writeHdr(40, 6), small), HasSubstr("40 x 6 texels exceed the limit"));
  const test::TempDir dir;
  EXPECT_THAT(decodeError(writeExr(dir.path() / "a.exr", 40, 6, "RGB"), small), HasSubstr("exceed the limit"));
}

TEST(EnvironmentFile, NonFiniteTexelsAreErrorsAndNegativeOnesClamped) {
  const test::TempDir dir;
  EXPECT_THAT(decodeError(writeExr(dir.path() / "n.exr", 7, 4, "RGB", std::numeric_limits<float>::quiet_NaN(), 3, 2)),
              HasSubstr("probe.x: texel (3, 2) channel R is NaN"));
  EXPECT_THAT(decodeError(writeExr(dir.path() / "i.exr", 7, 4, "RGB", std::numeric_limits<float>::infinity(), 6, 0)),
              HasSubstr("texel (6, 0) channel R is infinite"));
  const std::vector<unsigned char> neg = writeExr(dir.path() / "m.exr", 7, 4, "RGB", -2.0f, 1, 1);
  const DecodedEnvironment d = decodeEnvironment(neg.data(), neg.size(), "m.exr");
  EXPECT_EQ(d.map.at(1, 1).x, 0.0f);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_THAT(d.warnings[0], HasSubstr("m.exr: 3 negative texel values clamped to 0 (the first at texel (1, 1))"));
}

TEST(EnvironmentFile, ReadingMissingFilesAndFolders) {
  const test::TempDir dir;
  EXPECT_THROW(readEnvironmentBytes(dir.path() / "missing.hdr"), Error);
  try {
    readEnvironmentBytes(dir.path());
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("is a folder"));
  }
}

}  // namespace
}  // namespace shadelab::environment
