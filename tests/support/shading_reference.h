// What the shading tests write their expectations in: a tangent frame, directions by angle,
// glTF 2.0 Appendix B's GGX terms and whole reflection models written out in double
// precision from their papers (a reference for shaders/shading/brdf.glsl independent of its
// float code).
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

// glTF 2.0 Appendix B's metallic-roughness BRDF (B.3.5 as revised in 2024) times n.l, with KHR_materials_anisotropy's
// anisotropic GGX (alpha_t = mix(alpha, 1, anisotropy^2) along t, alpha_b = alpha, for
// anisotropy >= 0) and the specular lobe scaled by 1 + F0 compensation (Filament's energy
// compensation; 0: none). n, t, b orthonormal; l, v unit.
struct CookTorranceParameters {
  glm::dvec3 baseColor{0.8};
  double metallic = 0.0, roughness = 0.5, reflectance = 0.5, anisotropy = 0.0;
};
inline glm::dvec3 cookTorranceTimesCosine(const CookTorranceParameters& m, glm::dvec3 n, glm::dvec3 t, glm::dvec3 b,
                                          glm::dvec3 l, glm::dvec3 v, double compensation = 0.0) {
  const double NoL = glm::dot(n, l), NoV = glm::dot(n, v);
  if (NoL <= 0.0 || NoV <= 0.0) return glm::dvec3(0.0);
  const glm::dvec3 h = glm::normalize(l + v);
  const double alpha = m.roughness * m.roughness;
  const glm::dvec3 f0 = glm::mix(glm::dvec3(0.16 * m.reflectance * m.reflectance), m.baseColor, m.metallic);
  const glm::dvec3 F = f0 + (glm::dvec3(1.0) - f0) * std::pow(1.0 - std::clamp(glm::dot(v, h), 0.0, 1.0), 5.0);
  const double at = alpha + (1.0 - alpha) * m.anisotropy * m.anisotropy, ab = alpha;
  const double th = glm::dot(t, h) / at, bh = glm::dot(b, h) / ab, nh = glm::dot(n, h);
  const double D = 1.0 / (kPi * at * ab * (th * th + bh * bh + nh * nh) * (th * th + bh * bh + nh * nh));
  const auto lambda = [&](glm::dvec3 w) {
    const double tw = at * glm::dot(t, w), bw = ab * glm::dot(b, w), nw = glm::dot(n, w);
    return std::sqrt(tw * tw + bw * bw + nw * nw);
  };
  const double V = 0.5 / (NoL * lambda(v) + NoV * lambda(l));
  // The diffuse lobe under the dielectric's Fresnel only (Appendix B.3.5 as revised in 2024).
  const double f0d = 0.16 * m.reflectance * m.reflectance;
  const double Fd = f0d + (1.0 - f0d) * std::pow(1.0 - std::clamp(glm::dot(v, h), 0.0, 1.0), 5.0);
  const glm::dvec3 diffuse = (1.0 - Fd) * m.baseColor * (1.0 - m.metallic) / kPi;
  const glm::dvec3 specular = F * D * V * (glm::dvec3(1.0) + f0 * compensation);
  return (diffuse + specular) * NoL;
}

// The directional albedo E_ss(n.v) of the single-scattering GGX lobe (F = 1, isotropic):
// the integral of D V (n.l) over the hemisphere of l, by the midpoint rule in the half
// vector's polar angle (cosine-spaced) and azimuth, dl = 4 (v.h) dh.
inline double ggxDirectionalAlbedo(double NoV, double roughness) {
  const double alpha = roughness * roughness, a2 = alpha * alpha;
  const glm::dvec3 v(std::sqrt(1.0 - NoV * NoV), 0.0, NoV);
  constexpr int kTheta = 512, kPhi = 256;
  double sum = 0.0;
  for (int i = 0; i < kTheta; ++i) {
    const double cosT = (i + 0.5) / kTheta, sinT = std::sqrt(1.0 - cosT * cosT);
    for (int j = 0; j < kPhi; ++j) {
      const double phi = 2.0 * kPi * (j + 0.5) / kPhi;
      const glm::dvec3 h(sinT * std::cos(phi), sinT * std::sin(phi), cosT);
      const double VoH = glm::dot(v, h);
      if (VoH <= 0.0) continue;
      const glm::dvec3 l = 2.0 * VoH * h - v;
      if (l.z <= 0.0) continue;
      // D(h) dh with dh = d(cos theta) d(phi), and dl = 4 (v.h) dh.
      const double d = cosT * cosT * (a2 - 1.0) + 1.0;
      sum += a2 / (kPi * d * d) * smithV(l.z, NoV, alpha) * l.z * 4.0 * VoH;
    }
  }
  return sum * (1.0 / kTheta) * (2.0 * kPi / kPhi);
}

// Ward 1992, "Measuring and Modeling Anisotropic Reflection", eq. 5 times n.l:
// rho_d/pi + rho_s exp(-tan^2(delta) (cos^2(phi)/ax^2 + sin^2(phi)/ay^2)) /
// (4 pi ax ay sqrt(cos(theta_i) cos(theta_o))), delta the half vector's angle from n, phi its
// azimuth from t.
inline glm::dvec3 wardTimesCosine(glm::dvec3 diffuse, glm::dvec3 specular, double ax, double ay, glm::dvec3 n,
                                  glm::dvec3 t, glm::dvec3 b, glm::dvec3 l, glm::dvec3 v) {
  const double NoL = glm::dot(n, l), NoV = glm::dot(n, v);
  if (NoL <= 0.0 || NoV <= 0.0) return glm::dvec3(0.0);
  const glm::dvec3 h = glm::normalize(l + v);
  const double cosDelta = glm::dot(n, h), tan2 = (1.0 - cosDelta * cosDelta) / (cosDelta * cosDelta);
  const double phi = std::atan2(glm::dot(b, h), glm::dot(t, h));
  const double e = tan2 * (std::cos(phi) * std::cos(phi) / (ax * ax) + std::sin(phi) * std::sin(phi) / (ay * ay));
  return (diffuse / kPi + specular * (std::exp(-e) / (4.0 * kPi * ax * ay * std::sqrt(NoL * NoV)))) * NoL;
}

// Oren & Nayar 1994, "Generalization of Lambert's Reflectance Model", the qualitative model
// (their eq. 30) times n.l, from the angles themselves: rho/pi (A + B max(0, cos(phi_i -
// phi_o)) sin(alpha) tan(beta)), alpha = max(theta_i, theta_o), beta = min, sigma in radians.
inline glm::dvec3 orenNayarTimesCosine(glm::dvec3 rho, double sigma, glm::dvec3 n, glm::dvec3 l, glm::dvec3 v) {
  const double NoL = glm::dot(n, l), NoV = glm::dot(n, v);
  if (NoL <= 0.0 || NoV <= 0.0) return glm::dvec3(0.0);
  const double s2 = sigma * sigma;
  const double A = 1.0 - 0.5 * s2 / (s2 + 0.33), B = 0.45 * s2 / (s2 + 0.09);
  const double thetaI = std::acos(std::min(NoL, 1.0)), thetaO = std::acos(std::min(NoV, 1.0));
  const glm::dvec3 li = l - n * NoL, vo = v - n * NoV;  // their projections on the tangent plane
  const double lengths = glm::length(li) * glm::length(vo);
  const double cosPhi = lengths > 1e-12 ? glm::dot(li, vo) / lengths : 0.0;
  const double alpha = std::max(thetaI, thetaO), beta = std::min(thetaI, thetaO);
  return rho / kPi * (A + B * std::max(0.0, cosPhi) * std::sin(alpha) * std::tan(beta)) * NoL;
}

// The core metallic-roughness model: gltfSpecularBrdf with f0_color 1 and weight 1 (where
// max_value(fr) is fr itself); `dielectricF0` 0.04 (ior 1.5) unless given (shadelab's
// `reflectance`: 0.16 reflectance^2).
inline glm::dvec3 gltfMetallicRoughnessBrdf(glm::dvec3 baseColor, double metallic, double roughness, glm::dvec3 n,
                                            glm::dvec3 l, glm::dvec3 v, double dielectricF0 = 0.04) {
  return gltfSpecularBrdf(baseColor, metallic, roughness, dielectricF0, glm::dvec3(1.0), 1.0, n, l, v);
}

// KHR_materials_clearcoat (ratified), as its README writes the layering: clearcoat_brdf =
// specular_brdf (GGX D V, no Fresnel) of alpha = clearcoatRoughness^2 about the coat normal nc;
// Fc = 0.04 + 0.96 (1 - |v.nc|)^5; the BRDF (times the cosines) is
// mix(base n.l, clearcoat_brdf nc.l, clearcoat Fc), emission scaled by 1 - clearcoat Fc.
struct Clearcoat {
  double factor = 0.0, roughness = 0.0;
};
inline double clearcoatFresnelWeight(const Clearcoat& c, glm::dvec3 nc, glm::dvec3 v) {
  return c.factor * (0.04 + 0.96 * std::pow(1.0 - std::abs(glm::dot(nc, v)), 5.0));
}
inline glm::dvec3 clearcoatedTimesCosine(glm::dvec3 baseTimesCosine, const Clearcoat& c, glm::dvec3 nc, glm::dvec3 l,
                                         glm::dvec3 v) {
  const double NoL = glm::dot(nc, l), NoV = glm::dot(nc, v);
  const double alpha = std::max(c.roughness * c.roughness, 1e-4);
  const double coat =
      NoL > 0.0 && NoV > 0.0 ? ggxD(glm::dot(nc, glm::normalize(l + v)), alpha) * smithV(NoL, NoV, alpha) * NoL : 0.0;
  const double w = clearcoatFresnelWeight(c, nc, v);
  return baseTimesCosine * (1.0 - w) + glm::dvec3(coat * w);
}

// KHR_materials_sheen (ratified), as its README's implementation notes write it, in double
// precision: sheen_brdf = D V with alpha_g = sheenRoughness^2,
//   D = (2 + 1/alpha_g) pow(1 - (n.h)^2, 0.5/alpha_g) / (2 pi)            ("Charlie")
//   V = 1 / ((1 + lambda(n.v) + lambda(n.l)) 4 (n.v)(n.l)), lambda(c) = exp(l(c)) for c < 0.5,
//       exp(2 l(0.5) - l(1 - c)) otherwise, l(x) = a / (1 + b x^c) + d x + e, the coefficients
//       mixed between the README's two columns by (1 - alpha_g)^2;
// sheen_material = sheenColor sheen_brdf + material min(1 - max3(sheenColor) E(v.n),
// 1 - max3(sheenColor) E(l.n)), E the directional albedo of sheen_brdf. The sheen roughness
// is floored at 0.07 and each scaling at 0, as brdf.glsl documents (the README has neither).
struct Sheen {
  glm::dvec3 color{0.0};
  double roughness = 0.0;
};
inline double sheenAlphaG(double roughness) {
  const double r = std::max(roughness, 0.07);
  return r * r;
}
inline double charlieD(double NoH, double alphaG) {
  const double invR = 1.0 / alphaG;
  return (2.0 + invR) * std::pow(std::max(1.0 - NoH * NoH, 0.0), invR * 0.5) / (2.0 * kPi);
}
inline double charlieLambda(double cosTheta, double alphaG) {
  const double t = (1.0 - alphaG) * (1.0 - alphaG);
  const auto mixed = [t](double x0, double x1) { return x0 * (1.0 - t) + x1 * t; };
  const auto l = [&](double x) {
    return mixed(21.5473, 25.3245) / (1.0 + mixed(3.82987, 3.32435) * std::pow(x, mixed(0.19823, 0.16801))) +
           mixed(-1.97760, -1.27393) * x + mixed(-4.32054, -4.85967);
  };
  const double c = std::abs(cosTheta);
  return c < 0.5 ? std::exp(l(c)) : std::exp(2.0 * l(0.5) - l(1.0 - c));
}
inline double charlieV(double NoV, double NoL, double alphaG) {
  return 1.0 / ((1.0 + charlieLambda(NoV, alphaG) + charlieLambda(NoL, alphaG)) * (4.0 * NoV * NoL));
}
// sheen_brdf (n.l), sheen colour 1; 0 where n.l or n.v <= 0.
inline double sheenBrdfTimesCosine(double roughness, glm::dvec3 n, glm::dvec3 l, glm::dvec3 v) {
  const double NoL = glm::dot(n, l), NoV = glm::dot(n, v);
  if (NoL <= 0.0 || NoV <= 0.0) return 0.0;
  const double a = sheenAlphaG(roughness);
  return charlieD(glm::dot(n, glm::normalize(l + v)), a) * charlieV(NoV, NoL, a) * NoL;
}
// E(n.v): the integral of sheenBrdfTimesCosine over the hemisphere of l, by the midpoint rule
// in (cos theta_l, phi_l), `steps` x 2 steps (phi over [0, pi] twice: the lobe is symmetric
// about the plane of n and v). Not brdf.glsl's table (shading/sheen.cpp integrates over the
// half vector instead).
inline double sheenDirectionalAlbedo(double NoV, double roughness, int steps = 400) {
  const glm::dvec3 n(0.0, 0.0, 1.0), v(std::sqrt(std::max(1.0 - NoV * NoV, 0.0)), 0.0, NoV);
  const double du = 1.0 / steps, dphi = kPi / (2 * steps);
  double sum = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double u = (i + 0.5) * du, s = std::sqrt(1.0 - u * u);
    for (int k = 0; k < 2 * steps; ++k) {
      const double phi = (k + 0.5) * dphi;
      sum += sheenBrdfTimesCosine(roughness, n, glm::dvec3(s * std::cos(phi), s * std::sin(phi), u), v);
    }
  }
  return 2.0 * sum * du * dphi;
}
// The layering, given E(n.v) and E(n.l) of the sheen's roughness.
inline glm::dvec3 sheenLayeredTimesCosine(glm::dvec3 baseTimesCosine, const Sheen& s, glm::dvec3 n, glm::dvec3 l,
                                          glm::dvec3 v, double albedoV, double albedoL) {
  const double strength = std::max({s.color.x, s.color.y, s.color.z});
  const double scaling = std::max(std::min(1.0 - strength * albedoV, 1.0 - strength * albedoL), 0.0);
  return s.color * sheenBrdfTimesCosine(s.roughness, n, l, v) + baseTimesCosine * scaling;
}

}  // namespace shadelab::test
