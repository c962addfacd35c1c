// The CPU backend against the OpenGL backend on llvmpipe (the cross-backend criterion,
// docs/ARCHITECTURE.md): for every scene of the suite x shading frequency x reflection model x
// interpolation (x MSAA where listed), the mean absolute difference of the encoded images is
// at most 0.5/255 and at least 99.5% of the pixels are within 2/255. Differences are allowed
// only where coverage rules differ (silhouettes) and float rounding flips a pixel.
#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/scene/default_scene.h>
#include <shadelab/shading/shading.h>

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

namespace shadelab {
namespace {

using render::BackendKind;

using test::light;

scene::Object object(const std::string& primitive, glm::vec3 at = glm::vec3(0.0f)) {
  scene::Object o;
  scene::PrimitiveSpec p;
  p.primitive = primitive;
  o.mesh = p;
  o.material = "m";
  o.transform.translate = at;
  return o;
}

struct SuiteScene {
  std::string name;
  scene::Scene scene;
  bool msaa;  // also compare with 4 samples
  // This object gets the material "glass": the model's material at opacity 0.5.
  int transparent = -1;
};

void PrintTo(const SuiteScene& s, std::ostream* os) { *os << s.name; }

std::vector<SuiteScene> suite() {
  std::vector<SuiteScene> out;
  const int size = 96;
  auto base = [&] {
    scene::Scene s;
    s.camera.position = {0.0f, 1.0f, 4.0f};
    s.lights = {light(shading::LIGHT_AMBIENT, {}, {0, -1, 0}, 1.0f),
                light(shading::LIGHT_POINT, {2.0f, 3.0f, 3.0f}, {0, -1, 0})};
    s.render.width = s.render.height = size;
    return s;
  };
  {
    scene::Scene s = scene::defaultScene();
    s.render.width = 128;
    s.render.height = 96;
    out.push_back({"default", s, true});
  }
  for (int stacks : {4, 16, 64}) {
    scene::Scene s = base();
    scene::Object o = object("uv-sphere");
    std::get<scene::PrimitiveSpec>(o.mesh).stacks = stacks;
    std::get<scene::PrimitiveSpec>(o.mesh).slices = 2 * stacks;
    s.objects = {o};
    out.push_back({"sphere" + std::to_string(stacks), s, stacks == 16});
  }
  {
    scene::Scene s = base();
    scene::Object o = object("cube");
    o.transform.rotate = {25.0f, 35.0f, 0.0f};
    s.objects = {o};
    out.push_back({"cube", s, true});
  }
  for (bool large : {false, true}) {
    // Grazing views of a plane: wholly on screen, and so large that llvmpipe clips it at the
    // sides of its guard band.
    scene::Scene s = base();
    s.camera.position = {0.0f, 0.35f, 3.0f};
    s.camera.target = {0.0f, 0.0f, -3.0f};
    s.lights.push_back(light(shading::LIGHT_SPOT, {0.0f, 1.0f, 0.0f}, {0.0f, -1.0f, -0.3f}));
    scene::Object o = object("plane");
    std::get<scene::PrimitiveSpec>(o.mesh).size = large ? 12.0f : 5.0f;
    std::get<scene::PrimitiveSpec>(o.mesh).subdivisions = 3;
    o.transform.translate = {0.0f, 0.0f, large ? -3.5f : -1.5f};  // wholly in front of the eye
    s.objects = {o};
    out.push_back({large ? "grazingPlaneLarge" : "grazingPlane", s, false});
  }
  {
    // A floor that runs behind the eye and a sphere cut by the near plane.
    scene::Scene s = base();
    s.camera.position = {0.0f, 0.5f, 0.0f};
    s.camera.target = {0.0f, 0.3f, -2.0f};
    s.camera.near = 0.5f;
    scene::Object floor = object("plane", {0.0f, 0.0f, 0.0f});
    std::get<scene::PrimitiveSpec>(floor.mesh).size = 10.0f;
    scene::Object ball = object("uv-sphere", {0.2f, 0.5f, -0.6f});
    s.objects = {floor, ball};
    s.render.cull = scene::CullMode::None;
    out.push_back({"nearPlane", s, false});
  }
  {
    scene::Scene s = base();
    s.lights = {light(shading::LIGHT_AMBIENT, {}, {0, -1, 0}, 0.5f)};
    for (int i = 0; i < 15; ++i) {
      const float a = float(i) * 0.4188790f;
      const int type = i % 3 == 0   ? shading::LIGHT_DIRECTIONAL
                       : i % 3 == 1 ? shading::LIGHT_POINT
                                    : shading::LIGHT_SPOT;
      const glm::vec3 pos(3.0f * std::cos(a), 1.5f, 3.0f * std::sin(a));
      s.lights.push_back(light(type, pos, -pos, 0.15f));
    }
    s.objects = {object("uv-sphere")};
    out.push_back({"sixteenLights", s, false});
  }
  {
    // A half-transparent sphere in front of an opaque cube: blending, its back faces drawn
    // before its front faces, depth tested against the cube without writing.
    scene::Scene s = base();
    scene::Object cube = object("cube", {0.4f, 0.0f, -0.8f});
    cube.transform.rotate = {25.0f, 35.0f, 0.0f};
    scene::Object ball = object("uv-sphere", {-0.3f, 0.1f, 0.6f});
    std::get<scene::PrimitiveSpec>(ball.mesh).stacks = 24;
    std::get<scene::PrimitiveSpec>(ball.mesh).slices = 48;
    ball.transform.scale = glm::vec3(0.8f);
    s.objects = {cube, ball};
    out.push_back({"transparentSphereOverCube", s, true, 1});
  }
  {
    // Image-based light: the studio preset, rotated and shown as the background (composited
    // under the coverage of 4 samples), with the ambient and point lights of the others.
    scene::Scene s = base();
    scene::Light env;
    env.type = shading::LIGHT_ENVIRONMENT;
    env.preset = "studio";
    env.rotation = 40.0f;
    env.intensity = 0.8f;
    s.lights.push_back(env);
    scene::Object ball = object("uv-sphere", {-0.6f, 0.0f, 0.0f});
    std::get<scene::PrimitiveSpec>(ball.mesh).stacks = 24;
    std::get<scene::PrimitiveSpec>(ball.mesh).slices = 48;
    scene::Object cube = object("cube", {0.9f, 0.0f, -0.6f});
    cube.transform.rotate = {25.0f, 35.0f, 0.0f};
    cube.transform.scale = glm::vec3(0.7f);
    s.objects = {ball, cube};
    out.push_back({"environment", s, true});
  }
  return out;
}

class CrossBackend : public testing::TestWithParam<SuiteScene> {};

TEST_P(CrossBackend, CpuMatchesGl) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  const SuiteScene& sc = GetParam();
  std::vector<int> sampleCounts = {1};
  if (sc.msaa) sampleCounts.push_back(4);
  for (int samples : sampleCounts)
    for (scene::Shading shading : {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong})
      for (int model = 0; model < shading::kModelCount; ++model)
        for (scene::Interpolation interp : {scene::Interpolation::Perspective, scene::Interpolation::Screen}) {
          scene::Scene s = sc.scene;
          s.render.samples = samples;
          s.render.shading = shading;
          s.render.interpolation = interp;
          s.materials["m"] = test::suiteMaterial(model);
          s.materials["glass"] = test::suiteMaterial(model);
          s.materials["glass"].opacity = 0.5f;
          for (std::size_t i = 0; i < s.objects.size(); ++i) {
            if (int(i) == sc.transparent) s.objects[i].material.assign("glass");
            else s.objects[i].material.assign(1, 'm');  // (GCC 12 -Wrestrict false positive on = "m")
          }
          const test::Rendered gl = test::renderScene(s, BackendKind::Gl);
          const test::Rendered cpu = test::renderScene(s, BackendKind::Cpu);
          const test::ImageDiff d = test::compareImages(gl.encoded, cpu.encoded, test::kCrossBackendPixelTolerance);
          std::ostringstream trace;  // (operator+ chains trip GCC 12's -Wrestrict false positive)
          trace << sc.name << " samples=" << samples << " shading=" << scene::toString(shading)
                << " model=" << shading::modelName(model) << " interpolation=" << scene::toString(interp);
          SCOPED_TRACE(trace.str());
          // Not vacuous: the objects cover a good part of the frame.
          std::size_t covered = 0;
          for (const glm::vec4& p : gl.linear.pixels()) covered += p.w > 0.0f ? 1 : 0;
          EXPECT_GT(double(covered) / double(gl.linear.pixelCount()), 0.05);
          EXPECT_LE(d.meanAbs, test::kCrossBackendMeanTolerance);
          EXPECT_GE(d.fractionWithin, test::kCrossBackendFractionWithin);
        }
}

INSTANTIATE_TEST_SUITE_P(Suite, CrossBackend, testing::ValuesIn(suite()),
                         [](const testing::TestParamInfo<SuiteScene>& i) { return i.param.name; });

}  // namespace
}  // namespace shadelab
