#include <shadelab/render/cpu/shade_kernel.h>

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace shadelab::render::cpu {
namespace {

// Every width, from every 16-byte offset into a cache line (the head, the four-pixel body
// and the tail), with and without depths; each four-pixel group i of the line has the
// written pixels of mask i % 16; pixels outside the row are left alone.
void expectResolveRowCases() {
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
        resolveRow(colors.data(), withDepths ? depths.data() : nullptr, w, background, out);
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

// resolveRow, with the kernels of each instruction set this CPU has.
TEST(ShadeKernel, ResolveRowSelectsColourOrBackgroundByDepth) {
  const std::string native = shadeKernelIsa();
  int sets = 0;
  for (const char* isa : {"x86-64", "avx2", "avx512"}) {
    if (!selectShadeKernels(isa)) continue;
    ++sets;
    SCOPED_TRACE(isa);
    expectResolveRowCases();
  }
  ASSERT_TRUE(selectShadeKernels(native));
  EXPECT_GE(sets, 1);
  EXPECT_FALSE(selectShadeKernels("sse9"));
  EXPECT_EQ(shadeKernelIsa(), native);
}

// storeLaneColors writes lane l's colour, alpha 1, to out[pixels[l]] and nothing else, for
// every count: runs of consecutive pixels (a span's, which the AVX-512 kernel stores 16 at
// a time) that start anywhere in a tile row, and pixels that skip or go back (a fragment
// list's, the four-lane path), alone and after a consecutive run.
void expectStoreLaneColorsCases() {
  float color[3][kLanes];
  for (int l = 0; l < kLanes; ++l)
    for (int c = 0; c < 3; ++c) color[c][l] = float(100 * c + l) + 0.25f;
  const glm::vec4 untouched(-7.0f);
  for (int pattern = 0; pattern < 4; ++pattern) {
    for (int n = 0; n <= kLanes; ++n) {
      std::vector<std::uint16_t> pixels(std::size_t(kLanes) + 16);  // readable past n
      for (int l = 0; l < n; ++l) {
        int p = 37 + l;                                      // 0: consecutive
        if (pattern == 1) p = 37 + 2 * l;                    // every other pixel
        if (pattern == 2) p = l < 20 ? 37 + l : 300 + 3 * l;  // a run, then a jump
        if (pattern == 3) p = l % 16 == 15 ? 500 + l : 37 + l;  // each 16th lane breaks the run
        pixels[std::size_t(l)] = std::uint16_t(p);
      }
      std::vector<glm::vec4> out(1024, untouched);
      storeLaneColors(color, pixels.data(), n, out.data());
      std::vector<glm::vec4> expected(1024, untouched);
      for (int l = 0; l < n; ++l)
        expected[pixels[std::size_t(l)]] = glm::vec4(color[0][l], color[1][l], color[2][l], 1.0f);
      for (std::size_t i = 0; i < out.size(); ++i)
        ASSERT_EQ(out[i], expected[i]) << "pattern " << pattern << " n " << n << " pixel " << i;
    }
  }
}

TEST(ShadeKernel, StoreLaneColorsWritesEachLanesPixel) {
  const std::string native = shadeKernelIsa();
  int sets = 0;
  for (const char* isa : {"x86-64", "avx2", "avx512"}) {
    if (!selectShadeKernels(isa)) continue;
    ++sets;
    SCOPED_TRACE(isa);
    expectStoreLaneColorsCases();
  }
  ASSERT_TRUE(selectShadeKernels(native));
  EXPECT_GE(sets, 1);
}

}  // namespace
}  // namespace shadelab::render::cpu
