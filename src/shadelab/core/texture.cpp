#include <shadelab/core/texture.h>

#include <shadelab/core/error.h>

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>

namespace shadelab {

std::size_t Texture::byteSize() const {
  std::size_t n = 0;
  for (const MipLevel& l : levels) n += l.texels.size() * sizeof(glm::vec4);
  return n;
}

namespace {

// Weights of the input texels under each output texel along one axis: output i covers
// input [i * in / out, (i + 1) * in / out).
struct Tap {
  int index;
  float weight;
};
std::vector<std::vector<Tap>> boxTaps(int in, int out) {
  std::vector<std::vector<Tap>> taps{std::size_t(out)};
  const double scale = double(in) / double(out);
  for (int i = 0; i < out; ++i) {
    const double lo = i * scale, hi = (i + 1) * scale;
    for (int k = int(std::floor(lo)); k < int(std::ceil(hi)) && k < in; ++k) {
      const double w = std::min(hi, double(k + 1)) - std::max(lo, double(k));
      if (w > 0.0) taps[std::size_t(i)].push_back({k, float(w / scale)});
    }
  }
  return taps;
}

int wrapIndex(int i, int size, Wrap mode) {
  if (unsigned(i) < unsigned(size)) return i;  // inside: every mode keeps it
  switch (mode) {
    case Wrap::ClampToEdge: return std::clamp(i, 0, size - 1);
    case Wrap::MirroredRepeat: {
      const int period = 2 * size;
      int m = i % period;
      if (m < 0) m += period;
      return m < size ? m : period - 1 - m;
    }
    case Wrap::Repeat:
    default: {
      int m = i % size;
      return m < 0 ? m + size : m;
    }
  }
}

}  // namespace

MipLevel downsample(const MipLevel& level) {
  MipLevel out;
  out.width = std::max(1, level.width / 2);
  out.height = std::max(1, level.height / 2);
  const auto tx = boxTaps(level.width, out.width);
  const auto ty = boxTaps(level.height, out.height);
  out.texels.assign(std::size_t(out.width) * std::size_t(out.height), glm::vec4(0.0f));
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      glm::vec4 sum(0.0f);
      for (const Tap& a : ty[std::size_t(y)])
        for (const Tap& b : tx[std::size_t(x)]) sum += (a.weight * b.weight) * level.at(b.index, a.index);
      out.texels[std::size_t(y) * std::size_t(out.width) + std::size_t(x)] = sum;
    }
  return out;
}

std::vector<MipLevel> buildMipChain(MipLevel base) {
  std::vector<MipLevel> chain;
  chain.push_back(std::move(base));
  while (chain.back().width > 1 || chain.back().height > 1) chain.push_back(downsample(chain.back()));
  return chain;
}

BilinearTaps bilinearTaps(const MipLevel& level, glm::vec2 uv, Wrap wrapS, Wrap wrapT) {
  const float x = uv.x * float(level.width) - 0.5f;
  const float y = uv.y * float(level.height) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  // Coordinates far outside [0, 1] are reduced first so the int conversion cannot overflow:
  // by a multiple of both wrap periods (size, 2 size), or by clamping just past the edge.
  // (Below 2^24 the float is a whole number that converts exactly.)
  auto toInt = [](float f, int size, Wrap mode) {
    if (mode == Wrap::ClampToEdge) return int(std::clamp(f, -1.0f, float(size)));
    if (std::abs(f) < 16777216.0f) return int(f);
    return int(std::fmod(double(f), 4.0 * double(size)));
  };
  const int x0 = toInt(fx0, level.width, wrapS), y0 = toInt(fy0, level.height, wrapT);
  BilinearTaps t;
  t.i0 = wrapIndex(x0, level.width, wrapS);
  t.i1 = wrapIndex(x0 + 1, level.width, wrapS);
  t.j0 = wrapIndex(y0, level.height, wrapT);
  t.j1 = wrapIndex(y0 + 1, level.height, wrapT);
  t.ax = x - fx0;
  t.ay = y - fy0;
  return t;
}

glm::vec4 sampleBilinear(const MipLevel& level, glm::vec2 uv, Wrap wrapS, Wrap wrapT) {
  return sampleBilinearTaps(level, bilinearTaps(level, uv, wrapS, wrapT));
}

TrilinearTaps trilinearTaps(const Texture& texture, glm::vec2 uv, float lod, Wrap wrapS, Wrap wrapT) {
  SHADELAB_ASSERT(!texture.levels.empty(), "trilinearTaps(): the texture has no levels");
  const int last = int(texture.levels.size()) - 1;
  const float l = std::isfinite(lod) ? std::clamp(lod, 0.0f, float(last)) : (lod > 0.0f ? float(last) : 0.0f);
  TrilinearTaps t;
  t.level = int(std::floor(l));
  t.t = l - float(t.level);
  t.two = t.level < last && t.t != 0.0f;
  t.taps[0] = bilinearTaps(texture.levels[std::size_t(t.level)], uv, wrapS, wrapT);
  if (t.two) t.taps[1] = bilinearTaps(texture.levels[std::size_t(t.level + 1)], uv, wrapS, wrapT);
  return t;
}

glm::vec4 sampleTaps(const Texture& texture, const TrilinearTaps& t) {
  return sampleTaps(texture, t.level, t.two, t.t, t.taps[0], t.taps[1]);
}

glm::vec4 sampleTrilinear(const Texture& texture, glm::vec2 uv, float lod, Wrap wrapS, Wrap wrapT) {
  return sampleTaps(texture, trilinearTaps(texture, uv, lod, wrapS, wrapT));
}

bool sameLevelSizes(const Texture& a, const Texture& b) {
  if (a.levels.size() != b.levels.size()) return false;
  for (std::size_t k = 0; k < a.levels.size(); ++k)
    if (a.levels[k].width != b.levels[k].width || a.levels[k].height != b.levels[k].height) return false;
  return true;
}

}  // namespace shadelab
