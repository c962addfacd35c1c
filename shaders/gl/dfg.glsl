// The tables over (n.v, roughness) that both backends interpolate, the GLSL side of what
// shading/brdf.glsl declares: the split-sum DFG terms (src/shadelab/shading/dfg.h), the
// single-scattering GGX albedo (energy.h) and KHR_materials_sheen's albedo (sheen.h).
// Explicit texel fetches and the same bilinear weights as the C++ side
// (shading::bilinearTableLookup), so both backends read the same numbers.
//
// One RGBA32F 2D array texture holds them all, so that they take a single texture unit
// (OpenGL 3.3 guarantees 16 and the material maps need 12): layer 0 is (A, B, C) of the DFG
// table and E_ss of the GGX albedo table, layer 1 the sheen albedo in R (filled at the first
// sheened material). Width = NoV, height = roughness, the same size for every table.
uniform sampler2DArray u_tables;
uniform int u_tableSize;

const int TABLE_DFG_GGX_ALBEDO = 0;
const int TABLE_SHEEN_ALBEDO = 1;

// Where shading::bilinearTableLookup reads a size x size table: the lower texel and the
// weights toward the next.
struct TableTap {
  ivec2 texel;
  vec2 w;
};

TableTap tableTap(float NoV, float roughness, int size) {
  vec2 xy = clamp(vec2(NoV, roughness), 0.0f, 1.0f) * float(size - 1);
  TableTap t;
  t.texel = min(ivec2(xy), ivec2(size - 2));
  t.w = xy - vec2(t.texel);
  return t;
}

vec4 tableValue(int layer, TableTap t) {
  ivec3 p = ivec3(t.texel, layer);
  vec4 bottom = mix(texelFetch(u_tables, p, 0), texelFetch(u_tables, p + ivec3(1, 0, 0), 0), t.w.x);
  vec4 top = mix(texelFetch(u_tables, p + ivec3(0, 1, 0), 0), texelFetch(u_tables, p + ivec3(1, 1, 0), 0), t.w.x);
  return mix(bottom, top, t.w.y);
}

vec3 dfgTerms(float NoV, float roughness) {
  return tableValue(TABLE_DFG_GGX_ALBEDO, tableTap(NoV, roughness, u_tableSize)).xyz;
}

// shading::ggxSpecularAlbedo: E_ss, for the energy compensation (gl/lighting.glsl).
float ggxSpecularAlbedo(float NoV, float roughness) {
  return tableValue(TABLE_DFG_GGX_ALBEDO, tableTap(NoV, roughness, u_tableSize)).w;
}

// KHR_materials_sheen's directional albedo (src/shadelab/shading/sheen.h): the GLSL side of
// the sheenAlbedo that shading/brdf.glsl declares, at (NoV, sheen roughness).
float sheenAlbedo(float NoV, float sheenRoughness) {
  return tableValue(TABLE_SHEEN_ALBEDO, tableTap(NoV, sheenRoughness, u_tableSize)).x;
}
