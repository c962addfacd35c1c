// The environment light in the scene format: its keys, defaults, validation, the map file
// resolved against the scene's folder, the round trip, and prepareEnvironment.
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene_json.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>

#include "support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

namespace shadelab::scene {
namespace {

using ::testing::HasSubstr;

Scene parse(const std::string& lights) { return parseSceneText(R"({"lights": [)" + lights + "]}", "dir/scene.json"); }

TEST(EnvironmentLight, ReadsEveryKey) {
  const Scene s = parse(R"({"type": "environment", "file": "../maps/sky.hdr", "color": [1, 0.9, 0.8],
                            "intensity": 2, "rotation": 90, "background": false, "blur": 0.4, "shadows": true})");
  ASSERT_EQ(s.lights.size(), 1u);
  const Light& l = s.lights[0];
  EXPECT_EQ(l.type, shading::LIGHT_ENVIRONMENT);
  EXPECT_EQ(l.file, std::filesystem::path("maps/sky.hdr"));  // dir/../maps, normalized
  EXPECT_EQ(l.color, glm::vec3(1.0f, 0.9f, 0.8f));
  EXPECT_EQ(l.intensity, 2.0f);
  EXPECT_EQ(l.rotation, 90.0f);
  EXPECT_FALSE(l.background);
  EXPECT_EQ(l.blur, 0.4f);
  EXPECT_TRUE(l.shadows.has_value());
}

TEST(EnvironmentLight, DefaultsToTheStudioWithItsBackground) {
  const Light l = parse(R"({"type": "environment"})").lights[0];
  EXPECT_TRUE(l.file.empty());
  EXPECT_EQ(l.preset, "studio");
  EXPECT_EQ(l.rotation, 0.0f);
  EXPECT_TRUE(l.background);
  EXPECT_EQ(l.blur, 0.0f);
  EXPECT_FALSE(l.shadows.has_value());
}

TEST(EnvironmentLight, RefusesWhatItCannotUse) {
  const auto message = [](const std::string& light) { return test::badInputMessage([&] { parse(light); }); };
  EXPECT_THAT(message(R"({"type": "environment", "file": "a.hdr", "preset": "studio"})"),
              HasSubstr("lights[0]: expected either 'file' or 'preset', got both"));
  EXPECT_THAT(message(R"({"type": "environment", "preset": "studo"})"),
              HasSubstr("lights[0].preset: unknown environment preset 'studo'; expected one of 'uniform', 'studio'; "
                        "did you mean 'studio'?"));
  EXPECT_THAT(message(R"({"type": "environment", "blur": 1.5})"),
              HasSubstr("lights[0].blur: expected a number in [0, 1]"));
  EXPECT_THAT(message(R"({"type": "environment", "position": [0, 1, 0]})"),
              HasSubstr("lights[0].position: not used by an environment light"));
  EXPECT_THAT(message(R"({"type": "environment", "shadows": {"filter": "pcf"}})"),
              HasSubstr("lights[0].shadows: expected true or false"));
  EXPECT_THAT(message(R"({"type": "environment", "file": ""})"), HasSubstr("lights[0].file: expected a file path"));
  EXPECT_THAT(message(R"({"type": "environment"}, {"type": "environment", "preset": "uniform"})"),
              HasSubstr("lights[1].type: expected at most one environment light, got a second"));
  EXPECT_THAT(message(R"({"type": "spot", "rotation": 3})"), HasSubstr("lights[0].rotation: not used by a spot light"));
}

TEST(EnvironmentLight, RoundTripsThroughJson) {
  Scene s = parse(R"({"type": "environment", "file": "sky.hdr", "rotation": -30, "blur": 0.25, "background": false})");
  const Scene back = parseSceneText(sceneToJsonText(s), "dir/scene.json");
  const Light& l = back.lights[0];
  EXPECT_EQ(l.file, std::filesystem::path("dir/sky.hdr"));
  EXPECT_EQ(l.rotation, -30.0f);
  EXPECT_EQ(l.blur, 0.25f);
  EXPECT_FALSE(l.background);
  s = parse(R"({"type": "environment", "preset": "uniform", "intensity": 0.5})");
  EXPECT_EQ(parseSceneText(sceneToJsonText(s), "dir/scene.json").lights[0].preset, "uniform");
}

TEST(EnvironmentLight, PreparedSceneCarriesTheEnvironment) {
  Scene s = parseSceneText(R"({"lights": [{"type": "ambient"},
      {"type": "environment", "preset": "uniform", "color": [1, 0.5, 0.25], "intensity": 2, "rotation": 90}]})");
  const PreparedScene p = prepareScene(s);
  ASSERT_TRUE(p.environment);
  EXPECT_EQ(p.environmentLight, 1);
  EXPECT_EQ(p.environmentLighting.radiance, glm::vec3(2.0f, 1.0f, 0.5f));
  EXPECT_NEAR(p.environmentLighting.cosRotation, 0.0f, 1e-6f);
  EXPECT_NEAR(p.environmentLighting.sinRotation, 1.0f, 1e-6f);
  EXPECT_EQ(p.shadingLights[1].type, shading::LIGHT_ENVIRONMENT);
  s.lights.pop_back();
  EXPECT_FALSE(prepareScene(s).environment);
}

TEST(EnvironmentLight, AMapThatCannotBeReadNamesTheLightAndTheFile) {
  const test::TempDir dir;
  {
    std::ofstream(dir.path() / "bad.hdr") << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 8\n";  // no pixels
  }
  std::ofstream(dir.path() / "scene.json") << R"({"lights": [{"type": "environment", "file": "bad.hdr"}]})";
  const Scene s = loadSceneFile(dir.path() / "scene.json");
  const std::string m = test::badInputMessage([&] { prepareScene(s); });
  EXPECT_THAT(m, HasSubstr("scene.json: lights[0]: "));
  EXPECT_THAT(m, HasSubstr("bad.hdr: truncated"));
}

TEST(EnvironmentLight, FilesAreCachedByContent) {
  const test::TempDir dir;
  Image map(16, 8, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
  writeHdr(dir.path() / "a.hdr", map);
  std::filesystem::copy_file(dir.path() / "a.hdr", dir.path() / "b.hdr");
  Scene s = parseSceneText(R"({"lights": [{"type": "environment", "file": "a.hdr"}]})", dir.path() / "scene.json");
  const PreparedScene a = prepareScene(s);
  s.lights[0].file = dir.path() / "b.hdr";
  const PreparedScene b = prepareScene(s);
  EXPECT_EQ(a.environment, b.environment);  // the same bytes: one environment
  map.at(0, 0).x = 4.0f;
  writeHdr(dir.path() / "b.hdr", map);
  EXPECT_NE(prepareScene(s).environment, a.environment);  // changed bytes: read again
}

}  // namespace
}  // namespace shadelab::scene
