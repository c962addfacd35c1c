#include <shadelab/core/memory.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace shadelab {
namespace {

// Blocks below and above the huge-page advice size: 64-byte aligned (the CPU backend's
// streaming stores rely on it) and holding what is written, first element to last.
TEST(DefaultInitAllocator, BlocksAreAlignedAndHoldTheirValues) {
  for (std::size_t n : {std::size_t(1), std::size_t(1000), kHugePageAdviceBytes / sizeof(std::uint32_t) + 3}) {
    std::vector<std::uint32_t, DefaultInitAllocator<std::uint32_t>> v(n);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % 64, 0u) << n;
    for (std::size_t i = 0; i < n; ++i) v[i] = std::uint32_t(i * 2654435761u);
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(v[i], std::uint32_t(i * 2654435761u)) << i;
  }
}

// The advice takes any range, aligned or not, below the advice size or not, and leaves the
// memory's contents alone.
TEST(AdviseHugePages, LeavesContentsAlone) {
  std::vector<unsigned char> bytes(kHugePageAdviceBytes * 2 + 12345, 0x5a);
  adviseHugePages(bytes.data() + 1, bytes.size() - 1);
  adviseHugePages(bytes.data(), 100);
  adviseHugePages(nullptr, 0);
  for (unsigned char b : bytes) ASSERT_EQ(b, 0x5a);
}

}  // namespace
}  // namespace shadelab
