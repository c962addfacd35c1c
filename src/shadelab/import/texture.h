// Texture images of model files: decoded with stb_image (PNG, JPEG, BMP, TGA, GIF, PSD, HDR,
// PNM) into linear float RGBA and a box-filtered mip chain (core/texture.h holds the types,
// the mip filter and the samplers both backends use).
//
// UV convention: (0, 0) is the first texel of the image's first (top) row, glTF's
// convention; the OBJ loader flips v (v' = 1 - v) so that every imported mesh uses it.
#pragma once

#include <shadelab/core/texture.h>
#include <shadelab/import/model.h>

#include <span>
#include <string>
#include <vector>

namespace shadelab::import {

// Decodes an encoded image. `colorSpace` Srgb decodes 8- and 16-bit RGB through the sRGB
// curve; HDR (Radiance .hdr) images are linear already. Refuses, with Error(BadInput)
// "<name>: ...", an image stb_image cannot read, one wider or taller than
// limits.maxTextureSize, or one whose mip chain would exceed limits.maxBytes. With
// limits.render set, the decoded texels are charged to that render's budget first (a
// scene::BudgetExceeded when they do not fit). `mipmaps` false keeps only level 0.
Texture decodeTexture(std::span<const unsigned char> encoded, ColorSpace colorSpace, const ImportLimits& limits,
                      const std::string& name, bool mipmaps = true);

// The image's file (read within limits.maxBytes) or embedded bytes, then decodeTexture().
Texture loadTexture(const ImageSource& image, ColorSpace colorSpace, const ImportLimits& limits, bool mipmaps = true);

}  // namespace shadelab::import
