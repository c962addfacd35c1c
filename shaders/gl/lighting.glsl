// Uniforms and the per-light loop shared by the stages that light (vertex for gouraud,
// geometry for flat, fragment for phong). The formulas themselves are in shading/*.glsl.

const int MAX_LIGHTS = 64;  // scene::kMaxLights
uniform PunctualLight u_lights[MAX_LIGHTS];
uniform int u_lightCount;
uniform SurfaceMaterial u_material;
uniform vec3 u_emissive;
uniform vec2 u_anisotropyRotation;  // cos, sin of the material's anisotropy_rotation
uniform bool u_energyCompensation;
uniform vec3 u_eye;
uniform vec3 u_towardCamera;
uniform bool u_orthographic;

#if defined(ENVIRONMENT)
uniform EnvironmentLight u_environment;  // its maps: gl/environment_maps.glsl
#endif

#if defined(SHADOWS)
const int MAX_SHADOW_LIGHTS = 8;  // scene::kMaxShadowLights
uniform ShadowLight u_shadows[MAX_SHADOW_LIGHTS];
uniform int u_lightShadow[MAX_LIGHTS];  // per light: index into u_shadows, -1 none
#endif

// ng: the geometric normal, for the shadow lookup's normal offset and slope bias (the face
// normal for flat and phong shading, the vertex normal for gouraud). `m` and `emissive` are
// the material at this point (textured or the uniforms); occlusionR and occlusionStrength
// scale ambient and environment light only (lightOcclusion in shading/texture.glsl;
// strength 0: none).
vec3 shadeAllWith(SurfaceMaterial m, vec3 emissive, float occlusionR, float occlusionStrength, vec3 p, vec3 n,
                  vec4 tangent, vec3 ng) {
  ShadingFrame f = makeShadingFrame(n, tangent.xyz, tangent.w, u_anisotropyRotation.x,
                                    u_anisotropyRotation.y);
  vec3 v = viewVector(p, u_eye, u_towardCamera, u_orthographic);
  m.energyCompensation = 0.0f;
  if (u_energyCompensation)
    m.energyCompensation = ggxEnergyCompensationFactor(ggxSpecularAlbedo(dot(n, v), m.roughness));
  vec3 c = coatedEmission(m, surfaceEmission(m, emissive), f.n, v);
  for (int i = 0; i < u_lightCount; ++i) {
    float visibility = 1.0f;
#if defined(SHADOWS)
    int k = u_lightShadow[i];
    if (k >= 0) visibility = shadowVisibility(u_shadows[k], p, ng, sampleLight(u_lights[i], p).l);
#endif
    c += shadeLight(m, u_lights[i], p, f.n, f.t, f.b, v, visibility) *
         lightOcclusion(u_lights[i].type, occlusionR, occlusionStrength);
  }
#if defined(ENVIRONMENT)
  c += shadeEnvironment(u_environment, m, f.n, f.t, f.b, v) * lightOcclusion(LIGHT_AMBIENT, occlusionR, occlusionStrength);
#endif
  return c;
}

// The untextured material of the uniforms.
vec3 shadeAll(vec3 p, vec3 n, vec4 tangent, vec3 ng) {
  return shadeAllWith(u_material, u_emissive, 1.0f, 0.0f, p, n, tangent, ng);
}
