// Shadow visibility where the lighting is (pipeline.h's shadowVisibility, shadowLanes): the
// shared lookup of shaders/shading/shadow.glsl over the maps the shadow pass rendered, or
// exact shadow rays, with the arguments shaders/gl/lighting.glsl's shadeAll passes
// (scene.frag's geometric normal for phong).
#include <shadelab/render/cpu/exact_shadows.h>
#include <shadelab/render/cpu/pipeline.h>

#include <glm/geometric.hpp>

namespace shadelab::render::cpu {

glm::vec3 phongShadowNormal(glm::vec3 n, glm::vec3 faceNormal) {
  // As scene.frag: the face normal on the side of the (interpolated) shading normal.
  return glm::dot(faceNormal, n) < 0.0f ? -faceNormal : faceNormal;
}

void shadowVisibility(const FrameContext& frame, shading::ShadowSampler& sampler, glm::vec3 p, glm::vec3 ng,
                      float* visibility) {
  const FrameShadows& sh = *frame.shadows;
  for (std::size_t k = 0; k < sh.setup.lights.size(); ++k) {
    const scene::LightShadow& ls = sh.setup.lights[k];
    const shading::PunctualLight& light = frame.view.lights[ls.light];
    const shading::LightSample sample = shading::sampleLight(light, p);
    // Where the light sends nothing (outside a spot's cone) shadeLight gives 0 whatever the
    // visibility: the lookup (or the ray) would change nothing.
    visibility[k] = 1.0f;
    if (sample.radiance != glm::vec3(0.0f))
      visibility[k] = ls.settings.filter == scene::ShadowFilter::Exact
                          ? sh.exact->visibility(light, p, ng)
                          : sampler.shadowVisibility(ls.params, p, ng, sample.l);
  }
}

shading::ShadowSampler shadowSampler(const FrameContext& frame) {
  shading::ShadowSampler sampler;
  sampler.texels = frame.shadows->texels.get();
  sampler.layerSize = frame.shadows->setup.layerSize;
  return sampler;
}

void shadowLanes(const FrameContext& frame, ShadeLanes& s, int count, bool phong) {
  const FrameShadows& sh = *frame.shadows;
  shading::ShadowSampler sampler = shadowSampler(frame);  // its filters are non-const members: one per call
  const std::size_t lights = sh.setup.lights.size();
  for (int i = 0; i < count; ++i) {
    const glm::vec3 p(s.values[kLaneP][i], s.values[kLaneP + 1][i], s.values[kLaneP + 2][i]);
    const glm::vec3 n(s.values[kLaneN][i], s.values[kLaneN + 1][i], s.values[kLaneN + 2][i]);
    const glm::vec3 ng =
        phong
            ? phongShadowNormal(n, glm::vec3(s.geometricNormal[0][i], s.geometricNormal[1][i], s.geometricNormal[2][i]))
            : n;
    float visibility[kShadowRows];
    shadowVisibility(frame, sampler, p, ng, visibility);
    for (std::size_t k = 0; k < lights; ++k) s.visibility[k][i] = visibility[k];
  }
  for (int i = count; i < kLanes; ++i)
    for (std::size_t k = 0; k < lights; ++k) s.visibility[k][i] = s.visibility[k][count - 1];
}

}  // namespace shadelab::render::cpu
