#include <shadelab/scene/scene_json.h>

#include <shadelab/core/error.h>
#include <shadelab/core/work_count.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/messages.h>
#include <shadelab/scene/presets.h>

#include "support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

namespace shadelab::scene {
namespace {

using ::testing::HasSubstr;

// Every key of the format, with values that differ from the defaults.
constexpr const char* kExample = R"({
  // comments are allowed
  "camera": {"projection": "orthographic", "position": [1, 2, 3], "target": [0, 0.5, 0],
             "up": [0, 0, 1], "fov_y": 50, "height": 6, "near": 0.5, "far": 40},
  "lights": [
    {"type": "ambient", "color": [0.1, 0.2, 0.3], "intensity": 0.5},
    {"type": "directional", "direction": [0, -1, -1], "color": [1, 1, 0.9], "intensity": 2,
     "shadows": true},
    {"type": "point", "position": [4, 5, 6], "color": [1, 0.5, 0.25], "intensity": 3,
     "attenuation": [1, 0.1, 0.01]},
    {"type": "spot", "position": [0, 4, 0], "direction": [0, -1, 0], "color": [1, 1, 1],
     "intensity": 10, "attenuation": [0, 0, 1], "inner_cone": 15, "outer_cone": 25,
     "shadows": {"filter": "pcss", "map_size": 1024, "pcf_size": 5, "bias": 0.001,
                 "slope_bias": 1.5, "normal_offset": 2, "light_size": 0.2}}
  ],
  "materials": {
    "shiny": {"model": "blinn-phong-normalized", "ambient": [0.05, 0.05, 0.05],
              "diffuse": [0.6, 0.1, 0.1], "specular": [0.4, 0.4, 0.4], "shininess": 64,
              "opacity": 0.75, "emissive": [0.01, 0.02, 0.03]},
    "metal": {"model": "cook-torrance", "base_color": [0.9, 0.8, 0.7], "metallic": 1,
              "roughness": 0.25, "reflectance": 0.6, "anisotropy": -0.5,
              "anisotropy_rotation": 30, "energy_compensation": true,
              "clearcoat": 0.5, "clearcoat_roughness": 0.125,
              "sheen_color": [0.5, 0.25, 1], "sheen_roughness": 0.75},
    "brushed": {"model": "ward", "alpha_x": 0.05, "alpha_y": 0.3},
    "golden": {"preset": "gold", "shininess": 100}
  },
  "objects": [
    {"name": "ball", "mesh": {"primitive": "uv-sphere", "radius": 1.5, "stacks": 10, "slices": 20},
     "normals": "area", "crease_angle": 45, "material": "shiny",
     "transform": {"translate": [1, 0, -1], "rotate": [10, 20, 30], "scale": 2}},
    {"name": "box", "mesh": {"primitive": "cube", "size": 0.5}, "normals": "face",
     "material": "metal", "transform": {"scale": [1, 2, 3]}},
    {"mesh": {"primitive": "icosphere", "radius": 0.7, "subdivisions": 3}, "material": "gold"},
    {"mesh": {"primitive": "pyramid", "radius": 1, "height": 1.5, "sides": 5}},
    {"mesh": {"primitive": "cone", "radius": 0.5, "height": 1, "slices": 12}},
    {"mesh": {"primitive": "cylinder", "radius": 0.5, "height": 2, "slices": 16}},
    {"mesh": {"primitive": "plane", "size": 10, "subdivisions": 4}, "normals": "mean"},
    {"mesh": {"primitive": "torus", "radius": 1, "minor_radius": 0.3, "slices": 24, "stacks": 12},
     "normals": "angle", "material": "golden"},
    {"mesh": {"file": "models/bunny.obj"}}
  ],
  "render": {"width": 320, "height": 200, "shading": "gouraud", "interpolation": "screen",
             "samples": 4, "background": [0.1, 0.1, 0.2], "cull": "none", "encoding": "linear",
             "tone_map": "aces", "exposure": 1.5}
})";

const std::filesystem::path kFile = "scenes/example.json";

void expectVec(glm::vec3 actual, glm::vec3 expected) {
  EXPECT_FLOAT_EQ(actual.x, expected.x);
  EXPECT_FLOAT_EQ(actual.y, expected.y);
  EXPECT_FLOAT_EQ(actual.z, expected.z);
}

TEST(SceneJson, ParsesEveryKey) {
  const Scene s = parseSceneText(kExample, kFile);
  EXPECT_EQ(s.sourceFile, kFile);
  EXPECT_EQ(s.camera.projection, Projection::Orthographic);
  expectVec(s.camera.position, {1, 2, 3});
  expectVec(s.camera.target, {0, 0.5f, 0});
  expectVec(s.camera.up, {0, 0, 1});
  EXPECT_FLOAT_EQ(s.camera.fovY, 50.0f);
  EXPECT_FLOAT_EQ(s.camera.height, 6.0f);
  EXPECT_FLOAT_EQ(s.camera.near, 0.5f);
  EXPECT_FLOAT_EQ(s.camera.far, 40.0f);

  ASSERT_EQ(s.lights.size(), 4u);
  EXPECT_EQ(s.lights[0].type, shading::LIGHT_AMBIENT);
  expectVec(s.lights[0].color, {0.1f, 0.2f, 0.3f});
  EXPECT_FLOAT_EQ(s.lights[0].intensity, 0.5f);
  EXPECT_FALSE(s.lights[0].shadows);
  EXPECT_EQ(s.lights[1].type, shading::LIGHT_DIRECTIONAL);
  expectVec(s.lights[1].direction, {0, -1, -1});  // kept as written; resolveLight normalizes
  ASSERT_TRUE(s.lights[1].shadows);
  EXPECT_EQ(s.lights[1].shadows->filter, ShadowFilter::Pcf);  // `true`: the defaults
  EXPECT_EQ(s.lights[1].shadows->mapSize, 2048);
  EXPECT_EQ(s.lights[2].type, shading::LIGHT_POINT);
  expectVec(s.lights[2].position, {4, 5, 6});
  expectVec(s.lights[2].attenuation, {1, 0.1f, 0.01f});
  EXPECT_FLOAT_EQ(s.lights[2].intensity, 3.0f);
  EXPECT_FALSE(s.lights[2].shadows);
  const Light& spot = s.lights[3];
  EXPECT_EQ(spot.type, shading::LIGHT_SPOT);
  EXPECT_FLOAT_EQ(spot.innerCone, 15.0f);
  EXPECT_FLOAT_EQ(spot.outerCone, 25.0f);
  ASSERT_TRUE(spot.shadows);
  EXPECT_EQ(spot.shadows->filter, ShadowFilter::Pcss);
  EXPECT_EQ(spot.shadows->mapSize, 1024);
  EXPECT_EQ(spot.shadows->pcfSize, 5);
  EXPECT_FLOAT_EQ(spot.shadows->bias, 0.001f);
  EXPECT_FLOAT_EQ(spot.shadows->slopeBias, 1.5f);
  EXPECT_FLOAT_EQ(spot.shadows->normalOffset, 2.0f);
  EXPECT_FLOAT_EQ(spot.shadows->lightSize, 0.2f);

  ASSERT_EQ(s.materials.size(), 4u);
  const Material& shiny = s.materials.at("shiny");
  EXPECT_EQ(shiny.model, shading::MODEL_BLINN_PHONG_NORMALIZED);
  expectVec(shiny.ambient, {0.05f, 0.05f, 0.05f});
  expectVec(shiny.diffuse, {0.6f, 0.1f, 0.1f});
  expectVec(shiny.specular, {0.4f, 0.4f, 0.4f});
  EXPECT_FLOAT_EQ(shiny.shininess, 64.0f);
  EXPECT_FLOAT_EQ(shiny.opacity, 0.75f);
  expectVec(shiny.emissive, {0.01f, 0.02f, 0.03f});
  const Material& metal = s.materials.at("metal");
  EXPECT_EQ(metal.model, shading::MODEL_COOK_TORRANCE);
  expectVec(metal.baseColor, {0.9f, 0.8f, 0.7f});
  EXPECT_FLOAT_EQ(metal.metallic, 1.0f);
  EXPECT_FLOAT_EQ(metal.roughness, 0.25f);
  EXPECT_FLOAT_EQ(metal.reflectance, 0.6f);
  EXPECT_FLOAT_EQ(metal.anisotropy, -0.5f);
  EXPECT_FLOAT_EQ(metal.anisotropyRotation, 30.0f);
  EXPECT_TRUE(metal.energyCompensation);
  EXPECT_FLOAT_EQ(metal.clearcoat, 0.5f);
  EXPECT_FLOAT_EQ(metal.clearcoatRoughness, 0.125f);
  expectVec(metal.sheenColor, {0.5f, 0.25f, 1.0f});
  EXPECT_FLOAT_EQ(metal.sheenRoughness, 0.75f);
  const Material& brushed = s.materials.at("brushed");
  EXPECT_EQ(brushed.model, shading::MODEL_WARD);
  EXPECT_FLOAT_EQ(brushed.alphaX, 0.05f);
  EXPECT_FLOAT_EQ(brushed.alphaY, 0.3f);
  expectVec(brushed.diffuse, Material{}.diffuse);  // unset keys keep the defaults
  // A preset with an override: the table's gold, shininess replaced.
  const Material& golden = s.materials.at("golden");
  EXPECT_EQ(golden.model, shading::MODEL_PHONG);
  expectVec(golden.diffuse, {0.75164f, 0.60648f, 0.22648f});
  EXPECT_FLOAT_EQ(golden.shininess, 100.0f);

  ASSERT_EQ(s.objects.size(), 9u);
  const Object& ball = s.objects[0];
  EXPECT_EQ(ball.name, "ball");
  const auto& sphere = std::get<PrimitiveSpec>(ball.mesh);
  EXPECT_EQ(sphere.primitive, "uv-sphere");
  EXPECT_FLOAT_EQ(sphere.radius, 1.5f);
  EXPECT_EQ(sphere.stacks, 10);
  EXPECT_EQ(sphere.slices, 20);
  EXPECT_EQ(ball.normals, NormalMode::Area);
  EXPECT_FLOAT_EQ(ball.creaseAngle, 45.0f);
  EXPECT_EQ(ball.material, "shiny");
  expectVec(ball.transform.translate, {1, 0, -1});
  expectVec(ball.transform.rotate, {10, 20, 30});
  expectVec(ball.transform.scale, {2, 2, 2});
  const Object& box = s.objects[1];
  EXPECT_EQ(std::get<PrimitiveSpec>(box.mesh).primitive, "cube");
  EXPECT_FLOAT_EQ(std::get<PrimitiveSpec>(box.mesh).size, 0.5f);
  EXPECT_EQ(box.normals, NormalMode::Face);
  expectVec(box.transform.scale, {1, 2, 3});
  EXPECT_EQ(s.objects[2].material, "gold");  // a preset, not defined under "materials"
  EXPECT_EQ(std::get<PrimitiveSpec>(s.objects[2].mesh).subdivisions, 3);
  EXPECT_EQ(std::get<PrimitiveSpec>(s.objects[3].mesh).sides, 5);
  EXPECT_FLOAT_EQ(std::get<PrimitiveSpec>(s.objects[3].mesh).height, 1.5f);
  EXPECT_EQ(s.objects[3].material, "");  // the default material
  EXPECT_EQ(s.objects[3].normals, NormalMode::Analytic);
  EXPECT_EQ(std::get<PrimitiveSpec>(s.objects[4].mesh).slices, 12);
  EXPECT_EQ(std::get<PrimitiveSpec>(s.objects[5].mesh).slices, 16);
  EXPECT_EQ(std::get<PrimitiveSpec>(s.objects[6].mesh).subdivisions, 4);
  const auto& torus = std::get<PrimitiveSpec>(s.objects[7].mesh);
  EXPECT_FLOAT_EQ(torus.radius, 1.0f);
  EXPECT_FLOAT_EQ(torus.minorRadius, 0.3f);
  EXPECT_EQ(torus.slices, 24);
  EXPECT_EQ(torus.stacks, 12);
  // Relative to the scene file's folder.
  EXPECT_EQ(std::get<FileMeshSpec>(s.objects[8].mesh).file, std::filesystem::path("scenes/models/bunny.obj"));

  EXPECT_EQ(s.render.width, 320);
  EXPECT_EQ(s.render.height, 200);
  EXPECT_EQ(s.render.shading, Shading::Gouraud);
  EXPECT_EQ(s.render.interpolation, Interpolation::Screen);
  EXPECT_EQ(s.render.samples, 4);
  expectVec(s.render.background, {0.1f, 0.1f, 0.2f});
  EXPECT_EQ(s.render.cull, CullMode::None);
  EXPECT_EQ(s.render.encoding, Encoding::Linear);
  EXPECT_EQ(s.render.toneMap, ToneMap::Aces);
  EXPECT_FLOAT_EQ(s.render.exposure, 1.5f);
}

// The reference's complete example must stay a valid scene.
TEST(SceneJson, DocumentedExampleParses) {
  std::ifstream in(std::string(SHADELAB_SOURCE_DIR) + "/docs/scene-format.md");
  ASSERT_TRUE(in) << "docs/scene-format.md not found";
  std::stringstream doc;
  doc << in.rdbuf();
  const std::string text = doc.str();
  const std::size_t begin = text.find("```jsonc\n");
  ASSERT_NE(begin, std::string::npos);
  const std::size_t end = text.find("```", begin + 9);
  const Scene s = parseSceneText(text.substr(begin + 9, end - begin - 9), "scene-format.md");
  EXPECT_EQ(s.objects.size(), 4u);
  EXPECT_EQ(s.lights.size(), 3u);
  EXPECT_EQ(s.materials.at("brushed").anisotropy, materialPreset("brushed-aluminium")->anisotropy);
}

TEST(SceneJson, EmptyObjectGivesTheDefaults) {
  const Scene s = parseSceneText("{}");
  const Scene d;
  EXPECT_EQ(s.camera.position, d.camera.position);
  EXPECT_EQ(s.camera.fovY, d.camera.fovY);
  EXPECT_TRUE(s.lights.empty());
  EXPECT_TRUE(s.objects.empty());
  EXPECT_EQ(s.render.width, 640);
  EXPECT_EQ(s.render.shading, Shading::Phong);
  // A light and an object with no keys take the struct defaults.
  const Scene t = parseSceneText(R"({"lights": [{}], "objects": [{}]})");
  EXPECT_EQ(t.lights[0].type, shading::LIGHT_POINT);
  EXPECT_EQ(std::get<PrimitiveSpec>(t.objects[0].mesh).primitive, "uv-sphere");
}

// Field-by-field equality, exact: the writer prints floats so that they read back bit-equal.
void expectSameScene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.camera.projection, b.camera.projection);
  EXPECT_EQ(a.camera.position, b.camera.position);
  EXPECT_EQ(a.camera.target, b.camera.target);
  EXPECT_EQ(a.camera.up, b.camera.up);
  EXPECT_EQ(a.camera.fovY, b.camera.fovY);
  EXPECT_EQ(a.camera.height, b.camera.height);
  EXPECT_EQ(a.camera.near, b.camera.near);
  EXPECT_EQ(a.camera.far, b.camera.far);
  ASSERT_EQ(a.lights.size(), b.lights.size());
  for (std::size_t i = 0; i < a.lights.size(); ++i) {
    SCOPED_TRACE("light " + std::to_string(i));
    const Light &x = a.lights[i], &y = b.lights[i];
    EXPECT_EQ(x.type, y.type);
    EXPECT_EQ(x.color, y.color);
    EXPECT_EQ(x.intensity, y.intensity);
    if (x.type != shading::LIGHT_AMBIENT && x.type != shading::LIGHT_POINT) {
      EXPECT_EQ(x.direction, y.direction);
    }
    if (x.type == shading::LIGHT_POINT || x.type == shading::LIGHT_SPOT) {
      EXPECT_EQ(x.position, y.position);
      EXPECT_EQ(x.attenuation, y.attenuation);
    }
    if (x.type == shading::LIGHT_SPOT) {
      EXPECT_EQ(x.innerCone, y.innerCone);
      EXPECT_EQ(x.outerCone, y.outerCone);
    }
    ASSERT_EQ(x.shadows.has_value(), y.shadows.has_value());
    if (x.shadows) {
      EXPECT_EQ(x.shadows->filter, y.shadows->filter);
      EXPECT_EQ(x.shadows->mapSize, y.shadows->mapSize);
      EXPECT_EQ(x.shadows->pcfSize, y.shadows->pcfSize);
      EXPECT_EQ(x.shadows->bias, y.shadows->bias);
      EXPECT_EQ(x.shadows->slopeBias, y.shadows->slopeBias);
      EXPECT_EQ(x.shadows->normalOffset, y.shadows->normalOffset);
      EXPECT_EQ(x.shadows->lightSize, y.shadows->lightSize);
    }
  }
  ASSERT_EQ(a.materials.size(), b.materials.size());
  for (const auto& [name, x] : a.materials) {
    SCOPED_TRACE("material " + name);
    ASSERT_EQ(b.materials.count(name), 1u);
    const Material& y = b.materials.at(name);
    EXPECT_EQ(x.model, y.model);
    EXPECT_EQ(x.ambient, y.ambient);
    EXPECT_EQ(x.diffuse, y.diffuse);
    EXPECT_EQ(x.specular, y.specular);
    EXPECT_EQ(x.shininess, y.shininess);
    EXPECT_EQ(x.baseColor, y.baseColor);
    EXPECT_EQ(x.metallic, y.metallic);
    EXPECT_EQ(x.roughness, y.roughness);
    EXPECT_EQ(x.reflectance, y.reflectance);
    EXPECT_EQ(x.anisotropy, y.anisotropy);
    EXPECT_EQ(x.anisotropyRotation, y.anisotropyRotation);
    EXPECT_EQ(x.alphaX, y.alphaX);
    EXPECT_EQ(x.alphaY, y.alphaY);
    EXPECT_EQ(x.opacity, y.opacity);
    EXPECT_EQ(x.emissive, y.emissive);
    EXPECT_EQ(x.energyCompensation, y.energyCompensation);
  }
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    SCOPED_TRACE("object " + std::to_string(i));
    const Object &x = a.objects[i], &y = b.objects[i];
    EXPECT_EQ(x.name, y.name);
    ASSERT_EQ(x.mesh.index(), y.mesh.index());
    if (const auto* p = std::get_if<PrimitiveSpec>(&x.mesh)) {
      const auto& q = std::get<PrimitiveSpec>(y.mesh);
      EXPECT_EQ(p->primitive, q.primitive);
      const std::string k = p->primitive;
      if (k != "cube" && k != "plane") {
        EXPECT_EQ(p->radius, q.radius);
      }
      if (k == "cube" || k == "plane") {
        EXPECT_EQ(p->size, q.size);
      }
      if (k == "pyramid" || k == "cone" || k == "cylinder") {
        EXPECT_EQ(p->height, q.height);
      }
      if (k == "torus") {
        EXPECT_EQ(p->minorRadius, q.minorRadius);
      }
      if (k == "uv-sphere" || k == "torus") {
        EXPECT_EQ(p->stacks, q.stacks);
      }
      if (k == "uv-sphere" || k == "torus" || k == "cone" || k == "cylinder") {
        EXPECT_EQ(p->slices, q.slices);
      }
      if (k == "icosphere" || k == "plane") {
        EXPECT_EQ(p->subdivisions, q.subdivisions);
      }
      if (k == "pyramid") {
        EXPECT_EQ(p->sides, q.sides);
      }
    } else {
      EXPECT_EQ(std::get<FileMeshSpec>(x.mesh).file, std::get<FileMeshSpec>(y.mesh).file);
    }
    EXPECT_EQ(x.normals, y.normals);
    EXPECT_EQ(x.creaseAngle, y.creaseAngle);
    EXPECT_EQ(x.material, y.material);
    EXPECT_EQ(x.transform.translate, y.transform.translate);
    EXPECT_EQ(x.transform.rotate, y.transform.rotate);
    EXPECT_EQ(x.transform.scale, y.transform.scale);
  }
  EXPECT_EQ(a.render.width, b.render.width);
  EXPECT_EQ(a.render.height, b.render.height);
  EXPECT_EQ(a.render.shading, b.render.shading);
  EXPECT_EQ(a.render.interpolation, b.render.interpolation);
  EXPECT_EQ(a.render.samples, b.render.samples);
  EXPECT_EQ(a.render.background, b.render.background);
  EXPECT_EQ(a.render.transparentBackground, b.render.transparentBackground);
  EXPECT_EQ(a.render.cull, b.render.cull);
  EXPECT_EQ(a.render.encoding, b.render.encoding);
  EXPECT_EQ(a.render.toneMap, b.render.toneMap);
  EXPECT_EQ(a.render.exposure, b.render.exposure);
}

TEST(SceneJson, RoundTripsThroughText) {
  const Scene s = parseSceneText(kExample, kFile);
  const std::string text = sceneToJsonText(s);
  // The file path is written relative to the scene's folder, as it was given.
  EXPECT_THAT(text, HasSubstr("\"file\": \"models/bunny.obj\""));
  EXPECT_THAT(text, HasSubstr("\n  \"camera\": {\n    \"projection\": \"orthographic\""));  // 2-space indent
  EXPECT_THAT(text, HasSubstr("\"near\": 0.5"));
  EXPECT_THAT(text, HasSubstr("\"position\": [1.0, 2.0, 3.0],"));  // number arrays on one line
  EXPECT_THAT(text, HasSubstr("0.1,"));                            // floats printed shortest, not 0.10000000149011612
  const Scene again = parseSceneText(text, kFile);
  expectSameScene(s, again);
  EXPECT_EQ(sceneToJsonText(again), text);
}

TEST(SceneJson, TransparentBackgroundRoundTrips) {
  const Scene s = parseSceneText(R"({"render": {"background": "none"}})");
  EXPECT_TRUE(s.render.transparentBackground);
  EXPECT_EQ(s.render.background, glm::vec3(0.0f));
  const std::string text = sceneToJsonText(s);
  EXPECT_THAT(text, HasSubstr("\"background\": \"none\""));
  EXPECT_TRUE(parseSceneText(text).render.transparentBackground);
  EXPECT_FALSE(parseSceneText(R"({"render": {"background": [0, 0, 0]}})").render.transparentBackground);
}

TEST(SceneJson, BuiltInScenesRoundTrip) {
  for (const Scene& s : {defaultScene(), sphereScene(), cubeScene()}) {
    const Scene again = parseSceneText(sceneToJsonText(s));
    expectSameScene(s, again);
  }
}

TEST(SceneJson, LoadsAFileAndResolvesPathsAgainstItsFolder) {
  test::TempDir dir;
  std::filesystem::create_directories(dir.path() / "sub");
  const std::filesystem::path file = dir.path() / "sub" / "scene.json";
  test::writeTextFile(file, R"({"objects": [{"mesh": {"file": "../meshes/a.obj"}},
                                          {"mesh": {"file": "/abs/b.obj"}}]})");
  const Scene s = loadSceneFile(file);
  EXPECT_EQ(s.sourceFile, file);
  EXPECT_EQ(std::get<FileMeshSpec>(s.objects[0].mesh).file, dir.path() / "meshes" / "a.obj");
  EXPECT_EQ(std::get<FileMeshSpec>(s.objects[1].mesh).file, std::filesystem::path("/abs/b.obj"));
}

TEST(SceneJson, ModelFilesDefaultToTheCreaseAngleOfADirectRender) {
  // One default for model files whether rendered directly or named in a scene (60); 180 for
  // primitives; a given crease_angle is kept.
  const Scene s = parseSceneText(R"({"objects": [{"mesh": {"file": "a.obj"}},
                                                 {"mesh": {"file": "b.obj"}, "crease_angle": 180},
                                                 {"mesh": {"primitive": "cube"}, "normals": "mean"}]})");
  EXPECT_EQ(s.objects[0].creaseAngle, kModelFileCreaseAngle);
  EXPECT_EQ(kModelFileCreaseAngle, 60.0f);
  EXPECT_EQ(s.objects[1].creaseAngle, 180.0f);
  EXPECT_EQ(s.objects[2].creaseAngle, 180.0f);
}

TEST(SceneJson, MissingFileIsAnError) {
  try {
    loadSceneFile("/nonexistent/scene.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/scene.json: cannot open the scene file");
    EXPECT_EQ(e.exitCode(), ExitCode::BadInput);
  }
}

// The message of parsing `text` as "s.json", or "" if it parsed.
std::string errorOf(const std::string& text) {
  try {
    parseSceneText(text, "s.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SceneJson, AFileOverTheSizeLimitIsRefusedUnread) {
  test::TempDir dir;
  {
    std::ofstream out(dir / "big.json", std::ios::binary);
    out << "{}";
    out.seekp(std::streamoff(kMaxSceneFileBytes));
    out << ' ';
  }
  try {
    loadSceneFile(dir / "big.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "big.json").string() + ": is " + std::to_string(kMaxSceneFileBytes + 1) +
                                         " bytes; the limit for a scene file is 16 MiB");
  }
}

TEST(SceneJson, SyntaxErrorsGiveLineAndColumn) {
  const std::string m = errorOf("{\n  \"camera\": {\n    \"fov_y\": 45,\n  }\n}");
  EXPECT_THAT(m, HasSubstr("s.json:4:3: invalid JSON: "));
  EXPECT_THAT(m, HasSubstr("unexpected '}'"));
  EXPECT_EQ(errorOf("{\"render\":\n {\"width\": 1e999}}"),
            "s.json:2:12: invalid JSON: number overflow parsing '1e999'");
  EXPECT_THAT(errorOf(""), HasSubstr("s.json:1:1: invalid JSON"));
}

TEST(SceneJson, DuplicateKeysAreErrors) {
  EXPECT_EQ(errorOf(R"({"lights": [{}, {"color": [1,1,1], "intensity": 1, "intensity": 2}]})"),
            "s.json: lights[1].intensity: duplicate key");
  EXPECT_EQ(errorOf(R"({"render": {}, "render": {}})"), "s.json: render: duplicate key");
  EXPECT_EQ(errorOf(R"({"materials": {"a b": {"diffuse": [1,1,1], "diffuse": [1,1,1]}}})"),
            "s.json: materials[\"a b\"].diffuse: duplicate key");
}

// 100,000 levels of arrays (a 200 kB file): refused while parsing, with the path of the
// value that went one level too deep; nothing recurses over the nesting (dumping the value
// for the message used to overflow the stack).
TEST(SceneJson, NestingIsBoundedWhileParsing) {
  const int deep = 100000;
  const std::string text = "{\"camera\": " + std::string(deep, '[') + std::string(deep, ']') + "}";
  const std::string m = errorOf(text);
  std::string path = "camera";
  for (int i = 1; i < kMaxJsonDepth; ++i) path += "[0]";
  EXPECT_EQ(m, "s.json: " + path + ": nested deeper than 32 levels (the scene format needs at most 5)");
  // Objects count alike; at the limit itself the parse goes on to the format's own checks.
  std::string objects;
  for (int i = 0; i < 40; ++i) objects += "{\"a\": ";
  objects += "1" + std::string(40, '}');
  EXPECT_THAT(errorOf(objects), HasSubstr("nested deeper than 32 levels"));
  const std::string atLimit =
      "{\"camera\": " + std::string(kMaxJsonDepth - 1, '[') + std::string(kMaxJsonDepth - 1, ']') + "}";
  EXPECT_EQ(errorOf(atLimit), "s.json: camera: expected an object, got " + std::string(kMaxJsonDepth - 1, '[') +
                                  std::string(kMaxQuoted - 3 - (kMaxJsonDepth - 1), ']') + "...");
}

// Messages quote at most 40 characters of what they found, however large it is.
TEST(SceneJson, MessagesQuoteAShortExcerpt) {
  const std::string longName(100000, 'x');
  EXPECT_EQ(errorOf(R"({"camera": [)" + std::string("1,", 0) + "\"" + longName + "\"]}"),
            "s.json: camera: expected an object, got [\"" + std::string(kMaxQuoted - 5, 'x') + "...");
  EXPECT_EQ(
      errorOf(R"({"render": {"shading": ")" + longName + R"("}})"),
      "s.json: render.shading: expected one of 'flat', 'gouraud', 'phong', 'exact', got '" + excerpt(longName) + "'");
  EXPECT_EQ(errorOf("{\"" + longName + "\": 1}"), "s.json: [\"" + excerpt(longName) +
                                                      "\"]: unknown key; expected one of 'camera', 'lights', "
                                                      "'materials', 'objects', 'render'");
  EXPECT_EQ(errorOf(R"({"objects": [{"material": ")" + longName + R"("}]})"),
            "s.json: objects[0].material: unknown material '" + excerpt(longName) +
                "'; expected a name from 'materials' or a preset");
  EXPECT_EQ(excerpt(longName).size(), kMaxQuoted);
  // An excerpt ends on a character boundary: "é" is two bytes in UTF-8.
  std::string accents;
  for (int i = 0; i < 30; ++i) accents += "\xC3\xA9";
  EXPECT_EQ(excerpt(accents), accents.substr(0, 36) + "...");
}

// The work of parsing (values built, members scanned, keys sorted, names compared), counted:
// linear in the input. An array of n empty objects cost quadratic time (nlohmann's callback
// parser rescans the parent array at every object's end): 6.7 s for 200,000.
std::uint64_t parseWork(const std::string& text) {
  work::reset();
  errorOf(text);
  return work::count();
}

TEST(SceneJson, ParsingCostsLinearWork) {
  auto objects = [](int n) {
    std::string t = R"({"objects": [)";
    for (int i = 0; i < n; ++i) t += i ? ",{}" : "{}";
    return t + "]}";
  };
  const double small = double(parseWork(objects(2000))), large = double(parseWork(objects(16000)));
  EXPECT_GT(small, 2000.0);
  EXPECT_NEAR(large / small, 8.0, 0.1);
  // Lights with every key (each object's keys sorted for duplicates, scanned by the parser).
  auto lights = [](int n) {
    std::string t = R"({"lights": [)";
    for (int i = 0; i < n; ++i)
      t += std::string(i ? "," : "") +
           R"({"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0], "color": [1, 1, 1],
               "intensity": 1, "attenuation": [1, 0, 0], "inner_cone": 10, "outer_cone": 20})";
    return t + "]}";
  };
  const double l1 = double(parseWork(lights(500))), l8 = double(parseWork(lights(4000)));
  EXPECT_NEAR(l8 / l1, 8.0, 0.1);
  // A did-you-mean over 100,000 characters cost 44 s: no suggestion is looked for past
  // kMaxSuggestedWord, and the candidates cost the same at any length.
  auto unknownKey = [](std::size_t length) { return "{\"" + std::string(length, 'r') + "ender\": {}}"; };
  EXPECT_LE(parseWork(unknownKey(100000)), parseWork(unknownKey(10)) + 100);
  // Many materials, and an object naming one that does not exist: each candidate name is
  // compared in O(length of the name asked for).
  auto materials = [](int n) {
    std::string t = R"({"materials": {)";
    char name[32];
    for (int i = 0; i < n; ++i) {
      std::snprintf(name, sizeof name, "%s\"m-%06d\": {}", i ? "," : "", i);
      t += name;
    }
    return t + R"(}, "objects": [{"material": "m-00007x"}]})";
  };
  EXPECT_THAT(errorOf(materials(100)), HasSubstr("did you mean 'm-000070'?"));
  const double m1 = double(parseWork(materials(1000))), m8 = double(parseWork(materials(8000)));
  // The one object of n keys sorts them once: n log n comparisons beside the linear rest.
  EXPECT_GT(m8 / m1, 7.5);
  EXPECT_LT(m8 / m1, 8.0 * 1.35);
}

TEST(Messages, EditDistanceWithinABandIsExactUpToItsLimit) {
  const char* words[] = {"",        "a",      "ab",      "color", "colour", "COLOR",     "tone_map",
                         "tonemap", "kitten", "sitting", "flaw",  "lawn",   "intention", "execution"};
  for (const char* a : words)
    for (const char* b : words)
      for (std::size_t limit : {0u, 1u, 2u, 3u, 5u}) {
        const std::size_t d = editDistance(a, b);
        EXPECT_EQ(editDistanceWithin(a, b, limit), std::min(d, limit + 1)) << a << " / " << b << " " << limit;
      }
  EXPECT_EQ(editDistance("kitten", "sitting"), 3u);  // Levenshtein's classic example
  EXPECT_EQ(editDistance("intention", "execution"), 5u);
  // Cost O(limit * length): a band of 5 cells per row.
  work::reset();
  EXPECT_EQ(editDistanceWithin(std::string(10000, 'a'), std::string(10000, 'a'), 2), 0u);
  EXPECT_LE(work::count(), 5u * 10000u);
}

TEST(SceneJson, UnknownKeysSuggestTheClosest) {
  EXPECT_EQ(errorOf(R"({"lights": [{"colour": [1, 1, 1]}]})"),
            "s.json: lights[0].colour: unknown key; did you mean 'color'?");
  EXPECT_EQ(errorOf(R"({"camra": {}})"), "s.json: camra: unknown key; did you mean 'camera'?");
  EXPECT_EQ(errorOf(R"({"render": {"tonemap": "aces"}})"),
            "s.json: render.tonemap: unknown key; did you mean 'tone_map'?");
  EXPECT_THAT(errorOf(R"({"render": {"resolution": 5}})"),
              HasSubstr("s.json: render.resolution: unknown key; expected one of 'width', 'height',"));
  // A key of another light type names the type.
  EXPECT_THAT(errorOf(R"({"lights": [{"type": "directional", "position": [0, 1, 0]}]})"),
              HasSubstr("s.json: lights[0].position: not used by a directional light (its keys: "
                        "'type', 'direction'"));
  EXPECT_THAT(errorOf(R"({"objects": [{"mesh": {"primitive": "cube", "radius": 1}}]})"),
              HasSubstr("s.json: objects[0].mesh.radius: not a parameter of 'cube' (its keys: "
                        "'primitive', 'size', 'subdivisions')"));
  EXPECT_THAT(errorOf(R"({"objects": [{"mesh": {"primitive": "torus", "minor_radus": 1}}]})"),
              HasSubstr("did you mean 'minor_radius'?"));
}

TEST(SceneJson, UnknownNamesListTheValidOnes) {
  EXPECT_EQ(errorOf(R"({"render": {"shading": "phnog"}})"),
            "s.json: render.shading: expected one of 'flat', 'gouraud', 'phong', 'exact', got "
            "'phnog'; did you mean 'phong'?");
  EXPECT_EQ(errorOf(R"({"render": {"tone_map": "filmic"}})"),
            "s.json: render.tone_map: expected one of 'clamp', 'reinhard', 'aces', "
            "'pbr-neutral', got 'filmic'");
  EXPECT_THAT(errorOf(R"({"materials": {"m": {"model": "cook-torance"}}})"),
              HasSubstr("s.json: materials.m.model: expected one of 'lambert', 'phong', "));
  EXPECT_THAT(errorOf(R"({"materials": {"m": {"model": "cook-torance"}}})"),
              HasSubstr("got 'cook-torance'; did you mean 'cook-torrance'?"));
  EXPECT_THAT(errorOf(R"({"lights": [{"type": "spotlight"}]})"),
              HasSubstr("s.json: lights[0].type: expected one of 'ambient', 'directional', 'point', 'spot'"));
  EXPECT_THAT(errorOf(R"({"objects": [{"mesh": {"primitive": "sphere"}}]})"),
              HasSubstr("s.json: objects[0].mesh.primitive: expected one of 'uv-sphere', "));
  EXPECT_EQ(errorOf(R"({"materials": {"m": {"preset": "gld"}}})"),
            "s.json: materials.m.preset: unknown preset 'gld'; did you mean 'gold'?");
  EXPECT_EQ(errorOf(R"({"materials": {"shiny": {}}, "objects": [{"material": "shiny"}, {"material": "shiyn"}]})"),
            "s.json: objects[1].material: unknown material 'shiyn'; did you mean 'shiny'?");
  EXPECT_EQ(errorOf(R"({"objects": [{"material": "glod"}]})"),
            "s.json: objects[0].material: unknown material 'glod'; did you mean 'gold'?");
  EXPECT_EQ(errorOf(R"({"objects": [{"material": "unobtainium"}]})"),
            "s.json: objects[0].material: unknown material 'unobtainium'; expected a name from "
            "'materials' or a preset");
}

struct Rejected {
  const char* text;
  const char* message;  // the whole message after "s.json: "
};

class SceneJsonRejects : public ::testing::TestWithParam<Rejected> {};

TEST_P(SceneJsonRejects, WithPathAndExpectation) {
  EXPECT_EQ(errorOf(GetParam().text), std::string("s.json: ") + GetParam().message);
}

// The path the message names is also carried apart (the public API and Python hand it on);
// the triangle budget names the primitive's largest count, not a value's path.
TEST_P(SceneJsonRejects, CarriesThePathItNames) {
  const std::string message = GetParam().message;
  try {
    parseSceneText(GetParam().text, "s.json");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    if (message.find("would make") != std::string::npos) return;
    ASSERT_FALSE(e.jsonPath().empty()) << message;
    EXPECT_EQ(message.substr(0, e.jsonPath().size() + 2), e.jsonPath() + ": ");
  }
}

// One case per rule in docs/scene-format.md ("Validation").
const Rejected kRejected[] = {
    // types
    {R"([])", "(root): expected an object, got []"},
    {R"({"camera": {"position": [1, 2]}})", "camera.position: expected an array of 3 numbers, got [1,2]"},
    {R"({"camera": {"position": [1, "2", 3]}})", "camera.position: expected an array of 3 numbers, got [1,\"2\",3]"},
    {R"({"camera": {"fov_y": "wide"}})", "camera.fov_y: expected a number, got \"wide\""},
    {R"({"camera": {"fov_y": null}})", "camera.fov_y: expected a number, got null"},
    {R"({"render": {"width": 640.5}})", "render.width: expected an integer, got 640.5"},
    {R"({"render": {"width": 1e40}})", "render.width: expected an integer in [-2147483648, 2147483647], got 1e+40"},
    {R"({"camera": {"near": 1e39}})", "camera.near: expected a number within single precision range, got 1e+39"},
    {R"({"lights": {}})", "lights: expected an array, got {}"},
    {R"({"lights": [{"shadows": 1}]})", "lights[0].shadows: expected true, false or an object, got 1"},
    {R"({"materials": {"m": {"energy_compensation": 1}}})",
     "materials.m.energy_compensation: expected true or false, got 1"},
    {R"({"objects": [{"name": 3}]})", "objects[0].name: expected a string, got 3"},
    {R"({"objects": [{"transform": {"scale": "big"}}]})",
     "objects[0].transform.scale: expected a number or an array of 3 numbers, got \"big\""},
    // camera
    {R"({"camera": {"near": 0}})", "camera.near: expected a number in [1e-06, 1e+06], got 0"},
    {R"({"camera": {"near": -1}})", "camera.near: expected a number in [1e-06, 1e+06], got -1"},
    {R"({"camera": {"near": 5, "far": 5}})", "camera.far: expected a number greater than camera.near (5), got 5"},
    {R"({"camera": {"fov_y": 180}})", "camera.fov_y: expected a number in [0.001, 180), got 180"},
    {R"({"camera": {"fov_y": 0}})", "camera.fov_y: expected a number in [0.001, 180), got 0"},
    {R"({"camera": {"height": 0}})", "camera.height: expected a number in [1e-06, 1e+06], got 0"},
    {R"({"camera": {"up": [0, 0, 0]}})", "camera.up: expected a non-zero vector, got [0, 0, 0]"},
    {R"({"camera": {"position": [0, 5, 0], "target": [0, 0, 0]}})",
     "camera.up: expected a vector not parallel to the view direction target - position = [0, -5, 0], got [0, 1, 0]"},
    {R"({"camera": {"position": [1, 1, 1], "target": [1, 1, 1]}})",
     "camera.target: expected a point other than camera.position, got [1, 1, 1]"},
    // lights
    {R"({"lights": [{"color": [1, -0.5, 0]}]})", "lights[0].color[1]: expected a number in [0, 1e+06], got -0.5"},
    {R"({"lights": [{"intensity": -2}]})", "lights[0].intensity: expected a number in [0, 1e+06], got -2"},
    {R"({"lights": [{"type": "directional", "direction": [0, 0, 0]}]})",
     "lights[0].direction: expected a non-zero vector, got [0, 0, 0]"},
    {R"({"lights": [{"attenuation": [0, 0, 0]}]})",
     "lights[0].attenuation: expected at least one positive coefficient, got [0, 0, 0]"},
    {R"({"lights": [{"attenuation": [1, -1, 0]}]})",
     "lights[0].attenuation[1]: expected a number in [0, 1e+06], got -1"},
    {R"({"lights": [{"type": "spot", "inner_cone": 40, "outer_cone": 30}]})",
     "lights[0].inner_cone: expected at most outer_cone (30), got 40"},
    {R"({"lights": [{"type": "spot", "outer_cone": 90}]})",
     "lights[0].outer_cone: expected a number in [0, 90), got 90"},
    {R"({"lights": [{"type": "spot", "inner_cone": -5}]})",
     "lights[0].inner_cone: expected a number in [0, 90), got -5"},
    {R"({"lights": [{"type": "ambient", "shadows": true}]})",
     "lights[0].shadows: not used by an ambient light (its keys: 'type', 'color', 'intensity')"},
    {R"({"lights": [{"shadows": {"map_size": 8}}]})",
     "lights[0].shadows.map_size: expected an integer in [16, 16384], got 8"},
    {R"({"lights": [{"shadows": {"pcf_size": 0}}]})",
     "lights[0].shadows.pcf_size: expected an integer in [1, 15], got 0"},
    {R"({"lights": [{"shadows": {"bias": -0.1}}]})",
     "lights[0].shadows.bias: expected a number in [0, 1e+06], got -0.1"},
    {R"({"lights": [{"shadows": {"light_size": 0}}]})",
     "lights[0].shadows.light_size: expected a number in [1e-06, 1e+06], got 0"},
    {R"({"lights": [{"shadows": {"filter": "soft"}}]})",
     "lights[0].shadows.filter: expected one of 'hard', 'pcf', 'pcss', 'exact', got 'soft'"},
    // materials
    {R"({"materials": {"m": {"diffuse": [0.5, 0.5, -0.1]}}})",
     "materials.m.diffuse[2]: expected a number in [0, 1e+06], got -0.1"},
    {R"({"materials": {"m": {"base_color": [1.2, 0.5, 0.5]}}})",
     "materials.m.base_color[0]: expected a number in [0, 1], got 1.2"},
    {R"({"materials": {"m": {"roughness": 1.5}}})", "materials.m.roughness: expected a number in [0, 1], got 1.5"},
    {R"({"materials": {"m": {"sheen_color": [0.5, 1.5, 0]}}})",
     "materials.m.sheen_color[1]: expected a number in [0, 1], got 1.5"},
    {R"({"materials": {"m": {"sheen_roughness": -0.25}}})",
     "materials.m.sheen_roughness: expected a number in [0, 1], got -0.25"},
    {R"({"materials": {"m": {"model": "oren-nayar", "roughness": 2}}})",
     "materials.m.roughness: expected a number in [0, 1.5707964], got 2"},
    {R"({"materials": {"m": {"metallic": -0.1}}})", "materials.m.metallic: expected a number in [0, 1], got -0.1"},
    {R"({"materials": {"m": {"anisotropy": 1.1}}})", "materials.m.anisotropy: expected a number in [-1, 1], got 1.1"},
    {R"({"materials": {"m": {"shininess": -1}}})", "materials.m.shininess: expected a number in [0, 1e+06], got -1"},
    {R"({"materials": {"m": {"alpha_x": 0}}})", "materials.m.alpha_x: expected a number in [0.001, 1e+06], got 0"},
    {R"({"materials": {"m": {"opacity": 2}}})", "materials.m.opacity: expected a number in [0, 1], got 2"},
    {R"({"materials": {"": {}}})", "materials: expected non-empty material names, got \"\""},
    // objects
    {R"({"objects": [{}, {}, {"mesh": {"radius": -1}}]})",
     "objects[2].mesh.radius: expected a number in [1e-06, 1e+06], got -1"},
    {R"({"objects": [{"mesh": {"primitive": "cube", "size": 0}}]})",
     "objects[0].mesh.size: expected a number in [1e-06, 1e+06], got 0"},
    {R"({"objects": [{"mesh": {"stacks": 1}}]})", "objects[0].mesh.stacks: expected an integer >= 2, got 1"},
    {R"({"objects": [{"mesh": {"slices": 0}}]})", "objects[0].mesh.slices: expected an integer >= 3, got 0"},
    {R"({"objects": [{"mesh": {"primitive": "icosphere", "subdivisions": 10}}]})",
     "objects[0].mesh.subdivisions: expected an integer in [0, 9], got 10"},
    {R"({"objects": [{"mesh": {"primitive": "pyramid", "sides": 2}}]})",
     "objects[0].mesh.sides: expected an integer >= 3, got 2"},
    {R"({"objects": [{"mesh": {"primitive": "cone", "height": -1}}]})",
     "objects[0].mesh.height: expected a number in [1e-06, 1e+06], got -1"},
    {R"({"objects": [{"mesh": {"primitive": "plane", "subdivisions": -1}}]})",
     "objects[0].mesh.subdivisions: expected an integer >= 0, got -1"},
    {R"({"objects": [{"mesh": {"primitive": "torus", "radius": 1, "minor_radius": 1}}]})",
     "objects[0].mesh.minor_radius: expected a number in [1e-06, radius = 1), got 1"},
    {R"({"objects": [{"mesh": {"primitive": "cube", "file": "a.obj"}}]})",
     "objects[0].mesh: expected either 'primitive' or 'file', got both"},
    {R"({"objects": [{"mesh": {"file": ""}}]})", "objects[0].mesh.file: expected a file path, got \"\""},
    {R"({"objects": [{"crease_angle": 200}]})", "objects[0].crease_angle: expected a number in [0, 180], got 200"},
    {R"({"objects": [{"material": ""}]})", "objects[0].material: expected a material name, got \"\""},
    {R"({"objects": [{"normals": "smooth"}]})",
     "objects[0].normals: expected one of 'analytic', 'face', 'mean', 'area', 'angle', got 'smooth'"},
    {R"({"objects": [{"transform": {"scale": 0}}]})",
     "objects[0].transform.scale: expected a number in [1e-06, 1e+06], got 0"},
    {R"({"objects": [{"transform": {"scale": [1, -1, 1]}}]})",
     "objects[0].transform.scale[1]: expected a number in [1e-06, 1e+06], got -1"},
    // triangle budget, checked before anything is built
    {R"({"objects": [{}, {}, {"mesh": {"stacks": 200000, "slices": 200}}]})",
     "objects[2].mesh.stacks: 200000 stacks x 200 slices would make 80M triangles; the limit is 50M"},
    {R"({"objects": [{"mesh": {"primitive": "cylinder", "slices": 20000000}}]})",
     "objects[0].mesh.slices: 20000000 slices would make 80M triangles; the limit is 50M"},
    {R"({"objects": [{"mesh": {"primitive": "plane", "subdivisions": 2000000000}}]})",
     "objects[0].mesh.subdivisions: 2000000000 subdivisions would make 8e+18 triangles; the limit is 50M"},
    // render
    {R"({"render": {"width": 0}})", "render.width: expected an integer in [1, 16384], got 0"},
    {R"({"render": {"height": 16385}})", "render.height: expected an integer in [1, 16384], got 16385"},
    {R"({"render": {"samples": 3}})", "render.samples: expected one of 1, 2, 4, 8, got 3"},
    {R"({"render": {"background": [0, -1, 0]}})", "render.background[1]: expected a number in [0, 1e+06], got -1"},
    {R"({"render": {"background": "white"}})",
     "render.background: expected an array of 3 numbers or \"none\", got \"white\""},
    {R"({"render": {"exposure": 0}})", "render.exposure: expected a number in (0, 1e+06], got 0"},
    {R"({"render": {"cull": "front"}})", "render.cull: expected one of 'back', 'none', got 'front'"},
    {R"({"render": {"encoding": "gamma"}})", "render.encoding: expected one of 'srgb', 'linear', got 'gamma'"},
    {R"({"render": {"interpolation": "affine"}})",
     "render.interpolation: expected one of 'perspective', 'screen', got 'affine'"},
    {R"({"camera": {"projection": "fisheye"}})",
     "camera.projection: expected one of 'perspective', 'orthographic', got 'fisheye'"},
};

INSTANTIATE_TEST_SUITE_P(Rules, SceneJsonRejects, ::testing::ValuesIn(kRejected));

TEST(SceneJson, TooManyLights) {
  std::string text = R"({"lights": [)";
  for (int i = 0; i < 65; ++i) text += std::string(i ? "," : "") + "{}";
  text += "]}";
  EXPECT_EQ(errorOf(text), "s.json: lights: expected at most 64 lights, got 65");
  text = R"({"lights": [{})";
  for (int i = 1; i < 64; ++i) text += ",{}";
  text += "]}";
  EXPECT_EQ(errorOf(text), "");
}

TEST(SceneJson, NoFileNameWhenParsedFromText) {
  try {
    parseSceneText(R"({"render": {"samples": 3}})");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "render.samples: expected one of 1, 2, 4, 8, got 3");
  }
}

}  // namespace
}  // namespace shadelab::scene
