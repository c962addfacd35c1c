// The `shadelab` command against hostile scene files, command lines and output paths
// (issue 23): bounded work and memory, messages naming the file and JSON path, the
// documented exit codes, and no partial output.
#include "support/test_support.h"

#include <shadelab/core/image_io.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace shadelab {
namespace {

using testing::HasSubstr;
using testing::Not;
namespace fs = std::filesystem;

bool hasNoTemporaryFile(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return false;
  return true;
}

// `{"camera": [[[[...]]]]}` 100,000 deep (200 kB) crashed with SIGSEGV.
TEST(CliHardening, DeeplyNestedJsonIsBadInputWithAShortMessage) {
  test::TempDir dir;
  test::writeTextFile(dir / "deep.json", "{\"camera\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
  const auto r = test::runShadelab("render " + (dir / "deep.json").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("deep.json: camera[0][0]"));
  EXPECT_THAT(r.output, HasSubstr("nested deeper than 32 levels"));
  EXPECT_LT(r.output.size(), 400u);
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}

// A 1.1 kB scene of 20 icospheres at subdivision 9 ran the machine out of memory: one
// budget covers the render, and the error names the scene file, the JSON path and the flag.
TEST(CliHardening, OneBudgetCoversTheWholeScene) {
  test::TempDir dir;
  std::string objects;
  for (int i = 0; i < 20; ++i)
    objects += std::string(i ? "," : "") + R"({"mesh": {"primitive": "icosphere", "subdivisions": 9}})";
  test::writeTextFile(dir / "spheres.json", R"({"objects": [)" + objects + "]}");
  const auto r = test::runShadelab("render " + (dir / "spheres.json").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("spheres.json: objects[9].mesh: 5.24M triangles and 47.2M elsewhere in the scene; "
                                  "the limit is 50M (raise it with --max-triangles)"));
  EXPECT_FALSE(fs::exists(dir / "out.png"));
  // The flags apply to primitives and model files alike.
  test::writeTextFile(dir / "cubes.json", R"({"objects": [{"mesh": {"primitive": "cube"}}, {"mesh": {"primitive": "cube"}}]})");
  const auto small = test::runShadelab("render " + (dir / "cubes.json").string() + " --max-triangles 20 -o " +
                                       (dir / "out.png").string());
  EXPECT_EQ(small.exitCode, 3) << small.output;
  EXPECT_THAT(small.output, HasSubstr("cubes.json: objects[1].mesh: 12 triangles and 12 elsewhere in the scene; the limit is 20"));
  test::writeTextFile(dir / "tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  test::writeTextFile(dir / "two.json", R"({"objects": [{"mesh": {"primitive": "cube"}}, {"mesh": {"file": "tet.obj"}}]})");
  const auto file = test::runShadelab("render " + (dir / "two.json").string() + " --max-triangles 15 -o " +
                                      (dir / "out.png").string());
  EXPECT_EQ(file.exitCode, 3) << file.output;
  EXPECT_THAT(file.output, HasSubstr("two.json: objects[1].mesh.file: " + (dir / "tet.obj").string() +
                                     ": f: 4 triangles and 12 elsewhere in the scene; the limit is 15"));
  EXPECT_EQ(test::runShadelab("render " + (dir / "two.json").string() + " --max-triangles 16 --width 32 --height 32 -o " +
                              (dir / "out.png").string())
                .exitCode,
            0);
}

// A mesh file that cannot be read names the scene file and objects[i].mesh.file.
TEST(CliHardening, ABadMeshFileNamesTheSceneAndThePath) {
  test::TempDir dir;
  test::writeTextFile(dir / "s.json", R"({"objects": [{"mesh": {"primitive": "cube"}}, {"mesh": {"file": "gone.obj"}}]})");
  const auto r = test::runShadelab("render " + (dir / "s.json").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr((dir / "s.json").string() + ": objects[1].mesh.file: " + (dir / "gone.obj").string()));
  test::writeTextFile(dir / "bad.obj", "v 0 0 0\nf 1 2 3\n");
  test::writeTextFile(dir / "s.json", R"({"objects": [{"mesh": {"file": "bad.obj"}}]})");
  const auto bad = test::runShadelab("render " + (dir / "s.json").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(bad.exitCode, 3) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr((dir / "s.json").string() + ": objects[0].mesh.file: " + (dir / "bad.obj").string() + ":2:"));
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}

}  // namespace
}  // namespace shadelab
