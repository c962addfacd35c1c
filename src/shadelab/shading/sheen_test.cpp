// KHR_materials_sheen: brdf.glsl's sheen lobe and layering against the extension's formulas
// written out in double precision (tests/support/shading_reference.h), its albedo table
// (shading/sheen.h) against an independent quadrature, and the sheen's environment lobes in
// a uniform environment, where their approximation is exact.
#include <shadelab/shading/shading.h>
#include <shadelab/shading/sheen.h>

#include <support/shading_reference.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace shadelab::shading {
namespace {

using test::inXz;
using test::kB;
using test::kN;
using test::kT;

SurfaceMaterial sheened(glm::vec3 sheenColor, float sheenRoughness) {
  SurfaceMaterial m{};
  m.model = MODEL_COOK_TORRANCE;
  m.baseColor = glm::vec3(0.6f, 0.3f, 0.2f);
  m.metallic = 0.0f;
  m.roughness = 0.6f;
  m.reflectance = 0.5f;
  m.specularColor = glm::vec3(1.0f);
  m.specularWeight = 1.0f;
  m.sheenColor = sheenColor;
  m.sheenRoughness = sheenRoughness;
  return m;
}

TEST(Sheen, LobeMatchesTheExtensionsCharlieDistributionAndVisibility) {
  // From the grazing fibres' peak to normal incidence, sheen roughness at and above the floor.
  for (float r : {0.0f, 0.07f, 0.3f, 0.5f, 0.8f, 1.0f})
    for (double lDeg : {-85.0, -60.0, -20.0, 0.0, 30.0, 70.0, 89.0})
      for (double vDeg : {5.0, 45.0, 75.0, 88.0}) {
        const glm::vec3 l = inXz(lDeg), v = inXz(vDeg);
        const double want = test::sheenBrdfTimesCosine(r, kN, l, v);
        const double got = sheenLobe(r, kN, l, v);
        EXPECT_NEAR(got, want, 2e-4 * want + 1e-7) << "r " << r << " l " << lDeg << " v " << vDeg;
      }
  // Below the horizon: nothing.
  EXPECT_EQ(sheenLobe(0.5f, kN, inXz(100.0), inXz(30.0)), 0.0f);
  EXPECT_EQ(sheenLobe(0.5f, kN, inXz(30.0), inXz(95.0)), 0.0f);
}

TEST(Sheen, AlbedoTableMatchesAnIndependentQuadrature) {
  // The table's own entries (no interpolation) every third node, then lookups between nodes.
  int size = 0;
  const std::vector<float>& table = sheenAlbedoTable(&size);
  ASSERT_EQ(size, kSheenAlbedoTableSize);
  double worst = 0.0;
  for (int j = 0; j < size; j += 3)
    for (int i = 0; i < size; i += 3) {
      const double mu = std::max(double(i) / (size - 1), 1e-4), r = double(j) / (size - 1);
      const double want = test::sheenDirectionalAlbedo(mu, r, 200);
      const double got = table[std::size_t(j * size + i)];
      worst = std::max(worst, std::abs(got - want));
      // Relative where E > 1 (grazing, low roughness: the lobe gains energy there).
      EXPECT_NEAR(got, want, 2e-3 * std::max(want, 1.0)) << "n.v " << mu << " roughness " << r;
    }
  std::printf("[ measured ] sheen albedo table vs quadrature: largest difference %.2e\n", worst);
  for (float r : {0.15f, 0.45f, 0.8f})
    for (float mu : {0.1f, 0.37f, 0.66f, 0.93f})
      EXPECT_NEAR(sheenAlbedo(mu, r), test::sheenDirectionalAlbedo(mu, r, 200), 4e-3) << mu << " " << r;
}

TEST(Sheen, LayeringScalesTheBaseByTheExtensionsAlbedoScaling) {
  // evalCookTorrance with a sheen = sheenColor sheen_brdf (n.l) + base min(1 - max3 E(n.v),
  // 1 - max3 E(n.l)), base the core model (the reference's own cook-torrance and E).
  const glm::vec3 color(0.9f, 0.5f, 0.25f);
  for (float r : {0.25f, 0.8f}) {
    const SurfaceMaterial m = sheened(color, r);
    const test::CookTorranceParameters ct{glm::dvec3(m.baseColor), m.metallic, m.roughness, m.reflectance, 0.0};
    const test::Sheen sheen{glm::dvec3(color), r};
    for (double lDeg : {-80.0, -40.0, 0.0, 50.0, 85.0})
      for (double vDeg : {10.0, 60.0, 84.0}) {
        const glm::vec3 l = inXz(lDeg), v = inXz(vDeg);
        const glm::dvec3 base = test::cookTorranceTimesCosine(ct, kN, kT, kB, l, v);
        const glm::dvec3 want =
            test::sheenLayeredTimesCosine(base, sheen, kN, l, v, test::sheenDirectionalAlbedo(v.z, r, 200),
                                          test::sheenDirectionalAlbedo(l.z, r, 200));
        const glm::vec3 got = evalCookTorrance(m, kN, kT, kB, l, v);
        for (int c = 0; c < 3; ++c)
          EXPECT_NEAR(got[c], want[c], 4e-3 * std::max(base[c], 1e-3) + 2e-4 * want[c] + 1e-6)
              << "r " << r << " l " << lDeg << " v " << vDeg << " channel " << c;
      }
  }
  // Black sheen: the core model, bit for bit.
  const SurfaceMaterial none = sheened(glm::vec3(0.0f), 0.5f);
  SurfaceMaterial core = none;
  core.sheenRoughness = 0.0f;
  EXPECT_EQ(evalCookTorrance(none, kN, kT, kB, inXz(30.0), inXz(50.0)),
            evalCookTorrance(core, kN, kT, kB, inXz(30.0), inXz(50.0)));
  EXPECT_FALSE(hasSheen(none));
  EXPECT_TRUE(hasSheen(sheened(glm::vec3(0.0f, 0.0f, 0.1f), 0.5f)));
}

TEST(Sheen, ClearcoatGoesOverTheSheen) {
  // KHR_materials_sheen: "If clearcoat is active at the same time, clearcoat is layered on top
  // of sheen": mix(sheen_material, coat, clearcoat Fc).
  SurfaceMaterial m = sheened(glm::vec3(0.8f), 0.5f);
  m.clearcoat = 0.7f;
  m.clearcoatRoughness = 0.3f;
  const glm::vec3 l = inXz(-50.0), v = inXz(70.0);
  const test::CookTorranceParameters ct{glm::dvec3(m.baseColor), m.metallic, m.roughness, m.reflectance, 0.0};
  const glm::dvec3 sheenedBase = test::sheenLayeredTimesCosine(
      test::cookTorranceTimesCosine(ct, kN, kT, kB, l, v), test::Sheen{glm::dvec3(0.8), 0.5}, kN, l, v,
      test::sheenDirectionalAlbedo(v.z, 0.5, 200), test::sheenDirectionalAlbedo(l.z, 0.5, 200));
  const glm::dvec3 want = test::clearcoatedTimesCosine(sheenedBase, test::Clearcoat{0.7, 0.3}, kN, l, v);
  const glm::vec3 got = evalCookTorrance(m, kN, kT, kB, l, v);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 3e-3 * want[c]) << c;
}

TEST(Sheen, UniformEnvironmentReflectsTheSheenAlbedoOverTheScaledBase) {
  // Under a uniform environment the sheen lobe reflects sheenColor E(n.v) exactly, and the
  // base is scaled by the extension's simplified 1 - max3(sheenColor) E(n.v).
  const glm::vec3 color(0.3f, 0.9f, 0.6f);
  for (double vDeg : {0.0, 45.0, 80.0}) {
    const glm::vec3 v = inXz(vDeg);
    const SurfaceMaterial m = sheened(color, 0.6f);
    const glm::vec3 base = uniformEnvironmentResponse(sheened(glm::vec3(0.0f), 0.6f), kN, kT, kB, v);
    const double E = test::sheenDirectionalAlbedo(v.z, 0.6, 200);
    const glm::vec3 got = uniformEnvironmentResponse(m, kN, kT, kB, v);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(got[c], double(base[c]) * std::max(1.0 - 0.9 * E, 0.0) + double(color[c]) * E, 3e-3)
          << vDeg << " " << c;
  }
}

}  // namespace
}  // namespace shadelab::shading
