#include <shadelab/scene/default_scene.h>

#include <shadelab/core/embedded_files.h>
#include <shadelab/scene/scene_json.h>

#include <filesystem>

namespace shadelab::scene {

namespace {

constexpr const char* kMaterial = "phong";

// Everything but the objects.
Scene baseScene(int width, int height, glm::vec3 eye) {
  Scene s;
  s.camera.projection = Projection::Perspective;
  s.camera.position = eye;
  s.camera.target = glm::vec3(0.0f);
  s.camera.up = {0.0f, 1.0f, 0.0f};
  s.camera.fovY = 45.0f;
  s.camera.near = 0.1f;
  s.camera.far = 100.0f;

  Light ambient;
  ambient.type = shading::LIGHT_AMBIENT;
  ambient.color = glm::vec3(1.0f);
  ambient.intensity = 0.1f;
  s.lights.push_back(ambient);

  Light point;
  point.type = shading::LIGHT_POINT;
  point.position = {-3.0f, 4.0f, 5.0f};  // upper left, in front: the classic key light
  point.color = glm::vec3(1.0f);
  point.intensity = 1.0f;
  point.attenuation = {1.0f, 0.0f, 0.0f};  // none, so both objects are lit alike
  s.lights.push_back(point);

  Material m;
  m.model = shading::MODEL_PHONG;
  m.diffuse = {0.8f, 0.3f, 0.2f};
  m.ambient = m.diffuse;  // ambient light reflected like diffuse light
  m.specular = glm::vec3(0.5f);
  m.shininess = 32.0f;
  m.baseColor = m.diffuse;
  s.materials[kMaterial] = m;

  s.render.width = width;
  s.render.height = height;
  return s;
}

Object sphere(glm::vec3 at) {
  Object o;
  o.name = "sphere";
  PrimitiveSpec p;
  p.primitive = "uv-sphere";
  p.radius = 1.0f;
  p.stacks = 12;
  p.slices = 24;
  o.mesh = p;
  o.normals = NormalMode::Analytic;
  o.material = kMaterial;
  o.transform.translate = at;
  return o;
}

Object cube(glm::vec3 at) {
  Object o;
  o.name = "cube";
  PrimitiveSpec p;
  p.primitive = "cube";
  p.size = 1.6f;
  o.mesh = p;
  o.normals = NormalMode::Analytic;
  o.material = kMaterial;
  o.transform.translate = at;
  // Tilted 25 degrees toward the viewer (X), then turned 40 degrees (Y): +Y, +Z and -X faces
  // show, each at a different angle to the light.
  o.transform.rotate = {25.0f, 40.0f, 0.0f};
  return o;
}

}  // namespace

Scene defaultScene() {
  Scene s = baseScene(640, 480, {0.0f, 1.2f, 7.0f});
  s.objects.push_back(sphere({-1.5f, 0.0f, 0.0f}));
  s.objects.push_back(cube({1.5f, 0.0f, 0.0f}));
  return s;
}

Scene sphereScene() {
  Scene s = baseScene(512, 512, {0.0f, 0.8f, 4.5f});
  s.objects.push_back(sphere(glm::vec3(0.0f)));
  return s;
}

Scene cubeScene() {
  Scene s = baseScene(512, 512, {0.0f, 0.8f, 4.5f});
  s.objects.push_back(cube(glm::vec3(0.0f)));
  return s;
}

std::vector<std::string> shippedSceneNames() {
  std::vector<std::string> names;
  for (const auto& [file, text] : embedded::sceneFiles()) names.push_back(std::filesystem::path(file).stem().string());
  return names;
}

std::optional<Scene> shippedScene(std::string_view name) {
  const auto& files = embedded::sceneFiles();
  auto it = files.find(std::string(name) + ".json");
  if (it == files.end()) return std::nullopt;
  return parseSceneText(it->second, "scenes/" + it->first);
}

std::vector<std::string> builtInSceneNames() {
  std::vector<std::string> names = {"default", "sphere", "cube"};
  for (const std::string& n : shippedSceneNames()) names.push_back(n);
  return names;
}

std::optional<Scene> builtInScene(std::string_view name) {
  if (name == "default") return defaultScene();
  if (name == "sphere") return sphereScene();
  if (name == "cube") return cubeScene();
  return shippedScene(name);
}

}  // namespace shadelab::scene
