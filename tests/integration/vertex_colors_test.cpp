// Vertex colours (glTF COLOR_0) on both backends: the base colour is factor x texture x
// COLOR_0 (glTF 2.0 specification 3.9.2), the colour interpolated across each triangle. The
// plane's colours are a linear function of position, so whatever its triangulation the colour
// at a pixel is that function at the point the pixel sees (a ray cast, not the renderers'
// interpolation), and the expected pixel is a closed form: the unlit base colour, or
// shading_reference.h's cook-torrance with that base colour.
#include "support/render_support.h"
#include "support/scenes.h"
#include "support/shading_reference.h"

#include <shadelab/core/color.h>
#include <shadelab/render/cpu/bvh.h>
#include <shadelab/scene/prepared_scene.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace shadelab {
namespace {

using render::BackendKind;

// Linear in x and z over the plane [-1, 1]^2, inside [0, 1].
glm::vec4 colourAt(glm::vec3 p) {
  return {0.2f + 0.3f * (p.x + 1.0f), 0.1f + 0.4f * (p.z + 1.0f), 0.9f - 0.2f * (p.x + 1.0f), 1.0f};
}

// A plane of side 2 (3 cuts) seen from above, orthographic, with colourAt at its vertices.
scene::PreparedScene colouredPlane(const scene::Material& m, scene::Shading shading) {
  scene::Scene s;
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {0.0f, 5.0f, 0.0f};
  s.camera.up = {0.0f, 0.0f, -1.0f};
  s.camera.height = 2.4f;
  s.lights = {test::light(shading::LIGHT_DIRECTIONAL, {}, glm::normalize(glm::vec3(-0.3f, -1.0f, -0.5f)), 2.0f)};
  s.materials["m"] = m;
  scene::Object o;
  scene::PrimitiveSpec p;
  p.primitive = "plane";
  p.subdivisions = 3;
  o.mesh = p;
  o.material.assign(1, 'm');
  s.objects = {o};
  s.render.width = s.render.height = 64;
  s.render.shading = shading;
  s.render.encoding = Encoding::Linear;
  scene::PreparedScene prepared = scene::prepareScene(s);
  auto colors = std::make_shared<std::vector<glm::vec4>>();
  for (const glm::vec3& v : prepared.items[0].mesh->positions) colors->push_back(colourAt(v));
  prepared.items[0].colors = colors;
  prepared.items[0].textures = std::make_shared<const scene::MaterialTextures>();  // as prepareScene gives one
  return prepared;
}

// Renders and compares each covered pixel with expected(p) at the point p it sees; returns
// how many pixels were compared.
int compareWithSurface(const scene::PreparedScene& p, BackendKind backend, double tolerance,
                       const std::function<glm::dvec3(glm::dvec3)>& expected) {
  render::RenderOptions o;
  o.backend = backend;
  const Image img = test::sharedRenderer().render(p, o).image;
  const std::vector<std::optional<test::SurfaceHit>> hits =
      test::surfaceSeenByEachPixel(p, render::cpu::Bvh::fromScene(p));
  int compared = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) {
      const auto& hit = hits[std::size_t(y) * std::size_t(img.width()) + std::size_t(x)];
      if (!hit) continue;
      const glm::dvec3 want = expected(glm::dvec3(hit->point));
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(img.at(x, y)[k], want[k], tolerance) << render::toString(backend) << " pixel " << x << "," << y;
      ++compared;
    }
  return compared;
}

class VertexColors : public testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    if (GetParam() == BackendKind::Gl && test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  }
};

TEST_P(VertexColors, UnlitIsTheBaseColourTimesTheInterpolatedColourAtEveryFrequency) {
  scene::Material m;
  m.model = shading::MODEL_UNLIT;
  m.baseColor = {0.9f, 0.8f, 0.7f};
  for (scene::Shading shading : {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong}) {
    SCOPED_TRACE(std::string(scene::toString(shading)));
    const int n = compareWithSurface(colouredPlane(m, shading), GetParam(), 2e-3, [&](glm::dvec3 p) {
      return glm::dvec3(m.baseColor) * glm::dvec3(colourAt(glm::vec3(p)));
    });
    EXPECT_GT(n, 2500);  // the plane covers 2 / 2.4 of the image's side: ~2800 pixels
  }
}

TEST_P(VertexColors, CookTorranceTakesTheColourAsItsBaseColour) {
  // Phong shading: the diffuse lobe takes the coloured base, the dielectric specular does not.
  scene::Material m;
  m.model = shading::MODEL_COOK_TORRANCE;
  m.baseColor = {0.9f, 0.8f, 0.7f};
  m.roughness = 0.5f;
  m.metallic = 0.25f;
  const scene::PreparedScene p = colouredPlane(m, scene::Shading::Phong);
  const glm::dvec3 n(0.0, 1.0, 0.0), t(1.0, 0.0, 0.0), b(0.0, 0.0, -1.0), v(0.0, 1.0, 0.0);
  const glm::dvec3 l = -glm::normalize(glm::dvec3(p.lights[0].direction));
  const int count = compareWithSurface(p, GetParam(), 2e-3, [&](glm::dvec3 q) {
    test::CookTorranceParameters ct;
    ct.baseColor = glm::dvec3(m.baseColor) * glm::dvec3(colourAt(glm::vec3(q)));
    ct.metallic = m.metallic;
    ct.roughness = m.roughness;
    ct.reflectance = m.reflectance;
    return test::cookTorranceTimesCosine(ct, n, t, b, l, v) * 2.0;
  });
  EXPECT_GT(count, 2500);
}

INSTANTIATE_TEST_SUITE_P(BothBackends, VertexColors, testing::Values(BackendKind::Gl, BackendKind::Cpu),
                         [](const testing::TestParamInfo<BackendKind>& i) {
                           return std::string(render::toString(i.param));
                         });

}  // namespace
}  // namespace shadelab
