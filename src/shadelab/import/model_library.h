// Model files as the rest of shadelab sees them: loaded once per (file, normals setting),
// their materials' images decoded into scene::MaterialTextures (a decode failure is a
// warning; the slot keeps its flat factor), handed to scene::prepareScene through loader(),
// and framed for `render MODEL` / `view MODEL`.
#pragma once

#include <shadelab/import/model.h>
#include <shadelab/scene/mesh_file.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene.h>

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace shadelab::import {

struct LoadedModel {
  std::vector<scene::MeshFilePart> parts;
  geometry::Bounds bounds;              // in the file's space
  std::vector<scene::Light> lights;     // KHR_lights_punctual
  std::vector<scene::FileCamera> cameras;  // the file's camera nodes, in depth-first order
  std::vector<std::string> warnings;
};

class ModelLibrary {
 public:
  // `warn` receives each warning of a model when it is first loaded (the command prints
  // "shadelab: warning: ..."); empty: warnings are kept in LoadedModel only.
  explicit ModelLibrary(ImportOptions options = {}, std::function<void(const std::string&)> warn = {});

  // Loads (or returns the cached) model; throws Error(BadInput) as loadModel does.
  const LoadedModel& load(const std::filesystem::path& file, scene::NormalMode normals, float creaseAngle);

  // For scene::prepareScene.
  scene::MeshFileLoader loader();

  // A scene that shows one model file: seen through its first camera (the image shaped by
  // that camera's aspect ratio), else framed automatically from the front, slightly above
  // (scene::resolveCameras); lit by the file's own lights alone, or by defaultLightRig()
  // when it has none; one object that keeps the file's materials.
  scene::Scene sceneFor(const std::filesystem::path& file, int width = 640, int height = 480);

  // prepareScene with this library's loader.
  scene::PreparedScene prepare(const scene::Scene& scene);

  const ImportOptions& options() const { return m_options; }

 private:
  ImportOptions m_options;
  std::function<void(const std::string&)> m_warn;
  std::map<std::tuple<std::string, int, float>, LoadedModel> m_models;
};

// True for the extensions loadModel reads (.obj, .gltf, .glb, .ply, .stl, .off; case-insensitive).
bool isModelFile(const std::filesystem::path& file);

}  // namespace shadelab::import
