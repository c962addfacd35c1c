// What Ctrl+S saves: the scene as the viewer loaded it, with what was edited since (the
// lights, the materials, the camera, the background, exposure and MSAA, the single view's
// shading and interpolation), in the scene format, so that loading the file again gives the
// same prepared scene. Plain data, no GL: the tests check it directly.
#pragma once

#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene.h>

#include <string>
#include <vector>

namespace shadelab::viewer {

struct ViewState {
  scene::Camera camera;
  glm::vec3 background{0.0f};
  float exposure = 1.0f;
  int samples = 1;
  scene::Shading shading = scene::Shading::Phong;  // the single view's (or the first viewport's)
  scene::Interpolation interpolation = scene::Interpolation::Perspective;
};

struct SceneToSave {
  scene::Scene scene;
  // Edits the format cannot hold, one sentence each: a model file's parts edited apart (a
  // scene object has one material), a textured part's material (a scene material replaces
  // the file's, textures and all).
  std::vector<std::string> unsaved;
};

// `loaded` is the scene as read; `loadedMaterials` its prepared items' materials before any
// edit (item for item with `edited.items`); `edited` the prepared scene after the edits.
// An object whose items were edited gets the edited material: written into its entry of
// `materials` when no other object's items use that entry differently, otherwise into a new
// entry named after the object. A single view showing Phong for an `exact` scene keeps
// `exact` (the viewer rasterizes the ground truth's closest).
SceneToSave sceneWithEdits(const scene::Scene& loaded, const std::vector<scene::Material>& loadedMaterials,
                           const scene::PreparedScene& edited, const ViewState& view);

}  // namespace shadelab::viewer
