// Known values of every reflection model and light formula in shaders/shading/brdf.glsl,
// against expectations written from each model's closed form (not by calling brdf.glsl).
#include <shadelab/shading/shading.h>

#include "support/shading_reference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace shadelab::shading {
namespace {

using namespace test;  // shading_reference.h: the frame, angles, the GGX terms

vec3 inYz(double deg) { return vec3(0.0f, float(std::sin(rad(deg))), float(std::cos(rad(deg)))); }

SurfaceMaterial material(int model) {
  SurfaceMaterial m{};
  m.model = model;
  m.diffuse = vec3(0.6f, 0.4f, 0.2f);
  m.specular = vec3(0.3f, 0.5f, 0.7f);
  m.shininess = 10.0f;
  m.reflectance = 0.5f;
  m.specularColor = vec3(1.0f);
  m.specularWeight = 1.0f;
  m.alphaX = 0.2f;
  m.alphaY = 0.2f;
  return m;
}

void expectVec(vec3 got, double x, double y, double z, double relTol) {
  EXPECT_NEAR(got.x, x, relTol * std::max(std::abs(x), 1e-6)) << "x";
  EXPECT_NEAR(got.y, y, relTol * std::max(std::abs(y), 1e-6)) << "y";
  EXPECT_NEAR(got.z, z, relTol * std::max(std::abs(z), 1e-6)) << "z";
}

vec3 eval(const SurfaceMaterial& m, vec3 l, vec3 v) { return evalReflection(m, kN, kT, kB, l, v); }

// ---- Phong family ---------------------------------------------------------------------

TEST(PhongFamily, LambertIsDiffuseTimesCosineWithNoSpecular) {
  SurfaceMaterial m = material(MODEL_LAMBERT);
  const vec3 l = inXz(60.0);
  // v at the mirror direction, where phong's specular would be maximal.
  expectVec(eval(m, l, inXz(-60.0)), 0.6 * 0.5, 0.4 * 0.5, 0.2 * 0.5, 1e-5);
}

TEST(PhongFamily, PhongOffMirrorIsCosOfAngleToR) {
  SurfaceMaterial m = material(MODEL_PHONG);
  // R = reflect(-l, n) lies at -60 deg; v at -40 deg is 20 deg from R.
  const double s = std::pow(std::cos(rad(20.0)), 10.0);
  expectVec(eval(m, inXz(60.0), inXz(-40.0)), 0.6 * 0.5 + 0.3 * s, 0.4 * 0.5 + 0.5 * s, 0.2 * 0.5 + 0.7 * s, 1e-5);
}

TEST(PhongFamily, BlinnPhongOffMirrorIsCosOfAngleToH) {
  SurfaceMaterial m = material(MODEL_BLINN_PHONG);
  // l at 60 deg and v at -40 deg: H bisects them at 10 deg.
  const double s = std::pow(std::cos(rad(10.0)), 10.0);
  expectVec(eval(m, inXz(60.0), inXz(-40.0)), 0.6 * 0.5 + 0.3 * s, 0.4 * 0.5 + 0.5 * s, 0.2 * 0.5 + 0.7 * s, 1e-5);
}

TEST(PhongFamily, PhongAndBlinnPhongAgreeAtTheMirrorDirection) {
  const vec3 l = inXz(35.0);
  const vec3 v = inXz(-35.0);
  const double c = std::cos(rad(35.0));
  for (int model : {MODEL_PHONG, MODEL_BLINN_PHONG}) {
    SCOPED_TRACE(modelName(model));
    // R.V = 1 and N.H = 1: S = 1 whatever the exponent.
    expectVec(eval(material(model), l, v), 0.6 * c + 0.3, 0.4 * c + 0.5, 0.2 * c + 0.7, 1e-5);
  }
}

TEST(PhongFamily, NoLightFromBehindEvenWhereRDotVIsPositive) {
  // l 10 deg below the horizon, v at -70 deg: R.V = cos(30 deg) > 0 and N.H > 0, yet the
  // thesis (and DESIGN.md) require S = 0 where N.L <= 0, and there is no diffuse either.
  const vec3 l = inXz(100.0);
  const vec3 v = inXz(-70.0);
  ASSERT_GT(dot(reflect(-l, kN), v), 0.5f);
  ASSERT_GT(dot(normalize(l + v), kN), 0.0f);
  for (int model : {MODEL_LAMBERT, MODEL_PHONG, MODEL_BLINN_PHONG, MODEL_BLINN_PHONG_NORMALIZED}) {
    SCOPED_TRACE(modelName(model));
    expectVec(eval(material(model), l, v), 0.0, 0.0, 0.0, 0.0);
  }
  // Exactly on the horizon too.
  expectVec(eval(material(MODEL_PHONG), kT, inXz(-80.0)), 0.0, 0.0, 0.0, 0.0);
}

TEST(PhongFamily, SpecularIsClampedAtZeroNotNegative) {
  // Retro-reflection: R.V = cos(120 deg) = -0.5; an odd exponent would make S = -0.125.
  SurfaceMaterial m = material(MODEL_PHONG);
  m.shininess = 3.0f;
  expectVec(eval(m, inXz(60.0), inXz(60.0)), 0.6 * 0.5, 0.4 * 0.5, 0.2 * 0.5, 1e-5);
  // Blinn-Phong: v below the surface puts H below the horizon (N.H < 0) while N.L > 0.
  SurfaceMaterial b = material(MODEL_BLINN_PHONG);
  b.shininess = 3.0f;
  const vec3 v = inXz(-170.0);
  ASSERT_LT(dot(normalize(inXz(80.0) + v), kN), 0.0f);
  const double c = std::cos(rad(80.0));
  expectVec(eval(b, inXz(80.0), v), 0.6 * c, 0.4 * c, 0.2 * c, 1e-5);
  // V = -L: no half vector; no NaN.
  expectVec(eval(b, inXz(30.0), -inXz(30.0)), 0.6 * std::cos(rad(30.0)), 0.4 * std::cos(rad(30.0)),
            0.2 * std::cos(rad(30.0)), 1e-5);
}

TEST(PhongFamily, BlinnPhongNormalizedScalesByNPlus8Over8Pi) {
  SurfaceMaterial m = material(MODEL_BLINN_PHONG_NORMALIZED);
  const double norm = (10.0 + 8.0) / (8.0 * kPi);
  const double s = std::pow(std::cos(rad(10.0)), 10.0);
  const double c = 0.5;  // n.l at 60 deg
  expectVec(eval(m, inXz(60.0), inXz(-40.0)), (0.6 / kPi + 0.3 * norm * s) * c, (0.4 / kPi + 0.5 * norm * s) * c,
            (0.2 / kPi + 0.7 * norm * s) * c, 1e-5);
}

TEST(PhongFamily, AmbientReflectsTheAmbientColour) {
  SurfaceMaterial m = material(MODEL_PHONG);
  m.ambient = vec3(0.1f, 0.2f, 0.3f);
  PunctualLight a{};
  a.type = LIGHT_AMBIENT;
  a.radiance = vec3(2.0f, 1.0f, 0.5f);
  expectVec(shadeLight(m, a, vec3(0.0f), kN, kT, kB, kN, 1.0f), 0.2, 0.2, 0.15, 1e-6);
  // cook-torrance reflects what a uniform environment of that radiance does
  // (docs/environment.md), not the ambient colour: a smooth metal seen along n, base_color
  // (F(1) = F0, all of the mirror lobe; 2e-3: the DFG table's integration).
  m.model = MODEL_COOK_TORRANCE;
  m.baseColor = vec3(0.5f, 0.25f, 1.0f);
  m.metallic = 1.0f;
  m.roughness = 0.0f;
  expectVec(shadeLight(m, a, vec3(0.0f), kN, kT, kB, kN, 1.0f), 1.0, 0.25, 0.5, 2e-3);
}

// ---- Lights ---------------------------------------------------------------------------

TEST(Lights, DistanceAttenuationIsOneOverQuadratic) {
  EXPECT_FLOAT_EQ(distanceAttenuation(vec3(1.0f, 0.5f, 0.25f), 2.0f), 1.0f / 3.0f);
  EXPECT_FLOAT_EQ(distanceAttenuation(vec3(1.0f, 0.0f, 0.0f), 100.0f), 1.0f);
  EXPECT_FLOAT_EQ(distanceAttenuation(vec3(0.0f, 0.0f, 1.0f), 4.0f), 1.0f / 16.0f);
}

TEST(Lights, SpotFactorInsideBetweenOutsideAndHardEdge) {
  const float cosInner = std::cos(float(rad(20.0)));
  const float cosOuter = std::cos(float(rad(30.0)));
  EXPECT_FLOAT_EQ(spotFactor(1.0f, cosInner, cosOuter), 1.0f);
  EXPECT_FLOAT_EQ(spotFactor(std::cos(float(rad(19.0))), cosInner, cosOuter), 1.0f);
  const float c25 = std::cos(float(rad(25.0)));
  EXPECT_NEAR(spotFactor(c25, cosInner, cosOuter), (c25 - cosOuter) / (cosInner - cosOuter), 1e-6);
  EXPECT_FLOAT_EQ(spotFactor(std::cos(float(rad(31.0))), cosInner, cosOuter), 0.0f);
  // inner == outer: all or nothing at the cone.
  EXPECT_FLOAT_EQ(spotFactor(std::cos(float(rad(29.9))), cosOuter, cosOuter), 1.0f);
  EXPECT_FLOAT_EQ(spotFactor(cosOuter, cosOuter, cosOuter), 1.0f);
  EXPECT_FLOAT_EQ(spotFactor(std::cos(float(rad(30.1))), cosOuter, cosOuter), 0.0f);
}

TEST(Lights, SampleLightDirectionalPointAndSpot) {
  PunctualLight d{};
  d.type = LIGHT_DIRECTIONAL;
  d.radiance = vec3(1.0f, 2.0f, 3.0f);
  d.direction = vec3(0.0f, -1.0f, 0.0f);
  LightSample s = sampleLight(d, vec3(5.0f, 0.0f, 0.0f));
  expectVec(s.l, 0.0, 1.0, 0.0, 0.0);
  expectVec(s.radiance, 1.0, 2.0, 3.0, 0.0);

  PunctualLight p{};
  p.type = LIGHT_POINT;
  p.radiance = vec3(3.0f);
  p.position = vec3(0.0f, 0.0f, 2.0f);
  p.attenuation = vec3(1.0f, 0.5f, 0.25f);
  s = sampleLight(p, vec3(0.0f));
  expectVec(s.l, 0.0, 0.0, 1.0, 1e-6);
  EXPECT_FLOAT_EQ(s.distance, 2.0f);
  expectVec(s.radiance, 1.0, 1.0, 1.0, 1e-6);  // 3 / (1 + 1 + 1)

  PunctualLight sp = p;
  sp.type = LIGHT_SPOT;
  sp.direction = vec3(0.0f, 0.0f, -1.0f);
  sp.cosInner = std::cos(float(rad(10.0)));
  sp.cosOuter = std::cos(float(rad(20.0)));
  expectVec(sampleLight(sp, vec3(0.0f)).radiance, 1.0, 1.0, 1.0, 1e-6);  // on the axis
  // 2 * tan(30 deg) off axis: 30 deg from the spot direction, outside the cone.
  const vec3 off(2.0f * std::tan(float(rad(30.0))), 0.0f, 0.0f);
  expectVec(sampleLight(sp, off).radiance, 0.0, 0.0, 0.0, 0.0);
  // 15 deg: half-way through the smooth edge (in cosines).
  const vec3 mid(2.0f * std::tan(float(rad(15.0))), 0.0f, 0.0f);
  const double d15 = 2.0 / std::cos(rad(15.0));
  const double k = (std::cos(rad(15.0)) - std::cos(rad(20.0))) / (std::cos(rad(10.0)) - std::cos(rad(20.0))) * 3.0 /
                   (1.0 + 0.5 * d15 + 0.25 * d15 * d15);
  expectVec(sampleLight(sp, mid).radiance, k, k, k, 1e-5);
}

TEST(Lights, ShadeLightMultipliesReflectionRadianceAndVisibility) {
  SurfaceMaterial m = material(MODEL_LAMBERT);
  PunctualLight p{};
  p.type = LIGHT_POINT;
  p.radiance = vec3(4.0f);
  p.position = vec3(0.0f, 0.0f, 2.0f);
  p.attenuation = vec3(0.0f, 0.0f, 1.0f);
  // n.l = 1, attenuation 1/4, visibility 0.5.
  expectVec(shadeLight(m, p, vec3(0.0f), kN, kT, kB, kN, 0.5f), 0.6 * 0.5, 0.4 * 0.5, 0.2 * 0.5, 1e-6);
}

// ---- Physically based models -----------------------------------------------------------

TEST(CookTorrance, MatchesTheRevisedGltfAppendixBAtEveryMetallic) {
  // glTF 2.0 Appendix B.3.5 as revised in 2024: mix(dielectric_brdf, metal_brdf, metallic),
  // against shading_reference.h's double-precision composition of the specification's terms.
  // Half-metallic surfaces are where the pre-2024 form (diffuse weighted by 1 - F with the
  // metal-blended F0) differed most.
  struct Directions {
    vec3 l, v;
  };
  const Directions directions[] = {
      {inXz(60.0), kN},           // h at 30 deg
      {inXz(30.0), inXz(-45.0)},  // off the mirror direction
      {inYz(70.0), inXz(20.0)},   // out of the plane
      {inXz(80.0), inXz(-85.0)},  // grazing, near the mirror direction: v.h small
  };
  const glm::dvec3 bases[] = {{0.8, 0.2, 0.1}, {1.0, 0.766, 0.336}, {0.05, 0.5, 0.95}};
  for (double metallic : {0.0, 0.3, 0.7, 1.0})
    for (double roughness : {0.2, 0.5, 1.0})
      for (const glm::dvec3& base : bases)
        for (const Directions& d : directions) {
          SurfaceMaterial m = material(MODEL_COOK_TORRANCE);
          m.baseColor = vec3(base);
          m.metallic = float(metallic);
          m.roughness = float(roughness);
          const glm::dvec3 n(kN), l(d.l), v(d.v);
          const glm::dvec3 want = gltfMetallicRoughnessBrdf(base, metallic, roughness, n, l, v) * glm::dot(n, l);
          SCOPED_TRACE("metallic " + std::to_string(metallic) + ", roughness " + std::to_string(roughness) +
                       ", base (" + std::to_string(base.x) + ", " + std::to_string(base.y) + ", " +
                       std::to_string(base.z) + "), l (" + std::to_string(l.x) + ", " + std::to_string(l.y) + ", " +
                       std::to_string(l.z) + "), v (" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " +
                       std::to_string(v.z) + ")");
          expectVec(eval(m, d.l, d.v), want.x, want.y, want.z, 2e-5);
        }
}

TEST(CookTorrance, MatchesKhrMaterialsSpecularAndIor) {
  // KHR_materials_specular's fresnel_mix(f0_color, ior, weight, base, layer) with
  // KHR_materials_ior's F0, against shading_reference.h's double-precision composition. The
  // IOR enters as specularColor = f0_color F0(ior) / 0.04 (the importer's mapping, with the
  // default reflectance 0.5: F0 0.04), so that brdf.glsl's min(0.04 specularColor, 1) is the
  // specification's min(F0(ior) f0_color, 1). Cases: a tinted colour (max_value picks the
  // largest channel for the diffuse weight), a colour clamped at F0 1, ior 0 (F0 1), weight 0
  // (no dielectric specular: a pure diffuse), and the metal, which neither changes.
  struct Case {
    double ior;
    glm::dvec3 f0Color;
    double weight;
  };
  const Case cases[] = {{1.5, {1.0, 0.5, 0.25}, 1.0},
                        {1.33, {1.0, 1.0, 1.0}, 0.5},
                        {2.0, {2.0, 0.2, 9.5}, 0.8},
                        {0.0, {0.3, 0.6, 0.9}, 1.0},
                        {1.5, {1.0, 1.0, 1.0}, 0.0}};
  const vec3 ls[] = {inXz(60.0), inYz(70.0), inXz(80.0)};
  const vec3 vs[] = {kN, inXz(20.0), inXz(-85.0)};
  const glm::dvec3 base(0.8, 0.5, 0.2);
  for (const Case& c : cases)
    for (double metallic : {0.0, 0.4, 1.0})
      for (std::size_t k = 0; k < 3; ++k) {
        SurfaceMaterial m = material(MODEL_COOK_TORRANCE);
        m.baseColor = vec3(base);
        m.metallic = float(metallic);
        m.roughness = 0.45f;
        m.specularColor = vec3(c.f0Color * (iorF0(c.ior) / 0.04));
        m.specularWeight = float(c.weight);
        const glm::dvec3 n(kN), l(ls[k]), v(vs[k]);
        const glm::dvec3 want =
            gltfSpecularBrdf(base, metallic, 0.45, iorF0(c.ior), c.f0Color, c.weight, n, l, v) * glm::dot(n, l);
        SCOPED_TRACE("ior " + std::to_string(c.ior) + ", weight " + std::to_string(c.weight) + ", metallic " +
                     std::to_string(metallic) + ", directions " + std::to_string(k));
        expectVec(eval(m, ls[k], vs[k]), want.x, want.y, want.z, 2e-5);
      }
}

TEST(CookTorrance, HalfMetallicDiffuseIsWeightedByTheDielectricFresnel) {
  // The revised BRDF is linear in the base colour (the pre-2024 one was not: its diffuse
  // weight 1 - F used the base-coloured F0). Its slope at metallic 0.5, v = n, l at 60 deg,
  // is the diffuse (1 - 0.5)(1 - F_Schlick(0.04, v.h)) / pi plus the metal lobe's
  // 0.5 (1 - (1 - v.h)^5) D V, written out here by hand.
  SurfaceMaterial m = material(MODEL_COOK_TORRANCE);
  m.metallic = 0.5f;
  m.roughness = 0.5f;
  m.baseColor = vec3(0.5f);
  const vec3 a = eval(m, inXz(60.0), kN);
  m.baseColor = vec3(1.0f);
  const vec3 b = eval(m, inXz(60.0), kN);
  const double VoH = std::cos(rad(30.0)), NoL = 0.5;
  const double schlick = std::pow(1.0 - VoH, 5.0);
  const double DV = ggxD(VoH, 0.25) * smithV(NoL, 1.0, 0.25);
  const double diffuseSlope = 0.5 * (1.0 - (0.04 + 0.96 * schlick)) / kPi;
  const double slope = (diffuseSlope + 0.5 * (1.0 - schlick) * DV) * NoL;
  EXPECT_NEAR((b.x - a.x) / 0.5, slope, 1e-5 * slope);
}

TEST(CookTorrance, ReflectanceSetsDielectricF0) {
  // At normal incidence F = F0 = 0.16 reflectance^2 for a black dielectric.
  SurfaceMaterial m = material(MODEL_COOK_TORRANCE);
  m.baseColor = vec3(0.0f);
  m.metallic = 0.0f;
  m.roughness = 0.5f;
  m.reflectance = 0.8f;
  const double peak = 0.16 * 0.64 * ggxD(1.0, 0.25) * smithV(1.0, 1.0, 0.25);
  expectVec(eval(m, kN, kN), peak, peak, peak, 1e-5);
}

TEST(CookTorrance, EnergyCompensationScalesTheSpecularLobeByOnePlusF0TimesIt) {
  SurfaceMaterial m = material(MODEL_COOK_TORRANCE);
  m.baseColor = vec3(1.0f, 0.5f, 0.0f);
  m.metallic = 1.0f;
  m.roughness = 0.7f;
  const vec3 off = eval(m, inXz(40.0), inXz(-10.0));
  m.energyCompensation = 0.5f;
  const vec3 on = eval(m, inXz(40.0), inXz(-10.0));
  EXPECT_NEAR(on.x / off.x, 1.5, 1e-5);
  EXPECT_NEAR(on.y / off.y, 1.25, 1e-5);
  EXPECT_NEAR(on.z / off.z, 1.0, 1e-5);
}

TEST(CookTorrance, NothingBelowTheHorizon) {
  SurfaceMaterial m = material(MODEL_COOK_TORRANCE);
  m.roughness = 0.5f;
  expectVec(eval(m, inXz(95.0), kN), 0.0, 0.0, 0.0, 0.0);
  expectVec(eval(m, kN, inXz(95.0)), 0.0, 0.0, 0.0, 0.0);
}

TEST(Ward, OriginalFormAtThePeakAndTiltedAlongTAndB) {
  SurfaceMaterial m = material(MODEL_WARD);
  m.alphaX = 0.2f;
  m.alphaY = 0.4f;
  // l = v = n: theta_h = 0, exp() = 1, sqrt(cos cos) = 1.
  const double peak = 1.0 / (4.0 * kPi * 0.2 * 0.4);
  expectVec(eval(m, kN, kN), 0.6 / kPi + 0.3 * peak, 0.4 / kPi + 0.5 * peak, 0.2 / kPi + 0.7 * peak, 1e-5);
  // l at 50 deg, v at -10 deg: h at 20 deg; phi_h = 0 in the xz-plane (along t, alpha_x),
  // 90 deg in the yz-plane (along b, alpha_y).
  const double cosL = std::cos(rad(50.0)), cosV = std::cos(rad(10.0)), tan2 = std::pow(std::tan(rad(20.0)), 2.0);
  for (int axis = 0; axis < 2; ++axis) {
    const double a = axis == 0 ? 0.2 : 0.4;
    const double s = std::exp(-tan2 / (a * a)) / (4.0 * kPi * 0.2 * 0.4 * std::sqrt(cosL * cosV));
    const vec3 l = axis == 0 ? inXz(50.0) : inYz(50.0);
    const vec3 v = axis == 0 ? inXz(-10.0) : inYz(-10.0);
    expectVec(eval(m, l, v), (0.6 / kPi + 0.3 * s) * cosL, (0.4 / kPi + 0.5 * s) * cosL, (0.2 / kPi + 0.7 * s) * cosL,
              1e-4);
  }
}

TEST(AshikhminShirley, PaperFormulaAtThePeakAndOffIt) {
  SurfaceMaterial m = material(MODEL_ASHIKHMIN_SHIRLEY);
  m.alphaX = 20.0f;  // nu along t
  m.alphaY = 80.0f;  // nv along b
  const double rd[3] = {0.6, 0.4, 0.2}, rs[3] = {0.3, 0.5, 0.7};
  auto expected = [&](int c, double NoL, double NoV, double NoH, double VoH, double exponent) {
    const double F = rs[c] + (1.0 - rs[c]) * std::pow(1.0 - VoH, 5.0);
    const double spec = std::sqrt(21.0 * 81.0) / (8.0 * kPi) * std::pow(NoH, exponent) / (VoH * std::max(NoL, NoV)) * F;
    const double diff = 28.0 * rd[c] / (23.0 * kPi) * (1.0 - rs[c]) * (1.0 - std::pow(1.0 - NoL / 2.0, 5.0)) *
                        (1.0 - std::pow(1.0 - NoV / 2.0, 5.0));
    return (diff + spec) * NoL;
  };
  vec3 got = eval(m, kN, kN);
  EXPECT_NEAR(got.x, expected(0, 1, 1, 1, 1, 0), 1e-4 * got.x);
  EXPECT_NEAR(got.z, expected(2, 1, 1, 1, 1, 0), 1e-4 * got.z);
  // h at 20 deg toward t: the exponent is nu; toward b: nv. v.h = cos 30.
  const double NoL = std::cos(rad(50.0)), NoV = std::cos(rad(10.0)), NoH = std::cos(rad(20.0)),
               VoH = std::cos(rad(30.0));
  got = eval(m, inXz(50.0), inXz(-10.0));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expected(c, NoL, NoV, NoH, VoH, 20.0), 1e-4 * got[c]);
  got = eval(m, inYz(50.0), inYz(-10.0));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expected(c, NoL, NoV, NoH, VoH, 80.0), 1e-4 * got[c]);
}

TEST(KajiyaKay, HighlightOnTheMirrorConeNotAtRetroReflection) {
  SurfaceMaterial m = material(MODEL_KAJIYA_KAY);
  // Strand along t = +X; l makes 60 deg with t (t.l = 1/2, sin = sqrt(3)/2).
  const vec3 l = inXz(30.0);
  const double sinTL = std::sin(rad(60.0));
  // v on the mirror cone (t.v = -t.l): cos of the angle to the cone is 1.
  expectVec(eval(m, l, inXz(-30.0)), 0.6 * sinTL + 0.3, 0.4 * sinTL + 0.5, 0.2 * sinTL + 0.7, 1e-5);
  // v = l (retro-reflection): sin sin - t.l t.v = 3/4 - 1/4 = 1/2.
  const double s = std::pow(0.5, 10.0);
  expectVec(eval(m, l, l), 0.6 * sinTL + 0.3 * s, 0.4 * sinTL + 0.5 * s, 0.2 * sinTL + 0.7 * s, 1e-5);
  // Behind the surface: nothing.
  expectVec(eval(m, inXz(100.0), inXz(-30.0)), 0.0, 0.0, 0.0, 0.0);
}

TEST(OrenNayar, QualitativeModelValues) {
  SurfaceMaterial m = material(MODEL_OREN_NAYAR);
  // sigma = 0 is Lambert: rho / pi cos.
  m.roughness = 0.0f;
  expectVec(eval(m, inXz(60.0), inXz(-30.0)), 0.6 / kPi * 0.5, 0.4 / kPi * 0.5, 0.2 / kPi * 0.5, 1e-5);
  m.roughness = 0.5f;
  const double s2 = 0.25, A = 1.0 - 0.5 * s2 / (s2 + 0.33), B = 0.45 * s2 / (s2 + 0.09);
  // Same azimuth: cos(phi_i - phi_o) = 1, alpha = 60 deg, beta = 30 deg.
  const double same = (A + B * std::sin(rad(60.0)) * std::tan(rad(30.0))) / kPi * 0.5;
  expectVec(eval(m, inXz(60.0), inXz(30.0)), 0.6 * same, 0.4 * same, 0.2 * same, 1e-5);
  // Opposite azimuths: max(0, cos(pi)) = 0, only A remains.
  const double opposite = A / kPi * 0.5;
  expectVec(eval(m, inXz(60.0), inXz(-30.0)), 0.6 * opposite, 0.4 * opposite, 0.2 * opposite, 1e-5);
}

TEST(Models, NamesRoundTrip) {
  for (int i = 0; i < kModelCount; ++i) EXPECT_EQ(parseModel(modelName(i)), i);
  EXPECT_EQ(parseModel("cook-torrance"), MODEL_COOK_TORRANCE);
  EXPECT_FALSE(parseModel("phong-ish").has_value());
  EXPECT_EQ(modelName(kModelCount), "unknown");
}

}  // namespace
}  // namespace shadelab::shading
