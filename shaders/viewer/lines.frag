// Overlay lines in one linear colour each; drawn into the linear scene buffer, so the
// present pass encodes them like the scene, or over the CPU backend's encoded frame (sRGB
// target, GL_FRAMEBUFFER_SRGB on) with the exposure applied here instead.

in vec3 v_color;
out vec4 o_color;

uniform float u_colorScale;  // 1, or the exposure over an already encoded frame

void main() { o_color = vec4(v_color * u_colorScale, 1.0f); }
