// The split-sum DFG table (src/shadelab/shading/dfg.h): the GLSL side of the dfgTerms that
// shading/brdf.glsl declares. Explicit texel fetches and the same bilinear weights as the
// C++ side (shading::dfgTerms), so both backends read the same numbers.

uniform sampler2D u_dfg;  // RGB32F, width = NoV, height = roughness
uniform int u_dfgSize;

vec3 dfgTerms(float NoV, float roughness) {
  float x = clamp(NoV, 0.0f, 1.0f) * float(u_dfgSize - 1);
  float y = clamp(roughness, 0.0f, 1.0f) * float(u_dfgSize - 1);
  int i0 = min(int(x), u_dfgSize - 2);
  int j0 = min(int(y), u_dfgSize - 2);
  float fx = x - float(i0);
  float fy = y - float(j0);
  vec3 bottom = mix(texelFetch(u_dfg, ivec2(i0, j0), 0).xyz, texelFetch(u_dfg, ivec2(i0 + 1, j0), 0).xyz, fx);
  vec3 top = mix(texelFetch(u_dfg, ivec2(i0, j0 + 1), 0).xyz, texelFetch(u_dfg, ivec2(i0 + 1, j0 + 1), 0).xyz, fx);
  return mix(bottom, top, fy);
}

// KHR_materials_sheen's directional albedo (src/shadelab/shading/sheen.h): the GLSL side of
// the sheenAlbedo that shading/brdf.glsl declares, read like the DFG terms above.
uniform sampler2D u_sheenAlbedo;  // R32F, width = NoV, height = sheen roughness
uniform int u_sheenAlbedoSize;

float sheenAlbedo(float NoV, float sheenRoughness) {
  float x = clamp(NoV, 0.0f, 1.0f) * float(u_sheenAlbedoSize - 1);
  float y = clamp(sheenRoughness, 0.0f, 1.0f) * float(u_sheenAlbedoSize - 1);
  int i0 = min(int(x), u_sheenAlbedoSize - 2);
  int j0 = min(int(y), u_sheenAlbedoSize - 2);
  float fx = x - float(i0);
  float fy = y - float(j0);
  float bottom = mix(texelFetch(u_sheenAlbedo, ivec2(i0, j0), 0).x, texelFetch(u_sheenAlbedo, ivec2(i0 + 1, j0), 0).x, fx);
  float top = mix(texelFetch(u_sheenAlbedo, ivec2(i0, j0 + 1), 0).x, texelFetch(u_sheenAlbedo, ivec2(i0 + 1, j0 + 1), 0).x, fx);
  return mix(bottom, top, fy);
}
