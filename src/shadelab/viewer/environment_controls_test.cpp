// The viewer's environment controls on a prepared scene, without a window: choosing a source
// loads it, a parameter edit reads no file and prefilters nothing, a bad file leaves the
// scene as it was, and what Ctrl+S saves reloads equal.
#include <shadelab/viewer/environment_controls.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/scene_json.h>
#include <shadelab/viewer/scene_edits.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <glm/trigonometric.hpp>

#include <fstream>
#include <iterator>

namespace shadelab::viewer {
namespace {

namespace fs = std::filesystem;

// A small map of constant radiance `c`, as the Radiance format holds it.
fs::path writeConstantHdr(const fs::path& path, glm::vec3 c, int width = 16) {
  fs::create_directories(path.parent_path());
  writeHdr(path, Image(width, width / 2, glm::vec4(c, 1.0f)));
  return path;
}

// The file's first `keep` bytes only.
void truncateFile(const fs::path& path, std::size_t keep) {
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), keep);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, keep);
}

scene::PreparedScene litSphere() {
  scene::Scene s = scene::sphereScene();
  return scene::prepareScene(s);
}

TEST(EnvironmentControls, APresetIsAddedAsAnEnvironmentLightAndRemovedByNone) {
  scene::PreparedScene p = litSphere();
  const std::size_t lights = p.lights.size();
  ASSERT_EQ(environmentChoice(p), EnvironmentChoice::None);
  EXPECT_TRUE(setEnvironment(p, EnvironmentChoice::Studio).empty());
  ASSERT_EQ(p.lights.size(), lights + 1);
  EXPECT_EQ(p.shadingLights.size(), lights + 1);
  EXPECT_EQ(p.environmentLight, int(lights));
  const scene::Light& l = p.lights.back();
  EXPECT_EQ(l.type, shading::LIGHT_ENVIRONMENT);
  EXPECT_EQ(l.preset, "studio");
  EXPECT_TRUE(l.file.empty());
  // The scene format's defaults (docs/environment.md).
  EXPECT_EQ(l.color, glm::vec3(1.0f));
  EXPECT_EQ(l.intensity, 1.0f);
  EXPECT_EQ(l.rotation, 0.0f);
  EXPECT_TRUE(l.background);
  EXPECT_EQ(l.blur, 0.0f);
  ASSERT_NE(p.environment, nullptr);
  EXPECT_EQ(p.environment->name(), "preset 'studio'");
  EXPECT_EQ(p.environment->map().width, 512);
  EXPECT_EQ(environmentChoice(p), EnvironmentChoice::Studio);

  // Another source keeps the light's parameters.
  p.lights.back().rotation = 30.0f;
  p.lights.back().intensity = 2.0f;
  setEnvironment(p, EnvironmentChoice::Uniform);
  ASSERT_EQ(p.lights.size(), lights + 1);
  EXPECT_EQ(p.lights.back().preset, "uniform");
  EXPECT_EQ(p.lights.back().rotation, 30.0f);
  EXPECT_EQ(p.environment->name(), "preset 'uniform'");
  EXPECT_EQ(p.environmentLighting.radiance, glm::vec3(2.0f));
  EXPECT_NEAR(p.environmentLighting.cosRotation, std::sqrt(3.0f) / 2.0f, 1e-6f);

  setEnvironment(p, EnvironmentChoice::None);
  EXPECT_EQ(p.lights.size(), lights);
  EXPECT_EQ(p.shadingLights.size(), lights);
  EXPECT_EQ(p.environment, nullptr);
  EXPECT_EQ(p.environmentLight, -1);
  EXPECT_EQ(environmentChoice(p), EnvironmentChoice::None);
}

// A rotation, intensity, colour or blur edit reads no file and prefilters nothing: the map
// file is gone by then, and the environment's data are the very same object.
TEST(EnvironmentControls, ParameterEditsReuseTheLoadedData) {
  test::TempDir dir;
  const fs::path file = writeConstantHdr(dir / "sky.hdr", {0.25f, 0.5f, 1.0f});
  scene::PreparedScene p = litSphere();
  setEnvironment(p, EnvironmentChoice::File, file);
  ASSERT_NE(p.environment, nullptr);
  EXPECT_EQ(environmentChoice(p), EnvironmentChoice::File);
  EXPECT_EQ(p.lights.back().file, file);
  EXPECT_EQ(p.environment->map().width, 16);
  EXPECT_NEAR(p.environment->map().at(3, 2).y, 0.5f, 0.5f / 256.0f);  // RGBE: 8-bit mantissas
  const auto data = p.environment;
  fs::remove(file);

  scene::Light& l = p.lights.back();
  l.rotation = 180.0f;
  l.intensity = 3.0f;
  l.color = {1.0f, 0.5f, 0.25f};
  l.blur = 0.5f;
  l.shIrradiance = true;
  scene::updateEnvironmentLighting(p);
  EXPECT_EQ(p.environment, data);
  EXPECT_NEAR(p.environmentLighting.cosRotation, -1.0f, 1e-6f);
  EXPECT_NEAR(p.environmentLighting.sinRotation, 0.0f, 1e-6f);
  EXPECT_EQ(p.environmentLighting.radiance, glm::vec3(3.0f, 1.5f, 0.75f));
  EXPECT_EQ(p.environmentLighting.blur, 0.5f);
  EXPECT_EQ(p.environmentLighting.irradiance, shading::ENVIRONMENT_IRRADIANCE_SH);

  // A light removed before it: the index follows, the data stay.
  p.lights.erase(p.lights.begin());
  refreshResolvedLights(p);
  EXPECT_EQ(p.environmentLight, int(p.lights.size()) - 1);
  EXPECT_EQ(p.environment, data);
}

// A truncated map, a file that is no map, a missing file: an error that names the file and
// the reason, and the scene exactly as it was (the environment shown stays).
TEST(EnvironmentControls, ABadFileLeavesTheEnvironmentAsItWas) {
  test::TempDir dir;
  const fs::path truncated = writeConstantHdr(dir / "truncated.hdr", {1.0f, 1.0f, 1.0f}, 64);
  truncateFile(truncated, 200);
  test::writeTextFile(dir / "text.exr", "not an OpenEXR file, only text\n");
  scene::PreparedScene p = litSphere();
  setEnvironment(p, EnvironmentChoice::Studio);
  p.lights.back().rotation = 45.0f;
  scene::updateEnvironmentLighting(p);
  const auto data = p.environment;
  const std::vector<scene::Light> lights = p.lights;
  const float cosRotation = p.environmentLighting.cosRotation;
  const struct {
    fs::path file;
    std::string reason;
  } bad[] = {
      {truncated, "truncated"}, {dir / "text.exr", "is neither a Radiance .hdr"}, {dir / "missing.hdr", "missing.hdr"}};
  for (const auto& b : bad) {
    try {
      setEnvironment(p, EnvironmentChoice::File, b.file);
      ADD_FAILURE() << b.file << " was accepted";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.kind(), ErrorKind::BadInput);
      EXPECT_NE(what.find(b.file.string()), std::string::npos) << what;
      EXPECT_NE(what.find(b.reason), std::string::npos) << what;
    }
    EXPECT_EQ(p.environment, data);
    ASSERT_EQ(p.lights.size(), lights.size());
    EXPECT_EQ(p.lights.back().preset, "studio");
    EXPECT_TRUE(p.lights.back().file.empty());
    EXPECT_EQ(p.lights.back().rotation, 45.0f);
    EXPECT_EQ(p.environmentLighting.cosRotation, cosRotation);
  }
  EXPECT_THROW(setEnvironment(p, EnvironmentChoice::File, {}), Error);
  EXPECT_EQ(p.environment, data);
}

// Ctrl+S: the environment light chosen and edited in the viewer is written into the scene
// and reloads equal, its file relative to the scene's folder.
TEST(EnvironmentControls, SavedEnvironmentReloadsEqual) {
  test::TempDir dir;
  const fs::path map = writeConstantHdr(dir / "maps" / "sky.hdr", {0.5f, 0.5f, 0.5f});
  const fs::path sceneFile = dir / "scene.json";
  scene::Scene loaded = scene::sphereScene();
  loaded.sourceFile = sceneFile;
  scene::PreparedScene p = scene::prepareScene(loaded);
  std::vector<scene::Material> materials;
  for (const scene::DrawItem& item : p.items) materials.push_back(item.material);
  setEnvironment(p, EnvironmentChoice::File, map);
  scene::Light& l = p.lights.back();
  l.rotation = -135.0f;
  l.intensity = 0.75f;
  l.color = {1.0f, 0.9f, 0.8f};
  l.background = false;
  l.blur = 0.25f;
  scene::updateEnvironmentLighting(p);
  ViewState view;
  view.camera = p.camera;
  SceneToSave out = sceneWithEdits(loaded, materials, p, view);
  out.scene.sourceFile = sceneFile;
  const std::string text = scene::sceneToJsonText(out.scene);
  EXPECT_NE(text.find("\"maps/sky.hdr\""), std::string::npos) << text;
  test::writeTextFile(sceneFile, text);
  const scene::PreparedScene again = scene::prepareScene(scene::loadSceneFile(sceneFile));
  ASSERT_EQ(again.lights.size(), p.lights.size());
  const int i = environmentLightIndex(again);
  ASSERT_EQ(i, int(p.lights.size()) - 1);
  const scene::Light& r = again.lights[std::size_t(i)];
  EXPECT_EQ(fs::weakly_canonical(r.file), fs::weakly_canonical(map));
  EXPECT_EQ(r.rotation, l.rotation);
  EXPECT_EQ(r.intensity, l.intensity);
  EXPECT_EQ(r.color, l.color);
  EXPECT_EQ(r.background, l.background);
  EXPECT_EQ(r.blur, l.blur);
  EXPECT_EQ(r.shIrradiance, l.shIrradiance);
  EXPECT_EQ(again.environment, p.environment);  // the same bytes: the cached data
  EXPECT_EQ(again.environmentLighting.radiance, p.environmentLighting.radiance);
  EXPECT_EQ(again.environmentLighting.cosRotation, p.environmentLighting.cosRotation);
  EXPECT_EQ(again.environmentLighting.sinRotation, p.environmentLighting.sinRotation);
}

TEST(EnvironmentControls, DroppedMapsAreRecognizedByExtension) {
  EXPECT_TRUE(isEnvironmentFile("/a/sky.hdr"));
  EXPECT_TRUE(isEnvironmentFile("SKY.HDR"));
  EXPECT_TRUE(isEnvironmentFile("probe.Exr"));
  EXPECT_FALSE(isEnvironmentFile("scene.json"));
  EXPECT_FALSE(isEnvironmentFile("model.glb"));
  EXPECT_FALSE(isEnvironmentFile("hdr"));
}

TEST(EnvironmentControls, RotationWrapsIntoAHalfOpenTurn) {
  EXPECT_EQ(addRotation(0.0f, 15.0f), 15.0f);
  float r = 0.0f;
  for (int i = 0; i < 12; ++i) r = addRotation(r, 15.0f);
  EXPECT_EQ(r, 180.0f);
  EXPECT_EQ(addRotation(r, 15.0f), -165.0f);
  EXPECT_EQ(addRotation(-180.0f + 15.0f, -15.0f), 180.0f);
  EXPECT_EQ(addRotation(170.0f, 380.0f), -170.0f);
}

}  // namespace
}  // namespace shadelab::viewer
