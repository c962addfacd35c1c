// Texture images as both backends see them: linear float RGBA mip chains and the
// GL-conformant lookups (OpenGL 3.3 core specification, sections 3.8.8 and 3.8.9: texel
// centres at (i + 0.5) / size, GL_LINEAR and GL_LINEAR_MIPMAP_LINEAR), so the CPU backend
// samples exactly as the GL one filters an uploaded copy of the same levels. Decoding image
// files is the import layer's (import/texture.h); the level of detail for a pixel is
// computed by shaders/shading/texture.glsl (shared by both backends).
//
// UV convention: (0, 0) is the first texel of the image's first (top) row, glTF's
// convention. Upload the levels top row first and GL samples them with the same coordinates.
#pragma once

#include <shadelab/core/memory.h>

#include <glm/common.hpp>
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <cstddef>
#include <vector>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace shadelab {

// GL_REPEAT, GL_CLAMP_TO_EDGE, GL_MIRRORED_REPEAT.
enum class Wrap { Repeat, ClampToEdge, MirroredRepeat };

struct MipLevel {
  int width = 0;
  int height = 0;
  // Row 0 is the image's top row. Large levels lie on huge pages (core/memory.h): a textured
  // model's maps are read all over at every frame, and on 4 KiB pages most texel reads of
  // a 2048 x 2048 map also missed the TLB.
  std::vector<glm::vec4, DefaultInitAllocator<glm::vec4>> texels;
  const glm::vec4& at(int x, int y) const { return texels[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
};

// Level 0 at full size, each next level max(1, floor(size / 2)) per axis (GL's sizes), down
// to 1x1, or level 0 alone for a texture sampled without mipmaps. RGB is linear; alpha is
// straight (not premultiplied).
struct Texture {
  std::vector<MipLevel> levels;
  std::size_t byteSize() const;
};

// The next level: each output texel the area-weighted mean of the input texels its
// footprint covers (a box filter with exact fractional weights, so odd sizes lose nothing).
MipLevel downsample(const MipLevel& level);

// The whole chain from `base` down to 1x1.
std::vector<MipLevel> buildMipChain(MipLevel base);

// Where GL_LINEAR reads one level: texel columns i0, i1 and rows j0, j1 (wrapped) and the
// weights of i1 and j1.
// (Not initialized: trilinearTaps writes what it uses, for every pixel of every map.)
struct BilinearTaps {
  int i0, i1, j0, j1;
  float ax, ay;
};
// Where GL_LINEAR_MIPMAP_LINEAR reads: level `level` and, when `two`, level + 1 blended by t.
// The same for every texture with the same level sizes and wrap modes, so that textures
// sampled alike at one pixel (a glTF material's maps) share them.
struct TrilinearTaps {
  int level;
  bool two;
  float t;
  BilinearTaps taps[2];
};

// GL_LINEAR's taps on one level (sampleBilinear's first part).
BilinearTaps bilinearTaps(const MipLevel& level, glm::vec2 uv, Wrap wrapS, Wrap wrapT);

// GL_LINEAR's blend of the four texels at `t` (sampleBilinear's second part): glm::mix along
// x, then y. Inline, for the textured lanes' reads.
inline glm::vec4 sampleBilinearTaps(const MipLevel& level, const BilinearTaps& t) {
#if defined(__SSE2__)
  // glm::mix(x, y, a) = x (1 - a) + y a, four channels at once (the same operations).
  const auto mix4 = [](__m128 x, __m128 y, float a) {
    return _mm_add_ps(_mm_mul_ps(x, _mm_set1_ps(1.0f - a)), _mm_mul_ps(y, _mm_set1_ps(a)));
  };
  const auto texel = [&](int i, int j) { return _mm_loadu_ps(&level.at(i, j).x); };
  const __m128 top = mix4(texel(t.i0, t.j0), texel(t.i1, t.j0), t.ax);
  const __m128 bottom = mix4(texel(t.i0, t.j1), texel(t.i1, t.j1), t.ax);
  glm::vec4 r;
  _mm_storeu_ps(&r.x, mix4(top, bottom, t.ay));
  return r;
#else
  const glm::vec4 top = glm::mix(level.at(t.i0, t.j0), level.at(t.i1, t.j0), t.ax);
  const glm::vec4 bottom = glm::mix(level.at(t.i0, t.j1), level.at(t.i1, t.j1), t.ax);
  return glm::mix(top, bottom, t.ay);
#endif
}

// GL_LINEAR on one level: texel (i, j) has its centre at ((i + 0.5) / w, (j + 0.5) / h);
// the four nearest centres are blended with weights frac(u w - 0.5), frac(v h - 0.5).
glm::vec4 sampleBilinear(const MipLevel& level, glm::vec2 uv, Wrap wrapS, Wrap wrapT);

// GL_LINEAR_MIPMAP_LINEAR at an explicit level of detail (GLSL textureLod): `lod` clamped to
// [0, levels - 1] (+inf: the last level; -inf and NaN: level 0), levels floor(lod) and floor(lod) + 1 sampled bilinearly
// and blended by frac(lod). The lod of a pixel is textureLodFromDerivatives() in
// shaders/shading/texture.glsl (GL 3.3 eq. 3.18 with the isotropic choice of eq. 3.19).
glm::vec4 sampleTrilinear(const Texture& texture, glm::vec2 uv, float lod, Wrap wrapS, Wrap wrapT);
// sampleTrilinear in two parts: where it reads, then the read.
TrilinearTaps trilinearTaps(const Texture& texture, glm::vec2 uv, float lod, Wrap wrapS, Wrap wrapT);
glm::vec4 sampleTaps(const Texture& texture, const TrilinearTaps& taps);
// sampleTaps from its parts (inline).
inline glm::vec4 sampleTaps(const Texture& texture, int level, bool two, float t, const BilinearTaps& lower,
                            const BilinearTaps& upper) {
  const glm::vec4 a = sampleBilinearTaps(texture.levels[std::size_t(level)], lower);
  if (!two) return a;
  return glm::mix(a, sampleBilinearTaps(texture.levels[std::size_t(level + 1)], upper), t);
}
// Asks the CPU to bring a texel sampleTaps will read into its L2 cache.
inline void prefetchTexel(const glm::vec4* texel) {
#if defined(__SSE2__)
  _mm_prefetch(reinterpret_cast<const char*>(texel), _MM_HINT_T1);
#else
  (void)texel;
#endif
}
// Whether trilinearTaps is the same for both at every uv and lod (their levels' sizes agree).
bool sameLevelSizes(const Texture& a, const Texture& b);

}  // namespace shadelab
