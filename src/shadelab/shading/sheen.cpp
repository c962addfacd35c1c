#include <shadelab/shading/sheen.h>

#include <shadelab/core/error.h>
#include <shadelab/shading/shading.h>
#include <shadelab/shading/table_build.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

namespace shadelab::shading {

std::vector<float> computeSheenAlbedoTable() {
  return computeTable(kSheenAlbedoTableSize, 1, [](float NoV, float roughness, float* out) {
    *out = float(integrateSheenAlbedo(NoV, roughness, kSheenAlbedoTableSteps));
  });
}

double integrateSheenAlbedo(float NoV, float sheenRoughness, int steps) {
  SHADELAB_ASSERT(steps > 0, "shading::integrateSheenAlbedo(): steps must be > 0");
  SHADELAB_ASSERT(NoV > 0.0f && NoV <= 1.0f, "shading::integrateSheenAlbedo(): NoV must be in (0, 1]");
  const float alpha = sheenAlpha(sheenRoughness);
  const double sinV = std::sqrt(std::max(1.0 - double(NoV) * double(NoV), 0.0));
  // D_Charlie is sin(theta_h)^(1/alpha): below sin = 1e-7^alpha it is under 1e-7 of its peak,
  // and the polar steps start there (for small alpha, a band just under the horizon).
  const double theta0 = std::asin(std::min(std::pow(1e-7, double(alpha)), 1.0));
  const double dTheta = (0.5 * std::numbers::pi - theta0) / double(steps), dPhi = std::numbers::pi / double(steps);
  const float lambdaV = charlieLambda(NoV, alpha);  // brdf.glsl's V_Charlie, its n.v half hoisted
  double sum = 0.0;
  for (int a = 0; a < steps; ++a) {
    const double theta = theta0 + (double(a) + 0.5) * dTheta;
    const double sinH = std::sin(theta), cosH = std::cos(theta);
    const double d = D_Charlie(float(cosH), alpha);
    for (int b = 0; b < steps; ++b) {
      const double phi = (double(b) + 0.5) * dPhi;  // [0, pi], twice: symmetric about the n-v plane
      const double VoH = sinV * sinH * std::cos(phi) + double(NoV) * cosH;
      const double NoL = 2.0 * VoH * cosH - double(NoV);  // l = 2 (v.h) h - v
      if (VoH <= 0.0 || NoL <= 0.0) continue;
      const double v = 1.0 / ((1.0 + lambdaV + charlieLambda(float(NoL), alpha)) * (4.0 * double(NoV) * NoL));
      // sheenLobe's D V (n.l), the Jacobian dl = 4 (v.h) dh, dh = sin(theta) dtheta dphi.
      sum += d * v * NoL * 4.0 * VoH * sinH;
    }
  }
  return 2.0 * sum * dTheta * dPhi;
}

}  // namespace shadelab::shading
