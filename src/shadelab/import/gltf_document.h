// The JSON side of a glTF file (import/gltf.h): its DOM and checked access to it. Every
// accessor validates the type and range it returns, and every failure throws
// Error(BadInput) "<file>: <json path>: <what was expected>". Internal to the import layer.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace shadelab::import::gltf {

using json = nlohmann::json;

// JSON integers beyond 2^53 lose precision in most writers; counts and offsets above it are
// refused.
inline constexpr std::int64_t kMaxJsonInteger = std::int64_t(1) << 53;

// "an object", "the integer 3", "a string": what a value is, for messages.
std::string kindOf(const json& j);
// JSON paths: member("materials[2]", "name") = "materials[2].name"; element("nodes", 3) = "nodes[3]".
std::string member(const std::string& path, const char* key);
std::string element(const std::string& path, std::size_t i);

class Document {
 public:
  explicit Document(std::string fileName) : m_file(std::move(fileName)) {}

  // Parses the JSON text; throws "<file>: invalid JSON: ..." or, for a non-object root,
  // "<file>: (root): expected a JSON object".
  void parse(std::string_view text);

  const json& root() const { return m_doc; }
  const std::string& fileName() const { return m_file; }

  [[noreturn]] void fail(const std::string& path, const std::string& message) const;

  // The top-level array `name` (empty when absent).
  const json& array(const char* name) const;
  // arr[i], which must be an object.
  const json& objectAt(const json& arr, std::size_t i, const std::string& path) const;
  // obj[key] or null when absent; the typed forms also check the type.
  const json* find(const json& obj, const char* key) const;
  const json* findObject(const json& obj, const char* key, const std::string& path) const;
  const json* findArray(const json& obj, const char* key, const std::string& path) const;

  std::int64_t integerValue(const json& j, const std::string& path, std::int64_t min, std::int64_t max) const;
  std::optional<std::int64_t> integer(const json& obj, const char* key, const std::string& path, std::int64_t min = 0,
                                      std::int64_t max = kMaxJsonInteger) const;
  std::int64_t requiredInteger(const json& obj, const char* key, const std::string& path, std::int64_t min = 0,
                               std::int64_t max = kMaxJsonInteger) const;

  // A finite number in [min, max] (which must fit a float).
  float numberValue(const json& j, const std::string& path, float min, float max) const;
  float number(const json& obj, const char* key, const std::string& path, float fallback,
               float min = -std::numeric_limits<float>::max(), float max = std::numeric_limits<float>::max()) const;
  // An array of exactly N numbers, each in [min, max].
  template <int N>
  glm::vec<N, float> numbers(const json& obj, const char* key, const std::string& path, glm::vec<N, float> fallback,
                             float min = -std::numeric_limits<float>::max(),
                             float max = std::numeric_limits<float>::max()) const;

  std::string string(const json& obj, const char* key, const std::string& path, const std::string& fallback = {}) const;
  bool boolean(const json& obj, const char* key, const std::string& path, bool fallback) const;

  // An index into the top-level array `arrayName`; -1 when absent and not required.
  int index(const json& obj, const char* key, const std::string& path, const char* arrayName, bool required) const;
  int indexValue(const json& j, const std::string& path, const char* arrayName) const;

 private:
  std::string m_file;
  json m_doc;
};

template <int N>
glm::vec<N, float> Document::numbers(const json& obj, const char* key, const std::string& path,
                                     glm::vec<N, float> fallback, float min, float max) const {
  const json* j = find(obj, key);
  if (!j) return fallback;
  const std::string p = member(path, key);
  if (!j->is_array() || j->size() != std::size_t(N))
    fail(p, "expected an array of " + std::to_string(N) + " numbers, got " + kindOf(*j) +
                (j->is_array() ? " of " + std::to_string(j->size()) : ""));
  glm::vec<N, float> v;
  for (int i = 0; i < N; ++i) v[i] = numberValue((*j)[std::size_t(i)], element(p, std::size_t(i)), min, max);
  return v;
}

}  // namespace shadelab::import::gltf
