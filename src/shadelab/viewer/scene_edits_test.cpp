// Saving the viewer's edits: the scene written for them loads again into the same prepared
// scene (materials item for item, lights, camera, render settings), through the file format
// and the import layer as the viewer loads it; what the format cannot hold is reported.
#include <shadelab/viewer/scene_edits.h>

#include <shadelab/core/image_io.h>
#include <shadelab/import/model_library.h>
#include <shadelab/scene/presets.h>
#include <shadelab/scene/scene_json.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

namespace shadelab::viewer {
namespace {

namespace fs = std::filesystem;

scene::Object primitive(const std::string& name, const std::string& material, float x) {
  scene::Object o;
  o.name = name;
  o.mesh = scene::PrimitiveSpec{};
  o.material = material;
  o.transform.translate = {x, 0.0f, 0.0f};
  return o;
}

scene::Object modelFile(const std::string& name, const fs::path& file, float x) {
  scene::Object o;
  o.name = name;
  o.mesh = scene::FileMeshSpec{file};
  o.transform.translate = {x, 0.0f, 0.0f};
  return o;
}

// Two triangles in two materials (two parts), and a textured quad.
void writeModels(const fs::path& dir) {
  test::writeTextFile(dir / "two.mtl", "newmtl red\nKd 0.8 0.1 0.1\nnewmtl blue\nKd 0.1 0.1 0.8\n");
  test::writeTextFile(
      dir / "two.obj",
      "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl red\nf 1 2 3\nusemtl blue\nf 2 4 3\n");
  Image tex(2, 2, glm::vec4(0.5f, 0.7f, 0.2f, 1.0f));
  writePng(dir / "tex.png", tex);
  test::writeTextFile(dir / "tex.mtl", "newmtl t\nKd 1 1 1\nmap_Kd tex.png\n");
  test::writeTextFile(dir / "tex.obj",
                      "mtllib tex.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl t\nf 1/1 2/2 3/3\n");
}

struct Loaded {
  scene::Scene scene;
  scene::PreparedScene prepared;
};

// As the viewer loads a file: the scene format, then the import layer for the models.
Loaded load(const fs::path& file) {
  Loaded l;
  l.scene = scene::loadSceneFile(file);
  import::ModelLibrary library;
  l.prepared = library.prepare(l.scene);
  return l;
}

std::vector<scene::Material> materialsOf(const scene::PreparedScene& p) {
  std::vector<scene::Material> out;
  for (const scene::DrawItem& item : p.items) out.push_back(item.material);
  return out;
}

fs::path save(const SceneToSave& s, const fs::path& file) {
  scene::Scene copy = s.scene;
  copy.sourceFile = file;
  test::writeTextFile(file, scene::sceneToJsonText(copy));
  return file;
}

TEST(SceneEdits, MaterialsLightsAndCameraReloadEqual) {
  test::TempDir dir;
  writeModels(dir.path());
  scene::Scene s;
  s.materials["m"] = scene::Material{};
  s.materials["n"] = *scene::materialPreset("jade");
  s.objects = {primitive("a", "m", 0.0f),
               primitive("b", "m", 2.0f),
               primitive("c", "n", 4.0f),
               primitive("d", "m", 6.0f),
               primitive("gold ball", "gold", 8.0f),
               primitive("plain", "", 10.0f),
               modelFile("two", dir / "two.obj", 12.0f)};
  scene::Light l;
  l.type = shading::LIGHT_POINT;
  l.position = {1.0f, 2.0f, 3.0f};
  s.lights = {l};
  s.sourceFile = dir / "scene.json";
  test::writeTextFile(s.sourceFile, scene::sceneToJsonText(s));
  Loaded before = load(s.sourceFile);
  ASSERT_EQ(before.prepared.items.size(), 8u);  // six primitives, the model's two parts

  scene::PreparedScene edited = before.prepared;
  scene::Material shared = edited.items[0].material;
  shared.diffuse = {0.2f, 0.9f, 0.3f};
  edited.items[0].material = edited.items[1].material = shared;                            // a and b alike; d keeps "m"
  edited.items[2].material.shininess = 77.0f;                                              // c: n's only user
  edited.items[4].material.roughness = 0.9f;                                               // the preset's user
  edited.items[5].material.emissive = {0.1f, 0.0f, 0.0f};                                  // no material of its own
  for (std::size_t i : {6, 7}) edited.items[i].material = *scene::materialPreset("ruby");  // the model, alike
  edited.lights[0].intensity = 3.5f;
  edited.lights.push_back(scene::Light{});
  ViewState view;
  view.camera.position = {4.0f, 3.0f, 9.0f};
  view.camera.target = {1.0f, 0.5f, 0.0f};
  view.camera.fovY = 38.0f;
  view.background = {0.1f, 0.2f, 0.3f};
  view.exposure = 1.7f;
  view.samples = 4;
  view.shading = scene::Shading::Gouraud;
  view.interpolation = scene::Interpolation::Screen;

  const SceneToSave out = sceneWithEdits(before.scene, materialsOf(before.prepared), edited, view);
  EXPECT_TRUE(out.unsaved.empty());
  const Loaded after = load(save(out, dir / "saved.json"));
  ASSERT_EQ(after.prepared.items.size(), edited.items.size());
  for (std::size_t i = 0; i < edited.items.size(); ++i)
    EXPECT_TRUE(after.prepared.items[i].material == edited.items[i].material) << "item " << i;
  // The shared entry stays where its users stayed alike; new entries where they parted.
  EXPECT_TRUE(out.scene.materials.at("m") == before.scene.materials.at("m"));  // d still uses it
  EXPECT_EQ(out.scene.objects[3].material, "m");
  EXPECT_NE(out.scene.objects[0].material, "m");
  EXPECT_EQ(out.scene.objects[0].material, out.scene.objects[1].material);
  EXPECT_EQ(out.scene.objects[2].material, "n");
  EXPECT_EQ(out.scene.objects[4].material, "gold ball");
  EXPECT_EQ(out.scene.objects[5].material, "plain");
  ASSERT_EQ(after.prepared.lights.size(), 2u);
  EXPECT_EQ(after.prepared.lights[0].intensity, 3.5f);
  EXPECT_EQ(after.prepared.lights[0].position, l.position);
  EXPECT_EQ(after.prepared.camera.position, view.camera.position);
  EXPECT_EQ(after.prepared.camera.target, view.camera.target);
  EXPECT_EQ(after.prepared.camera.fovY, 38.0f);
  EXPECT_EQ(after.prepared.render.background, view.background);
  EXPECT_EQ(after.prepared.render.exposure, 1.7f);
  EXPECT_EQ(after.prepared.render.samples, 4);
  EXPECT_EQ(after.prepared.render.shading, scene::Shading::Gouraud);
  EXPECT_EQ(after.prepared.render.interpolation, scene::Interpolation::Screen);
  // Saved twice, the same text: nothing drifts.
  const SceneToSave again = sceneWithEdits(after.scene, materialsOf(after.prepared), after.prepared, view);
  scene::Scene a = out.scene, b = again.scene;
  a.sourceFile = b.sourceFile = dir / "x.json";
  EXPECT_EQ(scene::sceneToJsonText(a), scene::sceneToJsonText(b));
}

TEST(SceneEdits, SaysWhatTheFormatCannotHold) {
  test::TempDir dir;
  writeModels(dir.path());
  scene::Scene s;
  s.objects = {modelFile("two", dir / "two.obj", 0.0f), modelFile("textured", dir / "tex.obj", 2.0f)};
  s.sourceFile = dir / "scene.json";
  test::writeTextFile(s.sourceFile, scene::sceneToJsonText(s));
  const Loaded before = load(s.sourceFile);
  ASSERT_EQ(before.prepared.items.size(), 3u);
  ASSERT_NE(before.prepared.items[2].textures, nullptr);
  scene::PreparedScene edited = before.prepared;
  edited.items[0].material.shininess = 5.0f;  // one part of two
  edited.items[2].material.diffuse = {0.3f, 0.3f, 0.3f};
  const SceneToSave out = sceneWithEdits(before.scene, materialsOf(before.prepared), edited, ViewState{});
  ASSERT_EQ(out.unsaved.size(), 2u);
  EXPECT_NE(out.unsaved[0].find("objects[0] ('two'): its parts' materials were edited apart"), std::string::npos);
  EXPECT_NE(out.unsaved[1].find("objects[1] ('textured'): its material is the model file's, with textures"),
            std::string::npos);
  // Both keep the file's materials and textures.
  EXPECT_EQ(out.scene.objects[0].material, "");
  EXPECT_EQ(out.scene.objects[1].material, "");
  const Loaded after = load(save(out, dir / "saved.json"));
  EXPECT_TRUE(after.prepared.items[0].material == before.prepared.items[0].material);
  EXPECT_NE(after.prepared.items[2].textures, nullptr);
}

TEST(SceneEdits, AnExactSceneShownAsPhongStaysExact) {
  scene::Scene s;
  s.render.shading = scene::Shading::Exact;
  const scene::PreparedScene p = scene::prepareScene(s);
  ViewState view;
  view.shading = scene::Shading::Phong;
  EXPECT_EQ(sceneWithEdits(s, {}, p, view).scene.render.shading, scene::Shading::Exact);
  view.shading = scene::Shading::Flat;
  EXPECT_EQ(sceneWithEdits(s, {}, p, view).scene.render.shading, scene::Shading::Flat);
}

}  // namespace
}  // namespace shadelab::viewer
