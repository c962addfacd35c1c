// A linear-light float RGBA image. Row 0 is the top row; pixel (x, y) covers
// [x, x+1) x [y, y+1) with its centre at (x+0.5, y+0.5).
#pragma once

#include <shadelab/core/memory.h>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace shadelab {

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
  const glm::vec4& at(int x, int y) const { return m_pixels[std::size_t(y) * std::size_t(m_width) + std::size_t(x)]; }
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

// Throws Error(Internal) "internal error: <what>: N pixels hold NaN or infinite values (the
// first at (x, y): (r, g, b, a))" unless every channel of every pixel is finite. Outputs are checked with it:
// a NaN reaching an output is a bug, whichever backend made it.
void requireFinite(const Image& image, const std::string& what);

}  // namespace shadelab
