#include <shadelab/app/camera_flags.h>

#include <shadelab/app/scene_input.h>
#include <shadelab/core/error.h>
#include <shadelab/import/model_library.h>
#include <shadelab/import/model_scene.h>
#include <shadelab/scene/validate.h>

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace shadelab::app {

namespace fs = std::filesystem;

namespace {

// "1,2.5,-3" as exactly `n` finite numbers; Error(Usage) naming the flag otherwise.
std::vector<float> numbers(const std::string& text, std::size_t n, const char* flag, const char* form) {
  std::vector<float> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    char* end = nullptr;
    errno = 0;
    const float v = std::strtof(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size() || errno != 0 || !std::isfinite(v))
      throw Error(std::string(flag) + ": expected " + form + ", got '" + text + "'", ErrorKind::Usage);
    out.push_back(v);
    start = comma + 1;
  }
  if (out.size() != n) throw Error(std::string(flag) + ": expected " + form + ", got '" + text + "'", ErrorKind::Usage);
  return out;
}

glm::vec3 point(const std::string& text, const char* flag) {
  const std::vector<float> v = numbers(text, 3, flag, "X,Y,Z (three numbers)");
  return glm::vec3(v[0], v[1], v[2]);
}

// A camera the flags produced, held to the scene format's rules.
void validateCamera(const scene::Camera& camera, const scene::RenderSettings& render) {
  scene::Scene check;
  check.camera = camera;
  check.render = render;
  try {
    scene::validateScene(check);
  } catch (const Error& e) {
    throw Error(std::string("the camera flags give an invalid camera: ") + e.what(), ErrorKind::Usage);
  }
}

}  // namespace

void CameraFlags::add(CLI::App& cmd) {
  cmd.add_option("--camera", camera,
                 "Camera: a model's camera by name or index in its cameras array, or auto (framed from "
                 "--view/--orbit); default: the file's first camera, else auto");
  std::vector<std::string> views;
  std::string list;
  for (std::string_view v : scene::namedViewNames()) {
    views.emplace_back(v);
    list += (list.empty() ? "" : ", ") + std::string(v);
  }
  cmd.add_option("--view", view, "Automatic framing from a named side: " + list)->check(CLI::IsMember(views));
  cmd.add_option("--orbit", orbit,
                 "Automatic framing from AZIMUTH,ELEVATION in degrees (0,0: the front, +z; 90,0: the +x side; "
                 "default 0,15)");
  cmd.add_option("--camera-position", position,
                 "Camera position X,Y,Z (looking at --camera-target, else the model's centre)");
  cmd.add_option("--camera-target", target, "The point X,Y,Z the camera looks at");
  cmd.add_option("--fov", fov, "Vertical field of view in degrees (perspective)")->check(CLI::Range(0.1f, 179.0f));
  cmd.add_option("--turntable", turntable,
                 "Write N images around the model (about the vertical axis through its centre), OUT-000.png ...")
      ->check(CLI::Range(1, 3600));
}

bool CameraFlags::any() const {
  return !camera.empty() || !view.empty() || !orbit.empty() || !position.empty() || !target.empty() || fov ||
         turntable > 1;
}

scene::CameraRequest CameraFlags::request(const SceneOverrides& overrides) const {
  scene::CameraRequest r;
  r.camera = camera;
  if (!view.empty() && !orbit.empty())
    throw Error("--view and --orbit both set the view; give one of them", ErrorKind::Usage);
  if (!view.empty()) r.orbit = scene::namedView(view);
  if (!orbit.empty()) {
    const std::vector<float> v = numbers(orbit, 2, "--orbit", "AZIMUTH,ELEVATION in degrees (two numbers)");
    if (std::abs(v[1]) > 90.0f)
      throw Error("--orbit: the elevation " + std::to_string(v[1]) + " is outside [-90, 90]", ErrorKind::Usage);
    r.orbit = scene::Orbit{v[0], v[1]};
  }
  if (!position.empty()) r.position = point(position, "--camera-position");
  if (!target.empty()) r.target = point(target, "--camera-target");
  r.fovY = fov;
  if (!overrides.projection.empty()) r.projection = scene::parseProjection(overrides.projection);
  r.turntable = turntable;
  return r;
}

std::vector<Shot> chooseShots(const CameraFlags& flags, const SceneOverrides& overrides, const std::string& input,
                              import::ModelLibrary& models, scene::PreparedScene& prepared) {
  const bool model = !input.empty() && import::isModelFile(input);
  if (!model && !flags.any()) return {Shot{prepared.camera, std::nullopt}};
  scene::ImageSize size{prepared.render.width, prepared.render.height, overrides.width.has_value(),
                        overrides.height.has_value()};
  std::vector<scene::FileCamera> fileCameras;
  std::vector<scene::Light> fileLights;
  if (model) {
    const import::LoadedModel& m = models.load(input, models.options().normals, models.options().creaseAngle);
    fileCameras = m.cameras;
    fileLights = m.lights;
    if (!overrides.width && !overrides.height) {
      // The model's own default size, before a camera's aspect ratio shapes it.
      size.width = 640;
      size.height = 480;
    }
  } else {
    // A scene file's (or the default scene's) one camera; --camera auto frames its objects.
    fileCameras.push_back({"scene", 0, prepared.camera, std::nullopt});
  }
  const std::vector<scene::Camera> cameras =
      scene::resolveCameras(flags.request(overrides), scene::worldBounds(prepared), fileCameras, size);
  prepared.render.width = size.width;
  prepared.render.height = size.height;
  std::vector<Shot> shots;
  for (const scene::Camera& c : cameras) {
    validateCamera(c, prepared.render);
    Shot s{c, std::nullopt};
    if (model) {
      s.lights = import::modelLights(fileLights, c);  // the key light follows the camera
      overrides.applyEnvironment(*s.lights);
    }
    shots.push_back(std::move(s));
  }
  return shots;
}

fs::path shotPath(const fs::path& out, std::size_t i, std::size_t n) {
  if (n <= 1) return out;
  const std::size_t digits = std::max<std::size_t>(3, std::to_string(n - 1).size());
  std::string index = std::to_string(i);
  index.insert(0, digits - index.size(), '0');
  fs::path p = out;
  p.replace_filename(out.stem().string() + "-" + index + out.extension().string());
  return p;
}

void applyShot(scene::PreparedScene& prepared, const Shot& shot) {
  scene::setCamera(prepared, shot.camera);
  if (shot.lights) {
    prepared.lights = *shot.lights;
    prepared.shadingLights.clear();
    for (const scene::Light& l : prepared.lights) prepared.shadingLights.push_back(scene::resolveLight(l));
    scene::prepareEnvironment(prepared);  // the loaded environment comes from its cache
  }
}

}  // namespace shadelab::app
