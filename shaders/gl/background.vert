// The environment background: one triangle that covers the viewport.

void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0f - 1.0f;
  gl_Position = vec4(p, 0.0f, 1.0f);
}
