#include <shadelab/lab/environment_sweep.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/environment/presets.h>
#include <shadelab/lab/sweep.h>

#include <support/test_support.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

namespace shadelab::lab {
namespace {

namespace fs = std::filesystem;

// The sphere at 64 px on the CPU backend, 2k triangles, exact images of 64 samples per pixel.
SweepConfig smallSweep() {
  SweepConfig c = defaultSweep(SweepKind::Environment);
  c.backends = {render::BackendKind::Cpu};
  c.minTriangles = c.maxTriangles = 2000;
  c.size = 64;
  c.timingRepeats = 0;
  c.threads = 2;
  c.exactSamples = 64;
  return c;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(EnvironmentSweep, CellsSpanModelRoughnessMetallicEnvironmentAndIrradiance) {
  SweepConfig c = defaultSweep(SweepKind::Environment);
  validateSweep(c);
  c.environments = {"studio", "uniform"};
  const std::vector<Cell> cells = enumerateCells(c);
  // Per environment and source: lambert once, blinn-phong at 4 roughness values,
  // cook-torrance at 4 x 2 metallic: 13 cells.
  ASSERT_EQ(cells.size(), 2u * 2u * 13u);
  EXPECT_EQ(cells.front().key(), "sphere/phong/lambert/own/perspective/analytic/gl/263168/-/-/studio/map");
  EXPECT_EQ(cells[1].key(), "sphere/phong/blinn-phong/own/perspective/analytic/gl/263168/0.05/-/studio/map");
  EXPECT_EQ(cells[12].key(), "sphere/phong/cook-torrance/own/perspective/analytic/gl/263168/1/1/studio/map");
  EXPECT_EQ(cells.back().key(), "sphere/phong/cook-torrance/own/perspective/analytic/gl/263168/1/1/uniform/sh");
  // The chart keeps its own twelve materials: one cell per environment and source.
  c.subjects = {environmentSubjects()[1]};
  const std::vector<Cell> chart = enumerateCells(c);
  ASSERT_EQ(chart.size(), 4u);
  EXPECT_FALSE(chart.front().model.has_value());
  EXPECT_EQ(chart.front().variantValue("roughness"), "-");
  EXPECT_EQ(environmentSubjects()[1].scene.objects.size(), 12u);
}

TEST(EnvironmentSweep, BadSettingsAreUsageErrors) {
  const auto refused = [](auto change) {
    SweepConfig c = defaultSweep(SweepKind::Environment);
    change(c);
    try {
      validateSweep(c);
    } catch (const Error& e) {
      return e.kind() == ErrorKind::Usage;
    }
    return false;
  };
  EXPECT_TRUE(refused([](SweepConfig& c) { c.environmentRoughness = {1.5f}; }));
  EXPECT_TRUE(refused([](SweepConfig& c) { c.environmentMetallic = {}; }));
  EXPECT_TRUE(refused([](SweepConfig& c) { c.environments = {"sky.png"}; }));
  EXPECT_TRUE(refused([](SweepConfig& c) { c.environments = {"a/sky.hdr", "b/sky.exr"}; }));  // one label
  EXPECT_TRUE(refused([](SweepConfig& c) { c.irradiance = {"map", "probe"}; }));
  EXPECT_TRUE(refused([](SweepConfig& c) { c.materials = {"metal-gold"}; }));
  EXPECT_TRUE(refused([](SweepConfig& c) { c.exactNoise = 0.0f; }));
  EXPECT_FALSE(refused([](SweepConfig& c) { c.environments = {"uniform", "a/sky.HDR"}; }));
}

TEST(EnvironmentSweep, ErrorStatsAreTheLargestChannelIn255ths) {
  Image a(10, 10, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f)), b = a;
  // 99 pixels off by 1/255 in red, one by 20/255 in blue (and -10/255 in green).
  for (glm::vec4& p : b.pixels()) p.x += 1.0f / 255.0f;
  b.pixels()[42] = glm::vec4(0.5f, 0.5f - 10.0f / 255.0f, 0.5f + 20.0f / 255.0f, 1.0f);
  const ErrorStats s = errorStats(a, b, Mask(100, 1));
  EXPECT_EQ(s.pixels, 100u);
  EXPECT_NEAR(s.mean, (99.0 + 20.0) / 100.0, 1e-4);
  EXPECT_NEAR(s.p99, 1.0, 1e-4);  // the 99th of 100 sorted values: index 98
  EXPECT_NEAR(s.max, 20.0, 1e-4);
  EXPECT_NEAR(s.signedMean, (99.0 / 3.0 + 10.0 / 3.0) / 100.0, 1e-4);
  Mask none(100, 0);
  EXPECT_EQ(errorStats(a, b, none).pixels, 0u);
}

TEST(EnvironmentSweep, BrightestShareFindsASun) {
  // Uniform: the brightest 1% of the sphere sends 1% of the light.
  EXPECT_NEAR(brightestShare(environment::uniformEnvironment(), 0.01), 0.01, 1e-3);
  // One texel just below the equator of a 256 x 128 map of radiance 1, 1e5 times brighter:
  // its solid angle w is (sin 0 - sin(-pi / 128)) 2 pi / 256; the brightest 1% of the sphere
  // holds it and 0.01 * 4 pi - w of the rest.
  environment::EquirectMap map(256, 128);
  for (float& t : map.texels) t = 1.0f;
  map.set(10, 64, glm::vec3(1e5f));
  const double pi = std::numbers::pi;
  const double w = std::sin(pi / 128.0) * 2.0 * pi / 256.0;
  const double sun = 1e5 * w, rest = 4.0 * pi - w;
  EXPECT_NEAR(brightestShare(map, 0.01), (sun + (0.01 * 4.0 * pi - w)) / (sun + rest), 1e-6);
}

// The white furnace: in a uniform environment of radiance 1 a Lambert surface of albedo 0.5
// reflects exactly 0.5 wherever it faces; the real-time and exact images both show it.
TEST(EnvironmentSweep, TheUniformFurnaceHasNoErrorAndTheFilesSayWhy) {
  test::TempDir dir;
  SweepConfig c = smallSweep();
  c.models = {shading::MODEL_LAMBERT, shading::MODEL_COOK_TORRANCE};
  c.environmentRoughness = {0.5f};
  c.environmentMetallic = {0.0f};
  c.environments = {"uniform"};
  const SweepOutcome out = runSweep(c, dir.path());
  ASSERT_EQ(out.results.size(), 4u);  // lambert, cook-torrance x map, sh
  for (const CellResult& r : out.results) {
    if (r.cell.model == shading::MODEL_LAMBERT) {
      // Every Monte Carlo sample of a Lambert surface in the furnace is exact: no noise.
      EXPECT_LT(r.measure("exact_noise"), 0.01) << r.cell.key();
      EXPECT_LT(r.measure("mean"), 0.05) << r.cell.key();
      EXPECT_LT(r.measure("p99"), 0.1) << r.cell.key();
    } else {
      // Cook-torrance without compensation: the DFG LUT's single scattering, exact in a
      // uniform environment; what is left is the exact image's noise (64 samples).
      EXPECT_LT(r.measure("mean"), r.measure("exact_noise") + 0.25) << r.cell.key();
      EXPECT_LT(r.measure("p99"), 4.0 * r.measure("exact_noise") + 1.0) << r.cell.key();
    }
    EXPECT_NEAR(r.measure("sun_share"), 0.01, 1e-3);
    EXPECT_EQ(r.measure("exact_samples"), 64.0);
    EXPECT_GT(r.measure("grazing_mean"), -1.0) << "the rim is measured";
    EXPECT_TRUE(fs::exists(dir.path() / ("images/" + r.cell.fileStem() + "-figure.png")));
  }
  // The render's centre, against the closed form: sRGB(0.5) = 0.7354 -> 187.5.
  const Image lambert = readImage(dir.path() / out.results[0].image);
  const glm::vec4 centre = lambert.pixels()[32 * 64 + 32];
  EXPECT_NEAR(centre.x * 255.0f, 255.0f * srgbEncode(0.5f), 1.0f);
  EXPECT_EQ(out.results[0].cell.key(), "sphere/phong/lambert/own/perspective/analytic/cpu/2024/-/-/uniform/map");

  // results.csv: the kind's axes and measures as columns; results.json: as fields.
  const std::string csv = readText(dir.path() / "results.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_NE(header.find(",roughness,metallic,environment,irradiance,"), std::string::npos) << header;
  EXPECT_NE(header.find(",mean,p99,max,centre_mean,grazing_mean,signed_mean,exact_noise,exact_samples,sun_share,"),
            std::string::npos)
      << header;
  const nlohmann::json j = nlohmann::json::parse(readText(dir.path() / "results.json"));
  EXPECT_EQ(j.at("sweep").at("environments"), nlohmann::json::array({"uniform"}));
  EXPECT_EQ(j.at("settings").at("environments").at("uniform"), "preset");
  const nlohmann::json& cell = j.at("cells").at(1);
  EXPECT_EQ(cell.at("variant").at("roughness"), "0.5");
  EXPECT_EQ(cell.at("variant").at("irradiance"), "map");
  EXPECT_TRUE(cell.at("measures").contains("p99"));
  // A rerun finds every cell done.
  EXPECT_EQ(runSweep(c, dir.path()).computed, 0u);
}

// Under the studio (32 px, exact images to 1/255 of noise): SH irradiance loses against the
// map on a diffuse surface, leaves a metal alone, and split sum's metal error is at the rim.
TEST(EnvironmentSweep, TheStudioSeparatesMapAndShOnDiffuseOnly) {
  test::TempDir dir;
  SweepConfig c = smallSweep();
  c.models = {shading::MODEL_LAMBERT, shading::MODEL_COOK_TORRANCE};
  c.environmentRoughness = {0.3f};
  c.environmentMetallic = {1.0f};
  c.size = 32;
  c.exactSamples = 0;
  c.exactNoise = 1.0f;
  const SweepOutcome out = runSweep(c, dir.path());
  ASSERT_EQ(out.results.size(), 4u);
  const CellResult &lambertMap = out.results[0], &metalMap = out.results[1], &lambertSh = out.results[2],
                   &metalSh = out.results[3];
  EXPECT_EQ(lambertSh.cell.variantValue("irradiance"), "sh");
  // A metal has no diffuse term: the same image from either source.
  EXPECT_DOUBLE_EQ(metalMap.measure("mean"), metalSh.measure("mean"));
  // Order-2 harmonics blur the studio's panels: the map's irradiance is within the exact
  // image's noise (about 0.7/255 here), SH's more than 0.75/255 further off.
  EXPECT_LT(lambertMap.measure("mean"), lambertMap.measure("exact_noise") + 0.25);
  EXPECT_GT(lambertSh.measure("mean"), lambertMap.measure("mean") + 0.75);
  // Split sum's metal is worst at the rim.
  EXPECT_GT(metalMap.measure("grazing_mean"), 1.5 * metalMap.measure("centre_mean"));
  EXPECT_GT(lambertMap.measure("sun_share"), 0.02);  // the studio's panels
}

TEST(EnvironmentSweep, AMissingEnvironmentFileFailsBeforeAnythingIsWritten) {
  test::TempDir dir;
  SweepConfig c = smallSweep();
  c.environments = {"studio", (dir.path() / "no-such-sky.hdr").string()};
  try {
    runSweep(c, dir.path() / "out");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    EXPECT_NE(std::string(e.what()).find("no-such-sky.hdr"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
}

}  // namespace
}  // namespace shadelab::lab
