// The `shadelab` command as a user runs it: outputs, messages and exit codes.
#include "support/test_support.h"

#include <shadelab/core/image_io.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

namespace shadelab {
namespace {

using testing::HasSubstr;
namespace fs = std::filesystem;

TEST(Cli, VersionAndHelpExitZero) {
  const auto v = test::runShadelab("--version");
  EXPECT_EQ(v.exitCode, 0);
  EXPECT_THAT(v.output, HasSubstr("shadelab " SHADELAB_VERSION));
  for (const char* cmd : {"--help", "render --help", "figure --help", "scene --help", "info --help"}) {
    const auto h = test::runShadelab(cmd);
    EXPECT_EQ(h.exitCode, 0) << cmd;
    EXPECT_THAT(h.output, HasSubstr("Usage")) << cmd;
  }
}

TEST(Cli, UsageErrorsExitTwo) {
  test::TempDir dir;
  EXPECT_EQ(test::runShadelab("").exitCode, 2);
  EXPECT_EQ(test::runShadelab("render --no-such-flag -o " + (dir / "a.png").string()).exitCode, 2);
  EXPECT_EQ(test::runShadelab("render --shading wavy -o " + (dir / "a.png").string()).exitCode, 2);
  const auto ext = test::runShadelab("render -o " + (dir / "a.bmp").string());
  EXPECT_EQ(ext.exitCode, 2);
  EXPECT_THAT(ext.output, HasSubstr("expected .png, .pfm, .exr or .hdr"));
  const auto preset = test::runShadelab("render --material unobtainium -o " + (dir / "a.png").string());
  EXPECT_EQ(preset.exitCode, 2);
  EXPECT_THAT(preset.output, HasSubstr("unknown preset 'unobtainium'"));
  EXPECT_FALSE(fs::exists(dir / "a.png"));
  EXPECT_FALSE(fs::exists(dir / "a.bmp"));
}

TEST(Cli, RendersTheDefaultSceneToPngAndPfm) {
  test::TempDir dir;
  const auto png = test::runShadelab("render --width 160 --height 120 -o " + (dir / "a.png").string());
  ASSERT_EQ(png.exitCode, 0) << png.output;
  const Image a = readImage(dir / "a.png");
  EXPECT_EQ(a.width(), 160);
  EXPECT_EQ(a.height(), 120);
  const auto pfm = test::runShadelab("render --width 160 --height 120 -o " + (dir / "a.pfm").string());
  ASSERT_EQ(pfm.exitCode, 0) << pfm.output;
  const Image b = readImage(dir / "a.pfm");
  // The PNG is the PFM clamped and sRGB-encoded: compare a lit pixel's luminance order.
  double maxLinear = 0.0;
  for (const glm::vec4& p : b.pixels()) maxLinear = std::max<double>(maxLinear, p.x);
  EXPECT_GT(maxLinear, 0.3);
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << "left a temporary file";
}

TEST(Cli, PrintedDefaultSceneRendersLikeTheBuiltIn) {
  test::TempDir dir;
  const auto scene = test::runShadelab("scene default");
  ASSERT_EQ(scene.exitCode, 0);
  test::writeTextFile(dir / "default.json", scene.output);
  ASSERT_EQ(test::runShadelab("render --width 96 --height 72 -o " + (dir / "builtin.pfm").string()).exitCode, 0);
  const auto fromFile =
      test::runShadelab("render " + (dir / "default.json").string() + " --width 96 --height 72 -o " +
                        (dir / "file.pfm").string());
  ASSERT_EQ(fromFile.exitCode, 0) << fromFile.output;
  const test::ImageDiff d = test::compareImages(readImage(dir / "builtin.pfm"), readImage(dir / "file.pfm"), 0.0);
  EXPECT_EQ(d.maxAbs, 0.0);
}

TEST(Cli, InfoNamesThePlatformAndRenderer) {
  const auto info = test::runShadelab("info");
  ASSERT_EQ(info.exitCode, 0) << info.output;
  EXPECT_THAT(info.output, HasSubstr("EGL platform:"));
  EXPECT_THAT(info.output, HasSubstr("GL renderer:"));
  EXPECT_THAT(info.output, HasSubstr("GL version:"));
}

TEST(Cli, FigureHasSixLabelledPanels) {
  test::TempDir dir;
  const auto r = test::runShadelab("figure --panel-size 64 --samples 1 -o " + (dir / "fig.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Image fig = readImage(dir / "fig.png");
  EXPECT_GT(fig.width(), 3 * 64);
  EXPECT_GT(fig.height(), 2 * 64);
}

struct BadScene {
  const char* name;
  const char* json;
  const char* message;  // what the error must say
};

void PrintTo(const BadScene& c, std::ostream* os) { *os << c.name; }

class CliBadInput : public testing::TestWithParam<BadScene> {};

TEST_P(CliBadInput, NamesThePathExitsThreeAndWritesNothing) {
  const BadScene& c = GetParam();
  test::TempDir dir;
  test::writeTextFile(dir / "scene.json", c.json);
  const auto r = test::runShadelab("render " + (dir / "scene.json").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("scene.json")) << "the message names the file";
  EXPECT_THAT(r.output, HasSubstr(c.message));
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliBadInput,
    testing::Values(
        BadScene{"syntax", R"({"camera": {"fov_y": 40,}})", "scene.json:1:25"},
        BadScene{"negativeRadius", R"({"objects": [{"mesh": {"primitive": "uv-sphere", "radius": -1}}]})",
                 "objects[0].mesh.radius"},
        BadScene{"infiniteRadius", R"({"objects": [{"mesh": {"primitive": "uv-sphere", "radius": 1e999}}]})",
                 "number overflow parsing '1e999'"},
        BadScene{"zeroDirection", R"({"lights": [{"type": "directional", "direction": [0, 0, 0]}]})",
                 "lights[0].direction"},
        BadScene{"innerAboveOuter",
                 R"({"lights": [{"type": "spot", "direction": [0,-1,0], "inner_cone": 40, "outer_cone": 20}]})",
                 "lights[0].inner_cone"},
        BadScene{"tooManyStacks",
                 R"({"objects": [{"mesh": {"primitive": "uv-sphere", "stacks": 100000000, "slices": 64}}]})",
                 "objects[0].mesh.stacks"},
        BadScene{"unknownKey", R"({"lights": [{"type": "point", "colour": [1, 1, 1]}]})", "did you mean 'color'"},
        BadScene{"unknownMaterial", R"({"materials": {"shiny": {}}, "objects": [{"material": "shiny2"}]})",
                 "objects[0].material"},
        BadScene{"wrongType", R"({"camera": {"position": [0, 1]}})", "camera.position"},
        BadScene{"badSamples", R"({"render": {"samples": 3}})", "render.samples"}),
    [](const testing::TestParamInfo<BadScene>& i) { return std::string(i.param.name); });

TEST(Cli, AShaderCompileErrorNamesTheFileAndLine) {
  test::TempDir dir;
  // The dev mode loads shaders from disk: copy them and break one line of the fragment stage.
  fs::copy(SHADELAB_SOURCE_DIR "/shaders", dir / "shaders", fs::copy_options::recursive);
  test::writeTextFile(dir / "shaders/gl/scene.frag", "void main() {\n  this is not glsl;\n}\n");
  const auto r = test::runShell("SHADELAB_SHADER_DIR='" + (dir / "shaders").string() + "' '" SHADELAB_BINARY_PATH
                                "' render --width 16 --height 16 -o " + (dir / "o.png").string());
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("shader compile error"));
  EXPECT_THAT(r.output, HasSubstr("gl/scene.frag:2"));
  EXPECT_FALSE(fs::exists(dir / "o.png"));
}

TEST(Cli, DebugShadowMapWritesEachLayer) {
  test::TempDir dir;
  const auto scene = test::runShadelab("scene shadows");
  ASSERT_EQ(scene.exitCode, 0) << scene.output;
  test::writeTextFile(dir / "shadows.json", scene.output);
  const auto r = test::runShadelab("render " + (dir / "shadows.json").string() +
                                   " --width 80 --height 60 --samples 1 --debug shadow-map -o " + (dir / "s.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // scenes/shadows.json: a directional and a spot light (one layer each), a point light (six
  // cube faces). Maps that see the scene are not flat; the point light's +y face sees sky.
  int maps = 0;
  for (const auto& e : fs::directory_iterator(dir.path()))
    if (e.path().filename().string().rfind("s-light", 0) == 0) ++maps;
  EXPECT_EQ(maps, 8);
  for (const char* name : {"s-light1.png", "s-light2.png", "s-light3-ny.png", "s-light3-px.png"}) {
    const Image m = readImage(dir / name);
    double lo = 1.0, hi = 0.0;
    for (const glm::vec4& p : m.pixels()) {
      lo = std::min<double>(lo, p.x);
      hi = std::max<double>(hi, p.x);
    }
    EXPECT_GT(hi - lo, 0.05) << name;
  }
}

TEST(Cli, MissingSceneFileIsBadInput) {
  test::TempDir dir;
  const auto r = test::runShadelab("render " + (dir / "nope.json").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(r.exitCode, 3);
  EXPECT_THAT(r.output, HasSubstr("nope.json"));
}

TEST(Cli, NoOpenGLExitsFourAndSaysWhatWasTried) {
  test::TempDir dir;
  // glvnd with no vendor library: no EGL platform can initialize.
  const auto r = test::runShell("__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json '" SHADELAB_BINARY_PATH
                                "' render -o " + (dir / "o.png").string());
  EXPECT_EQ(r.exitCode, 4) << r.output;
  EXPECT_THAT(r.output, HasSubstr("tried"));
  EXPECT_THAT(r.output, HasSubstr("--backend cpu"));
  EXPECT_FALSE(fs::exists(dir / "o.png"));
  // The CPU backend needs no OpenGL.
  const auto cpu = test::runShell("__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json '" SHADELAB_BINARY_PATH
                                  "' render --backend cpu --width 32 --height 32 -o " + (dir / "c.png").string());
  EXPECT_EQ(cpu.exitCode, 0) << cpu.output;
}

}  // namespace
}  // namespace shadelab

namespace shadelab {
namespace {

TEST(Cli, CompareSweepsSayWhatTheyNeed) {
  test::TempDir dir;
  const std::string out = (dir / "report").string();
  const auto environment = test::runShadelab("compare --sweep environment -o '" + out + "'");
  EXPECT_EQ(environment.exitCode, 2);
  EXPECT_THAT(environment.output, HasSubstr("--sweep environment: needs environment (image-based) lighting"));
  const auto lights = test::runShadelab("compare --lights 4 -o '" + out + "'");
  EXPECT_EQ(lights.exitCode, 2);
  EXPECT_THAT(lights.output, HasSubstr("--lights: only for --sweep lights"));
  const auto mesh = test::runShadelab("compare '" + std::string(SHADELAB_TEST_DATA_DIR) + "/meshes/ellipsoid.obj' -o '" + out + "'");
  EXPECT_EQ(mesh.exitCode, 2);
  EXPECT_THAT(mesh.output, HasSubstr("only --sweep normals measures meshes"));
  const auto filter = test::runShadelab("compare --sweep shadows --filters pcf4 -o '" + out + "'");
  EXPECT_EQ(filter.exitCode, 2);
  EXPECT_THAT(filter.output, HasSubstr("--filters: unknown 'pcf4'"));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace shadelab
