#include <shadelab/import/model_scene.h>

#include <shadelab/scene/framing.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>

namespace shadelab::import {

std::vector<scene::Light> defaultModelLights(const scene::Camera& camera) {
  // The camera's frame: forward (toward the target), right, up.
  const glm::vec3 f = glm::normalize(camera.target - camera.position);
  const glm::vec3 r = glm::normalize(glm::cross(f, camera.up));
  const glm::vec3 u = glm::cross(r, f);
  scene::Light environment;
  environment.type = shading::LIGHT_ENVIRONMENT;
  environment.preset = "studio";
  environment.intensity = kDefaultEnvironmentIntensity;
  environment.background = false;
  scene::Light key;
  key.type = shading::LIGHT_DIRECTIONAL;
  // It travels from where it stands (upper left, in front of the model) toward the model.
  key.direction = glm::normalize(f - 0.8f * u + 0.7f * r);
  key.intensity = kDefaultKeyIntensity;
  return {environment, key};
}

std::vector<scene::Light> modelLights(const std::vector<scene::Light>& fileLights, const scene::Camera& camera) {
  if (fileLights.empty()) return defaultModelLights(camera);
  return {fileLights.begin(),
          fileLights.begin() + std::ptrdiff_t(std::min(fileLights.size(), std::size_t(scene::kMaxLights)))};
}

scene::Scene modelScene(const ImportedModel& model, const std::filesystem::path& modelFile,
                        const ImportOptions& options, int width, int height) {
  scene::Scene s;
  scene::ImageSize size{width, height, false, false};
  s.camera = scene::resolveCameras({}, model.bounds, model.cameras, size).front();
  s.render.width = size.width;
  s.render.height = size.height;
  s.lights = modelLights(model.lights, s.camera);
  const std::string stem = modelFile.stem().string();
  std::string first;
  for (std::size_t i = 0; i < model.materials.size(); ++i) {
    std::string name =
        stem + "/" + (model.materials[i].name.empty() ? "material" + std::to_string(i) : model.materials[i].name);
    while (s.materials.count(name)) name += "'";
    s.materials[name] = model.materials[i].material;
    if (first.empty()) first = name;
  }
  if (first.empty()) {
    first = stem + "/default";
    scene::Material grey;
    grey.model = shading::MODEL_BLINN_PHONG;
    grey.diffuse = grey.baseColor = glm::vec3(0.7f);
    grey.ambient = grey.diffuse;
    grey.specular = glm::vec3(0.3f);
    grey.shininess = 32.0f;
    s.materials[first] = grey;
  }
  scene::Object o;
  o.name = "model";
  o.mesh = scene::FileMeshSpec{modelFile};
  o.normals = options.normals;
  o.creaseAngle = options.creaseAngle;
  o.material = first;
  s.objects.push_back(o);
  s.sourceFile = modelFile;
  return s;
}

std::vector<scene::DrawItem> toDrawItems(ImportedModel&& model, const std::string& objectName,
                                         const glm::mat4& worldFromModel, const scene::Material& fallback) {
  std::vector<scene::DrawItem> items;
  items.reserve(model.meshes.size());
  for (ImportedMesh& m : model.meshes) {
    scene::DrawItem item;
    item.name = objectName + "/" + m.name;
    item.worldFromObject = worldFromModel * m.worldFromObject;
    item.normalFromObject = glm::inverseTranspose(glm::mat3(item.worldFromObject));
    item.material = m.material >= 0 && std::size_t(m.material) < model.materials.size()
                        ? model.materials[std::size_t(m.material)].material
                        : fallback;
    item.mesh = std::make_shared<const geometry::Mesh>(std::move(m.mesh));
    items.push_back(std::move(item));
  }
  model.meshes.clear();
  return items;
}

scene::Scene modelScene(const std::filesystem::path& modelFile, const ImportOptions& options) {
  return modelScene(loadModel(modelFile, options), modelFile, options);
}

}  // namespace shadelab::import
