// The split-sum DFG table against closed forms and an independent double-precision
// quadrature, and the lobes of shaders/shading/environment.glsl in a uniform environment
// (the ambient light of the physically based models) against the models' own directional
// albedo, where the approximation is exact.
#include <shadelab/shading/albedo.h>
#include <shadelab/shading/dfg.h>
#include <shadelab/shading/energy.h>
#include <shadelab/shading/shading.h>

#include <support/shading_reference.h>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>

namespace shadelab::shading {
namespace {

using test::kPi;

// C(mu) = 1/pi integral of (1 - (1 - v.h)^5) (n.l) dl by a midpoint rule in double.
double diffuseFresnelReference(double mu) {
  const int n = 400;
  const double sv = std::sqrt(1.0 - mu * mu);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double theta = (i + 0.5) / n * kPi / 2.0;
    for (int j = 0; j < 2 * n; ++j) {
      const double phi = (j + 0.5) / (2 * n) * 2.0 * kPi;
      const double lx = std::sin(theta) * std::cos(phi), ly = std::sin(theta) * std::sin(phi), lz = std::cos(theta);
      const double hx = lx + sv, hy = ly, hz = lz + mu, len = std::sqrt(hx * hx + hy * hy + hz * hz);
      const double VoH = (sv * hx + mu * hz) / len;
      sum += (1.0 - std::pow(1.0 - VoH, 5.0)) * lz * std::sin(theta);
    }
  }
  return sum * (kPi / 2.0 / n) * (2.0 * kPi / (2 * n)) / kPi;
}

TEST(Dfg, RoughnessOneSumsToTheClosedFormAlbedo) {
  // A + B = E_ss, which at alpha = 1 is 1 - mu ln(1 + 1/mu) (energy_test.cpp).
  for (double mu : {0.2, 0.5, 0.8, 1.0}) {
    const vec3 d = dfgTerms(float(mu), 1.0f);
    EXPECT_NEAR(d.x + d.y, 1.0 - mu * std::log(1.0 + 1.0 / mu), 2e-3) << mu;
  }
}

TEST(Dfg, MirrorAtNormalIncidenceReflectsF0) {
  // roughness 0: l = r, v.h = 1, so Fc = 0: A = 1 (the lobe's albedo), B = 0.
  const vec3 d = dfgTerms(1.0f, 0.0f);
  EXPECT_NEAR(d.x, 1.0f, 1e-3f);
  EXPECT_NEAR(d.y, 0.0f, 1e-4f);
}

TEST(Dfg, SumMatchesTheAlbedoTable) {
  for (float r : {0.1f, 0.35f, 0.6f, 0.9f})
    for (float mu : {0.15f, 0.4f, 0.75f, 1.0f}) {
      const vec3 d = dfgTerms(mu, r);
      EXPECT_NEAR(d.x + d.y, ggxSpecularAlbedo(mu, r), 3e-3f) << mu << " " << r;
    }
}

TEST(Dfg, DiffuseFresnelMatchesAQuadrature) {
  for (double mu : {0.1, 0.4, 0.7, 1.0})
    EXPECT_NEAR(dfgTerms(float(mu), 0.5f).z, diffuseFresnelReference(mu), 2e-3) << mu;
}

TEST(Dfg, TableLayoutIsNoVFastest) {
  int size = 0;
  const std::vector<float>& t = dfgTable(&size);
  ASSERT_EQ(size, kDfgTableSize);
  ASSERT_EQ(t.size(), std::size_t(3 * size * size));
  for (int j = 0; j < size; j += 7)
    for (int i = 1; i < size; i += 5) {
      const vec3 d = dfgTerms(float(i) / float(size - 1), float(j) / float(size - 1));
      const std::size_t k = std::size_t(3 * (j * size + i));
      EXPECT_FLOAT_EQ(d.x, t[k]);
      EXPECT_FLOAT_EQ(d.z, t[k + 2]);
    }
}

SurfaceMaterial cookTorrance(vec3 base, float metallic, float roughness) {
  SurfaceMaterial m{};
  m.model = MODEL_COOK_TORRANCE;
  m.baseColor = base;
  m.metallic = metallic;
  m.roughness = roughness;
  m.reflectance = 0.5f;
  m.specularColor = vec3(1.0f);
  m.specularWeight = 1.0f;
  return m;
}

// The frame of directionalAlbedo: n = +Z, t = +X, b = +Y.
vec3 uniformResponse(const SurfaceMaterial& m, vec3 v) {
  return uniformEnvironmentResponse(m, vec3(0, 0, 1), vec3(1, 0, 0), vec3(0, 1, 0), v);
}

// The centroid of the GGX lobe D V (n.l) seen from v (n = +z): the mean of l weighted by
// it, a midpoint rule over the hemisphere in double.
glm::dvec3 ggxLobeCentroid(glm::dvec3 v, double alpha) {
  const int n = 500;
  glm::dvec3 sum(0.0);
  for (int i = 0; i < n; ++i) {
    const double theta = (i + 0.5) / n * kPi / 2.0;
    for (int j = 0; j < 2 * n; ++j) {
      const double phi = (j + 0.5) / (2 * n) * 2.0 * kPi;
      const glm::dvec3 l(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      const glm::dvec3 h = glm::normalize(l + v);
      sum += l * (test::ggxD(h.z, alpha) * test::smithV(l.z, v.z, alpha) * l.z * std::sin(theta));
    }
  }
  return glm::normalize(sum);
}

TEST(EnvironmentLobes, DominantDirectionPointsAtTheLobesCentroid) {
  // The lookup direction leans from the mirror direction toward n as far as the lobe's
  // centroid does: within 0.12 alpha of it (0.09 at most here; a lean of alpha misses it by
  // 0.48 alpha at roughness 0.3 and 45 degrees, Filament's alpha^2 by 0.74 alpha at 0.5
  // and 60 degrees).
  const vec3 n(0, 0, 1);
  for (float roughness : {0.3f, 0.5f, 0.7f})
    for (double deg : {25.0, 45.0, 60.0}) {
      const vec3 v = test::inXz(deg);
      const double alpha = double(roughness) * double(roughness);
      const glm::dvec3 expected = ggxLobeCentroid(glm::dvec3(v), alpha);
      const glm::dvec3 got(dominantDirection(n, reflect(-v, n), roughness));
      EXPECT_LT(std::acos(std::min(glm::dot(expected, got), 1.0)), 0.12 * alpha) << roughness << " " << deg;
    }
}

TEST(UniformEnvironment, CookTorranceMatchesItsDirectionalAlbedo) {
  // The split sum is exact in a uniform environment: the lobes' weights are the albedo.
  for (const SurfaceMaterial& m :
       {cookTorrance(vec3(0.8f, 0.3f, 0.1f), 0.0f, 0.4f), cookTorrance(vec3(0.95f, 0.64f, 0.54f), 1.0f, 0.5f),
        cookTorrance(vec3(0.5f), 0.5f, 0.8f)})
    for (double deg : {0.0, 40.0, 70.0}) {
      const vec3 v = test::inXz(deg);
      const vec3 expected = directionalAlbedo(m, v, 1 << 16);
      const vec3 got = uniformResponse(m, v);
      EXPECT_NEAR(got.x, expected.x, 0.01f) << deg;
      EXPECT_NEAR(got.y, expected.y, 0.01f) << deg;
    }
}

TEST(UniformEnvironment, KhrSpecularColourAndWeightMatchTheDirectionalAlbedo) {
  // KHR_materials_specular scales the dielectric's lobe by its weight and tints its F0; the
  // diffuse keeps 1 - weight max_c F: the lobes' weights are still the albedo.
  for (float metallic : {0.0f, 0.4f}) {
    SurfaceMaterial m = cookTorrance(vec3(0.7f, 0.5f, 0.3f), metallic, 0.45f);
    m.specularColor = vec3(4.0f, 2.0f, 1.0f);
    m.specularWeight = 0.6f;
    for (double deg : {0.0, 40.0, 70.0}) {
      const vec3 v = test::inXz(deg);
      const vec3 expected = directionalAlbedo(m, v, 1 << 16);
      const vec3 got = uniformResponse(m, v);
      EXPECT_NEAR(got.x, expected.x, 0.01f) << metallic << " " << deg;
      EXPECT_NEAR(got.y, expected.y, 0.01f) << metallic << " " << deg;
      EXPECT_NEAR(got.z, expected.z, 0.01f) << metallic << " " << deg;
    }
  }
}

TEST(UniformEnvironment, WhiteRoughMetalWithCompensationReflectsEverything) {
  // Fdez-Aguera's F_avg = 1 for F0 = 1: single plus multiple scattering is exactly 1.
  SurfaceMaterial m = cookTorrance(vec3(1.0f), 1.0f, 1.0f);
  for (double deg : {0.0, 45.0, 75.0}) {
    m.energyCompensation = ggxEnergyCompensation(float(std::cos(test::rad(deg))), m.roughness);
    EXPECT_NEAR(uniformResponse(m, test::inXz(deg)).x, 1.0f, 1e-4f) << deg;
  }
}

TEST(UniformEnvironment, OrenNayarAndLambertAreExact) {
  SurfaceMaterial m{};
  m.model = MODEL_OREN_NAYAR;
  m.diffuse = vec3(0.6f);
  m.roughness = 0.5f;
  for (double deg : {0.0, 30.0, 60.0, 80.0})
    EXPECT_NEAR(uniformResponse(m, test::inXz(deg)).x, directionalAlbedo(m, test::inXz(deg), 1 << 16).x, 2e-3f) << deg;
  m.model = MODEL_LAMBERT;
  EXPECT_FLOAT_EQ(uniformResponse(m, test::inXz(30.0)).x, 0.6f);  // f / pi: 1 for a white one
}

TEST(UniformEnvironment, AmbientLightFollowsThePhongFamilyRule) {
  // Phong family: the ambient colour; physically based: the uniform environment.
  SurfaceMaterial m{};
  m.model = MODEL_PHONG;
  m.ambient = vec3(0.2f, 0.3f, 0.4f);
  m.diffuse = vec3(0.9f);
  PunctualLight ambient{};
  ambient.type = LIGHT_AMBIENT;
  ambient.radiance = vec3(2.0f);
  const vec3 n(0, 0, 1), t(1, 0, 0), b(0, 1, 0), v = test::inXz(20.0);
  EXPECT_FLOAT_EQ(shadeLight(m, ambient, vec3(0.0f), n, t, b, v, 1.0f).z, 0.8f);
  const SurfaceMaterial gold = cookTorrance(vec3(1.0f, 0.78f, 0.34f), 1.0f, 0.3f);
  const vec3 c = shadeLight(gold, ambient, vec3(0.0f), n, t, b, v, 1.0f);
  EXPECT_NEAR(c.x, 2.0f * uniformResponse(gold, v).x, 1e-6f);
  EXPECT_GT(c.x, 1.5f);  // a metal reflects most of it
}

}  // namespace
}  // namespace shadelab::shading
