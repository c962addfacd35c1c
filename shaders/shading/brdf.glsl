// shadelab's one definition of every reflection model and light formula.
//
// This file is written in the common subset of GLSL 3.30 and C++20-with-GLM: it is spliced
// into every shader program, and #included by src/shadelab/shading/shading.h inside
// namespace shadelab::shading, so the CPU and OpenGL backends run the same formulas.
// Dialect rules (checked by compiling both ways): an f on every float literal; no `out`
// parameters (return structs); only .x/.y/.z swizzles; no templates, namespaces, or
// overloading by reference; functions marked SL_INLINE; struct arguments passed as
// SL_IN(Type) (const Type& in C++, plain in GLSL).
//
// Conventions: every vector is in world space and unit length; n is the shading normal,
// t and b the tangent and bitangent (t along increasing u), l points toward the light
// ("wi"), v toward the eye ("wo"). `evalReflection` returns the factor that multiplies a
// light's incident radiance (color * intensity * attenuation * spot * visibility): it
// INCLUDES the cosine max(n.l, 0) for the physically based models, and for the Phong
// family is diffuse * max(n.l, 0) + specular * S as the thesis writes it.

const float SL_PI = 3.14159265358979f;

// The most one light may add to a point, either sign: with the scene format's ranges
// (scene/validate.h) each reflection model and the incident radiance are finite, but their
// product may overflow; clamped here, the sum of 32 lights times the largest exposure stays
// finite, and a shadowed point's 0 visibility cannot meet an infinity (inf * 0 = NaN).
const float SL_MAX_LIGHT_CONTRIBUTION = 1e29f;

const int MODEL_LAMBERT = 0;
const int MODEL_PHONG = 1;
const int MODEL_BLINN_PHONG = 2;
const int MODEL_BLINN_PHONG_NORMALIZED = 3;
const int MODEL_COOK_TORRANCE = 4;
const int MODEL_WARD = 5;
const int MODEL_ASHIKHMIN_SHIRLEY = 6;
const int MODEL_KAJIYA_KAY = 7;
const int MODEL_OREN_NAYAR = 8;
const int MODEL_UNLIT = 9;  // KHR_materials_unlit: the base colour, whatever the lights

const int LIGHT_AMBIENT = 0;
const int LIGHT_DIRECTIONAL = 1;
const int LIGHT_POINT = 2;
const int LIGHT_SPOT = 3;
const int LIGHT_ENVIRONMENT = 4;  // image-based: shading/environment.glsl lights it, not shadeLight

// Parameters of every model; each model reads only its own (documented in
// docs/scene-format.md). Colours are linear RGB.
struct SurfaceMaterial {
  int model;
  vec3 ambient;      // Phong family: ambient reflectance
  vec3 diffuse;      // Phong family, ward, ashikhmin-shirley, kajiya-kay, oren-nayar
  vec3 specular;     // Phong family, ward, ashikhmin-shirley (Rs), kajiya-kay
  float shininess;   // Phong family exponent n; kajiya-kay exponent
  vec3 baseColor;    // cook-torrance
  float metallic;    // cook-torrance
  float roughness;   // cook-torrance (perceptual, alpha = roughness^2); oren-nayar sigma (radians)
  float reflectance; // cook-torrance dielectric F0 = 0.16 * reflectance^2
  float anisotropy;  // cook-torrance, [-1, 1]: > 0 rougher along t, < 0 rougher along b
  float alphaX;      // ward: slope rms along t; ashikhmin-shirley: exponent nu along t
  float alphaY;      // ward: slope rms along b; ashikhmin-shirley: exponent nv along b
  float energyCompensation; // cook-torrance: 1 / E_ss(n.v) - 1 scale, 0 when off (see below)
  vec3 specularColor;  // cook-torrance: KHR_materials_specular's f0_color (x the IOR's F0), 1 by default
  float specularWeight; // cook-torrance: KHR_materials_specular's weight, [0, 1], 1 by default
  float clearcoat;      // cook-torrance: KHR_materials_clearcoat's factor, [0, 1]; 0: no coat
  float clearcoatRoughness; // its perceptual roughness (alpha = clearcoatRoughness^2)
  vec3 clearcoatNormal; // the coat's unit normal; vec3(0): the shading normal n (see coatNormal)
  vec3 sheenColor;      // cook-torrance: KHR_materials_sheen's colour (linear); 0: no sheen
  float sheenRoughness; // its roughness, [0, 1] (alpha = sheenRoughness^2)
};

// A light with its parameters resolved for shading: `radiance` is color * intensity;
// `direction` is the unit direction the light travels; cones are cosines of half-angles.
struct PunctualLight {
  int type;
  vec3 radiance;
  vec3 position;
  vec3 direction;
  vec3 attenuation;  // constant, linear, quadratic
  float cosInner;
  float cosOuter;
};

// What a light delivers to a point: the unit vector toward it and the incident radiance
// (already scaled by attenuation and the spot factor).
struct LightSample {
  vec3 l;
  vec3 radiance;
  float distance;  // to the light; 1e30 for directional lights
};

SL_INLINE float sl_saturate(float x) { return clamp(x, 0.0f, 1.0f); }
SL_INLINE float sl_pow5(float x) { float x2 = x * x; return x2 * x2 * x; }

// ---- Lights ----------------------------------------------------------------------------

// 1 / (c + l d + q d^2), the classic OpenGL attenuation.
SL_INLINE float distanceAttenuation(vec3 k, float d) {
  return 1.0f / max(k.x + k.y * d + k.z * d * d, 1e-20f);
}

// clamp((cos(theta) - cos(outer)) / (cos(inner) - cos(outer)), 0, 1), theta between the spot
// direction and the ray from the light to the point; a hard edge when inner == outer.
// Both cases computed and one selected, with no early return: a branch here kept the CPU
// backend's lane loops of spot lights from vectorizing (the unused quotient of a hard edge
// divides by zero or less and is discarded).
SL_INLINE float spotFactor(float cosTheta, float cosInner, float cosOuter) {
  float range = cosInner - cosOuter;
  float hard = cosTheta >= cosOuter ? 1.0f : 0.0f;
  float soft = sl_saturate((cosTheta - cosOuter) / range);
  return range <= 0.0f ? hard : soft;
}

// Not for ambient lights.
SL_INLINE LightSample sampleLight(SL_IN(PunctualLight) light, vec3 p) {
  LightSample s;
  if (light.type == LIGHT_DIRECTIONAL) {
    s.l = -light.direction;
    s.radiance = light.radiance;
    s.distance = 1e30f;
    return s;
  }
  vec3 toLight = light.position - p;
  float d = length(toLight);
  s.l = d > 0.0f ? toLight * (1.0f / d) : vec3(0.0f, 1.0f, 0.0f);  // one division, not three
  s.distance = d;
  float k = distanceAttenuation(light.attenuation, d);
  if (light.type == LIGHT_SPOT) k *= spotFactor(dot(light.direction, -s.l), light.cosInner, light.cosOuter);
  s.radiance = light.radiance * k;
  return s;
}

// ---- Microfacet terms ------------------------------------------------------------------

// Schlick 1994, "An Inexpensive BRDF Model for Physically-based Rendering".
SL_INLINE vec3 F_Schlick(vec3 f0, float VoH) {
  return f0 + (vec3(1.0f) - f0) * sl_pow5(1.0f - VoH);
}

// glTF 2.0 Appendix B: alpha = roughness^2, floored at 1e-4 so that D stays finite.
SL_INLINE float ggxAlpha(float roughness) {
  return max(roughness * roughness, 1e-4f);
}

// Walter et al. 2007, "Microfacet Models for Refraction through Rough Surfaces" (GGX,
// Trowbridge-Reitz 1975); alpha = roughness^2. Integrates to 1 as D(h) (n.h) over h.
// The denominator NoH^2 (a2 - 1) + 1 is summed as (1 - NoH^2) + NoH^2 a2: in float,
// a2 - 1 rounds to -1 for alpha < ~2e-4, which made D infinite at the peak.
SL_INLINE float D_GGX(float NoH, float alpha) {
  float a2 = alpha * alpha;
  float d = (1.0f - NoH * NoH) + NoH * NoH * a2;
  return a2 / (SL_PI * d * d);
}

// Burley 2012, "Physically-Based Shading at Disney", anisotropic GGX with at along t.
SL_INLINE float D_GGX_Anisotropic(float NoH, float ToH, float BoH, float at, float ab) {
  float a2 = at * ab;
  vec3 d = vec3(ab * ToH, at * BoH, a2 * NoH);
  float d2 = dot(d, d);
  float b2 = a2 / d2;
  return a2 * b2 * b2 * (1.0f / SL_PI);
}

// Heitz 2014, "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs":
// height-correlated Smith G2 divided by 4 (n.l)(n.v), as in glTF 2.0 Appendix B.
SL_INLINE float V_SmithGGXCorrelated(float NoV, float NoL, float alpha) {
  float a2 = alpha * alpha;
  float ggxV = NoL * sqrt(NoV * NoV * (1.0f - a2) + a2);
  float ggxL = NoV * sqrt(NoL * NoL * (1.0f - a2) + a2);
  float denom = ggxV + ggxL;
  return denom > 0.0f ? 0.5f / denom : 0.0f;
}

// Heitz 2014, anisotropic form (as in KHR_materials_anisotropy).
SL_INLINE float V_SmithGGXCorrelated_Anisotropic(float at, float ab, float ToV, float BoV,
                                                 float ToL, float BoL, float NoV, float NoL) {
  float lambdaV = NoL * length(vec3(at * ToV, ab * BoV, NoV));
  float lambdaL = NoV * length(vec3(at * ToL, ab * BoL, NoL));
  float denom = lambdaV + lambdaL;
  return denom > 0.0f ? 0.5f / denom : 0.0f;
}

// The factor by which evalCookTorrance's energy compensation scales F0, 1 / E_ss - 1, from
// the specular lobe's directional albedo E_ss(n.v, roughness) (shading/energy.h's table;
// gl/dfg.glsl's ggxSpecularAlbedo on the GL side), E_ss floored at 1e-4.
SL_INLINE float ggxEnergyCompensationFactor(float albedo) { return 1.0f / max(albedo, 1e-4f) - 1.0f; }

// ---- KHR_materials_clearcoat -----------------------------------------------------------

// The extension (ratified; its README's layering): clearcoat_brdf = specular_brdf(alpha =
// clearcoatRoughness^2) about the coat normal, i.e. D V without a Fresnel term;
// coated_material = mix(material, clearcoat_brdf, clearcoat Fc) with Fc = 0.04 + 0.96
// (1 - |v.nc|)^5 (F0 of IOR 1.5, taken at v.nc, not v.h, as the extension does), and the
// emission under the coat scaled by 1 - clearcoat Fc (coatedEmission). The coat normal is
// the shading normal unless clearcoatNormal is set: the textured paths set it to the
// interpolated normal, or the coat's own normal map, since the base normal map does not
// apply to the coat (the extension: "no normal mapping is applied to the clear coat layer").
SL_INLINE vec3 coatNormal(SL_IN(SurfaceMaterial) m, vec3 n) {
  return dot(m.clearcoatNormal, m.clearcoatNormal) > 0.0f ? m.clearcoatNormal : n;
}

// clearcoat Fc, the coat's share at this view: what mixes the layers.
SL_INLINE float clearcoatBlend(SL_IN(SurfaceMaterial) m, vec3 nc, vec3 v) {
  return m.clearcoat * (0.04f + 0.96f * sl_pow5(1.0f - min(abs(dot(nc, v)), 1.0f)));
}

// The coat's D V (nc.l): GGX about nc with the coat's roughness.
SL_INLINE float clearcoatLobe(SL_IN(SurfaceMaterial) m, vec3 nc, vec3 l, vec3 v) {
  float NoL = dot(nc, l);
  float NoV = dot(nc, v);
  if (NoL <= 0.0f || NoV <= 0.0f) return 0.0f;
  vec3 h = normalize(l + v);
  float alpha = ggxAlpha(m.clearcoatRoughness);
  return D_GGX(sl_saturate(dot(nc, h)), alpha) * V_SmithGGXCorrelated(NoV, NoL, alpha) * NoL;
}

// Whether a coat changes anything: cook-torrance with clearcoat > 0.
SL_INLINE bool hasClearcoat(SL_IN(SurfaceMaterial) m) {
  return m.model == MODEL_COOK_TORRANCE && m.clearcoat > 0.0f;
}

// The emission seen through the coat (1 for cook-torrance without one and every other model).
SL_INLINE vec3 coatedEmission(SL_IN(SurfaceMaterial) m, vec3 emissive, vec3 n, vec3 v) {
  float blend = m.model == MODEL_COOK_TORRANCE ? clearcoatBlend(m, coatNormal(m, n), v) : 0.0f;
  return emissive * (1.0f - blend);
}

// ---- Reflection models ----------------------------------------------------------------

// x^n for x > 0 as GLSL defines pow, exp2(n log2 x) (GLSL 4.50 section 8.2; llvmpipe
// computes it so), and 0 for x <= 0 (GLSL leaves pow(0, n) undefined for n <= 0, so both
// backends take 0 there). log2 never sees x <= 0: the CPU backend's kernel computes every
// lane, and a vectorized log2 takes a slow path there. exp2 and log2 vectorize far cheaper
// than glibc's correctly rounded powf; the result differs from it by about n |log2 x| ulp.
SL_INLINE float sl_powPositive(float x, float n) {
  float p = exp2(n * log2(x > 0.0f ? x : 1.0f));
  return x > 0.0f ? p : 0.0f;
}

// Phong 1975, thesis eqs. 4-13..4-16: S = max(R.V, 0)^n with R = reflect(-L, N).
SL_INLINE float specularPhong(vec3 n, vec3 l, vec3 v, float shininess) {
  vec3 r = reflect(-l, n);
  return sl_powPositive(max(dot(r, v), 0.0f), shininess);
}

// Blinn 1977: S = max(N.H, 0)^n with H = normalize(L + V); 0 when V = -L (no half vector).
SL_INLINE float specularBlinnPhong(vec3 n, vec3 l, vec3 v, float shininess) {
  vec3 lv = l + v;
  float len = length(lv);
  if (len <= 0.0f) return 0.0f;
  return sl_powPositive(max(dot(n, lv) / len, 0.0f), shininess);  // N.H, one division
}

// KHR_materials_sheen (ratified; its README's implementation notes): sheen_brdf = D_Charlie
// V_Charlie of alpha_g = sheenRoughness^2, layered over the material by albedo scaling
// (Estevez & Kulla 2017, "Production Friendly Microfacet Sheen BRDF"): sheen_material =
// sheenColor sheen_brdf + material min(1 - max3(sheenColor) E(v.n), 1 - max3(sheenColor)
// E(l.n)), E the sheen BRDF's directional albedo (sheenAlbedo); a clear coat goes over the
// result. The sheen takes the shading normal (the base's normal map applies to it).

// alpha_g, floored so that D and the visibility fit stay finite and the albedo table
// resolves the lobe: sheen roughness 0.07, below which the Charlie lobe is a sliver at the
// horizon.
SL_INLINE float sheenAlpha(float sheenRoughness) {
  float r = max(sheenRoughness, 0.07f);
  return r * r;
}

// Estevez & Kulla 2017, the "Charlie" distribution: (2 + 1/alpha) sin(theta_h)^(1/alpha)
// / (2 pi), the sine's power taken of sin^2 = 1 - (n.h)^2 at half the exponent.
SL_INLINE float D_Charlie(float NoH, float alpha) {
  float invAlpha = 1.0f / alpha;
  float sin2h = max(1.0f - NoH * NoH, 0.0f);
  return (2.0f + invAlpha) * sl_powPositive(sin2h, 0.5f * invAlpha) * (0.5f / SL_PI);
}

// Their fit of the sheen shadowing term's exponent, as the extension writes it: l(x) =
// a / (1 + b x^c) + d x + e, the coefficients mixed between alpha = 0 and 1 by (1 - alpha)^2.
SL_INLINE float charlieL(float x, float alpha) {
  float t = (1.0f - alpha) * (1.0f - alpha);
  float a = mix(21.5473f, 25.3245f, t);
  float b = mix(3.82987f, 3.32435f, t);
  float c = mix(0.19823f, 0.16801f, t);
  float d = mix(-1.97760f, -1.27393f, t);
  float e = mix(-4.32054f, -4.85967f, t);
  return a / (1.0f + b * sl_powPositive(x, c)) + d * x + e;
}

// Lambda(cos theta): exp(l(cos theta)) below 0.5, mirrored about 0.5 above it.
SL_INLINE float charlieLambda(float cosTheta, float alpha) {
  float c = abs(cosTheta);
  return c < 0.5f ? exp(charlieL(c, alpha)) : exp(2.0f * charlieL(0.5f, alpha) - charlieL(1.0f - c, alpha));
}

// The extension's "Charlie" visibility, G / (4 (n.l)(n.v)) with G = 1 / (1 + Lambda(n.v) +
// Lambda(n.l)), not the simpler 1 / (4 (n.l + n.v - n.l n.v)) (Ashikhmin & Premoze 2007;
// Neubelt & Pettineo 2013) that the extension allows but whose lobe albedo scaling does not
// conserve; the glTF Sample Viewer uses this one too.
SL_INLINE float V_Charlie(float NoV, float NoL, float alpha) {
  return 1.0f / ((1.0f + charlieLambda(NoV, alpha) + charlieLambda(NoL, alpha)) * (4.0f * NoV * NoL));
}

// The sheen lobe D V (n.l) of sheenColor 1, 0 where l or v is below the surface.
SL_INLINE float sheenLobe(float sheenRoughness, vec3 n, vec3 l, vec3 v) {
  float NoL = dot(n, l);
  float NoV = dot(n, v);
  if (NoL <= 0.0f || NoV <= 0.0f) return 0.0f;
  float alpha = sheenAlpha(sheenRoughness);
  vec3 h = normalize(l + v);
  return D_Charlie(sl_saturate(dot(n, h)), alpha) * V_Charlie(NoV, NoL, alpha) * NoL;
}

// E(n.v, sheenRoughness) = integral of sheenLobe over l: declared here, defined per backend
// from one table (shading/sheen.h; shaders/gl/dfg.glsl's texture of the same numbers).
float sheenAlbedo(float NoV, float sheenRoughness);

SL_INLINE float sl_max3(vec3 c) { return max(max(c.x, c.y), c.z); }

// Whether a sheen changes anything: cook-torrance with a sheen colour other than black.
SL_INLINE bool hasSheen(SL_IN(SurfaceMaterial) m) {
  return m.model == MODEL_COOK_TORRANCE && sl_max3(m.sheenColor) > 0.0f;
}

// The albedo scaling 1 - max3(sheenColor) E, floored at 0: E exceeds 1 at grazing views of
// low sheen roughness (2.7 at n.v = 1e-4 and roughness <= 0.07, integrated by shading/sheen.h;
// the lobe gains energy there), where the extension's formula would make the base negative.
SL_INLINE float sheenScaling(SL_IN(SurfaceMaterial) m, float albedo) {
  return max(1.0f - sl_max3(m.sheenColor) * albedo, 0.0f);
}

// The sheen over `material` (the base's BRDF times n.l), the extension's sheen_material.
SL_INLINE vec3 sheenLayered(SL_IN(SurfaceMaterial) m, vec3 material, vec3 n, vec3 l, vec3 v) {
  float scaling = min(sheenScaling(m, sheenAlbedo(dot(n, v), m.sheenRoughness)),
                      sheenScaling(m, sheenAlbedo(dot(n, l), m.sheenRoughness)));
  return m.sheenColor * sheenLobe(m.sheenRoughness, n, l, v) + material * scaling;
}

// Whether the material has a layer (a coat or a sheen): the CPU backend's lane kernels for
// cook-torrance are compiled without them, and such a material takes the general ones.
SL_INLINE bool hasLayers(SL_IN(SurfaceMaterial) m) { return hasClearcoat(m) || hasSheen(m); }

// glTF 2.0 Appendix B.3.5 metallic-roughness BRDF (times n.l), as revised in 2024
// (KhronosGroup/glTF PR 2392): mix(dielectric_brdf, metal_brdf, metallic), where
// dielectric_brdf = fresnel_mix(diffuse, specular, F_Schlick(dielectric F0, v.h)) and
// metal_brdf = F_Schlick(base colour, v.h) specular. The two specular lobes sum to
// F_Schlick(mix(dielectric F0, base colour, metallic), v.h) specular; the diffuse is
// (1 - metallic)(1 - F_Schlick(dielectric F0, v.h)) base / pi.
// KHR_materials_specular (ratified; its README's fresnel_mix with f0_color and weight) and
// KHR_materials_ior change the dielectric only: F0 = min(dielectric F0 x specularColor, 1)
// per channel, fr = F_Schlick(F0, v.h), dielectric_brdf = weight fr specular + (1 - weight
// max(fr.r, fr.g, fr.b)) diffuse; the metal keeps F_Schlick(base colour, v.h). The defaults
// (colour 1, weight 1) give the core model. (The IOR enters through specularColor: the
// importer scales it by ((ior - 1) / (ior + 1))^2 / 0.04, so that its clamped product is the
// extensions' min(F0(ior) specularColor, 1).)
// Optional multiple-scattering compensation scales the specular lobe by 1 + F0 (1/E_ss - 1)
// (F0 the mixed one, the dielectric's times its weight), the form of Filament's
// "Physically Based Rendering in Filament", section "Energy loss in specular reflectance"
// (its simplification of Kulla & Conty 2017, "Revisiting Physically Based Shading at
// Imageworks", and Fdez-Aguera 2019, "A Multiple-Scattering Microfacet Model for Real-Time
// Image-based Lighting"): exact for F0 = 1 (albedo 1 at every n.v), an approximation of
// their Fresnel-averaged terms otherwise. m.energyCompensation carries 1/E_ss(n.v,
// roughness) - 1 (shading/energy.h), 0 when off.
SL_INLINE vec3 evalCookTorrance(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 l, vec3 v) {
  float NoL = dot(n, l);
  float NoV = dot(n, v);
  if (NoL <= 0.0f || NoV <= 0.0f) return vec3(0.0f);
  vec3 h = normalize(l + v);
  float NoH = sl_saturate(dot(n, h));
  float VoH = sl_saturate(dot(v, h));
  float alpha = ggxAlpha(m.roughness);
  vec3 dielectricF0 = min(vec3(0.16f * m.reflectance * m.reflectance) * m.specularColor, vec3(1.0f));
  vec3 dielectricF = F_Schlick(dielectricF0, VoH);
  vec3 F = mix(dielectricF * m.specularWeight, F_Schlick(m.baseColor, VoH), m.metallic);
  vec3 f0 = mix(dielectricF0 * m.specularWeight, m.baseColor, m.metallic);
  float dielectricFMax = max(max(dielectricF.x, dielectricF.y), dielectricF.z);
  float DV;
  if (m.anisotropy == 0.0f) {
    DV = D_GGX(NoH, alpha) * V_SmithGGXCorrelated(NoV, NoL, alpha);
  } else {
    // KHR_materials_anisotropy: the rough direction gets mix(alpha, 1, anisotropy^2).
    float s = m.anisotropy * m.anisotropy;
    float at = m.anisotropy > 0.0f ? mix(alpha, 1.0f, s) : alpha;
    float ab = m.anisotropy > 0.0f ? alpha : mix(alpha, 1.0f, s);
    DV = D_GGX_Anisotropic(NoH, dot(t, h), dot(b, h), at, ab) *
         V_SmithGGXCorrelated_Anisotropic(at, ab, dot(t, v), dot(b, v), dot(t, l), dot(b, l), NoV, NoL);
  }
  vec3 specular = F * DV * (vec3(1.0f) + f0 * m.energyCompensation);
  vec3 diffuse = m.baseColor * ((1.0f - m.metallic) * (1.0f - m.specularWeight * dielectricFMax) * (1.0f / SL_PI));
  vec3 material = (diffuse + specular) * NoL;
  if (sl_max3(m.sheenColor) > 0.0f) material = sheenLayered(m, material, n, l, v);  // under the coat
  if (m.clearcoat <= 0.0f) return material;
  vec3 nc = coatNormal(m, n);
  return mix(material, vec3(clearcoatLobe(m, nc, l, v)), clearcoatBlend(m, nc, v));
}

// Ward 1992, "Measuring and Modeling Anisotropic Reflection", in its original form:
// rho_d/pi + rho_s exp(-tan^2(theta_h)(cos^2(phi_h)/ax^2 + sin^2(phi_h)/ay^2)) /
// (4 pi ax ay sqrt(cos(theta_i) cos(theta_o))); ax along t.
SL_INLINE vec3 evalWard(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 l, vec3 v) {
  float NoL = dot(n, l);
  float NoV = dot(n, v);
  if (NoL <= 0.0f || NoV <= 0.0f) return vec3(0.0f);
  vec3 h = normalize(l + v);
  float NoH = dot(n, h);
  float hx = dot(h, t) / m.alphaX;
  float hy = dot(h, b) / m.alphaY;
  // tan^2(theta_h) (cos^2 phi / ax^2 + sin^2 phi / ay^2) = ((h.t/ax)^2 + (h.b/ay)^2) / (n.h)^2
  float e = (hx * hx + hy * hy) / max(NoH * NoH, 1e-12f);
  // (n.l)(n.v) floored: the product of two tiny positive cosines underflows to 0.
  float spec = exp(-e) / (4.0f * SL_PI * m.alphaX * m.alphaY * sqrt(max(NoL * NoV, 1e-20f)));
  return (m.diffuse * (1.0f / SL_PI) + m.specular * spec) * NoL;
}

// Ashikhmin & Shirley 2000, "An Anisotropic Phong BRDF Model": exponents nu (along t) and
// nv (along b) in alphaX/alphaY, Rd = diffuse, Rs = specular.
SL_INLINE vec3 evalAshikhminShirley(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 l, vec3 v) {
  float NoL = dot(n, l);
  float NoV = dot(n, v);
  if (NoL <= 0.0f || NoV <= 0.0f) return vec3(0.0f);
  vec3 h = normalize(l + v);
  float NoH = sl_saturate(dot(n, h));
  float VoH = sl_saturate(dot(v, h));
  float ToH = dot(t, h);
  float BoH = dot(b, h);
  float nu = m.alphaX;
  float nv = m.alphaY;
  // (nu (h.t)^2 + nv (h.b)^2) / (1 - (n.h)^2), with 1 - (n.h)^2 = (h.t)^2 + (h.b)^2 in the
  // orthonormal frame: that sum keeps its precision near the peak, where 1 - NoH^2 cancels.
  float sin2 = ToH * ToH + BoH * BoH;
  float exponent = sin2 > 0.0f ? (nu * ToH * ToH + nv * BoH * BoH) / sin2 : 0.5f * (nu + nv);
  vec3 F = F_Schlick(m.specular, VoH);
  float specNorm = sqrt((nu + 1.0f) * (nv + 1.0f)) / (8.0f * SL_PI);
  vec3 spec = F * (specNorm * sl_powPositive(NoH, exponent) / max(VoH * max(NoL, NoV), 1e-6f));
  vec3 diff = (28.0f / (23.0f * SL_PI)) * m.diffuse * (vec3(1.0f) - m.specular) *
              (1.0f - sl_pow5(1.0f - 0.5f * NoL)) * (1.0f - sl_pow5(1.0f - 0.5f * NoV));
  return (diff + spec) * NoL;
}

// Kajiya & Kay 1989, "Rendering Fur with Three Dimensional Textures": strands along t;
// diffuse Kd sin(t,l), specular Ks cos^n of the angle between v and the cone of mirror
// directions around t. With l and v both pointing away from the surface, that cone is
// t.r = -t.l, so the cosine is sin(t,l) sin(t,v) - (t.l)(t.v) (as in Stalling et al. 1997,
// "Fast Display of Illuminated Field Lines"); the often-quoted (t.l)(t.v) + sin sin peaks
// at v = l, a retro-reflection, in this convention. Zero where n.l <= 0.
SL_INLINE vec3 evalKajiyaKay(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 l, vec3 v) {
  if (dot(n, l) <= 0.0f) return vec3(0.0f);
  float ToL = dot(t, l);
  float ToV = dot(t, v);
  float sinTL = sqrt(max(1.0f - ToL * ToL, 0.0f));
  float sinTV = sqrt(max(1.0f - ToV * ToV, 0.0f));
  float spec = sl_powPositive(max(sinTL * sinTV - ToL * ToV, 0.0f), m.shininess);
  return m.diffuse * sinTL + m.specular * spec;
}

// Oren & Nayar 1994, "Generalization of Lambert's Reflectance Model", the qualitative
// model: rho/pi (A + B max(0, cos(phi_i - phi_o)) sin(alpha) tan(beta)), sigma = roughness
// in radians. cos(phi_i - phi_o) sin(alpha) tan(beta) = (l.v - n.l n.v) / max(n.l, n.v).
SL_INLINE vec3 evalOrenNayar(SL_IN(SurfaceMaterial) m, vec3 n, vec3 l, vec3 v) {
  float NoL = dot(n, l);
  float NoV = dot(n, v);
  if (NoL <= 0.0f || NoV <= 0.0f) return vec3(0.0f);
  float s2 = m.roughness * m.roughness;
  float A = 1.0f - 0.5f * s2 / (s2 + 0.33f);
  float B = 0.45f * s2 / (s2 + 0.09f);
  float g = max(dot(l, v) - NoL * NoV, 0.0f) / max(max(NoL, NoV), 1e-6f);
  return m.diffuse * ((A + B * g) * (1.0f / SL_PI) * NoL);
}

// The factor by which a light's incident radiance is multiplied (see the header).
SL_INLINE vec3 evalReflection(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 l, vec3 v) {
  float NoL = dot(n, l);
  if (m.model == MODEL_UNLIT) return vec3(0.0f);
  if (m.model == MODEL_COOK_TORRANCE) return evalCookTorrance(m, n, t, b, l, v);
  if (m.model == MODEL_WARD) return evalWard(m, n, t, b, l, v);
  if (m.model == MODEL_ASHIKHMIN_SHIRLEY) return evalAshikhminShirley(m, n, t, b, l, v);
  if (m.model == MODEL_KAJIYA_KAY) return evalKajiyaKay(m, n, t, l, v);
  if (m.model == MODEL_OREN_NAYAR) return evalOrenNayar(m, n, l, v);
  if (NoL <= 0.0f) return vec3(0.0f);  // no diffuse and no specular behind the surface
  if (m.model == MODEL_BLINN_PHONG_NORMALIZED) {
    // (n+8)/(8 pi): the specular lobe's energy no longer grows with shininess.
    float norm = (m.shininess + 8.0f) / (8.0f * SL_PI);
    return (m.diffuse * (1.0f / SL_PI) + m.specular * (norm * specularBlinnPhong(n, l, v, m.shininess))) * NoL;
  }
  vec3 c = m.diffuse * NoL;
  if (m.model == MODEL_PHONG) c += m.specular * specularPhong(n, l, v, m.shininess);
  if (m.model == MODEL_BLINN_PHONG) c += m.specular * specularBlinnPhong(n, l, v, m.shininess);
  return c;
}

// Whether evalReflection reads the tangent frame (t, b): the anisotropic models only, so a
// caller may skip building the frame for the others.
SL_INLINE bool usesTangentFrame(SL_IN(SurfaceMaterial) m) {
  return m.model == MODEL_WARD || m.model == MODEL_ASHIKHMIN_SHIRLEY || m.model == MODEL_KAJIYA_KAY ||
         (m.model == MODEL_COOK_TORRANCE && m.anisotropy != 0.0f);
}

// The models with a BRDF's 1/pi built in; the others (lambert, phong, blinn-phong,
// kajiya-kay) are the thesis's Phong family, whose diffuse 1 reflects 1 at normal incidence.
SL_INLINE bool isPhysicallyBased(int model) {
  return model == MODEL_COOK_TORRANCE || model == MODEL_WARD || model == MODEL_ASHIKHMIN_SHIRLEY ||
         model == MODEL_BLINN_PHONG_NORMALIZED || model == MODEL_OREN_NAYAR;
}

// Declared here, defined per backend: the split-sum DFG terms of shading/dfg.h (C++) and
// their texture lookup (shaders/gl/dfg.glsl).
vec3 dfgTerms(float NoV, float roughness);
// Defined in shading/environment.glsl, which is included after this file.
SL_INLINE vec3 uniformEnvironmentResponse(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 v);

// What ambient light of radiance 1 reflects: nothing for unlit; the ambient colour for the
// Phong family, as the thesis has it; for the physically based models a uniform environment
// of that radiance (docs/environment.md), so that metals reflect it through Fresnel.
SL_INLINE vec3 ambientResponse(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 v) {
  if (m.model == MODEL_UNLIT) return vec3(0.0f);
  return isPhysicallyBased(m.model) ? uniformEnvironmentResponse(m, n, t, b, v) : m.ambient;
}

// What a surface emits, the start of the lighting sum: its emissive colour, or for unlit
// (KHR_materials_unlit: "the base color ... is the final color"; its emissive is ignored) the
// base colour, textured where the caller passes the textured material.
SL_INLINE vec3 surfaceEmission(SL_IN(SurfaceMaterial) m, vec3 emissive) {
  return m.model == MODEL_UNLIT ? m.baseColor : emissive;
}

// One light's contribution at p (n, t, b the frame, v toward the eye); `visibility` is the
// light's shadow factor in [0, 1].
SL_INLINE vec3 shadeLight(SL_IN(SurfaceMaterial) m, SL_IN(PunctualLight) light, vec3 p, vec3 n,
                          vec3 t, vec3 b, vec3 v, float visibility) {
  if (light.type == LIGHT_AMBIENT) return ambientResponse(m, n, t, b, v) * light.radiance;
  if (light.type == LIGHT_ENVIRONMENT) return vec3(0.0f);
  LightSample s = sampleLight(light, p);
  vec3 c = clamp(evalReflection(m, n, t, b, s.l, v) * s.radiance, vec3(-SL_MAX_LIGHT_CONTRIBUTION),
                 vec3(SL_MAX_LIGHT_CONTRIBUTION));
  return c * visibility;
}
