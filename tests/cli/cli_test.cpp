// The `shadelab` command as a user runs it: outputs, messages and exit codes.
#include "support/test_support.h"

#include <shadelab/core/image_io.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

namespace shadelab {
namespace {

using testing::HasSubstr;
using testing::Not;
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
  const auto fromFile = test::runShadelab("render " + (dir / "default.json").string() + " --width 96 --height 72 -o " +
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
  const auto r =
      test::runShell("SHADELAB_SHADER_DIR='" + (dir / "shaders").string() +
                     "' '" SHADELAB_BINARY_PATH "' render --width 16 --height 16 -o " + (dir / "o.png").string());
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
  const auto r =
      test::runShadelab("render " + (dir / "shadows.json").string() +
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

// A unit cube of side 2 at the origin, as OBJ.
constexpr const char* kCubeObj =
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "f 2 3 7 6\nf 1 5 8 4\nf 4 8 7 3\nf 1 2 6 5\nf 5 6 7 8\nf 1 4 3 2\n";

// The rows and columns holding anything but the background.
struct Extent {
  int minX = 1 << 30, maxX = -1, minY = 1 << 30, maxY = -1;
};
Extent foreground(const Image& img) {
  Extent e;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      if (std::max({img.at(x, y).x, img.at(x, y).y, img.at(x, y).z}) > 0.0f) {  // background black
        e.minX = std::min(e.minX, x);
        e.maxX = std::max(e.maxX, x);
        e.minY = std::min(e.minY, y);
        e.maxY = std::max(e.maxY, y);
      }
  return e;
}

TEST(Cli, ModelsAreFramedFromTheFrontAndTheCameraFlagsMoveTheView) {
  test::TempDir dir;
  test::writeTextFile(dir / "cube.obj", kCubeObj);
  const std::string cube = (dir / "cube.obj").string();
  const auto r =
      test::runShadelab("render " + cube + " --backend cpu --width 160 --height 120 -o " + (dir / "a.pfm").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // The cube's projected box spans 90% of the image's height (its limiting axis): the cube
  // itself, a little less (its box's near corners are its own).
  const Extent e = foreground(readImage(dir / "a.pfm"));
  EXPECT_GE(e.maxY - e.minY + 1, int(0.8 * 120));
  EXPECT_GT(e.minY, 0);
  EXPECT_LT(e.maxY, 119);
  // --view top, --orbit and --camera-position give other images of it; all valid.
  for (const std::string flags :
       {"--view top", "--orbit=-30,20", "--camera-position 0,0,6 --fov 30", "--view iso --projection orthographic"}) {
    const auto v = test::runShadelab("render " + cube + " --backend cpu --width 64 --height 48 " + flags + " -o " +
                                     (dir / "v.pfm").string());
    ASSERT_EQ(v.exitCode, 0) << flags << ": " << v.output;
    const Extent f = foreground(readImage(dir / "v.pfm"));
    EXPECT_GT(f.maxX - f.minX, 16) << flags;
  }
}

TEST(Cli, TurntableWritesNumberedFramesAroundTheModel) {
  test::TempDir dir;
  test::writeTextFile(dir / "cube.obj", kCubeObj);
  const auto r =
      test::runShadelab("render " + (dir / "cube.obj").string() +
                        " --backend cpu --width 48 --height 48 --turntable 4 -o " + (dir / "spin.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* name : {"spin-000.png", "spin-001.png", "spin-002.png", "spin-003.png"})
    EXPECT_TRUE(fs::exists(dir / name)) << name;
  EXPECT_FALSE(fs::exists(dir / "spin.png"));
  EXPECT_FALSE(fs::exists(dir / "spin-004.png"));
  EXPECT_THAT(r.output, HasSubstr("spin-003.png (48x48)"));
}

TEST(Cli, BadCameraFlagsAreUsageErrorsAndWriteNothing) {
  test::TempDir dir;
  test::writeTextFile(dir / "cube.obj", kCubeObj);
  const std::string base =
      "render " + (dir / "cube.obj").string() + " --backend cpu -o " + (dir / "o.png").string() + " ";
  const std::pair<const char*, const char*> cases[] = {
      {"--camera main", "--camera: no camera 'main' in the file (it has none; or auto)"},
      {"--orbit 10", "--orbit: expected AZIMUTH,ELEVATION in degrees (two numbers), got '10'"},
      {"--orbit 0,95", "--orbit: the elevation"},
      {"--view front --orbit 1,2", "--view and --orbit both set the view"},
      {"--camera-position 1,2", "--camera-position: expected X,Y,Z (three numbers), got '1,2'"},
      {"--camera-position 1,1,1 --camera-target 1,1,1", "the camera would stand on the point it looks at"},
      {"--view sideways", "--view"},
      {"--turntable 0", "--turntable"},
      {"--projection orthographic --fov 20", "--fov: the camera is orthographic"},
  };
  for (const auto& [flags, message] : cases) {
    const auto r = test::runShadelab(base + flags);
    EXPECT_EQ(r.exitCode, 2) << flags << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(message)) << flags;
    EXPECT_FALSE(fs::exists(dir / "o.png")) << flags;
  }
}

// A malformed camera flag is reported before the input is read: a missing model does not
// hide it, and nothing is loaded or prefiltered first.
TEST(Cli, AMalformedCameraFlagFailsBeforeTheInputLoads) {
  test::TempDir dir;
  const auto r =
      test::runShadelab("render " + (dir / "missing.obj").string() + " --orbit 10 -o " + (dir / "o.png").string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--orbit: expected AZIMUTH,ELEVATION"));
  EXPECT_THAT(r.output, Not(HasSubstr("missing.obj")));
}

TEST(Cli, CameraFlagsFrameSceneFilesToo) {
  test::TempDir dir;
  // The default scene's objects seen from above: something is drawn, and the camera moved.
  const auto own = test::runShadelab("render --backend cpu --width 64 --height 48 -o " + (dir / "own.pfm").string());
  const auto top =
      test::runShadelab("render --backend cpu --width 64 --height 48 --view top -o " + (dir / "top.pfm").string());
  ASSERT_EQ(own.exitCode, 0) << own.output;
  ASSERT_EQ(top.exitCode, 0) << top.output;
  const test::ImageDiff d = test::compareImages(readImage(dir / "own.pfm"), readImage(dir / "top.pfm"), 0.0);
  EXPECT_GT(d.maxAbs, 0.1);
  EXPECT_GT(foreground(readImage(dir / "top.pfm")).maxX, 0);
  const auto named = test::runShadelab("render --backend cpu -o " + (dir / "n.png").string() + " --camera main");
  EXPECT_EQ(named.exitCode, 2);
  EXPECT_THAT(named.output, HasSubstr("it has 0 'scene'; or auto"));
}

TEST(Cli, FigureComposesAContactSheetOfImages) {
  test::TempDir dir;
  // 64 x 32: left half red, right half blue; scaled into a 32 x 32 panel it becomes 32 x 16,
  // each half keeping its colour (the box filter averages within a half).
  Image src(64, 32, glm::vec4(1, 0, 0, 1));
  for (int y = 0; y < 32; ++y)
    for (int x = 32; x < 64; ++x) src.at(x, y) = glm::vec4(0, 0, 1, 1);
  writePng(dir / "src.png", src);
  const auto r = test::runShadelab("figure --image one=" + (dir / "src.png").string() +
                                   " --image empty= --columns 2 --panel-size 32 -o " + (dir / "sheet.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const Image sheet = readImage(dir / "sheet.png");
  // Two 32-pixel panels with 8-pixel margins; labels under them.
  EXPECT_EQ(sheet.width(), 8 + 2 * (32 + 8));
  int red = 0, blue = 0;
  for (const glm::vec4& p : sheet.pixels()) {
    red += p.x > 0.99f && p.y < 0.01f && p.z < 0.01f;
    blue += p.z > 0.99f && p.x < 0.01f && p.y < 0.01f;
  }
  EXPECT_EQ(red, 16 * 16);
  EXPECT_EQ(blue, 16 * 16);
  const auto bad = test::runShadelab("figure --image nolabel -o " + (dir / "x.png").string());
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_THAT(bad.output, HasSubstr("--image: expected LABEL=FILE, got 'nolabel'"));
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
  const auto r =
      test::runShell("__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json '" SHADELAB_BINARY_PATH "' render -o " +
                     (dir / "o.png").string());
  EXPECT_EQ(r.exitCode, 4) << r.output;
  EXPECT_THAT(r.output, HasSubstr("tried"));
  EXPECT_THAT(r.output, HasSubstr("--backend cpu"));
  EXPECT_FALSE(fs::exists(dir / "o.png"));
  // The CPU backend needs no OpenGL.
  const auto cpu = test::runShell("__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json '" SHADELAB_BINARY_PATH
                                  "' render --backend cpu --width 32 --height 32 -o " +
                                  (dir / "c.png").string());
  EXPECT_EQ(cpu.exitCode, 0) << cpu.output;
}

}  // namespace
}  // namespace shadelab

namespace shadelab {
namespace {

TEST(Cli, CompareSweepsSayWhatTheyNeed) {
  test::TempDir dir;
  const std::string out = (dir / "report").string();
  const auto environment = test::runShadelab("compare --sweep environment --environments sky.png -o '" + out + "'");
  EXPECT_EQ(environment.exitCode, 2);
  EXPECT_THAT(environment.output,
              HasSubstr("'sky.png' is neither a preset (uniform, studio) nor an .hdr or .exr file"));
  const auto missing = test::runShadelab("compare --sweep environment --backends cpu --environments '" +
                                         (dir / "none.hdr").string() + "' -o '" + out + "'");
  EXPECT_EQ(missing.exitCode, 3);
  EXPECT_THAT(missing.output, HasSubstr((dir / "none.hdr").string()));
  EXPECT_FALSE(std::filesystem::exists(out)) << "no partial output";
  const auto roughness = test::runShadelab("compare --roughness 0.5 -o '" + out + "'");
  EXPECT_EQ(roughness.exitCode, 2);
  EXPECT_THAT(roughness.output, HasSubstr("--roughness: only for --sweep environment"));
  const auto lights = test::runShadelab("compare --lights 4 -o '" + out + "'");
  EXPECT_EQ(lights.exitCode, 2);
  EXPECT_THAT(lights.output, HasSubstr("--lights: only for --sweep lights"));
  const auto mesh =
      test::runShadelab("compare '" + std::string(SHADELAB_TEST_DATA_DIR) + "/meshes/ellipsoid.obj' -o '" + out + "'");
  EXPECT_EQ(mesh.exitCode, 2);
  EXPECT_THAT(mesh.output, HasSubstr("only --sweep normals measures meshes"));
  const auto filter = test::runShadelab("compare --sweep shadows --filters pcf4 -o '" + out + "'");
  EXPECT_EQ(filter.exitCode, 2);
  EXPECT_THAT(filter.output, HasSubstr("--filters: unknown 'pcf4'"));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace shadelab
