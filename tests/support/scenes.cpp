#include "support/scenes.h"

#include <shadelab/core/color.h>
#include <shadelab/environment/environment.h>
#include <shadelab/scene/scene_json.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

namespace shadelab::test {

scene::Object primitiveObject(const std::string& primitive, glm::vec3 translate, float size,
                              const std::string& material) {
  scene::Object o;
  scene::PrimitiveSpec p;
  p.primitive = primitive;
  p.size = size;
  p.radius = size;
  o.mesh = p;
  o.material = material;
  o.transform.translate = translate;
  return o;
}

scene::ShadowSettings shadowSettings(scene::ShadowFilter filter, int mapSize) {
  scene::ShadowSettings s;
  s.filter = filter;
  s.mapSize = mapSize;
  return s;
}

scene::Light light(int type, glm::vec3 position, glm::vec3 direction, float intensity) {
  scene::Light l;
  l.type = type;
  l.position = position;
  l.direction = glm::normalize(direction);
  l.intensity = intensity;
  l.innerCone = 15.0f;
  l.outerCone = 35.0f;
  return l;
}

scene::Material suiteMaterial(int model) {
  scene::Material m;
  m.model = model;
  m.ambient = {0.05f, 0.05f, 0.06f};
  m.diffuse = {0.6f, 0.45f, 0.3f};
  m.specular = {0.4f, 0.4f, 0.4f};
  m.shininess = 24.0f;
  m.baseColor = {0.8f, 0.5f, 0.3f};
  m.metallic = model == shading::MODEL_COOK_TORRANCE ? 0.5f : 0.0f;
  m.roughness = 0.35f;
  m.alphaX = model == shading::MODEL_ASHIKHMIN_SHIRLEY ? 40.0f : 0.15f;
  m.alphaY = model == shading::MODEL_ASHIKHMIN_SHIRLEY ? 400.0f : 0.4f;
  m.anisotropy = 0.0f;
  return m;
}

scene::Light directionalLight(glm::vec3 direction, std::optional<scene::ShadowSettings> shadows) {
  scene::Light l;
  l.type = shading::LIGHT_DIRECTIONAL;
  l.direction = glm::normalize(direction);
  l.shadows = std::move(shadows);
  return l;
}

scene::Scene whiteLambertScene(int size) {
  scene::Scene s;
  scene::Material white;
  white.model = shading::MODEL_LAMBERT;
  white.diffuse = glm::vec3(1.0f);
  white.ambient = glm::vec3(0.0f);
  s.materials["white"] = white;
  s.render.width = size;
  s.render.height = size;
  s.render.toneMap = ToneMap::Clamp;
  return s;
}

void topDownCamera(scene::Scene& s, float cx, float cz, float extent) {
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {cx, 5.0f, cz};
  s.camera.target = {cx, 0.0f, cz};
  s.camera.up = {0.0f, 0.0f, -1.0f};
  s.camera.height = extent;
}

scene::Scene whitePlaneFromAbove(int size) {
  scene::Scene s = whiteLambertScene(size);
  s.objects = {primitiveObject("plane", {0.0f, 0.0f, 0.0f}, 2.0f, "white")};
  topDownCamera(s, 0.0f, 0.0f, 1.8f);
  return s;
}

glm::vec3 topDownFloorPoint(const scene::Scene& s, int x, int y) {
  const float h = s.camera.height, w = h * float(s.render.width) / float(s.render.height);
  return {s.camera.target.x + ((float(x) + 0.5f) / float(s.render.width) - 0.5f) * w, 0.0f,
          s.camera.target.z + ((float(y) + 0.5f) / float(s.render.height) - 0.5f) * h};
}

bool rayHitsBox(glm::vec3 q, glm::vec3 dir, float tMax, glm::vec3 lo, glm::vec3 hi) {
  float t0 = 0.0f, t1 = tMax;
  for (int a = 0; a < 3; ++a) {
    if (dir[a] == 0.0f) {
      if (q[a] < lo[a] || q[a] > hi[a]) return false;
      continue;
    }
    float ta = (lo[a] - q[a]) / dir[a], tb = (hi[a] - q[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

std::vector<scene::Object> cubeOnAFloorObjects(const std::string& material) {
  return {primitiveObject("plane", {0.0f, 0.0f, 0.0f}, 6.0f, material),
          primitiveObject("cube", {0.0f, 0.5f, 0.0f}, 1.0f, material)};
}

const glm::vec3 kCubeShadowSunDirection = glm::normalize(glm::vec3(1.0f, -1.5f, 0.6f));

scene::Scene cubeOnAFloorFromAbove(const std::optional<scene::ShadowSettings>& shadows, int size) {
  scene::Scene s = whiteLambertScene(size);
  s.objects = cubeOnAFloorObjects("white");
  s.lights = {directionalLight(kCubeShadowSunDirection, shadows)};
  topDownCamera(s, 0.5f, 0.3f, 3.2f);  // the cube's shadow reaches (1.17, 0.9)
  return s;
}

std::set<float> floorValuesAroundTheCube(const scene::Scene& s, const Image& img) {
  std::set<float> values;
  for (int y = 0; y < s.render.height; ++y)
    for (int x = 0; x < s.render.width; ++x) {
      const glm::vec3 q = topDownFloorPoint(s, x, y);
      if (std::abs(q.x) > 0.55f || std::abs(q.z) > 0.55f) values.insert(img.at(x, y).x);
    }
  return values;
}

void addSpotOverASphere(scene::Scene& s, const std::string& material, int subdivisions,
                        const scene::ShadowSettings& shadows) {
  s.objects = {primitiveObject("plane", {0.0f, 0.0f, 0.0f}, 8.0f, material),
               primitiveObject("icosphere", kSpotSphereCentre, kSpotSphereRadius, material)};
  std::get<scene::PrimitiveSpec>(s.objects[1].mesh).subdivisions = subdivisions;
  scene::Light spot;
  spot.type = shading::LIGHT_SPOT;
  spot.position = {0.0f, 3.0f, 0.0f};
  spot.direction = {0.0f, -1.0f, 0.0f};
  spot.innerCone = 20.0f;
  spot.outerCone = 25.0f;
  spot.shadows = shadows;
  s.lights.push_back(spot);
}

const BoxWall kBoxWalls[6] = {{{1, 0, 0}, {0, 0, 90}}, {{-1, 0, 0}, {0, 0, -90}}, {{0, 1, 0}, {180, 0, 0}},
                              {{0, -1, 0}, {0, 0, 0}}, {{0, 0, 1}, {-90, 0, 0}},  {{0, 0, -1}, {90, 0, 0}}};

glm::vec3 addWallAndItsCaster(scene::Scene& s, const BoxWall& wall, glm::vec3 light, const std::string& material) {
  scene::Object plane = primitiveObject("plane", 2.0f * wall.axis, 4.0f, material);
  plane.transform.rotate = wall.rotate;
  s.objects.push_back(plane);
  const glm::vec3 a = wall.axis;
  const glm::vec3 centre = light + 1.1f * a + 0.15f * glm::vec3(a.y + a.z, a.x + a.z, a.x);
  s.objects.push_back(primitiveObject("cube", centre, 0.4f, material));
  return centre;
}

scene::Scene shippedShadowsScene(int width, int height) {
  scene::Scene s = scene::loadSceneFile(SHADELAB_SCENES_DIR "/shadows.json");
  s.render.width = width;
  s.render.height = height;
  s.render.samples = 1;
  return s;
}

std::shared_ptr<const Texture> textureOf(MipLevel base, bool mipmaps) {
  auto t = std::make_shared<Texture>();
  if (mipmaps) t->levels = buildMipChain(std::move(base));
  else t->levels.push_back(std::move(base));
  return t;
}

MipLevel srgbChecker(int n, int square, float alphaOdd) {
  MipLevel l;
  l.width = l.height = n;
  const glm::vec3 a = srgbDecode(glm::vec3(200.0f, 64.0f, 30.0f) / 255.0f);
  const glm::vec3 b = srgbDecode(glm::vec3(30.0f, 170.0f, 128.0f) / 255.0f);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const bool odd = (x / square + y / square) % 2 == 1;
      l.texels.push_back(glm::vec4(odd ? a : b, odd ? alphaOdd : 1.0f));
    }
  return l;
}

scene::TextureBinding textureBinding(std::shared_ptr<const Texture> texture, Wrap wrap, glm::mat3 uvTransform) {
  scene::TextureBinding b;
  b.texture = std::move(texture);
  b.wrapS = b.wrapT = wrap;
  b.uvTransform = uvTransform;
  return b;
}

MipLevel quadrantNormalMap() {
  const float s = 0.5f, c = std::sqrt(0.75f);
  MipLevel l;
  l.width = l.height = 16;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      glm::vec3 n = x < 8 ? (y < 8 ? glm::vec3(s, 0, c) : glm::vec3(-s, 0, c))
                          : (y < 8 ? glm::vec3(0, s, c) : glm::vec3(0, -s, c));
      l.texels.push_back(glm::vec4(n * 0.5f + 0.5f, 1.0f));
    }
  return l;
}

scene::Scene sphereInEnvironment(const scene::Material& material, int size, const scene::PrimitiveSpec& mesh) {
  scene::Scene s;
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {0.0f, 0.0f, 5.0f};
  s.camera.height = 2.2f;
  s.camera.near = 1.0f;
  s.camera.far = 10.0f;
  scene::Light env;
  env.type = shading::LIGHT_ENVIRONMENT;
  env.preset = "uniform";
  env.background = false;
  s.lights = {env};
  s.materials["m"] = material;
  scene::Object o;
  o.mesh = mesh;
  o.material = "m";
  s.objects = {o};
  s.render.width = s.render.height = size;
  return s;
}

void useEnvironmentMap(scene::PreparedScene& p, environment::EquirectMap map) {
  p.environment =
      std::make_shared<const environment::Environment>("test map", std::move(map), std::vector<std::string>{});
  scene::updateEnvironmentLighting(p);
}

}  // namespace shadelab::test
