// Model files as the rest of shadelab sees them: loaded once per (file, normals setting),
// their materials' images decoded into scene::MaterialTextures (a decode failure is a
// warning; the slot keeps its flat factor), handed to scene::prepareScene through loader(),
// and framed for `render MODEL` / `view MODEL`.
#pragma once

#include <shadelab/import/model.h>
#include <shadelab/scene/mesh_file.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace shadelab::import {

struct LoadedModel {
  std::vector<scene::MeshFilePart> parts;
  std::uint64_t triangles = 0;             // over the parts (instances counted)
  std::uint64_t meshBytes = 0;             // the parts' meshes and second UV sets, each once
  geometry::Bounds bounds;                 // in the file's space
  std::vector<scene::Light> lights;        // KHR_lights_punctual
  std::vector<scene::FileCamera> cameras;  // the file's camera nodes, in depth-first order
  std::vector<std::string> warnings;
};

class ModelLibrary {
 public:
  // `warn` receives each warning of a model when it is first loaded (the command prints
  // "shadelab: warning: ..."); empty: warnings are kept in LoadedModel only.
  explicit ModelLibrary(ImportOptions options = {}, std::function<void(const std::string&)> warn = {});

  // Loads (or returns the cached) model; throws Error(BadInput) as loadModel does. With
  // `render`, the model draws from that render's budget: loading charges what it reads and
  // builds (the file's text refunded once parsed), a cached model its triangles again and
  // its meshes' and textures' bytes once per render.
  const LoadedModel& load(const std::filesystem::path& file, scene::NormalMode normals, float creaseAngle,
                          scene::RenderBudget* render = nullptr);

  // For scene::prepareScene.
  scene::MeshFileLoader loader();

  // A scene that shows one model file: seen through its first camera (the image shaped by
  // that camera's aspect ratio), else framed automatically from the front, slightly above
  // (scene::resolveCameras); lit by the file's own lights alone, or by defaultModelLights()
  // (the studio environment and a key light) when it has none; one object that keeps the
  // file's materials.
  scene::Scene sceneFor(const std::filesystem::path& file, int width = 640, int height = 480);

  // prepareScene with this library's loader, under one budget of the library's limits
  // (--max-triangles, --max-bytes) for the whole scene.
  scene::PreparedScene prepare(const scene::Scene& scene);

  const ImportOptions& options() const { return m_options; }

 private:
  ImportOptions m_options;
  std::function<void(const std::string&)> m_warn;
  std::map<std::tuple<std::string, int, float>, LoadedModel> m_models;
  // Decoded textures by (image file or model and image index, sRGB, mipmaps): an image
  // several materials or models use is decoded once.
  std::map<std::tuple<std::string, bool, bool>, std::shared_ptr<const Texture>> m_textures;
};

// True for the extensions loadModel reads (.obj, .gltf, .glb, .ply, .stl, .off; case-insensitive).
bool isModelFile(const std::filesystem::path& file);

}  // namespace shadelab::import
