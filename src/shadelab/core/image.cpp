#include <shadelab/core/image.h>

#include <shadelab/core/error.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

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
  std::size_t bad = 0, first = 0;
  const Image::Pixels& px = image.pixels();
  for (std::size_t i = 0; i < px.size(); ++i) {
    const glm::vec4& p = px[i];
    // One test per pixel: a sum is finite only when every term is (inf - inf is NaN).
    if (std::isfinite(p.x + p.y + p.z + p.w) ||
        (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.w)))
      continue;
    if (bad++ == 0) first = i;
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
