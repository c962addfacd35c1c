// FLIP against answers derived from the paper's definitions (Andersson et al. 2020), not
// from the implementation: constant images (the spatial filters keep constants, the feature
// detectors give 0, so FLIP is the redistributed HyAB distance of the two colours, evaluated
// here with CIE's formulas), a unit luminance step (edge detector magnitude 1 next to it,
// by the normalization of its positive weights), and the metric's symmetry.
#include <shadelab/lab/flip.h>

#include <glm/common.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace shadelab::lab {
namespace {

struct Lab {
  double l, a, b;
};

// CIELAB (CIE 15:2004) of a display sRGB colour, white = the XYZ of linear (1, 1, 1), then
// the paper's Hunt adjustment.
Lab huntLab(double r, double g, double b) {
  const auto lin = [](double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); };
  const double R = lin(r), G = lin(g), B = lin(b);
  const double X = 0.4124 * R + 0.3576 * G + 0.1805 * B, Y = 0.2126 * R + 0.7152 * G + 0.0722 * B,
               Z = 0.0193 * R + 0.1192 * G + 0.9505 * B;
  const double Xn = 0.4124 + 0.3576 + 0.1805, Yn = 0.2126 + 0.7152 + 0.0722, Zn = 0.0193 + 0.1192 + 0.9505;
  const auto f = [](double t) {
    const double d = 6.0 / 29.0;
    return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0 / 29.0;
  };
  const double L = 116 * f(Y / Yn) - 16, A = 500 * (f(X / Xn) - f(Y / Yn)), Bb = 200 * (f(Y / Yn) - f(Z / Zn));
  return {L, 0.01 * L * A, 0.01 * L * Bb};
}

double hyab(Lab p, Lab q) { return std::abs(p.l - q.l) + std::hypot(p.a - q.a, p.b - q.b); }

// The paper's colour error of two uniform colours: HyAB^0.7 redistributed against cmax.
double uniformFlip(glm::vec3 c0, glm::vec3 c1) {
  const double cmax = std::pow(hyab(huntLab(0, 1, 0), huntLab(0, 0, 1)), 0.7);
  const double e = std::pow(hyab(huntLab(c0.x, c0.y, c0.z), huntLab(c1.x, c1.y, c1.z)), 0.7);
  return e < 0.4 * cmax ? 0.95 / (0.4 * cmax) * e : 0.95 + (e - 0.4 * cmax) / (0.6 * cmax) * 0.05;
}

Image uniform(int w, int h, glm::vec3 c) { return Image(w, h, glm::vec4(c, 1.0f)); }

TEST(Flip, IdenticalImagesAreZero) {
  Image a(40, 30);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (glm::vec4& p : a.pixels()) p = glm::vec4(u(rng), u(rng), u(rng), 1.0f);
  for (float v : flipMap(a, a)) EXPECT_EQ(v, 0.0f);
}

TEST(Flip, UniformImagesGiveTheRedistributedHyabOfTheirColours) {
  const struct {
    glm::vec3 a, b;
  } pairs[] = {{{0, 0, 0}, {1, 1, 1}},
               {{0.5f, 0.5f, 0.5f}, {0.52f, 0.5f, 0.5f}},
               {{0.2f, 0.4f, 0.8f}, {0.25f, 0.3f, 0.7f}},
               {{1, 0, 0}, {0, 1, 0}}};
  for (const auto& p : pairs) {
    const std::vector<float> map = flipMap(uniform(48, 40, p.a), uniform(48, 40, p.b));
    const double expected = uniformFlip(p.a, p.b);
    for (float v : map) ASSERT_NEAR(v, expected, 2e-5) << p.a.x << " " << p.b.x;
  }
  // Black and white: HyAB is |100 - 0| exactly; the value sits on the upper, compressed branch.
  const double cmax = std::pow(hyab(huntLab(0, 1, 0), huntLab(0, 0, 1)), 0.7);
  EXPECT_NEAR(uniformFlip({0, 0, 0}, {1, 1, 1}), 0.95 + (std::pow(100.0, 0.7) - 0.4 * cmax) / (0.6 * cmax) * 0.05,
              1e-12);
  // Green against blue is the largest distance: FLIP 1 exactly.
  for (float v : flipMap(uniform(32, 32, {0, 1, 0}), uniform(32, 32, {0, 0, 1}))) EXPECT_NEAR(v, 1.0f, 1e-5f);
}

TEST(Flip, AUnitLuminanceStepHasEdgeMagnitudeOneBesideIt) {
  // Reference black; the test turns white from column 32 on.
  const int w = 64, h = 24;
  const Image ref = uniform(w, h, {0, 0, 0});
  Image test = ref;
  for (int y = 0; y < h; ++y)
    for (int x = 32; x < w; ++x) test.at(x, y) = glm::vec4(1.0f);
  const std::vector<float> features = flipFeatureDifference(ref, test);
  // Beside the step the edge detector sums all its positive (or all its negative) weights:
  // |edge| = 1, and the point detector less (its weights in the middle column are at most
  // half of one sign's mass), so dEf = (1 / sqrt 2)^0.5 = 2^-1/4.
  for (int y = 0; y < h; ++y) {
    EXPECT_NEAR(features[std::size_t(y * w + 31)], std::pow(2.0, -0.25), 1e-6) << y;
    EXPECT_NEAR(features[std::size_t(y * w + 32)], std::pow(2.0, -0.25), 1e-6) << y;
    // Where the detectors (3 sigma = 3 * 0.5 * 0.082 * 67.02 = 8.2, so 9 pixels) see one side
    // only: 0 (up to the rounding of weights that sum to 0).
    EXPECT_NEAR(features[std::size_t(y * w + 31 - 9)], 0.0f, 1e-6f);
    EXPECT_NEAR(features[std::size_t(y * w + 32 + 9)], 0.0f, 1e-6f);
  }
  // Far from the step (beyond the CSF's 10 pixels and the features' 9), FLIP is the uniform
  // answer on each side.
  const std::vector<float> map = flipMap(ref, test);
  const double white = uniformFlip({0, 0, 0}, {1, 1, 1});
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < 32 - 10; ++x) EXPECT_NEAR(map[std::size_t(y * w + x)], 0.0, 1e-6) << x;
    for (int x = 32 + 10; x < w; ++x) EXPECT_NEAR(map[std::size_t(y * w + x)], white, 2e-5) << x;
  }
}

TEST(Flip, IsSymmetricAndGrowsWithTheDifference) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Image a(36, 28), b(36, 28), c(36, 28);
  for (std::size_t i = 0; i < a.pixelCount(); ++i) {
    a.pixels()[i] = glm::vec4(u(rng), u(rng), u(rng), 1.0f);
    const glm::vec3 noise(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f);
    b.pixels()[i] = glm::vec4(glm::clamp(glm::vec3(a.pixels()[i]) + 0.05f * noise, 0.0f, 1.0f), 1.0f);
    c.pixels()[i] = glm::vec4(glm::clamp(glm::vec3(a.pixels()[i]) + 0.3f * noise, 0.0f, 1.0f), 1.0f);
  }
  const std::vector<float> ab = flipMap(a, b), ba = flipMap(b, a), ac = flipMap(a, c);
  double mb = 0.0, mc = 0.0;
  for (std::size_t i = 0; i < ab.size(); ++i) {
    EXPECT_NEAR(ab[i], ba[i], 1e-6f);
    EXPECT_GE(ab[i], 0.0f);
    EXPECT_LE(ac[i], 1.0f);
    mb += ab[i];
    mc += ac[i];
  }
  EXPECT_LT(mb, mc);
}

}  // namespace
}  // namespace shadelab::lab
