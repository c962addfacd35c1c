#include <shadelab/viewer/scene_source.h>

#include <shadelab/core/error.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/scene_json.h>

#include <algorithm>
#include <cctype>

namespace shadelab::viewer {

namespace fs = std::filesystem;

scene::Scene loadViewerScene(const fs::path& path, import::ModelLibrary& library, int width, int height) {
  if (path.empty()) return scene::defaultScene();
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw Error(path.string() + ": is a folder, expected a .json, .obj or .gltf file");
  if (ext == ".json") return scene::loadSceneFile(path);
  if (import::isModelFile(path)) return library.sceneFor(path, width, height);
  throw Error(path.string() + ": unknown file type '" + ext +
              "' (expected .json, .obj, .gltf, .glb, .ply, .stl or .off)");
}

FileWatch::FileWatch(const fs::path& path) : m_path(path), m_last(stamp(path)) {}

std::optional<FileWatch::Stamp> FileWatch::stamp(const fs::path& path) {
  std::error_code ec;
  Stamp s;
  s.time = fs::last_write_time(path, ec);
  if (ec) return std::nullopt;
  s.size = fs::file_size(path, ec);
  if (ec) return std::nullopt;
  return s;
}

bool FileWatch::changed() {
  if (m_path.empty()) return false;
  const std::optional<Stamp> now = stamp(m_path);
  if (!now || now == m_last) {
    if (!now) m_last.reset();  // missing: its reappearance is a change
    return false;
  }
  m_last = now;
  return true;
}

}  // namespace shadelab::viewer
