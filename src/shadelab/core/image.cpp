#include <shadelab/core/image.h>

#include <shadelab/core/error.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace shadelab {

Image::Image(int width, int height, glm::vec4 fill) : m_width(width), m_height(height) {
  SHADELAB_ASSERT(width >= 0 && height >= 0, "Image::Image(): negative size");
  m_pixels.assign(std::size_t(width) * std::size_t(height), fill);
}

Image::Image(int width, int height, Uninitialized) : m_width(width), m_height(height) {
  SHADELAB_ASSERT(width >= 0 && height >= 0, "Image::Image(): negative size");
  m_pixels.resize(std::size_t(width) * std::size_t(height));
}

void Image::blit(const Image& src, int x, int y) {
  for (int sy = 0; sy < src.height(); ++sy) {
    const int dy = y + sy;
    if (dy < 0 || dy >= m_height) continue;
    for (int sx = 0; sx < src.width(); ++sx) {
      const int dx = x + sx;
      if (dx < 0 || dx >= m_width) continue;
      at(dx, dy) = src.at(sx, sy);
    }
  }
}

void Image::fillRect(int x0, int y0, int x1, int y1, glm::vec4 color) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, m_width);
  y1 = std::min(y1, m_height);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) at(x, y) = color;
}

void Image::flipVertically() {
  for (int y = 0; y < m_height / 2; ++y)
    std::swap_ranges(m_pixels.begin() + std::ptrdiff_t(y) * m_width, m_pixels.begin() + std::ptrdiff_t(y + 1) * m_width,
                     m_pixels.begin() + std::ptrdiff_t(m_height - 1 - y) * m_width);
}

void requireFinite(const Image& image, const std::string& what) {
  const Image::Pixels& px = image.pixels();
  // A float is NaN or infinite when its exponent bits are all ones; adding one to the
  // exponent field then carries into the sign bit. Integer operations without branches, so the
  // scan of a frame vectorizes; pixels are only looked at one by one when a block has one.
  constexpr std::size_t kBlock = 256;
  std::size_t bad = 0, first = 0;
  for (std::size_t begin = 0; begin < px.size(); begin += kBlock) {
    const std::size_t end = std::min(px.size(), begin + kBlock);
    std::uint32_t carry = 0;
    for (std::size_t i = begin; i < end; ++i)
      for (int c = 0; c < 4; ++c) {
        std::uint32_t bits;
        std::memcpy(&bits, &px[i][c], sizeof bits);
        carry |= (bits & 0x7f800000u) + 0x00800000u;
      }
    if ((carry & 0x80000000u) == 0) continue;
    for (std::size_t i = begin; i < end; ++i) {
      const glm::vec4& p = px[i];
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.w)) continue;
      if (bad++ == 0) first = i;
    }
  }
  if (bad == 0) return;
  const glm::vec4 p = px[first];
  char buf[160];
  std::snprintf(buf, sizeof buf, " (the first at (%zu, %zu): (%g, %g, %g, %g))", first % std::size_t(image.width()),
                first / std::size_t(image.width()), double(p.x), double(p.y), double(p.z), double(p.w));
  throw Error("internal error: " + what + ": " + std::to_string(bad) + (bad == 1 ? " pixel holds" : " pixels hold") +
                  " NaN or infinite values" + buf,
              ErrorKind::Internal);
}

}  // namespace shadelab
