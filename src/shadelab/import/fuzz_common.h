// Shared by the libFuzzer targets (*_fuzz.cpp): an empty model folder and limits small
// enough that every input runs in milliseconds within libFuzzer's default 2 GB.
#pragma once

#include <shadelab/import/model.h>

#include <unistd.h>
#include <filesystem>
#include <string>

namespace shadelab::import {

inline const std::filesystem::path& fuzzFolder() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path p = std::filesystem::temp_directory_path() / ("shadelab-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return dir;
}

inline ImportOptions fuzzOptions() {
  ImportOptions o;
  o.limits.maxBytes = 64u << 20;
  o.limits.maxTriangles = 1u << 20;
  o.limits.maxTextureSize = 1024;
  return o;
}

}  // namespace shadelab::import
