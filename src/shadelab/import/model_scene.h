// A ready-made scene for one model file (`shadelab render MODEL.obj`, `shadelab view MODEL`):
// the model seen through its own camera or framed automatically, lit by its own lights or by
// the default environment and key light.
#pragma once

#include <shadelab/geometry/mesh.h>
#include <shadelab/import/model.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene.h>

#include <filesystem>
#include <vector>

namespace shadelab::import {

// How a model without lights of its own is lit (docs/import.md, "Lights"): the built-in
// `studio` environment (docs/environment.md) at kDefaultEnvironmentIntensity, not shown as
// the background (the render's flat background stays, as in the Khronos references), plus
// one directional key light of kDefaultKeyIntensity placed relative to the camera (so it is
// independent of the model's size and position): from the camera's upper left, in front.
// The two intensities match the Khronos samples' reference screenshots under the default
// clamp tone map, and keep a white model without materials mostly below clipping
// (docs/import.md, "Lights").
inline constexpr float kDefaultEnvironmentIntensity = 0.35f;
inline constexpr float kDefaultKeyIntensity = 0.35f;
std::vector<scene::Light> defaultModelLights(const scene::Camera& camera);

// What lights a model: its own lights alone (at most scene::kMaxLights of them), or, for a
// file without lights, defaultModelLights(camera).
std::vector<scene::Light> modelLights(const std::vector<scene::Light>& fileLights, const scene::Camera& camera);

// The scene: one object "model" whose mesh is the file (scene::FileMeshSpec{modelFile}),
// with options.normals and options.creaseAngle; the imported materials as
// "<model stem>/<material name>" (the object uses the first, or "<stem>/default", a grey
// blinn-phong, when the file has none); the model's first camera, else automatic framing
// (scene::resolveCameras; the image size may follow a camera's aspect ratio); modelLights().
scene::Scene modelScene(const ImportedModel& model, const std::filesystem::path& modelFile,
                        const ImportOptions& options, int width = 640, int height = 480);

// The imported meshes as draw items, for prepareScene's file branch (docs/import.md, "Wiring"):
// one per mesh, named "<object>/<mesh>", worldFromObject = worldFromModel *
// mesh.worldFromObject with its inverse-transpose normal matrix, the mesh's material (or
// `fallback` for meshes without one). The meshes are moved out of `model`, not copied.
std::vector<scene::DrawItem> toDrawItems(ImportedModel&& model, const std::string& objectName,
                                         const glm::mat4& worldFromModel, const scene::Material& fallback);

// Loads the model (loadModel()) and builds its scene.
scene::Scene modelScene(const std::filesystem::path& modelFile, const ImportOptions& options);

}  // namespace shadelab::import
