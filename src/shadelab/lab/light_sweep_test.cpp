#include <shadelab/lab/light_sweep.h>

#include <shadelab/lab/sweep.h>
#include <shadelab/scene/default_scene.h>

#include <support/test_support.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>

namespace shadelab::lab {
namespace {

TEST(LightSweep, LightsSpreadOverTheCapKeepTheTotalIntensity) {
  const scene::Scene s = scene::sphereScene();
  const glm::vec3 centre = s.camera.target, w = glm::normalize(s.camera.position - centre);
  float keyDistance = 0.0f, keyIntensity = 0.0f;
  for (const scene::Light& l : s.lights)
    if (l.type == shading::LIGHT_POINT) keyDistance = glm::length(l.position - centre), keyIntensity = l.intensity;
  for (int n : {1, 7, 64}) {
    const std::vector<scene::Light> lights = spreadLights(s, n);
    ASSERT_EQ(lights.size(), std::size_t(n));
    float total = 0.0f;
    for (const scene::Light& l : lights) {
      EXPECT_EQ(l.type, shading::LIGHT_POINT);
      EXPECT_NEAR(glm::length(l.position - centre), keyDistance, 1e-4f);
      // Within the cap of 60 degrees around the direction to the camera.
      EXPECT_GE(glm::dot(glm::normalize(l.position - centre), w), std::cos(glm::radians(60.0f)) - 1e-5f);
      total += l.intensity;
    }
    EXPECT_NEAR(total, keyIntensity, 1e-5f);
  }
  // Equal areas: with many lights, half lie below the cap's middle height, cos = (1 + cos 60) / 2.
  const std::vector<scene::Light> many = spreadLights(s, 64);
  int low = 0;
  for (const scene::Light& l : many) low += glm::dot(glm::normalize(l.position - centre), w) < 0.75f ? 1 : 0;
  EXPECT_EQ(low, 32);
}

TEST(LightSweep, CiSizedSweepTimesEveryCountAgainstItsOwnReference) {
  test::TempDir dir;
  SweepConfig c = defaultSweep(SweepKind::Lights);
  c.backends = {render::BackendKind::Cpu};
  c.shadings = {scene::Shading::Gouraud, scene::Shading::Phong};
  c.lightCounts = {1, 8, 64};
  c.tessellationLevels = 1;
  c.maxTriangles = 2000;
  c.size = 64;
  c.timingRepeats = 0;
  c.threads = 2;
  const SweepOutcome out = runSweep(c, dir.path());
  ASSERT_EQ(out.results.size(), 6u);
  for (const CellResult& r : out.results) {
    EXPECT_GT(r.metrics.interior.psnr, 20.0) << r.cell.key();
    EXPECT_TRUE(
        std::filesystem::exists(dir.path() / ("images/" + referenceStem("sphere", r.cell.model, r.cell.material) + "_" +
                                              r.cell.variantValue("lights") + "-lights.png")));
    if (r.cell.shading == scene::Shading::Phong) {
      EXPECT_GT(r.metrics.interior.psnr, 35.0) << r.cell.key();
    }
  }
  EXPECT_EQ(out.results.back().cell.key(), "sphere/phong/blinn-phong/own/perspective/analytic/cpu/2024/64");
}

}  // namespace
}  // namespace shadelab::lab
