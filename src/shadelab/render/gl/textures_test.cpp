// Material textures on the OpenGL backend (llvmpipe), small images asserted against the
// decoded texels, the CPU samplers (core/texture.h) at the shared level of detail
// (shaders/shading/texture.glsl), and analytic normal-mapped Lambert shading; then glTF
// files written here, rendered through the `shadelab` command. Every test needs an EGL
// context: without one it fails, unless SHADELAB_SKIP_GL=1 opts out.
#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/core/color.h>
#include <shadelab/core/image_io.h>
#include <shadelab/core/texture.h>
#include <shadelab/render/gl/gl_renderer.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/shading/texture.h>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace shadelab {
namespace {

#define SKIP_WITHOUT_GL_OPT_OUT() \
  if (test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1"

using test::textureOf;

Image renderGl(const scene::PreparedScene& s) { return test::sharedRenderer().render(s).image; }

scene::Light ambientLight(float intensity) {
  scene::Light l;
  l.type = shading::LIGHT_AMBIENT;
  l.intensity = intensity;
  return l;
}

scene::Light directionalLight(glm::vec3 travel) {
  scene::Light l;
  l.type = shading::LIGHT_DIRECTIONAL;
  l.direction = glm::normalize(travel);
  return l;
}

// The 2x2 plane primitive (y = 0, facing +y, u = 0.5 + x / 2, v = 0.5 - z / 2) seen from
// above by an orthographic camera that frames it exactly: pixel (x, r) of a size x size
// image sees u = (x + 0.5) / size, v = 1 - (r + 0.5) / size.
scene::Scene planeFromAbove(int size, const scene::Material& material, std::vector<scene::Light> lights) {
  scene::Scene s;
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {0.0f, 5.0f, 0.0f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.up = {0.0f, 0.0f, -1.0f};
  s.camera.height = 2.0f;
  s.lights = std::move(lights);
  s.materials["m"] = material;
  scene::Object o;
  scene::PrimitiveSpec p;
  p.primitive = "plane";
  p.size = 2.0f;
  o.mesh = p;
  o.material = "m";
  s.objects = {o};
  s.render.width = size;
  s.render.height = size;
  s.render.cull = scene::CullMode::None;
  return s;
}

// A material whose colour under an ambient light of radiance 1 is its base colour texel:
// lambert reflects `ambient` of ambient light, and the texture multiplies it.
scene::Material unlitWhite() {
  scene::Material m;
  m.model = shading::MODEL_LAMBERT;
  m.ambient = glm::vec3(1.0f);
  m.diffuse = glm::vec3(0.0f);
  return m;
}

std::shared_ptr<scene::MaterialTextures> withBaseColor(std::shared_ptr<const Texture> t, Wrap wrap = Wrap::Repeat,
                                                       glm::mat3 uvTransform = glm::mat3(1.0f)) {
  auto m = std::make_shared<scene::MaterialTextures>();
  scene::TextureBinding b;
  b.texture = std::move(t);
  b.wrapS = b.wrapT = wrap;
  b.uvTransform = uvTransform;
  m->baseColor = b;
  return m;
}

// An 8-bit RGBA PNG with exactly these codes (row 0 first), written with stb_image_write.
void writeCodesPng(const std::filesystem::path& p, int w, int h, const std::vector<unsigned char>& rgba) {
  ASSERT_EQ(rgba.size(), std::size_t(w) * std::size_t(h) * 4u);
  ASSERT_NE(stbi_write_png(p.c_str(), w, h, 4, rgba.data(), w * 4), 0) << p;
}

// Reads an 8-bit PNG with stb_image and decodes its colour as sRGB (alpha stays linear):
// the steps of import::decodeTexture for a colour texture.
MipLevel readSrgbPng(const std::filesystem::path& p) {
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(p.c_str(), &w, &h, &n, 4);
  MipLevel l;
  if (!px) return l;
  l.width = w;
  l.height = h;
  for (int i = 0; i < w * h; ++i)
    l.texels.push_back(glm::vec4(srgbDecode(float(px[4 * i]) / 255.0f), srgbDecode(float(px[4 * i + 1]) / 255.0f),
                                 srgbDecode(float(px[4 * i + 2]) / 255.0f), float(px[4 * i + 3]) / 255.0f));
  stbi_image_free(px);
  return l;
}

float maxAbs(glm::vec3 a, glm::vec3 b) {
  const glm::vec3 d = glm::abs(a - b);
  return std::max({d.x, d.y, d.z});
}

TEST(GlTextures, SharedLodFormulaIsGlIsotropicRho) {
  // 256 texels, one pixel steps 1/64 of the texture along x: 4 texels per pixel, lod 2.
  EXPECT_FLOAT_EQ(shading::textureLodFromDerivatives({1.0f / 64.0f, 0.0f}, {0.0f, 1.0f / 256.0f}, {256.0f, 256.0f}),
                  2.0f);
  // rho is the longer of the two footprint axes (GL 3.3 eq. 3.19), each a Euclidean length.
  EXPECT_NEAR(shading::textureLodFromDerivatives({0.0f, 0.0f}, {3.0f / 64.0f, 4.0f / 64.0f}, {64.0f, 64.0f}),
              std::log2(5.0f), 1e-6f);
  // No footprint: far below 0 (magnification), finite.
  const float none = shading::textureLodFromDerivatives({0.0f, 0.0f}, {0.0f, 0.0f}, {64.0f, 64.0f});
  EXPECT_TRUE(std::isfinite(none));
  EXPECT_LT(none, -40.0f);
}

TEST(GlTextures, PerspectiveUvDerivativeIsTheQuotientRule) {
  // uv(x) = q(x) / r(x) with q, r affine: compare with a central difference.
  const glm::vec2 q0(0.3f, -0.2f), dq(0.01f, 0.004f);
  const float r0 = 0.5f, dr = -0.003f;
  auto uvAt = [&](double x) {
    return glm::dvec2((q0.x + dq.x * x) / (r0 + dr * x), (q0.y + dq.y * x) / (r0 + dr * x));
  };
  const glm::dvec2 numeric = (uvAt(1e-3) - uvAt(-1e-3)) / 2e-3;
  const glm::vec2 exact = shading::perspectiveUvDerivative(q0 / r0, r0, dq, dr);
  EXPECT_NEAR(exact.x, numeric.x, 1e-6);
  EXPECT_NEAR(exact.y, numeric.y, 1e-6);
  // The transform's linear part only: an offset does not change a derivative.
  EXPECT_EQ(shading::transformUvDerivative({2.0f, 0.0f, 5.0f}, {0.0f, 3.0f, 7.0f}, {1.0f, 1.0f}),
            glm::vec2(2.0f, 3.0f));
  EXPECT_EQ(shading::transformUv({2.0f, 0.0f, 5.0f}, {0.0f, 3.0f, 7.0f}, {1.0f, 1.0f}), glm::vec2(7.0f, 10.0f));
}

TEST(GlTextures, TexelCentresShowTheDecodedLinearTexels) {
  SKIP_WITHOUT_GL_OPT_OUT();
  // An 8x8 sRGB checker of two colours and a marked corner texel, 5 pixels per texel: pixel
  // 5 i + 2 sees texel i's centre exactly.
  test::TempDir dir;
  std::vector<unsigned char> codes;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const bool odd = (x + y) % 2 == 1;
      const bool corner = x == 7 && y == 0;
      const unsigned char c[4] = {corner ? (unsigned char)255
                                  : odd  ? (unsigned char)200
                                         : (unsigned char)30,
                                  (unsigned char)(odd ? 64 : 170), (unsigned char)(corner ? 0 : 128), 255};
      codes.insert(codes.end(), c, c + 4);
    }
  writeCodesPng(dir / "checker.png", 8, 8, codes);
  const MipLevel decoded = readSrgbPng(dir / "checker.png");
  ASSERT_EQ(decoded.width, 8);
  const std::pair<scene::Shading, scene::Interpolation> variants[] = {
      {scene::Shading::Phong, scene::Interpolation::Perspective},
      {scene::Shading::Phong, scene::Interpolation::Screen},
      {scene::Shading::Gouraud, scene::Interpolation::Perspective},
      {scene::Shading::Flat, scene::Interpolation::Perspective}};
  for (const auto& [shading, interpolation] : variants) {
    scene::Scene s = planeFromAbove(40, unlitWhite(), {ambientLight(1.0f)});
    s.render.shading = shading;
    s.render.interpolation = interpolation;
    scene::PreparedScene p = scene::prepareScene(s);
    p.items[0].textures = withBaseColor(textureOf(decoded), Wrap::ClampToEdge);
    const Image img = renderGl(p);
    float worst = 0.0f;
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) {
        // v = 1 - (r + 0.5) / 40 = (j + 0.5) / 8  <=>  r = 37 - 5 j.
        const glm::vec3 got = img.rgb(5 * i + 2, 37 - 5 * j);
        const glm::vec3 want = glm::vec3(decoded.at(i, j));
        worst = std::max(worst, maxAbs(got, want));
      }
    // The exact texel up to float rounding of the interpolated UV (a weight of ~1e-6).
    EXPECT_LT(worst, 1e-4f) << scene::toString(shading);
    // The corner texel (7, 0) is in the image's first row, v = 0: here at the bottom right
    // (the camera's up is -z, along which v grows).
    EXPECT_NEAR(img.rgb(37, 37).x, 1.0f, 1e-4f);
    EXPECT_NEAR(img.rgb(37, 37).z, 0.0f, 1e-4f);
    // sRGB code 128 decodes to 0.2158, not 128/255 = 0.502.
    EXPECT_NEAR(img.rgb(2, 37).z, 0.21586f, 1e-4f);
  }
}

// The ray through pixel (x, y)'s point (row 0 at the top) on the plane y = 0.
glm::dvec3 planeHit(const scene::PreparedScene& p, double x, double y) {
  const glm::dmat4 worldFromClip = glm::inverse(glm::dmat4(p.clipFromWorld));
  const double nx = x / p.render.width * 2.0 - 1.0, ny = 1.0 - y / p.render.height * 2.0;
  glm::dvec4 a = worldFromClip * glm::dvec4(nx, ny, -1.0, 1.0);
  glm::dvec4 b = worldFromClip * glm::dvec4(nx, ny, 1.0, 1.0);
  const glm::dvec3 o = glm::dvec3(a) / a.w, e = glm::dvec3(b) / b.w;
  const double t = o.y / (o.y - e.y);
  return o + t * (e - o);
}

TEST(GlTextures, MinifiedCheckerAtAGrazingAngleFiltersLikeTheCpuSampler) {
  SKIP_WITHOUT_GL_OPT_OUT();
  // A 64x64 checker of 4x4-texel squares, repeated 4 times across a 20 x 20 plane seen at a
  // grazing angle: levels 0-2 still show it, level 3 on is its mean, 0.5; far away many
  // texels fall in a pixel and the mip chain averages them.
  MipLevel checker;
  checker.width = checker.height = 64;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      checker.texels.push_back(glm::vec4(glm::vec3((x / 4 + y / 4) % 2 ? 1.0f : 0.0f), 1.0f));
  const std::shared_ptr<const Texture> tex = textureOf(checker);
  const glm::mat3 scale4(4.0f, 0.0f, 0.0f, 0.0f, 4.0f, 0.0f, 0.0f, 0.0f, 1.0f);

  scene::Scene s;
  s.camera.position = {0.0f, 0.8f, 10.5f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.fovY = 40.0f;
  s.lights = {ambientLight(1.0f)};
  s.materials["m"] = unlitWhite();
  scene::Object o;
  scene::PrimitiveSpec plane;
  plane.primitive = "plane";
  plane.size = 20.0f;
  o.mesh = plane;
  o.material = "m";
  s.objects = {o};
  s.render.width = 96;
  s.render.height = 64;
  scene::PreparedScene p = scene::prepareScene(s);
  p.items[0].textures = withBaseColor(tex, Wrap::Repeat, scale4);
  const Image img = renderGl(p);

  // The CPU's value at a pixel centre: the exact UV there (ray cast), its derivatives along
  // window x and y (central differences of the ray cast; window y runs up), the shared lod.
  auto uvAt = [&](double x, double y) {
    const glm::dvec3 h = planeHit(p, x, y);
    return glm::dvec2(0.5 + h.x / 20.0, 0.5 - h.z / 20.0);
  };
  int compared = 0, within = 0, far = 0, farNearMean = 0;
  double sumAbs = 0.0;
  float worst = 0.0f, lodMax = 0.0f;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 96; ++x) {
      if (img.at(x, y).w < 1.0f) continue;
      const double cx = x + 0.5, cy = y + 0.5;
      const glm::dvec2 uv = uvAt(cx, cy);
      const glm::vec2 ddx = glm::vec2((uvAt(cx + 1e-3, cy) - uvAt(cx - 1e-3, cy)) / 2e-3);
      const glm::vec2 ddy = glm::vec2((uvAt(cx, cy - 1e-3) - uvAt(cx, cy + 1e-3)) / 2e-3);
      const float lod = shading::textureLodFromDerivatives(4.0f * ddx, 4.0f * ddy, {64.0f, 64.0f});
      const glm::vec4 want = sampleTrilinear(*tex, 4.0f * glm::vec2(uv), lod, Wrap::Repeat, Wrap::Repeat);
      const float got = img.at(x, y).x, err = std::abs(got - want.x);
      worst = std::max(worst, err);
      sumAbs += err;
      ++compared;
      if (err <= 2.0f / 255.0f) ++within;
      lodMax = std::max(lodMax, lod);
      if (lod > 3.5f) {
        ++far;
        if (std::abs(got - 0.5f) < 0.02f) ++farNearMean;
      }
    }
  ASSERT_GT(compared, 1500);
  ASSERT_GT(far, 100);
  EXPECT_GT(lodMax, 5.0f);
  // The cross-backend tolerance: mean |GL - CPU| <= 0.5/255, 99.5% of pixels within 2/255.
  EXPECT_LE(sumAbs / compared, 0.5 / 255.0);
  EXPECT_GE(double(within) / compared, 0.995);
  // Beyond lod 3.5 the checker is grey, its mean: no aliasing (level 0 would give 0 or 1).
  EXPECT_EQ(farNearMean, far);
  std::printf(
      "[ measured ] %d pixels: |GL - CPU trilinear| mean %.2e, max %.2e (%.3f/255), %.2f%% within 2/255; "
      "lod up to %.2f\n",
      compared, sumAbs / compared, double(worst), double(worst) * 255.0, 100.0 * within / compared, double(lodMax));
}

TEST(GlTextures, NormalMapTiltsTheShadingNormalInTangentSpace) {
  SKIP_WITHOUT_GL_OPT_OUT();
  scene::Material lambert;
  lambert.model = shading::MODEL_LAMBERT;
  lambert.diffuse = glm::vec3(0.8f);
  lambert.ambient = glm::vec3(0.0f);
  // Plane: n = +y, t = +x, bitangent cross(n, t) = -z (the direction of increasing v).
  // Tangent-space (sx, sy, c) is world (sx, c, -sy).
  const float s = 0.5f, c = std::sqrt(0.75f);
  struct Case {
    glm::vec3 towardLight;
    const char* name;
    bool fromX;
  };
  for (const Case& k :
       {Case{{1.0f, 1.0f, 0.0f}, "light from +x", true}, Case{{0.0f, 1.0f, -1.0f}, "light from -z", false}}) {
    const glm::vec3 l = glm::normalize(k.towardLight);
    scene::Scene sc = planeFromAbove(32, lambert, {directionalLight(-l)});
    scene::PreparedScene p = scene::prepareScene(sc);
    auto t = std::make_shared<scene::MaterialTextures>();
    scene::TextureBinding b;
    b.texture = textureOf(test::quadrantNormalMap(), false);  // level 0 only
    t->normal = b;
    p.items[0].textures = t;
    const Image img = renderGl(p);
    // Quadrant centres. Texture row y < 8 is v < 0.5: the image's lower half (v up).
    const glm::vec3 normals[4] = {{s, c, 0.0f}, {-s, c, 0.0f}, {0.0f, c, -s}, {0.0f, c, s}};
    const glm::ivec2 pixels[4] = {{8, 24}, {8, 8}, {24, 24}, {24, 8}};
    float lit[4];
    for (int q = 0; q < 4; ++q) {
      const float want = 0.8f * std::max(glm::dot(normals[q], l), 0.0f);
      lit[q] = img.at(pixels[q].x, pixels[q].y).x;
      EXPECT_NEAR(lit[q], want, 1e-3f) << k.name << ", quadrant " << q;
    }
    // The flat plane would give 0.8 / sqrt(2) everywhere; the bumps facing the light are brighter.
    if (k.fromX) {
      EXPECT_GT(lit[0], 0.8f / std::sqrt(2.0f) + 0.1f);
      EXPECT_LT(lit[1], 0.8f / std::sqrt(2.0f) - 0.1f);
    } else {
      EXPECT_GT(lit[2], lit[3] + 0.2f);
    }
  }
}

// ---- glTF through the command --------------------------------------------------------

// Two quads in z = 0 facing +z, left (x in [-1, 0]) and right ([0, 1]), as two primitives,
// with constant UVs at the centres of a 2x1 texture's texels (0.25 and 0.75, 0.5).
void writeQuadsBin(const std::filesystem::path& p) {
  std::vector<float> f;
  const float xs[2][2] = {{-1.0f, 0.0f}, {0.0f, 1.0f}};
  for (const auto& q : xs)
    for (glm::vec2 c : {glm::vec2(q[0], -0.5f), glm::vec2(q[1], -0.5f), glm::vec2(q[1], 0.5f), glm::vec2(q[0], 0.5f)})
      f.insert(f.end(), {c.x, c.y, 0.0f});
  for (int i = 0; i < 8; ++i) f.insert(f.end(), {0.0f, 0.0f, 1.0f});
  for (int i = 0; i < 8; ++i) f.insert(f.end(), {i < 4 ? 0.25f : 0.75f, 0.5f});
  const std::uint16_t idx[12] = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(f.data()), std::streamsize(f.size() * sizeof(float)));
  out.write(reinterpret_cast<const char*>(idx), sizeof idx);
}

std::string num(float v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", double(v));
  return b;
}

// materials: JSON of the materials array; the left primitive uses material 0, the right
// `rightMaterial`; `image`: the texture's image URI (empty: no textures).
std::string quadsGltf(const std::string& materials, int rightMaterial, const std::string& image) {
  std::string j = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [
    {"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0},
    {"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 4, "material": )" +
                  std::to_string(rightMaterial) + R"(}]}],
  "buffers": [{"uri": "quads.bin", "byteLength": 280}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 256}, {"buffer": 0, "byteOffset": 256, "byteLength": 24}],
  "accessors": [
    {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [-1, -0.5, 0], "max": [1, 0.5, 0]},
    {"bufferView": 0, "byteOffset": 96, "componentType": 5126, "count": 8, "type": "VEC3"},
    {"bufferView": 0, "byteOffset": 192, "componentType": 5126, "count": 8, "type": "VEC2"},
    {"bufferView": 1, "byteOffset": 0, "componentType": 5123, "count": 6, "type": "SCALAR"},
    {"bufferView": 1, "byteOffset": 12, "componentType": 5123, "count": 6, "type": "SCALAR"}],
  "materials": )" +
                  materials;
  if (!image.empty()) j += R"(, "textures": [{"source": 0}], "images": [{"uri": ")" + image + R"("}])";
  return j + "}";
}

std::string factorMaterial(glm::vec3 c, const char* extra = "") {
  return R"({"pbrMetallicRoughness": {"baseColorFactor": [)" + num(c.x) + ", " + num(c.y) + ", " + num(c.z) +
         R"(, 1], "metallicFactor": 0, "roughnessFactor": 0.6)" + extra + "}}";
}

// Renders a model with the command on the GL backend to a linear PFM.
Image renderModel(const std::filesystem::path& model, std::string* output = nullptr) {
  const std::filesystem::path out = model.parent_path() / (model.stem().string() + ".pfm");
  const test::CommandResult r = test::runShadelab("render '" + model.string() +
                                                  "' --backend gl --width 64 --height 48 -o '" + out.string() + "'");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  if (output) *output = r.output;
  return r.exitCode == 0 ? readImage(out) : Image(64, 48);
}

// Mean of a face's pixels in the centre band of its half of the image.
glm::vec3 faceMean(const Image& img, bool right) {
  glm::vec3 sum(0.0f);
  int n = 0;
  for (int y = 0; y < img.height(); ++y)
    for (int x = right ? img.width() / 2 + 2 : 0; x < (right ? img.width() : img.width() / 2 - 2); ++x)
      if (img.at(x, y).w == 1.0f) {
        sum += img.rgb(x, y);
        ++n;
      }
  return n ? sum / float(n) : glm::vec3(-1.0f);
}

TEST(GlTextures, GltfBaseColorTextureGivesEachFaceItsTexel) {
  SKIP_WITHOUT_GL_OPT_OUT();
  ASSERT_TRUE(std::filesystem::exists(SHADELAB_BINARY_PATH)) << "build the shadelab target first";
  test::TempDir dir;
  writeQuadsBin(dir / "quads.bin");
  // sRGB codes: a red texel and a green one.
  writeCodesPng(dir / "faces.png", 2, 1, {200, 40, 30, 255, 30, 180, 60, 255});
  const glm::vec3 red(srgbDecode(200.0f / 255.0f), srgbDecode(40.0f / 255.0f), srgbDecode(30.0f / 255.0f));
  const glm::vec3 green(srgbDecode(30.0f / 255.0f), srgbDecode(180.0f / 255.0f), srgbDecode(60.0f / 255.0f));
  const std::string textured = R"({"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0,
                                   "roughnessFactor": 0.6}})";
  test::writeTextFile(dir / "textured.gltf", quadsGltf("[" + textured + "]", 0, "faces.png"));
  // The same faces with the decoded texels as flat factors.
  test::writeTextFile(dir / "flat.gltf",
                      quadsGltf("[" + factorMaterial(red) + ", " + factorMaterial(green) + "]", 1, ""));
  const Image a = renderModel(dir / "textured.gltf");
  const Image b = renderModel(dir / "flat.gltf");
  const test::ImageDiff d = test::compareImages(a, b, 1e-4);
  // The same shading of the same colours: equal up to float rounding.
  EXPECT_LT(d.maxAbs, 1e-4) << "mean " << d.meanAbs;
  const glm::vec3 left = faceMean(a, false), right = faceMean(a, true);
  EXPECT_GT(left.x, 2.0f * std::max(left.y, left.z));
  EXPECT_GT(right.y, 2.0f * std::max(right.x, right.z));
}

TEST(GlTextures, MissingOrUndecodableTextureRendersTheFactorWithAWarning) {
  SKIP_WITHOUT_GL_OPT_OUT();
  ASSERT_TRUE(std::filesystem::exists(SHADELAB_BINARY_PATH)) << "build the shadelab target first";
  test::TempDir dir;
  writeQuadsBin(dir / "quads.bin");
  const glm::vec3 blue(0.1f, 0.2f, 0.7f);
  const std::string withMap = factorMaterial(blue, R"(, "baseColorTexture": {"index": 0})");
  test::writeTextFile(dir / "missing.gltf", quadsGltf("[" + withMap + "]", 0, "nowhere.png"));
  test::writeTextFile(dir / "broken.png", "this is not a PNG file");
  test::writeTextFile(dir / "broken.gltf", quadsGltf("[" + withMap + "]", 0, "broken.png"));
  test::writeTextFile(dir / "flat.gltf", quadsGltf("[" + factorMaterial(blue) + "]", 0, ""));
  const Image flat = renderModel(dir / "flat.gltf");
  std::string out;
  const Image missing = renderModel(dir / "missing.gltf", &out);
  EXPECT_NE(out.find("shadelab: warning: "), std::string::npos) << out;
  EXPECT_NE(out.find("'nowhere.png' not found; materials using it render with their flat colour"), std::string::npos)
      << out;
  EXPECT_LT(test::compareImages(missing, flat, 1e-5).maxAbs, 1e-5);
  const Image broken = renderModel(dir / "broken.gltf", &out);
  EXPECT_NE(out.find("shadelab: warning: "), std::string::npos) << out;
  EXPECT_NE(out.find("cannot decode the image"), std::string::npos) << out;
  EXPECT_NE(out.find("renders its base colour with the flat factor"), std::string::npos) << out;
  EXPECT_LT(test::compareImages(broken, flat, 1e-5).maxAbs, 1e-5);
  const glm::vec3 m = faceMean(broken, false);
  EXPECT_GT(m.z, 2.0f * std::max(m.x, m.y));  // the blue factor
}

}  // namespace
}  // namespace shadelab
