#include <shadelab/import/obj.h>

#include <shadelab/core/error.h>
#include <shadelab/core/work_count.h>
#include <shadelab/import/model.h>

#include "support/test_support.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <filesystem>
#include <string>

namespace shadelab::import {
namespace {

namespace fs = std::filesystem;
using test::badInputMessage;
using test::TempDir;
using test::writeTextFile;

ImportedModel loadText(const TempDir& dir, const std::string& obj, const ImportOptions& options = {}) {
  writeTextFile(dir / "m.obj", obj);
  return loadModel(dir / "m.obj", options);
}

// A cube of side 2 centred at the origin, one material per face, each face a quad with
// its own UVs (the v of OBJ points up).
constexpr const char* kCubeObj = R"(# cube, one material per face
mtllib cube.mtl
v -1 -1 -1
v  1 -1 -1
v  1  1 -1
v -1  1 -1
v -1 -1  1
v  1 -1  1
v  1  1  1
v -1  1  1
vt 0 0
vt 1 0
vt 1 1
vt 0 1
g cube
usemtl px
f 2/1 3/2 7/3 6/4
usemtl nx
f 1/1 5/2 8/3 4/4
usemtl py
f 4/1 8/2 7/3 3/4
usemtl ny
f 1/1 2/2 6/3 5/4
usemtl pz
f 5/1 6/2 7/3 8/4
usemtl nz
f 1/1 4/2 3/3 2/4
)";

constexpr const char* kCubeMtl = R"(newmtl px
Ka 0.1 0 0
Kd 1 0 0
Ks 0.5 0.5 0.5
Ns 20
illum 2
newmtl nx
Kd 0 1 0
illum 1
Ka 0.2 0.2 0.2
newmtl py
Kd 0 0 1
illum 0
Ka 0.3 0.3 0.3
newmtl ny
Kd 1 1 0
d 0.25
newmtl pz
Kd 0 1 1
Tr 0.75
newmtl nz
Kd 1 0 1
Ke 2 2 2
)";

TEST(ObjImport, CubeWithOneMaterialPerFaceHasExactGeometryAndMaterials) {
  TempDir dir;
  writeTextFile(dir / "cube.mtl", kCubeMtl);
  const ImportedModel m = loadText(dir, kCubeObj);
  EXPECT_TRUE(m.warnings.empty()) << m.warnings.front();
  ASSERT_EQ(m.materials.size(), 6u);
  ASSERT_EQ(m.meshes.size(), 6u);
  const char* names[] = {"px", "nx", "py", "ny", "pz", "nz"};
  const glm::vec3 axes[] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int f = 0; f < 6; ++f) {
    const ImportedMesh& mesh = m.meshes[std::size_t(f)];
    EXPECT_EQ(mesh.name, std::string("cube/") + names[f]);
    ASSERT_EQ(mesh.material, f);
    EXPECT_EQ(m.materials[std::size_t(f)].name, names[f]);
    EXPECT_EQ(mesh.mesh.triangleCount(), 2u);
    EXPECT_FALSE(mesh.hadNormals);
    EXPECT_EQ(mesh.worldFromObject, glm::mat4(1.0f));
    // Four corners on the face's plane, each at distance 1 from the face's centre axis.
    ASSERT_EQ(mesh.mesh.positions.size(), 4u);
    for (const glm::vec3& p : mesh.mesh.positions) {
      EXPECT_EQ(glm::dot(p, axes[f]), 1.0f);
      EXPECT_EQ(glm::abs(p.x) + glm::abs(p.y) + glm::abs(p.z), 3.0f);
    }
    // Generated normals: the face's outward axis (angle-weighted, the face is flat).
    ASSERT_EQ(mesh.mesh.normals.size(), 4u);
    for (const glm::vec3& n : mesh.mesh.normals) EXPECT_LT(glm::length(n - axes[f]), 1e-6f);
    ASSERT_EQ(mesh.mesh.tangents.size(), 4u);
    // Fan triangulation of (a b c d): (a b c), (a c d); CCW seen from outside.
    const auto& p = mesh.mesh.positions;
    const auto& idx = mesh.mesh.indices;
    for (int t = 0; t < 2; ++t) {
      const glm::vec3 n = glm::cross(p[idx[3 * t + 1]] - p[idx[3 * t]], p[idx[3 * t + 2]] - p[idx[3 * t]]);
      EXPECT_GT(glm::dot(n, axes[f]), 0.0f) << names[f];
    }
    // vt (0,0) (1,0) (1,1) (0,1) become (0,1) (1,1) (1,0) (0,0): v flipped to the top-left origin.
    EXPECT_EQ(mesh.mesh.uvs[0], glm::vec2(0.0f, 1.0f));
    EXPECT_EQ(mesh.mesh.uvs[2], glm::vec2(1.0f, 0.0f));
  }
  // Materials as docs/import.md maps them.
  const scene::Material& px = m.materials[0].material;
  EXPECT_EQ(px.model, shading::MODEL_BLINN_PHONG);
  EXPECT_EQ(px.ambient, glm::vec3(0.1f, 0.0f, 0.0f));
  EXPECT_EQ(px.diffuse, glm::vec3(1.0f, 0.0f, 0.0f));
  EXPECT_EQ(px.baseColor, glm::vec3(1.0f, 0.0f, 0.0f));
  EXPECT_EQ(px.specular, glm::vec3(0.5f));
  EXPECT_EQ(px.shininess, 20.0f);
  EXPECT_NEAR(px.roughness, std::pow(2.0f / 22.0f, 0.25f), 1e-6f);
  const scene::Material& nx = m.materials[1].material;
  EXPECT_EQ(nx.model, shading::MODEL_LAMBERT);
  EXPECT_EQ(nx.ambient, glm::vec3(0.2f));
  EXPECT_EQ(nx.specular, glm::vec3(0.0f));
  const scene::Material& py = m.materials[2].material;
  EXPECT_EQ(py.model, shading::MODEL_LAMBERT);
  EXPECT_EQ(py.ambient, glm::vec3(0.0f));  // illum 0: ambient off
  EXPECT_EQ(m.materials[3].material.opacity, 0.25f);
  EXPECT_EQ(m.materials[3].alphaMode, AlphaMode::Blend);
  EXPECT_EQ(m.materials[4].material.opacity, 0.25f);  // Tr 0.75
  EXPECT_EQ(m.materials[5].material.emissive, glm::vec3(2.0f));
  EXPECT_EQ(m.materials[5].material.model, shading::MODEL_BLINN_PHONG);  // no illum: 2
  EXPECT_EQ(m.bounds.min, glm::vec3(-1.0f));
  EXPECT_EQ(m.bounds.max, glm::vec3(1.0f));
  EXPECT_EQ(m.triangleCount(), 12u);
}

TEST(ObjImport, KeepsGivenNormalsNormalizedAndResolvesNegativeIndices) {
  TempDir dir;
  const ImportedModel m = loadText(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf -3//-1 -2//-1 -1//-1\n");
  ASSERT_EQ(m.meshes.size(), 1u);
  const ImportedMesh& mesh = m.meshes[0];
  EXPECT_TRUE(mesh.hadNormals);
  EXPECT_FALSE(mesh.hadTangents);
  EXPECT_TRUE(mesh.mesh.uvs.empty());
  ASSERT_EQ(mesh.mesh.positions.size(), 3u);
  EXPECT_EQ(mesh.mesh.positions[1], glm::vec3(1, 0, 0));
  for (const glm::vec3& n : mesh.mesh.normals) EXPECT_EQ(n, glm::vec3(0, 0, 1));
  EXPECT_EQ(mesh.name, "default");
  EXPECT_EQ(mesh.material, -1);
}

TEST(ObjImport, TriangulatesPolygonsAsFansAndSplitsGroups) {
  TempDir dir;
  const ImportedModel m = loadText(dir,
                                   "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\n"
                                   "g first\nf 1 2 3 4 5\ng second\nf 1 2 3\n");
  ASSERT_EQ(m.meshes.size(), 2u);
  EXPECT_EQ(m.meshes[0].name, "first");
  EXPECT_EQ(m.meshes[1].name, "second");
  const std::vector<std::uint32_t> fan = {0, 1, 2, 0, 2, 3, 0, 3, 4};
  EXPECT_EQ(m.meshes[0].mesh.indices, fan);
  EXPECT_EQ(m.meshes[1].mesh.triangleCount(), 1u);
  // A smooth normal for the planar pentagon: +Z everywhere.
  for (const glm::vec3& n : m.meshes[0].mesh.normals) EXPECT_LT(glm::length(n - glm::vec3(0, 0, 1)), 1e-6f);
}

TEST(ObjImport, CreaseAngleSplitsHardEdgesOfASharedVertexCube) {
  TempDir dir;
  std::string obj =
      "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
      "f 2 3 7 6\nf 1 5 8 4\nf 4 8 7 3\nf 1 2 6 5\nf 5 6 7 8\nf 1 4 3 2\n";
  ImportOptions options;
  options.creaseAngle = 60.0f;
  const ImportedModel hard = loadText(dir, obj, options);
  EXPECT_EQ(hard.meshes[0].mesh.positions.size(), 24u);  // every corner split 3 ways
  options.creaseAngle = 180.0f;
  const ImportedModel smooth = loadText(dir, obj, options);
  ASSERT_EQ(smooth.meshes[0].mesh.positions.size(), 8u);
  // Smooth cube normals are the normalized positions (magnum's smoothCube).
  for (std::size_t i = 0; i < 8; ++i)
    EXPECT_LT(glm::length(smooth.meshes[0].mesh.normals[i] - glm::normalize(smooth.meshes[0].mesh.positions[i])),
              1e-6f);
}

struct BadObj {
  const char* text;
  const char* message;  // expected after "<file>:"
};

class ObjErrors : public ::testing::TestWithParam<BadObj> {};

// Four vertices and n faces "f 1 2 3 4", no normals: angle-weighted normals split at the
// default 60-degree crease. 20,000 faces took 5.4 s and 100,000 took 150 s (each corner of
// a vertex tested every other); the work, counted, is now linear in the faces.
TEST(ObjImport, CreasedNormalsOfARepeatedQuadCostLinearWork) {
  TempDir dir;
  auto work = [&](int faces) {
    std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
    for (int i = 0; i < faces; ++i) obj += "f 1 2 3 4\n";
    work::reset();
    const ImportedModel m = loadText(dir, obj);
    EXPECT_EQ(m.meshes.at(0).mesh.triangleCount(), std::size_t(2 * faces));
    EXPECT_EQ(m.meshes.at(0).mesh.vertexCount(), 4u);
    return double(work::count());
  };
  const double w1 = work(2500), w8 = work(20000);
  EXPECT_GT(w1, 2500.0 * 6);
  EXPECT_NEAR(w8 / w1, 8.0, 0.1);
}

TEST_P(ObjErrors, NameTheFileAndLine) {
  TempDir dir;
  const std::string msg = badInputMessage([&] { loadText(dir, GetParam().text); });
  EXPECT_EQ(msg, (dir / "m.obj").string() + ":" + GetParam().message);
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, ObjErrors,
    ::testing::Values(
        BadObj{"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "4: vertex index 9 is out of range (3 defined so far)"},
        BadObj{"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", "4: vertex index -4 is out of range (3 defined so far)"},
        BadObj{"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "4: vertex index 0; OBJ indices start at 1"},
        BadObj{"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n",
               "4: texture coordinate index 1 is out of range (0 defined so far)"},
        BadObj{"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n", "4: normal index 1 is out of range (0 defined so far)"},
        BadObj{"v 0 0 0\nv 1 nan 0\n", "2: y is 'nan'; expected a finite number"},
        BadObj{"v 0 0 inf\n", "1: z is 'inf'; expected a finite number"},
        BadObj{"v 0 0 1e39\n", "1: z '1e39' is out of the float range"},
        BadObj{"v 0 0\n", "1: expected z, got the end of the line"},
        BadObj{"v 0 0 zero\n", "1: expected z (a number), got 'zero'"},
        BadObj{"v 0 0 0\nv 1 0 0\nf 1 2\n", "3: a face needs at least 3 vertices, got 2"},
        BadObj{"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3//\n",
               "4: malformed face corner '3//' (expected v, v/vt, v//vn or v/vt/vn)"},
        BadObj{"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n", "4: expected a vertex index, got '3x'"},
        BadObj{"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999\n",
               "4: expected a vertex index, got '99999999999999999999'"},
        BadObj{"# nothing\nv 0 0 0\n", " the model has no triangles"}, BadObj{"", " the model has no triangles"},
        BadObj{"\xFF\xFEv\0 \0", " UTF-16 text is not supported; save the file as UTF-8"},
        BadObj{"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 \\\n 7\n", "4: vertex index 7 is out of range (3 defined so far)"}));

TEST(ObjImport, TruncatedFileIsAnErrorAtItsLastLine) {
  TempDir dir;
  const std::string full = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/2 3/3\n";
  // Cut inside the last vertex: "v 0 1" has no z.
  const std::string cut = full.substr(0, full.find("v 0 1 0") + 5);
  EXPECT_EQ(badInputMessage([&] { loadText(dir, cut); }),
            (dir / "m.obj").string() + ":3: expected z, got the end of the line");
}

TEST(ObjImport, MtlErrorsNameTheMtlFileAndLine) {
  TempDir dir;
  writeTextFile(dir / "a.mtl", "newmtl x\nKd 1 0 0\nNs -3\n");
  EXPECT_EQ(badInputMessage([&] { loadText(dir, "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"); }),
            fs::weakly_canonical(dir / "a.mtl").string() + ":3: Ns is -3.000000; expected a shininess >= 0");
  writeTextFile(dir / "a.mtl", "newmtl x\nillum 2.5\n");
  EXPECT_EQ(badInputMessage([&] { loadText(dir, "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"); }),
            fs::weakly_canonical(dir / "a.mtl").string() + ":2: illum must be an integer in [0, 10]");
}

TEST(ObjImport, MissingMtlAndTextureAreWarningsWithAFlatColour) {
  TempDir dir;
  writeTextFile(dir / "a.mtl", "newmtl red\nKd 1 0 0\nmap_Kd missing.png\n");
  const ImportedModel m =
      loadText(dir, "mtllib a.mtl nothere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\nusemtl blue\nf 1 2 3\n");
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_FALSE(m.materials[0].baseColorTexture.has_value());
  EXPECT_EQ(m.materials[0].material.diffuse, glm::vec3(1, 0, 0));
  const std::string obj = (dir / "m.obj").string();
  const std::string mtl = fs::weakly_canonical(dir / "a.mtl").string();
  ASSERT_EQ(m.warnings.size(), 3u);
  EXPECT_EQ(m.warnings[0], mtl + ":3: texture 'missing.png' not found; material 'red' renders with its flat colour Kd");
  EXPECT_EQ(m.warnings[1],
            obj + ":1: material library 'nothere.mtl' not found; its materials render with the default material");
  EXPECT_EQ(m.warnings[2], obj + ":7: material 'blue' is not defined in any mtllib; the default material is used");
  ASSERT_EQ(m.meshes.size(), 2u);
  EXPECT_EQ(m.meshes[1].material, -1);
}

TEST(ObjImport, TextureReferencesKeepTheirOptionsAndResolveInsideTheFolder) {
  TempDir dir;
  fs::create_directories(dir / "tex");
  writeTextFile(dir / "tex" / "wood grain.png", "not decoded by the loader");
  writeTextFile(dir / "a.mtl", "newmtl w\nKd 1 1 1\nmap_Kd -clamp on -s 2 3 1 -o 0.5 0.25 tex\\wood grain.png\n");
  const ImportedModel m = loadText(dir, "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl w\nf 1 2 3\n");
  ASSERT_TRUE(m.materials[0].baseColorTexture.has_value());
  const TextureRef& t = *m.materials[0].baseColorTexture;
  EXPECT_EQ(t.colorSpace, ColorSpace::Srgb);
  EXPECT_EQ(t.wrapS, Wrap::ClampToEdge);
  EXPECT_EQ(t.transform.scale, glm::vec2(2.0f, 3.0f));
  EXPECT_EQ(t.transform.offset, glm::vec2(0.5f, 0.25f));
  ASSERT_EQ(m.images.size(), 1u);
  EXPECT_EQ(m.images[std::size_t(t.image)].file, fs::weakly_canonical(dir / "tex" / "wood grain.png"));
}

TEST(ObjImport, ReferencesThatEscapeTheModelFolderAreRefused) {
  TempDir dir;
  fs::create_directories(dir / "model");
  writeTextFile(dir / "outside.mtl", "newmtl x\nKd 1 0 0\n");
  writeTextFile(dir / "outside.png", "x");
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const fs::path obj = dir / "model" / "m.obj";
  auto load = [&](const std::string& text) {
    writeTextFile(obj, text);
    return loadModel(obj, {});
  };
  EXPECT_EQ(badInputMessage([&] { load("mtllib ../outside.mtl\n" + tri); }),
            obj.string() + ":1: mtllib: '../outside.mtl' leaves the model's folder; refused");
  EXPECT_EQ(
      badInputMessage([&] { load("mtllib /etc/passwd\n" + tri); }),
      obj.string() + ":1: mtllib: '/etc/passwd' is an absolute path; only files inside the model's folder are read");
  EXPECT_EQ(
      badInputMessage([&] { load("mtllib C:\\x.mtl\n" + tri); }),
      obj.string() +
          ":1: mtllib: 'C:/x.mtl' is a URL or drive path; only relative files inside the model's folder are read");
  fs::create_symlink(dir / "outside.mtl", dir / "model" / "link.mtl");
  const std::string linkMsg = badInputMessage([&] { load("mtllib link.mtl\n" + tri); });
  EXPECT_NE(linkMsg.find("'link.mtl' resolves to " + fs::weakly_canonical(dir / "outside.mtl").string() +
                         ", outside the model's folder (a symbolic link?); refused"),
            std::string::npos)
      << linkMsg;
  writeTextFile(dir / "model" / "in.mtl", "newmtl x\nmap_Kd ../outside.png\n");
  EXPECT_NE(badInputMessage([&] {
              load("mtllib in.mtl\n" + tri);
            }).find(":2: map_Kd: '../outside.png' leaves the model's folder"),
            std::string::npos);
}

TEST(ObjImport, LimitsRefuseLargeModelsAndNameTheFlag) {
  TempDir dir;
  ImportOptions options;
  options.limits.maxTriangles = 2;
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
  EXPECT_EQ(loadText(dir, quad, options).triangleCount(), 2u);
  EXPECT_EQ(badInputMessage([&] { loadText(dir, quad + "f 1 2 3\n", options); }),
            (dir / "m.obj").string() + ": f: 3 triangles; the limit is 2 (raise it with --max-triangles)");
  options = {};
  options.limits.maxBytes = 200;
  const std::string msg = badInputMessage([&] { loadText(dir, quad + quad + quad, options); });
  EXPECT_NE(msg.find("the limit is 200 B (raise it with --max-bytes)"), std::string::npos) << msg;
  options.limits.maxBytes = 10;
  EXPECT_EQ(badInputMessage([&] { loadText(dir, quad, options); }),
            (dir / "m.obj").string() + ": is " + std::to_string(quad.size()) +
                " bytes; the limit is 10 (raise it with --max-bytes)");
}

TEST(ObjImport, IgnoredStatementsWarnOnce) {
  TempDir dir;
  const ImportedModel m =
      loadText(dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\nmaterial chrome\ns 1\ncurv 0 1 1 2\nf 1 2 3\n");
  const std::string obj = (dir / "m.obj").string();
  ASSERT_EQ(m.warnings.size(), 3u);
  EXPECT_EQ(m.warnings[0], obj + ":4: points and lines are not drawn; ignored");
  EXPECT_EQ(m.warnings[1], obj + ":6: OBJ statement 'material' is ignored");
  EXPECT_EQ(m.warnings[2], obj + ":8: OBJ statement 'curv' is ignored");
}

TEST(ObjImport, UnknownExtensionIsAnError) {
  TempDir dir;
  writeTextFile(dir / "m.3ds", "3ds\n");
  EXPECT_EQ(badInputMessage([&] { loadModel(dir / "m.3ds", {}); }),
            (dir / "m.3ds").string() + ": unknown model format '.3ds'; expected .obj, .gltf, .glb, .ply, .stl or .off");
  EXPECT_EQ(
      badInputMessage([&] { loadModel(dir / "none.obj", {}); }).rfind((dir / "none.obj").string() + ": cannot open", 0),
      0u);
}

}  // namespace
}  // namespace shadelab::import

namespace shadelab::import {
namespace {

TEST(ObjImport, UnknownTextureOptionDropsOnlyTheTexture) {
  TempDir dir;
  writeTextFile(dir / "t.png", "x");
  writeTextFile(dir / "a.mtl", "newmtl a\nKd 0.5 0.5 0.5\nmap_Kd -halo 3 t.png\n");
  const ImportedModel m = loadText(dir, "mtllib a.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_FALSE(m.materials[0].baseColorTexture.has_value());
  EXPECT_EQ(m.materials[0].material.diffuse, glm::vec3(0.5f));
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_EQ(m.warnings[0],
            fs::weakly_canonical(dir / "a.mtl").string() + ":3: unknown map_Kd option '-halo'; the texture is dropped");
}

}  // namespace
}  // namespace shadelab::import
