// The environment background: at each pixel centre, the ray from the near to the far plane
// (inverse(clipFromWorld) of NDC z = -1 and 1, as the exact renderer's rays), its direction
// looked up by shading/environment.glsl's environmentBackground. Linear radiance, alpha 1;
// the frame's exposure and tone map apply to it as to everything else.

uniform mat4 u_worldFromClip;
uniform vec4 u_viewport;  // x, y, width, height in window pixels
uniform EnvironmentLight u_environment;

out vec4 o_color;

void main() {
  vec2 ndc = (gl_FragCoord.xy - u_viewport.xy) / u_viewport.zw * 2.0f - 1.0f;
  vec4 near = u_worldFromClip * vec4(ndc, -1.0f, 1.0f);
  vec4 far = u_worldFromClip * vec4(ndc, 1.0f, 1.0f);
  vec3 d = normalize(far.xyz / far.w - near.xyz / near.w);
  o_color = vec4(environmentBackground(u_environment, d), 1.0f);
}
