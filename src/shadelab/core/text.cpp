#include <shadelab/core/text.h>

#include <shadelab/core/image.h>

#include <stb/stb_easy_font.h>

#include <string>
#include <vector>

namespace shadelab {

namespace {
struct EasyFontVertex {
  float x, y, z;
  unsigned char color[4];
};
}  // namespace

int drawText(Image& image, int x, int y, std::string_view text, int scale, glm::vec4 color) {
  std::string s(text);
  // stb_easy_font emits ~270 bytes per character of quads (4 vertices of 16 bytes each per
  // segment, up to ~4 segments).
  std::vector<EasyFontVertex> buffer(s.size() * 64 + 64);
  const int quads =
      stb_easy_font_print(0, 0, s.data(), nullptr, buffer.data(), int(buffer.size() * sizeof(EasyFontVertex)));
  for (int q = 0; q < quads; ++q) {
    const EasyFontVertex* v = &buffer[std::size_t(q) * 4];
    // Quads are axis-aligned with integer corners v[0] (top-left) and v[2] (bottom-right).
    image.fillRect(x + int(v[0].x) * scale, y + int(v[0].y) * scale, x + int(v[2].x) * scale, y + int(v[2].y) * scale,
                   color);
  }
  return textWidth(text, scale);
}

int textWidth(std::string_view text, int scale) {
  std::string s(text);
  return stb_easy_font_width(s.data()) * scale;
}

int textHeight(int scale) { return 7 * scale; }

}  // namespace shadelab
