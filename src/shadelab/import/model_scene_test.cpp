#include <shadelab/import/model_scene.h>

#include <shadelab/render/cpu/cpu_backend.h>
#include <shadelab/scene/framing.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/validate.h>

#include "support/test_support.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>

namespace shadelab::import {
namespace {

using test::TempDir;
using test::writeTextFile;

// A cube of side 2 whose faces have the six materials below (Lambert with no ambient, so a
// face lit at angle theta shows exactly Kd cos(theta)).
constexpr const char* kCube = R"(mtllib c.mtl
v -1 -1 -1
v  1 -1 -1
v  1  1 -1
v -1  1 -1
v -1 -1  1
v  1 -1  1
v  1  1  1
v -1  1  1
usemtl px
f 2 3 7 6
usemtl nx
f 1 5 8 4
usemtl py
f 4 8 7 3
usemtl ny
f 1 2 6 5
usemtl pz
f 5 6 7 8
usemtl nz
f 1 4 3 2
)";
constexpr const char* kCubeMtl =
    "newmtl px\nKd 0.9 0.1 0.1\nillum 1\nnewmtl nx\nKd 0.1 0.9 0.1\nillum 1\n"
    "newmtl py\nKd 0.1 0.1 0.9\nillum 1\nnewmtl ny\nKd 0.9 0.9 0.1\nillum 1\n"
    "newmtl pz\nKd 0.1 0.9 0.9\nillum 1\nnewmtl nz\nKd 0.9 0.1 0.9\nillum 1\n";

ImportedModel cube(const TempDir& dir) {
  writeTextFile(dir / "c.obj", kCube);
  writeTextFile(dir / "c.mtl", kCubeMtl);
  return loadModel(dir / "c.obj", {});
}

TEST(ModelScene, BuildsAValidSceneWithTheDefaultLightsAndTheModelMaterials) {
  TempDir dir;
  const ImportedModel m = cube(dir);
  const scene::Scene s = modelScene(m, dir / "c.obj", {});
  scene::validateScene(s);
  // No lights in the file: the studio environment (no background) and one key light.
  ASSERT_EQ(s.lights.size(), 2u);
  const scene::Light& env = s.lights[0];
  EXPECT_EQ(env.type, shading::LIGHT_ENVIRONMENT);
  EXPECT_EQ(env.preset, "studio");
  EXPECT_TRUE(env.file.empty());
  EXPECT_EQ(env.intensity, kDefaultEnvironmentIntensity);
  EXPECT_EQ(env.color, glm::vec3(1.0f));
  EXPECT_FALSE(env.background);
  const scene::Light& key = s.lights[1];
  EXPECT_EQ(key.type, shading::LIGHT_DIRECTIONAL);
  EXPECT_EQ(key.intensity, kDefaultKeyIntensity);
  // The key comes from the camera's side of the model, above and to the left: it travels
  // away from the camera, down and to the right.
  const glm::vec3 f = glm::normalize(s.camera.target - s.camera.position);
  const glm::vec3 r = glm::normalize(glm::cross(f, s.camera.up)), u = glm::cross(r, f);
  EXPECT_GT(glm::dot(key.direction, f), 0.0f);
  EXPECT_LT(glm::dot(key.direction, u), 0.0f);
  EXPECT_GT(glm::dot(key.direction, r), 0.0f);
  EXPECT_EQ(s.materials.size(), 6u);
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].material, "c/px");
  EXPECT_EQ(std::get<scene::FileMeshSpec>(s.objects[0].mesh).file, dir / "c.obj");
  // No camera in the file: framed automatically, from the front, slightly above.
  EXPECT_LT(
      glm::length(glm::normalize(s.camera.position - s.camera.target) - scene::orbitDirection(scene::kDefaultOrbit)),
      1e-5f);
}

TEST(ModelScene, AFileWithLightsIsLitByThemAloneWithoutTheDefaults) {
  scene::Camera camera;
  scene::Light point;
  point.type = shading::LIGHT_POINT;
  point.position = {0, 3, 0};
  point.intensity = 20.0f;
  const std::vector<scene::Light> lit = modelLights({point}, camera);
  ASSERT_EQ(lit.size(), 1u);  // no environment, no key
  EXPECT_EQ(lit[0].type, shading::LIGHT_POINT);
  EXPECT_EQ(lit[0].intensity, 20.0f);
  // Past the limit, the first kMaxLights of them.
  const std::vector<scene::Light> many = modelLights(std::vector<scene::Light>(scene::kMaxLights + 3, point), camera);
  EXPECT_EQ(many.size(), std::size_t(scene::kMaxLights));
  for (const scene::Light& l : many) EXPECT_EQ(l.type, shading::LIGHT_POINT);
  // Without file lights: exactly the two defaults.
  const std::vector<scene::Light> none = modelLights({}, camera);
  ASSERT_EQ(none.size(), 2u);
  EXPECT_EQ(none[0].type, shading::LIGHT_ENVIRONMENT);
  EXPECT_EQ(none[1].type, shading::LIGHT_DIRECTIONAL);
}

// What prepareScene does for primitives, here for the imported items.
scene::PreparedScene prepare(ImportedModel model, const scene::Camera& camera, const std::vector<scene::Light>& lights,
                             int size) {
  scene::PreparedScene p;
  p.render.width = size;
  p.render.height = size;
  p.lights = lights;
  for (const scene::Light& l : lights) p.shadingLights.push_back(scene::resolveLight(l));
  p.items = toDrawItems(std::move(model), "cube", glm::mat4(1.0f), scene::Material{});
  scene::setCamera(p, camera);
  return p;
}

// Each visible face shows its own material: seen along a diagonal and lit along it, every
// face gets N.L = 1/sqrt(3), so its pixels are exactly Kd / sqrt(3).
TEST(ModelScene, RenderedCubeShowsEachFaceInItsMaterial) {
  TempDir dir;
  const std::vector<glm::vec3> kd = {{0.9f, 0.1f, 0.1f}, {0.1f, 0.9f, 0.1f}, {0.1f, 0.1f, 0.9f},
                                     {0.9f, 0.9f, 0.1f}, {0.1f, 0.9f, 0.9f}, {0.9f, 0.1f, 0.9f}};
  const glm::vec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const glm::vec3 eyeDir : {glm::vec3(1, 1, 1), glm::vec3(-1, -1, -1)}) {
    scene::Camera cam;
    cam.position = 6.0f * eyeDir;
    cam.target = glm::vec3(0.0f);
    cam.up = glm::vec3(0, 1, 0);
    scene::Light light;
    light.type = shading::LIGHT_DIRECTIONAL;
    light.direction = -eyeDir;
    const int size = 96;
    const scene::PreparedScene p = prepare(cube(dir), cam, {light}, size);
    render::RenderOptions options;
    options.backend = render::BackendKind::Cpu;
    options.threads = 1;
    const Image img = render::cpu::renderCPU(p, options).image;
    int checked = 0;
    for (int f = 0; f < 6; ++f) {
      if (glm::dot(axes[f], eyeDir) <= 0.0f) continue;  // faces away
      // The point half way from the face's centre to its corner nearest the eye.
      const glm::vec3 corner = glm::sign(eyeDir);
      const glm::vec3 point = 0.5f * (axes[f] + (corner - axes[f] * glm::dot(corner, axes[f])) * 0.5f + axes[f]);
      const glm::vec4 clip = p.clipFromWorld * glm::vec4(point, 1.0f);
      const int x = int((clip.x / clip.w * 0.5f + 0.5f) * float(size));
      const int y = int((0.5f - clip.y / clip.w * 0.5f) * float(size));
      const glm::vec4 c = img.at(x, y);
      EXPECT_EQ(c.w, 1.0f) << "face " << f;
      // Exact up to float rounding of the interpolated normal (1e-4 of a unit colour).
      const glm::vec3 expected = kd[std::size_t(f)] / std::sqrt(3.0f);
      EXPECT_LT(glm::length(glm::vec3(c) - expected), 1e-4f) << "face " << f << " at " << x << "," << y;
      ++checked;
    }
    EXPECT_EQ(checked, 3);
  }
}

}  // namespace
}  // namespace shadelab::import
