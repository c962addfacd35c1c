#include <shadelab/core/color.h>

#include <shadelab/core/image.h>

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>

namespace shadelab {

float srgbEncode(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

float srgbDecode(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x <= 0.04045f ? x / 12.92f : std::pow((x + 0.055f) / 1.055f, 2.4f);
}

glm::vec3 srgbEncode(glm::vec3 c) { return {srgbEncode(c.x), srgbEncode(c.y), srgbEncode(c.z)}; }
glm::vec3 srgbDecode(glm::vec3 c) { return {srgbDecode(c.x), srgbDecode(c.y), srgbDecode(c.z)}; }

std::optional<ToneMap> parseToneMap(std::string_view name) {
  if (name == "clamp") return ToneMap::Clamp;
  if (name == "reinhard") return ToneMap::Reinhard;
  if (name == "aces") return ToneMap::Aces;
  if (name == "pbr-neutral") return ToneMap::PbrNeutral;
  return std::nullopt;
}

std::string_view toString(ToneMap t) {
  switch (t) {
    case ToneMap::Clamp: return "clamp";
    case ToneMap::Reinhard: return "reinhard";
    case ToneMap::Aces: return "aces";
    case ToneMap::PbrNeutral: return "pbr-neutral";
  }
  return "clamp";
}

namespace {

// Khronos PBR Neutral (https://github.com/KhronosGroup/ToneMapping, PBR_Neutral.md).
glm::vec3 pbrNeutral(glm::vec3 color) {
  const float startCompression = 0.8f - 0.04f;
  const float desaturation = 0.15f;
  const float x = std::min(color.x, std::min(color.y, color.z));
  const float offset = x < 0.08f ? x - 6.25f * x * x : 0.04f;
  color -= offset;
  const float peak = std::max(color.x, std::max(color.y, color.z));
  if (peak < startCompression) return color;
  const float d = 1.0f - startCompression;
  const float newPeak = 1.0f - d * d / (peak + d - startCompression);
  color *= newPeak / peak;
  const float g = 1.0f - 1.0f / (desaturation * (peak - newPeak) + 1.0f);
  return glm::mix(color, glm::vec3(newPeak), g);
}

}  // namespace

glm::vec3 toneMap(glm::vec3 c, ToneMap op, float exposure) {
  // Capped where every operator gives 1 already: ACES squares its input, which overflows
  // (inf / inf) above about 1.8e19.
  c = glm::clamp(c * exposure, glm::vec3(0.0f), glm::vec3(1e18f));
  switch (op) {
    case ToneMap::Clamp: break;
    case ToneMap::Reinhard: c = c / (glm::vec3(1.0f) + c); break;
    case ToneMap::Aces: c = (c * (2.51f * c + 0.03f)) / (c * (2.43f * c + 0.59f) + 0.14f); break;
    case ToneMap::PbrNeutral: c = pbrNeutral(c); break;
  }
  return glm::clamp(c, glm::vec3(0.0f), glm::vec3(1.0f));
}

void applyOutputTransform(Image& image, ToneMap op, float exposure, Encoding encoding) {
  for (glm::vec4& p : image.pixels()) {
    glm::vec3 c = toneMap(glm::vec3(p), op, exposure);
    if (encoding == Encoding::Srgb) c = srgbEncode(c);
    p = glm::vec4(c, std::clamp(p.w, 0.0f, 1.0f));
  }
}

float luminance(glm::vec3 c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

}  // namespace shadelab
