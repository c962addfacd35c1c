// The environment layer against closed forms: the equirectangular mapping (three.js's),
// texel solid angles, spherical harmonics of analytic skies, the prefiltered levels against
// a direct quadrature of their lobe, the sampling distribution's density.
#include <shadelab/core/error.h>
#include <shadelab/environment/distribution.h>
#include <shadelab/environment/environment.h>
#include <shadelab/environment/prefilter.h>
#include <shadelab/environment/presets.h>
#include <shadelab/environment/spherical_harmonics.h>
#include <shadelab/shading/environment.h>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <vector>

namespace shadelab::environment {
namespace {

EquirectMap mapOf(int width, int height, const std::function<glm::vec3(glm::vec3)>& radiance) {
  EquirectMap m(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) m.set(x, y, radiance(texelDirection(m, x, y)));
  return m;
}

shading::EnvironmentLight unrotated(const Environment& env) { return env.shadingLight(glm::vec3(1.0f), 0.0f, 0.0f); }

TEST(Equirect, UsesThreeJsMapping) {
  // u = atan2(z, x) / 2 pi + 0.5, v = asin(y) / pi + 0.5: +X at the centre, +Z at u = 0.75,
  // -Z at u = 0.25, +Y on the top row (v = 1).
  const auto uv = [](glm::vec3 d) { return shading::equirectUv(glm::normalize(d)); };
  EXPECT_NEAR(uv({1, 0, 0}).x, 0.5f, 1e-6f);
  EXPECT_NEAR(uv({1, 0, 0}).y, 0.5f, 1e-6f);
  EXPECT_NEAR(uv({0, 0, 1}).x, 0.75f, 1e-6f);
  EXPECT_NEAR(uv({0, 0, -1}).x, 0.25f, 1e-6f);
  EXPECT_NEAR(uv({0, 1, 0}).y, 1.0f, 1e-6f);
  EXPECT_NEAR(uv({0, -1, 0}).y, 0.0f, 1e-6f);
  EXPECT_NEAR(uv({1, 1, 0}).y, 0.75f, 1e-6f);  // 45 degrees up
  for (float u : {0.1f, 0.37f, 0.5f, 0.9f})
    for (float v : {0.05f, 0.5f, 0.8f}) {
      const glm::vec2 back = shading::equirectUv(equirectDirection(u, v));
      EXPECT_NEAR(back.x, u, 1e-5f);
      EXPECT_NEAR(back.y, v, 1e-5f);
    }
}

TEST(Equirect, TexelSolidAnglesCoverTheSphere) {
  const EquirectMap m(64, 32);
  double sum = 0.0;
  for (int y = 0; y < m.height; ++y) sum += texelSolidAngle(m, y) * m.width;
  EXPECT_NEAR(sum, 4.0 * M_PI, 1e-9);
  EXPECT_GT(texelSolidAngle(m, 16), texelSolidAngle(m, 0) * 10.0);  // the equator's are the largest
}

TEST(Environment, RotationTurnsTheMapAboutY) {
  // Red is the map's x, green its z; the map direction d appears in the world at
  // Ry(rotation) d, the right-handed rotation about +Y.
  const Environment env("x", mapOf(256, 128, [](glm::vec3 d) { return glm::vec3(d.x + 1.0f, d.z + 1.0f, 0.0f); }), {});
  shading::EnvironmentSampler s = env.sampler();
  const shading::EnvironmentLight e = env.shadingLight(glm::vec3(1.0f), 90.0f, 0.0f);
  // Ry(90) (1, 0, 0) = (0, 0, -1): the map's +X shows in the world direction -Z.
  EXPECT_NEAR(s.environmentSource(e, {0.0f, 0.0f, -1.0f}).x, 2.0f, 0.01f);
  EXPECT_NEAR(s.environmentSource(e, {1.0f, 0.0f, 0.0f}).y, 2.0f, 0.01f);  // Ry(90) (0, 0, 1) = (1, 0, 0)
}

TEST(SphericalHarmonics, ProjectsTheUpperHemisphereSkyToItsClosedForm) {
  // L(w) = max(w.y, 0): L_00 = pi c0, L_1-1 = 2 pi / 3 c1, L_20 = -pi / 4 c20,
  // L_22 = -pi / 4 c22 (the integrals over the upper hemisphere, derived in the comments of
  // docs/environment.md), every other coefficient 0.
  const EquirectMap m = mapOf(1024, 512, [](glm::vec3 d) { return glm::vec3(std::max(d.y, 0.0f)); });
  const std::array<glm::dvec3, 9> L = projectRadiance(m);
  const double c0 = 0.5 / std::sqrt(M_PI), c1 = std::sqrt(3.0 / (4.0 * M_PI));
  const double c20 = std::sqrt(5.0 / (16.0 * M_PI)), c22 = std::sqrt(15.0 / (16.0 * M_PI));
  const double expected[9] = {M_PI * c0, 2.0 * M_PI / 3.0 * c1, 0, 0, 0, 0, -M_PI / 4.0 * c20, 0, -M_PI / 4.0 * c22};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(L[std::size_t(i)].x, expected[i], 2e-4) << "coefficient " << i;
}

TEST(SphericalHarmonics, IrradianceOfTheSkyMatchesItsClosedForm) {
  // E / pi from the nine coefficients of max(y, 0), written out:
  // 1/4 + y/3 - (5 (3 z^2 - 1) + 15 (x^2 - y^2)) / 256, so at the zenith 1/4 + 1/3 + 20/256 =
  // 0.66146 (the exact irradiance is 2/3: the order-2 truncation's 0.8%), on the horizon
  // 1/4 - 10/256, at the nadir 1/4 - 1/3 + 20/256.
  const Environment env("sky", mapOf(1024, 512, [](glm::vec3 d) { return glm::vec3(std::max(d.y, 0.0f)); }), {});
  const shading::EnvironmentLight e = unrotated(env);
  EXPECT_NEAR(shading::shIrradiance(e, {0, 1, 0}).x, 0.25 + 1.0 / 3.0 + 20.0 / 256.0, 2e-4);
  EXPECT_NEAR(shading::shIrradiance(e, {1, 0, 0}).x, 0.25 - 10.0 / 256.0, 2e-4);
  EXPECT_NEAR(shading::shIrradiance(e, {0, 0, 1}).x, 0.25 - 10.0 / 256.0, 2e-4);
  // The series dips to 1/4 - 1/3 + 20/256 = -0.0052 at the nadir; shIrradiance clamps it at 0.
  EXPECT_EQ(shading::shIrradiance(e, {0, -1, 0}).x, 0.0f);
  EXPECT_NEAR(shading::shIrradiance(e, glm::normalize(glm::vec3(0, -1, 1))).x,
              0.25 - 1.0 / 3.0 * std::sqrt(0.5) - (5.0 * (3.0 * 0.5 - 1.0) + 15.0 * (0.0 - 0.5)) / 256.0, 2e-4);
  // Within the truncation's few percent of the true irradiance (2/3)((pi - t) cos t + sin t) / pi.
  for (float t : {0.0f, 0.7f, 1.2f, 1.5707963f}) {
    const double truth = 2.0 / 3.0 * ((M_PI - t) * std::cos(t) + std::sin(t)) / M_PI;
    EXPECT_NEAR(shading::shIrradiance(e, {std::sin(t), std::cos(t), 0.0f}).x, truth, 0.04) << "theta " << t;
  }
}

TEST(SphericalHarmonics, UniformPresetIsTheWhiteFurnace) {
  const Environment env("uniform", uniformEnvironment(), {});
  const shading::EnvironmentLight e = unrotated(env);
  for (glm::vec3 n : {glm::vec3(0, 1, 0), glm::vec3(0, -1, 0), glm::normalize(glm::vec3(1, 2, -3))})
    EXPECT_NEAR(shading::shIrradiance(e, n).x, 1.0f, 1e-4f);
  shading::EnvironmentSampler s = env.sampler();
  for (float r : {0.0f, 0.1f, 0.45f, 0.8f, 1.0f})
    EXPECT_NEAR(s.environmentRadiance(e, glm::normalize(glm::vec3(1, -2, 0.5f)), r).x, 1.0f, 1e-5f);
}

TEST(Prefilter, CubeFaceDirectionInvertsCubeFaceAxes) {
  for (int face = 0; face < 6; ++face)
    for (float s : {0.1f, 0.5f, 0.93f})
      for (float t : {0.2f, 0.5f, 0.77f}) {
        const glm::vec3 d = cubeFaceDirection(face, s, t);
        EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f);
        EXPECT_EQ(shading::cubeFaceOf(d), face);
        const glm::vec3 a = shading::cubeFaceAxes(face, d);
        EXPECT_NEAR(a.x / a.z * 0.5f + 0.5f, s, 1e-6f);
        EXPECT_NEAR(a.y / a.z * 0.5f + 0.5f, t, 1e-6f);
      }
}

// The lobe every level approximates, summed directly over the map's texels: the
// cook-torrance lobe D(h) V (n.l) with n = v = d (prefilter.h).
glm::vec3 lobeReference(const EquirectMap& m, glm::vec3 d, float roughness) {
  const float alpha = shading::ggxAlpha(roughness);
  glm::dvec3 sum(0.0);
  double weight = 0.0;
  for (int y = 0; y < m.height; ++y) {
    const double omega = texelSolidAngle(m, y);
    for (int x = 0; x < m.width; ++x) {
      const glm::vec3 l = texelDirection(m, x, y);
      const float NoL = glm::dot(d, l);
      if (NoL <= 0.0f) continue;
      const double w = double(shading::D_GGX(glm::dot(d, glm::normalize(l + d)), alpha)) *
                       double(shading::V_SmithGGXCorrelated(1.0f, NoL, alpha)) * NoL * omega;
      sum += glm::dvec3(m.at(x, y)) * w;
      weight += w;
    }
  }
  return glm::vec3(sum / weight);
}

TEST(Prefilter, LevelsMatchTheirLobeOnASmoothSky) {
  // A sky with a sharp-ish band and a gradient: every level within 2% of its lobe's direct
  // sum, at directions that are not texel centres.
  const EquirectMap m = mapOf(512, 256, [](glm::vec3 d) {
    return glm::vec3(std::max(d.y, 0.0f) + 0.5f * std::max(d.x, 0.0f) + 0.05f, 0.3f + 0.2f * d.z, 1.0f);
  });
  const Environment env("sky", m, {});
  const shading::EnvironmentLight e = unrotated(env);
  shading::EnvironmentSampler s = env.sampler();
  const glm::vec3 dirs[] = {{0, 1, 0}, {0.3f, -0.8f, 0.2f}, {1, 0.05f, 0}, {-0.2f, 0.3f, 1}};
  for (int level = 0; level < env.radiance().levelCount; ++level) {
    const float r = env.radiance().roughness(level);
    for (glm::vec3 d : dirs) {
      d = glm::normalize(d);
      const glm::vec3 expected = lobeReference(m, d, r);
      const glm::vec3 got = s.environmentRadiance(e, d, r);
      EXPECT_NEAR(got.x, expected.x, 0.02f * expected.x + 2e-3f) << "roughness " << r;
      EXPECT_NEAR(got.y, expected.y, 0.02f * expected.y + 2e-3f) << "roughness " << r;
    }
  }
}

// Directions spread over the sphere (a Fibonacci lattice), none on a texel centre.
std::vector<glm::vec3> spreadDirections(int count) {
  std::vector<glm::vec3> out;
  for (int k = 0; k < count; ++k) {
    const float z = 1.0f - 2.0f * (float(k) + 0.5f) / float(count), phi = float(k) * 2.39996323f;
    const float s = std::sqrt(1.0f - z * z);
    out.push_back({s * std::cos(phi), z, s * std::sin(phi)});
  }
  return out;
}

TEST(Prefilter, EveryRoughnessMatchesItsLobeInTheStudio) {
  // Between the levels as on them, on a map of bright panels with sharp edges: the
  // radiance at each roughness within 1.5% of its lobe's direct sum on average over the
  // sphere (with levels evenly spaced in roughness, the source mip's + 1 and a quarter of
  // the samples of the narrow lobes: 3.7% at 0.05, 3.7% at 0.2 and 2.2% at 0.3).
  const EquirectMap m = studioEnvironment();
  const Environment env("studio", m, {});
  const shading::EnvironmentLight e = unrotated(env);
  shading::EnvironmentSampler s = env.sampler();
  const std::vector<glm::vec3> dirs = spreadDirections(40);
  for (float r : {0.05f, 0.2f, 0.3f, 0.45f, 0.8f}) {
    double error = 0.0;
    for (glm::vec3 d : dirs) {
      const float expected = lobeReference(m, d, r).y;
      error += std::abs(double(s.environmentRadiance(e, d, r).y) - expected) / expected;
    }
    EXPECT_LT(error / double(dirs.size()), 0.015) << "roughness " << r;
  }
}

TEST(Prefilter, IrradianceKeepsABrightLightsPower) {
  // A small bright disc (2 degrees across, 2000 times the sky) at several places: E(n) / pi
  // within 1.25% of the cosine-weighted sum over the map's texels, the disc's power intact
  // in the mip the irradiance reads (1.1% at most here; from means of the cube's finest
  // texels, each worth the few map texels it held, as much as 2.4%).
  for (glm::vec3 sun : {glm::vec3(0.3f, 0.05f, 1.0f), glm::vec3(-0.7f, 0.4f, 0.2f), glm::vec3(0.1f, 0.9f, -0.35f)}) {
    sun = glm::normalize(sun);
    const EquirectMap m =
        mapOf(1024, 512, [&](glm::vec3 d) { return glm::vec3(glm::dot(d, sun) > std::cos(0.0175f) ? 200.0f : 0.1f); });
    const Environment env("sun", m, {});
    shading::EnvironmentSampler s = env.sampler();
    const shading::EnvironmentLight e = unrotated(env);
    for (glm::vec3 n : {sun, glm::normalize(sun + glm::vec3(0.0f, 0.0f, 0.8f)), glm::vec3(0.0f, 1.0f, 0.0f)}) {
      double truth = 0.0;
      for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x)
          truth += double(m.at(x, y).x) * std::max(double(glm::dot(n, texelDirection(m, x, y))), 0.0) *
                   texelSolidAngle(m, y) / M_PI;
      EXPECT_NEAR(s.environmentIrradiance(e, n).x, truth, 0.0125 * truth) << sun.x << " " << n.x;
    }
  }
}

TEST(Prefilter, IrradianceLevelIsTheCosineConvolution) {
  // E(n) / pi of the sky max(y, 0) at angle t from +Y: (2/3)((pi - t) cos t + sin t) / pi.
  const EquirectMap m = mapOf(512, 256, [](glm::vec3 d) { return glm::vec3(std::max(d.y, 0.0f)); });
  const Environment env("sky", m, {});
  shading::EnvironmentSampler s = env.sampler();
  const shading::EnvironmentLight e = unrotated(env);
  ASSERT_EQ(e.irradiance, shading::ENVIRONMENT_IRRADIANCE_MAP);
  for (float t : {0.0f, 0.7f, 1.2f, 1.5707963f, 2.0f, 2.9f}) {
    const double truth = 2.0 / 3.0 * ((M_PI - t) * std::cos(t) + std::sin(t)) / M_PI;
    EXPECT_NEAR(s.environmentIrradiance(e, {std::sin(t), std::cos(t), 0.0f}).x, truth, 0.004) << t;
  }
}

TEST(Prefilter, OneBrightTexelLandsAtItsDirection) {
  // One texel at (u, v) = (0.3, 0.6): level 0 is brightest in that direction.
  EquirectMap m(256, 128);
  const int bx = int(0.3f * 256), by = int((1.0f - 0.6f) * 128);
  m.set(bx, by, glm::vec3(1000.0f));
  const Environment env("dot", m, {});
  shading::EnvironmentSampler s = env.sampler();
  const glm::vec3 expected = texelDirection(m, bx, by);
  glm::vec3 best(0.0f);
  float peak = -1.0f;
  for (int y = 0; y < 512; ++y)
    for (int x = 0; x < 1024; ++x) {
      const glm::vec3 d = equirectDirection((float(x) + 0.5f) / 1024.0f, 1.0f - (float(y) + 0.5f) / 512.0f);
      const float c = s.environmentRadiance(unrotated(env), d, 0.0f).x;
      if (c > peak) {
        peak = c;
        best = d;
      }
    }
  EXPECT_LT(std::acos(std::min(glm::dot(best, expected), 1.0f)), 2.0f * float(M_PI) / 256.0f);
}

TEST(Prefilter, FourLookupsAtATimeEqualOneAtATimeBitForBit) {
  // A map with detail at every scale and a bright sun, small enough that every level's
  // rows end in a partial group of four (34 texels with borders); its wide sampled lobes
  // read between two source mips, its narrow ones a single mip.
  const EquirectMap m = mapOf(128, 64, [](glm::vec3 d) {
    const float sun = glm::dot(d, glm::normalize(glm::vec3(0.4f, 0.5f, -0.7f))) > 0.995f ? 5000.0f : 0.0f;
    const float ripple = 0.5f + 0.5f * std::sin(37.0f * d.x + 11.0f * d.y) * std::cos(23.0f * d.z);
    return glm::vec3(ripple + sun, 0.2f + 0.7f * std::max(d.y, 0.0f) + sun, 1.0f - 0.5f * ripple + 0.3f * sun);
  });
  const PrefilteredRadiance four = prefilterRadiance(m, {}, SampledLookups::FourAtATime);
  const PrefilteredRadiance one = prefilterRadiance(m, {}, SampledLookups::OneAtATime);
  ASSERT_EQ(four.levelSize[1] + 2, 34);
  ASSERT_EQ(four.atlas.size(), one.atlas.size());
  std::size_t differ = 0;
  for (std::size_t i = 0; i < four.atlas.size(); ++i)
    differ += std::memcmp(&four.atlas[i], &one.atlas[i], sizeof(float)) != 0;
  EXPECT_EQ(differ, 0u) << "of " << four.atlas.size() << " floats";
  // And the default is the four-lookup path.
  EXPECT_EQ(std::memcmp(prefilterRadiance(m).atlas.data(), four.atlas.data(), four.atlas.size() * sizeof(float)), 0);
}

TEST(Distribution, DensityIntegratesToOneAndMatchesItsSamples) {
  const EquirectMap m =
      mapOf(128, 64, [](glm::vec3 d) { return glm::vec3(std::exp(8.0f * (d.y - 1.0f)) * 50.0f + 0.2f); });
  const EnvironmentDistribution dist(m);
  ASSERT_FALSE(dist.empty());
  double total = 0.0;
  const EquirectMap fine(512, 256);
  for (int y = 0; y < fine.height; ++y)
    for (int x = 0; x < fine.width; ++x)
      total += double(dist.pdf(texelDirection(fine, x, y))) * texelSolidAngle(fine, y);
  EXPECT_NEAR(total, 1.0, 0.02);
  for (float a : {0.1f, 0.5f, 0.93f})
    for (float b : {0.2f, 0.7f}) {
      const EnvironmentDistribution::Sample s = dist.sample({a, b});
      EXPECT_NEAR(glm::length(s.direction), 1.0f, 1e-5f);
      EXPECT_NEAR(s.pdf, dist.pdf(s.direction), 1e-3f * s.pdf);
      EXPECT_GT(s.direction.y, 0.5f);  // drawn where the map is bright: near the zenith
    }
}

TEST(Distribution, UniformMapIsNotSampled) {
  // Nothing above the mean (MIS compensation): the BRDF's sampling does it all.
  EXPECT_TRUE(EnvironmentDistribution(uniformEnvironment()).empty());
}

TEST(Presets, StudioHasSoftPanelsOnAGreyRoom) {
  const EquirectMap m = studioEnvironment();
  EXPECT_EQ(m.width, 512);
  EXPECT_EQ(m.height, 256);
  double mean = 0.0, weight = 0.0;
  float peak = 0.0f;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) {
      mean += double(m.at(x, y).y) * texelSolidAngle(m, y);
      weight += texelSolidAngle(m, y);
      peak = std::max(peak, m.at(x, y).y);
    }
  mean /= weight;
  EXPECT_GT(mean, 0.6);
  EXPECT_LT(mean, 1.6);
  EXPECT_GT(peak, 8.0f);                        // the key panel
  EXPECT_GT(m.at(256, 0).y, m.at(256, 255).y);  // ceiling brighter than floor
  EXPECT_FALSE(environmentPreset("studi").has_value());
}

TEST(LoadEnvironment, CachesPresetsAndRefusesUnknownOnes) {
  EnvironmentSource source;
  source.preset = "uniform";
  EXPECT_EQ(loadEnvironment(source), loadEnvironment(source));
  source.preset = "nope";
  EXPECT_THROW(loadEnvironment(source), Error);
}

}  // namespace
}  // namespace shadelab::environment
