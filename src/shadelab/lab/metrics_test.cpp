#include <shadelab/lab/metrics.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace shadelab::lab {
namespace {

// Linear settings: no tone mapping beyond the clamp, no encoding, so the metrics see the
// constructed values themselves.
scene::RenderSettings linearSettings() {
  scene::RenderSettings s;
  s.encoding = Encoding::Linear;
  s.toneMap = ToneMap::Clamp;
  s.exposure = 1.0f;
  return s;
}

// Black left of column `edge`, white from it on; alpha 1 on the white side.
Image edgeImage(int size, int edge) {
  Image img(size, size, glm::vec4(0.0f, 0.0f, 0.0f, 0.0f));
  for (int y = 0; y < size; ++y)
    for (int x = edge; x < size; ++x) img.at(x, y) = glm::vec4(1.0f);
  return img;
}

TEST(Metrics, IdenticalImagesHaveNoError) {
  Image a(32, 24, glm::vec4(0.3f, 0.5f, 0.7f, 1.0f));
  a.at(5, 7) = glm::vec4(0.9f, 0.1f, 0.2f, 1.0f);
  EXPECT_EQ(meanSquaredError(a, a), 0.0);
  EXPECT_EQ(rootMeanSquaredError(a, a), 0.0);
  EXPECT_TRUE(std::isinf(peakSignalToNoise(a, a)));
  EXPECT_EQ(maxAbsError(a, a), 0.0);
  EXPECT_NEAR(structuralSimilarity(a, a), 1.0, 1e-12);
  const Comparison c = compareImages(a, a, makeRegions(coverageFromAlpha(a)), linearSettings());
  EXPECT_EQ(c.all.rmse, 0.0);
  EXPECT_EQ(c.interior.maxError, 0.0);
  EXPECT_EQ(c.all.peakError, 0.0);
  EXPECT_EQ(c.all.peakShift, 0.0);
}

TEST(Metrics, ConstantOffsetGivesItsClosedForms) {
  const Image a(40, 40, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
  const Image b(40, 40, glm::vec4(0.6f, 0.6f, 0.6f, 1.0f));
  EXPECT_NEAR(rootMeanSquaredError(a, b), 0.1, 1e-6);
  EXPECT_NEAR(peakSignalToNoise(a, b), 20.0, 1e-4);  // 10 log10(1 / 0.01)
  EXPECT_NEAR(maxAbsError(a, b), 0.1, 1e-6);
  // No variance: SSIM is the luminance term alone, (2 mx my + C1) / (mx^2 + my^2 + C1).
  const double c1 = 0.01 * 0.01;
  const double mx = 0.5, my = 0.6;  // luma of grey is grey: the weights sum to 1
  EXPECT_NEAR(structuralSimilarity(a, b), (2.0 * mx * my + c1) / (mx * mx + my * my + c1), 1e-5);
  // The same in every region and under the heat map's scale: 0.1 is full scale.
  const Image heat = errorHeatMap(a, b, 0.1f);
  EXPECT_NEAR(glm::length(heat.rgb(3, 3) - heatColor(1.0f)), 0.0f, 1e-4f);
  EXPECT_NEAR(glm::length(errorHeatMap(a, b, 0.2f).rgb(3, 3) - heatColor(0.5f)), 0.0f, 1e-4f);
  EXPECT_EQ(errorHeatMap(a, a).rgb(0, 0), heatColor(0.0f));
}

TEST(Metrics, ShiftedEdgeErrorsLieInTheSilhouetteBand) {
  const int n = 64;
  const Image ref = edgeImage(n, 32);
  const Image test = edgeImage(n, 33);  // one column (32) turned black
  EXPECT_NEAR(meanSquaredError(ref, test), 1.0 / 64.0, 1e-12);
  EXPECT_NEAR(rootMeanSquaredError(ref, test), 0.125, 1e-12);
  EXPECT_NEAR(peakSignalToNoise(ref, test), 10.0 * std::log10(64.0), 1e-9);
  EXPECT_EQ(maxAbsError(ref, test), 1.0);

  const Regions r = makeRegions(coverageFromAlpha(ref));
  // Edge pixels: columns 31 and 32 (labels differ across them); the band reaches 2 px
  // further: columns 29..34. The interior: covered columns 35..63.
  for (int x = 0; x < n; ++x) {
    EXPECT_EQ(r.silhouette[std::size_t(10 * n + x)], x >= 29 && x <= 34 ? 1 : 0) << x;
    EXPECT_EQ(r.interior[std::size_t(10 * n + x)], x >= 35 ? 1 : 0) << x;
  }
  const Comparison c = compareImages(ref, test, r, linearSettings());
  EXPECT_EQ(c.interior.rmse, 0.0);
  EXPECT_TRUE(std::isinf(c.interior.psnr));
  EXPECT_EQ(c.interior.pixels, std::size_t(29 * n));
  EXPECT_EQ(c.silhouette.pixels, std::size_t(6 * n));
  EXPECT_NEAR(c.silhouette.rmse, std::sqrt(1.0 / 6.0), 1e-9);  // 1 of 6 band columns wrong
  EXPECT_NEAR(c.all.rmse, 0.125, 1e-9);
  EXPECT_LT(c.silhouette.ssim, 0.9);
  EXPECT_GT(c.interior.ssim, c.silhouette.ssim);
  // The window (radius 5) sees the changed column 32 from columns 27..37 only.
  Mask far(std::size_t(n * n), 0);
  for (std::size_t i = 0; i < far.size(); ++i) far[i] = (i % std::size_t(n)) >= 38 ? 1 : 0;
  EXPECT_NEAR(structuralSimilarity(ref, test, far), 1.0, 1e-9);
  EXPECT_LT(structuralSimilarity(ref, test), 1.0);
  EXPECT_EQ(structuralSimilarity(ref, test, Mask(std::size_t(n * n), 0)), 1.0);  // empty region
}

// SSIM map against a direct evaluation of Wang et al.'s eq. 13 at every pixel: the 11x11
// Gaussian window (sigma 1.5) summed over the pixels inside the image and renormalized,
// means, variances and covariance in double precision, luma with Rec. 709 weights.
TEST(Metrics, SsimMapMatchesADirectEvaluationOfTheDefinition) {
  const int w = 23, h = 17;
  Image a(w, h), b(w, h);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (std::size_t i = 0; i < a.pixelCount(); ++i) {
    a.pixels()[i] = glm::vec4(u(rng), u(rng), u(rng), 1.0f);
    b.pixels()[i] = glm::vec4(glm::clamp(glm::vec3(a.pixels()[i]) + 0.2f * (u(rng) - 0.5f), 0.0f, 1.0f), 1.0f);
  }
  const auto luma = [](const Image& img, int x, int y) {
    const glm::vec4 p = img.at(x, y);
    return 0.2126 * p.x + 0.7152 * p.y + 0.0722 * p.z;
  };
  const std::vector<float> map = ssimMap(a, b);
  double meanDirect = 0.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sw = 0, mx = 0, my = 0, xx = 0, yy = 0, xy = 0;
      for (int j = -5; j <= 5; ++j)
        for (int i = -5; i <= 5; ++i) {
          if (x + i < 0 || y + j < 0 || x + i >= w || y + j >= h) continue;
          const double g = std::exp(-(i * i + j * j) / (2.0 * 1.5 * 1.5));
          const double p = luma(a, x + i, y + j), q = luma(b, x + i, y + j);
          sw += g;
          mx += g * p;
          my += g * q;
          xx += g * p * p;
          yy += g * q * q;
          xy += g * p * q;
        }
      mx /= sw, my /= sw, xx /= sw, yy /= sw, xy /= sw;
      const double c1 = 1e-4, c2 = 9e-4;
      const double s = (2 * mx * my + c1) * (2 * (xy - mx * my) + c2) /
                       ((mx * mx + my * my + c1) * ((xx - mx * mx) + (yy - my * my) + c2));
      EXPECT_NEAR(map[std::size_t(y * w + x)], s, 2e-6) << x << "," << y;
      meanDirect += s;
    }
  EXPECT_NEAR(structuralSimilarity(a, b), meanDirect / double(w * h), 1e-6);
  EXPECT_LT(structuralSimilarity(a, b), 0.99);  // visibly below 1 for noise of this size
}

TEST(Metrics, BandRadiusIsEuclideanAndMixedPixelsAreEdges) {
  Coverage c;
  c.width = c.height = 9;
  c.label.assign(81, 0);
  c.mixed.assign(81, 0);
  c.mixed[4 * 9 + 4] = 1;  // one partly covered pixel in the middle
  const Regions r = makeRegions(c, 2.0f);
  int band = 0;
  for (std::uint8_t v : r.silhouette) band += v;
  EXPECT_EQ(band, 13);  // the lattice points with dx^2 + dy^2 <= 4
  EXPECT_EQ(r.silhouette[4 * 9 + 6], 1);
  EXPECT_EQ(r.silhouette[5 * 9 + 6], 0);  // distance sqrt 5
  EXPECT_EQ(r.interior[5 * 9 + 6], 1);
}

// A Gaussian highlight of peak `peak` at (cx, cy) on a dim covered disc.
Image highlightImage(double cx, double cy, float peak) {
  Image img(64, 64, glm::vec4(0.0f));
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const double d2 = (x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy);
      img.at(x, y) = glm::vec4(glm::vec3(0.1f + peak * float(std::exp(-d2 / 8.0))), 1.0f);
    }
  return img;
}

TEST(Metrics, HighlightPeakAndPositionErrors) {
  const Image ref = highlightImage(20.5, 30.5, 2.0f);  // peak on pixel (20, 30)'s centre
  const Image moved = highlightImage(24.5, 27.5, 1.5f);
  const Highlight h = findHighlight(ref);
  ASSERT_TRUE(h.found);
  EXPECT_NEAR(h.peak, 2.1, 1e-5);  // linear luminance, not clamped by the display
  EXPECT_NEAR(h.position.x, 20.5, 1e-9);
  EXPECT_NEAR(h.position.y, 30.5, 1e-9);
  const Comparison c = compareImages(ref, moved, makeRegions(coverageFromAlpha(ref)), linearSettings());
  EXPECT_NEAR(c.all.peakReference, 2.1, 1e-5);
  EXPECT_NEAR(c.all.peakTest, 1.6, 1e-5);
  EXPECT_NEAR(c.all.peakError, (1.6 - 2.1) / 2.1, 1e-5);
  EXPECT_NEAR(c.all.peakShift, 5.0, 1e-9);  // (4, -3)

  // A plateau (flat shading) counts at its centroid; uncovered pixels never count.
  Image plateau(16, 16, glm::vec4(0.2f, 0.2f, 0.2f, 1.0f));
  plateau.fillRect(4, 6, 8, 8, glm::vec4(1.0f));
  plateau.at(0, 0) = glm::vec4(5.0f, 5.0f, 5.0f, 0.0f);
  const Highlight p = findHighlight(plateau);
  EXPECT_NEAR(p.peak, 1.0, 1e-6);
  EXPECT_NEAR(p.position.x, 6.0, 1e-9);
  EXPECT_NEAR(p.position.y, 7.0, 1e-9);
  EXPECT_FALSE(findHighlight(Image(4, 4)).found);  // nothing covered
}

TEST(Metrics, MetricsComeFromDisplayEncodedValues) {
  // Linear 0.5 vs 0.6 differ by srgbEncode(0.6) - srgbEncode(0.5) once encoded.
  const Image a(8, 8, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
  const Image b(8, 8, glm::vec4(0.6f, 0.6f, 0.6f, 1.0f));
  scene::RenderSettings srgb = linearSettings();
  srgb.encoding = Encoding::Srgb;
  const Comparison c = compareImages(a, b, makeRegions(coverageFromAlpha(a)), srgb);
  EXPECT_NEAR(c.all.rmse, srgbEncode(0.6f) - srgbEncode(0.5f), 1e-6);
  EXPECT_NEAR(c.all.peakReference, 0.5, 1e-6);  // the highlight stays linear
}

TEST(Metrics, HeatColorRunsFromDarkToLightMonotonically) {
  float previous = -1.0f;
  for (int i = 0; i <= 64; ++i) {
    const float l = luminance(heatColor(float(i) / 64.0f));
    EXPECT_GT(l, previous) << i;
    previous = l;
  }
  EXPECT_EQ(heatColor(-3.0f), heatColor(0.0f));
  EXPECT_EQ(heatColor(7.0f), heatColor(1.0f));
  EXPECT_EQ(heatColor(NAN), heatColor(1.0f));
}

}  // namespace
}  // namespace shadelab::lab
