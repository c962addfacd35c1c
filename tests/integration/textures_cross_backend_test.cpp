// Material textures on the CPU rasterizer against the OpenGL backend on llvmpipe, with the
// cross-backend criterion of cross_backend_test.cpp (mean |GL - CPU| of the encoded images
// <= 0.5/255, >= 99.5% of the pixels within 2/255): an sRGB checker (every shading frequency
// and interpolation), a minified checker at a grazing angle (the mip chain), a normal-mapped
// plane, every map at once, a MASK cut-out over an opaque sphere, and a base-colour-textured
// glTF cube loaded through the import layer.
#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/core/color.h>
#include <shadelab/core/texture.h>
#include <shadelab/import/model_library.h>
#include <shadelab/scene/prepared_scene.h>

#include <stb/stb_image_write.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace shadelab {
namespace {

using render::BackendKind;
using test::light;
using test::quadrantNormalMap;
using test::srgbChecker;
using test::textureOf;

Image renderEncoded(const scene::PreparedScene& p, BackendKind backend,
                    render::RasterStrategy strategy = render::RasterStrategy::Tiled) {
  render::RenderOptions o;
  o.backend = backend;
  o.strategy = strategy;
  Image img = test::sharedRenderer().render(p, o).image;
  applyOutputTransform(img, p.render.toneMap, p.render.exposure, p.render.encoding);
  return img;
}

// Renders on both backends and checks the agreement; `reference`, when given, is the same
// scene without textures, which must differ (the textures are seen). Both CPU strategies are
// compared (the scanline one hands textured fragments to the same fragment stage). Prints
// the numbers.
void expectAgreement(const scene::PreparedScene& p, const std::string& name,
                     const scene::PreparedScene* reference = nullptr) {
  SCOPED_TRACE(name);
  const Image gl = renderEncoded(p, BackendKind::Gl);
  const Image cpu = renderEncoded(p, BackendKind::Cpu);
  const test::ImageDiff d = test::compareImages(gl, cpu, test::kCrossBackendPixelTolerance);
  const test::ImageDiff scan = test::compareImages(
      gl, renderEncoded(p, BackendKind::Cpu, render::RasterStrategy::Scanline), test::kCrossBackendPixelTolerance);
  EXPECT_LE(scan.meanAbs, test::kCrossBackendMeanTolerance) << "scanline";
  EXPECT_GE(scan.fractionWithin, test::kCrossBackendFractionWithin) << "scanline";
  std::size_t covered = 0;
  for (const glm::vec4& px : gl.pixels()) covered += px.w > 0.0f ? 1 : 0;
  EXPECT_GT(double(covered) / double(gl.pixelCount()), 0.05);
  EXPECT_LE(d.meanAbs, test::kCrossBackendMeanTolerance);
  EXPECT_GE(d.fractionWithin, test::kCrossBackendFractionWithin);
  if (reference) {
    const test::ImageDiff r =
        test::compareImages(gl, renderEncoded(*reference, BackendKind::Gl), test::kCrossBackendPixelTolerance);
    EXPECT_GT(r.meanAbs, 0.01) << "the textures change the image";
  }
  std::printf(
      "[ measured ] %-30s tiled: mean %.3f/255, max %.1f/255, %.3f%% within 2/255; scanline: mean %.3f/255, "
      "%.3f%% within\n",
      name.c_str(), d.meanAbs * 255.0, d.maxAbs * 255.0, 100.0 * d.fractionWithin, scan.meanAbs * 255.0,
      100.0 * scan.fractionWithin);
}

scene::Material blinnPhong() {
  scene::Material m;
  m.model = shading::MODEL_BLINN_PHONG;
  m.ambient = {0.3f, 0.3f, 0.3f};
  m.diffuse = {0.8f, 0.8f, 0.8f};
  m.specular = {0.3f, 0.3f, 0.3f};
  m.shininess = 24.0f;
  return m;
}

scene::Object primitive(const std::string& name, float size = 1.0f) {
  scene::Object o;
  scene::PrimitiveSpec p;
  p.primitive = name;
  p.size = size;
  o.mesh = p;
  o.material = "m";
  return o;
}

// A plane of side 2 tilted toward a perspective camera, lit by an ambient and a point light.
scene::Scene tiltedPlane(const scene::Material& m) {
  scene::Scene s;
  s.camera.position = {0.0f, 1.6f, 2.2f};
  s.camera.target = {0.0f, 0.0f, -0.2f};
  s.lights = {light(shading::LIGHT_AMBIENT, {}, {0, -1, 0}, 0.5f),
              light(shading::LIGHT_POINT, {1.0f, 2.0f, 1.5f}, {0, -1, 0})};
  s.materials["m"] = m;
  scene::Object o = primitive("plane", 2.0f);
  std::get<scene::PrimitiveSpec>(o.mesh).subdivisions = 2;
  s.objects = {o};
  s.render.width = 96;
  s.render.height = 80;
  s.render.cull = scene::CullMode::None;
  return s;
}

scene::TextureBinding binding(std::shared_ptr<const Texture> t, Wrap wrap = Wrap::Repeat,
                              glm::mat3 uvTransform = glm::mat3(1.0f)) {
  return test::textureBinding(std::move(t), wrap, uvTransform);
}

std::shared_ptr<scene::MaterialTextures> baseColorOnly(scene::TextureBinding b) {
  auto t = std::make_shared<scene::MaterialTextures>();
  t->baseColor = std::move(b);
  return t;
}

TEST(TexturesCrossBackend, SrgbCheckerEveryShadingAndInterpolation) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  // 16x16 texels in 2x2 squares, repeated twice (a KHR_texture_transform scale).
  const auto tex = baseColorOnly(binding(textureOf(srgbChecker(16, 2)), Wrap::Repeat,
                                         glm::mat3(2.0f, 0.0f, 0.0f, 0.0f, 2.0f, 0.0f, 0.0f, 0.0f, 1.0f)));
  for (scene::Shading shading : {scene::Shading::Phong, scene::Shading::Gouraud, scene::Shading::Flat})
    for (scene::Interpolation interp : {scene::Interpolation::Perspective, scene::Interpolation::Screen})
      for (int samples : {1, 4}) {
        scene::Scene s = tiltedPlane(blinnPhong());
        s.render.shading = shading;
        s.render.interpolation = interp;
        s.render.samples = samples;
        const scene::PreparedScene plain = scene::prepareScene(s);
        scene::PreparedScene p = plain;
        p.items[0].textures = tex;
        std::ostringstream name;
        name << "checker " << scene::toString(shading) << " " << scene::toString(interp) << " x" << samples;
        expectAgreement(p, name.str(), &plain);
      }
}

TEST(TexturesCrossBackend, MinifiedCheckerAtAGrazingAngle) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  // textures_test.cpp's scene: a 64x64 checker of 4x4-texel squares repeated 4 times across a
  // 20 x 20 plane, seen at a grazing angle (lod up to > 5), here lit.
  MipLevel checker;
  checker.width = checker.height = 64;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      checker.texels.push_back(glm::vec4(glm::vec3((x / 4 + y / 4) % 2 ? 1.0f : 0.0f), 1.0f));
  const auto tex = baseColorOnly(binding(textureOf(std::move(checker)), Wrap::Repeat,
                                         glm::mat3(4.0f, 0.0f, 0.0f, 0.0f, 4.0f, 0.0f, 0.0f, 0.0f, 1.0f)));
  for (scene::Shading shading : {scene::Shading::Phong, scene::Shading::Gouraud, scene::Shading::Flat}) {
    scene::Scene s;
    s.camera.position = {0.0f, 0.8f, 10.5f};
    s.camera.target = {0.0f, 0.0f, 0.0f};
    s.camera.fovY = 40.0f;
    s.lights = {light(shading::LIGHT_AMBIENT, {}, {0, -1, 0}, 0.6f),
                light(shading::LIGHT_DIRECTIONAL, {}, {0.3f, -1.0f, -0.4f}, 0.6f)};
    s.materials["m"] = blinnPhong();
    scene::Object o = primitive("plane", 20.0f);
    std::get<scene::PrimitiveSpec>(o.mesh).subdivisions = 2;
    s.objects = {o};
    s.render.width = 96;
    s.render.height = 64;
    s.render.shading = shading;
    const scene::PreparedScene plain = scene::prepareScene(s);
    scene::PreparedScene p = plain;
    p.items[0].textures = tex;
    expectAgreement(p, "grazing " + std::string(scene::toString(shading)), &plain);
  }
}

TEST(TexturesCrossBackend, NormalMappedPlane) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  for (scene::Interpolation interp : {scene::Interpolation::Perspective, scene::Interpolation::Screen}) {
    scene::Scene s = tiltedPlane(blinnPhong());
    s.render.interpolation = interp;
    const scene::PreparedScene plain = scene::prepareScene(s);
    scene::PreparedScene p = plain;
    auto t = std::make_shared<scene::MaterialTextures>();
    t->normal = binding(textureOf(quadrantNormalMap()));
    t->normal->scale = 0.8f;
    p.items[0].textures = t;
    expectAgreement(p, "normal map " + std::string(scene::toString(interp)), &plain);
  }
}

TEST(TexturesCrossBackend, EveryMapOnCookTorrance) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  // Base colour, metallic-roughness (B metallic, G roughness), normal, occlusion (ambient
  // only) and emissive, the last two from the second UV set, with energy compensation.
  scene::Material m;
  m.model = shading::MODEL_COOK_TORRANCE;
  m.baseColor = {0.9f, 0.9f, 0.9f};
  m.metallic = 1.0f;
  m.roughness = 0.8f;
  m.emissive = {0.3f, 0.2f, 0.1f};
  m.energyCompensation = true;
  scene::Scene s = tiltedPlane(m);
  const scene::PreparedScene plain = scene::prepareScene(s);
  scene::PreparedScene p = plain;
  MipLevel mr;
  mr.width = mr.height = 8;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) mr.texels.push_back(glm::vec4(0.0f, 0.2f + 0.1f * float(x), float(y) / 7.0f, 1.0f));
  MipLevel occlusion;
  occlusion.width = occlusion.height = 4;
  for (int i = 0; i < 16; ++i) occlusion.texels.push_back(glm::vec4(float(i % 4) / 3.0f, 0.0f, 0.0f, 1.0f));
  auto t = std::make_shared<scene::MaterialTextures>();
  t->baseColor = binding(textureOf(srgbChecker(16, 4)));
  t->metallicRoughness = binding(textureOf(std::move(mr)), Wrap::ClampToEdge);
  t->normal = binding(textureOf(quadrantNormalMap()), Wrap::MirroredRepeat);
  t->occlusion = binding(textureOf(std::move(occlusion)));
  t->occlusion->texCoord = 1;
  t->occlusion->scale = 0.9f;
  t->emissive = binding(textureOf(srgbChecker(8, 1)));
  t->emissive->texCoord = 1;
  p.items[0].textures = t;
  // UV set 1: the first set rotated a quarter turn and halved.
  auto uvs1 = std::make_shared<std::vector<glm::vec2>>();
  for (const glm::vec2& uv : p.items[0].mesh->uvs) uvs1->push_back(glm::vec2(uv.y, 1.0f - uv.x) * 0.5f);
  p.items[0].uvs1 = uvs1;
  for (scene::Shading shading : {scene::Shading::Phong, scene::Shading::Gouraud}) {
    scene::PreparedScene q = p;
    q.render.shading = shading;
    scene::PreparedScene r = plain;
    r.render.shading = shading;
    expectAgreement(q, "every map " + std::string(scene::toString(shading)), &r);
  }
}

TEST(TexturesCrossBackend, MaskCutOutOverAnOpaqueSphere) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  // The plane (drawn first) is a MASK checker with transparent odd squares, in front of a
  // sphere: where it is cut out the sphere shows, so the discarded samples wrote no depth.
  for (scene::Shading shading : {scene::Shading::Phong, scene::Shading::Gouraud, scene::Shading::Flat})
    for (int samples : {1, 4}) {
      scene::Scene s = tiltedPlane(blinnPhong());
      s.render.shading = shading;
      s.render.samples = samples;
      scene::Object ball = primitive("uv-sphere");
      ball.transform.scale = glm::vec3(0.6f);
      ball.transform.translate = {0.0f, -0.7f, -0.3f};
      s.objects.push_back(ball);
      const scene::PreparedScene plain = scene::prepareScene(s);
      scene::PreparedScene p = plain;
      auto t = baseColorOnly(binding(textureOf(srgbChecker(8, 2, 0.2f))));
      t->alphaMode = scene::AlphaMode::Mask;
      t->alphaCutoff = 0.5f;
      p.items[0].textures = t;
      std::ostringstream name;
      name << "mask " << scene::toString(shading) << " x" << samples;
      expectAgreement(p, name.str(), &plain);
    }
}

// A unit cube as a glTF file: 24 vertices (4 per face, each face UV (0,0)..(1,1)), a
// base-colour texture (a 4x4 sRGB PNG) and a metallic-roughness factor.
void writeTexturedCube(const std::filesystem::path& dir) {
  std::vector<float> positions, normals, uvs;
  std::vector<std::uint16_t> indices;
  const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const glm::vec3& n : axes) {
    const glm::vec3 t = std::abs(n.y) > 0.5f ? glm::vec3(1, 0, 0) : glm::normalize(glm::cross(glm::vec3(0, 1, 0), n));
    const glm::vec3 b = glm::cross(n, t);
    const auto base = std::uint16_t(positions.size() / 3);
    const glm::vec2 corners[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const glm::vec2& c : corners) {
      const glm::vec3 p = 0.5f * (n + c.x * t + c.y * b);
      positions.insert(positions.end(), {p.x, p.y, p.z});
      normals.insert(normals.end(), {n.x, n.y, n.z});
      uvs.insert(uvs.end(), {0.5f + 0.5f * c.x, 0.5f - 0.5f * c.y});
    }
    for (int k : {0, 1, 2, 0, 2, 3}) indices.push_back(std::uint16_t(base + k));
  }
  std::ofstream bin(dir / "cube.bin", std::ios::binary);
  bin.write(reinterpret_cast<const char*>(positions.data()), std::streamsize(positions.size() * sizeof(float)));
  bin.write(reinterpret_cast<const char*>(normals.data()), std::streamsize(normals.size() * sizeof(float)));
  bin.write(reinterpret_cast<const char*>(uvs.data()), std::streamsize(uvs.size() * sizeof(float)));
  bin.write(reinterpret_cast<const char*>(indices.data()), std::streamsize(indices.size() * sizeof(std::uint16_t)));
  bin.close();
  std::vector<unsigned char> codes;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      const bool odd = (x + y) % 2 == 1;
      const unsigned char c[4] = {(unsigned char)(odd ? 220 : 40), (unsigned char)(odd ? 90 : 160),
                                  (unsigned char)(x * 60), 255};
      codes.insert(codes.end(), c, c + 4);
    }
  ASSERT_NE(stbi_write_png((dir / "cube.png").c_str(), 4, 4, 4, codes.data(), 16), 0);
  test::writeTextFile(dir / "cube.gltf", R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
  "buffers": [{"uri": "cube.bin", "byteLength": 840}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 768}, {"buffer": 0, "byteOffset": 768, "byteLength": 72}],
  "accessors": [
    {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 24, "type": "VEC3", "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5]},
    {"bufferView": 0, "byteOffset": 288, "componentType": 5126, "count": 24, "type": "VEC3"},
    {"bufferView": 0, "byteOffset": 576, "componentType": 5126, "count": 24, "type": "VEC2"},
    {"bufferView": 1, "byteOffset": 0, "componentType": 5123, "count": 36, "type": "SCALAR"}],
  "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.1, "roughnessFactor": 0.5}}],
  "textures": [{"source": 0}], "images": [{"uri": "cube.png"}]})");
}

TEST(TexturesCrossBackend, GltfCubeWithABaseColourTexture) {
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  test::TempDir dir;
  writeTexturedCube(dir.path());
  import::ModelLibrary library;
  for (scene::Shading shading : {scene::Shading::Phong, scene::Shading::Gouraud, scene::Shading::Flat}) {
    scene::Scene s;
    s.camera.position = {0.0f, 0.9f, 2.6f};
    s.camera.target = {0.0f, 0.0f, 0.0f};
    s.lights = {light(shading::LIGHT_AMBIENT, {}, {0, -1, 0}, 0.4f),
                light(shading::LIGHT_POINT, {1.5f, 2.0f, 2.0f}, {0, -1, 0})};
    scene::Object o;
    o.mesh = scene::FileMeshSpec{dir.path() / "cube.gltf"};
    o.transform.rotate = {20.0f, 35.0f, 0.0f};
    s.objects = {o};
    s.render.width = 96;
    s.render.height = 80;
    s.render.shading = shading;
    const scene::PreparedScene p = library.prepare(s);
    ASSERT_EQ(p.items.size(), 1u);
    ASSERT_TRUE(p.items[0].textures && p.items[0].textures->baseColor) << "the loader decoded cube.png";
    scene::PreparedScene plain = p;
    plain.items[0].textures = nullptr;
    expectAgreement(p, "glTF cube " + std::string(scene::toString(shading)), &plain);
  }
}

}  // namespace
}  // namespace shadelab
