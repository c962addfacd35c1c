// The textures of KHR_materials_clearcoat (clearcoatTexture R, clearcoatRoughnessTexture G,
// clearcoatNormalTexture), KHR_materials_specular (specularTexture A, specularColorTexture
// RGB in sRGB) and KHR_materials_sheen (sheenColorTexture RGB in sRGB, sheenRoughnessTexture
// A), each on a glTF quad of our own whose texture differs between its left and
// right halves, loaded through the import layer and rendered on the GL backend, the CPU
// backend and its scalar reference path. Every covered pixel away from the seam matches the
// extensions' formulas written out in double precision (tests/support/shading_reference.h)
// with the factor times the texel of its half, at the point the pixel sees (a ray cast).
#include "support/render_support.h"
#include "support/shading_reference.h"

#include <shadelab/import/model_library.h>
#include <shadelab/scene/prepared_scene.h>

#include <stb/stb_image_write.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

namespace shadelab {
namespace {

namespace fs = std::filesystem;
using render::BackendKind;
using render::CpuIsa;
using Rgba8 = std::array<unsigned char, 4>;

constexpr int kTexels = 32;        // each image's side
constexpr double kSeamMargin = 2;  // texels either side of u = 0.5 left out (bilinear blends there)

// One image of the quad's material: kTexels square, `left` where u < 0.5, `right` elsewhere.
struct HalfImage {
  Rgba8 left, right;
};

// The quad [-1, 1]^2 in z = 0 facing +z, u = (x + 1) / 2, v = (1 - y) / 2, with the tangent
// (1, 0, 0, 1) given (so B = cross(N, T) w = +y), one material (`material`, JSON) whose
// textures[i] is images[i], each sampled LINEAR without mipmaps, clamped to the edge.
void writeQuad(const fs::path& dir, const std::string& material, const std::vector<HalfImage>& images) {
  const float positions[] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
  const float normals[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  const float tangents[] = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
  const float uvs[] = {0, 1, 1, 1, 1, 0, 0, 0};
  const std::uint16_t indices[] = {0, 1, 2, 0, 2, 3};
  std::ofstream bin(dir / "quad.bin", std::ios::binary);
  for (const auto& [data, size] :
       {std::pair{(const void*)positions, sizeof positions}, std::pair{(const void*)normals, sizeof normals},
        std::pair{(const void*)tangents, sizeof tangents}, std::pair{(const void*)uvs, sizeof uvs},
        std::pair{(const void*)indices, sizeof indices}})
    bin.write(static_cast<const char*>(data), std::streamsize(size));
  bin.close();
  std::string textures, imageList;
  for (std::size_t i = 0; i < images.size(); ++i) {
    std::vector<unsigned char> codes;
    for (int y = 0; y < kTexels; ++y)
      for (int x = 0; x < kTexels; ++x) {
        const Rgba8& c = x < kTexels / 2 ? images[i].left : images[i].right;
        codes.insert(codes.end(), c.begin(), c.end());
      }
    const std::string name = "map" + std::to_string(i) + ".png";
    ASSERT_NE(stbi_write_png((dir / name).c_str(), kTexels, kTexels, 4, codes.data(), kTexels * 4), 0);
    textures += std::string(i ? ", " : "") + R"({"source": )" + std::to_string(i) + R"(, "sampler": 0})";
    imageList += std::string(i ? ", " : "") + R"({"uri": ")" + name + R"("})";
  }
  test::writeTextFile(
      dir / "quad.gltf",
      R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "extensionsUsed": ["KHR_materials_clearcoat", "KHR_materials_specular", "KHR_materials_sheen"],
  "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TANGENT": 2, "TEXCOORD_0": 3},
                              "indices": 4, "material": 0}]}],
  "buffers": [{"uri": "quad.bin", "byteLength": 204}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 192}, {"buffer": 0, "byteOffset": 192, "byteLength": 12}],
  "accessors": [
    {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]},
    {"bufferView": 0, "byteOffset": 48, "componentType": 5126, "count": 4, "type": "VEC3"},
    {"bufferView": 0, "byteOffset": 96, "componentType": 5126, "count": 4, "type": "VEC4"},
    {"bufferView": 0, "byteOffset": 160, "componentType": 5126, "count": 4, "type": "VEC2"},
    {"bufferView": 1, "byteOffset": 0, "componentType": 5123, "count": 6, "type": "SCALAR"}],
  "samplers": [{"magFilter": 9729, "minFilter": 9729, "wrapS": 33071, "wrapT": 33071}],
  "materials": [)" +
          material + "]" +
          (images.empty() ? std::string() : R"(, "textures": [)" + textures + R"(], "images": [)" + imageList + "]") +
          "}");
}

// The quad seen orthographically from +z (v = +z), lit by two white point lights without
// falloff, one over each half, so that each half has its own highlight.
scene::Scene quadScene(const fs::path& file) {
  scene::Scene s;
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {0.0f, 0.0f, 5.0f};
  s.camera.height = 2.4f;
  scene::Light left, right;
  left.position = {-0.5f, 0.2f, 1.2f};
  right.position = {0.5f, -0.2f, 1.2f};
  s.lights = {left, right};
  scene::Object o;
  o.mesh = scene::FileMeshSpec{file};
  s.objects = {o};
  s.render.width = s.render.height = 64;
  s.render.shading = scene::Shading::Phong;
  s.render.encoding = Encoding::Linear;
  return s;
}

// What a pixel sees on the quad: the point, the texel's half, the light directions.
struct QuadPoint {
  glm::dvec3 p;
  bool left;
  std::vector<glm::dvec3> l;  // unit, toward each light
};

struct Case {
  BackendKind backend;
  CpuIsa isa;
  const char* name;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class LayerTextures : public testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    if (GetParam().backend == BackendKind::Gl && test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  }

  // Loads quad.gltf from `dir`, renders it, and compares every covered pixel away from the
  // seam with expected(point) (linear radiance) within 2e-3 + 2e-3 |expected|; returns the
  // prepared scene (to check its bindings) and how many pixels were compared.
  int compare(const fs::path& dir, const std::function<glm::dvec3(const QuadPoint&)>& expected,
              scene::PreparedScene* prepared = nullptr) {
    import::ModelLibrary library;
    const scene::PreparedScene p = library.prepare(quadScene(dir / "quad.gltf"));
    if (prepared) *prepared = p;
    render::RenderOptions o;
    o.backend = GetParam().backend;
    o.isa = GetParam().isa;
    const Image img = test::sharedRenderer().render(p, o).image;
    const std::vector<std::optional<test::SurfaceHit>> hits =
        test::surfaceSeenByEachPixel(p, render::cpu::Bvh::fromScene(p));
    int compared = 0, failures = 0;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) {
        const auto& hit = hits[std::size_t(y) * std::size_t(img.width()) + std::size_t(x)];
        if (!hit) continue;
        QuadPoint q;
        q.p = glm::dvec3(hit->point);
        const double u = (q.p.x + 1.0) / 2.0;
        if (std::abs(u - 0.5) * kTexels < kSeamMargin) continue;
        q.left = u < 0.5;
        for (const scene::Light& light : p.lights) q.l.push_back(glm::normalize(glm::dvec3(light.position) - q.p));
        const glm::dvec3 want = expected(q);
        for (int k = 0; k < 3; ++k)
          if (std::abs(img.at(x, y)[k] - want[k]) > 2e-3 + 2e-3 * std::abs(want[k]) && ++failures <= 10)
            ADD_FAILURE() << GetParam().name << " pixel " << x << "," << y << " (" << (q.left ? "left" : "right")
                          << ") channel " << k << ": " << img.at(x, y)[k] << ", expected " << want[k];
        ++compared;
      }
    EXPECT_EQ(failures, 0) << GetParam().name;
    EXPECT_GT(compared, 2000) << GetParam().name;  // ~53 x 53 pixels less the seam's band
    return compared;
  }

  // compare() with the coated base about the quad's normal, the coat's parameters per point.
  scene::PreparedScene compareCoated(const fs::path& dir, const std::function<test::Clearcoat(const QuadPoint&)>& coat);
};

const glm::dvec3 kN(0.0, 0.0, 1.0), kT(1.0, 0.0, 0.0), kB(0.0, 1.0, 0.0), kV(0.0, 0.0, 1.0);
const glm::dvec3 kBase(0.5, 0.3, 0.2);
constexpr const char* kBaseJson =
    R"("pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.3, 0.2, 1], "metallicFactor": 0, "roughnessFactor": 0.6})";

// The coated material summed over the lights: base about n, the coat about nc.
glm::dvec3 coatedTimesCosine(const QuadPoint& q, const test::Clearcoat& coat, glm::dvec3 n, glm::dvec3 nc) {
  glm::dvec3 c(0.0);
  for (const glm::dvec3& l : q.l) {
    const glm::dvec3 base = test::gltfMetallicRoughnessBrdf(kBase, 0.0, 0.6, n, l, kV) * std::max(glm::dot(n, l), 0.0);
    c += test::clearcoatedTimesCosine(base, coat, nc, l, kV);
  }
  return c;
}

// A tangent-space normal map's texel decoded as the glTF 2.0 specification (3.9.3) gives it:
// normalize(T (2t - 1).x s + B (2t - 1).y s + N (2t - 1).z) in the quad's frame.
glm::dvec3 mappedNormal(const Rgba8& texel, double scale) {
  const auto d = [&](int k) { return 2.0 * texel[std::size_t(k)] / 255.0 - 1.0; };
  return glm::normalize(kT * (d(0) * scale) + kB * (d(1) * scale) + kN * d(2));
}

// IEC 61966-2-1's sRGB decoding of an 8-bit code.
double srgbToLinear(unsigned char code) {
  const double c = code / 255.0;
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
// A colour texel's RGB, sRGB-decoded.
glm::dvec3 srgbTexelColor(const Rgba8& t) { return {srgbToLinear(t[0]), srgbToLinear(t[1]), srgbToLinear(t[2])}; }

// The quad of the core base material with KHR_materials_clearcoat's members `coat` (JSON).
void writeCoatedQuad(const fs::path& dir, const std::string& coat, const std::vector<HalfImage>& images) {
  writeQuad(dir, std::string("{") + kBaseJson + R"(, "extensions": {"KHR_materials_clearcoat": {)" + coat + "}}}",
            images);
}

scene::PreparedScene LayerTextures::compareCoated(const fs::path& dir,
                                                  const std::function<test::Clearcoat(const QuadPoint&)>& coat) {
  scene::PreparedScene p;
  compare(
      dir, [&](const QuadPoint& q) { return coatedTimesCosine(q, coat(q), kN, kN); }, &p);
  return p;
}

TEST_P(LayerTextures, ClearcoatTextureCoatsTheHalfItCovers) {
  // clearcoat = 0.8 x R: the left half coated, the right half bare (its G and B, the other
  // textures' channels, would coat it if read).
  test::TempDir dir;
  writeCoatedQuad(dir.path(),
                  R"("clearcoatFactor": 0.8, "clearcoatRoughnessFactor": 0.3, "clearcoatTexture": {"index": 0})",
                  {HalfImage{{255, 0, 0, 255}, {0, 255, 255, 255}}});
  const scene::PreparedScene p = compareCoated(dir.path(), [](const QuadPoint& q) {
    return test::Clearcoat{q.left ? 0.8 : 0.0, 0.3};
  });
  ASSERT_TRUE(p.items[0].textures && p.items[0].textures->clearcoat) << "the loader bound clearcoatTexture";
  // The halves equal the quad rendered with the factors 0.8 and 0 and no texture.
  for (const double factor : {0.8, 0.0}) {
    test::TempDir flat;
    writeCoatedQuad(flat.path(),
                    R"("clearcoatFactor": )" + std::to_string(factor) + R"(, "clearcoatRoughnessFactor": 0.3)", {});
    compareCoated(flat.path(), [&](const QuadPoint&) { return test::Clearcoat{factor, 0.3}; });
  }
}

TEST_P(LayerTextures, ClearcoatRoughnessTextureScalesTheCoatsRoughness) {
  // clearcoatRoughness = 0.6 x G: 0.6 on the left, 0.6 x 85/255 = 0.2 on the right (R is 0:
  // read as the coat roughness, it would leave a mirror).
  test::TempDir dir;
  writeCoatedQuad(dir.path(),
                  R"("clearcoatFactor": 1, "clearcoatRoughnessFactor": 0.6, "clearcoatRoughnessTexture": {"index": 0})",
                  {HalfImage{{0, 255, 0, 255}, {0, 85, 0, 255}}});
  const scene::PreparedScene p = compareCoated(dir.path(), [](const QuadPoint& q) {
    return test::Clearcoat{1.0, q.left ? 0.6 : 0.6 * 85.0 / 255.0};
  });
  ASSERT_TRUE(p.items[0].textures && p.items[0].textures->clearcoatRoughness);
}

TEST_P(LayerTextures, ClearcoatNormalTextureTurnsTheCoatAlone) {
  // The base has a normal map tilting it toward -t everywhere; the coat has its own, tilted
  // toward +b (scale 0.7) on the left and flat on the right. The base's lobes follow the
  // base's map, the coat's follow the coat's, and where the coat's map is flat the coat keeps
  // the interpolated normal: the base's map never applies to the coat.
  const Rgba8 baseTilt{64, 128, 240, 255}, coatTilt{128, 200, 230, 255}, flat{128, 128, 255, 255};
  test::TempDir dir;
  writeQuad(dir.path(), std::string("{") + kBaseJson + R"(, "normalTexture": {"index": 0},
              "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1, "clearcoatRoughnessFactor": 0.25,
              "clearcoatNormalTexture": {"index": 1, "scale": 0.7}}}})",
            {HalfImage{baseTilt, baseTilt}, HalfImage{coatTilt, flat}});
  scene::PreparedScene p;
  compare(
      dir.path(),
      [&](const QuadPoint& q) {
        const glm::dvec3 n = mappedNormal(baseTilt, 1.0);
        const glm::dvec3 nc = mappedNormal(q.left ? coatTilt : flat, 0.7);
        return coatedTimesCosine(q, test::Clearcoat{1.0, 0.25}, n, nc);
      },
      &p);
  ASSERT_TRUE(p.items[0].textures && p.items[0].textures->clearcoatNormal);
  EXPECT_FLOAT_EQ(p.items[0].textures->clearcoatNormal->scale, 0.7f);
}

TEST_P(LayerTextures, SpecularTextureZeroRemovesTheDielectricHighlight) {
  // KHR_materials_specular's weight = 1 x A: 1 on the left, 0 on the right, where the
  // dielectric is its diffuse lobe alone; the base is 40% metal, whose lobe stays (its RGB,
  // 255, would leave the highlight if read instead of A).
  test::TempDir dir;
  writeQuad(dir.path(), R"({"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.3, 0.2, 1], "metallicFactor": 0.4,
              "roughnessFactor": 0.35}, "extensions": {"KHR_materials_specular": {"specularTexture": {"index": 0}}}})",
            {HalfImage{{255, 255, 255, 255}, {255, 255, 255, 0}}});
  scene::PreparedScene p;
  compare(
      dir.path(),
      [](const QuadPoint& q) {
        glm::dvec3 c(0.0);
        for (const glm::dvec3& l : q.l)
          c += test::gltfSpecularBrdf(kBase, 0.4, 0.35, 0.04, glm::dvec3(1.0), q.left ? 1.0 : 0.0, kN, l, kV) *
               std::max(glm::dot(kN, l), 0.0);
        return c;
      },
      &p);
  ASSERT_TRUE(p.items[0].textures && p.items[0].textures->specular);
}

TEST_P(LayerTextures, SpecularColorTextureTintsTheDielectricF0) {
  // f0_color = specularColorFactor x the sRGB-decoded texel, with KHR_materials_ior 1.8 and a
  // specularFactor of 0.8 (no specularTexture: its A counts as 1).
  const Rgba8 warm{255, 128, 64, 255}, cold{64, 200, 255, 255};
  const glm::dvec3 factor(1.0, 0.8, 1.5);
  test::TempDir dir;
  writeQuad(dir.path(), R"({"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.3, 0.2, 1], "metallicFactor": 0,
              "roughnessFactor": 0.35}, "extensions": {"KHR_materials_ior": {"ior": 1.8},
              "KHR_materials_specular": {"specularFactor": 0.8, "specularColorFactor": [1, 0.8, 1.5],
              "specularColorTexture": {"index": 0}}}})",
            {HalfImage{warm, cold}});
  scene::PreparedScene p;
  compare(
      dir.path(),
      [&](const QuadPoint& q) {
        const glm::dvec3 f0Color = factor * srgbTexelColor(q.left ? warm : cold);
        glm::dvec3 c(0.0);
        for (const glm::dvec3& l : q.l)
          c += test::gltfSpecularBrdf(kBase, 0.0, 0.35, test::iorF0(1.8), f0Color, 0.8, kN, l, kV) *
               std::max(glm::dot(kN, l), 0.0);
        return c;
      },
      &p);
  ASSERT_TRUE(p.items[0].textures && p.items[0].textures->specularColor);
}

// E(n.l) of the sheen lobe at `roughness` (shading_reference.h's independent quadrature),
// linearly interpolated between 65 converged nodes in n.l: exact enough (the lobe's albedo is
// smooth where the lights are, n.l > 0.5) and cheap enough for every pixel.
class SheenAlbedoCurve {
 public:
  explicit SheenAlbedoCurve(double roughness) {
    for (int i = 0; i <= kIntervals; ++i)
      m_nodes[std::size_t(i)] = test::sheenDirectionalAlbedo(std::max(double(i) / kIntervals, 1e-4), roughness, 150);
  }
  double operator()(double NoL) const {
    const double x = std::clamp(NoL, 0.0, 1.0) * kIntervals;
    const int i = std::min(int(x), kIntervals - 1);
    return m_nodes[std::size_t(i)] + (m_nodes[std::size_t(i) + 1] - m_nodes[std::size_t(i)]) * (x - i);
  }

 private:
  static constexpr int kIntervals = 64;
  std::array<double, kIntervals + 1> m_nodes{};
};

// The sheened core base material (kBaseJson) summed over the lights, the sheen's colour and
// roughness per point; albedo: E of that point's roughness.
glm::dvec3 sheenedTimesCosine(const QuadPoint& q, const test::Sheen& sheen, const SheenAlbedoCurve& albedo) {
  glm::dvec3 c(0.0);
  for (const glm::dvec3& l : q.l) {
    const glm::dvec3 base =
        test::gltfMetallicRoughnessBrdf(kBase, 0.0, 0.6, kN, l, kV) * std::max(glm::dot(kN, l), 0.0);
    c += test::sheenLayeredTimesCosine(base, sheen, kN, l, kV, albedo(glm::dot(kN, kV)), albedo(glm::dot(kN, l)));
  }
  return c;
}

TEST_P(LayerTextures, SheenColorTextureTintsTheSheen) {
  // sheenColor = sheenColorFactor x the sRGB-decoded texel's RGB, at sheen roughness 0.9: the
  // sheen itself and the base's albedo scaling 1 - max3(sheenColor) E follow each half (the
  // texel's A, 0.25, is the roughness map's channel, not this one's).
  const Rgba8 warm{255, 128, 64, 64}, cold{40, 200, 255, 64};
  const glm::dvec3 factor(1.0, 0.8, 0.6);
  test::TempDir dir;
  writeQuad(dir.path(), std::string("{") + kBaseJson + R"(, "extensions": {"KHR_materials_sheen": {
              "sheenColorFactor": [1, 0.8, 0.6], "sheenRoughnessFactor": 0.9, "sheenColorTexture": {"index": 0}}}})",
            {HalfImage{warm, cold}});
  const SheenAlbedoCurve albedo(0.9);
  scene::PreparedScene p;
  compare(
      dir.path(),
      [&](const QuadPoint& q) {
        return sheenedTimesCosine(q, test::Sheen{factor * srgbTexelColor(q.left ? warm : cold), 0.9}, albedo);
      },
      &p);
  ASSERT_TRUE(p.items[0].textures && p.items[0].textures->sheenColor) << "the loader bound sheenColorTexture";
}

TEST_P(LayerTextures, SheenRoughnessTextureScalesTheSheensRoughness) {
  // sheenRoughness = sheenRoughnessFactor x A: 1 on the left, 77/255 = 0.3 on the right (the
  // texel's RGB is 0: read instead of A, both halves would take the 0.07 floor).
  test::TempDir dir;
  writeQuad(dir.path(), std::string("{") + kBaseJson + R"(, "extensions": {"KHR_materials_sheen": {
              "sheenColorFactor": [0.9, 0.9, 0.9], "sheenRoughnessFactor": 1, "sheenRoughnessTexture": {"index": 0}}}})",
            {HalfImage{{0, 0, 0, 255}, {0, 0, 0, 77}}});
  const double rightRoughness = 77.0 / 255.0;
  const SheenAlbedoCurve leftAlbedo(1.0), rightAlbedo(rightRoughness);
  scene::PreparedScene p;
  compare(
      dir.path(),
      [&](const QuadPoint& q) {
        return q.left ? sheenedTimesCosine(q, test::Sheen{glm::dvec3(0.9), 1.0}, leftAlbedo)
                      : sheenedTimesCosine(q, test::Sheen{glm::dvec3(0.9), rightRoughness}, rightAlbedo);
      },
      &p);
  ASSERT_TRUE(p.items[0].textures && p.items[0].textures->sheenRoughness) << "the loader bound sheenRoughnessTexture";
}

INSTANTIATE_TEST_SUITE_P(EveryPath, LayerTextures,
                         testing::Values(Case{BackendKind::Gl, CpuIsa::Auto, "gl"},
                                         Case{BackendKind::Cpu, CpuIsa::Auto, "cpu"},
                                         Case{BackendKind::Cpu, CpuIsa::Scalar, "cpu_reference"}),
                         [](const testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace shadelab
