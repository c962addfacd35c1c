// Every shading frequency's vertex stage. SHADING_FLAT / SHADING_GOURAUD / SHADING_PHONG are
// defined by the program's header; TEXTURES adds the UV sets, and INTERP_SCREEN asks for
// screen-space (affine) interpolation.
//
// Every varying is perspective-correct (GLSL's default, `smooth`). Screen-space interpolation
// of an attribute a is carried as a * w together with w (clip w): the perspective-correct
// interpolation of a * w over that of w is a's affine interpolation between the projected
// vertices, and a clipper (near plane, guard band) preserves both exactly, so the fragment
// stage's quotient survives any clipping on every driver. (`noperspective` varyings do not:
// llvmpipe returns NaN for them on triangles it clips.) The stage that feeds the rasterizer
// carries: this one, or flat shading's geometry stage.

in vec3 a_position;
in vec3 a_normal;
in vec4 a_tangent;
#if defined(TEXTURES)
in vec2 a_uv;
in vec2 a_uv1;
in vec4 a_color;  // COLOR_0; (1, 1, 1, 1) where the mesh has none
#endif

uniform mat4 u_clipFromWorld;
uniform mat4 u_worldFromObject;
uniform mat3 u_normalFromObject;  // inverse transpose, computed once per object on the CPU

#if defined(SHADING_GOURAUD)
out vec3 v_color;
#else
// flat: consumed by the geometry stage; phong: interpolated to the fragment stage.
out vec3 v_worldPos;
out vec3 v_normal;
out vec4 v_tangent;
#endif
#if defined(TEXTURES)
out vec4 v_uvs;  // (uv0, uv1), interpolated as every other varying
out vec4 v_vertexColor;
#endif

#if defined(INTERP_SCREEN) && !defined(SHADING_FLAT)
out float v_clipW;
#define CARRY(a) ((a) * gl_Position.w)
#else
#define CARRY(a) (a)
#endif

void main() {
  vec4 world = u_worldFromObject * vec4(a_position, 1.0f);
  vec3 n = normalize(u_normalFromObject * a_normal);
  vec4 t = vec4(mat3(u_worldFromObject) * a_tangent.xyz, a_tangent.w);
  gl_Position = u_clipFromWorld * world;
#if defined(INTERP_SCREEN) && !defined(SHADING_FLAT)
  v_clipW = gl_Position.w;
#endif
#if defined(SHADING_GOURAUD)
  v_color = CARRY(shadeAll(world.xyz, n, t, n));  // gouraud: shadows per vertex, like the lighting
#else
  v_worldPos = CARRY(world.xyz);
  v_normal = CARRY(n);
  v_tangent = CARRY(t);
#endif
#if defined(TEXTURES)
  v_uvs = CARRY(vec4(a_uv, a_uv1));
  v_vertexColor = CARRY(a_color);
#endif
}
