// Memory for large buffers that are written whole before they are read: an image, the CPU
// backend's per-vertex and per-triangle arrays.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace shadelab {

// Blocks from this size on are advised to transparent huge pages.
inline constexpr std::size_t kHugePageAdviceBytes = std::size_t(4) << 20;

// Asks the kernel to back the 2 MiB-aligned pages inside [p, p + bytes) with huge pages
// (Linux madvise MADV_HUGEPAGE; nothing elsewhere, for a smaller block, or where the system
// does not offer them), before they are first touched. A first touch of a 4 KiB page
// costs about 10 us on the development VM: the 2M-triangle benchmark's first frame, whose
// buffers are new, spent most of its time in page faults.
void adviseHugePages(void* p, std::size_t bytes) noexcept;

// std::allocator that default-initializes what vector::resize adds: for a trivial type such
// as glm::vec4, no writes, so an image that a renderer overwrites whole costs no fill pass.
// Its memory starts on a 64-byte cache line, so that rows of a width divisible by four
// start on one too (the CPU backend streams four pixels per store there), and a large block
// is advised to huge pages (adviseHugePages).
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  using std::allocator<T>::allocator;
  // Over-allocated by a line with plain operator new, the block's start kept just before the
  // aligned pointer: glibc reuses a freed block of up to 32 MiB for the next allocation (a
  // 1080p float image is 31.6 MiB), where its aligned operator new returns fresh pages, each
  // image then paying its page faults again.
  static constexpr std::size_t kAlignment = 64;
  T* allocate(std::size_t n) {
    if (n > (SIZE_MAX - kAlignment - sizeof(void*)) / sizeof(T)) throw std::bad_array_new_length();
    auto* block = static_cast<unsigned char*>(::operator new(n * sizeof(T) + kAlignment + sizeof(void*)));
    const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(block) + sizeof(void*);
    auto* aligned = block + ((start + kAlignment - 1) & ~(kAlignment - 1)) - reinterpret_cast<std::uintptr_t>(block);
    std::memcpy(aligned - sizeof(void*), &block, sizeof block);
    adviseHugePages(aligned, n * sizeof(T));
    return reinterpret_cast<T*>(aligned);
  }
  void deallocate(T* p, std::size_t) noexcept {
    void* block;
    std::memcpy(&block, reinterpret_cast<unsigned char*>(p) - sizeof(void*), sizeof block);
    ::operator delete(block);
  }
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

}  // namespace shadelab
