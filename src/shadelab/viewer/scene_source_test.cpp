#include <shadelab/viewer/scene_source.h>

#include <shadelab/core/error.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/scene_json.h>

#include "support/test_support.h"

#include <gtest/gtest.h>

#include <thread>

namespace shadelab::viewer {
namespace {

std::string errorOf(const std::filesystem::path& p) {
  try {
    import::ModelLibrary library;
    loadViewerScene(p, library);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  return "";
}

TEST(SceneSource, NoFileIsTheDefaultScene) {
  import::ModelLibrary library;
  const scene::Scene s = loadViewerScene("", library);
  EXPECT_EQ(s.objects.size(), scene::defaultScene().objects.size());
  EXPECT_EQ(scene::sceneToJsonText(s), scene::sceneToJsonText(scene::defaultScene()));
}

TEST(SceneSource, LoadsASceneFile) {
  test::TempDir dir;
  test::writeTextFile(dir / "s.json", scene::sceneToJsonText(scene::sphereScene()));
  import::ModelLibrary library;
  const scene::Scene s = loadViewerScene(dir / "s.json", library);
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.sourceFile, dir / "s.json");
}

TEST(SceneSource, ErrorsNameTheFileAndTheProblem) {
  test::TempDir dir;
  EXPECT_EQ(errorOf(dir / "missing.json"), (dir / "missing.json").string() + ": no such file");
  test::writeTextFile(dir / "notes.txt", "hello");
  EXPECT_EQ(errorOf(dir / "notes.txt"),
            (dir / "notes.txt").string() +
                ": unknown file type '.txt' (expected .json, .obj, .gltf, .glb, .ply, .stl or .off)");
  test::writeTextFile(dir / "bad.json", "{ \"camera\": 3 }");
  EXPECT_NE(errorOf(dir / "bad.json").find("bad.json"), std::string::npos);
  EXPECT_NE(errorOf(dir.path()).find("is a folder"), std::string::npos);
}

TEST(SceneSource, LoadsAModelFramedInItsOwnScene) {
  test::TempDir dir;
  // A tetrahedron, counter-clockwise from outside.
  test::writeTextFile(dir / "tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  import::ModelLibrary library;
  const scene::Scene s = loadViewerScene(dir / "tet.obj", library);
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<scene::FileMeshSpec>(s.objects[0].mesh));
  const scene::PreparedScene p = library.prepare(s);
  EXPECT_EQ(p.triangleCount(), 4u);
  EXPECT_FALSE(s.lights.empty());  // the model scene brings its light rig
}

TEST(FileWatch, SeesEachChangeOnceAndAReappearance) {
  test::TempDir dir;
  const auto p = dir / "s.json";
  test::writeTextFile(p, "1");
  FileWatch w(p);
  EXPECT_FALSE(w.changed());
  test::writeTextFile(p, "22");  // another size: a change even within the clock's resolution
  EXPECT_TRUE(w.changed());
  EXPECT_FALSE(w.changed());
  std::filesystem::remove(p);
  EXPECT_FALSE(w.changed());  // missing is not a change to reload
  test::writeTextFile(p, "22");
  EXPECT_TRUE(w.changed());
  FileWatch none;
  EXPECT_FALSE(none.changed());
}

}  // namespace
}  // namespace shadelab::viewer
