// Texture coordinates, level of detail and material textures, shared by both backends like
// brdf.glsl (same dialect; spliced after brdf.glsl, whose SurfaceMaterial and LIGHT_* it uses).
// Both backends sample the same linear float mip chain (core/texture.h) with the same
// coordinates and the same level of detail, so their filtered colours agree: the GL backend
// with textureLod() on GL_LINEAR_MIPMAP_LINEAR, the CPU backend with sampleTrilinear().

const int ALPHA_OPAQUE = 0;  // scene::AlphaMode order
const int ALPHA_MASK = 1;
const int ALPHA_BLEND = 2;

// KHR_texture_transform: (row0, row1) are the first two rows of the 3x3 matrix
// T(offset) R(rotation) S(scale); the UV sampled is M (u, v, 1).
SL_INLINE vec2 transformUv(vec3 row0, vec3 row1, vec2 uv) {
  vec3 h = vec3(uv.x, uv.y, 1.0f);
  return vec2(dot(row0, h), dot(row1, h));
}

// The same transform applied to a derivative of the UV (its linear part only).
SL_INLINE vec2 transformUvDerivative(vec3 row0, vec3 row1, vec2 d) {
  return vec2(row0.x * d.x + row0.y * d.y, row1.x * d.x + row1.y * d.y);
}

// The exact derivative of a perspective-correct UV along one window axis. q = uv / w and
// r = 1 / w (clip w) are affine in window coordinates (Heckbert & Moreton 1991, "Interpolation
// for Polygon Texture Mapping and Shading"), so with their constant per-triangle gradients
// dq and dr, uv = q / r has d(uv) = (dq - uv dr) / r at the point where uv and r are taken
// (the GL backend takes dq, dr as screen differences of uv * gl_FragCoord.w and
// gl_FragCoord.w; the CPU backend from its triangle setup's plane gradients).
// Screen-space (affine) interpolation: uv is affine itself; pass dq = d(uv), r = 1, dr = 0.
SL_INLINE vec2 perspectiveUvDerivative(vec2 uv, float r, vec2 dq, float dr) {
  return (dq - uv * dr) * (1.0f / r);
}

// The level of detail of GL_LINEAR_MIPMAP_LINEAR (OpenGL 3.3 core specification, section
// 3.8.9, eq. 3.18 with the isotropic choice of eq. 3.19: rho = max(|d(uv size)/dx|,
// |d(uv size)/dy|), lambda = log2(rho)), from the UV derivatives along window x and y and
// level 0's size in texels. A zero footprint gives a very negative lod (magnification:
// level 0); never NaN for finite input.
// In two parts, so that the CPU backend's lanes compute the first side by side: rho^2
// (bounded below), then its logarithm.
SL_INLINE float textureFootprintSquared(vec2 dUVdx, vec2 dUVdy, vec2 size) {
  vec2 dx = dUVdx * size;
  vec2 dy = dUVdy * size;
  float rho2 = max(dot(dx, dx), dot(dy, dy));
  return max(rho2, 1e-30f);
}
SL_INLINE float textureLodFromFootprintSquared(float rho2) {
  return 0.5f * log2(rho2);
}
SL_INLINE float textureLodFromDerivatives(vec2 dUVdx, vec2 dUVdy, vec2 size) {
  return textureLodFromFootprintSquared(textureFootprintSquared(dUVdx, dUVdy, size));
}

// The material a pixel shades with: the factors times the base colour texel (RGB multiplies
// baseColor, and diffuse and ambient for the Phong-family models, as MTL's map_Kd does) and
// the metallic-roughness texel (glTF 2.0 specification 3.9.2: B metallic, G roughness).
// Absent textures pass vec4(1.0f), which leaves every factor exactly as it is.
SL_INLINE SurfaceMaterial texturedMaterial(SL_IN(SurfaceMaterial) m, vec4 baseColor, vec4 metallicRoughness) {
  vec3 c = vec3(baseColor.x, baseColor.y, baseColor.z);
  SurfaceMaterial r = m;
  r.baseColor = m.baseColor * c;
  r.diffuse = m.diffuse * c;
  r.ambient = m.ambient * c;
  r.metallic = m.metallic * metallicRoughness.z;
  r.roughness = m.roughness * metallicRoughness.y;
  return r;
}

// The layers' textures, each multiplying its factor (texel channels as the extensions'
// READMEs give them; absent textures pass vec4(1.0f)): KHR_materials_clearcoat's clearcoat =
// clearcoatFactor x clearcoatTexture.r and clearcoatRoughness = clearcoatRoughnessFactor x
// clearcoatRoughnessTexture.g; KHR_materials_specular's specular = specularFactor x
// specularTexture.a and specularColor = specularColorFactor x specularColorTexture.rgb (the
// texel decoded from sRGB; specularColor also carries the IOR's F0 / 0.04, a constant factor);
// KHR_materials_sheen's sheenColor = sheenColorFactor x sheenColorTexture.rgb (decoded from
// sRGB) and sheenRoughness = sheenRoughnessFactor x sheenRoughnessTexture.a.
SL_INLINE SurfaceMaterial texturedLayers(SL_IN(SurfaceMaterial) m, vec4 clearcoat, vec4 clearcoatRoughness,
                                         vec4 specular, vec4 specularColor, vec4 sheenColor, vec4 sheenRoughness) {
  SurfaceMaterial r = m;
  r.clearcoat = m.clearcoat * clearcoat.x;
  r.clearcoatRoughness = m.clearcoatRoughness * clearcoatRoughness.y;
  r.specularWeight = m.specularWeight * specular.w;
  r.specularColor = m.specularColor * vec3(specularColor.x, specularColor.y, specularColor.z);
  r.sheenColor = m.sheenColor * vec3(sheenColor.x, sheenColor.y, sheenColor.z);
  r.sheenRoughness = m.sheenRoughness * sheenRoughness.w;
  return r;
}

// A tangent-space normal map (glTF 2.0 specification 3.9.3): the texel t decoded as
// 2 t - 1, its x and y scaled by `scale`, taken to world space by the frame of the unit
// normal n and the tangent (Gram-Schmidt against n; bitangent cross(n, t) * sign(handedness))
// and normalized. A degenerate tangent or result keeps n.
SL_INLINE vec3 perturbNormal(vec3 n, vec3 tangent, float handedness, vec4 texel, float scale) {
  vec3 t = tangent - n * dot(n, tangent);
  float len = length(t);
  if (len < 1e-6f) return n;
  t = t * (1.0f / len);
  vec3 b = cross(n, t) * (handedness < 0.0f ? -1.0f : 1.0f);
  vec3 p = t * ((2.0f * texel.x - 1.0f) * scale) + b * ((2.0f * texel.y - 1.0f) * scale) +
           n * (2.0f * texel.z - 1.0f);
  float plen = length(p);
  return plen > 1e-12f ? p * (1.0f / plen) : n;
}

// The coat's normal (KHR_materials_clearcoat): "if clearcoatNormalTexture is not given, no
// normal mapping is applied to the clear coat layer, even if normal mapping is applied to the
// base material"; given, it perturbs the interpolated normal n as perturbNormal does, with
// its own scale. `mapped`: the coat has a normal map (its texel `texel`).
SL_INLINE vec3 texturedCoatNormal(vec3 n, vec3 tangent, float handedness, bool mapped, vec4 texel, float scale) {
  return mapped ? perturbNormal(n, tangent, handedness, texel, scale) : n;
}

// What multiplies a light's contribution for ambient occlusion: glTF 2.0 specification 3.9.3,
// 1 + strength (R - 1), applied to ambient lights only (directional, point and spot light is
// not occluded by it).
SL_INLINE float lightOcclusion(int lightType, float occlusionR, float strength) {
  return lightType == LIGHT_AMBIENT ? 1.0f + strength * (occlusionR - 1.0f) : 1.0f;
}

// The pixel's alpha (glTF 2.0 specification 3.9.4): opacity x the base colour texel's alpha;
// OPAQUE: the material's opacity (texel alpha ignored); MASK: 1 where that alpha >= cutoff,
// else 0, and a backend discards the fragment (no colour, no depth) when this returns 0.
SL_INLINE float surfaceAlpha(int alphaMode, float opacity, float texelAlpha, float cutoff) {
  if (alphaMode == ALPHA_OPAQUE) return opacity;
  float a = opacity * texelAlpha;
  if (alphaMode == ALPHA_MASK) return a >= cutoff ? 1.0f : 0.0f;
  return a;
}
