// The camera flags of `shadelab render` (docs/import.md, "Cameras"): which camera a model or
// scene is seen through, and turntables of it.
#pragma once

#include <shadelab/scene/framing.h>
#include <shadelab/scene/prepared_scene.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace shadelab::import {
class ModelLibrary;
}

namespace shadelab::app {

struct SceneOverrides;

struct CameraFlags {
  std::string camera;    // NAME, N or auto
  std::string view;      // front, back, left, right, top, bottom, iso
  std::string orbit;     // "AZIMUTH,ELEVATION"
  std::string position;  // "X,Y,Z"
  std::string target;    // "X,Y,Z"
  std::optional<float> fov;
  int turntable = 0;

  void add(CLI::App& cmd);
  bool any() const;
  // The request the flags make; throws Error(Usage) for a malformed value.
  scene::CameraRequest request(const SceneOverrides& overrides) const;
};

// One image to write: the camera, and the lights when they follow it (a model's default key).
struct Shot {
  scene::Camera camera;
  std::optional<std::vector<scene::Light>> lights;  // none: the prepared scene's
};

// The shots for `prepared`, made from the input `input` ("" the default scene, a scene
// file, or a model loaded by `models`). A model: its first camera unless the flags say
// otherwise, else automatic framing, at the image size given (a camera's aspect ratio may
// change prepared.render's size); lit by its own lights alone, or by the default environment
// and key light (import::defaultModelLights), which follows each shot's camera; either with
// --environment applied. A scene file: its own camera and lights unless camera flags
// are given (then framed around its objects' bounds). Every camera is validated (as
// validateScene would) before any is rendered.
std::vector<Shot> chooseShots(const CameraFlags& flags, const SceneOverrides& overrides, const std::string& input,
                              import::ModelLibrary& models, scene::PreparedScene& prepared);

// Shot i of n's output: `out` itself for one shot, else "<stem>-<i>.<ext>" with the index
// zero-padded to at least 3 digits ("spin.png" -> "spin-000.png", ...).
std::filesystem::path shotPath(const std::filesystem::path& out, std::size_t i, std::size_t n);

// Puts the shot's camera (and lights) into the prepared scene.
void applyShot(scene::PreparedScene& prepared, const Shot& shot);

}  // namespace shadelab::app
