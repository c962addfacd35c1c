// Image-based lighting, the real-time approximation: the one definition both backends run
// (docs/environment.md). Same dialect as brdf.glsl (rules at its top); included after
// brdf.glsl and shading/cube_face.glsl.
//
// Two parts. Part 1: types and pure math: the equirectangular mapping, order-2 spherical
// harmonics irradiance, and each reflection model's lobes. Part 2: the lookups, which read
// texels through functions the includer defines:
//   vec3 environmentTexel(int x, int y)        the prefiltered radiance levels (the atlas)
//   vec3 environmentSourceTexel(int x, int y)  the equirectangular map, row 0 its top row
// in GLSL texelFetch on two textures (shaders/gl/environment_maps.glsl); in C++ members of
// shading::EnvironmentSampler, inside whose body part 2 is included
// (src/shadelab/shading/environment.h). Defining SL_ENVIRONMENT_PART as 1 or 2 includes one
// part; GLSL includes both.
//
// The meaning (docs/environment.md): the environment is a continuum of directional lights
// of radiance L(w); a physically based model reflects integral f(l) L(l) dl, a Phong-family
// model (lambert, phong, blinn-phong, kajiya-kay: no 1/pi) integral f(l) / pi L(l) dl, f
// being evalReflection (cosine included). The approximation splits each model's response
// into a diffuse part, weight x the cosine-weighted mean radiance about n (E(n) / pi, from
// an irradiance map or spherical harmonics), and a specular part, weight x the radiance
// prefiltered with a GGX lobe of some roughness about some direction (the split sum, Karis
// 2013).
//
// The atlas: level i of levelCount holds the radiance prefiltered at perceptual roughness
// r_i = 1 - sqrt(1 - i / (levelCount - 1)) (environmentLevelOfRoughness's inverse), and one
// more level after them E(n) / pi, each as a cube of N = levelSize[i] texels a side stored with a one-texel
// border: face f (0..5 = +x -x +y -y +z -z, cubeFaceAxes) occupies atlas texels x in
// [f (N + 2), (f + 1)(N + 2)), y in [levelY[i], levelY[i] + N + 2), and bordered texel
// (j, k), j and k in [0, N + 1], holds the direction of face coordinates s = (j - 0.5) / N,
// t = (k - 0.5) / N. The border texels lie just past the face's edges, in the neighbouring
// faces' directions, so bilinear filtering never has to cross a face.

#if !defined(SL_ENVIRONMENT_PART) || SL_ENVIRONMENT_PART == 1

const int ENVIRONMENT_MAX_LEVELS = 16;
// Where the diffuse lobes' E(n) / pi comes from: the atlas's irradiance level (the map
// convolved with the cosine) or the nine spherical harmonics.
const int ENVIRONMENT_IRRADIANCE_MAP = 0;
const int ENVIRONMENT_IRRADIANCE_SH = 1;

// The environment light as shading reads it (environment::shadingEnvironment fills it).
// Directions are world space; the map is rotated by `rotation` degrees about +Y, so a map
// direction d appears in the world at Ry(rotation) d.
struct EnvironmentLight {
  vec3 radiance;       // color * intensity: multiplies every value read from the maps
  float cosRotation;   // of the rotation about +Y
  float sinRotation;
  vec3 sh[9];          // E(n) / pi = sum of sh[i] Y_i(n) (map frame), Y_i as in shIrradiance
  int levelCount;      // radiance levels, >= 2; level levelCount is the irradiance
  int levelSize[ENVIRONMENT_MAX_LEVELS];  // N of each level
  int levelY[ENVIRONMENT_MAX_LEVELS];     // the atlas row where each level starts
  int irradiance;      // ENVIRONMENT_IRRADIANCE_*
  int sourceWidth;     // the equirectangular map
  int sourceHeight;
  float blur;          // the background's roughness: 0 shows the map itself
};

// What a model's response is made of (see the header): weights of the two lookups.
struct EnvironmentLobes {
  vec3 diffuse;       // times E(n) / pi
  vec3 specular;      // times the radiance prefiltered at `roughness` about `direction`
  vec3 direction;     // world space, unit
  float roughness;    // perceptual GGX roughness of that lookup, in [0, 1]
  // KHR_materials_clearcoat's coat: weight x the radiance prefiltered at coatRoughness about
  // coatDirection (0 without a coat).
  float coat;
  vec3 coatDirection;
  float coatRoughness;
};

// A world direction in the map's frame: Ry(-rotation) d.
SL_INLINE vec3 environmentLocal(SL_IN(EnvironmentLight) e, vec3 d) {
  return vec3(e.cosRotation * d.x - e.sinRotation * d.z, d.y, e.sinRotation * d.x + e.cosRotation * d.z);
}

// three.js's equirectangular mapping (equirectUv in its common shader chunk): for a unit
// direction d, u = atan2(d.z, d.x) / (2 pi) + 0.5, v = asin(d.y) / pi + 0.5; v = 1 is the
// map's top row, u = 0.5 the direction +X, u = 0.75 the direction +Z. At the poles u = 0.5.
SL_INLINE vec2 equirectUv(vec3 d) {
  float u = (d.x == 0.0f && d.z == 0.0f) ? 0.5f : atan(d.z, d.x) * (0.5f / SL_PI) + 0.5f;
  return vec2(u, asin(clamp(d.y, -1.0f, 1.0f)) * (1.0f / SL_PI) + 0.5f);
}

// The real spherical harmonics of bands 0..2 at a unit vector (Ramamoorthi & Hanrahan 2001,
// "An Efficient Representation for Irradiance Environment Maps", eq. 3), in the order
// Y00, Y1-1 (y), Y10 (z), Y11 (x), Y2-2 (xy), Y2-1 (yz), Y20 (3z^2 - 1), Y21 (xz), Y22 (x^2 - y^2).
// E(n) / pi from the map's coefficients (environment/spherical_harmonics.h projects them and
// applies the clamped cosine's A_l = pi, 2 pi / 3, pi / 4, divided by pi), n in world space.
SL_INLINE vec3 shIrradiance(SL_IN(EnvironmentLight) e, vec3 nWorld) {
  vec3 n = environmentLocal(e, nWorld);
  vec3 c = e.sh[0] * 0.282095f;
  c += e.sh[1] * (0.488603f * n.y) + e.sh[2] * (0.488603f * n.z) + e.sh[3] * (0.488603f * n.x);
  c += e.sh[4] * (1.092548f * n.x * n.y) + e.sh[5] * (1.092548f * n.y * n.z);
  c += e.sh[6] * (0.315392f * (3.0f * n.z * n.z - 1.0f));
  c += e.sh[7] * (1.092548f * n.x * n.z) + e.sh[8] * (0.546274f * (n.x * n.x - n.y * n.y));
  return max(c, vec3(0.0f));  // the truncated series can dip below 0 opposite a bright light
}

// The specular dominant direction: rough lobes lean from the mirror direction r toward n
// (Filament's "Physically Based Rendering in Filament", section "Specular occlusion and the
// dominant direction", which leans by alpha^2, whatever the view). Here the lean is the one
// that points at the centroid of the GGX lobe D V (n.l) (the mean of l weighted by it),
// which leans more as the view grazes: a fit, t = alpha^(0.801 + 1.038 n.v - 1.009 alpha),
// of the centroid integrated for roughness 0.1 to 0.95 and n.v 0.1 to 0.98, within 0.04
// alpha of its angle on average for n.v >= 0.3 (0.31 alpha at most), where alpha^2 errs by
// 0.31 alpha and alpha by 0.22 alpha. n.r = n.v for r = reflect(-v, n).
SL_INLINE vec3 dominantDirection(vec3 n, vec3 r, float roughness) {
  float alpha = roughness * roughness;
  float NoR = sl_saturate(dot(n, r));
  return normalize(mix(r, n, sl_powPositive(alpha, 0.801f + 1.038f * NoR - 1.009f * alpha)));
}

// Filament's bent reflection vector for anisotropic lobes (same document, section
// "Anisotropic specular BRDF", image-based lighting): the normal bent toward the plane that
// holds v and the smooth direction, by |anisotropy| saturate(5 roughness); anisotropy > 0
// means rougher along t, as in brdf.glsl.
SL_INLINE vec3 anisotropicReflection(vec3 n, vec3 t, vec3 b, vec3 v, float anisotropy, float roughness) {
  vec3 smoothDirection = anisotropy >= 0.0f ? b : t;
  vec3 anisotropicTangent = cross(smoothDirection, v);
  vec3 anisotropicNormal = cross(anisotropicTangent, smoothDirection);
  float bend = abs(anisotropy) * sl_saturate(5.0f * roughness);
  vec3 bent = normalize(mix(n, anisotropicNormal, bend));
  return reflect(-v, bent);
}

// The perceptual GGX roughness of an isotropic GGX lobe of width alpha (alpha = roughness^2).
SL_INLINE float roughnessOfAlpha(float alpha) {
  return sl_saturate(sqrt(max(alpha, 0.0f)));
}

// The GGX width equivalent to a Blinn-Phong exponent s: Beckmann's alpha = sqrt(2 / (s + 2))
// (Walter et al. 2007, section 5.2), taken as GGX's.
SL_INLINE float alphaOfBlinnExponent(float s) {
  return sqrt(2.0f / (max(s, 0.0f) + 2.0f));
}

SL_INLINE EnvironmentLobes noLobes(vec3 n) {
  EnvironmentLobes o;
  o.diffuse = vec3(0.0f);
  o.specular = vec3(0.0f);
  o.direction = n;
  o.roughness = 1.0f;
  o.coat = 0.0f;
  o.coatDirection = n;
  o.coatRoughness = 1.0f;
  return o;
}

// Cook-torrance (brdf.glsl's evalCookTorrance: glTF 2.0 App. B.3.5 as revised in 2024, with
// KHR_materials_specular's colour and weight): the split sum with the DFG terms of
// shading/dfg.h. The specular lobe F_Schlick(F0, v.h) D V reflects F0 A + B, and the
// dielectric's is scaled by its weight w, so the mix reflects f0 A + mix(w, 1, metallic) B
// (f0 the mixed F0 of evalCookTorrance). The diffuse lobe (1 - w max_c F(v.h)) c_diff / pi,
// with 1 - F_Schlick(F0, x) = (1 - F0)(1 - (1 - x)^5), reflects c_diff ((1 - w) + w (1 -
// max_c F0) C) of a uniform environment, C = dfg.z; with energy compensation, the multiple-scattering lobe of Fdez-Aguera 2019 ("A Multiple-
// Scattering Microfacet Model for Real-Time Image-based Lighting", eqs. 11-14; F_avg with
// Schlick's F, his eq. 15's 1/21) is added to the diffuse lookup. Anisotropic lobes look up
// the isotropic level of their width's geometric mean about Filament's bent reflection.
// In three parts, so that the CPU backend's lanes can look the DFG terms up between them:
// the lookup's roughness, the lobes given it and the DFG terms, and both together.
SL_INLINE float cookTorranceLookupRoughness(SL_IN(SurfaceMaterial) m) {
  float alpha = ggxAlpha(m.roughness);
  float lookupAlpha = alpha;
  if (m.anisotropy != 0.0f) {
    float s = m.anisotropy * m.anisotropy;  // KHR_materials_anisotropy, as evalCookTorrance
    lookupAlpha = sqrt(mix(alpha, 1.0f, s) * alpha);
  }
  return roughnessOfAlpha(lookupAlpha);
}

// Given cookTorranceLookupRoughness(m) and dfgTerms(n.v, that roughness).
SL_INLINE EnvironmentLobes cookTorranceLobesWith(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 v, float roughness, vec3 dfg) {
  vec3 dielectricF0 = min(vec3(0.16f * m.reflectance * m.reflectance) * m.specularColor, vec3(1.0f));
  float dielectricF0Max = max(max(dielectricF0.x, dielectricF0.y), dielectricF0.z);
  vec3 f0 = mix(dielectricF0 * m.specularWeight, m.baseColor, m.metallic);
  vec3 cDiff = m.baseColor * (1.0f - m.metallic);
  vec3 FssEss = f0 * dfg.x + vec3(dfg.y * mix(m.specularWeight, 1.0f, m.metallic));
  EnvironmentLobes o;
  o.diffuse = cDiff * ((1.0f - m.specularWeight) + m.specularWeight * (1.0f - dielectricF0Max) * dfg.z);
  if (m.energyCompensation > 0.0f) {
    float Ems = 1.0f - (dfg.x + dfg.y);
    vec3 Favg = f0 + (vec3(1.0f) - f0) * (1.0f / 21.0f);
    vec3 Fms = FssEss * Favg / (vec3(1.0f) - Favg * Ems);
    o.diffuse += Fms * Ems;
  }
  o.specular = FssEss;
  vec3 r = m.anisotropy != 0.0f ? anisotropicReflection(n, t, b, v, m.anisotropy, m.roughness) : reflect(-v, n);
  o.direction = dominantDirection(n, r, roughness);
  o.roughness = roughness;
  o.coat = 0.0f;
  o.coatDirection = n;
  o.coatRoughness = 1.0f;
  if (sl_max3(m.sheenColor) > 0.0f) {
    // KHR_materials_sheen (brdf.glsl), its simplified albedo scaling for indirect light: the
    // base's lobes times sheenScaling(E(n.v)), and the sheen lobe, which reflects sheenColor
    // E(n.v) of a uniform environment, taken as that times E(n) / pi (the lobe is wide and
    // leans to the horizon: the cosine-weighted mean radiance stands for its own).
    float E = sheenAlbedo(max(dot(n, v), 1e-4f), m.sheenRoughness);
    float scaling = sheenScaling(m, E);
    o.diffuse = o.diffuse * scaling + m.sheenColor * E;
    o.specular *= scaling;
  }
  if (m.clearcoat > 0.0f) {
    // KHR_materials_clearcoat (brdf.glsl): the base's lobes times 1 - clearcoat Fc, and the
    // coat's D V lobe, which reflects A + B of a uniform environment (the split sum at F0 =
    // 1), times clearcoat Fc, looked up at the coat's roughness about its own normal.
    vec3 nc = coatNormal(m, n);
    float blend = clearcoatBlend(m, nc, v);
    vec3 dfgCoat = dfgTerms(max(dot(nc, v), 1e-4f), m.clearcoatRoughness);
    o.diffuse *= 1.0f - blend;
    o.specular *= 1.0f - blend;
    o.coat = blend * (dfgCoat.x + dfgCoat.y);
    o.coatRoughness = sl_saturate(m.clearcoatRoughness);
    o.coatDirection = dominantDirection(nc, reflect(-v, nc), o.coatRoughness);
  }
  return o;
}

SL_INLINE EnvironmentLobes cookTorranceLobes(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 v, float NoV) {
  float roughness = cookTorranceLookupRoughness(m);
  return cookTorranceLobesWith(m, n, t, b, v, roughness, dfgTerms(NoV, roughness));
}

// The other models, each approximated by the narrow-lobe limit of its specular albedo and a
// GGX lobe of equivalent width (docs/environment.md derives each; the lab measures them).
// A normal that faces away from the eye (n.v <= 0: interpolated normals at silhouettes) is
// taken as seen at n.v = 1e-4, as Filament clamps it, rather than going black.
SL_INLINE float environmentNoV(vec3 n, vec3 v) {
  return max(dot(n, v), 1e-4f);
}

SL_INLINE EnvironmentLobes environmentLobes(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 v) {
  float NoV = environmentNoV(n, v);
  if (m.model == MODEL_COOK_TORRANCE) return cookTorranceLobes(m, n, t, b, v, NoV);
  EnvironmentLobes o = noLobes(n);
  vec3 r = reflect(-v, n);
  float s = max(m.shininess, 0.0f);
  float NoV0 = NoV;
  if (m.model == MODEL_LAMBERT) {
    o.diffuse = m.diffuse;
  } else if (m.model == MODEL_PHONG) {
    // (l.r)^s is symmetric about r: its integral over the sphere is 2 pi / (s + 1), / pi;
    // its width matches Blinn-Phong's of exponent 4 s (the half angle is half the angle).
    o.diffuse = m.diffuse;
    o.specular = m.specular * (2.0f / (s + 1.0f));
    o.roughness = roughnessOfAlpha(alphaOfBlinnExponent(4.0f * s));
    o.direction = r;
  } else if (m.model == MODEL_BLINN_PHONG || m.model == MODEL_BLINN_PHONG_NORMALIZED) {
    // integral of (n.h)^s dl -> 8 pi NoV / (s + 1) for narrow lobes (dl = 4 (v.h) dh), exact
    // at s = 0, NoV = 1 with the 3 NoV in the denominator; the normalized lobe's (n.l) and
    // (s + 8) / (8 pi) give (s + 8) NoV^2 / (s + 1 + 7 NoV^2), 1 at s = 0, NoV = 1.
    float alpha = alphaOfBlinnExponent(s);
    o.diffuse = m.diffuse;
    o.specular = m.model == MODEL_BLINN_PHONG ? m.specular * (8.0f * NoV0 / (s + 1.0f + 3.0f * NoV0))
                                              : m.specular * ((s + 8.0f) * NoV0 * NoV0 / (s + 1.0f + 7.0f * NoV0 * NoV0));
    o.roughness = roughnessOfAlpha(alpha);
    o.direction = dominantDirection(n, r, o.roughness);
  } else if (m.model == MODEL_WARD) {
    // Ward's lobe is Beckmann's D cos^4(theta_h) / (4 sqrt(n.l n.v)): albedo rho_s n.v for
    // narrow lobes; alpha_x, alpha_y are Beckmann slopes, taken as GGX widths.
    float alpha = sqrt(m.alphaX * m.alphaY);
    float anisotropy = (m.alphaX - m.alphaY) / max(m.alphaX + m.alphaY, 1e-12f);
    o.diffuse = m.diffuse;
    o.specular = m.specular * NoV0;
    o.roughness = roughnessOfAlpha(alpha);
    vec3 ra = anisotropy != 0.0f ? anisotropicReflection(n, t, b, v, anisotropy, o.roughness) : r;
    o.direction = dominantDirection(n, ra, o.roughness);
  } else if (m.model == MODEL_ASHIKHMIN_SHIRLEY) {
    // Its specular lobe has albedo F(n.v) for narrow lobes; its diffuse term integrates to
    // Rd (1 - Rs) (1 - (1 - n.v / 2)^5) (the 28 / 23 pi normalizes it exactly).
    float at = alphaOfBlinnExponent(m.alphaX);
    float ab = alphaOfBlinnExponent(m.alphaY);
    float anisotropy = (at - ab) / max(at + ab, 1e-12f);
    o.diffuse = m.diffuse * (vec3(1.0f) - m.specular) * (1.0f - sl_pow5(1.0f - 0.5f * NoV0));
    o.specular = F_Schlick(m.specular, NoV0);
    o.roughness = roughnessOfAlpha(sqrt(at * ab));
    vec3 ra = anisotropy != 0.0f ? anisotropicReflection(n, t, b, v, anisotropy, o.roughness) : r;
    o.direction = dominantDirection(n, ra, o.roughness);
  } else if (m.model == MODEL_KAJIYA_KAY) {
    // Strands: integral of sin(t, l) over the hemisphere is pi^2 / 2, so diffuse pi / 2; the
    // specular ring t.l = -t.v holds sin(t, v) sqrt(2 pi / s) of the lobe (Laplace; 2 at
    // s = 0 with the pi / 2), its radiance taken as the hemisphere's mean.
    float ToV = dot(t, v);
    float sinTV = sqrt(max(1.0f - ToV * ToV, 0.0f));
    o.diffuse = m.diffuse * (0.5f * SL_PI) + m.specular * (sinTV * sqrt(2.0f * SL_PI / (s + 0.5f * SL_PI)));
  } else if (m.model == MODEL_OREN_NAYAR) {
    // A + B G(theta_v), G = 1/pi integral of the B term's factor (n.l) dl in closed form.
    float s2 = m.roughness * m.roughness;
    float A = 1.0f - 0.5f * s2 / (s2 + 0.33f);
    float B = 0.45f * s2 / (s2 + 0.09f);
    float thetaV = acos(clamp(NoV0, 0.0f, 1.0f));
    float sinV = sqrt(max(1.0f - NoV0 * NoV0, 0.0f));
    float upper = NoV0 > 1e-6f ? (1.0f - sinV * sinV * sinV) / (3.0f * NoV0) : 0.0f;
    float G = (2.0f / SL_PI) * sinV * (0.5f * thetaV - 0.5f * sinV * NoV0 + upper);
    o.diffuse = m.diffuse * (A + B * G);
  }
  return o;
}

// Where a bilinear lookup of one atlas level reads: texel (x, y), the lower corner of its
// 2 x 2 footprint, and the weights toward x + 1 and y + 1. Pure arithmetic, apart from the
// reads (part 2), so that the CPU backend can compute it for many lanes at once.
struct EnvironmentTap {
  int x;
  int y;
  float wx;
  float wy;
};

// The tap of level `level` at a direction d of the map's frame.
SL_INLINE EnvironmentTap environmentLevelTap(SL_IN(EnvironmentLight) e, int level, vec3 d) {
  int face = cubeFaceOf(d);
  vec3 a = cubeFaceAxes(face, d);
  int size = e.levelSize[level];
  float inv = 1.0f / max(a.z, 1e-30f);
  // Bordered texel j has its centre at j + 0.5 in units of s N + 1.
  float x = (a.x * inv * 0.5f + 0.5f) * float(size) + 0.5f;
  float y = (a.y * inv * 0.5f + 0.5f) * float(size) + 0.5f;
  float fx0 = floor(x);
  float fy0 = floor(y);
  EnvironmentTap p;
  p.wx = x - fx0;
  p.wy = y - fy0;
  p.x = face * (size + 2) + clamp(int(fx0), 0, size);
  p.y = e.levelY[level] + clamp(int(fy0), 0, size);
  return p;
}

// The prefiltered radiance at a roughness about a world direction: the taps of the two
// levels around the roughness, and the weight of the upper one.
struct EnvironmentRadianceTaps {
  EnvironmentTap lower;
  EnvironmentTap upper;
  float w;
};

// The (fractional) level that holds perceptual roughness r: Filament's
// perceptualRoughnessToLod, (levelCount - 1) r (2 - r), a quadratic fit of log2(r). Levels
// crowd toward the smooth end, where adjacent lobes differ most in width (alpha = r^2), so
// that mixing two of them stands for the lobe between better than levels evenly spaced
// in r (on the studio preset, 0.8% against 1.7% of the radiance on average over r).
SL_INLINE float environmentLevelOfRoughness(int levelCount, float roughness) {
  float r = sl_saturate(roughness);
  return float(levelCount - 1) * r * (2.0f - r);
}

SL_INLINE EnvironmentRadianceTaps environmentRadianceTaps(SL_IN(EnvironmentLight) e, vec3 dWorld, float roughness) {
  vec3 d = environmentLocal(e, dWorld);
  float level = environmentLevelOfRoughness(e.levelCount, roughness);
  int i0 = min(int(level), e.levelCount - 2);
  EnvironmentRadianceTaps r;
  r.lower = environmentLevelTap(e, i0, d);
  r.upper = environmentLevelTap(e, i0 + 1, d);
  r.w = level - float(i0);
  return r;
}

SL_INLINE bool hasSpecularLobe(SL_IN(EnvironmentLobes) o) {
  return o.specular.x + o.specular.y + o.specular.z > 0.0f;
}

// What the lobes reflect given E(n) / pi, the radiance prefiltered about their direction
// (read only where hasSpecularLobe) and about the coat's (read only where o.coat > 0).
SL_INLINE vec3 environmentReflected(SL_IN(EnvironmentLight) e, SL_IN(EnvironmentLobes) o, vec3 irradiance, vec3 radiance,
                                    vec3 coatRadiance) {
  vec3 c = o.diffuse * irradiance;
  if (hasSpecularLobe(o)) c += o.specular * radiance;
  if (o.coat > 0.0f) c += o.coat * coatRadiance;
  return c * e.radiance;
}

// What a uniform environment of radiance 1 reflects: the diffuse and specular weights'
// sum, every lookup being 1. brdf.glsl's ambient light for the physically based models.
SL_INLINE vec3 uniformEnvironmentResponse(SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 v) {
  EnvironmentLobes o = environmentLobes(m, n, t, b, v);
  return o.diffuse + o.specular + vec3(o.coat);
}

#endif

#if !defined(SL_ENVIRONMENT_PART) || SL_ENVIRONMENT_PART == 2

// One level of the atlas at a tap, bilinearly.
SL_INLINE vec3 environmentTapValue(EnvironmentTap p) {
  vec3 c00 = environmentTexel(p.x, p.y);
  vec3 c10 = environmentTexel(p.x + 1, p.y);
  vec3 c01 = environmentTexel(p.x, p.y + 1);
  vec3 c11 = environmentTexel(p.x + 1, p.y + 1);
  return mix(mix(c00, c10, p.wx), mix(c01, c11, p.wx), p.wy);
}

// One level of the atlas at a direction d of the map's frame, bilinearly.
SL_INLINE vec3 environmentLevel(SL_IN(EnvironmentLight) e, int level, vec3 d) {
  return environmentTapValue(environmentLevelTap(e, level, d));
}

// The two levels of environmentRadianceTaps, each bilinearly, mixed linearly. Both are read
// whatever the weight (the upper tap is always in the atlas), so that the CPU backend's
// loops over many lookups have no read under a condition and vectorize.
SL_INLINE vec3 environmentRadianceValue(SL_IN(EnvironmentRadianceTaps) r) {
  vec3 c0 = environmentTapValue(r.lower);
  vec3 c1 = environmentTapValue(r.upper);
  return r.w <= 0.0f ? c0 : mix(c0, c1, r.w);
}

// The map's radiance prefiltered at perceptual roughness r about the world direction d
// (without e.radiance).
SL_INLINE vec3 environmentRadiance(SL_IN(EnvironmentLight) e, vec3 dWorld, float roughness) {
  return environmentRadianceValue(environmentRadianceTaps(e, dWorld, roughness));
}

// The map itself at the world direction d, bilinearly: wrapping around in u, clamped to the
// first and last rows in v (without e.radiance).
SL_INLINE vec3 environmentSource(SL_IN(EnvironmentLight) e, vec3 dWorld) {
  vec2 uv = equirectUv(environmentLocal(e, dWorld));
  float x = uv.x * float(e.sourceWidth) - 0.5f;
  float y = (1.0f - uv.y) * float(e.sourceHeight) - 0.5f;
  float fx0 = floor(x);
  float fy0 = floor(y);
  float wx = x - fx0;
  float wy = y - fy0;
  int x0 = int(fx0);
  x0 = x0 < 0 ? x0 + e.sourceWidth : (x0 >= e.sourceWidth ? x0 - e.sourceWidth : x0);
  int x1 = x0 + 1 >= e.sourceWidth ? 0 : x0 + 1;
  int y0 = clamp(int(fy0), 0, e.sourceHeight - 1);
  int y1 = clamp(int(fy0) + 1, 0, e.sourceHeight - 1);
  vec3 top = mix(environmentSourceTexel(x0, y0), environmentSourceTexel(x1, y0), wx);
  vec3 bottom = mix(environmentSourceTexel(x0, y1), environmentSourceTexel(x1, y1), wx);
  return mix(top, bottom, wy);
}

// E(n) / pi, the cosine-weighted mean radiance about the world direction n (without
// e.radiance): the irradiance level, or the spherical harmonics.
SL_INLINE vec3 environmentIrradiance(SL_IN(EnvironmentLight) e, vec3 nWorld) {
  if (e.irradiance == ENVIRONMENT_IRRADIANCE_SH) return shIrradiance(e, nWorld);
  return environmentLevel(e, e.levelCount, environmentLocal(e, nWorld));
}

// The light the environment reflects toward v at a point with frame (n, t, b).
SL_INLINE vec3 shadeEnvironment(SL_IN(EnvironmentLight) e, SL_IN(SurfaceMaterial) m, vec3 n, vec3 t, vec3 b, vec3 v) {
  EnvironmentLobes o = environmentLobes(m, n, t, b, v);
  vec3 radiance = hasSpecularLobe(o) ? environmentRadiance(e, o.direction, o.roughness) : vec3(0.0f);
  vec3 coatRadiance = o.coat > 0.0f ? environmentRadiance(e, o.coatDirection, o.coatRoughness) : vec3(0.0f);
  return environmentReflected(e, o, environmentIrradiance(e, n), radiance, coatRadiance);
}

// What the background shows in the world direction d: the map, or its radiance
// prefiltered at the light's blur roughness.
SL_INLINE vec3 environmentBackground(SL_IN(EnvironmentLight) e, vec3 dWorld) {
  vec3 c = e.blur > 0.0f ? environmentRadiance(e, dWorld, e.blur) : environmentSource(e, dWorld);
  return c * e.radiance;
}

#endif
