#include <shadelab/shading/sampling.h>

#include <shadelab/core/error.h>
#include <shadelab/shading/shading.h>

#include <cmath>

namespace shadelab::shading {

vec2 hammersley(std::uint32_t i, std::uint32_t n) {
  SHADELAB_ASSERT(i < n, "shading::hammersley(): index out of range");
  std::uint32_t bits = i;
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  const double x = (double(i) + 0.5) / double(n);
  const double y = double(bits) * 0x1p-32;
  return vec2(float(x), float(y));
}

vec3 sampleCosineHemisphere(vec2 u) {
  const float r = std::sqrt(u.x);
  const float phi = 2.0f * SL_PI * u.y;
  return vec3(r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(1.0f - u.x, 0.0f)));
}

vec3 sampleGgxHalfVector(vec2 u, float alpha) {
  // tan^2(theta_h) = alpha^2 u / (1 - u), written through cos^2 to stay finite at u -> 1.
  const float a2 = alpha * alpha;
  const float cos2 = (1.0f - u.x) / (1.0f + (a2 - 1.0f) * u.x);
  const float cosTheta = std::sqrt(std::max(cos2, 0.0f));
  const float sinTheta = std::sqrt(std::max(1.0f - cos2, 0.0f));
  const float phi = 2.0f * SL_PI * u.y;
  return vec3(sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta);
}

vec3 sampleGgxVisibleNormal(vec3 v, float alpha, vec2 u) { return sampleGgxVisibleNormal(v, alpha, alpha, u); }

float lambdaGgx(vec3 v, float alphaX, float alphaY) {
  const float a2 = (alphaX * alphaX * v.x * v.x + alphaY * alphaY * v.y * v.y) / (v.z * v.z);
  return 0.5f * (std::sqrt(1.0f + a2) - 1.0f);
}

vec3 sampleGgxVisibleNormal(vec3 v, float alphaX, float alphaY, vec2 u) {
  // The view in the hemisphere configuration (alpha = 1), an orthonormal basis around it,
  // a point on the projected disk warped toward the visible half, then back to alpha.
  const vec3 vh = normalize(vec3(alphaX * v.x, alphaY * v.y, v.z));
  const float lensq = vh.x * vh.x + vh.y * vh.y;
  const vec3 t1 = lensq > 0.0f ? vec3(-vh.y, vh.x, 0.0f) / std::sqrt(lensq) : vec3(1.0f, 0.0f, 0.0f);
  const vec3 t2 = cross(vh, t1);
  const float r = std::sqrt(u.x);
  const float phi = 2.0f * SL_PI * u.y;
  const float p1 = r * std::cos(phi);
  const float s = 0.5f * (1.0f + vh.z);
  const float p2 = (1.0f - s) * std::sqrt(std::max(1.0f - p1 * p1, 0.0f)) + s * r * std::sin(phi);
  const vec3 nh = p1 * t1 + p2 * t2 + std::sqrt(std::max(1.0f - p1 * p1 - p2 * p2, 0.0f)) * vh;
  return normalize(vec3(alphaX * nh.x, alphaY * nh.y, std::max(nh.z, 0.0f)));
}

}  // namespace shadelab::shading
