// The exact renderer's Monte Carlo integration of image-based light against closed forms:
// the white furnace, a Lambert sphere under the sky L = max(y, 0) (its irradiance is
// (2/3)((pi - t) cos t + sin t)), convergence of the mean over seeds, determinism for any
// thread count, the noise it reports and the occlusion by the scene's objects.
#include <shadelab/lab/exact.h>

#include "support/scenes.h"

#include <shadelab/core/color.h>
#include <shadelab/environment/environment.h>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>

namespace shadelab::lab {
namespace {

constexpr double kPi = 3.14159265358979323846;

scene::Scene sphereIn(const scene::Material& material, int size) { return test::sphereInEnvironment(material, size); }

scene::Material lambert() {
  scene::Material m;
  m.model = shading::MODEL_LAMBERT;
  m.diffuse = glm::vec3(1.0f);
  return m;
}

environment::EquirectMap sky() {
  environment::EquirectMap m(512, 256);
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) m.set(x, y, glm::vec3(std::max(environment::texelDirection(m, x, y).y, 0.0f)));
  return m;
}

// The sphere's normal at a pixel centre (null outside, or within 0.05 of the silhouette).
std::optional<glm::vec3> normalAt(int x, int y, int size) {
  const float px = ((float(x) + 0.5f) / float(size) - 0.5f) * 2.2f,
              py = (0.5f - (float(y) + 0.5f) / float(size)) * 2.2f;
  const float r2 = px * px + py * py;
  if (r2 > 0.95f * 0.95f) return std::nullopt;
  return glm::vec3(px, py, std::sqrt(1.0f - r2));
}

TEST(ExactEnvironment, WhiteLambertInTheFurnaceIsOne) {
  const scene::PreparedScene p = scene::prepareScene(sphereIn(lambert(), 32));
  ASSERT_TRUE(needsMonteCarlo(p));
  const ExactRender r = renderExactWithCoverage(p, ExactOptions{});
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      if (normalAt(x, y, 32)) {
        EXPECT_NEAR(r.result.image.at(x, y).x, 1.0f, 1e-3f) << x << "," << y;
      }
  EXPECT_TRUE(r.monteCarlo.used);
  EXPECT_EQ(r.monteCarlo.converged, 1.0);
}

TEST(ExactEnvironment, WhiteRoughMetalWithCompensationIsOne) {
  scene::Material m;
  m.model = shading::MODEL_COOK_TORRANCE;
  m.baseColor = glm::vec3(1.0f);
  m.metallic = 1.0f;
  m.roughness = 1.0f;
  m.energyCompensation = true;
  // Exposure 1/2 keeps the pixels below the clamp, where the noise target (after the
  // encoding) measures them: at 1 and above a clamped pixel converges at once.
  scene::Scene s = sphereIn(m, 24);
  s.render.exposure = 0.5f;
  const ExactRender r = renderExactWithCoverage(scene::prepareScene(s), ExactOptions{});
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 24; ++x)
      if (normalAt(x, y, 24)) {
        EXPECT_NEAR(r.result.image.at(x, y).x, 1.0f, 0.02f) << x << "," << y;
      }
}

TEST(ExactEnvironment, MeanOverSeedsConvergesToTheSkysClosedForm) {
  // 32 seeds of 16 samples: each pixel's mean within 4 standard errors of the mean (the
  // seeds' spread) and 0.5% of the closed form I(t) / pi, t the normal's angle to +Y.
  const int size = 16, seeds = 32;
  scene::PreparedScene p = scene::prepareScene(sphereIn(lambert(), size));
  test::useEnvironmentMap(p, sky());
  std::vector<double> sum(std::size_t(size * size), 0.0), squares(std::size_t(size * size), 0.0);
  for (int seed = 0; seed < seeds; ++seed) {
    ExactOptions o;
    o.seed = std::uint32_t(seed);
    o.samples = 16;
    const Image img = renderExactWithCoverage(p, o).result.image;
    for (std::size_t i = 0; i < sum.size(); ++i) {
      sum[i] += img.pixels()[i].x;
      squares[i] += double(img.pixels()[i].x) * img.pixels()[i].x;
    }
  }
  int checked = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const std::optional<glm::vec3> n = normalAt(x, y, size);
      if (!n) continue;
      const std::size_t i = std::size_t(y * size + x);
      const double mean = sum[i] / seeds, sd = std::sqrt(std::max(squares[i] / seeds - mean * mean, 0.0));
      const double t = std::acos(double(n->y));
      const double truth = 2.0 / 3.0 * ((kPi - t) * std::cos(t) + std::sin(t)) / kPi;
      EXPECT_NEAR(mean, truth, 4.0 * sd / std::sqrt(double(seeds)) + 0.005 * truth + 1e-4) << x << "," << y;
      ++checked;
    }
  EXPECT_GT(checked, 140);  // 148 pixel centres lie within 0.95 of the centre
}

TEST(ExactEnvironment, SameImageForAnyThreadCountAndSeedsDiffer) {
  scene::PreparedScene p = scene::prepareScene(sphereIn(lambert(), 24));
  test::useEnvironmentMap(p, sky());
  ExactOptions o;
  o.samples = 32;
  o.threads = 1;
  const Image one = renderExactWithCoverage(p, o).result.image;
  o.threads = 3;
  const Image three = renderExactWithCoverage(p, o).result.image;
  EXPECT_EQ(one.pixels(), three.pixels());
  o.seed = 7;
  EXPECT_NE(renderExactWithCoverage(p, o).result.image.pixels(), one.pixels());
}

TEST(ExactEnvironment, ReportsItsNoiseAndReachesTheTarget) {
  scene::PreparedScene p = scene::prepareScene(sphereIn(lambert(), 16));
  test::useEnvironmentMap(p, sky());
  ExactOptions o;
  o.samples = 16;
  const ExactRender fixed = renderExactWithCoverage(p, o);
  EXPECT_GT(fixed.monteCarlo.maxError, 0.0f);
  EXPECT_EQ(fixed.monteCarlo.maxSamples, 16);
  EXPECT_EQ(fixed.noise.at(8, 8).y, 16.0f);
  o.samples = 0;  // to the default target, 0.5/255 after encoding
  const ExactRender adaptive = renderExactWithCoverage(p, o);
  EXPECT_EQ(adaptive.monteCarlo.converged, 1.0);
  EXPECT_LT(adaptive.monteCarlo.maxError, 0.5f / 255.0f);
  EXPECT_GT(adaptive.monteCarlo.meanSamples, 16.0);
  // An error estimate that means what it says: the adaptive image within 4 of its reported
  // standard errors (encoded) of the closed form, at most pixels.
  int within = 0, count = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const std::optional<glm::vec3> n = normalAt(x, y, 16);
      if (!n) continue;
      const double t = std::acos(double(n->y));
      const float truth = float(2.0 / 3.0 * ((kPi - t) * std::cos(t) + std::sin(t)) / kPi);
      const float diff = std::abs(srgbEncode(adaptive.result.image.at(x, y).x) - srgbEncode(truth));
      within += diff <= 4.0f * adaptive.noise.at(x, y).x ? 1 : 0;
      ++count;
    }
  EXPECT_GE(within, count * 95 / 100);
}

TEST(ExactEnvironment, ObjectsOccludeTheEnvironmentWhenItsShadowsAreOn) {
  // A white floor under a sphere: with shadows the point below the sphere loses most of the
  // sky; without them it sees all of it (irradiance / pi = 1 in the furnace).
  scene::Scene s = sphereIn(lambert(), 32);
  s.camera.projection = scene::Projection::Perspective;
  s.camera.position = {0.0f, 3.0f, 3.0f};
  scene::Object floor;
  scene::PrimitiveSpec plane;
  plane.primitive = "plane";
  plane.size = 8.0f;
  floor.mesh = plane;
  floor.material = "m";
  floor.transform.translate = {0.0f, -1.05f, 0.0f};
  s.objects.push_back(floor);
  ExactOptions o;
  o.samples = 64;
  const glm::vec3 below(0.0f, -1.05f, 0.0f);
  const auto brightnessBelow = [&](bool shadows) {
    scene::Scene t = s;
    if (shadows) t.lights[0].shadows = scene::ShadowSettings{};
    const scene::PreparedScene p = scene::prepareScene(t);
    const glm::vec4 clip = p.clipFromWorld * glm::vec4(below + glm::vec3(0.0f, 0.0f, 1.2f), 1.0f);
    const int x = int((clip.x / clip.w * 0.5f + 0.5f) * 32.0f), y = int((0.5f - clip.y / clip.w * 0.5f) * 32.0f);
    return renderExactWithCoverage(p, o).result.image.at(x, y).x;
  };
  EXPECT_NEAR(brightnessBelow(false), 1.0f, 1e-3f);
  EXPECT_LT(brightnessBelow(true), 0.9f);
}

}  // namespace
}  // namespace shadelab::lab
