// Materials beyond Phong on real renders, each test on both backends (the parameter): the
// models' renders match their formulas written out in double precision from the papers
// (tests/support/shading_reference.h, not brdf.glsl's code) on the exact sphere, anisotropy
// stretches and turns the highlight as its tangent says, roughness widens and dims it.
#include "support/render_support.h"
#include "support/shading_reference.h"

#include <shadelab/core/color.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/shading/shading.h>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace shadelab {
namespace {

using render::BackendKind;

// An orthographic view of a finely tessellated unit sphere from +z, 2.5 units tall.
scene::Scene orthoSphere(const scene::Material& m, int size = 128) {
  scene::Scene s;
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {0.0f, 0.0f, 5.0f};
  s.camera.height = 2.5f;
  scene::Light sun;
  sun.type = shading::LIGHT_DIRECTIONAL;
  sun.direction = glm::normalize(glm::vec3(-0.5f, -0.4f, -1.0f));
  sun.intensity = 2.0f;
  scene::Light ambient;
  ambient.type = shading::LIGHT_AMBIENT;
  ambient.intensity = 0.05f;
  s.lights = {ambient, sun};
  s.materials["m"] = m;
  scene::Object o;
  scene::PrimitiveSpec p;
  p.primitive = "uv-sphere";
  p.stacks = 256;
  p.slices = 512;
  o.mesh = p;
  o.material.assign(1, 'm');  // (GCC 12 -Wrestrict false positive on = "m")
  s.objects = {o};
  s.render.width = s.render.height = size;
  s.render.shading = scene::Shading::Phong;
  return s;
}

// The pixel centre's orthographic ray hits the exact unit sphere at p (n = p); the exact
// tangent runs around the y axis (geometry::uvSphere's convention: u grows with the angle
// phi of (sin phi, 0, cos phi)), turned about n by the material's anisotropy_rotation.
struct ExactSphere {
  float fraction = 0.0f;  // of interior pixels within 2/255
  int interior = 0;
};

// An albedo f(n.v, roughness) at n.v, interpolated linearly between 257 evenly spaced n.v
// (integrated once per function and roughness: the albedos are smooth in n.v, the
// interpolation's error far below the comparison's 2/255).
double albedoInNoV(double (*f)(double, double), double NoV, double roughness) {
  static std::map<std::pair<double (*)(double, double), double>, std::vector<double>> tables;
  std::vector<double>& table = tables[{f, roughness}];
  constexpr int kSteps = 256;
  if (table.empty())
    for (int i = 0; i <= kSteps; ++i) table.push_back(f(std::max(double(i) / kSteps, 1e-4), roughness));
  const double x = std::clamp(NoV, 0.0, 1.0) * kSteps;
  const int i = std::min(int(x), kSteps - 1);
  return table[std::size_t(i)] + (table[std::size_t(i + 1)] - table[std::size_t(i)]) * (x - i);
}

// test::ggxDirectionalAlbedo at n.v (albedoInNoV).
double directionalAlbedo(double NoV, double roughness) {
  return albedoInNoV([](double mu, double r) { return test::ggxDirectionalAlbedo(mu, r); }, NoV, roughness);
}

// The material's f(l, v) (n.l), from shading_reference.h's double-precision formulas.
glm::dvec3 referenceTimesCosine(const scene::Material& m, glm::dvec3 n, glm::dvec3 t, glm::dvec3 b, glm::dvec3 l,
                                glm::dvec3 v) {
  switch (m.model) {
    case shading::MODEL_COOK_TORRANCE: {
      const test::CookTorranceParameters ct{glm::dvec3(m.baseColor), m.metallic, m.roughness, m.reflectance,
                                            m.anisotropy};
      // Filament's compensation 1 / E_ss(n.v) - 1, E_ss integrated here (the backends use a
      // 32 x 32 table of it, shading/energy.h).
      const double k = m.energyCompensation ? 1.0 / directionalAlbedo(glm::dot(n, v), m.roughness) - 1.0 : 0.0;
      return test::cookTorranceTimesCosine(ct, n, t, b, l, v, k);
    }
    case shading::MODEL_WARD:
      return test::wardTimesCosine(glm::dvec3(m.diffuse), glm::dvec3(m.specular), m.alphaX, m.alphaY, n, t, b, l, v);
    case shading::MODEL_OREN_NAYAR: return test::orenNayarTimesCosine(glm::dvec3(m.diffuse), m.roughness, n, l, v);
    default: ADD_FAILURE() << "no reference for model " << m.model; return glm::dvec3(0.0);
  }
}

// `reference`: the linear colour at the sphere's point p (normal p, v = +z), an independent
// evaluation for what referenceTimesCosine does not cover; without one, referenceTimesCosine
// under every light.
ExactSphere compareWithExactSphere(const scene::Scene& s, const Image& encoded,
                                   const std::function<glm::vec3(glm::vec3)>& reference = {}) {
  const scene::Material& mat = s.materials.at("m");
  const int w = s.render.width, h = s.render.height;
  const double rotation = glm::radians(double(mat.anisotropyRotation));
  int within = 0, interior = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double wx = ((x + 0.5) / w * 2.0 - 1.0) * 1.25;
      const double wy = (1.0 - (y + 0.5) / h * 2.0) * 1.25;
      const double r2 = wx * wx + wy * wy;
      if (r2 > 0.9 * 0.9) continue;  // interior: away from the silhouette band
      const glm::dvec3 n(wx, wy, std::sqrt(1.0 - r2));
      const glm::dvec3 t0 = glm::normalize(glm::dvec3(n.z, 0.0, -n.x)), b0 = glm::cross(n, t0);
      const glm::dvec3 t = t0 * std::cos(rotation) + b0 * std::sin(rotation);
      const glm::dvec3 b = b0 * std::cos(rotation) - t0 * std::sin(rotation);
      const glm::dvec3 v(0.0, 0.0, 1.0);
      glm::dvec3 c(mat.emissive);
      for (const scene::Light& light : reference ? std::vector<scene::Light>{} : s.lights) {
        const glm::dvec3 radiance = glm::dvec3(light.color) * double(light.intensity);
        if (light.type == shading::LIGHT_AMBIENT) {
          // The Phong family reflects the ambient colour. The physically based models' ambient
          // light is a uniform environment (its own tests: render/environment_test.cpp,
          // shading/dfg_test.cpp); their scenes here leave it out.
          EXPECT_FALSE(shading::isPhysicallyBased(mat.model));
          c += radiance * glm::dvec3(mat.ambient);
          continue;
        }
        c += radiance * referenceTimesCosine(mat, n, t, b, -glm::normalize(glm::dvec3(light.direction)), v);
      }
      if (reference) c = glm::dvec3(reference(glm::vec3(n)));
      const glm::vec3 expected = srgbEncode(toneMap(glm::vec3(c), s.render.toneMap, s.render.exposure));
      const glm::vec3 got = encoded.rgb(x, y);
      const float err =
          std::max({std::abs(got.x - expected.x), std::abs(got.y - expected.y), std::abs(got.z - expected.z)});
      ++interior;
      if (err <= 2.0f / 255.0f) ++within;
    }
  return {float(within) / float(std::max(interior, 1)), interior};
}

scene::Material cookTorrance(float roughness, float metallic) {
  scene::Material m;
  m.model = shading::MODEL_COOK_TORRANCE;
  m.baseColor = {0.8f, 0.4f, 0.2f};
  m.roughness = roughness;
  m.metallic = metallic;
  return m;
}

class Materials : public testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    if (GetParam() == BackendKind::Gl && test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  }
};

// Every reflection model with a double-precision reference: the render on the exact sphere
// within 2/255 of it (after tone mapping and encoding) on 99% of the interior pixels; the
// rest is where the tessellation's interpolated normals are least exact.
TEST_P(Materials, ModelsMatchTheirReferenceFormulaOnTheExactSphere) {
  std::vector<std::pair<std::string, scene::Material>> cases;
  cases.push_back({"cook-torrance rough dielectric", cookTorrance(0.6f, 0.0f)});
  cases.push_back({"cook-torrance metal", cookTorrance(0.4f, 1.0f)});
  scene::Material compensated = cookTorrance(0.8f, 1.0f);
  compensated.energyCompensation = true;
  cases.push_back({"cook-torrance compensated", compensated});
  scene::Material aniso = cookTorrance(0.4f, 1.0f);
  aniso.anisotropy = 0.6f;
  aniso.anisotropyRotation = 30.0f;
  cases.push_back({"cook-torrance anisotropic", aniso});
  scene::Material ward;
  ward.model = shading::MODEL_WARD;
  ward.diffuse = {0.4f, 0.3f, 0.2f};
  ward.specular = {0.3f, 0.3f, 0.3f};
  ward.alphaX = 0.25f;
  ward.alphaY = 0.5f;
  cases.push_back({"ward", ward});
  scene::Material oren;
  oren.model = shading::MODEL_OREN_NAYAR;
  oren.diffuse = {0.7f, 0.6f, 0.5f};
  oren.roughness = 0.5f;
  cases.push_back({"oren-nayar", oren});
  for (const auto& [name, m] : cases) {
    scene::Scene s = orthoSphere(m);
    if (shading::isPhysicallyBased(m.model)) s.lights.erase(s.lights.begin());  // the ambient light
    const ExactSphere e = compareWithExactSphere(s, test::renderScene(s, GetParam()).encoded);
    ASSERT_GT(e.interior, 5000);
    EXPECT_GE(e.fraction, 0.99) << name;
    std::printf("[ measured ] %s on %s: %.2f%% of the interior within 2/255 of the reference\n", name.c_str(),
                std::string(render::toString(GetParam())).c_str(), 100.0 * e.fraction);
  }
}

TEST(Materials, SpecularIorAndEmissiveStrengthMatchTheExtensionsOnTheExactSphere) {
  // KHR_materials_specular (weight 0.7, a tinted f0_color) with KHR_materials_ior 1.8 and an
  // emissive colour past 1 (KHR_materials_emissive_strength), as the glTF importer sets them
  // (specularColor = f0_color F0(ior) / 0.04, emissive = factor x strength), against the
  // specifications' composition in double precision (shading_reference.h): emissive + the
  // sun's BRDF n.l radiance (the ambient light, a uniform environment for cook-torrance, is
  // left out as in ModelsMatchTheirReferenceFormula; shading/dfg_test.cpp covers it).
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  const double ior = 1.8, weight = 0.7;
  const glm::dvec3 f0Color(1.0, 0.5, 0.25);
  scene::Material m = cookTorrance(0.35f, 0.2f);
  m.specularColor = glm::vec3(f0Color * (test::iorF0(ior) / 0.04));
  m.specularWeight = float(weight);
  m.emissive = glm::vec3(0.25f, 0.0625f, 0.0f) * 4.0f;  // strength 4 on (0.25, 0.0625, 0)
  scene::Scene s = orthoSphere(m);
  s.render.exposure = 0.5f;          // the emission's 1.0 in red stays below the clamp
  s.lights.erase(s.lights.begin());  // the ambient light
  const scene::Light& sun = s.lights[0];
  const auto reference = [&](glm::vec3 p) {
    const glm::dvec3 n(p), v(0.0, 0.0, 1.0), l = -glm::normalize(glm::dvec3(sun.direction));
    const glm::dvec3 brdf = test::gltfSpecularBrdf(glm::dvec3(m.baseColor), m.metallic, m.roughness, test::iorF0(ior),
                                                   f0Color, weight, n, l, v);
    const glm::dvec3 c = glm::dvec3(m.emissive) + brdf * std::max(glm::dot(n, l), 0.0) * double(sun.intensity);
    return glm::vec3(c);
  };
  for (BackendKind backend : {BackendKind::Gl, BackendKind::Cpu}) {
    const ExactSphere e = compareWithExactSphere(s, test::renderScene(s, backend).encoded, reference);
    ASSERT_GT(e.interior, 5000);
    EXPECT_GE(e.fraction, 0.99) << render::toString(backend);
  }
}

TEST(Materials, ClearcoatMatchesTheExtensionsLayeringOnTheExactSphere) {
  // KHR_materials_clearcoat over a rough tinted dielectric with emission: emission x (1 -
  // clearcoat Fc) + the sun's mix(base, coat lobe, clearcoat Fc) (shading_reference.h's
  // clearcoatedTimesCosine over cookTorranceTimesCosine), the coat normal the sphere's.
  // The coat's sharp highlight and its Fresnel rim must both be there: the same render
  // without the coat is far from the reference.
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  scene::Material m = cookTorrance(0.7f, 0.0f);
  m.clearcoat = 0.9f;
  m.clearcoatRoughness = 0.2f;
  m.emissive = {0.05f, 0.1f, 0.0f};
  scene::Scene s = orthoSphere(m);
  s.lights.erase(s.lights.begin());  // the ambient light
  const scene::Light& sun = s.lights[0];
  const test::Clearcoat coat{m.clearcoat, m.clearcoatRoughness};
  const auto reference = [&](glm::vec3 p) {
    const glm::dvec3 n(p), v(0.0, 0.0, 1.0), l = -glm::normalize(glm::dvec3(sun.direction));
    const test::CookTorranceParameters ct{glm::dvec3(m.baseColor), m.metallic, m.roughness, m.reflectance, 0.0};
    const glm::dvec3 t = glm::normalize(glm::cross(glm::dvec3(0.0, 1.0, 0.0), n)), b = glm::cross(n, t);
    const glm::dvec3 base = test::cookTorranceTimesCosine(ct, n, t, b, l, v);
    const double w = test::clearcoatFresnelWeight(coat, n, v);
    return glm::vec3(glm::dvec3(m.emissive) * (1.0 - w) +
                     test::clearcoatedTimesCosine(base, coat, n, l, v) * double(sun.intensity));
  };
  scene::Scene uncoated = s;
  uncoated.materials["m"].clearcoat = 0.0f;
  for (BackendKind backend : {BackendKind::Gl, BackendKind::Cpu}) {
    const ExactSphere e = compareWithExactSphere(s, test::renderScene(s, backend).encoded, reference);
    ASSERT_GT(e.interior, 5000);
    EXPECT_GE(e.fraction, 0.99) << render::toString(backend);
    const ExactSphere without = compareWithExactSphere(s, test::renderScene(uncoated, backend).encoded, reference);
    EXPECT_LT(without.fraction, 0.5) << render::toString(backend);
    std::printf("[ measured ] clearcoat on %s: %.2f%% within 2/255 (%.2f%% without the coat)\n",
                std::string(render::toString(backend)).c_str(), 100.0 * e.fraction, 100.0 * without.fraction);
  }
}

// test::sheenDirectionalAlbedo at n.v (albedoInNoV).
double sheenAlbedoReference(double NoV, double roughness) {
  return albedoInNoV([](double mu, double r) { return test::sheenDirectionalAlbedo(mu, r, 160); }, NoV, roughness);
}

TEST(Materials, SheenMatchesTheExtensionsAlbedoScalingOnTheExactSphere) {
  // KHR_materials_sheen over a dark rough dielectric, as a velvet: the sun's sheenColor D V
  // (n.l) + base min(1 - max3 E(n.v), 1 - max3 E(n.l)) (shading_reference.h's
  // sheenLayeredTimesCosine, E integrated there), on GL, the CPU backend's vectorized path
  // and its scalar reference path (render/cpu/reference.cpp). The same render without the
  // sheen is far from the reference.
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  scene::Material m = cookTorrance(0.8f, 0.0f);
  m.baseColor = {0.25f, 0.02f, 0.05f};
  m.sheenColor = {1.0f, 0.6f, 0.5f};
  m.sheenRoughness = 0.5f;
  scene::Scene s = orthoSphere(m);
  s.lights.erase(s.lights.begin());  // the ambient light
  const scene::Light& sun = s.lights[0];
  const test::Sheen sheen{glm::dvec3(m.sheenColor), m.sheenRoughness};
  const auto reference = [&](glm::vec3 p) {
    const glm::dvec3 n(p), v(0.0, 0.0, 1.0), l = -glm::normalize(glm::dvec3(sun.direction));
    const test::CookTorranceParameters ct{glm::dvec3(m.baseColor), m.metallic, m.roughness, m.reflectance, 0.0};
    const glm::dvec3 t = glm::normalize(glm::cross(glm::dvec3(0.0, 1.0, 0.0), n)), b = glm::cross(n, t);
    const glm::dvec3 base = test::cookTorranceTimesCosine(ct, n, t, b, l, v);
    const double albedoV = sheenAlbedoReference(glm::dot(n, v), sheen.roughness);
    const double albedoL = sheenAlbedoReference(glm::dot(n, l), sheen.roughness);
    return glm::vec3(test::sheenLayeredTimesCosine(base, sheen, n, l, v, albedoV, albedoL) * double(sun.intensity));
  };
  scene::Scene plain = s;
  plain.materials["m"].sheenColor = glm::vec3(0.0f);
  render::RenderOptions scalar;
  scalar.isa = render::CpuIsa::Scalar;
  for (const auto& [name, backend, options] : {std::tuple{"gl", BackendKind::Gl, render::RenderOptions{}},
                                               std::tuple{"cpu", BackendKind::Cpu, render::RenderOptions{}},
                                               std::tuple{"cpu scalar", BackendKind::Cpu, scalar}}) {
    const ExactSphere e = compareWithExactSphere(s, test::renderScene(s, backend, options).encoded, reference);
    ASSERT_GT(e.interior, 5000);
    EXPECT_GE(e.fraction, 0.99) << name;
    const ExactSphere without =
        compareWithExactSphere(s, test::renderScene(plain, backend, options).encoded, reference);
    EXPECT_LT(without.fraction, 0.5) << name;
    std::printf("[ measured ] sheen on %s: %.2f%% within 2/255 (%.2f%% without the sheen)\n", name, 100.0 * e.fraction,
                100.0 * without.fraction);
  }
}

TEST(Materials, UnlitIsItsBaseColourWhateverTheLightsOnBothBackends) {
  // KHR_materials_unlit: the base colour is the output, lights and emissive ignored, by
  // every shading frequency.
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  scene::Material m;
  m.model = shading::MODEL_UNLIT;
  m.baseColor = {0.7f, 0.5f, 0.25f};
  m.emissive = {0.5f, 0.5f, 0.5f};
  scene::Scene s = orthoSphere(m, 64);
  const glm::vec3 want = srgbEncode(m.baseColor);
  for (BackendKind backend : {BackendKind::Gl, BackendKind::Cpu})
    for (const scene::Shading shading : {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong}) {
      s.render.shading = shading;
      const Image img = test::renderScene(s, backend).encoded;
      int covered = 0;
      for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
          if (img.at(x, y).w == 0.0f) continue;
          ++covered;
          for (int k = 0; k < 3; ++k)
            ASSERT_NEAR(img.at(x, y)[k], want[k], 0.5 / 255.0)
                << render::toString(backend) << " " << scene::toString(shading) << " " << x << "," << y;
        }
      EXPECT_GT(covered, 1500);  // the disc of radius 0.4 of the image: ~2000 pixels
    }
}

// Second moments of the highlight: pixels within 85% of the peak luminance.
struct Moments {
  double xx = 0, yy = 0, xy = 0;
  double angleDegrees() const { return 0.5 * std::atan2(2.0 * xy, xx - yy) * 180.0 / 3.14159265358979; }
};

Moments highlightMoments(const Image& linear) {
  float peak = 0.0f;
  for (const glm::vec4& p : linear.pixels()) peak = std::max(peak, luminance(glm::vec3(p)));
  double sw = 0, sx = 0, sy = 0;
  std::vector<std::tuple<double, double, double>> pts;
  for (int y = 0; y < linear.height(); ++y)
    for (int x = 0; x < linear.width(); ++x) {
      const float l = luminance(linear.rgb(x, y));
      if (l < 0.85f * peak) continue;
      pts.emplace_back(x, y, l);
      sw += l;
      sx += l * x;
      sy += l * y;
    }
  Moments m;
  const double cx = sx / sw, cy = sy / sw;
  for (const auto& [x, y, l] : pts) {
    m.xx += l * (x - cx) * (x - cx) / sw;
    m.yy += l * (y - cy) * (y - cy) / sw;
    m.xy += l * (x - cx) * (y - cy) / sw;
  }
  return m;
}

TEST_P(Materials, AnisotropyStretchesTheHighlightAcrossTheSmoothDirection) {
  const BackendKind backend = GetParam();
  {
    // Smaller roughness along the tangent (around the y axis: horizontal at the highlight)
    // than across it: the highlight stretches across the tangent, i.e. vertically.
    scene::Material m = cookTorrance(0.25f, 1.0f);
    m.anisotropy = -0.7f;  // < 0: the rough direction is the bitangent
    scene::Scene s = orthoSphere(m);
    s.lights.resize(1);
    scene::Light head;
    head.type = shading::LIGHT_DIRECTIONAL;
    head.direction = {0.0f, 0.0f, -1.0f};  // the highlight sits at the centre
    head.intensity = 2.0f;
    s.lights.push_back(head);
    const Moments a = highlightMoments(test::renderScene(s, backend).linear);
    EXPECT_GT(a.yy, 3.0 * a.xx) << render::toString(backend);
    EXPECT_NEAR(std::abs(a.angleDegrees()), 90.0, 5.0) << render::toString(backend);
    // Turning the tangent by 90 degrees turns the elongation by 90 degrees.
    s.materials["m"].anisotropyRotation = 90.0f;
    const Moments b = highlightMoments(test::renderScene(s, backend).linear);
    EXPECT_GT(b.xx, 3.0 * b.yy) << render::toString(backend);
    EXPECT_NEAR(b.angleDegrees(), 0.0, 5.0) << render::toString(backend);
    // And 45 degrees turns it halfway.
    s.materials["m"].anisotropyRotation = 45.0f;
    const Moments c = highlightMoments(test::renderScene(s, backend).linear);
    EXPECT_NEAR(std::abs(c.angleDegrees()), 45.0, 8.0) << render::toString(backend);
  }
}

TEST_P(Materials, RoughnessWidensAndDimsTheHighlight) {
  // 129 px: one pixel centre lies exactly on the sphere's centre, where n = v = l and the
  // tessellated sphere has a vertex (u = 0 at +z on the equator).
  auto render = [](float roughness) {
    scene::Scene s = orthoSphere(cookTorrance(roughness, 1.0f), 129);
    s.lights.resize(1);
    scene::Light head;
    head.type = shading::LIGHT_DIRECTIONAL;
    head.direction = {0.0f, 0.0f, -1.0f};
    s.lights.push_back(head);
    return test::renderScene(s, GetParam()).linear;
  };
  const Image smooth = render(0.1f), rough = render(0.9f);
  auto peak = [](const Image& img) {
    float p = 0.0f;
    for (const glm::vec4& px : img.pixels()) p = std::max(p, px.x);
    return p;
  };
  // Closed form at the mirror direction (n = v = l, F = F0): f*NoL = F0 * D(1) * V(1,1),
  // D(1) = 1/(pi alpha^2), V(1,1) = 1/4; plus the ambient light 0.05 times what a uniform
  // environment reflects at n = v (docs/environment.md): the metal's directional albedo,
  // integral of F(v.h) D V (n.l) dl, by quadrature over the angle t of l from n (v.h = cos(t/2)).
  auto albedo = [](double alpha, double f0) {
    const int steps = 20000;
    double sum = 0.0;
    for (int i = 0; i < steps; ++i) {
      const double t = (i + 0.5) / steps * (0.5 * test::kPi), VoH = std::cos(0.5 * t);
      const double F = f0 + (1.0 - f0) * std::pow(1.0 - VoH, 5.0);
      sum += F * test::ggxD(VoH, alpha) * test::smithV(std::cos(t), 1.0, alpha) * std::cos(t) * std::sin(t);
    }
    return 2.0 * test::kPi * sum * (0.5 * test::kPi / steps);
  };
  for (auto [img, r] : {std::pair{&smooth, 0.1f}, std::pair{&rough, 0.9f}}) {
    const float alpha = r * r;
    const float expected = 0.8f * (1.0f / (3.14159265f * alpha * alpha)) * 0.25f + float(albedo(alpha, 0.8)) * 0.05f;
    EXPECT_NEAR(peak(*img), expected, 0.01f * expected) << "roughness " << r;
  }
  EXPECT_GT(highlightMoments(rough).xx, 20.0 * highlightMoments(smooth).xx);
}

INSTANTIATE_TEST_SUITE_P(BothBackends, Materials, testing::Values(BackendKind::Gl, BackendKind::Cpu),
                         [](const testing::TestParamInfo<BackendKind>& info) {
                           return std::string(render::toString(info.param));
                         });

}  // namespace
}  // namespace shadelab
