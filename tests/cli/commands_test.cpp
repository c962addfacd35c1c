// The command line as issue 20 has it: errors in one voice (the `shadelab:` prefix, a "did
// you mean" for commands, flags, flag values and presets), a missing model file named with
// the scene and the JSON path, warnings that name the file once, `render` of the exact
// ground truth, `--stats` in wall time, `figure` of a user's model, `scene` of a model.
#include "support/test_support.h"

#include <shadelab/core/image_io.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <glm/ext/vector_double2.hpp>
#include <glm/geometric.hpp>

#include <filesystem>
#include <regex>

namespace shadelab {
namespace {

using testing::HasSubstr;
using testing::Not;
namespace fs = std::filesystem;

// A tetrahedron around the origin.
const char* kTetrahedron = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

TEST(CliVoice, MisspeltCommandsFlagsAndValuesGetASuggestion) {
  test::TempDir dir;
  const std::string out = " -o " + (dir / "a.png").string();
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"rendr", "shadelab: unknown command 'rendr'; did you mean 'render'? (commands: render, figure, scene"},
      {"", "shadelab: a command is required: render, figure, scene"},
      {"render --shading phnog" + out,
       "shadelab: --shading: expected one of 'flat', 'gouraud', 'phong', 'exact', got 'phnog'; did you mean 'phong'?"},
      {"render --model cook-torance" + out, "got 'cook-torance'; did you mean 'cook-torrance'?"},
      {"render --material goldd" + out, "shadelab: --material: unknown preset 'goldd'; did you mean 'gold'?"},
      {"render --shadng phong" + out,
       "shadelab: unknown flag '--shadng' for `shadelab render`; did you mean '--shading'?"},
      {"render --backend cpuu" + out,
       "shadelab: --backend: expected one of 'gl', 'cpu', got 'cpuu'; did you mean 'cpu'?"},
      {"scene defualt", "shadelab: scene 'defualt': no such built-in scene or file; did you mean 'default'?"},
  };
  for (const Case& c : cases) {
    const auto r = test::runShadelab(c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message)) << c.args;
    EXPECT_THAT(r.output, Not(HasSubstr("Run with --help"))) << "CLI11's own voice: " << c.args;
  }
  EXPECT_FALSE(fs::exists(dir / "a.png"));
}

TEST(CliVoice, MoreSamplesThanTheDriverAllowsSaysWhatItAllows) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  test::TempDir dir;
  const auto info = test::runShadelab("info");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(info.output, m, std::regex("max MSAA: +([0-9]+) samples"))) << info.output;
  if (std::stoi(m[1]) >= 8) GTEST_SKIP() << "this driver allows 8 samples";
  const auto r = test::runShadelab("render --samples 8 --width 16 --height 16 -o " + (dir / "a.png").string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("shadelab: --samples 8: "));
  EXPECT_THAT(r.output, HasSubstr("supports at most " + std::string(m[1]) + " samples per pixel"));
  EXPECT_THAT(r.output, HasSubstr("--backend cpu"));
  EXPECT_FALSE(fs::exists(dir / "a.png"));
  const auto cpu =
      test::runShadelab("render --backend cpu --samples 8 --width 16 --height 16 -o " + (dir / "a.png").string());
  EXPECT_EQ(cpu.exitCode, 0) << cpu.output;
}

TEST(CliVoice, AMissingModelFileNamesTheSceneAndTheJsonPath) {
  test::TempDir dir;
  test::writeTextFile(dir / "scene.json",
                      R"({"objects": [{"mesh": {"primitive": "cube"}}, {"mesh": {"file": "gone.obj"}}]})");
  const auto r = test::runShadelab("render " + (dir / "scene.json").string() + " -o " + (dir / "a.png").string());
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("shadelab: " + (dir / "scene.json").string() +
                                  ": objects[1].mesh.file: " + (dir / "gone.obj").string() + ": cannot open"));
  EXPECT_FALSE(fs::exists(dir / "a.png"));
}

TEST(CliVoice, AWarningNamesTheFileOnce) {
  test::TempDir dir;
  const fs::path obj = dir / "t.obj";
  test::writeTextFile(obj, std::string("mtllib missing.mtl\n") + kTetrahedron);
  const auto r = test::runShadelab("render --backend cpu --width 16 --height 16 " + obj.string() + " -o " +
                                   (dir / "a.png").string());
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_THAT(r.output,
              HasSubstr("shadelab: warning: " + obj.string() + ":1: material library 'missing.mtl' not found"));
  EXPECT_THAT(r.output, Not(HasSubstr(obj.string() + ": " + obj.string())));
}

// The exact ground truth through `render`: an orthographic view of the unit sphere, whose
// silhouette is the circle of radius 1 (0.4 of the height here, 40 pixels); a 4-stack polygon
// sphere's Phong render is inside it.
TEST(CliExact, RendersTheTrueSurface) {
  test::TempDir dir;
  test::writeTextFile(dir / "sphere.json", R"({
    "camera": {"projection": "orthographic", "position": [0, 0, 5], "height": 2.5},
    "lights": [{"type": "ambient", "intensity": 1}],
    "objects": [{"mesh": {"primitive": "uv-sphere", "stacks": 4, "slices": 8}}],
    "render": {"width": 100, "height": 100, "shading": "exact"}})");
  const auto exact =
      test::runShadelab("render " + (dir / "sphere.json").string() + " --stats -o " + (dir / "e.png").string());
  ASSERT_EQ(exact.exitCode, 0) << exact.output;
  EXPECT_THAT(exact.output, HasSubstr("(exact: ray cast on the CPU)"));
  const auto phong = test::runShadelab("render " + (dir / "sphere.json").string() +
                                       " --shading phong --backend cpu -o " + (dir / "p.png").string());
  ASSERT_EQ(phong.exitCode, 0) << phong.output;
  auto outsideTheCircle = [](const Image& img) {
    int wrong = 0, covered = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) {
        const double r = glm::length(glm::dvec2(x + 0.5 - 50.0, y + 0.5 - 50.0)) / 40.0;
        const bool lit = img.at(x, y).x > 0.0f;
        covered += lit;
        if (std::abs(r - 1.0) > 0.03) wrong += lit != (r < 1.0);  // away from the edge pixels
      }
    return std::make_pair(wrong, covered);
  };
  const auto [exactWrong, exactCovered] = outsideTheCircle(readImage(dir / "e.png"));
  EXPECT_EQ(exactWrong, 0);
  EXPECT_NEAR(exactCovered, 3.14159265 * 40 * 40, 40);
  EXPECT_GT(outsideTheCircle(readImage(dir / "p.png")).first, 150);  // the polygon is visibly smaller (240)
  // --shading exact does the same for a scene that asks for another shading.
  const auto flag =
      test::runShadelab("render " + (dir / "sphere.json").string() + " --shading exact -o " + (dir / "f.png").string());
  ASSERT_EQ(flag.exitCode, 0) << flag.output;
  EXPECT_EQ(outsideTheCircle(readImage(dir / "f.png")).first, 0);
  // What the exact renderer cannot ray cast is bad input, named.
  test::writeTextFile(dir / "pyramid.json", R"({"objects": [{"mesh": {"primitive": "pyramid"}}]})");
  const auto pyramid = test::runShadelab("render " + (dir / "pyramid.json").string() + " --shading exact -o " +
                                         (dir / "y.png").string());
  EXPECT_EQ(pyramid.exitCode, 3) << pyramid.output;
  EXPECT_THAT(pyramid.output, HasSubstr("pyramid"));
  EXPECT_FALSE(fs::exists(dir / "y.png"));
}

TEST(CliStats, FrameTimeIsWallTimeAndGpuTimeOnlyWhereMeasured) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  test::TempDir dir;
  const auto r = test::runShadelab("render --stats --width 64 --height 48 -o " + (dir / "a.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("frame: ([0-9.]+) ms wall \\(gl backend\\)"))) << r.output;
  EXPECT_GT(std::stod(m[1]), 0.01);  // llvmpipe's timer query read 0.00 ms here
  const auto info = test::runShadelab("info");
  if (info.output.find("llvmpipe") != std::string::npos) {
    EXPECT_THAT(r.output, HasSubstr("no GPU time"));
    EXPECT_THAT(r.output, Not(HasSubstr("GPU 0.0")));
  }
  const auto cpu =
      test::runShadelab("render --stats --backend cpu --width 64 --height 48 -o " + (dir / "a.png").string());
  ASSERT_TRUE(std::regex_search(cpu.output, m, std::regex("frame: ([0-9.]+) ms wall \\(cpu backend\\)\n")))
      << cpu.output;
}

TEST(CliFigure, ShowsAUsersModelInTheThreeShadings) {
  test::TempDir dir;
  test::writeTextFile(dir / "tet.obj", kTetrahedron);
  const auto r = test::runShadelab("figure " + (dir / "tet.obj").string() + " --backend cpu --panel-size 96 -o " +
                                   (dir / "f.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Image f = readImage(dir / "f.png");
  // One row of three panels as wide as the model's scene (4:3), with a title and labels.
  EXPECT_GT(f.width(), 3 * 128);
  EXPECT_LT(f.height(), 96 + 100);
  const auto both =
      test::runShadelab("figure " + (dir / "tet.obj").string() + " --materials -o " + (dir / "g.png").string());
  EXPECT_EQ(both.exitCode, 2) << both.output;
  EXPECT_THAT(both.output, HasSubstr("shadelab: --materials draws built-in scenes"));
}

// `scene MODEL` prints the scene shadelab builds for the model: rendered, it is the model's
// render, pixel for pixel.
TEST(CliScene, PrintsTheSceneOfAModel) {
  test::TempDir dir;
  test::writeTextFile(dir / "tet.obj", kTetrahedron);
  const auto printed = test::runShell("cd '" + dir.path().string() + "' && '" SHADELAB_BINARY_PATH "' scene tet.obj");
  ASSERT_EQ(printed.exitCode, 0) << printed.output;
  EXPECT_THAT(printed.output, HasSubstr("\"file\": \"tet.obj\""));
  test::writeTextFile(dir / "tet.json", printed.output);
  const std::string size = " --backend cpu --width 80 --height 60 -o ";
  ASSERT_EQ(test::runShadelab("render " + (dir / "tet.json").string() + size + (dir / "a.png").string()).exitCode, 0);
  ASSERT_EQ(test::runShadelab("render " + (dir / "tet.obj").string() + size + (dir / "b.png").string()).exitCode, 0);
  const Image a = readImage(dir / "a.png"), b = readImage(dir / "b.png");
  ASSERT_EQ(a.width(), b.width());
  EXPECT_EQ(a.pixels(), b.pixels());
  double lit = 0.0;
  for (const glm::vec4& p : a.pixels()) lit += p.x;
  EXPECT_GT(lit, 10.0);  // the model is in view
}

// --environment: a model's default studio replaced or removed, and an environment given to a
// scene without one.
TEST(CliEnvironment, ReplacesRemovesOrAddsTheEnvironmentLight) {
  test::TempDir dir;
  test::writeTextFile(dir / "tet.obj", kTetrahedron);
  const std::string model = "render " + (dir / "tet.obj").string() + " --backend cpu --width 80 --height 60 -o ";
  ASSERT_EQ(test::runShadelab(model + (dir / "studio.png").string()).exitCode, 0);
  const auto none = test::runShadelab(model + (dir / "none.png").string() + " --environment none");
  ASSERT_EQ(none.exitCode, 0) << none.output;
  // Without the environment only the key light is left: light only adds, so no pixel is
  // brighter, and the faces the key does not reach go black.
  const Image studio = readImage(dir / "studio.png"), keyOnly = readImage(dir / "none.png");
  double sumStudio = 0.0, sumKey = 0.0;
  for (std::size_t i = 0; i < studio.pixels().size(); ++i) {
    EXPECT_LE(keyOnly.pixels()[i].x, studio.pixels()[i].x + 1.0f / 255.0f) << i;
    sumStudio += studio.pixels()[i].x;
    sumKey += keyOnly.pixels()[i].x;
  }
  EXPECT_LT(sumKey, 0.8 * sumStudio);

  // A scene with no lights at all, a white lambert sphere: `--environment uniform` adds the
  // white furnace of radiance 1, in which a white diffuse surface reflects exactly 1
  // (docs/environment.md), so every pixel of the sphere is white.
  test::writeTextFile(dir / "s.json", R"({"lights": [], "materials": {"white": {"model": "lambert",
    "ambient": [0, 0, 0], "diffuse": [1, 1, 1]}}, "objects": [{"mesh": {"primitive": "uv-sphere"},
    "material": "white"}], "camera": {"position": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]}})");
  const std::string sceneRender =
      "render " + (dir / "s.json").string() + " --backend cpu --width 64 --height 64 --environment uniform -o ";
  const auto furnace = test::runShadelab(sceneRender + (dir / "furnace.png").string());
  ASSERT_EQ(furnace.exitCode, 0) << furnace.output;
  const Image f = readImage(dir / "furnace.png");
  EXPECT_NEAR(f.at(32, 32).x, 1.0f, 1.0f / 255.0f);
  EXPECT_NEAR(f.at(20, 40).y, 1.0f, 1.0f / 255.0f);
  EXPECT_NEAR(f.at(1, 1).z, 1.0f, 1.0f / 255.0f);  // an added light's defaults: it shows as the background

  // A missing map is a usage error that names the flag and writes nothing.
  const auto missing = test::runShadelab(model + (dir / "x.png").string() + " --environment nosuch.hdr");
  EXPECT_EQ(missing.exitCode, 2) << missing.output;
  EXPECT_THAT(missing.output, HasSubstr("--environment: nosuch.hdr: no such file"));
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}
}  // namespace
}  // namespace shadelab
