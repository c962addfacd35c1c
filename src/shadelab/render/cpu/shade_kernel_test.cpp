#include <shadelab/render/cpu/shade_kernel.h>

#include <shadelab/render/cpu/fragment_stage.h>
#include <shadelab/render/cpu/isa.h>

#include <shadelab/environment/environment.h>
#include <shadelab/environment/presets.h>
#include <shadelab/shading/energy.h>
#include <shadelab/shading/frame.h>
#include <shadelab/shading/texture.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace shadelab::render::cpu {
namespace {

// Each test runs with the kernels of one instruction set; a set this CPU lacks is skipped.
class ShadeKernel : public testing::TestWithParam<CpuIsa> {
 protected:
  void SetUp() override {
    if (!cpuHas(GetParam())) GTEST_SKIP() << "this CPU has no " << toString(GetParam());
  }
  const ShadeKernels& kernels() const { return shadeKernels(GetParam()); }
};

// Every width, from every 16-byte offset into a cache line (the head, the four-pixel body
// and the tail), with and without depths; each four-pixel group i of the line has the
// written pixels of mask i % 16; pixels outside the row are left alone.
TEST_P(ShadeKernel, ResolveRowSelectsColourOrBackgroundByDepth) {
  const glm::vec4 background(0.25f, 0.5f, 0.75f, 0.0f);
  const glm::vec4 untouched(-7.0f);
  for (int offset = 0; offset < 4; ++offset) {
    for (int w = 1; w <= 70; ++w) {
      std::vector<glm::vec4> colors(static_cast<std::size_t>(w));
      std::vector<float> depths(static_cast<std::size_t>(w));
      for (int x = 0; x < w; ++x) {
        colors[std::size_t(x)] = glm::vec4(float(x), float(x) + 0.5f, -float(x), 1.0f);
        // Below the cleared 1 (written), else exactly 1 or above (not written).
        const int inLine = x + offset;
        const bool written = ((inLine / 4 % 16) >> (inLine % 4)) & 1;
        depths[std::size_t(x)] = written ? (x % 2 ? 0.999f : 0.0f) : (x % 2 ? 1.0f : 1.5f);
      }
      for (const bool withDepths : {true, false}) {
        // The row starts `offset` pixels after a 64-byte boundary, with margins around it.
        std::vector<glm::vec4> storage(static_cast<std::size_t>(w + 8) + 4, untouched);
        const auto base = reinterpret_cast<std::uintptr_t>(storage.data());
        glm::vec4* line = storage.data() + (((base + 63) & ~std::uintptr_t(63)) - base) / sizeof(glm::vec4);
        glm::vec4* out = line + offset;
        kernels().resolveRow(colors.data(), withDepths ? depths.data() : nullptr, w, background, out);
        for (int x = 0; x < w; ++x) {
          const bool written = !withDepths || depths[std::size_t(x)] < 1.0f;
          ASSERT_EQ(out[x], written ? colors[std::size_t(x)] : background)
              << "w " << w << " offset " << offset << " x " << x << " depths " << withDepths;
        }
        for (glm::vec4* p = storage.data(); p < out; ++p) ASSERT_EQ(*p, untouched);
        for (glm::vec4* p = out + w; p < storage.data() + storage.size(); ++p) ASSERT_EQ(*p, untouched);
      }
    }
  }
}

// storeLaneColors writes lane l's colour, alpha 1, to out[pixels[l]] and nothing else, for
// every count: runs of consecutive pixels (a span's, which the AVX-512 kernel stores 16 at
// a time) that start anywhere in a tile row, and pixels that skip or go back (a fragment
// list's, the four-lane path), alone and after a consecutive run.
TEST_P(ShadeKernel, StoreLaneColorsWritesEachLanesPixel) {
  float color[3][kLanes];
  for (int l = 0; l < kLanes; ++l)
    for (int c = 0; c < 3; ++c) color[c][l] = float(100 * c + l) + 0.25f;
  const glm::vec4 untouched(-7.0f);
  for (int pattern = 0; pattern < 4; ++pattern) {
    for (int n = 0; n <= kLanes; ++n) {
      std::vector<std::uint16_t> pixels(std::size_t(kLanes) + 16);  // readable past n
      for (int l = 0; l < n; ++l) {
        int p = 37 + l;                                         // 0: consecutive
        if (pattern == 1) p = 37 + 2 * l;                       // every other pixel
        if (pattern == 2) p = l < 20 ? 37 + l : 300 + 3 * l;    // a run, then a jump
        if (pattern == 3) p = l % 16 == 15 ? 500 + l : 37 + l;  // each 16th lane breaks the run
        pixels[std::size_t(l)] = std::uint16_t(p);
      }
      std::vector<glm::vec4> out(1024, untouched);
      kernels().storeLaneColors(color, pixels.data(), n, out.data());
      std::vector<glm::vec4> expected(1024, untouched);
      for (int l = 0; l < n; ++l)
        expected[pixels[std::size_t(l)]] = glm::vec4(color[0][l], color[1][l], color[2][l], 1.0f);
      for (std::size_t i = 0; i < out.size(); ++i)
        ASSERT_EQ(out[i], expected[i]) << "pattern " << pattern << " n " << n << " pixel " << i;
    }
  }
}

// shadeLanes' contract evaluated lane by lane with the scalar formulas: n re-normalized
// when asked, V, the shading frame where the model reads one, the energy compensation,
// then emissive + the sum of shadeLight over the lights with each one's visibility row.
// Every model (cook-torrance isotropic and anisotropic), every light type first and after
// another (the kernel fuses the frame with the first light in some cases), both
// projections, shadowed and not. The lanes differ from the scalar sum only by rounding
// (FMA contraction, libmvec's pow): 1e-4 relative, where a wrong term, a skipped
// normalization or a light summed twice or not at all is off by far more.
struct LaneInput {
  glm::vec3 p, n, t;
  float handedness;
};

std::vector<LaneInput> laneInputs() {
  std::vector<LaneInput> in;
  std::uint32_t state = 12345u;
  const auto next = [&] {  // in [-1, 1)
    state = state * 1664525u + 1013904223u;
    return float(state >> 8) / float(1u << 23) - 1.0f;
  };
  for (int i = 0; i < kLanes; ++i) {
    LaneInput l;
    l.p = glm::vec3(next(), next(), next()) * 1.5f;
    // Mostly facing the lights and the eye (+z), some away; lengths 0.5 to 2.5
    // (interpolated normals are shorter or longer than 1 before normalization).
    l.n = glm::normalize(glm::vec3(next(), next(), next() + (i % 5 == 0 ? -1.2f : 1.2f))) * (1.5f + next());
    l.t = glm::vec3(next(), next(), next());
    l.handedness = i % 3 == 0 ? -1.0f : 1.0f;
    in.push_back(l);
  }
  return in;
}

shading::PunctualLight testLight(int type) {
  shading::PunctualLight l{};
  l.type = type;
  l.radiance = glm::vec3(0.9f, 0.7f, 0.5f);
  l.position = glm::vec3(1.0f, 2.0f, 3.0f);
  l.direction = glm::normalize(glm::vec3(-1.0f, -2.0f, -3.0f));
  l.attenuation = glm::vec3(0.5f, 0.1f, 0.05f);
  l.cosInner = 0.97f;
  l.cosOuter = type == shading::LIGHT_SPOT ? 0.9f : 0.97f;
  return l;
}

ShadeConstants testMaterial(int model, float anisotropy, bool compensation) {
  ShadeConstants k;
  shading::SurfaceMaterial& m = k.surface;
  m.model = model;
  m.ambient = glm::vec3(0.2f, 0.1f, 0.05f);
  m.diffuse = glm::vec3(0.6f, 0.3f, 0.2f);
  m.specular = glm::vec3(0.5f, 0.45f, 0.4f);
  m.shininess = 40.0f;
  m.baseColor = glm::vec3(0.8f, 0.5f, 0.3f);
  m.metallic = 0.3f;
  m.roughness = 0.4f;
  m.reflectance = 0.5f;
  m.anisotropy = anisotropy;
  m.alphaX = model == shading::MODEL_ASHIKHMIN_SHIRLEY ? 80.0f : 0.2f;
  m.alphaY = model == shading::MODEL_ASHIKHMIN_SHIRLEY ? 20.0f : 0.4f;
  m.energyCompensation = 0.0f;
  k.emissive = glm::vec3(0.01f, 0.02f, 0.03f);
  k.cosRotation = std::cos(0.3f);
  k.sinRotation = std::sin(0.3f);
  k.energyCompensation = compensation;
  return k;
}

// The view of the lighting tests: a perspective eye, and the orthographic view's direction.
const glm::vec3 kTestEye(0.0f, 0.5f, 5.0f);
glm::vec3 testTowardCamera() { return glm::normalize(glm::vec3(0.0f, 0.1f, 1.0f)); }

// What the kernels' frame stage should give a lane: n, v, and t and b where the model reads them.
struct ExpectedFrame {
  glm::vec3 n, v, t, b;
};
ExpectedFrame expectedFrame(const LaneInput& l, const ShadeConstants& k, glm::vec3 eye, glm::vec3 towardCamera,
                            bool orthographic) {
  ExpectedFrame e{glm::normalize(l.n), glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(0.0f)};
  e.v = shading::viewVector(l.p, eye, towardCamera, orthographic);
  if (shading::usesTangentFrame(k.surface)) {
    const shading::ShadingFrame fr = shading::makeShadingFrame(e.n, l.t, l.handedness, k.cosRotation, k.sinRotation);
    e.t = fr.t;
    e.b = fr.b;
  }
  return e;
}

TEST_P(ShadeKernel, ShadeLanesIsEmissivePlusEachLightsShadeLight) {
  const std::vector<LaneInput> in = laneInputs();
  const glm::vec3 eye = kTestEye, towardCamera = testTowardCamera();
  struct ModelCase {
    int model;
    float anisotropy;
    bool compensation;
  };
  const ModelCase models[] = {
      {shading::MODEL_LAMBERT, 0.0f, false},           {shading::MODEL_PHONG, 0.0f, false},
      {shading::MODEL_BLINN_PHONG, 0.0f, false},       {shading::MODEL_BLINN_PHONG_NORMALIZED, 0.0f, false},
      {shading::MODEL_COOK_TORRANCE, 0.0f, false},     {shading::MODEL_COOK_TORRANCE, 0.0f, true},
      {shading::MODEL_COOK_TORRANCE, 0.6f, false},     {shading::MODEL_WARD, 0.0f, false},
      {shading::MODEL_ASHIKHMIN_SHIRLEY, 0.0f, false}, {shading::MODEL_KAJIYA_KAY, 0.0f, false},
      {shading::MODEL_OREN_NAYAR, 0.0f, false}};
  const int types[] = {shading::LIGHT_AMBIENT, shading::LIGHT_DIRECTIONAL, shading::LIGHT_POINT, shading::LIGHT_SPOT};
  int checked = 0;
  for (const ModelCase& mc : models) {
    const ShadeConstants k = testMaterial(mc.model, mc.anisotropy, mc.compensation);
    for (const int first : types) {
      // One light, or two: a spot with a hard edge after the first.
      for (const int count : {1, 2}) {
        shading::PunctualLight lights[2] = {testLight(first), testLight(shading::LIGHT_SPOT)};
        lights[1].cosInner = lights[1].cosOuter = 0.95f;
        lights[1].radiance = glm::vec3(0.3f, 0.6f, 0.9f);
        for (const bool orthographic : {false, true}) {
          for (const bool normalize : {true, false}) {
            for (const bool shadowed : {false, true}) {
              ShadeFrameConstants f;
              f.eye = eye;
              f.towardCamera = towardCamera;
              f.orthographic = orthographic;
              f.lights = lights;
              f.lightCount = count;
              const int shadowRows[2] = {1, 0};  // the first light reads row 1, the second row 0
              f.lightShadow = shadowed ? shadowRows : nullptr;
              ShadeLanes s;
              for (int i = 0; i < kLanes; ++i) {
                const LaneInput& l = in[std::size_t(i)];
                // Without re-normalization the caller passes unit normals (vertex normals).
                const glm::vec3 n = normalize ? l.n : glm::normalize(l.n);
                for (int c = 0; c < 3; ++c) {
                  s.values[kLaneP + c][i] = l.p[c];
                  s.values[kLaneN + c][i] = n[c];
                  s.values[kLaneT + c][i] = l.t[c];
                }
                s.values[kLaneT + 3][i] = l.handedness;
                for (int row = 0; row < kShadowRows; ++row) s.visibility[row][i] = float((i + 3 * row) % 5) / 4.0f;
              }
              kernels().shade(f, k, s, normalize);
              for (int i = 0; i < kLanes; ++i) {
                const LaneInput& l = in[std::size_t(i)];
                const auto [n, v, t, b] = expectedFrame(l, k, eye, towardCamera, orthographic);
                shading::SurfaceMaterial m = k.surface;
                if (k.energyCompensation)
                  m.energyCompensation = shading::ggxEnergyCompensation(glm::dot(n, v), m.roughness);
                glm::vec3 expected = k.emissive;
                for (int light = 0; light < count; ++light) {
                  const float visibility = shadowed ? s.visibility[shadowRows[light]][i] : 1.0f;
                  expected += shading::shadeLight(m, lights[light], l.p, n, t, b, v, visibility);
                }
                for (int c = 0; c < 3; ++c) {
                  ASSERT_NEAR(s.color[c][i], expected[c], 1e-4f * std::max(1.0f, std::abs(expected[c])))
                      << "model " << mc.model << " anisotropy " << mc.anisotropy << " compensation " << mc.compensation
                      << " first light " << first << " lights " << count << " orthographic " << orthographic
                      << " normalize " << normalize << " shadowed " << shadowed << " lane " << i << " channel " << c;
                }
              }
              ++checked;
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(checked, 11 * 4 * 2 * 2 * 2 * 2);
}

// depthTestSpan against GL_LESS pixel by pixel: spans of every length, all passing (the
// common case), all failing, and alternating runs; equal depths fail; the passing pixels'
// offsets and indices come out in order and the others' depths stay.
TEST_P(ShadeKernel, DepthTestSpanKeepsThePassingPixelsInOrder) {
  constexpr int kSpan = 64;  // a tile row
  for (int pattern = 0; pattern < 4; ++pattern) {
    for (int count = 1; count <= kSpan; ++count) {
      std::vector<float> z(kSpan), depth(kSpan);
      for (int i = 0; i < count; ++i) {
        z[std::size_t(i)] = 0.25f + 0.001f * float(i);
        const bool pass = pattern == 0 || (pattern == 2 && i % 3 != 1) || (pattern == 3 && (i / 5) % 2 == 0);
        // Failing pixels: nearer, or exactly as near (GL_LESS fails on equality).
        depth[std::size_t(i)] = pass ? 0.9f : (i % 2 ? z[std::size_t(i)] : 0.1f);
      }
      std::vector<float> expectedDepth = depth;
      std::vector<std::int32_t> expectedDX;
      std::vector<std::uint16_t> expectedPixels;
      const std::int32_t dX0 = -300;
      const std::uint16_t firstPixel = 77;
      for (int i = 0; i < count; ++i) {
        if (!(z[std::size_t(i)] < depth[std::size_t(i)])) continue;
        expectedDepth[std::size_t(i)] = z[std::size_t(i)];
        expectedDX.push_back(dX0 + i * 256);
        expectedPixels.push_back(std::uint16_t(firstPixel + i));
      }
      std::vector<std::int32_t> dX(kSpan, -1);
      std::vector<std::uint16_t> pixels(kSpan, 0xffff);
      const int passed =
          kernels().depthTestSpan(z.data(), depth.data(), count, dX0, firstPixel, dX.data(), pixels.data());
      ASSERT_EQ(passed, int(expectedDX.size())) << "pattern " << pattern << " count " << count;
      for (int i = 0; i < passed; ++i) {
        ASSERT_EQ(dX[std::size_t(i)], expectedDX[std::size_t(i)]) << "pattern " << pattern << " count " << count;
        ASSERT_EQ(pixels[std::size_t(i)], expectedPixels[std::size_t(i)])
            << "pattern " << pattern << " count " << count;
      }
      ASSERT_EQ(depth, expectedDepth) << "pattern " << pattern << " count " << count;
    }
  }
}

// The textured lanes' kernels (uvLanes, footprintLanes, tapLanes) against the one-fragment
// code they stand for (uvFootprint, textureLodFromDerivatives, trilinearTaps), bit for bit:
// the texels read, and so the images, must be the same.

// A triangle's UV planes as attributePlanes makes them (q = value / w, r = 1 / w with
// `perspective`), from values of the size a real triangle gives.
AttributePlanes randomPlanes(std::mt19937& rng, bool perspective) {
  std::uniform_real_distribution<double> value(-2.0, 2.0), gradient(-1e-3, 1e-3);
  AttributePlanes a;
  a.count = kTexturedPlanes;
  a.perspective = perspective;
  for (int k = 0; k <= kTexturedPlanes; ++k) {
    a.q0[k] = value(rng);
    a.dqdX[k] = gradient(rng) * 1e-2;
    a.dqdY[k] = gradient(rng) * 1e-2;
  }
  a.q0[kTexturedPlanes] = 0.5 + std::abs(a.q0[kTexturedPlanes]);  // 1 / w_clip > 0
  return a;
}

TEST_P(ShadeKernel, UvLanesAreUvFootprintBitForBit) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::int32_t> offset(-64 * 256, 64 * 256);
  for (const bool perspective : {true, false}) {
    for (int round = 0; round < 20; ++round) {
      const AttributePlanes planes = randomPlanes(rng, perspective);
      std::int32_t dX[kLanes], dY[kLanes];
      for (int i = 0; i < kLanes; ++i) {
        dX[i] = offset(rng);
        dY[i] = offset(rng);
      }
      const int n = 1 + round * 3;  // every count from one lane to all
      UvLanes lanes;
      kernels().uvLanes(planes, dX, dY, n, lanes);
      for (int i = 0; i < n; ++i) {
        const UvFootprint f = uvFootprint(planes, dX[i], dY[i]);
        for (int set = 0; set < 2; ++set)
          for (int c = 0; c < 2; ++c) {
            ASSERT_EQ(lanes.uv[set][c][i], f.uv[std::size_t(set)][c]) << "lane " << i;
            ASSERT_EQ(lanes.ddx[set][c][i], f.ddx[std::size_t(set)][c]) << "lane " << i;
            ASSERT_EQ(lanes.ddy[set][c][i], f.ddy[std::size_t(set)][c]) << "lane " << i;
          }
        for (int c = 0; c < 4; ++c) ASSERT_EQ(lanes.vertexColor[c][i], f.vertexColor[c]) << "lane " << i;
      }
    }
  }
}

std::shared_ptr<Texture> chainOf(int w, int h) {
  MipLevel base;
  base.width = w;
  base.height = h;
  base.texels.assign(std::size_t(w) * std::size_t(h), glm::vec4(0.5f));
  auto t = std::make_shared<Texture>();
  t->levels = buildMipChain(std::move(base));
  return t;
}

// Random UVs (mostly inside [0, 1], some outside, some far outside) and levels of detail
// (magnified, minified past the last level, infinite, NaN) on textures of odd and even
// sizes, every wrap mode, a texture transform: where tapLanes leaves no lane to
// trilinearTaps, its taps are trilinearTaps's, wrapped or not; and it leaves only lanes whose
// taps wrap in a way it does not take (mirrored repeat, repeat on a size not a power of two).
TEST_P(ShadeKernel, TapLanesAreTrilinearTapsBitForBit) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> inside(0.0f, 1.0f), outside(-3.0f, 4.0f), lod(-2.0f, 13.0f);
  std::uniform_real_distribution<float> derivative(-0.05f, 0.05f);
  const float specialLods[] = {std::numeric_limits<float>::infinity(),
                               -std::numeric_limits<float>::infinity(),
                               std::numeric_limits<float>::quiet_NaN(),
                               0.0f,
                               1.0f,
                               3.5f};
  int unwrapped = 0, wrapped = 0, left = 0;
  for (const auto& size : {glm::ivec2(64, 64), glm::ivec2(37, 20), glm::ivec2(1, 9), glm::ivec2(1024, 512)}) {
    const std::shared_ptr<Texture> texture = chainOf(size.x, size.y);
    for (const Wrap wrap : {Wrap::Repeat, Wrap::ClampToEdge, Wrap::MirroredRepeat}) {
      TapGroup g;
      g.set = 1;
      g.row0 = glm::vec3(0.9f, 0.1f, 0.05f);
      g.row1 = glm::vec3(-0.1f, 1.1f, -0.02f);
      g.size = glm::vec2(size);
      g.last = int(texture->levels.size()) - 1;
      g.wrapS = wrap;
      g.wrapT = wrap == Wrap::Repeat ? Wrap::MirroredRepeat : wrap;
      UvLanes uv{};
      TapLanes t;
      for (int i = 0; i < kLanes; ++i) {
        const bool far = i % 5 == 4;
        uv.uv[1][0][i] = i == 63 ? 3e7f : far ? outside(rng) : inside(rng);
        uv.uv[1][1][i] = far ? outside(rng) : inside(rng);
        for (int c = 0; c < 2; ++c) {
          uv.ddx[1][c][i] = derivative(rng);
          uv.ddy[1][c][i] = derivative(rng);
        }
        t.lod[i] = i < 6 ? specialLods[i] : lod(rng);
      }
      float rho2[kLanes];
      kernels().footprintLanes(g, uv, kLanes, rho2);
      for (int i = 0; i < kLanes; ++i) {
        const glm::vec2 ddx(uv.ddx[1][0][i], uv.ddx[1][1][i]), ddy(uv.ddy[1][0][i], uv.ddy[1][1][i]);
        ASSERT_EQ(shading::textureLodFromFootprintSquared(rho2[i]),
                  shading::textureLodFromDerivatives(shading::transformUvDerivative(g.row0, g.row1, ddx),
                                                     shading::transformUvDerivative(g.row0, g.row1, ddy), g.size))
            << "lane " << i;
      }
      kernels().tapLanes(g, uv, kLanes, t);
      for (int i = 0; i < kLanes; ++i) {
        const glm::vec2 transformed = shading::transformUv(g.row0, g.row1, glm::vec2(uv.uv[1][0][i], uv.uv[1][1][i]));
        ASSERT_EQ(t.uv[0][i], transformed.x);
        ASSERT_EQ(t.uv[1][i], transformed.y);
        const TrilinearTaps e = trilinearTaps(*texture, transformed, t.lod[i], g.wrapS, g.wrapT);
        // Per axis, whether a tap trilinearTaps takes is not the texel at floor(uv size - 0.5)
        // (+ 1).
        bool wrapsX = false, wrapsY = false;
        for (int k = 0; k < (e.two ? 2 : 1); ++k) {
          const BilinearTaps& b = e.taps[k];
          const MipLevel& level = texture->levels[std::size_t(e.level + k)];
          const float x0 = std::floor(transformed.x * float(level.width) - 0.5f);
          const float y0 = std::floor(transformed.y * float(level.height) - 0.5f);
          wrapsX = wrapsX || float(b.i0) != x0 || b.i1 != b.i0 + 1;
          wrapsY = wrapsY || float(b.j0) != y0 || b.j1 != b.j0 + 1;
        }
        const bool wraps = wrapsX || wrapsY;
        // The wrapping the lanes take: clamp-to-edge, and repeat on a power-of-two size.
        const auto taken = [](Wrap mode, int n) {
          return mode == Wrap::ClampToEdge || (mode == Wrap::Repeat && (n & (n - 1)) == 0);
        };
        const bool lanesWrapIt = (!wrapsX || taken(g.wrapS, size.x)) && (!wrapsY || taken(g.wrapT, size.y));
        ASSERT_EQ(t.level[i], e.level) << "lane " << i;
        ASSERT_EQ(t.two[i] != 0, e.two) << "lane " << i;
        ASSERT_EQ(t.t[i], e.t) << "lane " << i;
        if (t.outside[i]) {
          ASSERT_TRUE((wraps && !lanesWrapIt) || i == 63)
              << "lane " << i << ": left to trilinearTaps, though the lanes take its taps";
          ++left;
          continue;
        }
        ++(wraps ? wrapped : unwrapped);
        ASSERT_TRUE(!wraps || lanesWrapIt) << "lane " << i;
        for (int k = 0; k < (e.two ? 2 : 1); ++k) {
          const BilinearTaps& b = e.taps[k];
          ASSERT_EQ(t.i0[k][i], b.i0) << "lane " << i << " level + " << k;
          ASSERT_EQ(t.i1[k][i], b.i1) << "lane " << i << " level + " << k;
          ASSERT_EQ(t.j0[k][i], b.j0) << "lane " << i << " level + " << k;
          ASSERT_EQ(t.j1[k][i], b.j1) << "lane " << i << " level + " << k;
          ASSERT_EQ(t.ax[k][i], b.ax) << "lane " << i << " level + " << k;
          ASSERT_EQ(t.ay[k][i], b.ay) << "lane " << i << " level + " << k;
        }
      }
    }
  }
  // The kernel's own taps were checked, wrapped ones too (the rest are the lanes whose taps
  // wrap in a mode the lanes leave to trilinearTaps).
  EXPECT_GT(unwrapped, 150) << unwrapped << " taken, " << left << " left to trilinearTaps";
  EXPECT_GT(wrapped, 50) << wrapped << " taken wrapped, " << left << " left to trilinearTaps";
  EXPECT_GT(left, 10);
}

// The environment light through the kernels (environmentLanes: the lobes, taps and reads in
// loops over the lanes) against shadeEnvironment, its one-lane definition, lane by lane: on
// the studio preset, rotated, with the irradiance level and with the harmonics, for each
// model family, cook-torrance isotropic, anisotropic, compensated and coated (which reads
// one lane at a time), textured lanes, and fewer lanes in use than kLanes (the lanes past
// them copies of lane 0, as ShadeKernels::shade asks of its callers).
TEST_P(ShadeKernel, EnvironmentLanesAreShadeEnvironment) {
  static const environment::Environment env("studio", environment::studioEnvironment(), {});
  const std::vector<LaneInput> in = laneInputs();
  const glm::vec3 eye = kTestEye, towardCamera = testTowardCamera();
  struct ModelCase {
    int model;
    float anisotropy;
    bool compensation;
    float clearcoat;
    bool textured;
  };
  const ModelCase models[] = {{shading::MODEL_LAMBERT, 0.0f, false, 0.0f, false},
                              {shading::MODEL_PHONG, 0.0f, false, 0.0f, false},
                              {shading::MODEL_BLINN_PHONG, 0.0f, false, 0.0f, false},
                              {shading::MODEL_WARD, 0.0f, false, 0.0f, false},
                              {shading::MODEL_OREN_NAYAR, 0.0f, false, 0.0f, false},
                              {shading::MODEL_COOK_TORRANCE, 0.0f, false, 0.0f, false},
                              {shading::MODEL_COOK_TORRANCE, 0.0f, true, 0.0f, false},
                              {shading::MODEL_COOK_TORRANCE, 0.6f, false, 0.0f, false},
                              {shading::MODEL_COOK_TORRANCE, 0.0f, false, 0.7f, false},
                              {shading::MODEL_COOK_TORRANCE, 0.0f, false, 0.0f, true},
                              {shading::MODEL_COOK_TORRANCE, 0.0f, true, 0.0f, true}};
  int checked = 0;
  for (const ModelCase& mc : models) {
    ShadeConstants k = testMaterial(mc.model, mc.anisotropy, mc.compensation);
    k.emissive = glm::vec3(0.0f);
    k.surface.clearcoat = mc.clearcoat;
    k.surface.clearcoatRoughness = 0.2f;
    for (const bool harmonics : {false, true}) {
      shading::EnvironmentShading e;
      e.light = env.shadingLight(glm::vec3(0.9f, 1.0f, 1.1f), 30.0f, 0.0f, harmonics);
      e.sampler = env.sampler();
      for (const int count : {kLanes, 37}) {
        ShadeFrameConstants f;
        f.eye = eye;
        f.towardCamera = towardCamera;
        f.environment = &e;
        f.environmentScale = 0.8f;
        ShadeLanes s;
        s.count = count;
        s.textured = mc.textured;
        for (int i = 0; i < kLanes; ++i) {
          const LaneInput& l = in[std::size_t(i < count ? i : 0)];
          for (int c = 0; c < 3; ++c) {
            s.values[kLaneP + c][i] = l.p[c];
            s.values[kLaneN + c][i] = l.n[c];
            s.values[kLaneT + c][i] = l.t[c];
            s.textures.base[c][i] = 0.5f + 0.4f * float((i + c) % 3) / 2.0f;
            s.textures.emissive[c][i] = 0.01f * float(c);
          }
          s.values[kLaneT + 3][i] = l.handedness;
          s.textures.metallicRoughness[0][i] = float(i % 7 + 1) / 7.0f;
          s.textures.metallicRoughness[1][i] = float(i % 4) / 3.0f;
          s.textures.occlusion[i] = 0.5f + 0.5f * float(i % 2);
        }
        kernels().shade(f, k, s, true);
        for (int i = 0; i < count; ++i) {
          const auto [n, v, t, b] = expectedFrame(in[std::size_t(i)], k, eye, towardCamera, false);
          shading::SurfaceMaterial m = k.surface;
          float scale = f.environmentScale;
          glm::vec3 expected = shading::coatedEmission(m, k.emissive, n, v);
          if (mc.textured) {
            m = shading::texturedMaterial(
                m, glm::vec4(s.textures.base[0][i], s.textures.base[1][i], s.textures.base[2][i], 1.0f),
                glm::vec4(0.0f, s.textures.metallicRoughness[0][i], s.textures.metallicRoughness[1][i], 0.0f));
            scale *= s.textures.occlusion[i];
            expected = glm::vec3(s.textures.emissive[0][i], s.textures.emissive[1][i], s.textures.emissive[2][i]);
          }
          if (k.energyCompensation) m.energyCompensation = shading::ggxEnergyCompensation(glm::dot(n, v), m.roughness);
          expected += e.sampler.shadeEnvironment(e.light, m, n, t, b, v) * scale;
          for (int c = 0; c < 3; ++c) {
            ASSERT_NEAR(s.color[c][i], expected[c], 1e-4f * std::max(1.0f, std::abs(expected[c])))
                << "model " << mc.model << " anisotropy " << mc.anisotropy << " compensation " << mc.compensation
                << " clearcoat " << mc.clearcoat << " textured " << mc.textured << " harmonics " << harmonics
                << " count " << count << " lane " << i << " channel " << c;
          }
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 11 * 2 * (kLanes + 37));
}

INSTANTIATE_TEST_SUITE_P(EveryIsa, ShadeKernel, testing::Values(CpuIsa::X86_64, CpuIsa::Avx2, CpuIsa::Avx512),
                         [](const testing::TestParamInfo<CpuIsa>& info) {
                           return info.param == CpuIsa::X86_64 ? std::string("x86_64")
                                                               : std::string(toString(info.param));
                         });

}  // namespace
}  // namespace shadelab::render::cpu
