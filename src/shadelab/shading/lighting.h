// The lighting sum for C++ callers that light one point at a time (the CPU backend's
// reference path, tests): shaders/gl/lighting.glsl's shadeAllWith, with the material's
// constants as both backends take them. The CPU backend's kernels compute the same sum over
// lanes (render/cpu/shade_kernel.h).
#pragma once

#include <shadelab/shading/environment.h>
#include <shadelab/shading/shading.h>

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace shadelab::shading {

// What the lighting sum takes from a material (scene::Material::shading): the reflection
// model's parameters (surface.energyCompensation 0: it depends on n.v, shadeAll fills it),
// the emissive term, the tangent's rotation about the normal as cosine and sine (the
// material's anisotropy_rotation), and whether the cook-torrance lobe is energy-compensated.
struct MaterialShading {
  SurfaceMaterial surface{};
  glm::vec3 emissive{0.0f};
  float cosRotation = 1.0f;
  float sinRotation = 0.0f;
  bool energyCompensation = false;
};

// Where V points: normalize(eye - p), or towardCamera for an orthographic camera.
struct ViewPoint {
  glm::vec3 eye{0.0f};
  glm::vec3 towardCamera{0.0f, 0.0f, 1.0f};
  bool orthographic = false;
};

// emissive + sum over the lights of shadeLight(m, light, p, n, t, b, v, visibility[i]) *
// lightOcclusion(light type, occlusionR, occlusionStrength), as shadeAllWith: the frame from
// the unit normal n and `tangent` (xyz, handedness w) rotated by the material's rotation
// (makeShadingFrame), v from `view`, m.energyCompensation = ggxEnergyCompensation(n.v,
// roughness) when the material asks for it. visibility null: 1 for every light. With an
// `environment`, plus its shadeEnvironment, scaled as ambient light by lightOcclusion.
glm::vec3 shadeAll(const MaterialShading& material, const PunctualLight* lights, int lightCount, const ViewPoint& view,
                   glm::vec3 p, glm::vec3 n, glm::vec4 tangent, const float* visibility, float occlusionR = 1.0f,
                   float occlusionStrength = 0.0f, const EnvironmentShading* environment = nullptr);

}  // namespace shadelab::shading
