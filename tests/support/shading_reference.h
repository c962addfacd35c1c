// What the shading tests write their expectations in: a tangent frame, directions by angle,
// and glTF 2.0 Appendix B's GGX terms written out in double precision (a reference for
// shaders/shading/brdf.glsl independent of its float code).
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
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

// The F0 of a dielectric of index of refraction `ior` in air (KHR_materials_ior:
// ((ior - outside_ior) / (ior + outside_ior))^2 with outside_ior = 1; 1 for ior 0).
inline double iorF0(double ior) { return ((ior - 1.0) / (ior + 1.0)) * ((ior - 1.0) / (ior + 1.0)); }

// glTF 2.0 Appendix B.3.5 (the complete model, as revised in 2024: KhronosGroup/glTF PR 2392)
// with KHR_materials_specular's fresnel_mix(f0_color, ior, weight, base, layer) (its README,
// "Implementation"), composed as the specifications write them, in double precision and
// without the algebra brdf.glsl uses:
//   metal_brdf      = conductor_fresnel(f0 = baseColor, bsdf = specular_brdf(alpha))
//   dielectric_brdf = fresnel_mix(f0_color, ior, weight, base = diffuse_brdf(baseColor),
//                                 layer = specular_brdf(alpha))
//   fresnel_mix     = (1 - weight max_value(fr)) base + weight fr layer,
//                     fr = f0 + (1 - f0) (1 - |v.h|)^5, f0 = min(F0(ior) f0_color, 1)
//   material        = mix(dielectric_brdf, metal_brdf, metallic)
// with Schlick's Fresnel (B.3.5's implementation) and alpha = roughness^2; `dielectricF0` is
// F0(ior) (iorF0; 0.04 for the core's ior 1.5). The BRDF itself: multiply by n.l for what
// evalReflection returns. 0 where n.l or n.v <= 0 (the Heaviside factors of B.3.2).
inline glm::dvec3 gltfSpecularBrdf(glm::dvec3 baseColor, double metallic, double roughness, double dielectricF0,
                                   glm::dvec3 f0Color, double weight, glm::dvec3 n, glm::dvec3 l, glm::dvec3 v) {
  const double NoL = glm::dot(n, l), NoV = glm::dot(n, v);
  if (NoL <= 0.0 || NoV <= 0.0) return glm::dvec3(0.0);
  const glm::dvec3 h = glm::normalize(l + v);
  const double NoH = glm::dot(n, h), VoH = glm::dot(v, h);
  const double alpha = roughness * roughness;
  const double specularBrdf = smithV(NoL, NoV, alpha) * ggxD(NoH, alpha);
  const double schlick = std::pow(1.0 - std::abs(VoH), 5.0);
  glm::dvec3 fr;
  for (int c = 0; c < 3; ++c) {
    const double f0 = std::min(dielectricF0 * f0Color[c], 1.0);
    fr[c] = f0 + (1.0 - f0) * schlick;
  }
  const double frMax = std::max({fr.x, fr.y, fr.z});
  glm::dvec3 result;
  for (int c = 0; c < 3; ++c) {
    const double metalBrdf = specularBrdf * (baseColor[c] + (1.0 - baseColor[c]) * schlick);
    const double dielectricBrdf = (1.0 - weight * frMax) * (baseColor[c] / kPi) + weight * fr[c] * specularBrdf;
    result[c] = (1.0 - metallic) * dielectricBrdf + metallic * metalBrdf;
  }
  return result;
}

// The core metallic-roughness model: gltfSpecularBrdf with f0_color 1 and weight 1 (where
// max_value(fr) is fr itself); `dielectricF0` 0.04 (ior 1.5) unless given (shadelab's
// `reflectance`: 0.16 reflectance^2).
inline glm::dvec3 gltfMetallicRoughnessBrdf(glm::dvec3 baseColor, double metallic, double roughness, glm::dvec3 n,
                                           glm::dvec3 l, glm::dvec3 v, double dielectricF0 = 0.04) {
  return gltfSpecularBrdf(baseColor, metallic, roughness, dielectricF0, glm::dvec3(1.0), 1.0, n, l, v);
}

}  // namespace shadelab::test
