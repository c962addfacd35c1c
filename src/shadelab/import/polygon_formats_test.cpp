// The PLY, OFF and STL readers: exact geometry from small files of each variant, the same
// model from ASCII and binary encodings, and bad input refused with the file and the line
// (or element) named, before anything the file's counts ask for is allocated.
#include <shadelab/core/error.h>
#include <shadelab/import/model.h>

#include "support/test_support.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace shadelab::import {
namespace {

namespace fs = std::filesystem;
using test::badInputMessage;
using test::TempDir;

void writeBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

template <class T>
std::string bytesOf(T v, bool bigEndian = false) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &v, sizeof(T));
  if (bigEndian) std::reverse(s.begin(), s.end());
  return s;
}

// The triangles of a model as corner positions, in order.
std::vector<glm::vec3> corners(const ImportedModel& m) {
  std::vector<glm::vec3> out;
  for (const ImportedMesh& mesh : m.meshes)
    for (std::uint32_t i : mesh.mesh.indices) out.push_back(mesh.mesh.positions[i]);
  return out;
}

// A unit square in z = 0 (a quad, fan triangulated) and a triangle above it.
const std::vector<glm::vec3> kSquareAndTriangle = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 0},
                                                   {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}};

constexpr const char* kPlyHeader =
    "ply\nformat %s 1.0\ncomment made by hand\nelement vertex 7\nproperty float x\nproperty float y\nproperty float z\n"
    "property float nx\nproperty float ny\nproperty float nz\nproperty float s\nproperty float t\nproperty uchar red\n"
    "element face 2\nproperty list uchar int vertex_indices\nproperty uchar flags\nend_header\n";

const float kVerts[7][8] = {{0, 0, 0, 0, 0, 2, 0, 0}, {1, 0, 0, 0, 0, 2, 1, 0},     {1, 1, 0, 0, 0, 2, 1, 1},
                            {0, 1, 0, 0, 0, 2, 0, 1}, {0, 0, 1, 0, 0, 1, 0, 0.25f}, {1, 0, 1, 0, 0, 1, 0.5f, 0},
                            {0, 1, 1, 0, 0, 1, 0, 0}};

std::string plyAscii() {
  char header[600];
  std::snprintf(header, sizeof header, kPlyHeader, "ascii");
  std::string s = header;
  for (const auto& v : kVerts) {
    for (float x : v) s += std::to_string(x) + " ";
    s += "200\n";
  }
  return s + "4 0 1 2 3 9\n3 4 5 6 0\n";
}

std::string plyBinary(bool bigEndian) {
  char header[600];
  std::snprintf(header, sizeof header, kPlyHeader, bigEndian ? "binary_big_endian" : "binary_little_endian");
  std::string s = header;
  for (const auto& v : kVerts) {
    for (float x : v) s += bytesOf(x, bigEndian);
    s += '\xc8';
  }
  s += '\x04';
  for (std::int32_t i : {0, 1, 2, 3}) s += bytesOf(i, bigEndian);
  s += '\x09';
  s += '\x03';
  for (std::int32_t i : {4, 5, 6}) s += bytesOf(i, bigEndian);
  s += '\x00';
  return s;
}

TEST(PlyImport, AsciiAndBothBinariesReadTheSameExactModel) {
  TempDir dir;
  const std::pair<const char*, std::string> files[] = {
      {"a.ply", plyAscii()}, {"le.ply", plyBinary(false)}, {"be.ply", plyBinary(true)}};
  for (const auto& [name, bytes] : files) {
    writeBytes(dir / name, bytes);
    const ImportedModel m = loadModel(dir / name, {});
    ASSERT_EQ(m.meshes.size(), 1u) << name;
    EXPECT_EQ(corners(m), kSquareAndTriangle) << name;
    const ImportedMesh& mesh = m.meshes[0];
    EXPECT_TRUE(mesh.hadNormals) << name;  // normalized: (0, 0, 2) -> +z
    EXPECT_EQ(mesh.mesh.normals[0], glm::vec3(0, 0, 1)) << name;
    EXPECT_EQ(mesh.mesh.uvs[4], glm::vec2(0.0f, 0.75f)) << name;  // (s, 1 - t)
    EXPECT_EQ(mesh.material, -1);
    ASSERT_EQ(m.warnings.size(), 2u) << name;
    EXPECT_EQ(m.warnings[0], (dir / name).string() + ": vertex colours need red, green and blue; ignored");
    EXPECT_EQ(m.warnings[1], (dir / name).string() + ": face property 'flags' is ignored");
    EXPECT_TRUE(mesh.colors.empty());
  }
}

TEST(PlyImport, VertexColoursAreFractionsOfTheirTypesRange) {
  // uchar 255 is 1 (the usual PLY colour), floats as given; alpha 1 where the file has none.
  TempDir dir;
  writeBytes(dir / "c.ply",
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float alpha\n"
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
             "0 0 0 255 0 51 0.5\n1 0 0 0 255 0 1\n0 1 0 102 102 102 0\n3 0 1 2\n");
  const ImportedModel m = loadModel(dir / "c.ply", {});
  ASSERT_EQ(m.meshes.size(), 1u);
  const ImportedMesh& mesh = m.meshes[0];
  ASSERT_EQ(mesh.colors.size(), mesh.mesh.positions.size());
  for (std::size_t i = 0; i < mesh.mesh.positions.size(); ++i) {
    const glm::vec3 p = mesh.mesh.positions[i];
    const glm::vec4 want = p == glm::vec3(0, 0, 0)   ? glm::vec4(1.0f, 0.0f, 0.2f, 0.5f)
                           : p == glm::vec3(1, 0, 0) ? glm::vec4(0.0f, 1.0f, 0.0f, 1.0f)
                                                     : glm::vec4(0.4f, 0.4f, 0.4f, 0.0f);
    EXPECT_EQ(mesh.colors[i], want) << i;
  }
  EXPECT_TRUE(m.warnings.empty());
}

TEST(PlyImport, WithoutNormalsTheMeshGetsCreaseAngleNormals) {
  TempDir dir;
  writeBytes(dir / "t.ply",
             "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar uint vertex_index\nelement vertex 3\n"
             "property double x\nproperty double y\nproperty double z\nend_header\n3 0 1 2\n0 0 0\n1 0 0\n0 1 0\n");
  const ImportedModel m = loadModel(dir / "t.ply", {});  // faces before vertices: legal
  ASSERT_EQ(m.meshes.size(), 1u);
  EXPECT_FALSE(m.meshes[0].hadNormals);
  for (const glm::vec3& n : m.meshes[0].mesh.normals) EXPECT_LT(glm::length(n - glm::vec3(0, 0, 1)), 1e-6f);
}

// The header allows counts up to 2^53; an element with no properties holds no data, so reading
// one is instant however many instances it declares (the fuzzer found the loop over them).
const std::string kPlyStartForSkip =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\n";

TEST(PlyImport, AnElementWithoutPropertiesIsSkippedAtOnce) {
  TempDir dir;
  writeBytes(dir / "e.ply",
             kPlyStartForSkip + "element junk 9007199254740992\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const ImportedModel m = loadModel(dir / "e.ply", {});
  ASSERT_EQ(m.meshes.size(), 1u);
  EXPECT_EQ(m.meshes[0].mesh.indices.size(), 3u);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_EQ(m.warnings[0], (dir / "e.ply").string() + ": element 'junk' (9007199254740992) is ignored");
}

struct BadFile {
  const char* name;
  std::string bytes;
  std::string message;  // after "<file>"
};

void PrintTo(const BadFile& b, std::ostream* os) { *os << b.name; }

class BadModelFiles : public testing::TestWithParam<BadFile> {};

TEST_P(BadModelFiles, NameTheFileAndWhereAndWhat) {
  const BadFile& c = GetParam();
  TempDir dir;
  writeBytes(dir / c.name, c.bytes);
  ImportOptions o;
  o.limits.maxBytes = 64u << 20;
  EXPECT_EQ(badInputMessage([&] { loadModel(dir / c.name, o); }), (dir / c.name).string() + c.message);
}

const std::string kPlyStart =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n";

INSTANTIATE_TEST_SUITE_P(
    Ply, BadModelFiles,
    testing::Values(
        BadFile{"notply.ply", "plx\n", ": not a PLY file (it must start with 'ply')"},
        BadFile{"format.ply", "ply\nformat utf8 1.0\nend_header\n",
                ":2: format 'utf8' is not ascii, binary_little_endian or binary_big_endian"},
        BadFile{"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float16 x\nend_header\n",
                ":4: unknown property type 'float16' (expected char, uchar, short, ushort, int, uint, float, double or "
                "int8 ... float64)"},
        BadFile{"noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
                ":3: element vertex needs properties x, y and z"},
        BadFile{
            "index.ply",
            kPlyStart +
                "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
            ": face 0: vertex index 7 is out of range (3 vertices)"},
        BadFile{"nan.ply", kPlyStart + "end_header\n0 0 0\n1 nan 0\n0 1 0\n",
                ":9: vertex 1 y is 'nan'; expected a finite number"},
        BadFile{"short.ply", kPlyStart + "end_header\n0 0 0\n1 0\n",
                ":9: expected vertex 1 z, got the end of the file"},
        BadFile{
            "huge.ply",
            "ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n",
            ":3: element 'vertex' declares 1099511627776 instances of at least 12 bytes, more than the file holds"},
        BadFile{
            "truncated.ply",
            "ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
            "\x03" +
                std::string(10, '\0'),
            ": face 0 vertex_indices: the file ends (truncated binary data)"},
        BadFile{
            "list.ply",
            "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list int int vertex_indices\nend_header\n" +
                bytesOf(std::int32_t(1 << 30)),
            ": face 0 vertex_indices: a list of 1073741824 entries is longer than the rest of the file"}),
    [](const testing::TestParamInfo<BadFile>& i) { return std::string(fs::path(i.param.name).stem()); });

// ---- OFF ---------------------------------------------------------------------------------

TEST(OffImport, ReadsPolygonsNormalsColoursAndTextureCoordinates) {
  // Vertex colours as the Geomview manual gives them: integers 0..255, or floats 0..1 where
  // a component has a decimal point (RGBA, or RGB with alpha 1); the face colour is ignored
  // where the vertices have colours.
  TempDir dir;
  writeBytes(dir / "a.off",
             "# a comment\nSTCNOFF\n7 2 0\n"
             "0 0 0  0 0 1  255 0 0 255  0 0\n1 0 0  0 0 1  0 51 102  1 0\n1 1 0  0 0 1  255 0 0 255  1 1\n"
             "0 1 0  0 0 1  255 0 0 255  0 1\n0 0 1  0 0 1  0.5 0.5 0.5 1  0 0.25\n"
             "1 0 1  0 0 1  0 0 0 .25  0.5 0 # colour and uv\n0 1 1  0 0 1  1.5 0.2 -1e-3  0 0\n"
             "4 0 1 2 3\n3 4 5 6  1 0 0\n");
  const ImportedModel m = loadModel(dir / "a.off", {});
  EXPECT_EQ(corners(m), kSquareAndTriangle);
  EXPECT_TRUE(m.meshes[0].hadNormals);
  EXPECT_EQ(m.meshes[0].mesh.uvs[4], glm::vec2(0.0f, 0.75f));
  const std::vector<glm::vec4> want = {{1, 0, 0, 1},          {0, 0.2f, 0.4f, 1}, {1, 0, 0, 1},   {1, 0, 0, 1},
                                       {0.5f, 0.5f, 0.5f, 1}, {0, 0, 0, 0.25f},   {1, 0.2f, 0, 1}};
  EXPECT_EQ(m.meshes[0].colors, want);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_EQ(m.warnings[0], (dir / "a.off").string() + ": face colours are ignored where the vertices have colours");
}

TEST(OffImport, FaceColoursBecomeVertexColoursSplitWhereFacesDiffer) {
  // Four triangles in z = 0 (no crease splits the vertices): two coloured ones share the
  // square's diagonal 0-2; a face without a colour is white, one with a colour-map index
  // too (warned). Each vertex is copied once per further colour around it.
  TempDir dir;
  writeBytes(dir / "f.off",
             "OFF\n5 4 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 0.5 0\n"
             "3 0 1 2  255 0 0\n3 0 2 3  0.0 0.5 1.0 0.25\n3 0 1 4\n3 1 4 2 7\n");
  const ImportedModel m = loadModel(dir / "f.off", {});
  const ImportedMesh& mesh = m.meshes[0];
  EXPECT_EQ(corners(m), (std::vector<glm::vec3>{{0, 0, 0},
                                                {1, 0, 0},
                                                {1, 1, 0},
                                                {0, 0, 0},
                                                {1, 1, 0},
                                                {0, 1, 0},
                                                {0, 0, 0},
                                                {1, 0, 0},
                                                {2, 0.5f, 0},
                                                {1, 0, 0},
                                                {2, 0.5f, 0},
                                                {1, 1, 0}}));
  ASSERT_EQ(mesh.colors.size(), mesh.mesh.positions.size());
  const glm::vec4 red(1, 0, 0, 1), blue(0, 0.5f, 1, 0.25f), white(1.0f);
  const std::vector<glm::vec4> perCorner = {red, red, red, blue, blue, blue, white, white, white, white, white, white};
  for (std::size_t k = 0; k < perCorner.size(); ++k)
    EXPECT_EQ(mesh.colors[mesh.mesh.indices[k]], perCorner[k]) << "corner " << k;
  // Vertices 0 and 2 appear in three colours, 1 in two: 5 + 5 copies.
  EXPECT_EQ(mesh.mesh.positions.size(), 10u);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_EQ(m.warnings[0],
            (dir / "f.off").string() + ": colour-map indices are ignored (Geomview's colour map is not read)");
}

TEST(OffImport, ModelNetsRunTogetherHeaderAndAHeaderlessFileRead) {
  TempDir dir;
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  writeBytes(dir / "modelnet.off", "OFF3 1 0\n" + body);
  writeBytes(dir / "bare.off", "3 1 0\n" + body);
  for (const char* name : {"modelnet.off", "bare.off"}) {
    const ImportedModel m = loadModel(dir / name, {});
    EXPECT_EQ(corners(m), (std::vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}})) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Off, BadModelFiles,
    testing::Values(
        BadFile{"bad.off", "OFX\n3 1 0\n",
                ":1: not an OFF file: expected a header such as OFF, COFF or NOFF, got 'OFX'"},
        BadFile{"four.off", "4OFF\n", ":1: '4OFF': 4D and nD OFF files are not supported"},
        BadFile{"binary.off", "OFF BINARY\n", ":1: binary OFF files are not supported"},
        BadFile{"index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
                ":6: face 0: vertex index 3 is out of range (3 vertices)"},
        BadFile{"negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
                ":6: a vertex index -1 is out of range (expected 0 to 4294967294)"},
        BadFile{"word.off", "OFF\n3 1 0\n0 0 0\n1 zero 0\n", ":4: expected a vertex coordinate (a number), got 'zero'"},
        BadFile{"huge.off", "OFF\n4000000000 1 0\n",
                ":2: 4000000000 vertices and 1 faces do not fit in a file of 19 bytes"},
        BadFile{"empty.off", "OFF\n0 0 0\n", ": the model has no triangles"},
        BadFile{"nocolour.off", "COFF\n3 1 0\n0 0 0\n", ":3: expected the vertex's colour (the header says C)"},
        BadFile{"twocolours.off", "COFF\n3 1 0\n0 0 0 1 0\n",
                ":3: expected a vertex colour of 3 or 4 components (or a colour-map index), got 2 numbers"},
        BadFile{"colourword.off", "COFF\n3 1 0\n0 0 0 0.5 red 0\n",
                ":3: expected a vertex colour component (a number), got 'red'"},
        BadFile{"colournan.off", "COFF\n3 1 0\n0 0 0 0.5 nan 0\n",
                ":3: a vertex colour component is 'nan'; expected a finite number"},
        BadFile{"facecolour.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 300 0 0\n",
                ":6: a face colour component 300 is out of range (expected 0 to 255)"},
        BadFile{"fivecolours.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 1 1 1 1\n",
                ":6: expected a face colour of 3 or 4 components (or a colour-map index), got 5 numbers"}),
    [](const testing::TestParamInfo<BadFile>& i) {
      return std::string("off_") + std::string(fs::path(i.param.name).stem());
    });

// ---- STL ---------------------------------------------------------------------------------

std::string stlAscii() {
  std::string s = "solid two\n";
  const auto& c = kSquareAndTriangle;
  for (std::size_t t = 0; t < c.size(); t += 3) {
    s += "  FACET NORMAL 0 0 0\n    outer loop\n";
    for (std::size_t k = 0; k < 3; ++k)
      s += "      vertex " + std::to_string(c[t + k].x) + " " + std::to_string(c[t + k].y) + " " +
           std::to_string(c[t + k].z) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid two\n";
}

std::string stlBinary() {
  std::string s = "solid: exporters write this in binary headers too";
  s.resize(80, ' ');
  s += bytesOf(std::uint32_t(kSquareAndTriangle.size() / 3));
  for (std::size_t t = 0; t < kSquareAndTriangle.size(); t += 3) {
    for (int i = 0; i < 3; ++i) s += bytesOf(0.0f);
    for (std::size_t k = 0; k < 3; ++k)
      for (int i = 0; i < 3; ++i) s += bytesOf(kSquareAndTriangle[t + k][i]);
    s += std::string(2, '\0');
  }
  return s;
}

TEST(StlImport, AsciiAndBinaryReadTheSameWeldedModel) {
  TempDir dir;
  writeBytes(dir / "a.stl", stlAscii());
  writeBytes(dir / "b.stl", stlBinary());
  for (const char* name : {"a.stl", "b.stl"}) {
    const ImportedModel m = loadModel(dir / name, {});
    ASSERT_EQ(m.meshes.size(), 1u) << name;
    EXPECT_EQ(corners(m), kSquareAndTriangle) << name;
    // The square's shared corners are welded: 4 + 3 distinct positions, no file normals.
    EXPECT_FALSE(m.meshes[0].hadNormals);
    EXPECT_TRUE(m.warnings.empty()) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Stl, BadModelFiles,
    testing::Values(
        BadFile{"tiny.stl", "abc",
                ": not an STL file: 3 bytes, too short for a binary STL header and not ASCII ('solid ...')"},
        BadFile{
            "truncated.stl", std::string(80, ' ') + bytesOf(std::uint32_t(1000000)) + std::string(50, '\0'),
            ": binary STL header says 1000000 triangles, which take 50000084 bytes, but the file has 134 (truncated?)"},
        BadFile{"keyword.stl", "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertx 1 0 0\n",
                ":5: expected 'vertex' or 'endloop', got 'vertx'"},
        BadFile{"inf.stl", "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 inf\n",
                ":4: a vertex coordinate is 'inf'; expected a finite number"},
        BadFile{"open.stl", "solid x\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\n",
                ":4: expected vertex or endloop, got the end of the file"},  // the last line
        BadFile{"nanbin.stl",
                std::string(80, ' ') + bytesOf(std::uint32_t(1)) + std::string(12, '\0') +
                    bytesOf(std::numeric_limits<float>::quiet_NaN()) + std::string(34, '\0'),
                ": triangle 0: vertex 0 is not finite"}),
    [](const testing::TestParamInfo<BadFile>& i) {
      return std::string("stl_") + std::string(fs::path(i.param.name).stem());
    });

TEST(PolygonFormats, TheTriangleLimitNamesTheFlag) {
  TempDir dir;
  writeBytes(dir / "b.stl", stlBinary());
  ImportOptions o;
  o.limits.maxTriangles = 2;
  const std::string msg = badInputMessage([&] { loadModel(dir / "b.stl", o); });
  EXPECT_NE(msg.find("--max-triangles"), std::string::npos) << msg;
}

}  // namespace
}  // namespace shadelab::import
