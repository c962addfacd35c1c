// Physical properties of the reflection models: reciprocity, Fresnel limits, the metal
// lobe, highlight size against roughness, and the direction of anisotropy.
#include <shadelab/shading/shading.h>

#include "support/shading_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace shadelab::shading {
namespace {

using namespace test;  // shading_reference.h: the frame, angles, the GGX terms

// A direction in the upper hemisphere with n.l >= 0.05, from a seeded generator.
vec3 randomUpper(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float z = 0.05f + 0.95f * u(rng);
  const float phi = 2.0f * float(kPi) * u(rng);
  const float s = std::sqrt(1.0f - z * z);
  return vec3(s * std::cos(phi), s * std::sin(phi), z);
}

// The BRDF f = evalReflection / (n.l).
vec3 brdf(const SurfaceMaterial& m, vec3 l, vec3 v) { return evalReflection(m, kN, kT, kB, l, v) / dot(kN, l); }

TEST(Reciprocity, PhysicallyBasedModelsAreSymmetricInLAndV) {
  // Physically based models only; phong, blinn-phong (S is not divided by n.l) and
  // kajiya-kay (diffuse sin(t, l)) are not reciprocal in this cosine convention.
  std::vector<SurfaceMaterial> materials;
  SurfaceMaterial m{};
  m.diffuse = vec3(0.7f, 0.5f, 0.3f);
  m.specular = vec3(0.2f, 0.4f, 0.6f);
  m.baseColor = vec3(0.9f, 0.6f, 0.3f);
  m.reflectance = 0.5f;
  m.specularColor = vec3(1.0f);
  m.specularWeight = 1.0f;
  m.model = MODEL_LAMBERT;
  materials.push_back(m);
  m.model = MODEL_BLINN_PHONG_NORMALIZED;
  m.shininess = 20.0f;
  materials.push_back(m);
  m.model = MODEL_COOK_TORRANCE;
  m.metallic = 0.4f;
  m.roughness = 0.5f;
  materials.push_back(m);
  m.anisotropy = 0.6f;
  materials.push_back(m);
  m.anisotropy = -0.8f;
  materials.push_back(m);
  m.model = MODEL_WARD;
  m.alphaX = 0.15f;
  m.alphaY = 0.4f;
  materials.push_back(m);
  m.model = MODEL_ASHIKHMIN_SHIRLEY;
  m.alphaX = 10.0f;
  m.alphaY = 60.0f;
  materials.push_back(m);
  m.model = MODEL_OREN_NAYAR;
  m.roughness = 0.7f;
  materials.push_back(m);
  std::mt19937 rng(12345u);
  for (const SurfaceMaterial& mat : materials) {
    SCOPED_TRACE(modelName(mat.model));
    for (int k = 0; k < 200; ++k) {
      const vec3 l = randomUpper(rng);
      const vec3 v = randomUpper(rng);
      const vec3 a = brdf(mat, l, v);
      const vec3 b = brdf(mat, v, l);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-4f * std::max(a[c], 1e-3f));
    }
  }
}

TEST(Reciprocity, PlainPhongIsNotReciprocalInThisConvention) {
  SurfaceMaterial m{};
  m.model = MODEL_PHONG;
  m.specular = vec3(1.0f);
  m.shininess = 5.0f;
  const vec3 l = inXz(70.0), v = inXz(-20.0);
  // S is symmetric, but f = S / (n.l) is not: the ratio is cos 20 / cos 70.
  EXPECT_NEAR(brdf(m, v, l).x / brdf(m, l, v).x, std::cos(70.0 * kPi / 180.0) / std::cos(20.0 * kPi / 180.0), 1e-4);
}

TEST(Fresnel, SchlickGoesToOneAtGrazingAndF0AtNormal) {
  for (float f0 : {0.0f, 0.04f, 0.5f, 0.95f}) {
    EXPECT_FLOAT_EQ(F_Schlick(vec3(f0), 0.0f).x, 1.0f);
    EXPECT_FLOAT_EQ(F_Schlick(vec3(f0), 1.0f).x, f0);
    EXPECT_NEAR(F_Schlick(vec3(f0), 0.5f).x, f0 + (1.0f - f0) / 32.0f, 1e-6f);
  }
}

TEST(CookTorrance, MetalsArePurelyTheSpecularLobe) {
  SurfaceMaterial m{};
  m.model = MODEL_COOK_TORRANCE;
  m.baseColor = vec3(1.0f, 0.0f, 0.5f);
  m.metallic = 1.0f;
  m.roughness = 0.6f;
  m.reflectance = 0.5f;
  // l at 50 deg, v at -10 deg: h at 20 deg, v.h = cos 30.
  const double alpha = 0.36, NoL = std::cos(50.0 * kPi / 180.0), NoV = std::cos(10.0 * kPi / 180.0);
  const double NoH = std::cos(20.0 * kPi / 180.0), VoH = std::cos(30.0 * kPi / 180.0);
  const double DV = ggxD(NoH, alpha) * smithV(NoL, NoV, alpha);
  const vec3 got = evalReflection(m, kN, kT, kB, inXz(50.0), inXz(-10.0));
  const double base[3] = {1.0, 0.0, 0.5};
  for (int c = 0; c < 3; ++c) {
    const double F = base[c] + (1.0 - base[c]) * std::pow(1.0 - VoH, 5.0);
    EXPECT_NEAR(got[c], F * DV * NoL, 1e-5 * F * DV * NoL) << c;
  }
  // The F0 = 0 channel: only Schlick's grazing term, no diffuse even far from the lobe.
  const vec3 far = evalReflection(m, kN, kT, kB, inXz(80.0), inXz(80.0));
  const double NoL80 = std::cos(80.0 * kPi / 180.0);
  const double expected = std::pow(1.0 - 1.0, 5.0) * ggxD(NoL80, alpha) * smithV(NoL80, NoL80, alpha) * NoL80;
  EXPECT_NEAR(far.y, expected, 1e-7);
}

TEST(CookTorrance, LowRoughnessGivesATinyBrightHighlightHighRoughnessABroadDimOne) {
  SurfaceMaterial m{};
  m.model = MODEL_COOK_TORRANCE;
  m.baseColor = vec3(1.0f);
  m.metallic = 1.0f;  // F = 1: evalReflection = D V (n.l)
  m.reflectance = 0.5f;
  // Peak at the mirror direction l = v = n: D = 1 / (pi alpha^2), V = 1/4.
  m.roughness = 0.05f;
  const double a = 0.0025;
  EXPECT_NEAR(evalReflection(m, kN, kT, kB, kN, kN).x, 1.0 / (4.0 * kPi * a * a), 1e-3 / (4.0 * kPi * a * a));
  // D halves where tan^2(theta_h) = a^2 (sqrt2 - 1) / (1 - sqrt2 a^2); with v = n the light
  // is then at 2 theta_h, about 0.18 deg.
  const double thetaH = std::atan(std::sqrt(a * a * (std::sqrt(2.0) - 1.0) / (1.0 - std::sqrt(2.0) * a * a)));
  const double degL = 2.0 * thetaH * 180.0 / kPi;
  EXPECT_LT(degL, 0.2);
  const vec3 l = inXz(degL);
  const double NoL = std::cos(2.0 * thetaH);
  const double half = evalReflection(m, kN, kT, kB, l, kN).x / (smithV(NoL, 1.0, a) * NoL);
  EXPECT_NEAR(half / (1.0 / (kPi * a * a)), 0.5, 0.03);  // float n.h near 1: 3%
  // Twice that angle: far down the lobe, below 15% of the peak.
  const vec3 l2 = inXz(2.0 * degL);
  EXPECT_LT(evalReflection(m, kN, kT, kB, l2, kN).x, 0.15 * evalReflection(m, kN, kT, kB, kN, kN).x);

  // Roughness 1: D = 1/pi everywhere, the peak is 1 / (4 pi) and 60 deg away the lobe
  // still gives D V (n.l) = (1/pi) (1/3) (1/2), two thirds of the peak.
  m.roughness = 1.0f;
  EXPECT_NEAR(evalReflection(m, kN, kT, kB, kN, kN).x, 1.0 / (4.0 * kPi), 1e-6);
  EXPECT_NEAR(evalReflection(m, kN, kT, kB, inXz(60.0), kN).x, 1.0 / (6.0 * kPi), 1e-6);
}

TEST(CookTorrance, AnisotropyWidensTheLobeAlongT) {
  SurfaceMaterial m{};
  m.model = MODEL_COOK_TORRANCE;
  m.baseColor = vec3(1.0f);
  m.metallic = 1.0f;
  m.roughness = 0.4f;
  m.reflectance = 0.5f;
  m.anisotropy = 0.8f;
  // v = n and l at 30 deg: h tilted 15 deg toward t or toward b.
  const vec3 towardT = inXz(30.0);
  const vec3 towardB(0.0f, towardT.x, towardT.z);
  const float alongT = evalReflection(m, kN, kT, kB, towardT, kN).x;
  const float alongB = evalReflection(m, kN, kT, kB, towardB, kN).x;
  EXPECT_GT(alongT, 2.0f * alongB);
  // KHR_materials_anisotropy: alpha_t = mix(alpha, 1, anisotropy^2), alpha_b = alpha; then
  // D = 1 / (pi at ab ((h.t/at)^2 + (h.b/ab)^2 + (n.h)^2)^2).
  const double alpha = 0.16, at = alpha + (1.0 - alpha) * 0.64, ab = alpha;
  const double th = 15.0 * kPi / 180.0;
  const double sT = std::pow(std::sin(th) / at, 2.0) + std::pow(std::cos(th), 2.0);
  const double sB = std::pow(std::sin(th) / ab, 2.0) + std::pow(std::cos(th), 2.0);
  const double dT = 1.0 / (kPi * at * ab * sT * sT), dB = 1.0 / (kPi * at * ab * sB * sB);
  EXPECT_NEAR(D_GGX_Anisotropic(float(std::cos(th)), float(std::sin(th)), 0.0f, float(at), float(ab)), dT, 1e-5 * dT);
  EXPECT_NEAR(D_GGX_Anisotropic(float(std::cos(th)), 0.0f, float(std::sin(th)), float(at), float(ab)), dB, 1e-5 * dB);
  // Negative anisotropy turns the lobe: wider along b.
  m.anisotropy = -0.8f;
  EXPECT_GT(evalReflection(m, kN, kT, kB, towardB, kN).x, 2.0f * evalReflection(m, kN, kT, kB, towardT, kN).x);
  // Tiny anisotropy agrees with the isotropic path.
  m.anisotropy = 1e-4f;
  const float aniso = evalReflection(m, kN, kT, kB, inXz(40.0), inXz(-5.0)).x;
  m.anisotropy = 0.0f;
  const float iso = evalReflection(m, kN, kT, kB, inXz(40.0), inXz(-5.0)).x;
  EXPECT_NEAR(aniso, iso, 1e-4f * iso);
}

TEST(Ward, AnisotropyFollowsAlphaXAlongT) {
  SurfaceMaterial m{};
  m.model = MODEL_WARD;
  m.specular = vec3(1.0f);
  m.alphaX = 0.4f;
  m.alphaY = 0.1f;
  const vec3 towardT = inXz(30.0);
  const vec3 towardB(0.0f, towardT.x, towardT.z);
  EXPECT_GT(evalReflection(m, kN, kT, kB, towardT, kN).x, 10.0f * evalReflection(m, kN, kT, kB, towardB, kN).x);
}

TEST(GgxDistribution, StaysFiniteAtTheRoughnessFloor) {
  // roughness 0: alpha floors at 1e-4; D at the peak is 1 / (pi 1e-8), not infinity.
  EXPECT_NEAR(D_GGX(1.0f, ggxAlpha(0.0f)), 1.0 / (kPi * 1e-8), 1e-3 / (kPi * 1e-8));
  EXPECT_FLOAT_EQ(ggxAlpha(0.5f), 0.25f);
}

}  // namespace
}  // namespace shadelab::shading
