// Flat shading: lighting once per triangle at the centroid of its world positions with the
// face normal (thesis eq. 4-4), one colour for the whole triangle.

layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in vec3 v_worldPos[];
in vec3 v_normal[];
in vec4 v_tangent[];

flat out vec3 g_color;

#if defined(TEXTURES)
// Passed through per vertex: the base colour texture (times the vertex colour) modulates the
// face colour per pixel.
// Screen-space interpolation is carried as uv * w with w (scene.vert says why).
in vec4 v_uvs[];
in vec4 v_vertexColor[];
out vec4 g_uvs;
out vec4 g_vertexColor;
#if defined(INTERP_SCREEN)
out float g_clipW;
#endif
#endif

void main() {
  vec3 a = v_worldPos[0];
  vec3 b = v_worldPos[1];
  vec3 c = v_worldPos[2];
  vec3 n = triangleFaceNormal(a, b, c);
  vec3 centre = (a + b + c) * (1.0f / 3.0f);
  vec4 t = vec4(v_tangent[0].xyz + v_tangent[1].xyz + v_tangent[2].xyz, v_tangent[0].w);
  vec3 color = shadeAll(centre, n, t, n);  // shadows at the centroid, like the lighting
  for (int i = 0; i < 3; ++i) {
    gl_Position = gl_in[i].gl_Position;
    g_color = color;
#if defined(TEXTURES) && defined(INTERP_SCREEN)
    g_uvs = v_uvs[i] * gl_in[i].gl_Position.w;
    g_vertexColor = v_vertexColor[i] * gl_in[i].gl_Position.w;
    g_clipW = gl_in[i].gl_Position.w;
#elif defined(TEXTURES)
    g_uvs = v_uvs[i];
    g_vertexColor = v_vertexColor[i];
#endif
    EmitVertex();
  }
  EndPrimitive();
}
