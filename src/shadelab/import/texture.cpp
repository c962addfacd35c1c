#include <shadelab/import/texture.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/import/budget.h>
#include <shadelab/import/paths.h>
#include <shadelab/scene/budget.h>

#include <stb/stb_image.h>

#include <array>
#include <cstdint>
#include <limits>
#include <memory>

namespace shadelab::import {

namespace {

struct StbFree {
  void operator()(void* p) const { stbi_image_free(p); }
};

}  // namespace

Texture decodeTexture(std::span<const unsigned char> encoded, ColorSpace colorSpace,
                      const ImportLimits& limits, const std::string& name, bool mipmaps) {
  if (encoded.empty()) throw Error(name + ": empty image");
  if (encoded.size() > std::size_t(std::numeric_limits<int>::max()))
    throw Error(name + ": image larger than 2 GB");
  const auto* data = encoded.data();
  const int size = int(encoded.size());
  int w = 0, h = 0, n = 0;
  // The header alone first: the size is checked before stb allocates the pixels.
  if (!stbi_info_from_memory(data, size, &w, &h, &n))
    throw Error(name + ": cannot decode the image: " + stbi_failure_reason());
  if (w <= 0 || h <= 0 || w > limits.maxTextureSize || h > limits.maxTextureSize)
    throw Error(name + ": image is " + std::to_string(w) + "x" + std::to_string(h) +
                "; the limit is " + std::to_string(limits.maxTextureSize) + " per side");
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
    limits.render->chargeBytes(std::uint64_t(bytes), name + ": decoding the " + std::to_string(w) + "x" +
                                                         std::to_string(h) + " image");
    charge.bytes = std::uint64_t(bytes);
  }
  MipLevel base;
  base.width = w;
  base.height = h;
  base.texels.resize(std::size_t(w) * std::size_t(h));
  const std::size_t count = base.texels.size();
  int dw = 0, dh = 0, dn = 0;
  if (stbi_is_hdr_from_memory(data, size)) {
    std::unique_ptr<float, StbFree> px(stbi_loadf_from_memory(data, size, &dw, &dh, &dn, 4));
    if (!px || dw != w || dh != h) throw Error(name + ": cannot decode the image: " + stbi_failure_reason());
    for (std::size_t i = 0; i < count; ++i)
      base.texels[i] = glm::vec4(px.get()[4 * i], px.get()[4 * i + 1], px.get()[4 * i + 2], px.get()[4 * i + 3]);
  } else if (stbi_is_16_bit_from_memory(data, size)) {
    std::unique_ptr<stbi_us, StbFree> px(stbi_load_16_from_memory(data, size, &dw, &dh, &dn, 4));
    if (!px || dw != w || dh != h) throw Error(name + ": cannot decode the image: " + stbi_failure_reason());
    for (std::size_t i = 0; i < count; ++i) {
      glm::vec4 c;
      for (int k = 0; k < 4; ++k) c[k] = float(px.get()[4 * i + std::size_t(k)]) / 65535.0f;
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
