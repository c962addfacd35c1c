// The public C++ API (include/shadelab/shadelab.h) through the shared library, as a program
// built against the installed package uses it. Expectations come from the command line (the
// same render, the same message) and from formulas evaluated here.
#include <shadelab/shadelab.h>

#include "support/test_support.h"

#include <shadelab/core/image_io.h>

#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>

namespace {

namespace api = shadelab::api;
namespace test = shadelab::test;
namespace fs = std::filesystem;
using testing::HasSubstr;

api::Error errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const api::Error& e) {
    return e;
  }
  ADD_FAILURE() << "no api::Error thrown";
  return api::Error("", api::ErrorKind::Internal);
}

api::Scene smallScene() {
  api::Scene s = api::Scene::builtIn("default");
  s.set("render.width", 96).set("render.height", 72).set("render.samples", 2);
  return s;
}

api::RenderOptions cpu() {
  api::RenderOptions o;
  o.backend = api::Backend::Cpu;
  return o;
}

TEST(Api, BuiltInScenesByName) {
  const std::vector<std::string> names = api::Scene::builtInNames();
  for (const char* name : {"default", "sphere", "cube", "shadows"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  // The default scene: a 12 x 24 UV sphere (2 * 24 * 11 triangles) and a cube (12).
  EXPECT_EQ(api::Scene::builtIn("default").triangleCount(), 2u * 24u * 11u + 12u);
  const api::Error e = errorOf([] { api::Scene::builtIn("teapot"); });
  EXPECT_EQ(e.kind(), api::ErrorKind::Usage);
  EXPECT_EQ(e.exitCode(), 2);
  EXPECT_THAT(e.what(), HasSubstr("unknown built-in scene 'teapot' (expected one of: default, sphere, cube"));
  EXPECT_EQ(api::version(), SHADELAB_VERSION);
}

TEST(Api, ABadSceneCarriesTheCommandLinesMessageAndItsJsonPath) {
  test::TempDir dir;
  const std::string json = R"({"objects": [{"mesh": {"primitive": "uv-sphere", "radius": -1}}]})";
  test::writeTextFile(dir / "bad.json", json);
  const auto cli = test::runShadelab("render " + (dir / "bad.json").string() + " -o " + (dir / "o.png").string());
  ASSERT_EQ(cli.exitCode, 3);
  const api::Error e = errorOf([&] { api::Scene::fromFile(dir / "bad.json"); });
  EXPECT_EQ(e.kind(), api::ErrorKind::BadInput);
  EXPECT_EQ(e.jsonPath(), "objects[0].mesh.radius");
  EXPECT_EQ("shadelab: " + std::string(e.what()) + "\n", cli.output);
  // From text: the same message without a file name.
  const api::Error t = errorOf([&] { api::Scene::fromJson(json); });
  EXPECT_EQ(std::string(t.what()), "objects[0].mesh.radius: expected a number in [1e-06, 1e+06], got -1");
  // A syntax error names the line and column and no path.
  const api::Error syntax = errorOf([] { api::Scene::fromJson("{\n  \"render\": {,}\n}"); });
  EXPECT_THAT(syntax.what(), HasSubstr("2:14"));
  EXPECT_EQ(syntax.jsonPath(), "");
}

TEST(Api, SetChangesOneValueAndValidatesIt) {
  api::Scene s = api::Scene::builtIn("sphere");
  s.set("render.width", 200).set("render.shading", "gouraud").set("camera.fov_y", 35.5);
  s.setJson("camera.position", "[0, 2, 6]").set("materials.extra.model", std::string("cook-torrance"));
  EXPECT_EQ(s.width(), 200);
  const std::string json = s.toJson();
  EXPECT_THAT(json, HasSubstr("\"shading\": \"gouraud\""));
  EXPECT_THAT(json, HasSubstr("\"fov_y\": 35.5"));
  EXPECT_THAT(json, HasSubstr("\"position\": [0.0, 2.0, 6.0]"));
  EXPECT_THAT(json, HasSubstr("\"extra\": {"));
  EXPECT_EQ(api::Scene::fromJson(json).toJson(), json);

  // A bad value: the scene format's message and path; the scene keeps its value.
  const api::Error bad = errorOf([&] { s.set("render.width", 0); });
  EXPECT_EQ(bad.kind(), api::ErrorKind::BadInput);
  EXPECT_EQ(bad.jsonPath(), "render.width");
  EXPECT_EQ(std::string(bad.what()), "render.width: expected an integer in [1, 16384], got 0");
  EXPECT_EQ(s.width(), 200);
  EXPECT_EQ(errorOf([&] { s.set("render.widht", 10); }).jsonPath(), "render.widht");  // unknown key
  EXPECT_EQ(errorOf([&] { s.set("objects[0].mesh.stacks", 2.5); }).jsonPath(), "objects[0].mesh.stacks");
  EXPECT_EQ(errorOf([&] { s.set("render.exposure", std::nan("")); }).jsonPath(), "render.exposure");

  // Paths that lead nowhere are usage errors.
  EXPECT_THAT(errorOf([&] { s.set("objects[5].name", "x"); }).what(), HasSubstr("has 1 elements, no [5]"));
  EXPECT_THAT(errorOf([&] { s.set("render.width.x", 1); }).what(), HasSubstr("'render.width' is not an object"));
  EXPECT_EQ(errorOf([&] { s.set("render..width", 1); }).kind(), api::ErrorKind::Usage);
  EXPECT_EQ(errorOf([&] { s.set("", 1); }).kind(), api::ErrorKind::Usage);
  EXPECT_EQ(errorOf([&] { s.setJson("render.width", "{"); }).kind(), api::ErrorKind::BadInput);
  // Quoted member names, as error messages print them.
  s.set(R"(materials["black plastic"].preset)", "black-plastic");
  EXPECT_THAT(s.toJson(), HasSubstr("\"black plastic\""));
}

TEST(Api, CpuRenderIsTheCommandLinesPfmBitForBit) {
  test::TempDir dir;
  api::Scene scene = smallScene();
  scene.set("render.exposure", 1.7);  // applied, as in the PFM
  const fs::path file = dir / "s.json";
  test::writeTextFile(file, scene.toJson());
  ASSERT_EQ(test::runShadelab("render " + file.string() + " --backend cpu -o " + (dir / "a.pfm").string()).exitCode, 0);
  const shadelab::Image pfm = shadelab::readImage(dir / "a.pfm");
  const api::Image image = api::render(api::Scene::fromFile(file), cpu());
  ASSERT_EQ(image.width, 96);
  ASSERT_EQ(image.height, 72);
  ASSERT_EQ(image.pixels.size(), 96u * 72u * 4u);
  for (int y = 0; y < 72; ++y)
    for (int x = 0; x < 96; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(image.at(x, y)[c], pfm.at(x, y)[c]) << x << "," << y;
  EXPECT_EQ(image.info.backend, "cpu");
  EXPECT_EQ(image.info.shading, "phong");
  EXPECT_EQ(image.info.samples, 2);
  EXPECT_EQ(image.info.exposure, 1.7f);
  EXPECT_EQ(image.info.scene, file.string());
}

// IEC 61966-2-1, evaluated here in double precision.
double srgb(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

TEST(Api, CompareGivesTheLabsMetricsOfTheDisplayedImages) {
  api::Scene scene = api::Scene::builtIn("sphere");
  scene.set("render.width", 64)
      .set("render.height", 64)
      .set("objects[0].mesh.stacks", 6)
      .set("objects[0].mesh.slices", 12);
  const api::Image test = api::render(scene, cpu());
  scene.set("render.shading", "exact");
  const api::Image exact = api::render(scene, cpu());
  EXPECT_EQ(exact.info.backend, "exact");

  const api::Comparison same = api::compare(exact, exact);
  EXPECT_TRUE(std::isinf(same.all.psnr));
  EXPECT_EQ(same.all.ssim, 1.0);

  const api::Comparison c = api::compare(exact, test, scene);
  // PSNR over the whole image, from the definition: 10 log10(1 / MSE) of the sRGB-encoded,
  // clamped RGB values (peak 1).
  double sum = 0.0;
  for (std::size_t i = 0; i < exact.pixels.size(); i += 4)
    for (int ch = 0; ch < 3; ++ch) {
      const double d = srgb(test.pixels[i + std::size_t(ch)]) - srgb(exact.pixels[i + std::size_t(ch)]);
      sum += d * d;
    }
  const double mse = sum / double(exact.pixels.size() / 4 * 3);
  EXPECT_EQ(c.all.pixels, 64u * 64u);
  EXPECT_NEAR(c.all.psnr, 10.0 * std::log10(1.0 / mse), 1e-3);
  EXPECT_GT(c.all.psnr, 15.0);
  EXPECT_LT(c.all.psnr, 45.0);
  EXPECT_GT(c.interior.pixels, 0u);
  EXPECT_GT(c.silhouette.pixels, 0u);
  EXPECT_LT(c.interior.pixels + c.silhouette.pixels, c.all.pixels);  // background outside the band is in neither

  api::Image small = test;
  small.width = 32;
  EXPECT_EQ(errorOf([&] { api::compare(exact, small); }).kind(), api::ErrorKind::Usage);
}

TEST(Api, SaveImageWritesWhatTheCommandWrites) {
  test::TempDir dir;
  api::Scene scene = smallScene();
  const api::Image image = api::render(scene, cpu());
  api::saveImage(dir / "a.exr", image, scene);
  Imf::InputFile exr((dir / "a.exr").c_str());
  EXPECT_EQ(exr.header().typedAttribute<Imf::StringAttribute>("shadelab/backend").value(), "cpu");
  EXPECT_EQ(exr.header().typedAttribute<Imf::StringAttribute>("shadelab/model").value(), "phong");

  test::writeTextFile(dir / "s.json", scene.toJson());
  ASSERT_EQ(test::runShadelab("render " + (dir / "s.json").string() + " --backend cpu -o " + (dir / "cli.png").string())
                .exitCode,
            0);
  api::saveImage(dir / "api.png", image, scene);
  const test::ImageDiff d =
      test::compareImages(shadelab::readImage(dir / "cli.png"), shadelab::readImage(dir / "api.png"), 0.0);
  EXPECT_EQ(d.maxAbs, 0.0);

  EXPECT_EQ(errorOf([&] { api::saveImage(dir / "a.bmp", image, scene); }).kind(), api::ErrorKind::Usage);
  EXPECT_EQ(errorOf([&] { api::saveImage(dir / "no" / "a.png", image, scene); }).kind(), api::ErrorKind::Usage);
  api::Image broken = image;
  broken.pixels.pop_back();
  EXPECT_EQ(errorOf([&] { api::saveImage(dir / "b.png", broken, scene); }).kind(), api::ErrorKind::Usage);
  EXPECT_FALSE(fs::exists(dir / "b.png"));
}

TEST(Api, OneRendererServesThreadsInTurn) {
  api::Renderer renderer;
  const api::Scene scene = smallScene();
  api::Image a, b;
  std::thread t([&] { a = renderer.render(scene, cpu()); });
  b = renderer.render(scene, cpu());
  t.join();
  EXPECT_EQ(a.pixels, b.pixels);
}

TEST(Api, ExactShadingNeedsAnalyticPrimitives) {
  api::Scene scene = api::Scene::builtIn("default");
  scene.setJson("objects[1].mesh", R"({"primitive": "pyramid"})").set("render.shading", "exact");
  const api::Error e = errorOf([&] { api::render(scene, cpu()); });
  EXPECT_EQ(e.kind(), api::ErrorKind::BadInput);
  EXPECT_THAT(e.what(), HasSubstr("pyramid"));
}

}  // namespace
