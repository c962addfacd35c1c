// Images rendered at small sizes, asserted against the formulas: each test runs on both
// backends (the parameter). The GL runs need an EGL context (llvmpipe is enough) and fail
// without one, unless SHADELAB_SKIP_GL=1 opts out.
#include "support/render_support.h"

#include <shadelab/core/color.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/shading/shading.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <tuple>

namespace shadelab {
namespace {

using render::BackendKind;

class Images : public testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    if (GetParam() == BackendKind::Gl && test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  }
  test::Rendered render(const scene::Scene& s) const { return test::renderScene(s, GetParam()); }
};

scene::Object primitiveObject(const std::string& primitive, const std::string& material) {
  scene::Object o;
  scene::PrimitiveSpec p;
  p.primitive = primitive;
  o.mesh = p;
  o.material = material;
  return o;
}

scene::PrimitiveSpec& spec(scene::Object& o) { return std::get<scene::PrimitiveSpec>(o.mesh); }

scene::Light directional(glm::vec3 dir, float intensity = 1.0f) {
  scene::Light l;
  l.type = shading::LIGHT_DIRECTIONAL;
  l.direction = glm::normalize(dir);
  l.intensity = intensity;
  return l;
}

scene::Light ambient(float intensity) {
  scene::Light l;
  l.type = shading::LIGHT_AMBIENT;
  l.intensity = intensity;
  return l;
}

scene::Material phongMaterial(int model = shading::MODEL_PHONG) {
  scene::Material m;
  m.model = model;
  m.ambient = glm::vec3(0.1f, 0.1f, 0.12f);
  m.diffuse = glm::vec3(0.6f, 0.4f, 0.3f);
  m.specular = glm::vec3(0.5f);
  m.shininess = 30.0f;
  return m;
}

// An orthographic view of the unit sphere from +z: 2.5 world units tall.
scene::Scene orthoSphere(int stacks, int slices, scene::Shading shading, int size = 128) {
  scene::Scene s;
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {0.0f, 0.0f, 5.0f};
  s.camera.height = 2.5f;
  s.lights = {ambient(1.0f), directional({-1.0f, -0.7f, -1.0f})};
  s.materials["m"] = phongMaterial();
  scene::Object o = primitiveObject("uv-sphere", "m");
  spec(o).stacks = stacks;
  spec(o).slices = slices;
  s.objects = {o};
  s.render.width = size;
  s.render.height = size;
  s.render.shading = shading;
  return s;
}

TEST_P(Images, PhongSphereMatchesTheFormulaOnTheExactSphere) {
  for (int model : {shading::MODEL_PHONG, shading::MODEL_BLINN_PHONG, shading::MODEL_LAMBERT}) {
    scene::Scene s = orthoSphere(256, 512, scene::Shading::Phong);
    s.materials["m"] = phongMaterial(model);
    const test::Rendered r = render(s);
    const scene::PreparedScene prepared = scene::prepareScene(s);
    const shading::SurfaceMaterial m = s.materials["m"].toSurface();
    int interior = 0, within = 0;
    const int w = s.render.width, h = s.render.height;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        // Pixel centre -> the orthographic ray's point on the exact sphere.
        const float wx = ((float(x) + 0.5f) / float(w) * 2.0f - 1.0f) * 1.25f;
        const float wy = (1.0f - (float(y) + 0.5f) / float(h) * 2.0f) * 1.25f;
        const float r2 = wx * wx + wy * wy;
        if (r2 > 0.95f * 0.95f) continue;  // interior only: the silhouette band differs by coverage
        const glm::vec3 p(wx, wy, std::sqrt(1.0f - r2));
        glm::vec3 c(0.0f);
        for (const shading::PunctualLight& l : prepared.shadingLights)
          c += shading::shadeLight(m, l, p, p, glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1), 1.0f);
        const glm::vec3 expected = srgbEncode(toneMap(c, ToneMap::Clamp));
        const glm::vec3 got = r.encoded.rgb(x, y);
        const float err =
            std::max({std::abs(got.x - expected.x), std::abs(got.y - expected.y), std::abs(got.z - expected.z)});
        ++interior;
        if (err <= 2.0f / 255.0f) ++within;
      }
    }
    ASSERT_GT(interior, 5000);
    EXPECT_GE(double(within) / interior, 0.99) << shading::modelName(model);
  }
}

// Every pixel more than a pixel inside a front triangle's projection has that triangle's one
// colour under flat shading, and the triangles differ from each other; gouraud's do not.
TEST_P(Images, FlatShadingIsConstantOverEachTriangle) {
  scene::Scene s;
  s.camera.position = {0.5f, 1.0f, 4.0f};
  s.camera.fovY = 50.0f;
  s.lights = {ambient(0.2f), directional({-1.0f, -0.5f, -0.8f})};
  s.materials["m"] = phongMaterial(shading::MODEL_BLINN_PHONG);
  scene::Object o = primitiveObject("uv-sphere", "m");
  spec(o).stacks = 12;
  spec(o).slices = 24;
  s.objects = {o};
  s.render.width = 192;
  s.render.height = 144;
  const scene::PreparedScene p = scene::prepareScene(s);
  const geometry::Mesh& mesh = *p.items[0].mesh;
  for (scene::Shading shading : {scene::Shading::Flat, scene::Shading::Gouraud}) {
    s.render.shading = shading;
    const Image img = render(s).linear;
    int checkedTriangles = 0, constantTriangles = 0;
    std::set<std::tuple<float, float, float>> colours;
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
      std::array<glm::vec2, 3> w{};
      for (std::size_t k = 0; k < 3; ++k) {
        const glm::vec4 c = p.clipFromWorld * glm::vec4(mesh.positions[mesh.indices[3 * t + k]], 1.0f);
        w[k] = (glm::vec2(c) / c.w * 0.5f + 0.5f) * glm::vec2(192.0f, 144.0f);
      }
      const float area = (w[1].x - w[0].x) * (w[2].y - w[0].y) - (w[2].x - w[0].x) * (w[1].y - w[0].y);
      if (area < 20.0f) continue;  // back-facing or tiny
      std::set<std::tuple<float, float, float>> inside;
      for (int row = 0; row < 144; ++row)
        for (int x = 0; x < 192; ++x) {
          const glm::vec2 q(float(x) + 0.5f, float(143 - row) + 0.5f);  // GL window coordinates, y up
          bool deep = true;
          for (std::size_t i = 0; i < 3; ++i) {
            const glm::vec2 a = w[(i + 1) % 3], b = w[(i + 2) % 3];
            deep &= ((b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x)) / glm::length(b - a) > 1.0f;
          }
          if (deep) inside.insert({img.at(x, row).x, img.at(x, row).y, img.at(x, row).z});
        }
      if (inside.empty()) continue;
      ++checkedTriangles;
      constantTriangles += inside.size() == 1 ? 1 : 0;
      colours.insert(*inside.begin());
    }
    EXPECT_GT(checkedTriangles, 30) << scene::toString(shading);
    if (shading == scene::Shading::Flat) {
      EXPECT_EQ(constantTriangles, checkedTriangles);
      EXPECT_GT(colours.size(), 25u);  // and the triangles differ from each other
    } else {
      EXPECT_LT(constantTriangles, checkedTriangles / 4) << "gouraud varies within a triangle";
    }
  }
}

TEST_P(Images, SpotInTheMiddleOfATwoTrianglePlaneShowsOnlyUnderPhong) {
  scene::Scene s;
  s.camera.position = {0.0f, 5.0f, 0.0f};
  s.camera.up = {0.0f, 0.0f, -1.0f};
  s.camera.fovY = 45.0f;
  scene::Light spot;
  spot.type = shading::LIGHT_SPOT;
  spot.position = {0.0f, 2.0f, 0.0f};
  spot.direction = {0.0f, -1.0f, 0.0f};
  spot.innerCone = 10.0f;
  spot.outerCone = 15.0f;
  spot.intensity = 1.0f;
  s.lights = {ambient(1.0f), spot};
  s.materials["m"] = phongMaterial();
  scene::Object plane = primitiveObject("plane", "m");
  spec(plane).size = 4.0f;
  spec(plane).subdivisions = 0;
  s.objects = {plane};
  s.render.width = s.render.height = 96;
  auto spread = [](const Image& img) {
    float lo = 1e9f, hi = -1e9f;
    for (const glm::vec4& p : img.pixels())
      if (p.w == 1.0f) {
        lo = std::min(lo, luminance(glm::vec3(p)));
        hi = std::max(hi, luminance(glm::vec3(p)));
      }
    return hi - lo;
  };
  s.render.shading = scene::Shading::Gouraud;
  const test::Rendered g = render(s);
  s.render.shading = scene::Shading::Phong;
  const test::Rendered p = render(s);
  EXPECT_LT(spread(g.encoded), 1.0f / 255.0f);  // the cone misses every vertex: no spot
  EXPECT_GT(spread(p.encoded), 0.3f);
  EXPECT_GT(luminance(p.encoded.rgb(48, 48)), luminance(p.encoded.rgb(5, 48)) + 0.3f);
}

TEST_P(Images, GouraudLosesAHighlightInTheMiddleOfAFace) {
  // 5 stacks x 8 slices, turned half a slice: the view and light direction +z hits the middle
  // of a face, far from every vertex.
  scene::Scene s = orthoSphere(5, 8, scene::Shading::Phong, 96);
  s.lights = {directional({0.0f, 0.0f, -1.0f})};
  s.materials["m"].shininess = 60.0f;
  s.materials["m"].diffuse = glm::vec3(0.0f);
  s.objects[0].transform.rotate = {0.0f, 22.5f, 0.0f};
  auto peak = [](const Image& img) {
    float m = 0.0f;
    for (const glm::vec4& p : img.pixels()) m = std::max(m, p.x);
    return m;
  };
  const float phong = peak(render(s).linear);
  s.render.shading = scene::Shading::Gouraud;
  const float gouraud = peak(render(s).linear);
  EXPECT_GT(phong, 0.45f);  // specular 0.5 at the mirror direction
  EXPECT_LT(gouraud, 0.25f * phong);
}

scene::Scene planeFacing(bool grazing, scene::Interpolation interpolation) {
  scene::Scene s;
  s.camera.fovY = 60.0f;
  if (grazing) {
    s.camera.position = {0.0f, 0.4f, 3.0f};
    s.camera.target = {0.0f, 0.0f, -2.0f};
  } else {
    s.camera.position = {0.0f, 4.0f, 0.0f};
    s.camera.target = {0.0f, 0.0f, 0.0f};
    s.camera.up = {0.0f, 0.0f, -1.0f};
  }
  scene::Light point;
  point.type = shading::LIGHT_POINT;
  point.position = {0.3f, 0.3f, 0.5f};
  point.attenuation = {0.0f, 0.0f, 1.0f};
  point.intensity = 0.5f;
  s.lights = {point};
  s.materials["m"] = phongMaterial();
  scene::Object plane = primitiveObject("plane", "m");
  // All in front of the camera: llvmpipe returns NaN for noperspective varyings of
  // triangles it clips at the near plane (docs/ARCHITECTURE.md), which the render's
  // output check refuses.
  spec(plane).size = 4.0f;
  plane.transform.translate = {0.0f, 0.0f, -0.5f};
  s.objects = {plane};
  s.render.width = s.render.height = 96;
  s.render.interpolation = interpolation;
  return s;
}

TEST_P(Images, ScreenAndPerspectiveInterpolationDifferOnlyWhenDepthVaries) {
  const auto persp = render(planeFacing(true, scene::Interpolation::Perspective));
  const auto screen = render(planeFacing(true, scene::Interpolation::Screen));
  const test::ImageDiff grazing = test::compareImages(persp.encoded, screen.encoded, 2.0 / 255.0);
  // The affine error concentrates near the light's pool on the plane (~6% of the pixels).
  EXPECT_GT(grazing.maxAbs, 0.1);
  EXPECT_LT(grazing.fractionWithin, 0.97);
  const auto facingP = render(planeFacing(false, scene::Interpolation::Perspective));
  const auto facingS = render(planeFacing(false, scene::Interpolation::Screen));
  const test::ImageDiff facing = test::compareImages(facingP.encoded, facingS.encoded, 1.0 / 255.0);
  EXPECT_EQ(facing.fractionWithin, 1.0);
}

TEST_P(Images, SixteenLightsEachContribute) {
  scene::Scene s = orthoSphere(32, 64, scene::Shading::Phong, 64);
  s.lights.clear();
  for (int i = 0; i < 16; ++i) {
    const float a = float(i) / 16.0f * 6.2831853f;
    scene::Light l;
    l.type = shading::LIGHT_POINT;
    l.position = {3.0f * std::cos(a), 3.0f * std::sin(a), 2.0f};
    l.intensity = 0.1f;
    s.lights.push_back(l);
  }
  auto total = [](const Image& img) {
    double sum = 0.0;
    for (const glm::vec4& p : img.pixels()) sum += p.x + p.y + p.z;
    return sum;
  };
  const double all = total(render(s).linear);
  for (int i = 0; i < 16; ++i) {
    scene::Scene without = s;
    without.lights.erase(without.lights.begin() + i);
    EXPECT_LT(total(render(without).linear), all * 0.995) << "light " << i;
  }
}

// Widths in pixels of the top face (the brightest colour under a light from above) on its
// first and last image rows: its far and near edges.
std::pair<int, int> topFaceEdgeWidths(const Image& img) {
  float brightest = 0.0f;
  for (const glm::vec4& p : img.pixels()) brightest = std::max(brightest, p.y);
  std::vector<int> widths;
  for (int y = 0; y < img.height(); ++y) {
    int w = 0;
    for (int x = 0; x < img.width(); ++x)
      if (img.at(x, y).w == 1.0f && img.at(x, y).y == brightest) ++w;
    if (w > 0) widths.push_back(w);
  }
  if (widths.size() < 3) return {0, 0};
  return {widths[1], widths[widths.size() - 2]};  // skip the partially covered end rows
}

TEST_P(Images, PerspectiveShrinksTheCubesFarFaceOrthographicDoesNot) {
  scene::Scene s;
  s.camera.position = {0.0f, 2.5f, 3.0f};
  s.camera.fovY = 50.0f;
  s.camera.height = 3.0f;
  s.lights = {directional({0.0f, -1.0f, -0.2f})};
  s.materials["m"] = phongMaterial(shading::MODEL_LAMBERT);
  scene::Object cube = primitiveObject("cube", "m");
  spec(cube).size = 1.5f;
  s.objects = {cube};
  s.render.width = s.render.height = 160;
  s.render.shading = scene::Shading::Flat;
  const auto [farP, nearP] = topFaceEdgeWidths(render(s).linear);
  s.camera.projection = scene::Projection::Orthographic;
  const auto [farO, nearO] = topFaceEdgeWidths(render(s).linear);
  ASSERT_GT(nearP, 20);
  ASSERT_GT(nearO, 20);
  EXPECT_LT(farP, 0.9 * nearP);
  EXPECT_LE(std::abs(farO - nearO), 2);
}

INSTANTIATE_TEST_SUITE_P(BothBackends, Images, testing::Values(BackendKind::Gl, BackendKind::Cpu),
                         [](const testing::TestParamInfo<BackendKind>& info) {
                           return std::string(render::toString(info.param));
                         });

}  // namespace
}  // namespace shadelab
