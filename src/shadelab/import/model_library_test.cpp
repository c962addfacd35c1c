// ModelLibrary's textures: decoded once per image, bound to their slots with the glTF
// sampler, transform, texCoord and scale, passed through prepareScene, and a decode failure
// turned into a warning with the slot left out.
#include <shadelab/import/model_library.h>

#include <shadelab/core/color.h>

#include "support/test_support.h"

#include <stb/stb_image_write.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace shadelab::import {
namespace {

// One triangle in z = 0 with positions, normals and two UV sets, in tri.bin.
void writeTriangleBin(const std::filesystem::path& p) {
  const float f[] = {0,    0,    0,     1,    0,    0,    0, 1, 0,  // POSITION
                     0,    0,    1,     0,    0,    1,    0, 0, 1,  // NORMAL
                     0,    0,    1,     0,    0,    1,              // TEXCOORD_0
                     0.5f, 0.5f, 0.25f, 0.5f, 0.5f, 0.75f};         // TEXCOORD_1
  const std::uint16_t idx[4] = {0, 1, 2, 0};                        // padded to 4 bytes
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(f), sizeof f);
  out.write(reinterpret_cast<const char*>(idx), sizeof idx);
}

constexpr const char* kGltf = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "extensionsUsed": ["KHR_texture_transform"],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "TEXCOORD_1": 3},
                              "indices": 4, "material": 0}]}],
  "buffers": [{"uri": "tri.bin", "byteLength": 128}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 120}, {"buffer": 0, "byteOffset": 120, "byteLength": 6}],
  "accessors": [
    {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
    {"bufferView": 0, "byteOffset": 36, "componentType": 5126, "count": 3, "type": "VEC3"},
    {"bufferView": 0, "byteOffset": 72, "componentType": 5126, "count": 3, "type": "VEC2"},
    {"bufferView": 0, "byteOffset": 96, "componentType": 5126, "count": 3, "type": "VEC2"},
    {"bufferView": 1, "byteOffset": 0, "componentType": 5123, "count": 3, "type": "SCALAR"}],
  "materials": [{"name": "painted", "alphaMode": "MASK", "alphaCutoff": 0.3,
    "pbrMetallicRoughness": {"baseColorTexture": {"index": 0,
        "extensions": {"KHR_texture_transform": {"offset": [0.5, 0.25], "scale": [2, 3]}}},
      "metallicRoughnessTexture": {"index": 2}},
    "normalTexture": {"index": 1, "texCoord": 1, "scale": 0.7},
    "occlusionTexture": {"index": 0, "strength": 0.4}}],
  "samplers": [{"wrapS": 33071, "wrapT": 33648}],
  "textures": [{"source": 0, "sampler": 0}, {"source": 0}, {"source": 1}],
  "images": [{"uri": "colour.png"}, {"uri": "broken.png"}]})";

TEST(ModelLibrary, BindsDecodedTexturesToTheirSlots) {
  test::TempDir dir;
  writeTriangleBin(dir / "tri.bin");
  // 4x2 RGBA, first texel sRGB code 128 in R, alpha 200.
  std::vector<unsigned char> px(4 * 2 * 4, 255);
  px[0] = 128;
  px[3] = 200;
  ASSERT_NE(stbi_write_png((dir / "colour.png").c_str(), 4, 2, 4, px.data(), 4 * 4), 0);
  test::writeTextFile(dir / "broken.png", "not an image");
  test::writeTextFile(dir / "m.gltf", kGltf);

  std::vector<std::string> warned;
  ModelLibrary lib({}, [&](const std::string& w) { warned.push_back(w); });
  const LoadedModel& m = lib.load(dir / "m.gltf", scene::NormalMode::Analytic, 60.0f);
  ASSERT_EQ(m.parts.size(), 1u);
  const scene::MeshFilePart& part = *m.parts.begin();
  ASSERT_TRUE(part.textures);
  const scene::MaterialTextures& t = *part.textures;

  ASSERT_TRUE(t.baseColor);
  const Texture& base = *t.baseColor->texture;
  ASSERT_EQ(base.levels.size(), 3u);                                        // 4x2, 2x1, 1x1
  EXPECT_FLOAT_EQ(base.levels[0].at(0, 0).x, srgbDecode(128.0f / 255.0f));  // sRGB colour map
  EXPECT_FLOAT_EQ(base.levels[0].at(0, 0).w, 200.0f / 255.0f);              // alpha linear
  EXPECT_EQ(t.baseColor->wrapS, Wrap::ClampToEdge);
  EXPECT_EQ(t.baseColor->wrapT, Wrap::MirroredRepeat);
  const glm::vec3 uv = t.baseColor->uvTransform * glm::vec3(1.0f, 1.0f, 1.0f);
  EXPECT_FLOAT_EQ(uv.x, 2.5f);  // scale then offset
  EXPECT_FLOAT_EQ(uv.y, 3.25f);

  // The same image as a linear data map is decoded separately; texture 1 has no sampler.
  ASSERT_TRUE(t.normal);
  EXPECT_NE(t.normal->texture, t.baseColor->texture);
  EXPECT_FLOAT_EQ(t.normal->texture->levels[0].at(0, 0).x, 128.0f / 255.0f);
  EXPECT_EQ(t.normal->texCoord, 1);
  EXPECT_FLOAT_EQ(t.normal->scale, 0.7f);
  EXPECT_EQ(t.normal->wrapS, Wrap::Repeat);
  // Occlusion is linear too: the normal map's decoded copy, shared.
  ASSERT_TRUE(t.occlusion);
  EXPECT_EQ(t.occlusion->texture, t.normal->texture);
  EXPECT_FLOAT_EQ(t.occlusion->scale, 0.4f);
  EXPECT_EQ(t.alphaMode, scene::AlphaMode::Mask);
  EXPECT_FLOAT_EQ(t.alphaCutoff, 0.3f);

  // broken.png: a warning, and the metallic-roughness slot falls back to the factors.
  EXPECT_FALSE(t.metallicRoughness);
  ASSERT_EQ(warned.size(), 1u);
  EXPECT_NE(warned[0].find("broken.png: cannot decode the image"), std::string::npos) << warned[0];
  EXPECT_NE(warned[0].find("material 'painted' renders its metallic-roughness with the flat factor"), std::string::npos)
      << warned[0];

  ASSERT_TRUE(part.uvs1);
  ASSERT_EQ(part.uvs1->size(), 3u);
  EXPECT_EQ((*part.uvs1)[2], glm::vec2(0.5f, 0.75f));
}

TEST(ModelLibrary, PrepareSceneKeepsTheFileMaterialsTexturesUnlessTheObjectNamesAMaterial) {
  test::TempDir dir;
  writeTriangleBin(dir / "tri.bin");
  std::vector<unsigned char> px(4 * 2 * 4, 255);
  ASSERT_NE(stbi_write_png((dir / "colour.png").c_str(), 4, 2, 4, px.data(), 4 * 4), 0);
  test::writeTextFile(dir / "broken.png", "not an image");
  test::writeTextFile(dir / "m.gltf", kGltf);
  ModelLibrary lib;
  scene::Scene s = lib.sceneFor(dir / "m.gltf", 32, 32);
  const scene::PreparedScene own = lib.prepare(s);
  ASSERT_EQ(own.items.size(), 1u);
  EXPECT_EQ(own.items[0].textures, lib.load(dir / "m.gltf", scene::NormalMode::Analytic, 60.0f).parts[0].textures);
  ASSERT_TRUE(own.items[0].uvs1);
  s.materials["plain"] = scene::Material{};
  s.objects[0].material = "plain";
  const scene::PreparedScene named = lib.prepare(s);
  EXPECT_FALSE(named.items[0].textures);  // the named material has no textures
  EXPECT_TRUE(named.items[0].uvs1);       // the mesh's data stays
}

// The triangle of tri.bin with two camera nodes and a light:
//   node 1 "front": perspective, yfov 0.8 rad, aspectRatio 2, at (1, 2, 10) looking down -z;
//   node 2: orthographic "side", xmag 2, ymag 1, at (5, 0, 0) turned +90 deg about +y (looking
//   down -x, its right along -z);
//   node 3: a point light of 20 cd at (0, 3, 0).
constexpr const char* kCameras = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0, 1, 2, 3]}],
  "nodes": [{"mesh": 0}, {"name": "front", "camera": 0, "translation": [1, 2, 10]},
            {"camera": 1, "translation": [5, 0, 0], "rotation": [0, 0.70710678, 0, 0.70710678]},
            {"translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}],
  "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "aspectRatio": 2.0, "znear": 0.1, "zfar": 100}},
              {"name": "side", "type": "orthographic", "orthographic": {"xmag": 2, "ymag": 1, "znear": 0, "zfar": 50}}],
  "extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 20}]}},
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "buffers": [{"uri": "tri.bin", "byteLength": 128}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}]})";

// Window coordinates (GL's: y up, pixel centres at half-integers) of a world point.
glm::vec2 windowOf(const scene::PreparedScene& p, glm::vec3 world) {
  const glm::vec4 clip = p.clipFromWorld * glm::vec4(world, 1.0f);
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;
  return (ndc + 1.0f) * 0.5f * glm::vec2(float(p.render.width), float(p.render.height));
}

TEST(ModelLibrary, TheFilesFirstCameraReproducesItsProjection) {
  test::TempDir dir;
  writeTriangleBin(dir / "tri.bin");
  test::writeTextFile(dir / "c.gltf", kCameras);
  ModelLibrary lib;
  const scene::PreparedScene p = lib.prepare(lib.sceneFor(dir / "c.gltf"));
  // aspectRatio 2 shapes the image: the height kept, 2 x 480 wide.
  ASSERT_EQ(p.render.width, 960);
  ASSERT_EQ(p.render.height, 480);
  // (2, 3, 0) is (1, 1, -10) in the camera's space: ndc = (1 / 10) / (tan(0.4) (2, 1)).
  const double t = std::tan(0.4);
  const glm::vec2 w = windowOf(p, glm::vec3(2, 3, 0));
  EXPECT_NEAR(w.x, (0.1 / (2.0 * t) + 1.0) * 0.5 * 960.0, 1e-3);
  EXPECT_NEAR(w.y, (0.1 / t + 1.0) * 0.5 * 480.0, 1e-3);
}

TEST(ModelLibrary, AnOrthographicFileCameraByNameReproducesItsProjection) {
  test::TempDir dir;
  writeTriangleBin(dir / "tri.bin");
  test::writeTextFile(dir / "c.gltf", kCameras);
  ModelLibrary lib;
  scene::Scene s = lib.sceneFor(dir / "c.gltf");
  const LoadedModel& m = lib.load(dir / "c.gltf", scene::NormalMode::Analytic, 60.0f);
  ASSERT_EQ(m.cameras.size(), 2u);
  EXPECT_EQ(m.cameras[0].name, "front");  // the camera is unnamed: its node's name
  EXPECT_EQ(m.cameras[1].name, "side");
  scene::CameraRequest r;
  r.camera = "side";
  scene::ImageSize size;
  s.camera = scene::resolveCameras(r, m.bounds, m.cameras, size).front();
  s.render.width = size.width;
  s.render.height = size.height;
  const scene::PreparedScene p = lib.prepare(s);
  ASSERT_EQ(p.render.width, 960);  // xmag / ymag = 2
  ASSERT_EQ(p.render.height, 480);
  EXPECT_TRUE(p.orthographic);
  // (0, 0.5, -1) is 1 along the camera's right (-z) and 0.5 up: ndc (1 / xmag, 0.5 / ymag).
  const glm::vec2 w = windowOf(p, glm::vec3(0, 0.5f, -1));
  EXPECT_NEAR(w.x, (0.5 + 1.0) * 0.5 * 960.0, 1e-3);
  EXPECT_NEAR(w.y, (0.5 + 1.0) * 0.5 * 480.0, 1e-3);
}

TEST(ModelLibrary, AFileWithLightsIsLitByThemAlone) {
  test::TempDir dir;
  writeTriangleBin(dir / "tri.bin");
  test::writeTextFile(dir / "c.gltf", kCameras);
  test::writeTextFile(dir / "dark.gltf", kGltf);  // no lights
  ModelLibrary lib;
  const scene::Scene lit = lib.sceneFor(dir / "c.gltf");
  ASSERT_EQ(lit.lights.size(), 1u);  // no default environment or key added on top
  EXPECT_EQ(lit.lights[0].type, shading::LIGHT_POINT);
  EXPECT_EQ(lit.lights[0].intensity, 20.0f);
  EXPECT_EQ(lit.lights[0].position, glm::vec3(0, 3, 0));
  const scene::Scene dark = lib.sceneFor(dir / "dark.gltf");
  ASSERT_EQ(dark.lights.size(), 2u);  // the default studio environment and key light
  EXPECT_EQ(dark.lights[0].type, shading::LIGHT_ENVIRONMENT);
  EXPECT_EQ(dark.lights[0].preset, "studio");
  EXPECT_EQ(dark.lights[1].type, shading::LIGHT_DIRECTIONAL);
}

// An OBJ quad per material, each material's map_Kd one of `images`.
void writeTexturedObj(const test::TempDir& dir, const std::vector<std::string>& images) {
  std::string mtl, obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
  for (std::size_t i = 0; i < images.size(); ++i) {
    mtl += "newmtl m" + std::to_string(i) + "\nKd 1 1 1\nmap_Kd " + images[i] + "\n";
    obj += "usemtl m" + std::to_string(i) + "\nf 1/1 2/2 3/3 4/4\n";
  }
  test::writeTextFile(dir / "m.mtl", mtl);
  test::writeTextFile(dir / "m.obj", obj);
}

void writeNoisePng(const std::filesystem::path& p, int size, unsigned seed) {
  std::vector<unsigned char> px(std::size_t(size) * std::size_t(size) * 4);
  for (unsigned char& c : px) c = static_cast<unsigned char>((seed = seed * 1664525u + 1013904223u) >> 24);
  ASSERT_NE(stbi_write_png(p.c_str(), size, size, 4, px.data(), size * 4), 0);
}

scene::Scene sceneOf(const std::filesystem::path& model, const std::filesystem::path& sceneFile, int objects = 1) {
  scene::Scene s;
  s.sourceFile = sceneFile;
  for (int i = 0; i < objects; ++i) {
    scene::Object o;
    o.mesh = scene::FileMeshSpec{model};
    o.creaseAngle = 10.0f * float(i);  // another cache entry of the same file each
    s.objects.push_back(o);
  }
  return s;
}

// K references to one image (here 8 materials, in 3 loads of the model with different
// crease angles) decode it once and cost the render's budget once: they took K decodes, a
// 6000x6000 PNG of 35 kB costing 0.76 GB each.
TEST(ModelLibrary, AnImageUsedManyTimesIsDecodedAndChargedOnce) {
  test::TempDir dir;
  writeNoisePng(dir / "tex.png", 64, 1);
  writeTexturedObj(dir, std::vector<std::string>(8, "tex.png"));
  const std::uint64_t textureBytes = 16 * (64 * 64 + 32 * 32 + 16 * 16 + 8 * 8 + 4 * 4 + 2 * 2 + 1);
  ImportOptions o;
  o.limits.maxBytes = 3 * textureBytes;  // one decode (two at once while it is made), never 8
  ModelLibrary lib(o);
  const scene::PreparedScene p = lib.prepare(sceneOf(dir / "m.obj", dir / "scene.json", 3));
  ASSERT_EQ(p.items.size(), 24u);
  for (const scene::DrawItem& item : p.items) {
    ASSERT_TRUE(item.textures && item.textures->baseColor);
    EXPECT_EQ(item.textures->baseColor->texture, p.items[0].textures->baseColor->texture);
  }
  EXPECT_EQ(p.items[0].textures->baseColor->texture->byteSize(), textureBytes);
  // The next render charges it again, once.
  EXPECT_EQ(lib.prepare(sceneOf(dir / "m.obj", dir / "scene.json", 3)).items.size(), 24u);
}

// Distinct images add up over the whole render, across model files: the budget error
// names the scene file, the object's JSON path and the image.
TEST(ModelLibrary, TexturesOfAllModelsShareTheRendersBudget) {
  test::TempDir dir;
  writeNoisePng(dir / "a.png", 64, 1);
  writeNoisePng(dir / "b.png", 64, 2);
  writeTexturedObj(dir, {"a.png", "b.png"});
  const std::uint64_t textureBytes = 16 * (64 * 64 + 32 * 32 + 16 * 16 + 8 * 8 + 4 * 4 + 2 * 2 + 1);
  ImportOptions o;
  o.limits.maxBytes = 2 * textureBytes;  // room for one decoded image and the other's decoding, not both
  ModelLibrary lib(o);
  const std::string msg = test::badInputMessage([&] { lib.prepare(sceneOf(dir / "m.obj", dir / "scene.json")); });
  EXPECT_EQ(msg.rfind((dir / "scene.json").string() + ": objects[0].mesh.file: " + (dir / "b.png").string() +
                          ": decoding the 64x64 image: needs ",
                      0),
            0u)
      << msg;
  EXPECT_NE(msg.find("(raise it with --max-bytes)"), std::string::npos) << msg;
  // Alone, each fits.
  ModelLibrary roomy(o);
  writeTexturedObj(dir, {"a.png", "a.png"});
  EXPECT_EQ(roomy.prepare(sceneOf(dir / "m.obj", dir / "scene.json")).items.size(), 2u);
}

}  // namespace
}  // namespace shadelab::import
