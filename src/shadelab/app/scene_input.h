// What the commands take as a scene: a scene file, a model file (framed automatically), or
// nothing (the default scene); and the flags that override the file's settings.
#pragma once

#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene.h>

#include <cstddef>
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace shadelab::import {
class ModelLibrary;
}

namespace shadelab::app {

// Kept for callers that prepare scenes without model files (loads models into a temporary
// library: scenes that name files then fail in prepareScene with a clear message).
scene::Scene loadSceneInput(const std::string& path);

// Empty: the default scene. *.json: a scene file. *.obj, *.gltf, *.glb: the model framed
// with the default lights (loaded into `models`, which also loads the files scenes name).
// Throws Error(BadInput) naming the file.
scene::Scene loadSceneInput(const std::string& path, import::ModelLibrary& models);

// The model import limits as flags (--max-triangles, --max-bytes).
struct ImportFlags {
  std::size_t maxTriangles = 0, maxBytes = 0;  // 0: the defaults
  void add(CLI::App& cmd);
  import::ModelLibrary library() const;  // warnings go to stderr
};

struct SceneOverrides {
  std::string shading, model, interpolation, material, projection, toneMap, encoding, cull;
  std::string environment;  // --environment: a preset, "none", or a map file; empty: the input's own
  std::optional<int> width, height, samples;
  std::optional<float> exposure;
  bool energyCompensation = false;

  void add(CLI::App& cmd);
  // Render, camera and output settings, before prepareScene (which validates them).
  void apply(scene::Scene& scene) const;
  // --environment on a list of lights: `none` removes the environment light; a preset or a
  // map file replaces the environment light's source (keeping its other settings) or adds
  // an environment light with the defaults (docs/environment.md). Throws Error(Usage) when
  // that would exceed scene::kMaxLights.
  void applyEnvironment(std::vector<scene::Light>& lights) const;
  // --material, --model, --energy-compensation on every draw item (primitives and the parts
  // of model files alike). Throws Error(Usage) for an unknown preset.
  void applyToMaterials(scene::PreparedScene& prepared) const;
};

}  // namespace shadelab::app
