#include <shadelab/import/texture.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/import/budget.h>
#include <shadelab/import/paths.h>
#include <shadelab/scene/budget.h>

#include <stb/stb_image.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <string_view>

namespace shadelab::import {

namespace {

struct StbFree {
  void operator()(void* p) const { stbi_image_free(p); }
};

// Whether stb 2.27's Radiance decoder finishes on `data`: it loops forever on a run-length
// scanline whose count byte is 0, which its reader also returns past the end of the data
// (texture_fuzz's second finding). The scan follows stbi__hdr_load step by step: lines up
// to an empty one, the resolution line, then per scanline the (2, 2, width) marker and four
// channels of runs (count > 128: count - 128 copies of one byte) and dumps (count bytes).
bool radianceDecoderTerminates(std::span<const unsigned char> data) {
  std::size_t pos = 0;
  const auto next = [&]() -> int { return pos < data.size() ? data[pos++] : 0; };
  const auto atEnd = [&] { return pos >= data.size(); };
  // stbi__hdr_gettoken, byte for byte: a line's first 1023 bytes read as a C string (a line
  // of NUL bytes is empty: the header's end; texture_fuzz's third finding), the rest of a
  // longer line skipped, and the file's last byte never part of a token.
  const auto token = [&] {
    std::string t;
    char c = char(next());
    while (!atEnd() && c != '\n') {
      t += c;
      if (t.size() == 1023) {
        while (!atEnd() && next() != '\n') {
        }
        break;
      }
      c = char(next());
    }
    return std::string(t.c_str());
  };
  token();  // #?RADIANCE
  while (!token().empty()) {
  }
  const std::string resolution = token();
  if (resolution.rfind("-Y ", 0) != 0) return true;  // stb refuses it
  char* at = nullptr;
  const long height = std::strtol(resolution.c_str() + 3, &at, 10);
  while (*at == ' ') ++at;
  if (std::string_view(at).rfind("+X ", 0) != 0) return true;
  const long width = std::strtol(at + 3, nullptr, 10);
  if (width < 8 || width >= 32768) return true;  // flat data: no runs
  for (long y = 0; y < height; ++y) {
    const int c1 = next(), c2 = next(), hi = next();
    if (c1 != 2 || c2 != 2 || (hi & 0x80)) return true;  // flat from here on
    if (((hi << 8) | next()) != width) return true;      // stb refuses it
    for (int channel = 0; channel < 4; ++channel)
      for (long i = 0; i < width;) {
        const int count = next();
        if (count == 0) return false;
        if (count > 128) {
          if (count - 128 > width - i) return true;  // stb refuses it
          next();
          i += count - 128;
        } else {
          if (count > width - i) return true;
          pos += std::size_t(count);
          i += count;
        }
      }
  }
  return true;
}

}  // namespace

Texture decodeTexture(std::span<const unsigned char> encoded, ColorSpace colorSpace, const ImportLimits& limits,
                      const std::string& name, bool mipmaps) {
  if (encoded.empty()) throw Error(name + ": empty image");
  if (encoded.size() > std::size_t(std::numeric_limits<int>::max())) throw Error(name + ": image larger than 2 GB");
  const auto* data = encoded.data();
  const int size = int(encoded.size());
  int w = 0, h = 0, n = 0;
  // The header alone first: the size is checked before stb allocates the pixels.
  if (!stbi_info_from_memory(data, size, &w, &h, &n))
    throw Error(name + ": cannot decode the image: " + stbi_failure_reason());
  if (w <= 0 || h <= 0 || w > limits.maxTextureSize || h > limits.maxTextureSize)
    throw Error(name + ": image is " + std::to_string(w) + "x" + std::to_string(h) + "; the limit is " +
                std::to_string(limits.maxTextureSize) + " per side");
  // The decoded 8/16-bit copy plus the float chain (4/3 of level 0).
  const double bytes = double(w) * double(h) * (4.0 * 2.0 + 16.0 * (mipmaps ? 4.0 / 3.0 : 1.0));
  if (bytes > double(limits.maxBytes))
    throw Error(name + ": decoding the " + std::to_string(w) + "x" + std::to_string(h) + " image needs " +
                humanBytes(bytes) + "; the limit is " + humanBytes(double(limits.maxBytes)) +
                " (raise it with --max-bytes)");
  // Within a render the decoded image counts against the scene's budget (refunded if the
  // decode fails, which leaves only a warning; the 8/16-bit copy is refunded once freed).
  struct RenderCharge {
    scene::RenderBudget* render;
    std::uint64_t bytes;
    ~RenderCharge() {
      if (render) render->refundBytes(bytes);
    }
  } charge{limits.render, 0};
  if (limits.render) {
    limits.render->chargeBytes(std::uint64_t(bytes),
                               name + ": decoding the " + std::to_string(w) + "x" + std::to_string(h) + " image");
    charge.bytes = std::uint64_t(bytes);
  }
  MipLevel base;
  base.width = w;
  base.height = h;
  base.texels.resize(std::size_t(w) * std::size_t(h));
  const std::size_t count = base.texels.size();
  int dw = 0, dh = 0, dn = 0;
  if (stbi_is_hdr_from_memory(data, size)) {
    if (!radianceDecoderTerminates(encoded))
      throw Error(name + ": cannot decode the image: corrupt run-length data in the Radiance HDR image");
    std::unique_ptr<float, StbFree> px(stbi_loadf_from_memory(data, size, &dw, &dh, &dn, 4));
    if (!px || dw != w || dh != h) throw Error(name + ": cannot decode the image: " + stbi_failure_reason());
    for (std::size_t i = 0; i < count; ++i)
      base.texels[i] = glm::vec4(px.get()[4 * i], px.get()[4 * i + 1], px.get()[4 * i + 2], px.get()[4 * i + 3]);
  } else if (stbi_is_16_bit_from_memory(data, size)) {
    // The file's own channel count, expanded here: stb 2.27 converts a 16-bit PNM to the
    // requested count as if it had 8 bits, returning a buffer half the size it reports
    // (found by texture_fuzz: a heap overflow reading it).
    std::unique_ptr<stbi_us, StbFree> px(stbi_load_16_from_memory(data, size, &dw, &dh, &dn, 0));
    if (!px || dw != w || dh != h || dn < 1 || dn > 4)
      throw Error(name + ": cannot decode the image: " + (px ? "unexpected channel count" : stbi_failure_reason()));
    const std::size_t n = std::size_t(dn);
    for (std::size_t i = 0; i < count; ++i) {
      const stbi_us* p = px.get() + n * i;
      const auto at = [&](std::size_t k) { return float(p[k]) / 65535.0f; };
      // grey, grey + alpha, RGB, RGBA
      glm::vec4 c = n == 1   ? glm::vec4(glm::vec3(at(0)), 1.0f)
                    : n == 2 ? glm::vec4(glm::vec3(at(0)), at(1))
                    : n == 3 ? glm::vec4(at(0), at(1), at(2), 1.0f)
                             : glm::vec4(at(0), at(1), at(2), at(3));
      if (colorSpace == ColorSpace::Srgb) c = glm::vec4(srgbDecode(glm::vec3(c)), c.w);
      base.texels[i] = c;
    }
  } else {
    std::unique_ptr<stbi_uc, StbFree> px(stbi_load_from_memory(data, size, &dw, &dh, &dn, 4));
    if (!px || dw != w || dh != h) throw Error(name + ": cannot decode the image: " + stbi_failure_reason());
    // 256 entries: every 8-bit code decoded once.
    std::array<float, 256> lut;
    for (int k = 0; k < 256; ++k)
      lut[std::size_t(k)] = colorSpace == ColorSpace::Srgb ? srgbDecode(float(k) / 255.0f) : float(k) / 255.0f;
    for (std::size_t i = 0; i < count; ++i) {
      const stbi_uc* p = px.get() + 4 * i;
      base.texels[i] = glm::vec4(lut[p[0]], lut[p[1]], lut[p[2]], float(p[3]) / 255.0f);
    }
  }
  Texture out;
  if (mipmaps) out.levels = buildMipChain(std::move(base));
  else out.levels.push_back(std::move(base));
  if (limits.render) {
    limits.render->refundBytes(charge.bytes);
    charge.bytes = 0;
    limits.render->chargeBytes(out.byteSize(), name + ": the decoded image");
  }
  return out;
}

Texture loadTexture(const ImageSource& image, ColorSpace colorSpace, const ImportLimits& limits, bool mipmaps) {
  if (!image.file.empty()) {
    const std::string data = readFileLimited(image.file, limits.maxBytes);
    return decodeTexture(std::span(reinterpret_cast<const unsigned char*>(data.data()), data.size()), colorSpace,
                         limits, image.file.string(), mipmaps);
  }
  return decodeTexture(image.encoded, colorSpace, limits, image.name.empty() ? "embedded image" : image.name, mipmaps);
}

}  // namespace shadelab::import
