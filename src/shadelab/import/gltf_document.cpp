#include <shadelab/import/gltf_document.h>

#include <shadelab/core/error.h>

#include <cmath>

namespace shadelab::import::gltf {

std::string kindOf(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_float: return "the number " + j.dump();
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return "the integer " + j.dump();
    default: return "an unexpected value";
  }
}

std::string member(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }
std::string element(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

void Document::parse(std::string_view text) {
  try {
    m_doc = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    std::string what = e.what();
    const std::size_t bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    throw Error(m_file + ": invalid JSON: " + what);
  }
  if (!m_doc.is_object()) fail("(root)", "expected a JSON object, got " + kindOf(m_doc));
}

void Document::fail(const std::string& path, const std::string& message) const {
  throw Error(m_file + ": " + path + ": " + message);
}

const json& Document::array(const char* name) const {
  static const json kEmpty = json::array();
  const auto it = m_doc.find(name);
  if (it == m_doc.end()) return kEmpty;
  if (!it->is_array()) fail(name, "expected an array, got " + kindOf(*it));
  return *it;
}

const json& Document::objectAt(const json& arr, std::size_t i, const std::string& path) const {
  const json& j = arr[i];
  if (!j.is_object()) fail(element(path, i), "expected an object, got " + kindOf(j));
  return j;
}

const json* Document::find(const json& obj, const char* key) const {
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const json* Document::findObject(const json& obj, const char* key, const std::string& path) const {
  const json* j = find(obj, key);
  if (j && !j->is_object()) fail(member(path, key), "expected an object, got " + kindOf(*j));
  return j;
}

const json* Document::findArray(const json& obj, const char* key, const std::string& path) const {
  const json* j = find(obj, key);
  if (j && !j->is_array()) fail(member(path, key), "expected an array, got " + kindOf(*j));
  return j;
}

std::int64_t Document::integerValue(const json& j, const std::string& path, std::int64_t min, std::int64_t max) const {
  std::int64_t v = 0;
  if (j.is_number_unsigned()) {
    const std::uint64_t u = j.get<std::uint64_t>();
    if (u > std::uint64_t(max)) fail(path, "is " + j.dump() + "; expected at most " + std::to_string(max));
    v = std::int64_t(u);
  } else if (j.is_number_integer()) {
    v = j.get<std::int64_t>();
  } else {
    fail(path, "expected an integer, got " + kindOf(j));
  }
  if (v < min || v > max)
    fail(path, "is " + std::to_string(v) + "; expected " + std::to_string(min) + " to " + std::to_string(max));
  return v;
}

std::optional<std::int64_t> Document::integer(const json& obj, const char* key, const std::string& path,
                                              std::int64_t min, std::int64_t max) const {
  const json* j = find(obj, key);
  if (!j) return std::nullopt;
  return integerValue(*j, member(path, key), min, max);
}

std::int64_t Document::requiredInteger(const json& obj, const char* key, const std::string& path, std::int64_t min,
                                       std::int64_t max) const {
  const auto v = integer(obj, key, path, min, max);
  if (!v) fail(path, std::string("'") + key + "' is required");
  return *v;
}

float Document::numberValue(const json& j, const std::string& path, float min, float max) const {
  if (!j.is_number()) fail(path, "expected a number, got " + kindOf(j));
  const double d = j.get<double>();
  if (!std::isfinite(d) || d < double(min) || d > double(max))
    fail(path, "is " + j.dump() + "; expected a number in [" + json(min).dump() + ", " + json(max).dump() + "]");
  return float(d);
}

float Document::number(const json& obj, const char* key, const std::string& path, float fallback, float min,
                       float max) const {
  const json* j = find(obj, key);
  return j ? numberValue(*j, member(path, key), min, max) : fallback;
}

std::string Document::string(const json& obj, const char* key, const std::string& path,
                             const std::string& fallback) const {
  const json* j = find(obj, key);
  if (!j) return fallback;
  if (!j->is_string()) fail(member(path, key), "expected a string, got " + kindOf(*j));
  return j->get<std::string>();
}

bool Document::boolean(const json& obj, const char* key, const std::string& path, bool fallback) const {
  const json* j = find(obj, key);
  if (!j) return fallback;
  if (!j->is_boolean()) fail(member(path, key), "expected true or false, got " + kindOf(*j));
  return j->get<bool>();
}

int Document::index(const json& obj, const char* key, const std::string& path, const char* arrayName,
                    bool required) const {
  const json* j = find(obj, key);
  if (!j) {
    if (required) fail(path, std::string("'") + key + "' is required");
    return -1;
  }
  return indexValue(*j, member(path, key), arrayName);
}

int Document::indexValue(const json& j, const std::string& path, const char* arrayName) const {
  const std::size_t n = array(arrayName).size();
  if (!j.is_number_integer()) fail(path, "expected an index into " + std::string(arrayName) + ", got " + kindOf(j));
  if (j.is_number_unsigned() ? j.get<std::uint64_t>() >= n
                             : (j.get<std::int64_t>() < 0 || std::uint64_t(j.get<std::int64_t>()) >= n))
    fail(path, j.dump() + " is out of range (" + arrayName + " has " + std::to_string(n) + " entries)");
  return int(j.get<std::int64_t>());
}

}  // namespace shadelab::import::gltf
