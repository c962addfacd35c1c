// A linear-light float RGBA image. Row 0 is the top row; pixel (x, y) covers
// [x, x+1) x [y, y+1) with its centre at (x+0.5, y+0.5).
#pragma once

#include <glm/vec4.hpp>
#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace shadelab {

// std::allocator that default-initializes what vector::resize adds: for a trivial type such
// as glm::vec4, no writes, so an image that a renderer overwrites whole costs no fill pass.
// Its memory starts on a 64-byte cache line, so that rows of a width divisible by four
// start on one too (the CPU backend streams four pixels per store there).
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  using std::allocator<T>::allocator;
  // Over-allocated by a line with plain operator new, the block's start kept just before the
  // aligned pointer: glibc reuses a freed block of up to 32 MiB for the next allocation (a
  // 1080p float image is 31.6 MiB), where its aligned operator new returned fresh pages that
  // cost 80 ms of page faults per image on the development machine.
  static constexpr std::size_t kAlignment = 64;
  T* allocate(std::size_t n) {
    if (n > (SIZE_MAX - kAlignment - sizeof(void*)) / sizeof(T)) throw std::bad_array_new_length();
    auto* block = static_cast<unsigned char*>(::operator new(n * sizeof(T) + kAlignment + sizeof(void*)));
    const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(block) + sizeof(void*);
    auto* aligned = block + ((start + kAlignment - 1) & ~(kAlignment - 1)) - reinterpret_cast<std::uintptr_t>(block);
    std::memcpy(aligned - sizeof(void*), &block, sizeof block);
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

class Image {
 public:
  using Pixels = std::vector<glm::vec4, DefaultInitAllocator<glm::vec4>>;
  // What Image(width, height, kUninitialized) leaves in its pixels: whatever the memory held.
  struct Uninitialized {};
  static constexpr Uninitialized kUninitialized{};

  Image() = default;
  Image(int width, int height, glm::vec4 fill = glm::vec4(0.0f));
  // For a producer that writes every pixel (a renderer's output).
  Image(int width, int height, Uninitialized);

  int width() const { return m_width; }
  int height() const { return m_height; }
  bool empty() const { return m_width == 0 || m_height == 0; }
  std::size_t pixelCount() const { return m_pixels.size(); }

  glm::vec4& at(int x, int y) { return m_pixels[std::size_t(y) * std::size_t(m_width) + std::size_t(x)]; }
  const glm::vec4& at(int x, int y) const {
    return m_pixels[std::size_t(y) * std::size_t(m_width) + std::size_t(x)];
  }
  glm::vec3 rgb(int x, int y) const { return glm::vec3(at(x, y)); }

  Pixels& pixels() { return m_pixels; }
  const Pixels& pixels() const { return m_pixels; }

  // Copies `src` into this image with its top-left corner at (x, y), clipped.
  void blit(const Image& src, int x, int y);
  // Fills the rectangle [x0, x1) x [y0, y1), clipped.
  void fillRect(int x0, int y0, int x1, int y1, glm::vec4 color);
  // Flips rows (OpenGL reads bottom row first).
  void flipVertically();

 private:
  int m_width = 0;
  int m_height = 0;
  Pixels m_pixels;
};

}  // namespace shadelab
