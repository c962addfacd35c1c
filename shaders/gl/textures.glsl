// The material textures of the fragment stage (TEXTURES programs): one sampler and one slot
// per scene::MaterialTextures binding, sampled with textureLod at the level of detail of
// shading/texture.glsl, so the CPU backend's sampleTrilinear at the same lod matches.

struct TextureSlot {
  int uvSet;  // 0: a_uv, 1: a_uv1; -1: no texture (the lookup returns vec4(1))
  vec3 row0;  // the KHR_texture_transform matrix's first two rows
  vec3 row1;
  vec2 size;  // level 0, in texels
};

uniform TextureSlot u_baseColorSlot;
uniform TextureSlot u_metallicRoughnessSlot;
uniform TextureSlot u_normalSlot;
uniform TextureSlot u_occlusionSlot;
uniform TextureSlot u_emissiveSlot;
uniform TextureSlot u_clearcoatSlot;
uniform TextureSlot u_clearcoatRoughnessSlot;
uniform TextureSlot u_clearcoatNormalSlot;
uniform TextureSlot u_specularSlot;
uniform TextureSlot u_specularColorSlot;
uniform TextureSlot u_sheenColorSlot;
uniform TextureSlot u_sheenRoughnessSlot;
uniform sampler2D u_baseColorMap;  // RGBA32F mip chains, GL_LINEAR_MIPMAP_LINEAR
uniform sampler2D u_metallicRoughnessMap;
uniform sampler2D u_normalMap;
uniform sampler2D u_occlusionMap;
uniform sampler2D u_emissiveMap;
uniform sampler2D u_clearcoatMap;
uniform sampler2D u_clearcoatRoughnessMap;
uniform sampler2D u_clearcoatNormalMap;
uniform sampler2D u_specularMap;
uniform sampler2D u_specularColorMap;
uniform sampler2D u_sheenColorMap;
uniform sampler2D u_sheenRoughnessMap;
uniform float u_normalScale;
uniform float u_clearcoatNormalScale;
uniform float u_occlusionStrength;
uniform int u_alphaMode;  // ALPHA_OPAQUE, ALPHA_MASK, ALPHA_BLEND
uniform float u_alphaCutoff;

// Both UV sets at this pixel and their derivatives along window x and y.
struct UvFootprint {
  vec4 uvs;
  vec4 ddx;
  vec4 ddy;
};

// r: 1 / clip w (gl_FragCoord.w) for perspective-correct UVs, 1 for screen-space ones.
// q = uvs r and r are affine in window coordinates, so their screen differences are exact
// (up to rounding) and perspectiveUvDerivative turns them into the analytic derivative at
// this pixel, the same the CPU backend computes from its triangle's gradients. Call in
// uniform control flow (it takes screen derivatives).
UvFootprint uvFootprint(vec4 uvs, float r) {
  vec4 dqx = dFdx(uvs * r);
  vec4 dqy = dFdy(uvs * r);
  float drx = dFdx(r);
  float dry = dFdy(r);
  UvFootprint f;
  f.uvs = uvs;
  f.ddx = vec4(perspectiveUvDerivative(uvs.xy, r, dqx.xy, drx), perspectiveUvDerivative(uvs.zw, r, dqx.zw, drx));
  f.ddy = vec4(perspectiveUvDerivative(uvs.xy, r, dqy.xy, dry), perspectiveUvDerivative(uvs.zw, r, dqy.zw, dry));
  return f;
}

vec4 sampleSlot(sampler2D map, TextureSlot s, UvFootprint f) {
  if (s.uvSet < 0) return vec4(1.0f);
  vec2 uv = s.uvSet == 0 ? f.uvs.xy : f.uvs.zw;
  vec2 dx = s.uvSet == 0 ? f.ddx.xy : f.ddx.zw;
  vec2 dy = s.uvSet == 0 ? f.ddy.xy : f.ddy.zw;
  float lod = textureLodFromDerivatives(transformUvDerivative(s.row0, s.row1, dx),
                                        transformUvDerivative(s.row0, s.row1, dy), s.size);
  return textureLod(map, transformUv(s.row0, s.row1, uv), lod);
}
