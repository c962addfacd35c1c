#include <shadelab/app/scene_input.h>

#include <shadelab/app/flags.h>
#include <shadelab/core/error.h>
#include <shadelab/environment/presets.h>
#include <shadelab/import/model_library.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/messages.h>
#include <shadelab/scene/presets.h>
#include <shadelab/scene/scene_json.h>
#include <shadelab/scene/validate.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace shadelab::app {

namespace fs = std::filesystem;

scene::Scene loadSceneInput(const std::string& path, import::ModelLibrary& models) {
  if (path.empty()) return scene::defaultScene();
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (!fs::exists(path)) throw Error(path + ": no such file");
  if (ext == ".json") return scene::loadSceneFile(path);
  if (import::isModelFile(path)) return models.sceneFor(path);
  throw Error(path + ": unknown input type '" + ext +
                  "' (expected a .json scene, or an .obj, .gltf, .glb, .ply, .stl or .off model)",
              ErrorKind::Usage);
}

scene::Scene loadSceneInput(const std::string& path) {
  import::ModelLibrary models;
  return loadSceneInput(path, models);
}

void ImportFlags::add(CLI::App& cmd) {
  cmd.add_option("--max-triangles", maxTriangles, "Most triangles a model file may make (default 50M)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--max-bytes", maxBytes, "Most bytes a model file may make shadelab allocate (default 4 GiB)")
      ->check(CLI::PositiveNumber);
}

import::ModelLibrary ImportFlags::library() const {import::ImportOptions o;
if (maxTriangles) o.limits.maxTriangles = maxTriangles;
if (maxBytes) o.limits.maxBytes = maxBytes;
o.normals = scene::NormalMode::Analytic;
return import::ModelLibrary(o,
                            [](const std::string& w) { std::fprintf(stderr, "shadelab: warning: %s\n", w.c_str()); });
}  // namespace shadelab::app

void SceneOverrides::add(CLI::App& cmd) {
  cmd.add_option("--shading", shading,
                 "Shading frequency: flat, gouraud, phong, or exact (the lab's ray-cast ground truth, primitives only)")
      ->check(choice({"flat", "gouraud", "phong", "exact"}));
  cmd.add_option("--model", model,
                 "Reflection model for every material: lambert, phong, blinn-phong, blinn-phong-normalized, "
                 "cook-torrance, ward, ashikhmin-shirley, kajiya-kay, oren-nayar")
      ->check(choice({"lambert", "phong", "blinn-phong", "blinn-phong-normalized", "cook-torrance", "ward",
                      "ashikhmin-shirley", "kajiya-kay", "oren-nayar"}));
  cmd.add_option("--interpolation", interpolation,
                 "perspective (perspective-correct) or screen (affine, the thesis's scanline)")
      ->check(choice({"perspective", "screen"}));
  cmd.add_option("--material", material, "Material preset for every object (see `shadelab presets`)");
  cmd.add_option("--width", width, "Image width in pixels")->check(CLI::Range(1, 16384));
  cmd.add_option("--height", height, "Image height in pixels")->check(CLI::Range(1, 16384));
  cmd.add_option("--samples", samples, "MSAA samples per pixel: 1, 2, 4 or 8")->check(choice({"1", "2", "4", "8"}));
  cmd.add_option("--projection", projection, "perspective or orthographic")
      ->check(choice({"perspective", "orthographic"}));
  cmd.add_option("--tone-map", toneMap, "clamp, reinhard, aces or pbr-neutral")
      ->check(choice({"clamp", "reinhard", "aces", "pbr-neutral"}));
  // Checked here, so that a bad value blames the flag (NaN passes CLI::PositiveNumber: it
  // compares false with 0, and validateScene would then blame render.exposure).
  const CLI::Validator exposureRange(
      [](std::string& text) -> std::string {
        float x = 0.0f;
        const char* end = text.c_str() + text.size();
        char* stop = nullptr;
        x = std::strtof(text.c_str(), &stop);
        if (stop != end || !(x > 0.0f && x <= scene::kMaxExposure))
          return "expected a number in (0, " + scene::formatNumber(scene::kMaxExposure) + "], got " + text;
        return {};
      },
      "(0, 1e6]");
  cmd.add_option("--exposure", exposure, "Linear exposure multiplier, in (0, 1e6]")->check(exposureRange);
  cmd.add_option("--encoding", encoding, "srgb or linear (PNG only)")->check(choice({"srgb", "linear"}));
  cmd.add_option("--cull", cull, "back or none")->check(choice({"back", "none"}));
  cmd.add_option("--environment", environment,
                 "Environment light: studio or uniform (built-in presets), none, or a .hdr/.exr map; replaces "
                 "the input's (a model without lights: the default studio)");
  cmd.add_flag("--energy-compensation", energyCompensation,
               "Multiple-scattering energy compensation on every cook-torrance material");
}

void SceneOverrides::apply(scene::Scene& s) const {
  if (!shading.empty()) s.render.shading = *scene::parseShading(shading);
  if (!interpolation.empty()) s.render.interpolation = *scene::parseInterpolation(interpolation);
  if (!projection.empty()) s.camera.projection = *scene::parseProjection(projection);
  if (!toneMap.empty()) s.render.toneMap = *parseToneMap(toneMap);
  if (!encoding.empty()) s.render.encoding = encoding == "linear" ? Encoding::Linear : Encoding::Srgb;
  if (!cull.empty()) s.render.cull = cull == "none" ? scene::CullMode::None : scene::CullMode::Back;
  if (width) s.render.width = *width;
  if (height) s.render.height = *height;
  if (samples) s.render.samples = *samples;
  if (exposure) s.render.exposure = *exposure;
  applyEnvironment(s.lights);
}

void SceneOverrides::applyEnvironment(std::vector<scene::Light>& lights) const {
  if (environment.empty()) return;
  auto isEnvironment = [](const scene::Light& l) { return l.type == shading::LIGHT_ENVIRONMENT; };
  if (environment == "none") {
    lights.erase(std::remove_if(lights.begin(), lights.end(), isEnvironment), lights.end());
    return;
  }
  auto it = std::find_if(lights.begin(), lights.end(), isEnvironment);
  if (it == lights.end()) {
    if (lights.size() >= std::size_t(scene::kMaxLights))
      throw Error("--environment: the scene has " + std::to_string(lights.size()) +
                      " lights already, the most a scene may have",
                  ErrorKind::Usage);
    scene::Light l;
    l.type = shading::LIGHT_ENVIRONMENT;
    it = lights.insert(lights.end(), l);
  }
  const std::vector<std::string> presets = environment::environmentPresetNames();
  const bool preset = std::find(presets.begin(), presets.end(), environment) != presets.end();
  if (!preset && !fs::is_regular_file(environment))
    throw Error(
        "--environment: " + environment + ": no such file (expected studio, uniform, none, or a .hdr or .exr map)",
        ErrorKind::Usage);
  it->preset = preset ? environment : "studio";
  it->file = preset ? fs::path() : fs::path(environment);
}

void SceneOverrides::applyToMaterials(scene::PreparedScene& prepared) const {
  // On the prepared items, so that objects without a material and the parts of model files
  // (which carry the file's materials) are overridden too.
  std::optional<scene::Material> preset;
  if (!material.empty()) {
    preset = scene::materialPreset(material);
    if (!preset) {
      const std::vector<std::string> names = scene::presetNames();
      const std::string guess = scene::closestName(material, {names.begin(), names.end()});
      throw Error("--material: unknown preset '" + material + "'" +
                      (guess.empty() ? "" : "; did you mean '" + guess + "'?") + " (`shadelab presets` lists them)",
                  ErrorKind::Usage);
    }
  }
  for (scene::DrawItem& item : prepared.items) {
    if (preset) item.material = *preset;
    if (!model.empty()) item.material.model = *shading::parseModel(model);
    if (energyCompensation) item.material.energyCompensation = true;
  }
}

}  // namespace shadelab::app
