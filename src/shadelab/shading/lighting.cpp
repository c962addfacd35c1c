#include <shadelab/shading/lighting.h>

#include <shadelab/shading/energy.h>
#include <shadelab/shading/frame.h>
#include <shadelab/shading/texture.h>

#include <glm/geometric.hpp>

namespace shadelab::shading {

glm::vec3 shadeAll(const MaterialShading& material, const PunctualLight* lights, int lightCount, const ViewPoint& view,
                   glm::vec3 p, glm::vec3 n, glm::vec4 tangent, const float* visibility, float occlusionR,
                   float occlusionStrength, const EnvironmentShading* environment) {
  const ShadingFrame f = makeShadingFrame(n, glm::vec3(tangent), tangent.w, material.cosRotation, material.sinRotation);
  const glm::vec3 v = viewVector(p, view.eye, view.towardCamera, view.orthographic);
  SurfaceMaterial m = material.surface;
  m.energyCompensation = material.energyCompensation ? ggxEnergyCompensation(glm::dot(n, v), m.roughness) : 0.0f;
  glm::vec3 c = coatedEmission(m, material.emissive, f.n, v);
  for (int i = 0; i < lightCount; ++i)
    c += shadeLight(m, lights[i], p, f.n, f.t, f.b, v, visibility ? visibility[i] : 1.0f) *
         lightOcclusion(lights[i].type, occlusionR, occlusionStrength);
  if (environment)
    c += environment->sampler.shadeEnvironment(environment->light, m, f.n, f.t, f.b, v) *
         lightOcclusion(LIGHT_AMBIENT, occlusionR, occlusionStrength);
  return c;
}

}  // namespace shadelab::shading
