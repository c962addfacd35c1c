#include <shadelab/import/gltf.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image.h>
#include <shadelab/core/image_io.h>
#include <shadelab/import/model.h>

#include "support/tangent_reference.h"
#include "support/test_support.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <string>

namespace shadelab::import {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::badInputMessage;
using test::TempDir;

void writeBytes(const fs::path& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary);
  out.write(static_cast<const char*>(data), std::streamsize(size));
}

// Builds a glTF document and its one binary buffer; writes it as .gltf + .bin, as .gltf with
// a data: URI, or as .glb.
class Builder {
 public:
  Builder() {
    doc["asset"] = {{"version", "2.0"}};
    doc["buffers"] = json::array();
    doc["bufferViews"] = json::array();
    doc["accessors"] = json::array();
  }

  template <class T>
  int view(const std::vector<T>& data, int stride = 0) {
    while (bin.size() % 4) bin.push_back(0);
    const std::size_t offset = bin.size();
    const auto* p = reinterpret_cast<const unsigned char*>(data.data());
    bin.insert(bin.end(), p, p + data.size() * sizeof(T));
    json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", data.size() * sizeof(T)}};
    if (stride) v["byteStride"] = stride;
    doc["bufferViews"].push_back(v);
    return int(doc["bufferViews"].size() - 1);
  }

  int accessor(int view, int componentType, const char* type, std::size_t count, bool normalized = false,
               std::size_t byteOffset = 0) {
    json a = {{"bufferView", view}, {"componentType", componentType}, {"type", type}, {"count", count}};
    if (normalized) a["normalized"] = true;
    if (byteOffset) a["byteOffset"] = byteOffset;
    doc["accessors"].push_back(a);
    return int(doc["accessors"].size() - 1);
  }

  template <class T>
  int data(const std::vector<T>& values, int componentType, const char* type, int components, bool normalized = false) {
    return accessor(view(values), componentType, type, values.size() / std::size_t(components), normalized);
  }

  void finishBuffer(const std::string& uri) {
    doc["buffers"] = json::array({{{"byteLength", bin.size()}}});
    if (!uri.empty()) doc["buffers"][0]["uri"] = uri;
  }

  fs::path writeGltf(const TempDir& dir, const std::string& name = "m") {
    finishBuffer(name + ".bin");
    writeBytes(dir / (name + ".bin"), bin.data(), bin.size());
    test::writeTextFile(dir / (name + ".gltf"), doc.dump());
    return dir / (name + ".gltf");
  }

  fs::path writeEmbedded(const TempDir& dir) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string b64;
    for (std::size_t i = 0; i < bin.size(); i += 3) {
      const std::uint32_t n = std::uint32_t(bin[i]) << 16 | (i + 1 < bin.size() ? std::uint32_t(bin[i + 1]) << 8 : 0u) |
                              (i + 2 < bin.size() ? bin[i + 2] : 0u);
      b64 += k[(n >> 18) & 63];
      b64 += k[(n >> 12) & 63];
      b64 += i + 1 < bin.size() ? k[(n >> 6) & 63] : '=';
      b64 += i + 2 < bin.size() ? k[n & 63] : '=';
    }
    finishBuffer("data:application/octet-stream;base64," + b64);
    test::writeTextFile(dir / "e.gltf", doc.dump());
    return dir / "e.gltf";
  }

  std::vector<unsigned char> glbBytes() {
    finishBuffer("");
    std::string text = doc.dump();
    while (text.size() % 4) text += ' ';
    std::vector<unsigned char> b = bin;
    while (b.size() % 4) b.push_back(0);
    std::vector<unsigned char> out;
    auto u32 = [&](std::uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back((unsigned char)(v >> (8 * i)));
    };
    u32(0x46546C67);
    u32(2);
    u32(std::uint32_t(12 + 8 + text.size() + 8 + b.size()));
    u32(std::uint32_t(text.size()));
    u32(0x4E4F534A);
    out.insert(out.end(), text.begin(), text.end());
    u32(std::uint32_t(b.size()));
    u32(0x004E4942);
    out.insert(out.end(), b.begin(), b.end());
    return out;
  }

  fs::path writeGlb(const TempDir& dir) {
    const std::vector<unsigned char> bytes = glbBytes();
    writeBytes(dir / "m.glb", bytes.data(), bytes.size());
    return dir / "m.glb";
  }

  json doc;
  std::vector<unsigned char> bin;
};

// One triangle in the z = 0 plane, CCW seen from +z, with positions only.
Builder triangleModel() {
  Builder b;
  const int pos = b.data(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0}, 5126, "VEC3", 3);
  b.doc["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", pos}}}}})}}});
  b.doc["nodes"] = json::array({{{"mesh", 0}}});
  b.doc["scenes"] = json::array({{{"nodes", {0}}}});
  return b;
}

// The hierarchy and accessor test model:
//   node 0 "root": translation (1, 2, 3), children 1, 3
//   node 1 "arm": rotation 90 degrees about +y, scale 2, child 2, mesh 0
//   node 2 "hand": matrix (translate (0, 0, 5)), mesh 1, camera 0
//   node 3 "lamp": spot light 0, rotated -90 degrees about x (shines down -y)
// mesh 0: three primitives, a unit quad indexed with 8-, 16- and 32-bit indices;
//         normals as normalized bytes, UVs as normalized unsigned shorts, TEXCOORD_1 as
//         normalized unsigned bytes, interleaved positions+normals with byteStride 16;
// mesh 1: a non-indexed triangle strip and a fan, with sparse positions; no normals.
Builder hierarchyModel() {
  Builder b;
  // Interleaved: position (3 floats) + normal (3 normalized bytes + 1 pad) = 16 bytes.
  std::vector<unsigned char> inter;
  const float quad[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  for (const auto& p : quad) {
    const auto* f = reinterpret_cast<const unsigned char*>(p);
    inter.insert(inter.end(), f, f + 12);
    inter.insert(inter.end(), {0, 0, 127, 0});
  }
  const int iv = b.view(inter, 16);
  const int pos = b.accessor(iv, 5126, "VEC3", 4);
  const int nrm = b.accessor(iv, 5120, "VEC3", 4, true, 12);
  const int uv0 = b.data(std::vector<std::uint16_t>{0, 0, 65535, 0, 65535, 65535, 0, 65535}, 5123, "VEC2", 2, true);
  const int uv1 = b.data(std::vector<std::uint8_t>{0, 255, 255, 255, 255, 0, 0, 0}, 5121, "VEC2", 2, true);
  const int i8 = b.data(std::vector<std::uint8_t>{0, 1, 2, 0, 2, 3}, 5121, "SCALAR", 1);
  const int i16 = b.data(std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3}, 5123, "SCALAR", 1);
  const int i32 = b.data(std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}, 5125, "SCALAR", 1);
  json attrs = {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}};
  json mesh0 = {{"name", "quad"},
                {"primitives", json::array({{{"attributes", attrs}, {"indices", i8}, {"material", 0}},
                                            {{"attributes", attrs}, {"indices", i16}, {"material", 1}},
                                            {{"attributes", attrs}, {"indices", i32}}})}};
  // Strip positions (0,0,0) (1,0,0) (0,1,0) (1,1,0): the sparse part moves vertex 3 to z = 0
  // from a base stored with z = 9.
  const int stripBase = b.data(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 9}, 5126, "VEC3", 3);
  const int sparseIdx = b.view(std::vector<std::uint16_t>{3, 0});  // padded to 4 bytes
  const int sparseVal = b.view(std::vector<float>{1, 1, 0});
  b.doc["accessors"][std::size_t(stripBase)]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", sparseIdx}, {"componentType", 5123}}},
      {"values", {{"bufferView", sparseVal}}}};
  const int fan = b.data(std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, 5126, "VEC3", 3);
  json mesh1 = {{"name", "strips"},
                {"primitives", json::array({{{"attributes", {{"POSITION", stripBase}}}, {"mode", 5}},
                                            {{"attributes", {{"POSITION", fan}}}, {"mode", 6}}})}};
  b.doc["meshes"] = json::array({mesh0, mesh1});
  const float h = std::sqrt(0.5f);
  b.doc["nodes"] = json::array(
      {{{"name", "root"}, {"translation", {1, 2, 3}}, {"children", {1, 3}}},
       {{"name", "arm"}, {"rotation", {0, h, 0, h}}, {"scale", {2, 2, 2}}, {"children", {2}}, {"mesh", 0}},
       {{"name", "hand"}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}, {"mesh", 1}, {"camera", 0}},
       {{"name", "lamp"}, {"rotation", {-h, 0, 0, h}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}}});
  b.doc["scenes"] = json::array({{{"nodes", {0}}}});
  b.doc["scene"] = 0;
  b.doc["cameras"] = json::array(
      {{{"type", "perspective"}, {"perspective", {{"yfov", std::numbers::pi / 3}, {"znear", 0.5}, {"zfar", 50}}}}});
  b.doc["extensionsUsed"] = {"KHR_lights_punctual", "KHR_materials_anisotropy", "KHR_texture_transform",
                             "KHR_materials_emissive_strength"};
  b.doc["extensions"] = {
      {"KHR_lights_punctual",
       {{"lights",
         json::array(
             {{{"type", "spot"},
               {"color", {1, 0.5, 0.25}},
               {"intensity", 40},
               {"spot", {{"innerConeAngle", std::numbers::pi / 8}, {"outerConeAngle", std::numbers::pi / 4}}}}})}}}};
  b.doc["images"] = json::array({{{"uri", "tex/base%20color.png"}}, {{"uri", "missing.png"}}});
  b.doc["samplers"] = json::array({{{"wrapS", 33071}, {"wrapT", 33648}, {"minFilter", 9729}}});
  b.doc["textures"] = json::array({{{"source", 0}, {"sampler", 0}}, {{"source", 1}}});
  json pbr = {{"baseColorFactor", {1.0, 0.75, 0.25, 0.5}},
              {"metallicFactor", 1.0},
              {"roughnessFactor", 0.25},
              {"baseColorTexture",
               {{"index", 0},
                {"extensions",
                 {{"KHR_texture_transform",
                   {{"offset", {0.5, 0}}, {"rotation", 0.25}, {"scale", {2, 2}}, {"texCoord", 1}}}}}}}};
  json gold = {{"name", "gold"},
               {"pbrMetallicRoughness", pbr},
               {"normalTexture", {{"index", 0}, {"scale", 0.5}}},
               {"occlusionTexture", {{"index", 1}, {"strength", 0.75}}},
               {"emissiveFactor", {0.5, 0.25, 0}},
               {"alphaMode", "BLEND"},
               {"doubleSided", true}};
  gold["extensions"]["KHR_materials_anisotropy"] = {{"anisotropyStrength", 0.6},
                                                    {"anisotropyRotation", std::numbers::pi / 2}};
  gold["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", 4}};
  json plain = {{"name", "plain"}};
  b.doc["materials"] = json::array({gold, plain});
  return b;
}

void writeImage(const fs::path& path) {
  fs::create_directories(path.parent_path());
  writePng(path, Image(2, 2, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f)));
}

void expectMatNear(const glm::mat4& a, const glm::mat4& b) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(a[c][r], b[c][r], 1e-5f) << "column " << c << " row " << r;
}

TEST(GltfImport, HierarchyTransformsAccessorTypesAndMaterialsAreExact) {
  TempDir dir;
  writeImage(dir / "tex" / "base color.png");
  Builder b = hierarchyModel();
  const ImportedModel m = loadModel(b.writeGltf(dir), {});
  ASSERT_EQ(m.meshes.size(), 5u);

  // Transforms: root T(1,2,3); arm R_y(90) S(2); hand T(0,0,5).
  const glm::mat4 root = glm::translate(glm::mat4(1.0f), glm::vec3(1, 2, 3));
  const glm::mat4 arm = root * glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 1, 0)) *
                        glm::scale(glm::mat4(1.0f), glm::vec3(2.0f));
  const glm::mat4 hand = arm * glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 5));
  for (int i = 0; i < 3; ++i) expectMatNear(m.meshes[std::size_t(i)].worldFromObject, arm);
  for (int i = 3; i < 5; ++i) expectMatNear(m.meshes[std::size_t(i)].worldFromObject, hand);
  EXPECT_EQ(m.meshes[0].name, "quad#0");
  EXPECT_EQ(m.meshes[3].name, "strips#0");

  // The three index widths give the same quad.
  for (int i = 0; i < 3; ++i) {
    const ImportedMesh& q = m.meshes[std::size_t(i)];
    const std::vector<std::uint32_t> idx = {0, 1, 2, 0, 2, 3};
    EXPECT_EQ(q.mesh.indices, idx);
    EXPECT_EQ(q.mesh.positions[2], glm::vec3(1, 1, 0));
    EXPECT_TRUE(q.hadNormals);
    EXPECT_FALSE(q.hadTangents);
    for (const glm::vec3& n : q.mesh.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));  // 127/127
    EXPECT_EQ(q.mesh.uvs[1], glm::vec2(1, 0));                                   // 65535 / 65535
    ASSERT_EQ(q.uvs1.size(), 4u);
    EXPECT_EQ(q.uvs1[0], glm::vec2(0, 1));  // 255 / 255
    ASSERT_EQ(q.mesh.tangents.size(), 4u);  // generated from the UVs: along +u = +x
    for (const glm::vec4& t : q.mesh.tangents) EXPECT_LT(glm::length(glm::vec3(t) - glm::vec3(1, 0, 0)), 1e-5f);
  }
  EXPECT_EQ(m.meshes[0].material, 0);
  EXPECT_EQ(m.meshes[1].material, 1);
  EXPECT_EQ(m.meshes[2].material, 2);  // none in the file: glTF's default material, appended

  // The strip (0 1 2), (2 1 3) and the fan (1 2 0), (2 3 0); sparse moved vertex 3 to z = 0.
  const ImportedMesh& strip = m.meshes[3];
  const ImportedMesh& fan = m.meshes[4];
  EXPECT_FALSE(strip.hadNormals);
  // Flat normals (glTF 3.7.2.1): every corner its own vertex with the face normal +z.
  ASSERT_EQ(strip.mesh.positions.size(), 6u);
  EXPECT_EQ(strip.mesh.positions[3], glm::vec3(1, 0, 0));
  EXPECT_EQ(strip.mesh.positions[4], glm::vec3(1, 1, 0));
  EXPECT_EQ(strip.mesh.positions[5], glm::vec3(0, 1, 0));
  for (const glm::vec3& n : strip.mesh.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  ASSERT_EQ(fan.mesh.positions.size(), 6u);
  EXPECT_EQ(fan.mesh.positions[0], glm::vec3(1, 0, 0));
  EXPECT_EQ(fan.mesh.positions[2], glm::vec3(0, 0, 0));
  for (const glm::vec3& n : fan.mesh.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));

  EXPECT_EQ(m.meshes[3].material, 2);  // the same default, once
  EXPECT_EQ(m.meshes[4].material, 2);

  // Materials.
  ASSERT_EQ(m.materials.size(), 3u);
  const ImportedMaterial& gold = m.materials[0];
  EXPECT_EQ(gold.name, "gold");
  EXPECT_EQ(gold.material.model, shading::MODEL_COOK_TORRANCE);
  EXPECT_EQ(gold.material.baseColor, glm::vec3(1.0f, 0.75f, 0.25f));
  EXPECT_EQ(gold.material.opacity, 0.5f);
  EXPECT_EQ(gold.material.metallic, 1.0f);
  EXPECT_EQ(gold.material.roughness, 0.25f);
  EXPECT_EQ(gold.material.emissive, glm::vec3(2.0f, 1.0f, 0.0f));  // factor x emissiveStrength 4
  EXPECT_FLOAT_EQ(gold.material.anisotropy, 0.6f);
  EXPECT_FLOAT_EQ(gold.material.anisotropyRotation, 90.0f);
  EXPECT_EQ(gold.alphaMode, AlphaMode::Blend);
  EXPECT_TRUE(gold.material.doubleSided);
  ASSERT_TRUE(gold.baseColorTexture.has_value());
  const TextureRef& t = *gold.baseColorTexture;
  EXPECT_EQ(t.colorSpace, ColorSpace::Srgb);
  EXPECT_EQ(t.texCoord, 1);  // KHR_texture_transform's override
  EXPECT_EQ(t.transform.offset, glm::vec2(0.5f, 0.0f));
  EXPECT_EQ(t.transform.rotation, 0.25f);
  EXPECT_EQ(t.transform.scale, glm::vec2(2.0f));
  EXPECT_EQ(t.wrapS, Wrap::ClampToEdge);
  EXPECT_EQ(t.wrapT, Wrap::MirroredRepeat);
  EXPECT_FALSE(t.mipmaps);  // minFilter LINEAR
  EXPECT_EQ(m.images.at(std::size_t(t.image)).file, fs::weakly_canonical(dir / "tex" / "base color.png"));
  ASSERT_TRUE(gold.normalTexture.has_value());
  EXPECT_EQ(gold.normalTexture->colorSpace, ColorSpace::Linear);
  EXPECT_EQ(gold.normalTexture->scale, 0.5f);
  // The occlusion image is missing: no texture, a warning naming it.
  EXPECT_FALSE(gold.occlusionTexture.has_value());
  const std::string w = (dir / "m.gltf").string() +
                        ": images[1].uri: 'missing.png' not found; materials using it render with their flat colour";
  EXPECT_NE(std::find(m.warnings.begin(), m.warnings.end(), w), m.warnings.end());
  EXPECT_EQ(m.materials[1].material.baseColor, glm::vec3(1.0f));  // the defaults
  EXPECT_EQ(m.materials[1].material.roughness, 1.0f);

  // The spot light at root * lamp: position (1, 2, 3), shining along -y.
  ASSERT_EQ(m.lights.size(), 1u);
  const scene::Light& l = m.lights[0];
  EXPECT_EQ(l.type, shading::LIGHT_SPOT);
  EXPECT_EQ(l.color, glm::vec3(1.0f, 0.5f, 0.25f));
  EXPECT_EQ(l.intensity, 40.0f);
  EXPECT_EQ(l.attenuation, glm::vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(l.innerCone, 22.5f);
  EXPECT_FLOAT_EQ(l.outerCone, 45.0f);
  EXPECT_LT(glm::length(l.position - glm::vec3(1, 2, 3)), 1e-6f);
  EXPECT_LT(glm::length(l.direction - glm::vec3(0, -1, 0)), 1e-6f);

  // The camera on "hand": at hand's origin, looking along hand's -z.
  ASSERT_EQ(m.cameras.size(), 1u);
  const scene::FileCamera& cam = m.cameras[0];
  EXPECT_EQ(cam.name, "hand");  // the camera has no name: its node's
  EXPECT_EQ(cam.index, 0);
  EXPECT_FALSE(cam.aspectRatio);
  EXPECT_FLOAT_EQ(cam.camera.fovY, 60.0f);
  EXPECT_EQ(cam.camera.near, 0.5f);
  EXPECT_EQ(cam.camera.far, 50.0f);
  EXPECT_LT(glm::length(cam.camera.position - glm::vec3(hand[3])), 1e-5f);
  const glm::vec3 forward = glm::normalize(glm::vec3(hand * glm::vec4(0, 0, -1, 0)));
  EXPECT_LT(glm::length((cam.camera.target - cam.camera.position) - forward), 1e-5f);

  // Bounds: arm maps the quads' (x, y, 0) to (1, 2 + 2y, 3 - 2x), hand the strips' to
  // (11, 2 + 2y, 3 - 2x).
  EXPECT_LT(glm::length(m.bounds.min - glm::vec3(1, 2, 1)), 1e-5f);
  EXPECT_LT(glm::length(m.bounds.max - glm::vec3(11, 4, 3)), 1e-5f);
}

TEST(GltfImport, PrimitivesWithoutAMaterialGetTheSpecificationsDefault) {
  // glTF 2.0 spec 3.9.6: a material with no properties, so every default applies:
  // metallic-roughness, base colour 1, metallic 1, roughness 1, opaque, emissive 0.
  TempDir dir;
  const ImportedModel m = loadModel(triangleModel().writeGltf(dir), {});
  ASSERT_EQ(m.meshes.size(), 1u);
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_EQ(m.meshes[0].material, 0);
  const ImportedMaterial& d = m.materials[0];
  EXPECT_EQ(d.name, "default");
  EXPECT_EQ(d.material.model, shading::MODEL_COOK_TORRANCE);
  EXPECT_EQ(d.material.baseColor, glm::vec3(1.0f));
  EXPECT_EQ(d.material.metallic, 1.0f);
  EXPECT_EQ(d.material.roughness, 1.0f);
  EXPECT_EQ(d.material.reflectance, 0.5f);
  EXPECT_EQ(d.material.opacity, 1.0f);
  EXPECT_EQ(d.material.emissive, glm::vec3(0.0f));
  EXPECT_EQ(d.alphaMode, AlphaMode::Opaque);
  EXPECT_FALSE(d.material.doubleSided);
  EXPECT_FALSE(d.baseColorTexture);
}

TEST(GltfImport, GeneratedTangentsAreMikkTSpaceAsAFileWithThemSuppliesThem) {
  // A pyramid on a 2 x 1 rectangle, apex off-centre, smooth normals, top-down UVs, written
  // twice: with TANGENT values computed independently (tests/support/tangent_reference.h, in
  // double precision, glTF's handedness) and without; the loader must generate the same.
  const std::vector<glm::vec3> pos = {{-1, 0, -0.5f}, {1, 0, -0.5f}, {1, 0, 0.5f}, {-1, 0, 0.5f}, {0.3f, 1.2f, 0.1f}};
  const std::vector<std::uint16_t> idx = {1, 0, 4, 2, 1, 4, 3, 2, 4, 0, 3, 4};
  std::vector<glm::vec3> nrm(5, glm::vec3(0.0f));
  std::vector<glm::vec2> uv;
  for (const glm::vec3& p : pos) uv.push_back({0.5f * (p.x + 1.0f), 0.5f * (p.z + 1.0f)});
  std::vector<test::ReferenceTriangle> tris;
  for (std::size_t t = 0; t < 4; ++t) {
    const glm::vec3 a = pos[idx[3 * t]], b = pos[idx[3 * t + 1]], c = pos[idx[3 * t + 2]];
    test::ReferenceTriangle r;
    for (int k = 0; k < 3; ++k) {
      nrm[idx[3 * t + std::size_t(k)]] += glm::normalize(glm::cross(b - a, c - a));
      r.p[k] = glm::dvec3(pos[idx[3 * t + std::size_t(k)]]);
      r.uv[k] = glm::dvec2(uv[idx[3 * t + std::size_t(k)]]);
    }
    tris.push_back(r);
  }
  std::vector<float> flatPos, flatNrm, flatUv, flatTan;
  for (std::size_t v = 0; v < 5; ++v) {
    nrm[v] = glm::normalize(nrm[v]);
    const glm::dvec4 t = test::mikkTSpaceTangentAt(tris, glm::dvec3(pos[v]), glm::dvec3(nrm[v]));
    ASSERT_NE(t.w, 0.0);
    flatPos.insert(flatPos.end(), {pos[v].x, pos[v].y, pos[v].z});
    flatNrm.insert(flatNrm.end(), {nrm[v].x, nrm[v].y, nrm[v].z});
    flatUv.insert(flatUv.end(), {uv[v].x, uv[v].y});
    flatTan.insert(flatTan.end(), {float(t.x), float(t.y), float(t.z), float(t.w)});
  }
  auto build = [&](bool withTangents) {
    Builder b;
    json attrs = {{"POSITION", b.data(flatPos, 5126, "VEC3", 3)},
                  {"NORMAL", b.data(flatNrm, 5126, "VEC3", 3)},
                  {"TEXCOORD_0", b.data(flatUv, 5126, "VEC2", 2)}};
    if (withTangents) attrs["TANGENT"] = b.data(flatTan, 5126, "VEC4", 4);
    const int indices = b.data(idx, 5123, "SCALAR", 1);
    b.doc["meshes"] = json::array({{{"primitives", json::array({{{"attributes", attrs}, {"indices", indices}}})}}});
    b.doc["nodes"] = json::array({{{"mesh", 0}}});
    return b;
  };
  TempDir dir;
  const ImportedModel supplied = loadModel(build(true).writeGlb(dir), {});
  const ImportedModel generated = loadModel(build(false).writeGltf(dir), {});
  ASSERT_TRUE(supplied.meshes[0].hadTangents);
  ASSERT_FALSE(generated.meshes[0].hadTangents);
  const geometry::Mesh& a = supplied.meshes[0].mesh;
  const geometry::Mesh& g = generated.meshes[0].mesh;
  ASSERT_EQ(a.indices.size(), g.indices.size());
  for (std::size_t c = 0; c < a.indices.size(); ++c) {
    const glm::vec4 ta = a.tangents[a.indices[c]], tg = g.tangents[g.indices[c]];
    EXPECT_LT(glm::length(glm::vec3(ta) - glm::vec3(tg)), 1e-3f) << "corner " << c;
    EXPECT_EQ(ta.w, tg.w) << "corner " << c;
  }
}

TEST(GltfImport, PendingMaterialExtensionsAreReadValidatedAndNamed) {
  // KHR_materials_sheen's factors are rendered (sheenColor, sheenRoughness), with no warning
  // since it has no textures here. KHR_materials_clearcoat's factors are rendered (clearcoat,
  // clearcoatRoughness), its textures kept for ModelLibrary to bind
  // (tests/integration/layer_textures_test.cpp renders them). _unlit makes the model unlit;
  // KHR_materials_ior and _specular are rendered through specularColor (f0_color x F0(ior) /
  // 0.04) and specularWeight, their textures bound like the coat's; doubleSided is rendered.
  TempDir dir;
  writeImage(dir / "t.png");
  Builder b = triangleModel();
  b.doc["images"] = json::array({{{"uri", "t.png"}}});
  b.doc["textures"] = json::array({{{"source", 0}}});
  json m = {{"name", "coated"}, {"doubleSided", true}};
  m["extensions"]["KHR_materials_ior"] = {{"ior", 1.33}};
  m["extensions"]["KHR_materials_specular"] = {{"specularFactor", 0.5}, {"specularColorTexture", {{"index", 0}}}};
  m["extensions"]["KHR_materials_clearcoat"] = {{"clearcoatFactor", 1.0},
                                                {"clearcoatRoughnessFactor", 0.25},
                                                {"clearcoatNormalTexture", {{"index", 0}, {"scale", 0.5}}}};
  m["extensions"]["KHR_materials_sheen"] = {{"sheenColorFactor", {0.5, 0.25, 1.0}}, {"sheenRoughnessFactor", 0.3}};
  m["extensions"]["KHR_materials_unlit"] = json::object();
  b.doc["materials"] = json::array({m});
  b.doc["meshes"][0]["primitives"][0]["material"] = 0;
  b.doc["extensionsUsed"] = {"KHR_materials_ior", "KHR_materials_specular", "KHR_materials_clearcoat",
                             "KHR_materials_sheen", "KHR_materials_unlit"};
  const fs::path file = b.writeGltf(dir);
  const ImportedModel model = loadModel(file, {});
  const PendingMaterialExtensions& p = model.materials[0].pending;
  EXPECT_FLOAT_EQ(*p.ior, 1.33f);
  ASSERT_TRUE(p.specular);
  EXPECT_EQ(p.specular->factor, 0.5f);
  EXPECT_EQ(p.specular->colorFactor, glm::vec3(1.0f));  // the default
  ASSERT_TRUE(p.specular->colorTexture);
  EXPECT_EQ(p.specular->colorTexture->colorSpace, ColorSpace::Srgb);
  ASSERT_TRUE(p.clearcoat);
  EXPECT_EQ(p.clearcoat->factor, 1.0f);
  EXPECT_EQ(p.clearcoat->roughnessFactor, 0.25f);
  EXPECT_EQ(model.materials[0].material.clearcoat, 1.0f);
  EXPECT_EQ(model.materials[0].material.clearcoatRoughness, 0.25f);
  ASSERT_TRUE(p.clearcoat->normalTexture);
  EXPECT_EQ(p.clearcoat->normalTexture->scale, 0.5f);
  ASSERT_TRUE(p.sheen);
  EXPECT_EQ(p.sheen->colorFactor, glm::vec3(0.5f, 0.25f, 1.0f));
  EXPECT_FLOAT_EQ(p.sheen->roughnessFactor, 0.3f);
  EXPECT_EQ(model.materials[0].material.sheenColor, glm::vec3(0.5f, 0.25f, 1.0f));
  EXPECT_FLOAT_EQ(model.materials[0].material.sheenRoughness, 0.3f);
  EXPECT_TRUE(p.unlit);
  EXPECT_EQ(model.materials[0].material.model, shading::MODEL_UNLIT);
  EXPECT_TRUE(model.materials[0].material.doubleSided);
  const double iorF0 = std::pow((1.33 - 1.0) / (1.33 + 1.0), 2.0);
  const glm::vec3 specularColor = model.materials[0].material.specularColor;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(specularColor[c], iorF0 / 0.04, 1e-6);
  EXPECT_EQ(model.materials[0].material.specularWeight, 0.5f);
  EXPECT_EQ(model.warnings, std::vector<std::string>{});  // every extension here is rendered
  // Out of range: the specification's limits, with the JSON path.
  b.doc["materials"][0]["extensions"]["KHR_materials_ior"]["ior"] = 0.5;
  const fs::path bad = b.writeGltf(dir, "bad");
  EXPECT_EQ(badInputMessage([&] { loadModel(bad, {}); }),
            bad.string() + ": materials[0].extensions.KHR_materials_ior.ior: is 0.5; expected 0 or at least 1");
}

TEST(GltfImport, TangentsFollowTheCoatNormalMapsUvsWhereTheBaseHasNoNormalMap) {
  // The hierarchy model's quad: its v runs up in TEXCOORD_0 and down in TEXCOORD_1, so the
  // generated tangents' handedness tells which set they came from. Material 1 gets a coat
  // normal map on set 1 and no normal map of its own; the default material has neither.
  TempDir dir;
  writeImage(dir / "tex" / "base color.png");
  Builder b = hierarchyModel();
  b.doc["materials"][1]["extensions"]["KHR_materials_clearcoat"] = {
      {"clearcoatFactor", 1.0}, {"clearcoatNormalTexture", {{"index", 0}, {"texCoord", 1}}}};
  b.doc["extensionsUsed"].push_back("KHR_materials_clearcoat");
  const ImportedModel m = loadModel(b.writeGltf(dir), {});
  const auto handedness = [&](std::size_t mesh) { return m.meshes[mesh].mesh.tangents.at(0).w; };
  for (std::size_t mesh : {1u, 2u})
    for (const glm::vec4& t : m.meshes[mesh].mesh.tangents) EXPECT_EQ(t.w, handedness(mesh)) << mesh;
  EXPECT_EQ(handedness(1), -handedness(0));  // the coat's set 1
  EXPECT_EQ(handedness(2), handedness(0));   // set 0
}

TEST(GltfImport, SheenFactorsAreRenderedAndItsTexturesRead) {
  // SheenChair's "Mystere Mango Velvet": KHR_materials_sheen's factors become the material's
  // sheen (KHR_materials_sheen may be required); its textures are kept, with their colour
  // spaces, for ModelLibrary to bind (tests/integration/layer_textures_test.cpp renders them),
  // and nothing warns. Out of range: the schema's [0, 1], with the JSON path.
  TempDir dir;
  writeImage(dir / "t.png");
  Builder b = triangleModel();
  b.doc["images"] = json::array({{{"uri", "t.png"}}});
  b.doc["textures"] = json::array({{{"source", 0}}});
  json velvet = {{"name", "velvet"},
                 {"pbrMetallicRoughness",
                  {{"baseColorFactor", {0.883, 0.035, 0.0, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}};
  velvet["extensions"]["KHR_materials_sheen"] = {{"sheenColorFactor", {1.0, 0.329, 0.1}},
                                                 {"sheenRoughnessFactor", 0.8}};
  json textured = {{"name", "textured"}};
  textured["extensions"]["KHR_materials_sheen"] = {{"sheenColorFactor", {0.5, 0.5, 0.5}},
                                                   {"sheenColorTexture", {{"index", 0}, {"texCoord", 1}}},
                                                   {"sheenRoughnessTexture", {{"index", 0}}}};
  b.doc["materials"] = json::array({velvet, textured, {{"name", "plain"}}});
  b.doc["meshes"][0]["primitives"][0]["material"] = 0;
  b.doc["extensionsUsed"] = {"KHR_materials_sheen"};
  b.doc["extensionsRequired"] = {"KHR_materials_sheen"};
  const fs::path file = b.writeGltf(dir);
  const ImportedModel model = loadModel(file, {});
  ASSERT_EQ(model.materials.size(), 3u);
  const scene::Material& m = model.materials[0].material;
  EXPECT_EQ(m.model, shading::MODEL_COOK_TORRANCE);
  EXPECT_EQ(m.sheenColor, glm::vec3(1.0f, 0.329f, 0.1f));
  EXPECT_FLOAT_EQ(m.sheenRoughness, 0.8f);
  EXPECT_TRUE(shading::hasSheen(m.toSurface()));
  EXPECT_EQ(model.materials[1].material.sheenColor, glm::vec3(0.5f));
  EXPECT_FLOAT_EQ(model.materials[1].material.sheenRoughness, 0.0f);   // the default
  EXPECT_EQ(model.materials[2].material.sheenColor, glm::vec3(0.0f));  // no extension: no sheen
  EXPECT_FALSE(shading::hasSheen(model.materials[2].material.toSurface()));
  const auto& sheen = model.materials[1].pending.sheen;
  ASSERT_TRUE(sheen && sheen->colorTexture && sheen->roughnessTexture);
  EXPECT_EQ(sheen->colorTexture->image, 0);
  EXPECT_EQ(sheen->colorTexture->colorSpace, ColorSpace::Srgb);
  EXPECT_EQ(sheen->colorTexture->texCoord, 1);
  EXPECT_EQ(sheen->roughnessTexture->image, 0);
  EXPECT_EQ(sheen->roughnessTexture->colorSpace, ColorSpace::Linear);
  EXPECT_EQ(sheen->roughnessTexture->texCoord, 0);
  EXPECT_FALSE(model.materials[0].pending.sheen->colorTexture || model.materials[0].pending.sheen->roughnessTexture);
  EXPECT_EQ(model.warnings, std::vector<std::string>{});
  b.doc["materials"][0]["extensions"]["KHR_materials_sheen"]["sheenColorFactor"] = {1.0, 1.5, 0.1};
  const fs::path bad = b.writeGltf(dir, "bad");
  EXPECT_EQ(badInputMessage([&] { loadModel(bad, {}); }),
            bad.string() +
                ": materials[0].extensions.KHR_materials_sheen.sheenColorFactor[1]: is 1.5; expected a "
                "number in [0.0, 1.0]");
}

TEST(GltfImport, GlbAndEmbeddedBuffersLoadTheSameModel) {
  TempDir dir;
  writeImage(dir / "tex" / "base color.png");
  Builder b = hierarchyModel();
  const ImportedModel external = loadModel(b.writeGltf(dir), {});
  const ImportedModel glb = loadModel(b.writeGlb(dir), {});
  const ImportedModel embedded = loadModel(b.writeEmbedded(dir), {});
  for (const ImportedModel* m : {&glb, &embedded}) {
    ASSERT_EQ(m->meshes.size(), external.meshes.size());
    for (std::size_t i = 0; i < external.meshes.size(); ++i) {
      EXPECT_EQ(m->meshes[i].mesh.positions, external.meshes[i].mesh.positions);
      EXPECT_EQ(m->meshes[i].mesh.indices, external.meshes[i].mesh.indices);
      EXPECT_EQ(m->meshes[i].mesh.normals, external.meshes[i].mesh.normals);
      EXPECT_EQ(m->meshes[i].worldFromObject, external.meshes[i].worldFromObject);
    }
    EXPECT_EQ(m->materials.size(), 3u);  // the file's two and the default
    EXPECT_EQ(m->lights.size(), 1u);
  }
}

TEST(GltfImport, EmbeddedImagesKeepTheirBytes) {
  TempDir dir;
  Builder b = triangleModel();
  const int v = b.view(std::vector<unsigned char>{1, 2, 3, 4, 5});
  b.doc["images"] = json::array({{{"bufferView", v}, {"mimeType", "image/png"}}});
  b.doc["textures"] = json::array({{{"source", 0}}});
  b.doc["materials"] = json::array({{{"emissiveTexture", {{"index", 0}}}}});
  b.doc["meshes"][0]["primitives"][0]["material"] = 0;
  const ImportedModel m = loadModel(b.writeGlb(dir), {});
  ASSERT_EQ(m.images.size(), 1u);
  EXPECT_EQ(m.images[0].encoded, (std::vector<unsigned char>{1, 2, 3, 4, 5}));
  EXPECT_EQ(m.images[0].mimeType, "image/png");
  ASSERT_TRUE(m.materials[0].emissiveTexture.has_value());
  EXPECT_EQ(m.materials[0].emissiveTexture->colorSpace, ColorSpace::Srgb);
}

TEST(GltfImport, MirroringNodesReverseTheWindingSoFrontStaysCounterClockwise) {
  TempDir dir;
  Builder b = triangleModel();
  b.doc["nodes"][0]["scale"] = {-1, 1, 1};
  const ImportedModel m = loadModel(b.writeGltf(dir), {});
  const ImportedMesh& mesh = m.meshes[0];
  // World-space winding normal agrees with the world-space shading normal.
  auto world = [&](std::uint32_t i) {
    return glm::vec3(mesh.worldFromObject * glm::vec4(mesh.mesh.positions[i], 1.0f));
  };
  const auto& idx = mesh.mesh.indices;
  const glm::vec3 winding = glm::cross(world(idx[1]) - world(idx[0]), world(idx[2]) - world(idx[0]));
  const glm::vec3 n = glm::transpose(glm::inverse(glm::mat3(mesh.worldFromObject))) * mesh.mesh.normals[idx[0]];
  EXPECT_GT(glm::dot(winding, n), 0.0f);
  EXPECT_LT(glm::length(glm::normalize(n) - glm::vec3(0, 0, 1)), 1e-6f);  // the spec's +z front
}

TEST(GltfImport, InstancedMeshesAreCopiedPerNode) {
  TempDir dir;
  Builder b = triangleModel();
  b.doc["nodes"] = json::array({{{"mesh", 0}, {"translation", {5, 0, 0}}}, {{"mesh", 0}}});
  b.doc["scenes"] = json::array({{{"nodes", {0, 1}}}});
  const ImportedModel m = loadModel(b.writeGltf(dir), {});
  ASSERT_EQ(m.meshes.size(), 2u);
  EXPECT_EQ(m.meshes[0].mesh.positions, m.meshes[1].mesh.positions);
  EXPECT_EQ(m.meshes[0].worldFromObject[3], glm::vec4(5, 0, 0, 1));
  ImportOptions options;
  options.limits.maxTriangles = 1;
  EXPECT_EQ(badInputMessage([&] { loadModel(dir / "m.gltf", options); }),
            (dir / "m.gltf").string() + ": nodes[1].mesh: 2 triangles; the limit is 1 (raise it with --max-triangles)");
}

// Each bad input: how the good triangle model is broken, and the message after "<file>: ".
struct BadGltf {
  const char* name;
  void (*breakIt)(Builder&);
  const char* message;
};

void PrintTo(const BadGltf& b, std::ostream* os) { *os << b.name; }

class GltfErrors : public ::testing::TestWithParam<BadGltf> {};

TEST_P(GltfErrors, NameTheJsonPath) {
  TempDir dir;
  Builder b = triangleModel();
  GetParam().breakIt(b);
  const fs::path file = b.writeGltf(dir);
  EXPECT_EQ(badInputMessage([&] { loadModel(file, {}); }), file.string() + ": " + GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, GltfErrors,
    ::testing::Values(
        BadGltf{"IndexOutOfRange",
                [](Builder& b) {
                  b.doc["meshes"][0]["primitives"][0]["indices"] =
                      b.data(std::vector<std::uint16_t>{0, 1, 7}, 5123, "SCALAR", 1);
                },
                "meshes[0].primitives[0].indices: index 7 at element 2 is out of range (POSITION has 3 vertices)"},
        BadGltf{"AccessorPastTheEndOfItsView", [](Builder& b) { b.doc["accessors"][0]["count"] = 4; },
                "accessors[0]: 4 elements of 12 bytes (stride 12) from byteOffset 0 need 48 bytes, but bufferViews[0] "
                "has 36"},
        BadGltf{"AccessorOffsetPastTheView", [](Builder& b) { b.doc["accessors"][0]["byteOffset"] = 4; },
                "accessors[0]: 3 elements of 12 bytes (stride 12) from byteOffset 4 need 40 bytes, but bufferViews[0] "
                "has 36"},
        BadGltf{"CountThatOverflows", [](Builder& b) { b.doc["accessors"][0]["count"] = 9007199254740992LL; },
                "accessors[0]: 9007199254740992 elements of 12 bytes (stride 12) from byteOffset 0 need "
                "108086391056891904 bytes, "
                "but bufferViews[0] has 36"},
        BadGltf{"CountPast2To53", [](Builder& b) { b.doc["accessors"][0]["count"] = 18446744073709551615ULL; },
                "accessors[0].count: is 18446744073709551615; expected at most 9007199254740992"},
        BadGltf{"NegativeCount", [](Builder& b) { b.doc["accessors"][0]["count"] = -1; },
                "accessors[0].count: is -1; expected 1 to 9007199254740992"},
        BadGltf{"ViewPastTheBuffer", [](Builder& b) { b.doc["bufferViews"][0]["byteLength"] = 40; },
                "bufferViews[0]: byteOffset 0 + byteLength 40 runs past the end of buffers[0] (36 bytes)"},
        BadGltf{"BufferIndexOutOfRange", [](Builder& b) { b.doc["bufferViews"][0]["buffer"] = 3; },
                "bufferViews[0].buffer: 3 is out of range (buffers has 1 entries)"},
        BadGltf{"WrongAccessorType", [](Builder& b) { b.doc["accessors"][0]["type"] = "VEC2"; },
                "meshes[0].primitives[0].attributes.POSITION: accessors[0] has 2 components per element; expected 3"},
        BadGltf{"NaNPosition",
                [](Builder& b) {
                  const float nan = std::numeric_limits<float>::quiet_NaN();
                  std::memcpy(b.bin.data() + 4, &nan, 4);
                },
                "meshes[0].primitives[0].attributes.POSITION: element 0 of accessors[0] is not finite (nan)"},
        BadGltf{"InfPosition",
                [](Builder& b) {
                  const float inf = std::numeric_limits<float>::infinity();
                  std::memcpy(b.bin.data() + 32, &inf, 4);
                },
                "meshes[0].primitives[0].attributes.POSITION: element 2 of accessors[0] is not finite (inf)"},
        BadGltf{"EmptyPrimitives", [](Builder& b) { b.doc["meshes"][0]["primitives"] = json::array(); },
                "meshes[0].primitives: is required and must not be empty"},
        BadGltf{"NoMeshAtAll", [](Builder& b) { b.doc["nodes"][0].erase("mesh"); }, "the model has no triangles"},
        BadGltf{"NoPosition",
                [](Builder& b) {
                  b.doc["meshes"][0]["primitives"][0]["attributes"] = json::object({{"NORMAL", 0}});
                },
                "meshes[0].primitives[0].attributes: POSITION is required"},
        BadGltf{"NotWholeTriangles", [](Builder& b) { b.doc["accessors"][0]["count"] = 2; },
                "meshes[0].primitives[0].attributes.POSITION: 2 vertices do not make whole triangles (not a multiple "
                "of 3)"},
        BadGltf{"UnsupportedRequiredExtension",
                [](Builder& b) { b.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"}; },
                "extensionsRequired[0]: required extension 'KHR_draco_mesh_compression' is not supported (supported: "
                "KHR_lights_punctual, KHR_materials_anisotropy, KHR_materials_clearcoat, "
                "KHR_materials_emissive_strength, KHR_materials_ior, KHR_materials_sheen, "
                "KHR_materials_specular, KHR_materials_unlit, KHR_mesh_quantization, KHR_texture_transform)"},
        BadGltf{"Version1", [](Builder& b) { b.doc["asset"]["version"] = "1.0"; },
                "asset.version: is '1.0'; only glTF 2.x is supported"},
        BadGltf{"NodeCycle",
                [](Builder& b) {
                  b.doc["nodes"] = json::array({{{"children", {1}}}, {{"children", {0}}, {"mesh", 0}}});
                },
                "scenes[0].nodes[0]: node 0 is a child of node 1; scenes list root nodes only"},
        BadGltf{"SceneListsANodeTwice",
                [](Builder& b) {
                  b.doc["scenes"][0]["nodes"] = {0, 0};
                },
                "nodes[0]: is reached twice (listed twice in the scene, or part of a cycle)"},
        BadGltf{"NodeWithTwoParents",
                [](Builder& b) {
                  b.doc["nodes"] = json::array({{{"children", {2}}}, {{"children", {2}}}, {{"mesh", 0}}});
                },
                "nodes[1].children[0]: node 2 already has parent node 0"},
        BadGltf{"SceneListsAChild",
                [](Builder& b) {
                  b.doc["nodes"] = json::array({{{"children", {1}}}, {{"mesh", 0}}});
                  b.doc["scenes"] = json::array({{{"nodes", {0, 1}}}});
                },
                "scenes[0].nodes[1]: node 1 is a child of node 0; scenes list root nodes only"},
        BadGltf{"BadMaterialIndex", [](Builder& b) { b.doc["meshes"][0]["primitives"][0]["material"] = 2; },
                "meshes[0].primitives[0].material: 2 is out of range (materials has 0 entries)"},
        BadGltf{"ColorOutOfRange",
                [](Builder& b) {
                  b.doc["materials"] = json::array({{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 2, 0, 1}}}}}});
                },
                "materials[0].pbrMetallicRoughness.baseColorFactor[1]: is 2; expected a number in [0.0, 1.0]"},
        BadGltf{"UriEscapes",
                [](Builder& b) {
                  b.doc["images"] = json::array({{{"uri", "../../etc/passwd"}}});
                },
                "images[0].uri: '../../etc/passwd' leaves the model's folder; refused"},
        BadGltf{"UriEscapesPercentEncoded",
                [](Builder& b) {
                  b.doc["images"] = json::array({{{"uri", "%2E%2E/secret.png"}}});
                },
                "images[0].uri: '../secret.png' leaves the model's folder; refused"},
        BadGltf{"AbsoluteUri",
                [](Builder& b) {
                  b.doc["images"] = json::array({{{"uri", "/etc/passwd"}}});
                },
                "images[0].uri: '/etc/passwd' is an absolute path; only files inside the model's folder are read"},
        BadGltf{"FileUrl",
                [](Builder& b) {
                  b.doc["images"] = json::array({{{"uri", "file:///etc/passwd"}}});
                },
                "images[0].uri: 'file:///etc/passwd' is a URL or drive path; only relative files inside the model's "
                "folder are read"},
        BadGltf{"HttpUrl",
                [](Builder& b) {
                  b.doc["images"] = json::array({{{"uri", "http://example.com/a.png"}}});
                },
                "images[0].uri: 'http://example.com/a.png' is a URL or drive path; only relative files inside the "
                "model's folder are read"},
        BadGltf{"BadDataUri",
                [](Builder& b) {
                  b.doc["images"] = json::array({{{"uri", "data:image/png;base64,@@@@"}}});
                },
                "images[0].uri: invalid base64 character at offset 0 of the data: URI"}),
    [](const ::testing::TestParamInfo<BadGltf>& info) { return std::string(info.param.name); });

TEST(GltfImport, BuffersMustHoldTheirByteLength) {
  TempDir dir;
  Builder b = triangleModel();
  const fs::path file = b.writeGltf(dir);
  fs::resize_file(dir / "m.bin", 20);
  EXPECT_EQ(badInputMessage([&] { loadModel(file, {}); }),
            file.string() + ": buffers[0].byteLength: is 36 but the data holds only 20 bytes (truncated?)");
  fs::remove(dir / "m.bin");
  EXPECT_EQ(badInputMessage([&] { loadModel(file, {}); }),
            file.string() + ": buffers[0].uri: 'm.bin' not found in the model's folder");
}

TEST(GltfImport, BufferSymlinkOutOfTheFolderIsRefused) {
  TempDir dir;
  fs::create_directories(dir / "model");
  Builder b = triangleModel();
  b.writeGltf(dir, "outside");
  b.finishBuffer("link.bin");
  test::writeTextFile(dir / "model" / "m.gltf", b.doc.dump());
  fs::create_symlink(dir / "outside.bin", dir / "model" / "link.bin");
  const std::string msg = badInputMessage([&] { loadModel(dir / "model" / "m.gltf", {}); });
  EXPECT_NE(msg.find("buffers[0].uri: 'link.bin' resolves to " + fs::weakly_canonical(dir / "outside.bin").string() +
                     ", outside the model's folder (a symbolic link?); refused"),
            std::string::npos)
      << msg;
}

TEST(GltfImport, TruncatedGlbIsAnError) {
  TempDir dir;
  Builder b = triangleModel();
  std::vector<unsigned char> bytes = b.glbBytes();
  const fs::path file = dir / "t.glb";
  writeBytes(file, bytes.data(), bytes.size() - 8);
  EXPECT_EQ(badInputMessage([&] { loadModel(file, {}); }), file.string() + ": truncated .glb: the header says " +
                                                               std::to_string(bytes.size()) + " bytes, the file has " +
                                                               std::to_string(bytes.size() - 8));
  writeBytes(file, bytes.data(), 10);
  EXPECT_EQ(badInputMessage([&] { loadModel(file, {}); }),
            file.string() + ": truncated .glb: 10 bytes, the header alone is 12");
  // A chunk length past the end, with a consistent header.
  bytes[12] = 0xff;
  bytes[13] = 0xff;
  writeBytes(file, bytes.data(), bytes.size());
  EXPECT_NE(badInputMessage([&] { loadModel(file, {}); }).find("truncated .glb: chunk 0 claims"), std::string::npos);
}

TEST(GltfImport, RootMustBeAnObject) {
  TempDir dir;
  test::writeTextFile(dir / "m.gltf", "[1, 2]");
  EXPECT_EQ(badInputMessage([&] { loadModel(dir / "m.gltf", {}); }),
            (dir / "m.gltf").string() + ": (root): expected a JSON object, got an array");
}

TEST(GltfImport, InvalidJsonNamesTheLine) {
  TempDir dir;
  test::writeTextFile(dir / "m.gltf", "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [,]\n}");
  const std::string msg = badInputMessage([&] { loadModel(dir / "m.gltf", {}); });
  EXPECT_EQ(msg.rfind((dir / "m.gltf").string() + ": invalid JSON: parse error at line 3, column 13", 0), 0u) << msg;
}

TEST(GltfImport, DeepHierarchiesDoNotOverflowTheStack) {
  TempDir dir;
  Builder b = triangleModel();
  json nodes = json::array();
  const int depth = 100000;
  for (int i = 0; i < depth; ++i) nodes.push_back({{"children", {i + 1}}});
  nodes.push_back({{"mesh", 0}, {"translation", {0, 0, 1}}});
  b.doc["nodes"] = nodes;
  b.doc["scenes"] = json::array({{{"nodes", {0}}}});
  const ImportedModel m = loadModel(b.writeGltf(dir), {});
  ASSERT_EQ(m.meshes.size(), 1u);
  EXPECT_EQ(m.meshes[0].worldFromObject[3], glm::vec4(0, 0, 1, 1));
}

TEST(GltfImport, UnknownExtensionsWarnAndLinesAreSkipped) {
  TempDir dir;
  Builder b = triangleModel();
  b.doc["extensionsUsed"] = {"KHR_materials_transmission"};
  json line = {{"attributes", {{"POSITION", 0}}}, {"mode", 1}};
  b.doc["meshes"][0]["primitives"].push_back(line);
  const fs::path file = b.writeGltf(dir);
  const ImportedModel m = loadModel(file, {});
  ASSERT_EQ(m.warnings.size(), 2u);
  EXPECT_EQ(m.warnings[0], file.string() + ": extension 'KHR_materials_transmission' is ignored");
  EXPECT_EQ(m.warnings[1],
            file.string() + ": meshes[0].primitives[1]: points and lines (mode 1) are not drawn; skipped");
  EXPECT_EQ(m.meshes.size(), 1u);
}

TEST(GltfImport, ByteLimitRefusesBigAccessorsBeforeAllocating) {
  TempDir dir;
  Builder b = triangleModel();
  // A sparse-only accessor (no bufferView) of 2^40 elements: zeros, never backed by data.
  b.doc["accessors"].push_back({{"componentType", 5126}, {"type", "VEC3"}, {"count", 1ll << 40}});
  b.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1;
  const fs::path file = b.writeGltf(dir);
  const std::string msg = badInputMessage([&] { loadModel(file, {}); });
  EXPECT_EQ(msg.rfind(file.string() + ": accessors[1]: needs 13.2 TB more", 0), 0u) << msg;
}

}  // namespace
}  // namespace shadelab::import

namespace shadelab::import {
namespace {

// The colour each of triangleModel()'s corners got, found by its position (flat normals
// give every corner its own vertex).
glm::vec4 colourAtPosition(const ImportedMesh& m, glm::vec3 p) {
  for (std::size_t i = 0; i < m.mesh.positions.size(); ++i)
    if (m.mesh.positions[i] == p) return m.colors.at(i);
  ADD_FAILURE() << "no vertex at " << p.x << "," << p.y << "," << p.z;
  return glm::vec4(-1.0f);
}

TEST(GltfImport, VertexColoursAreReadAsVec3AndVec4FloatOrNormalized) {
  // glTF 2.0 3.7.2.1: COLOR_0 is VEC3 or VEC4 of float or normalized unsigned byte or short;
  // RGB gets alpha 1.
  TempDir dir;
  {
    Builder b = triangleModel();
    b.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] =
        b.data(std::vector<unsigned char>{255, 0, 51, 102, 0, 255, 0, 255, 128, 128, 128, 0}, 5121, "VEC4", 4, true);
    const ImportedModel m = loadModel(b.writeGltf(dir, "bytes"), {});
    ASSERT_EQ(m.meshes.size(), 1u);
    ASSERT_EQ(m.meshes[0].colors.size(), m.meshes[0].mesh.positions.size());
    EXPECT_EQ(colourAtPosition(m.meshes[0], {0, 0, 0}), glm::vec4(1.0f, 0.0f, 0.2f, 0.4f));
    EXPECT_EQ(colourAtPosition(m.meshes[0], {1, 0, 0}), glm::vec4(0.0f, 1.0f, 0.0f, 1.0f));
    EXPECT_EQ(colourAtPosition(m.meshes[0], {0, 1, 0}),
              glm::vec4(128.0f / 255.0f, 128.0f / 255.0f, 128.0f / 255.0f, 0.0f));
    EXPECT_TRUE(m.warnings.empty()) << m.warnings.front();
  }
  {
    Builder b = triangleModel();
    b.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] =
        b.data(std::vector<float>{0.25f, 0.5f, 0.75f, 1, 1, 1, 0, 0, 0}, 5126, "VEC3", 3);
    b.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_1"] = 0;
    const fs::path file = b.writeGltf(dir, "floats");
    const ImportedModel m = loadModel(file, {});
    EXPECT_EQ(colourAtPosition(m.meshes[0], {0, 0, 0}), glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
    EXPECT_EQ(colourAtPosition(m.meshes[0], {0, 1, 0}), glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
    ASSERT_EQ(m.warnings.size(), 1u);
    EXPECT_EQ(m.warnings[0], file.string() +
                                 ": meshes[0].primitives[0].attributes.COLOR_1 is ignored (only COLOR_0 "
                                 "multiplies the base colour)");
  }
  {
    // Shared vertices whose normals split at a crease keep their colour in the new vertices.
    Builder b;
    const int pos = b.data(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, 5126, "VEC3", 3);
    const int col = b.data(std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 0}, 5126, "VEC3", 3);
    const int idx = b.data(std::vector<std::uint16_t>{0, 2, 1, 0, 1, 3}, 5123, "SCALAR", 1);
    b.doc["meshes"] = json::array(
        {{{"primitives", json::array({{{"attributes", {{"POSITION", pos}, {"COLOR_0", col}}}, {"indices", idx}}})}}});
    b.doc["nodes"] = json::array({{{"mesh", 0}}});
    b.doc["scenes"] = json::array({{{"nodes", {0}}}});
    ImportOptions options;
    options.normals = scene::NormalMode::Angle;
    options.creaseAngle = 30.0f;
    const ImportedModel m = loadModel(b.writeGltf(dir, "crease"), options);
    const ImportedMesh& mesh = m.meshes[0];
    ASSERT_GT(mesh.mesh.positions.size(), 4u);  // the 90-degree crease split vertices 0 and 1
    ASSERT_EQ(mesh.colors.size(), mesh.mesh.positions.size());
    const std::vector<glm::vec4> want = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {1, 1, 0, 1}};
    const std::vector<glm::vec3> corners = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (std::size_t i = 0; i < mesh.mesh.positions.size(); ++i)
      for (std::size_t c = 0; c < corners.size(); ++c)
        if (mesh.mesh.positions[i] == corners[c]) {
          EXPECT_EQ(mesh.colors[i], want[c]) << "vertex " << i;
        }
  }
}

TEST(GltfImport, VertexColoursOfOtherTypesAreRefused) {
  TempDir dir;
  Builder b = triangleModel();
  b.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] =
      b.data(std::vector<unsigned char>{255, 0, 0, 0, 255, 0, 0, 0, 255}, 5121, "VEC3", 3, false);
  const fs::path file = b.writeGltf(dir, "raw");
  const std::string msg = badInputMessage([&] { loadModel(file, {}); });
  EXPECT_EQ(msg, file.string() +
                     ": meshes[0].primitives[0].attributes.COLOR_0: accessors[1] must be float or "
                     "normalized unsigned byte or short")
      << msg;
  Builder s = triangleModel();
  s.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = s.data(std::vector<float>{1, 1, 1}, 5126, "SCALAR", 1);
  const fs::path scalar = s.writeGltf(dir, "scalar");
  const std::string msg2 = badInputMessage([&] { loadModel(scalar, {}); });
  EXPECT_EQ(msg2, scalar.string() +
                      ": meshes[0].primitives[0].attributes.COLOR_0: accessors[1] is SCALAR; expected "
                      "VEC3 or VEC4")
      << msg2;
}

}  // namespace
}  // namespace shadelab::import
