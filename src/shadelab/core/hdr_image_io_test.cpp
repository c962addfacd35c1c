// The OpenEXR and Radiance RGBE writers (core/image_io.h), read back with the formats' own
// loaders: OpenEXR's InputFile and stb_image's HDR decoder. Expected precisions come from
// the formats, not from the writers: half keeps 11 significant bits (IEEE 754 binary16),
// RGBE an 8-bit mantissa per channel under the pixel's shared exponent.
#include <shadelab/core/image_io.h>

#include "support/exr_file.h"
#include "support/test_support.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfStandardAttributes.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <stb/stb_image.h>

#include <glm/common.hpp>

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cmath>
#include <csignal>
#include <fstream>
#include <functional>
#include <limits>

namespace shadelab {
namespace {

namespace fs = std::filesystem;

// Values over half's range and beyond [0, 1]: from 1e-6 to 6e4 geometrically, plus values
// every format holds exactly.
Image hdrRamp(int w, int h) {
  Image image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float t = float(y * w + x) / float(w * h - 1);
      const float v = 1e-6f * std::pow(6e10f, t);
      image.at(x, y) = glm::vec4(v, 0.5f * v, 0.25f, float(x) / float(w - 1));
    }
  image.at(0, 0) = glm::vec4(0.0f, 1.0f, 2048.0f, 1.0f);
  image.at(1, 0) = glm::vec4(0.5f, 65504.0f, 0.125f, 0.0f);  // 65504: the largest half
  return image;
}

using test::readExrFile;

// Round to nearest binary16 errs by at most half a unit in the last place: 2^(e - 11) for
// |v| in [2^e, 2^(e+1)) in the normal range (e >= -14), 2^-25 below it.
double halfTolerance(float v) {
  const double a = std::abs(double(v));
  if (a < std::ldexp(1.0, -14)) return std::ldexp(1.0, -25);
  return std::ldexp(1.0, int(std::floor(std::log2(a))) - 11);
}

TEST(Exr, HalfRoundTripsToHalfPrecision) {
  test::TempDir dir;
  const Image image = hdrRamp(37, 23);
  writeExr(dir / "a.exr", image);
  const test::ExrFile exr = readExrFile(dir / "a.exr");
  ASSERT_EQ(exr.image.width(), 37);
  ASSERT_EQ(exr.image.height(), 23);
  for (int y = 0; y < 23; ++y)
    for (int x = 0; x < 37; ++x)
      for (int c = 0; c < 4; ++c) {
        const float v = image.at(x, y)[c];
        ASSERT_LE(std::abs(double(exr.image.at(x, y)[c]) - double(v)), halfTolerance(v))
            << "pixel (" << x << ", " << y << ") channel " << c << ": " << v;
      }
  // Values binary16 holds exactly come back exactly; row 0 is the top row (y = 0).
  EXPECT_EQ(exr.image.at(0, 0), glm::vec4(0.0f, 1.0f, 2048.0f, 1.0f));
  EXPECT_EQ(exr.image.at(1, 0), glm::vec4(0.5f, 65504.0f, 0.125f, 0.0f));
  for (const auto& channel : {"R", "G", "B", "A"})
    EXPECT_EQ(exr.header.channels().findChannel(channel)->type, Imf::HALF);
}

TEST(Exr, FloatRoundTripsBitForBit) {
  test::TempDir dir;
  Image image = hdrRamp(16, 9);
  image.at(2, 0) = glm::vec4(1e30f, std::numeric_limits<float>::denorm_min(), -3.5f, 0.3f);
  writeExr(dir / "a.exr", image, {ExrPixelType::Float, {}});
  const test::ExrFile exr = readExrFile(dir / "a.exr");
  for (std::size_t i = 0; i < image.pixelCount(); ++i) ASSERT_EQ(exr.image.pixels()[i], image.pixels()[i]) << i;
  EXPECT_EQ(exr.header.channels().findChannel("R")->type, Imf::FLOAT);
}

TEST(Exr, HeaderIsScanlineZipWithChromaticitiesAndAttributes) {
  test::TempDir dir;
  ExrOptions options;
  options.attributes = {
      {"shadelab/model", std::string("cook-torrance")}, {"shadelab/samples", 4}, {"shadelab/exposure", 0.5f}};
  writeExr(dir / "a.exr", hdrRamp(8, 8), options);
  const Imf::Header h = readExrFile(dir / "a.exr").header;
  EXPECT_EQ(h.compression(), Imf::ZIP_COMPRESSION);
  EXPECT_EQ(h.lineOrder(), Imf::INCREASING_Y);
  EXPECT_FALSE(h.hasTileDescription());
  ASSERT_TRUE(Imf::hasChromaticities(h));
  // ITU-R BT.709 primaries and D65, as sRGB has them.
  EXPECT_FLOAT_EQ(Imf::chromaticities(h).red.x, 0.64f);
  EXPECT_FLOAT_EQ(Imf::chromaticities(h).green.y, 0.60f);
  EXPECT_FLOAT_EQ(Imf::chromaticities(h).white.x, 0.3127f);
  EXPECT_EQ(h.typedAttribute<Imf::StringAttribute>("shadelab/model").value(), "cook-torrance");
  EXPECT_EQ(h.typedAttribute<Imf::IntAttribute>("shadelab/samples").value(), 4);
  EXPECT_EQ(h.typedAttribute<Imf::FloatAttribute>("shadelab/exposure").value(), 0.5f);
}

// The largest a file of ours may grow while `limit` is alive: writes beyond it fail with
// EFBIG (SIGXFSZ ignored meanwhile), as on a full disk.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &m_saved);
    m_handler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limit = m_saved;
    limit.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &m_saved);
    std::signal(SIGXFSZ, m_handler);
  }

 private:
  rlimit m_saved{};
  void (*m_handler)(int) = nullptr;
};

void expectWriteFailsAndLeavesNothing(const std::function<void(const fs::path&)>& write) {
  test::TempDir dir;
  {
    FileSizeLimit limit(2000);
    try {
      write(dir / "out");
      ADD_FAILURE() << "a write beyond the file size limit went unnoticed";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("cannot write"), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(fs::is_empty(dir.path())) << "left a file behind";
}

TEST(Exr, AFailedWriteThrowsAndLeavesNoFile) {
  // Large enough that the pixels (not only the header) pass the limit; the line offset
  // table OpenEXR writes from its destructor fails too, which it does not report itself.
  expectWriteFailsAndLeavesNothing([](const fs::path& p) { writeExr(p.string() + ".exr", hdrRamp(200, 200)); });
}

TEST(Hdr, AFailedWriteThrowsAndLeavesNoFile) {
  expectWriteFailsAndLeavesNothing([](const fs::path& p) { writeHdr(p.string() + ".hdr", hdrRamp(200, 200)); });
}

TEST(Exr, AMissingFolderIsAnError) {
  test::TempDir dir;
  EXPECT_THROW(writeExr(dir / "no" / "a.exr", hdrRamp(4, 4)), Error);
}

// RGBE (Ward 1991): the largest channel m = f 2^e with f in [0.5, 1) sets the exponent; each
// channel is stored as floor(v 256 / 2^e) (stb truncates), so it reads back at most one step
// 2^(e - 8) below its value and never above it.
TEST(Hdr, RoundTripsToRgbePrecision) {
  test::TempDir dir;
  Image image = hdrRamp(40, 25);  // RLE rows: widths from 8 to 32767 are run-length encoded
  image.at(3, 0) = glm::vec4(-1.0f, -0.5f, 2.0f, 1.0f);
  writeHdr(dir / "a.hdr", image);
  std::ifstream in(dir / "a.hdr", std::ios::binary);
  std::string magic;
  std::getline(in, magic);
  EXPECT_EQ(magic, "#?RADIANCE");
  int w = 0, h = 0, n = 0;
  float* data = stbi_loadf((dir / "a.hdr").c_str(), &w, &h, &n, 3);
  ASSERT_NE(data, nullptr) << stbi_failure_reason();
  ASSERT_EQ(w, 40);
  ASSERT_EQ(h, 25);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      glm::vec3 v = glm::max(glm::vec3(image.at(x, y)), glm::vec3(0.0f));
      if (x == 3 && y == 0) v = glm::vec3(0.0f, 0.0f, 2.0f);  // negative values are written as 0
      int e = 0;
      std::frexp(std::max({v.x, v.y, v.z}), &e);
      const double step = std::ldexp(1.0, e - 8);
      for (int c = 0; c < 3; ++c) {
        const double got = data[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c)];
        ASSERT_LE(got, v[c]) << x << "," << y << " channel " << c;
        ASSERT_LT(double(v[c]) - got, step) << x << "," << y << " channel " << c;
      }
    }
  stbi_image_free(data);
}

}  // namespace
}  // namespace shadelab
