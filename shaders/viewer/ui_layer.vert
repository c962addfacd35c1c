// The UI layer's composite (src/shadelab/viewer/ui_layer.h): rectangles in framebuffer
// pixels, GL origin, mapped onto the whole framebuffer.

in vec2 a_position;

uniform vec2 u_framebufferSize;

void main() {
  gl_Position = vec4(a_position / u_framebufferSize * 2.0f - 1.0f, 0.0f, 1.0f);
}
