// Shadows on the CPU backend against the OpenGL backend on llvmpipe: the same maps (rendered
// by each backend's own rasterizer) and the same images, by the cross-backend criterion
// (tests/integration/cross_backend_test.cpp): mean absolute difference of the encoded
// images <= 0.5/255, >= 99.5% of the pixels within 2/255. Small images and maps.
#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/core/color.h>
#include <shadelab/render/cpu/cpu_backend.h>
#include <shadelab/scene/prepared_scene.h>

#include <gtest/gtest.h>
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace shadelab {
namespace {

using render::BackendKind;
using scene::ShadowFilter;
using test::primitiveObject;
using test::shadowSettings;
using test::sharedRenderer;

Image encoded(const scene::Scene& s, BackendKind backend) {
  render::RenderOptions o;
  o.backend = backend;
  Image img = sharedRenderer().render(scene::prepareScene(s), o).image;
  applyOutputTransform(img, s.render.toneMap, s.render.exposure, s.render.encoding);
  return img;
}

scene::Scene baseScene(int size) {
  scene::Scene s;
  scene::Material m;
  m.model = shading::MODEL_BLINN_PHONG;
  m.ambient = glm::vec3(0.05f);
  m.diffuse = glm::vec3(0.7f, 0.6f, 0.5f);
  m.specular = glm::vec3(0.3f);
  m.shininess = 24.0f;
  s.materials["m"] = m;
  s.render.width = s.render.height = size;
  s.lights = {scene::Light{}};
  s.lights[0].type = shading::LIGHT_AMBIENT;
  s.lights[0].intensity = 0.5f;
  s.camera.position = {1.5f, 3.5f, 4.5f};
  s.camera.target = {0.3f, 0.0f, 0.2f};
  return s;
}

// The scenes of src/shadelab/render/gl/shadows_test.cpp, seen in perspective.
scene::Scene cubeOnAFloor(ShadowFilter filter) {
  scene::Scene s = baseScene(128);
  s.objects = test::cubeOnAFloorObjects("m");
  scene::ShadowSettings shadows = shadowSettings(filter, 1024);
  shadows.lightSize = 0.1f;
  s.lights.push_back(test::directionalLight(test::kCubeShadowSunDirection, shadows));
  return s;
}

scene::Scene spotOverASphere(ShadowFilter filter) {
  scene::Scene s = baseScene(128);
  test::addSpotOverASphere(s, "m", 3, shadowSettings(filter, 1024));
  s.lights.back().intensity = 6.0f;
  return s;
}

// A point light in a box open toward the camera (five walls), a small cube between it and
// each wall: all six cube faces of the map in use.
scene::Scene pointInABox(ShadowFilter filter) {
  scene::Scene s = baseScene(128);
  s.render.cull = scene::CullMode::None;
  const glm::vec3 light(0.1f, 0.2f, -0.1f);
  for (const test::BoxWall& wall : test::kBoxWalls)
    if (wall.axis.z <= 0.0f) test::addWallAndItsCaster(s, wall, light, "m");  // open toward +z, the camera
  s.objects.push_back(primitiveObject("cube", light + glm::vec3(0.2f, -0.1f, 1.0f), 0.3f, "m"));  // toward the camera
  scene::Light bulb;
  bulb.type = shading::LIGHT_POINT;
  bulb.position = light;
  bulb.intensity = 3.0f;
  bulb.shadows = shadowSettings(filter, 256);
  bulb.shadows->lightSize = 0.1f;
  s.lights.push_back(bulb);
  s.camera.position = {0.3f, 0.4f, 5.5f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.fovY = 50.0f;
  return s;
}

// scenes/shadows.json at 160 x 120, one sample, every light's filter set to `filter`.
scene::Scene shadowsScene(ShadowFilter filter) {
  scene::Scene s = test::shippedShadowsScene(160, 120);
  for (scene::Light& l : s.lights)
    if (l.shadows) l.shadows->filter = filter;
  return s;
}

void expectAgreement(const scene::Scene& s, const std::string& name) {
  const Image gl = encoded(s, BackendKind::Gl);
  const Image cpu = encoded(s, BackendKind::Cpu);
  const test::ImageDiff d = test::compareImages(gl, cpu, test::kCrossBackendPixelTolerance);
  std::ostringstream trace;
  trace << name << " shading=" << scene::toString(s.render.shading) << " samples=" << s.render.samples;
  SCOPED_TRACE(trace.str());
  EXPECT_LE(d.meanAbs, test::kCrossBackendMeanTolerance);
  EXPECT_GE(d.fractionWithin, test::kCrossBackendFractionWithin);
}

// Not vacuous: the shadows darken a good part of the image.
double shadowedFraction(scene::Scene s) {
  const Image shadowed = encoded(s, BackendKind::Cpu);
  for (scene::Light& l : s.lights) l.shadows.reset();
  const Image open = encoded(s, BackendKind::Cpu);
  std::size_t dark = 0;
  for (int y = 0; y < open.height(); ++y)
    for (int x = 0; x < open.width(); ++x) {
      const glm::vec4 a = shadowed.at(x, y), b = open.at(x, y);
      dark += a.x + a.y + a.z < b.x + b.y + b.z - 0.05f ? 1 : 0;
    }
  return double(dark) / double(open.pixelCount());
}

class ShadowsCrossBackend : public testing::Test {
 protected:
  void SetUp() override {
    if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  }
};

TEST_F(ShadowsCrossBackend, ShadowsSceneAgreesForEveryFilterAndShading) {
  for (ShadowFilter filter : {ShadowFilter::Hard, ShadowFilter::Pcf, ShadowFilter::Pcss}) {
    scene::Scene s = shadowsScene(filter);
    EXPECT_GT(shadowedFraction(s), 0.05) << scene::toString(filter);
    for (scene::Shading shading : {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong}) {
      s.render.shading = shading;
      expectAgreement(s, "shadows.json filter=" + std::string(scene::toString(filter)));
    }
  }
  scene::Scene s = shadowsScene(ShadowFilter::Pcss);
  s.render.samples = 4;
  expectAgreement(s, "shadows.json filter=pcss");
}

TEST_F(ShadowsCrossBackend, SmallScenesAgreeForEveryFilterAndShading) {
  struct Case {
    const char* name;
    scene::Scene (*make)(ShadowFilter);
  };
  for (const Case& c : {Case{"cubeOnAFloor", cubeOnAFloor}, Case{"spotOverASphere", spotOverASphere},
                        Case{"pointInABox", pointInABox}}) {
    for (ShadowFilter filter : {ShadowFilter::Hard, ShadowFilter::Pcf, ShadowFilter::Pcss}) {
      scene::Scene s = c.make(filter);
      EXPECT_GT(shadowedFraction(s), 0.015) << c.name << " " << scene::toString(filter);
      for (scene::Shading shading : {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong}) {
        s.render.shading = shading;
        expectAgreement(s, std::string(c.name) + " filter=" + std::string(scene::toString(filter)));
      }
    }
  }
}

// The maps themselves: each backend's rasterizer stores the same depths, texel for texel,
// within 2e-5 (4% of the default bias: llvmpipe interpolates the world position in float,
// the CPU in double) plus 1% of the depth's change to the next texel (llvmpipe interpolates
// from the unsnapped vertex positions, the CPU from the 1/256-texel snapped ones: on
// surfaces seen edge-on that moves the depth), but for texels whose centre lies on a
// silhouette (coverage).
TEST_F(ShadowsCrossBackend, BothBackendsRenderTheSameMaps) {
  for (scene::Scene s : {shadowsScene(ShadowFilter::Pcf), pointInABox(ShadowFilter::Hard)}) {
    for (scene::Light& l : s.lights)
      if (l.shadows) l.shadows->mapSize = std::min(l.shadows->mapSize, 512);  // images of 16 B a texel
    const scene::PreparedScene prepared = scene::prepareScene(s);
    const std::vector<Image> gl = sharedRenderer().shadowMapImages(prepared);
    render::cpu::CpuRenderer cpu;
    const std::vector<Image> mine = cpu.shadowMapImages(prepared);
    ASSERT_EQ(gl.size(), mine.size());
    ASSERT_FALSE(gl.empty());
    double coveredFraction = 0.0;
    for (std::size_t layer = 0; layer < gl.size(); ++layer) {
      ASSERT_EQ(gl[layer].width(), mine[layer].width());
      const Image& g = gl[layer];
      const int size = g.width();
      std::size_t same = 0, covered = 0;
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
          const float a = g.at(x, y).x, b = mine[layer].at(x, y).x;
          // The depth's change to the next texels: positions may differ by 1% of a texel.
          float slope = 0.0f;
          for (const glm::ivec2 d : {glm::ivec2(1, 0), glm::ivec2(-1, 0), glm::ivec2(0, 1), glm::ivec2(0, -1)}) {
            const glm::ivec2 q = glm::clamp(glm::ivec2(x, y) + d, glm::ivec2(0), glm::ivec2(size - 1));
            slope = std::max(slope, std::abs(g.at(q.x, q.y).x - a));
          }
          same += std::abs(a - b) <= 2e-5f + 0.01f * slope ? 1 : 0;
          covered += a < 1.0f ? 1 : 0;
        }
      const double n = double(gl[layer].pixelCount());
      EXPECT_GE(double(same) / n, 0.9999) << "layer " << layer;
      coveredFraction += double(covered) / n / double(gl.size());
    }
    EXPECT_GT(coveredFraction, 0.3);
  }
}

}  // namespace
}  // namespace shadelab
