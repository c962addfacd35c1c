#include <shadelab/shading/dfg.h>

#include <shadelab/core/error.h>
#include <shadelab/shading/sampling.h>
#include <shadelab/shading/shading.h>
#include <shadelab/shading/table_build.h>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace shadelab::shading {

std::vector<float> computeDfgTable() {
  return computeTable(kDfgTableSize, 3, [](float NoV, float roughness, float* out) {
    const vec3 e = integrateDfg(NoV, roughness, kDfgTableSamples);
    out[0] = e.x;
    out[1] = e.y;
    out[2] = e.z;
  });
}

vec3 integrateDfg(float NoV, float roughness, int samples) {
  SHADELAB_ASSERT(samples > 0, "shading::integrateDfg(): samples must be > 0");
  SHADELAB_ASSERT(NoV > 0.0f && NoV <= 1.0f, "shading::integrateDfg(): NoV must be in (0, 1]");
  const float alpha = ggxAlpha(roughness);
  const float a2 = alpha * alpha;
  const vec3 v(std::sqrt(std::max(1.0f - NoV * NoV, 0.0f)), 0.0f, NoV);
  // Visible normals: each sample weighs D V (n.l) / pdf_l = G2 / G1(v) (energy.cpp).
  const double lambdaTerm = std::sqrt(double(a2) + (1.0 - double(a2)) * double(NoV) * double(NoV));
  const double invG1 = (double(NoV) + lambdaTerm) / (2.0 * double(NoV));  // Heitz 2014 eq. 72
  double a = 0.0, b = 0.0, c = 0.0;
  for (int k = 0; k < samples; ++k) {
    const vec2 u = hammersley(std::uint32_t(k), std::uint32_t(samples));
    const vec3 h = sampleGgxVisibleNormal(v, alpha, u);
    const float VoH = dot(v, h);
    const vec3 l = 2.0f * VoH * h - v;
    if (l.z > 0.0f) {
      const double w = 4.0 * double(V_SmithGGXCorrelated(NoV, l.z, alpha)) * double(l.z) * double(NoV) * invG1;
      const double fc = std::pow(1.0 - double(std::clamp(VoH, 0.0f, 1.0f)), 5.0);
      a += (1.0 - fc) * w;
      b += fc * w;
    }
    // Cosine-weighted l: (1/pi) integral of (1 - Fc) (n.l) dl is the mean of 1 - Fc.
    const vec3 ld = sampleCosineHemisphere(u);
    const float VoHd = std::clamp(dot(v, normalize(ld + v)), 0.0f, 1.0f);
    c += 1.0 - std::pow(1.0 - double(VoHd), 5.0);
  }
  return vec3(float(a / double(samples)), float(b / double(samples)), float(c / double(samples)));
}

}  // namespace shadelab::shading
