#include <shadelab/viewer/environment_controls.h>

#include <shadelab/core/error.h>
#include <shadelab/environment/environment.h>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace shadelab::viewer {

const char* environmentChoiceName(EnvironmentChoice choice) {
  switch (choice) {
    case EnvironmentChoice::None: return "none";
    case EnvironmentChoice::Studio: return "preset studio";
    case EnvironmentChoice::Uniform: return "preset uniform";
    case EnvironmentChoice::File: return "file";
  }
  return "none";
}

bool isEnvironmentFile(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".hdr" || ext == ".exr";
}

int environmentLightIndex(const scene::PreparedScene& prepared) {
  const auto it = std::find_if(prepared.lights.begin(), prepared.lights.end(),
                               [](const scene::Light& l) { return l.type == shading::LIGHT_ENVIRONMENT; });
  return it == prepared.lights.end() ? -1 : int(it - prepared.lights.begin());
}

scene::Light* environmentLight(scene::PreparedScene& prepared) {
  const int i = environmentLightIndex(prepared);
  return i < 0 ? nullptr : &prepared.lights[std::size_t(i)];
}

EnvironmentChoice environmentChoice(const scene::PreparedScene& prepared) {
  const int i = environmentLightIndex(prepared);
  if (i < 0) return EnvironmentChoice::None;
  const scene::Light& l = prepared.lights[std::size_t(i)];
  if (!l.file.empty()) return EnvironmentChoice::File;
  return l.preset == "uniform" ? EnvironmentChoice::Uniform : EnvironmentChoice::Studio;
}

std::vector<std::string> setEnvironment(scene::PreparedScene& prepared, EnvironmentChoice choice,
                                        const std::filesystem::path& file) {
  if (choice == EnvironmentChoice::None) {
    const int i = environmentLightIndex(prepared);
    if (i >= 0) prepared.lights.erase(prepared.lights.begin() + i);
    refreshResolvedLights(prepared);
    return {};
  }
  environment::EnvironmentSource source;
  if (choice == EnvironmentChoice::File) {
    if (file.empty())
      throw Error("environment: no file given (type a path, or drop an .hdr or .exr file on the window)");
    source.file = file;
  } else {
    source.preset = choice == EnvironmentChoice::Uniform ? "uniform" : "studio";
  }
  // Loaded before anything changes: a bad file throws here and leaves the scene as it was.
  std::shared_ptr<const environment::Environment> env = environment::loadEnvironment(source);
  scene::Light* light = environmentLight(prepared);
  if (!light) {
    scene::Light l;
    l.type = shading::LIGHT_ENVIRONMENT;
    prepared.lights.push_back(l);
    light = &prepared.lights.back();
  }
  light->file = source.file;
  light->preset = source.preset;
  refreshResolvedLights(prepared);
  prepared.environment = std::move(env);
  scene::updateEnvironmentLighting(prepared);
  return prepared.environment->warnings();
}

void refreshResolvedLights(scene::PreparedScene& prepared) {
  prepared.shadingLights.clear();
  for (const scene::Light& l : prepared.lights) prepared.shadingLights.push_back(scene::resolveLight(l));
  prepared.environmentLight = environmentLightIndex(prepared);
  if (prepared.environmentLight < 0) {
    prepared.environment.reset();
    prepared.environmentLighting = shading::EnvironmentLight{};
  }
}

float addRotation(float rotation, float degrees) {
  float r = std::fmod(rotation + degrees, 360.0f);
  if (r > 180.0f) r -= 360.0f;
  if (r <= -180.0f) r += 360.0f;
  return r;
}

}  // namespace shadelab::viewer
