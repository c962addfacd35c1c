#include <shadelab/scene/shadow_setup.h>

#include <shadelab/core/error.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace shadelab::scene {

namespace {

int filterCode(ShadowFilter f) {
  switch (f) {
    case ShadowFilter::Hard: return shading::SHADOW_FILTER_HARD;
    case ShadowFilter::Pcf: return shading::SHADOW_FILTER_PCF;
    case ShadowFilter::Pcss: return shading::SHADOW_FILTER_PCSS;
    case ShadowFilter::Exact: return shading::SHADOW_FILTER_EXACT;
  }
  return shading::SHADOW_FILTER_HARD;
}

template <class F>
void forEachWorldVertex(const PreparedScene& scene, F&& f) {
  for (const DrawItem& item : scene.items)
    for (const glm::vec3& p : item.mesh->positions) f(glm::vec3(item.worldFromObject * glm::vec4(p, 1.0f)));
}

// Any vector not parallel to `dir`, for lookAt.
glm::vec3 upFor(glm::vec3 dir) {
  return std::abs(dir.y) < 0.99f ? glm::vec3(0.0f, 1.0f, 0.0f) : glm::vec3(0.0f, 0.0f, 1.0f);
}

void fitOrthographic(const PreparedScene& scene, const shading::PunctualLight& light, LightShadow& ls) {
  const glm::mat4 view = glm::lookAt(glm::vec3(0.0f), light.direction, upFor(light.direction));
  glm::vec3 lo(std::numeric_limits<float>::max());
  glm::vec3 hi(-std::numeric_limits<float>::max());
  forEachWorldVertex(scene, [&](glm::vec3 p) {
    const glm::vec3 q(view * glm::vec4(p, 1.0f));
    lo = glm::min(lo, q);
    hi = glm::max(hi, q);
  });
  if (lo.x > hi.x) {  // no geometry
    lo = glm::vec3(-1.0f);
    hi = glm::vec3(1.0f);
  }
  const float size = float(ls.settings.mapSize);
  const glm::vec3 extent = hi - lo;
  const float largest = std::max({extent.x, extent.y, extent.z, 1e-4f});
  // One texel of margin on each side: w' = w * size / (size - 2).
  const float wx = std::max(extent.x, 1e-4f) * size / (size - 2.0f);
  const float wy = std::max(extent.y, 1e-4f) * size / (size - 2.0f);
  const glm::vec2 centre = 0.5f * (glm::vec2(lo.x, lo.y) + glm::vec2(hi.x, hi.y));
  const float depthPad = 0.01f * largest + 1e-4f;
  ls.near = -hi.z - depthPad;  // view z is minus the depth along the light's direction
  ls.far = -lo.z + depthPad;
  const glm::mat4 proj = glm::ortho(centre.x - 0.5f * wx, centre.x + 0.5f * wx, centre.y - 0.5f * wy,
                                    centre.y + 0.5f * wy, ls.near, ls.far);
  shading::ShadowLight& s = ls.params;
  s.projection = shading::SHADOW_PROJECTION_ORTHOGRAPHIC;
  s.lightClipFromWorld = proj * view;
  s.position = glm::vec3(0.0f);
  s.texelWorld = std::max(wx, wy) / size;
  s.texelPerDistance = 0.0f;
  s.depthScale = 1.0f / (ls.far - ls.near);
  s.nearDepth = 0.0f;
  ls.layerCount = 1;
  ls.layerClipFromWorld[0] = s.lightClipFromWorld;
}

// far = 1.01 x the largest vertex distance from the light, near = far / 1000.
void fitDistanceRange(const PreparedScene& scene, glm::vec3 position, LightShadow& ls) {
  float maxDistance = 0.0f;
  forEachWorldVertex(scene, [&](glm::vec3 p) { maxDistance = std::max(maxDistance, glm::distance(p, position)); });
  ls.far = std::max(1.01f * maxDistance, 1e-3f);
  ls.near = ls.far * 1e-3f;
  ls.params.position = position;
  ls.params.depthScale = 1.0f / ls.far;
  ls.params.nearDepth = ls.near / ls.far;
  ls.params.texelWorld = 0.0f;
}

void fitPerspective(const PreparedScene& scene, const shading::PunctualLight& light, float outerCone, LightShadow& ls) {
  fitDistanceRange(scene, light.position, ls);
  const float size = float(ls.settings.mapSize);
  // The outer cone inscribed in the square frustum, plus a texel at the rim.
  const float halfTan = std::tan(glm::radians(std::max(outerCone, 0.5f))) * size / (size - 2.0f);
  const glm::mat4 view = glm::lookAt(light.position, light.position + light.direction, upFor(light.direction));
  const glm::mat4 proj = glm::perspective(2.0f * std::atan(halfTan), 1.0f, ls.near, ls.far);
  shading::ShadowLight& s = ls.params;
  s.projection = shading::SHADOW_PROJECTION_PERSPECTIVE;
  s.lightClipFromWorld = proj * view;
  s.texelPerDistance = 2.0f * halfTan / size;
  ls.layerCount = 1;
  ls.layerClipFromWorld[0] = s.lightClipFromWorld;
}

void fitCube(const PreparedScene& scene, glm::vec3 position, LightShadow& ls) {
  fitDistanceRange(scene, position, ls);
  shading::ShadowLight& s = ls.params;
  s.projection = shading::SHADOW_PROJECTION_CUBE;
  s.lightClipFromWorld = glm::mat4(1.0f);
  s.texelPerDistance = 2.0f / float(ls.settings.mapSize);  // a face spans [-ma, ma]
  ls.layerCount = 6;
  // clip = (sc, tc, A ma + B, ma) of r = p - position: ndc = (sc/ma, tc/ma) as the lookup's
  // face coordinates, depth -1 at ma = near and 1 at ma = far (as glm::perspective).
  const float n = ls.near, f = ls.far;
  const float a = (f + n) / (f - n), b = -2.0f * f * n / (f - n);
  for (int face = 0; face < 6; ++face) {
    glm::mat4 m(0.0f);
    for (int c = 0; c < 3; ++c) {
      glm::vec3 e(0.0f);
      e[c] = 1.0f;
      const glm::vec3 axes = shading::cubeFaceAxes(face, e);  // column c of r -> (sc, tc, ma)
      m[c][0] = axes.x;
      m[c][1] = axes.y;
      m[c][2] = a * axes.z;
      m[c][3] = axes.z;
    }
    m[3][2] = b;
    ls.layerClipFromWorld[std::size_t(face)] = m * glm::translate(glm::mat4(1.0f), -position);
  }
}

}  // namespace

bool ShadowSetup::hasExact() const {
  return std::any_of(lights.begin(), lights.end(),
                     [](const LightShadow& l) { return l.settings.filter == ShadowFilter::Exact; });
}

ShadowSetup computeShadowSetup(const PreparedScene& scene) {
  ShadowSetup setup;
  setup.lightShadow.assign(scene.lights.size(), -1);
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& light = scene.lights[i];
    if (!light.shadows || light.type == shading::LIGHT_AMBIENT || light.type == shading::LIGHT_ENVIRONMENT) continue;
    if (int(setup.lights.size()) == kMaxShadowLights)
      throw Error((scene.sourceFile.empty() ? std::string() : scene.sourceFile.string() + ": ") + "lights[" +
                  std::to_string(i) + "].shadows: at most " + std::to_string(kMaxShadowLights) +
                  " lights may cast shadows; this is the " + std::to_string(kMaxShadowLights + 1) +
                  "th (turn shadows off on some lights)");
    const shading::PunctualLight& resolved = scene.shadingLights[i];
    LightShadow ls;
    ls.light = i;
    ls.settings = *light.shadows;
    shading::ShadowLight& s = ls.params;
    s.filterMode = filterCode(ls.settings.filter);
    s.mapSize = ls.settings.mapSize;
    s.pcfSize = ls.settings.pcfSize;
    s.bias = ls.settings.bias;
    s.slopeBias = ls.settings.slopeBias;
    s.normalOffset = ls.settings.normalOffset;
    s.lightSize = ls.settings.lightSize;
    if (light.type == shading::LIGHT_DIRECTIONAL) fitOrthographic(scene, resolved, ls);
    else if (light.type == shading::LIGHT_SPOT && light.outerCone <= kMaxPerspectiveSpotCone)
      fitPerspective(scene, resolved, light.outerCone, ls);
    else fitCube(scene, resolved.position, ls);
    if (ls.settings.filter == ShadowFilter::Exact) {
      ls.layerCount = 0;  // ray cast, no map
      s.layer = -1;
    } else {
      s.layer = setup.layerCount;
      setup.layerCount += ls.layerCount;
      setup.layerSize = std::max(setup.layerSize, ls.settings.mapSize);
    }
    setup.lightShadow[i] = int(setup.lights.size());
    setup.lights.push_back(ls);
  }
  return setup;
}

std::vector<std::string> shadowLayerNames(const ShadowSetup& setup) {
  static const char* const kFaces[6] = {"px", "nx", "py", "ny", "pz", "nz"};
  std::vector<std::string> names(std::size_t(setup.layerCount));
  for (const LightShadow& ls : setup.lights) {
    for (int i = 0; i < ls.layerCount; ++i) {
      std::string name = "light" + std::to_string(ls.light);
      if (ls.layerCount == 6) name += std::string("-") + kFaces[i];
      names[std::size_t(ls.params.layer + i)] = name;
    }
  }
  return names;
}

}  // namespace shadelab::scene
