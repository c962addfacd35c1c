// The environment light's two maps (src/shadelab/render/gl/environment_textures.h), read
// by explicit texel fetches: shading/environment.glsl's environmentTexel and
// environmentSourceTexel. Spliced before shading/environment.glsl in the programs that
// draw with an environment light (ENVIRONMENT) and in the background's.

uniform sampler2D u_environmentAtlas;   // RGB32F: the prefiltered levels
uniform sampler2D u_environmentSource;  // RGB32F: the equirectangular map, row 0 its top row

vec3 environmentTexel(int x, int y) { return texelFetch(u_environmentAtlas, ivec2(x, y), 0).xyz; }
vec3 environmentSourceTexel(int x, int y) { return texelFetch(u_environmentSource, ivec2(x, y), 0).xyz; }
