// The scene file format (JSON; reference: docs/scene-format.md). nlohmann::json stays inside
// scene_json.cpp: callers pass and receive text.
#pragma once

#include <shadelab/scene/scene.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace shadelab::scene {

// The deepest nesting of arrays and objects a scene file may have (the format itself needs
// 5); deeper input is refused while parsing, before anything recurses over it.
inline constexpr int kMaxJsonDepth = 32;

// Parses and validates a scene. `sourceFile` names the input in messages and is the base
// of relative "file" paths (resolved against its folder); it may be empty. // and /* */
// comments are allowed. Throws Error(BadInput) with "<file>: <json.path>: <expected>, got
// <found>", or "<file>:<line>:<column>: ..." for JSON syntax errors; duplicate keys, unknown
// keys (with a suggestion), nesting deeper than kMaxJsonDepth and out-of-range values are
// errors; messages quote at most kMaxQuoted characters of a bad value. Linear in the text
// (n log n in the keys of one object). Ends with validateScene().
Scene parseSceneText(std::string_view text, const std::filesystem::path& sourceFile = {});

// The largest scene file read (a scene names its meshes; 16 MiB hold a million objects):
// bounds what parsing may allocate before anything is checked.
inline constexpr std::uintmax_t kMaxSceneFileBytes = 16u << 20;

// Reads and parses the file `path`; a file over kMaxSceneFileBytes is refused unread.
Scene loadSceneFile(const std::filesystem::path& path);

// The scene as pretty JSON (2-space indent), every key written, so that
// parseSceneText(sceneToJsonText(s), s.sourceFile) == s. "file" paths are written relative
// to sourceFile's folder.
std::string sceneToJsonText(const Scene& scene);

}  // namespace shadelab::scene
