// The textured lanes' kernels (ShadeKernels::uvLanes, footprintLanes, tapLanes) against the
// one-fragment code they stand for (uvFootprint, textureLodFromDerivatives, trilinearTaps),
// bit for bit: the texels read, and so the images, must be the same.
#include <shadelab/render/cpu/fragment_stage.h>

#include <shadelab/render/cpu/isa.h>
#include <shadelab/shading/texture.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>

namespace shadelab::render::cpu {
namespace {

class TextureLanes : public testing::TestWithParam<CpuIsa> {
 protected:
  void SetUp() override {
    if (!cpuHas(GetParam())) GTEST_SKIP() << "this CPU has no " << toString(GetParam());
  }
  const ShadeKernels& kernels() const { return shadeKernels(GetParam()); }
};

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

TEST_P(TextureLanes, UvLanesAreUvFootprintBitForBit) {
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
// trilinearTaps, its taps are trilinearTaps's; and it leaves none whose taps do not wrap.
TEST_P(TextureLanes, TapLanesAreTrilinearTapsBitForBit) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> inside(0.0f, 1.0f), outside(-3.0f, 4.0f), lod(-2.0f, 13.0f);
  std::uniform_real_distribution<float> derivative(-0.05f, 0.05f);
  const float specialLods[] = {std::numeric_limits<float>::infinity(),
                               -std::numeric_limits<float>::infinity(),
                               std::numeric_limits<float>::quiet_NaN(),
                               0.0f,
                               1.0f,
                               3.5f};
  int unwrapped = 0, left = 0;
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
        // Whether any tap trilinearTaps takes is not the texel at floor(uv size - 0.5) (+ 1).
        bool wraps = false;
        for (int k = 0; k < (e.two ? 2 : 1); ++k) {
          const BilinearTaps& b = e.taps[k];
          const MipLevel& level = texture->levels[std::size_t(e.level + k)];
          const float x0 = std::floor(transformed.x * float(level.width) - 0.5f);
          const float y0 = std::floor(transformed.y * float(level.height) - 0.5f);
          wraps = wraps || float(b.i0) != x0 || float(b.j0) != y0 || b.i1 != b.i0 + 1 || b.j1 != b.j0 + 1;
        }
        ASSERT_EQ(t.level[i], e.level) << "lane " << i;
        ASSERT_EQ(t.two[i] != 0, e.two) << "lane " << i;
        ASSERT_EQ(t.t[i], e.t) << "lane " << i;
        if (t.outside[i]) {
          ASSERT_TRUE(wraps || i == 63) << "lane " << i << ": left to trilinearTaps, which does not wrap it";
          ++left;
          continue;
        }
        ++unwrapped;
        ASSERT_FALSE(wraps) << "lane " << i;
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
  // The kernel's own taps were checked (the rest are the lanes whose taps wrap).
  EXPECT_GT(unwrapped, 150) << unwrapped << " taken, " << left << " left to trilinearTaps";
}

INSTANTIATE_TEST_SUITE_P(EveryIsa, TextureLanes, testing::Values(CpuIsa::X86_64, CpuIsa::Avx2, CpuIsa::Avx512),
                         [](const testing::TestParamInfo<CpuIsa>& info) {
                           return info.param == CpuIsa::X86_64 ? std::string("x86_64")
                                                               : std::string(toString(info.param));
                         });

}  // namespace
}  // namespace shadelab::render::cpu
