// libFuzzer target: texture decoding (scripts/fuzz.sh; corpus tests/fuzz_corpus/texture,
// small PNG, JPEG, BMP, TGA, GIF, HDR, PSD and PNM images). The first byte picks the colour
// space and whether mipmaps are built; the rest is the encoded image, decoded within a
// render's budget. Any input either decodes into a consistent, finite mip chain or throws
// shadelab::Error; anything else is a bug.
#include <shadelab/core/error.h>
#include <shadelab/import/fuzz_common.h>
#include <shadelab/import/texture.h>
#include <shadelab/scene/budget.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace shadelab;
  if (size < 1) return 0;
  const import::ColorSpace space = (data[0] & 1) ? import::ColorSpace::Linear : import::ColorSpace::Srgb;
  const bool mipmaps = (data[0] & 2) != 0;
  scene::RenderBudget render(scene::RenderLimits{1000, 48u << 20});
  import::ImportLimits limits = import::fuzzOptions().limits;
  limits.render = &render;
  Texture t;
  try {
    t = import::decodeTexture(std::span(data + 1, size - 1), space, limits, "fuzz", mipmaps);
  } catch (const Error&) {
    return 0;
  }
  if (t.levels.empty()) std::abort();
  int w = t.levels[0].width, h = t.levels[0].height;
  for (const MipLevel& l : t.levels) {
    if (l.width != w || l.height != h || l.texels.size() != std::size_t(w) * std::size_t(h)) std::abort();
    for (const glm::vec4& c : l.texels)
      if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z) || !std::isfinite(c.w)) std::abort();
    w = std::max(1, w / 2);
    h = std::max(1, h / 2);
  }
  if (render.bytes() != t.byteSize()) std::abort();  // charged exactly what it holds
  return 0;
}
