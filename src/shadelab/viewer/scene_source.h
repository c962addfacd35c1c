// What the viewer shows: a scene file, a model file, or the default scene; and the watch
// that reloads the file when it changes on disk.
#pragma once

#include <shadelab/import/model_library.h>
#include <shadelab/scene/scene.h>

#include <filesystem>
#include <optional>

namespace shadelab::viewer {

// Empty path: scene::defaultScene(). *.json: a scene file. A model file: loaded through
// `library` into a scene framed around it for a view of width x height pixels
// (import::ModelLibrary::sceneFor).
// Throws Error(BadInput) naming the file: a missing file, an unknown extension, a file that
// does not parse.
scene::Scene loadViewerScene(const std::filesystem::path& path, import::ModelLibrary& library, int width = 640,
                             int height = 480);

// Remembers a file's modification time and size; changed() is true once per change (and
// when the file reappears after being missing). Polling, not inotify: a stat per call is
// cheap, and editors that save by renaming a new file over the old one are seen too.
class FileWatch {
 public:
  FileWatch() = default;
  explicit FileWatch(const std::filesystem::path& path);
  const std::filesystem::path& path() const { return m_path; }
  bool changed();

 private:
  struct Stamp {
    std::filesystem::file_time_type time;
    std::uintmax_t size = 0;
    bool operator==(const Stamp&) const = default;
  };
  static std::optional<Stamp> stamp(const std::filesystem::path& path);
  std::filesystem::path m_path;
  std::optional<Stamp> m_last;
};

}  // namespace shadelab::viewer
