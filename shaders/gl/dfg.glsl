// The split-sum DFG table (src/shadelab/shading/dfg.h): the GLSL side of the dfgTerms that
// shading/brdf.glsl declares. Explicit texel fetches and the same bilinear weights as the
// C++ side (shading::dfgTerms), so both backends read the same numbers.

uniform sampler2D u_dfg;  // RGB32F, width = NoV, height = roughness
uniform int u_dfgSize;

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

vec4 tableValue(sampler2D table, TableTap t) {
  vec4 bottom = mix(texelFetch(table, t.texel, 0), texelFetch(table, t.texel + ivec2(1, 0), 0), t.w.x);
  vec4 top = mix(texelFetch(table, t.texel + ivec2(0, 1), 0), texelFetch(table, t.texel + ivec2(1, 1), 0), t.w.x);
  return mix(bottom, top, t.w.y);
}

vec3 dfgTerms(float NoV, float roughness) {
  return tableValue(u_dfg, tableTap(NoV, roughness, u_dfgSize)).xyz;
}

// KHR_materials_sheen's directional albedo (src/shadelab/shading/sheen.h): the GLSL side of
// the sheenAlbedo that shading/brdf.glsl declares, read like the DFG terms above.
uniform sampler2D u_sheenAlbedo;  // R32F, width = NoV, height = sheen roughness
uniform int u_sheenAlbedoSize;

float sheenAlbedo(float NoV, float sheenRoughness) {
  return tableValue(u_sheenAlbedo, tableTap(NoV, sheenRoughness, u_sheenAlbedoSize)).x;
}
