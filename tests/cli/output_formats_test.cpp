// `shadelab render -o` to OpenEXR, Radiance HDR and PNG with alpha, checked against the
// PFM of the same render (the linear values) and read back with the formats' own loaders.
#include "support/exr_file.h"
#include "support/test_support.h"

#include <shadelab/core/image_io.h>

#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <stb/stb_image.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

namespace shadelab {
namespace {

using testing::HasSubstr;
namespace fs = std::filesystem;

using test::readExrFile;

std::string render(const std::string& args) {
  const auto r = test::runShadelab("render --backend cpu " + args);
  EXPECT_EQ(r.exitCode, 0) << r.output;
  return r.output;
}

// A square plane of side 2 seen from straight above through an orthographic camera 4 units
// high at 64x64: 16 px per unit, so the square covers 32x32 pixels; the camera is moved by
// half a pixel in x, so columns 15 and 47 are half covered (two of the 4 MSAA samples, at
// x = 0.625 and 0.875 or 0.125 and 0.375 within the pixel). Lit straight down, viewed
// straight down: one colour all over.
std::string planeScene(const std::string& background) {
  return R"({"camera": {"projection": "orthographic", "position": [0.03125, 5, 0], "target": [0.03125, 0, 0],
                        "up": [0, 0, -1], "height": 4},
             "lights": [{"type": "directional", "direction": [0, -1, 0], "intensity": 0.5}],
             "objects": [{"mesh": {"primitive": "plane", "size": 2}}],
             "render": {"width": 64, "height": 64, "samples": 4, "background": )" +
         background + R"(, "encoding": "linear"}})";
}

TEST(CliOutput, FloatExrHoldsThePfmValuesAndTheRenderMetadata) {
  test::TempDir dir;
  render("--width 96 --height 72 --samples 2 -o " + (dir / "a.pfm").string());
  render("--width 96 --height 72 --samples 2 --exr-type float -o " + (dir / "a.exr").string());
  const Image pfm = readImage(dir / "a.pfm");
  const test::ExrFile exr = readExrFile(dir / "a.exr");
  ASSERT_EQ(exr.image.width(), 96);
  ASSERT_EQ(exr.image.height(), 72);
  for (std::size_t i = 0; i < pfm.pixelCount(); ++i) {
    ASSERT_EQ(glm::vec3(exr.image.pixels()[i]), glm::vec3(pfm.pixels()[i])) << i;
    ASSERT_EQ(exr.image.pixels()[i].w, 1.0f) << "an opaque background is part of the picture";
  }
  const Imf::Header& h = exr.header;
  EXPECT_EQ(h.typedAttribute<Imf::StringAttribute>("shadelab/backend").value(), "cpu");
  EXPECT_EQ(h.typedAttribute<Imf::StringAttribute>("shadelab/shading").value(), "phong");
  EXPECT_EQ(h.typedAttribute<Imf::StringAttribute>("shadelab/model").value(), "phong");  // the default scene's material
  EXPECT_EQ(h.typedAttribute<Imf::IntAttribute>("shadelab/samples").value(), 2);
  EXPECT_EQ(h.typedAttribute<Imf::StringAttribute>("shadelab/version").value(), SHADELAB_VERSION);
}

TEST(CliOutput, HalfExrIsThePfmToHalfPrecision) {
  test::TempDir dir;
  render("--width 64 --height 48 --exposure 40 -o " + (dir / "a.pfm").string());  // values well above 1
  render("--width 64 --height 48 --exposure 40 -o " + (dir / "a.exr").string());
  const Image pfm = readImage(dir / "a.pfm");
  const test::ExrFile exr = readExrFile(dir / "a.exr");
  double maxValue = 0.0;
  for (std::size_t i = 0; i < pfm.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double v = pfm.pixels()[i][c];
      maxValue = std::max(maxValue, v);
      // binary16: 11 significant bits, so within 2^-11 relative (2^-25 absolute near 0).
      ASSERT_LE(std::abs(exr.image.pixels()[i][c] - v),
                std::max(std::abs(v) * std::ldexp(1.0, -11), std::ldexp(1.0, -25)));
    }
  EXPECT_GT(maxValue, 4.0);
  EXPECT_EQ(exr.header.typedAttribute<Imf::FloatAttribute>("shadelab/exposure").value(), 40.0f);
}

TEST(CliOutput, HdrIsThePfmToRgbePrecision) {
  test::TempDir dir;
  render("--width 64 --height 48 --exposure 3 -o " + (dir / "a.pfm").string());
  render("--width 64 --height 48 --exposure 3 -o " + (dir / "a.hdr").string());
  const Image pfm = readImage(dir / "a.pfm");
  int w = 0, h = 0, n = 0;
  float* hdr = stbi_loadf((dir / "a.hdr").c_str(), &w, &h, &n, 3);
  ASSERT_NE(hdr, nullptr);
  ASSERT_EQ(w, 64);
  ASSERT_EQ(h, 48);
  for (std::size_t i = 0; i < pfm.pixelCount(); ++i) {
    const glm::vec3 v(pfm.pixels()[i]);
    // One step of the 8-bit mantissa under the pixel's exponent (Ward 1991), truncated.
    int e = 0;
    std::frexp(std::max({v.x, v.y, v.z}), &e);
    for (int c = 0; c < 3; ++c) {
      ASSERT_LE(hdr[3 * i + std::size_t(c)], v[c]);
      ASSERT_LT(v[c] - hdr[3 * i + std::size_t(c)], std::ldexp(1.0, e - 8));
    }
  }
  stbi_image_free(hdr);
}

TEST(CliOutput, NoBackgroundGivesCoverageAsAlpha) {
  test::TempDir dir;
  test::writeTextFile(dir / "none.json", planeScene("\"none\""));
  test::writeTextFile(dir / "black.json", planeScene("[0, 0, 0]"));
  render((dir / "none.json").string() + " --exr-type float -o " + (dir / "none.exr").string());
  render((dir / "none.json").string() + " -o " + (dir / "none.png").string());
  render((dir / "black.json").string() + " -o " + (dir / "black.pfm").string());
  const Image exr = readExrFile(dir / "none.exr").image;
  const Image black = readImage(dir / "black.pfm");
  double area = 0.0;
  for (const glm::vec4& p : exr.pixels()) area += p.w;
  EXPECT_DOUBLE_EQ(area, 32.0 * 32.0);
  EXPECT_EQ(exr.at(0, 0).w, 0.0f);
  EXPECT_EQ(exr.at(32, 32).w, 1.0f);
  EXPECT_EQ(exr.at(15, 32).w, 0.5f);
  EXPECT_EQ(exr.at(47, 32).w, 0.5f);
  EXPECT_EQ(exr.at(16, 32).w, 1.0f);
  // Premultiplied, as OpenEXR keeps colour: the render over black.
  for (std::size_t i = 0; i < exr.pixelCount(); ++i)
    ASSERT_EQ(glm::vec3(exr.pixels()[i]), glm::vec3(black.pixels()[i])) << i;

  // PNG: straight alpha, as PNG defines it. A half-covered pixel has the plane's colour and
  // alpha 128; over black it is the premultiplied render again (to 8-bit rounding).
  int w = 0, h = 0, n = 0;
  unsigned char* png = stbi_load((dir / "none.png").c_str(), &w, &h, &n, 0);
  ASSERT_NE(png, nullptr);
  ASSERT_EQ(n, 4);
  const auto at = [&](int x, int y, int c) {
    return int(png[(std::size_t(y) * 64 + std::size_t(x)) * 4 + std::size_t(c)]);
  };
  EXPECT_EQ(at(15, 32, 3), 128);
  EXPECT_EQ(at(32, 32, 3), 255);
  EXPECT_EQ(at(0, 0, 3), 0);
  const double inside = exr.at(32, 32).x;
  ASSERT_GT(inside, 0.2);
  ASSERT_LT(inside, 0.95);  // not clamped, so the edge's colour is measurable
  for (int c = 0; c < 3; ++c) EXPECT_EQ(at(15, 32, c), at(32, 32, c)) << "channel " << c;
  EXPECT_NEAR(at(15, 32, 0) / 255.0 * at(15, 32, 3) / 255.0, black.at(15, 32).x, 1.0 / 255.0);
  stbi_image_free(png);

  // Opaque backgrounds keep RGB PNGs.
  render((dir / "black.json").string() + " -o " + (dir / "black.png").string());
  unsigned char* rgb = stbi_load((dir / "black.png").c_str(), &w, &h, &n, 0);
  ASSERT_NE(rgb, nullptr);
  EXPECT_EQ(n, 3);
  stbi_image_free(rgb);
}

TEST(CliOutput, UnknownExtensionListsTheFormats) {
  test::TempDir dir;
  const auto r = test::runShadelab("render -o " + (dir / "a.tiff").string());
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_THAT(r.output, HasSubstr("expected .png, .pfm, .exr or .hdr"));
  const auto type = test::runShadelab("render --exr-type double -o " + (dir / "a.exr").string());
  EXPECT_EQ(type.exitCode, 2);
  EXPECT_FALSE(fs::exists(dir / "a.exr"));
}

}  // namespace
}  // namespace shadelab
