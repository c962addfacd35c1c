// What the shading tests write their expectations in: a tangent frame, directions by angle,
// and glTF 2.0 Appendix B's GGX terms written out in double precision (a reference for
// shaders/shading/brdf.glsl independent of its float code).
#pragma once

#include <glm/vec3.hpp>

#include <cmath>
#include <numbers>

namespace shadelab::test {

constexpr double kPi = std::numbers::pi;

// The shading frame of the tests: normal +z, tangent +x, bitangent +y.
inline const glm::vec3 kN(0.0f, 0.0f, 1.0f);
inline const glm::vec3 kT(1.0f, 0.0f, 0.0f);
inline const glm::vec3 kB(0.0f, 1.0f, 0.0f);

inline double rad(double deg) { return deg * kPi / 180.0; }
// The unit vector at `deg` from +z in the xz-plane (positive toward +x).
inline glm::vec3 inXz(double deg) { return glm::vec3(float(std::sin(rad(deg))), 0.0f, float(std::cos(rad(deg)))); }

// The GGX (Trowbridge-Reitz) normal distribution at n.h, alpha = roughness^2.
inline double ggxD(double NoH, double alpha) {
  const double a2 = alpha * alpha;
  const double d = NoH * NoH * (a2 - 1.0) + 1.0;
  return a2 / (kPi * d * d);
}

// The height-correlated Smith visibility term V = G / (4 n.l n.v).
inline double smithV(double NoL, double NoV, double alpha) {
  const double a2 = alpha * alpha;
  return 0.5 / (NoL * std::sqrt(NoV * NoV * (1.0 - a2) + a2) + NoV * std::sqrt(NoL * NoL * (1.0 - a2) + a2));
}

}  // namespace shadelab::test
