#include <shadelab/shading/energy.h>

#include <shadelab/core/error.h>
#include <shadelab/shading/sampling.h>
#include <shadelab/shading/shading.h>
#include <shadelab/shading/table_build.h>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace shadelab::shading {

std::vector<float> computeGgxSpecularAlbedoTable() {
  return computeTable(kGgxAlbedoTableSize, 1, [](float NoV, float roughness, float* out) {
    *out = integrateGgxSpecularAlbedo(NoV, roughness, kGgxAlbedoTableSamples);
  });
}

float integrateGgxSpecularAlbedo(float NoV, float roughness, int samples) {
  SHADELAB_ASSERT(samples > 0, "shading::integrateGgxSpecularAlbedo(): samples must be > 0");
  SHADELAB_ASSERT(NoV > 0.0f && NoV <= 1.0f, "shading::integrateGgxSpecularAlbedo(): NoV must be in (0, 1]");
  const float alpha = ggxAlpha(roughness);
  const float a2 = alpha * alpha;
  const vec3 v(std::sqrt(std::max(1.0f - NoV * NoV, 0.0f)), 0.0f, NoV);
  // Visible-normal sampling: pdf_l = G1(v) D / (4 n.v), so each sample weighs
  // D V (n.l) / pdf_l = 4 V (n.l) (n.v) / G1(v), i.e. G2 / G1(v), which is bounded by 1 and
  // keeps the grazing rows accurate (plain D (n.h) sampling converges slowly there).
  const double lambdaTerm = std::sqrt(double(a2) + (1.0 - double(a2)) * double(NoV) * double(NoV));
  const double invG1 = (double(NoV) + lambdaTerm) / (2.0 * double(NoV));  // Heitz 2014 eq. 72
  double sum = 0.0;
  for (int k = 0; k < samples; ++k) {
    const vec3 h = sampleGgxVisibleNormal(v, alpha, hammersley(std::uint32_t(k), std::uint32_t(samples)));
    const float VoH = dot(v, h);
    const vec3 l = 2.0f * VoH * h - v;
    if (l.z <= 0.0f) continue;
    sum += 4.0 * double(V_SmithGGXCorrelated(NoV, l.z, alpha)) * double(l.z) * double(NoV) * invG1;
  }
  return float(sum / double(samples));
}

}  // namespace shadelab::shading
