// Deterministic hemisphere sampling for the numerical integrals of the shading layer (the
// GGX albedo table, directional albedo): no randomness, the same points on every run.
#pragma once

#include <shadelab/shading/glsl_compat.h>

#include <cstdint>

namespace shadelab::shading {

// Point i of the n-point Hammersley set (Hammersley & Handscomb 1964): x = (i + 0.5) / n
// (the midpoint, so never 0 or 1), y = the base-2 radical inverse of i (Van der Corput).
vec2 hammersley(std::uint32_t i, std::uint32_t n);

// Cosine-weighted direction about +Z from u in [0, 1)^2 (Malley's method: a uniform disk
// point lifted to the hemisphere); pdf = z / pi. z > 0 for u.x < 1.
vec3 sampleCosineHemisphere(vec2 u);

// GGX half vector about +Z (Walter et al. 2007, eqs. 35-36), isotropic alpha; pdf over h is
// D_GGX(h.z, alpha) * h.z.
vec3 sampleGgxHalfVector(vec2 u, float alpha);

// GGX visible normal about +Z for the view v (v.z > 0), isotropic alpha (Heitz 2018,
// "Sampling the GGX Distribution of Visible Normals", listing 1); pdf over h is
// G1(v) max(v.h, 0) D(h) / v.z, so l = reflect(-v, h) weighs G2 / G1(v) <= 1 in an albedo.
vec3 sampleGgxVisibleNormal(vec3 v, float alpha, vec2 u);

// The same for anisotropic GGX, alphaX along +X and alphaY along +Y (Heitz 2018 handles both
// by stretching the view): pdf over h is G1(v) max(v.h, 0) D(h) / v.z with
// D = D_GGX_Anisotropic and G1 = 1 / (1 + lambdaGgx(v)).
vec3 sampleGgxVisibleNormal(vec3 v, float alphaX, float alphaY, vec2 u);

// Smith's Lambda for anisotropic GGX (Heitz 2014, eq. 86): (sqrt(1 + (ax^2 vx^2 + ay^2 vy^2) /
// vz^2) - 1) / 2, for v.z > 0.
float lambdaGgx(vec3 v, float alphaX, float alphaY);

}  // namespace shadelab::shading
