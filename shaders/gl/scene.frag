// Every shading frequency's fragment stage.

#if defined(SHADING_FLAT)
flat in vec3 g_color;
#elif defined(SHADING_GOURAUD)
in vec3 v_color;
#else
in vec3 v_worldPos;
in vec3 v_normal;
in vec4 v_tangent;
#endif

#if defined(TEXTURES)
#if defined(SHADING_FLAT)
in vec4 g_uvs;
in vec4 g_vertexColor;
#define FRAG_UVS g_uvs
#define FRAG_VERTEX_COLOR g_vertexColor
#else
in vec4 v_uvs;
in vec4 v_vertexColor;
#define FRAG_UVS v_uvs
#define FRAG_VERTEX_COLOR v_vertexColor
#endif
#endif

// Screen-space interpolation arrives as a * w and w, both perspective-correct (scene.vert
// says why); AT_PIXEL(a) is a's value at this pixel either way.
#if defined(INTERP_SCREEN) && defined(SHADING_FLAT)
#if defined(TEXTURES)
in float g_clipW;
#endif
#define AT_PIXEL(a) ((a) / g_clipW)
#elif defined(INTERP_SCREEN)
in float v_clipW;
#define AT_PIXEL(a) ((a) / v_clipW)
#else
#define AT_PIXEL(a) (a)
#endif

uniform float u_opacity;

out vec4 o_color;

void main() {
#if !defined(SHADING_FLAT) && !defined(SHADING_GOURAUD)
  vec3 worldPos = AT_PIXEL(v_worldPos);
  vec4 tangent = AT_PIXEL(v_tangent);
#endif
#if defined(TEXTURES)
#if defined(INTERP_SCREEN)
  UvFootprint footprint = uvFootprint(AT_PIXEL(FRAG_UVS), 1.0f);  // affine UVs: r = 1
#else
  UvFootprint footprint = uvFootprint(FRAG_UVS, gl_FragCoord.w);  // r = 1 / clip w
#endif
  // glTF 2.0 3.9.2: base colour = factor x texture x COLOR_0 (the factor is in u_material).
  vec4 baseTexel = sampleSlot(u_baseColorMap, u_baseColorSlot, footprint) * AT_PIXEL(FRAG_VERTEX_COLOR);
  float alpha = surfaceAlpha(u_alphaMode, u_opacity, baseTexel.w, u_alphaCutoff);
#else
  float alpha = u_opacity;
#endif
#if defined(SHADING_FLAT)
  vec3 color = g_color;
#elif defined(SHADING_GOURAUD)
  vec3 color = AT_PIXEL(v_color);
#else
  // Re-normalize: interpolation shortens the normal (the thesis listing's slip).
  vec3 n = normalize(AT_PIXEL(v_normal));
#if defined(SHADOWS)
  // The triangle's geometric normal from the world position's screen derivatives (taken in
  // uniform control flow), on the shading normal's side.
  vec3 ng = cross(dFdx(worldPos), dFdy(worldPos));
  float len = length(ng);
  ng = len > 0.0f ? ng / len : n;
  if (dot(ng, n) < 0.0f) ng = -ng;
#else
  vec3 ng = n;
#endif
#if defined(TEXTURES)
  // Every map per pixel: the material, the normal, occlusion (ambient only), emission.
  vec4 mrTexel = sampleSlot(u_metallicRoughnessMap, u_metallicRoughnessSlot, footprint);
  SurfaceMaterial material = texturedMaterial(u_material, baseTexel, mrTexel);
  material = texturedLayers(material, sampleSlot(u_clearcoatMap, u_clearcoatSlot, footprint),
                            sampleSlot(u_clearcoatRoughnessMap, u_clearcoatRoughnessSlot, footprint),
                            sampleSlot(u_specularMap, u_specularSlot, footprint),
                            sampleSlot(u_specularColorMap, u_specularColorSlot, footprint),
                            sampleSlot(u_sheenColorMap, u_sheenColorSlot, footprint),
                            sampleSlot(u_sheenRoughnessMap, u_sheenRoughnessSlot, footprint));
  material.clearcoatNormal =
      texturedCoatNormal(n, tangent.xyz, tangent.w, u_clearcoatNormalSlot.uvSet >= 0,
                         sampleSlot(u_clearcoatNormalMap, u_clearcoatNormalSlot, footprint), u_clearcoatNormalScale);
  if (u_normalSlot.uvSet >= 0)
    n = perturbNormal(n, tangent.xyz, tangent.w, sampleSlot(u_normalMap, u_normalSlot, footprint), u_normalScale);
  float occlusionR = sampleSlot(u_occlusionMap, u_occlusionSlot, footprint).x;
  vec3 emissiveTexel = sampleSlot(u_emissiveMap, u_emissiveSlot, footprint).xyz;
  vec3 color = shadeAllWith(material, u_emissive * emissiveTexel, occlusionR,
                            u_occlusionSlot.uvSet >= 0 ? u_occlusionStrength : 0.0f, worldPos, n, tangent, ng);
#else
  vec3 color = shadeAll(worldPos, n, tangent, ng);
#endif
#endif
#if defined(TEXTURES) && !defined(SHADING_PHONG)
  // Flat and gouraud light at vertices or centroids, where no texel is defined: the base
  // colour texel modulates the lit colour per pixel (OpenGL 1.x's GL_MODULATE texture
  // environment); the other maps need per-pixel lighting and apply with phong shading only.
  color *= baseTexel.xyz;
#endif
#if defined(TEXTURES)
  if (u_alphaMode == ALPHA_MASK && alpha == 0.0f) discard;  // after every derivative
#endif
  o_color = vec4(color, alpha);
}
