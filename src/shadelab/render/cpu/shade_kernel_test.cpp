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

}  // namespace
}  // namespace shadelab::render::cpu
