#include <shadelab/scene/scene_json.h>

#include <shadelab/core/error.h>
#include <shadelab/core/work_count.h>
#include <shadelab/scene/messages.h>
#include <shadelab/scene/presets.h>
#include <shadelab/scene/validate.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

namespace shadelab::scene {

namespace {

// Keys keep their file order, so the first error reported is the first in the file.
using Json = nlohmann::ordered_json;
using Keys = std::vector<std::string_view>;

const Keys kRootKeys = {"camera", "lights", "materials", "objects", "render"};
const Keys kCameraKeys = {"projection", "position", "target", "up", "fov_y", "height", "near", "far"};
const Keys kShadowKeys = {"filter", "map_size", "pcf_size", "bias", "slope_bias", "normal_offset", "light_size"};
const Keys kMaterialKeys = {"preset",
                            "model",
                            "ambient",
                            "diffuse",
                            "specular",
                            "shininess",
                            "base_color",
                            "metallic",
                            "roughness",
                            "reflectance",
                            "anisotropy",
                            "anisotropy_rotation",
                            "alpha_x",
                            "alpha_y",
                            "opacity",
                            "emissive",
                            "energy_compensation",
                            "double_sided",
                            "specular_color",
                            "specular_weight",
                            "clearcoat",
                            "clearcoat_roughness",
                            "sheen_color",
                            "sheen_roughness"};
const Keys kObjectKeys = {"name", "mesh", "normals", "crease_angle", "material", "transform"};
const Keys kTransformKeys = {"translate", "rotate", "scale"};
const Keys kRenderKeys = {"width",      "height", "shading",  "interpolation", "samples",
                          "background", "cull",   "encoding", "tone_map",      "exposure"};
const Keys kToneMapNames = {"clamp", "reinhard", "aces", "pbr-neutral"};

Keys lightKeys(int type) {
  switch (type) {
    case shading::LIGHT_AMBIENT: return {"type", "color", "intensity"};
    case shading::LIGHT_DIRECTIONAL: return {"type", "direction", "color", "intensity", "shadows"};
    case shading::LIGHT_POINT: return {"type", "position", "color", "intensity", "attenuation", "shadows"};
    case shading::LIGHT_ENVIRONMENT:
      return {"type",     "file",       "preset", "color",      "intensity",
              "rotation", "background", "blur",   "irradiance", "shadows"};
    default:
      return {"type",        "position",   "direction",  "color",  "intensity",
              "attenuation", "inner_cone", "outer_cone", "shadows"};
  }
}

// Which PrimitiveSpec fields each primitive reads, under their file names.
Keys primitiveKeys(std::string_view primitive) {
  if (primitive == "uv-sphere") return {"primitive", "radius", "stacks", "slices"};
  if (primitive == "icosphere") return {"primitive", "radius", "subdivisions"};
  if (primitive == "cube") return {"primitive", "size", "subdivisions"};
  if (primitive == "pyramid") return {"primitive", "radius", "height", "sides"};
  if (primitive == "cone" || primitive == "cylinder") return {"primitive", "radius", "height", "slices"};
  if (primitive == "plane") return {"primitive", "size", "subdivisions"};
  return {"primitive", "radius", "minor_radius", "slices", "stacks"};  // torus
}

bool contains(const Keys& keys, std::string_view key) {
  for (std::string_view k : keys)
    if (k == key) return true;
  return false;
}

std::string indexPath(const std::string& parent, std::size_t i) { return parent + "[" + std::to_string(i) + "]"; }

// What was found, for messages: the JSON text of `j`, at most kMaxQuoted characters. An
// array or object is written only as far as that, so nothing deep or long is visited.
void appendText(const Json& j, std::string& out, std::size_t max) {
  if (out.size() > max) return;
  if (j.is_structured()) {
    out += j.is_array() ? "[" : "{";
    bool first = true;
    for (auto it = j.begin(); it != j.end() && out.size() <= max; ++it) {
      if (!first) out += ",";
      first = false;
      if (j.is_object()) {
        out += Json(excerpt(it.key(), max)).dump(-1, ' ', false, Json::error_handler_t::replace);
        out += ":";
      }
      appendText(*it, out, max);
    }
    if (out.size() <= max) out += j.is_array() ? "]" : "}";
  } else if (j.is_string()) {
    out += Json(excerpt(j.get_ref<const std::string&>(), max)).dump(-1, ' ', false, Json::error_handler_t::replace);
  } else {
    out += j.dump();
  }
}

std::string found(const Json& j) {
  std::string s;
  appendText(j, s, kMaxQuoted);
  return excerpt(s);
}

// "'<text>'" for messages, the text shortened by excerpt().
std::string quotedText(std::string_view text) { return "'" + excerpt(text) + "'"; }

// Builds the document from nlohmann's SAX events (its parser keeps its own stack, so
// nothing recurses over the input's nesting), with the scene format's rules on the way:
// nesting deeper than kMaxJsonDepth stops the parse, and a key that appears twice in one
// object is an error (nlohmann would keep the last silently). Each event costs O(1)
// amortized (a member is appended without nlohmann's linear search for an existing key;
// each object's keys are sorted once at its end to find duplicates), so a document of n
// values costs O(n log k) for objects of at most k keys. nlohmann's own callback parser
// rescans the parent container at every object's end: quadratic in an array of objects.
class DocumentBuilder {
 public:
  explicit DocumentBuilder(std::string prefix) : m_prefix(std::move(prefix)) {}

  Json& root() { return m_root; }
  // The parser's message when the text is not JSON; empty otherwise.
  const std::string& syntaxError() const { return m_syntaxError; }
  // Throws the rule broken (depth, duplicate key) when the parse stopped for one.
  void throwIfRuleBroken() const {
    if (!m_ruleError.empty()) throw Error(m_ruleError, ErrorKind::BadInput, m_rulePath);
  }

  bool null() { return add(Json(nullptr)); }
  bool boolean(bool v) { return add(Json(v)); }
  bool number_integer(Json::number_integer_t v) { return add(Json(v)); }
  bool number_unsigned(Json::number_unsigned_t v) { return add(Json(v)); }
  bool number_float(Json::number_float_t v, const Json::string_t& /*text*/) { return add(Json(v)); }
  bool string(Json::string_t& v) { return add(Json(std::move(v))); }
  bool binary(Json::binary_t& v) { return add(Json(std::move(v))); }
  bool start_object(std::size_t /*size*/) { return open(Json::object()); }
  bool start_array(std::size_t /*size*/) { return open(Json::array()); }
  bool key(Json::string_t& k) {
    m_stack.back().key = std::move(k);
    return true;
  }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool parse_error(std::size_t /*position*/, const std::string& /*token*/, const Json::exception& e) {
    m_syntaxError = e.what();
    return false;
  }

 private:
  struct Frame {
    Json* value;
    std::string key;        // objects: the member being read
    std::size_t index = 0;  // arrays: the number of elements so far
  };

  bool add(Json v) { return insert(std::move(v)) != nullptr; }

  Json* insert(Json v) {
    work::add(1);
    if (m_stack.empty()) {
      m_root = std::move(v);
      return &m_root;
    }
    Frame& top = m_stack.back();
    if (top.value->is_array()) {
      ++top.index;
      top.value->get_ref<Json::array_t&>().push_back(std::move(v));
      return &top.value->get_ref<Json::array_t&>().back();
    }
    // Appended to the member list itself: ordered_map's emplace searches it first.
    auto& members = static_cast<Json::object_t::Container&>(top.value->get_ref<Json::object_t&>());
    members.emplace_back(top.key, std::move(v));
    return &members.back().second;
  }

  bool open(Json container) {
    if (m_stack.size() >= std::size_t(kMaxJsonDepth)) {
      m_rulePath = pathOfNextValue();
      m_ruleError = m_prefix + m_rulePath + ": nested deeper than " + std::to_string(kMaxJsonDepth) +
                    " levels (the scene format needs at most 5)";
      return false;
    }
    Json* v = insert(std::move(container));
    m_stack.push_back({v, {}, 0});
    return true;
  }

  bool close() {
    const Frame& top = m_stack.back();
    if (top.value->is_object()) {
      const auto& members = static_cast<const Json::object_t::Container&>(top.value->get_ref<const Json::object_t&>());
      if (members.size() > 1) {
        // Sorted by key, then position: of the keys that repeat, report the one whose
        // second occurrence comes first in the file.
        std::vector<std::uint32_t> order(members.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::uint32_t(i);
        std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
          work::add(1);
          const int c = members[a].first.compare(members[b].first);
          return c != 0 ? c < 0 : a < b;
        });
        std::size_t repeat = members.size();
        for (std::size_t i = 1; i < order.size(); ++i)
          if (members[order[i]].first == members[order[i - 1]].first) repeat = std::min<std::size_t>(repeat, order[i]);
        if (repeat < members.size()) {
          m_rulePath = memberPath(pathOf(m_stack.size() - 1), members[repeat].first);
          m_ruleError = m_prefix + m_rulePath + ": duplicate key";
          return false;
        }
      }
    }
    m_stack.pop_back();
    return true;
  }

  // The JSON path of the container at m_stack[depth] (the root: "").
  std::string pathOf(std::size_t depth) const {
    std::string path;
    for (std::size_t i = 0; i < depth; ++i)
      path = m_stack[i].value->is_object() ? memberPath(path, m_stack[i].key) : indexPath(path, m_stack[i].index - 1);
    return path;
  }

  // The path the value about to be added will have.
  std::string pathOfNextValue() const {
    const std::string parent = pathOf(m_stack.size() - 1);
    const Frame& top = m_stack.back();
    const std::string path = top.value->is_object() ? memberPath(parent, top.key) : indexPath(parent, top.index);
    return path.empty() ? "(root)" : path;
  }

  std::string m_prefix;
  Json m_root;
  std::vector<Frame> m_stack;
  std::string m_syntaxError, m_ruleError, m_rulePath;
};

class Parser {
 public:
  Parser(std::string prefix, std::filesystem::path folder) : m_prefix(std::move(prefix)), m_folder(std::move(folder)) {}

  void scene(const Json& j, Scene& s) const {
    object(j, "");
    checkKeys(j, "", kRootKeys);
    if (const Json* c = find(j, "camera")) camera(*c, "camera", s.camera);
    if (const Json* l = find(j, "lights")) {
      array(*l, "lights");
      for (std::size_t i = 0; i < l->size(); ++i) s.lights.push_back(light((*l)[i], indexPath("lights", i)));
    }
    if (const Json* m = find(j, "materials")) {
      object(*m, "materials");
      for (const auto& [name, value] : m->items()) s.materials[name] = material(value, memberPath("materials", name));
    }
    if (const Json* o = find(j, "objects")) {
      array(*o, "objects");
      for (std::size_t i = 0; i < o->size(); ++i) s.objects.push_back(sceneObject((*o)[i], indexPath("objects", i)));
    }
    if (const Json* r = find(j, "render")) render(*r, "render", s.render);
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw Error(m_prefix + path + ": " + message, ErrorKind::BadInput, path);
  }

  // A linear scan of the object's members (as ordered_map's find): objects the parser looks
  // into hold at most the keys checkKeys allows, so the scans stay bounded per value.
  static const Json* find(const Json& j, std::string_view key) {
    const auto& members = static_cast<const Json::object_t::Container&>(j.get_ref<const Json::object_t&>());
    work::add(members.size());
    for (const auto& [k, v] : members)
      if (k == key) return &v;
    return nullptr;
  }

  void object(const Json& j, const std::string& path) const {
    if (!j.is_object()) fail(path.empty() ? "(root)" : path, "expected an object, got " + found(j));
  }
  void array(const Json& j, const std::string& path) const {
    if (!j.is_array()) fail(path, "expected an array, got " + found(j));
  }

  void checkKeys(const Json& j, const std::string& path, const Keys& valid) const {
    for (const auto& [key, value] : j.items()) {
      if (contains(valid, key)) continue;
      const std::string guess = closestName(key, valid);
      fail(memberPath(path, key), guess.empty() ? "unknown key; expected one of " + quotedList(valid)
                                                : "unknown key; did you mean '" + guess + "'?");
    }
  }

  float number(const Json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "expected a number, got " + found(j));
    const double x = j.get<double>();
    if (!std::isfinite(x) || std::abs(x) > double(std::numeric_limits<float>::max()))
      fail(path, "expected a number within single precision range, got " + found(j));
    return float(x);
  }

  int integer(const Json& j, const std::string& path) const {
    double x = 0.0;
    if (j.is_number_integer()) {
      x = j.is_number_unsigned() ? double(j.get<std::uint64_t>()) : double(j.get<std::int64_t>());
    } else if (j.is_number_float() && std::floor(j.get<double>()) == j.get<double>()) {
      x = j.get<double>();
    } else {
      fail(path, "expected an integer, got " + found(j));
    }
    if (x < double(std::numeric_limits<int>::min()) || x > double(std::numeric_limits<int>::max()))
      fail(path, "expected an integer in [" + std::to_string(std::numeric_limits<int>::min()) + ", " +
                     std::to_string(std::numeric_limits<int>::max()) + "], got " + found(j));
    return int(x);
  }

  std::string string(const Json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "expected a string, got " + found(j));
    return j.get<std::string>();
  }

  bool boolean(const Json& j, const std::string& path) const {
    if (!j.is_boolean()) fail(path, "expected true or false, got " + found(j));
    return j.get<bool>();
  }

  glm::vec3 vec3(const Json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) fail(path, "expected an array of 3 numbers, got " + found(j));
    glm::vec3 v;
    for (std::size_t i = 0; i < 3; ++i) {
      if (!j[i].is_number()) fail(path, "expected an array of 3 numbers, got " + found(j));
      v[int(i)] = number(j[i], indexPath(path, i));
    }
    return v;
  }

  template <typename T>
  T enumeration(const Json& j, const std::string& path, std::optional<T> (*parse)(std::string_view),
                const Keys& names) const {
    const std::string s = string(j, path);
    if (std::optional<T> v = parse(s)) return *v;
    fail(path, choiceError(s, names));
  }

  // Reads j[key] into `out` when present.
  void read(const Json& j, const std::string& path, std::string_view key, float& out) const {
    if (const Json* v = find(j, key)) out = number(*v, memberPath(path, key));
  }
  void read(const Json& j, const std::string& path, std::string_view key, int& out) const {
    if (const Json* v = find(j, key)) out = integer(*v, memberPath(path, key));
  }
  void read(const Json& j, const std::string& path, std::string_view key, bool& out) const {
    if (const Json* v = find(j, key)) out = boolean(*v, memberPath(path, key));
  }
  void read(const Json& j, const std::string& path, std::string_view key, std::string& out) const {
    if (const Json* v = find(j, key)) out = string(*v, memberPath(path, key));
  }
  void read(const Json& j, const std::string& path, std::string_view key, glm::vec3& out) const {
    if (const Json* v = find(j, key)) out = vec3(*v, memberPath(path, key));
  }
  template <typename T>
  void read(const Json& j, const std::string& path, std::string_view key, T& out,
            std::optional<T> (*parse)(std::string_view), const Keys& names) const {
    if (const Json* v = find(j, key)) out = enumeration(*v, memberPath(path, key), parse, names);
  }

  void camera(const Json& j, const std::string& path, Camera& c) const {
    object(j, path);
    checkKeys(j, path, kCameraKeys);
    read(j, path, "projection", c.projection, parseProjection, projectionNames());
    read(j, path, "position", c.position);
    read(j, path, "target", c.target);
    read(j, path, "up", c.up);
    read(j, path, "fov_y", c.fovY);
    read(j, path, "height", c.height);
    read(j, path, "near", c.near);
    read(j, path, "far", c.far);
  }

  Light light(const Json& j, const std::string& path) const {
    object(j, path);
    Light l;
    read(j, path, "type", l.type, parseLightType, lightTypeNames());
    const Keys valid = lightKeys(l.type);
    const std::string type(lightTypeName(l.type));
    for (const auto& [key, value] : j.items()) {
      if (contains(valid, key)) continue;
      for (int other : {shading::LIGHT_AMBIENT, shading::LIGHT_DIRECTIONAL, shading::LIGHT_POINT, shading::LIGHT_SPOT,
                        shading::LIGHT_ENVIRONMENT})
        if (contains(lightKeys(other), key))
          fail(memberPath(path, key), "not used by " +
                                          std::string(type == "ambient" || type == "environment" ? "an " : "a ") +
                                          type + " light (its keys: " + quotedList(valid) + ")");
    }
    checkKeys(j, path, valid);
    read(j, path, "color", l.color);
    read(j, path, "intensity", l.intensity);
    read(j, path, "position", l.position);
    read(j, path, "direction", l.direction);
    read(j, path, "attenuation", l.attenuation);
    read(j, path, "inner_cone", l.innerCone);
    read(j, path, "outer_cone", l.outerCone);
    if (l.type == shading::LIGHT_ENVIRONMENT) environment(j, path, l);
    if (const Json* s = find(j, "shadows")) l.shadows = shadows(*s, memberPath(path, "shadows"));
    return l;
  }

  void environment(const Json& j, const std::string& path, Light& l) const {
    const Json* f = find(j, "file");
    const Json* p = find(j, "preset");
    if (f && p) fail(path, "expected either 'file' or 'preset', got both");
    if (f) {
      const std::string file = string(*f, memberPath(path, "file"));
      if (file.empty()) fail(memberPath(path, "file"), "expected a file path, got \"\"");
      l.file = (m_folder / std::filesystem::path(file)).lexically_normal();
    }
    read(j, path, "preset", l.preset);
    read(j, path, "rotation", l.rotation);
    read(j, path, "background", l.background);
    read(j, path, "blur", l.blur);
    if (const Json* i = find(j, "irradiance")) {
      const std::string ipath = memberPath(path, "irradiance");
      const std::string mode = string(*i, ipath);
      if (mode != "map" && mode != "sh") fail(ipath, "expected one of 'map', 'sh', got '" + mode + "'");
      l.shIrradiance = mode == "sh";
    }
    if (const Json* s = find(j, "shadows"); s && !s->is_boolean())
      fail(memberPath(path, "shadows"),
           "expected true or false (an environment light's occlusion, exact renderer only), got " + found(*s));
  }

  std::optional<ShadowSettings> shadows(const Json& j, const std::string& path) const {
    if (j.is_boolean()) return j.get<bool>() ? std::optional<ShadowSettings>(ShadowSettings{}) : std::nullopt;
    if (!j.is_object()) fail(path, "expected true, false or an object, got " + found(j));
    checkKeys(j, path, kShadowKeys);
    ShadowSettings s;
    read(j, path, "filter", s.filter, parseShadowFilter, shadowFilterNames());
    read(j, path, "map_size", s.mapSize);
    read(j, path, "pcf_size", s.pcfSize);
    read(j, path, "bias", s.bias);
    read(j, path, "slope_bias", s.slopeBias);
    read(j, path, "normal_offset", s.normalOffset);
    read(j, path, "light_size", s.lightSize);
    return s;
  }

  Material material(const Json& j, const std::string& path) const {
    object(j, path);
    checkKeys(j, path, kMaterialKeys);
    Material m;
    if (const Json* p = find(j, "preset")) {
      const std::string ppath = memberPath(path, "preset");
      const std::string name = string(*p, ppath);
      std::optional<Material> preset = materialPreset(name);
      if (!preset) {
        const std::vector<std::string> names = presetNames();
        const std::string guess = closestName(name, Keys(names.begin(), names.end()));
        fail(ppath, "unknown preset " + quotedText(name) +
                        (guess.empty() ? "; the presets are listed in docs/scene-format.md"
                                       : "; did you mean '" + guess + "'?"));
      }
      m = *preset;
    }
    if (const Json* v = find(j, "model")) {
      Keys names;
      for (int i = 0; i < shading::kModelCount; ++i) names.push_back(shading::modelName(i));
      m.model = enumeration(*v, memberPath(path, "model"), shading::parseModel, names);
    }
    read(j, path, "ambient", m.ambient);
    read(j, path, "diffuse", m.diffuse);
    read(j, path, "specular", m.specular);
    read(j, path, "shininess", m.shininess);
    read(j, path, "base_color", m.baseColor);
    read(j, path, "metallic", m.metallic);
    read(j, path, "roughness", m.roughness);
    read(j, path, "reflectance", m.reflectance);
    read(j, path, "anisotropy", m.anisotropy);
    read(j, path, "anisotropy_rotation", m.anisotropyRotation);
    read(j, path, "alpha_x", m.alphaX);
    read(j, path, "alpha_y", m.alphaY);
    read(j, path, "opacity", m.opacity);
    read(j, path, "emissive", m.emissive);
    read(j, path, "energy_compensation", m.energyCompensation);
    read(j, path, "double_sided", m.doubleSided);
    read(j, path, "specular_color", m.specularColor);
    read(j, path, "specular_weight", m.specularWeight);
    read(j, path, "clearcoat", m.clearcoat);
    read(j, path, "clearcoat_roughness", m.clearcoatRoughness);
    read(j, path, "sheen_color", m.sheenColor);
    read(j, path, "sheen_roughness", m.sheenRoughness);
    return m;
  }

  MeshSpec mesh(const Json& j, const std::string& path) const {
    object(j, path);
    if (const Json* f = find(j, "file")) {
      if (find(j, "primitive")) fail(path, "expected either 'primitive' or 'file', got both");
      checkKeys(j, path, {"file"});
      const std::string file = string(*f, memberPath(path, "file"));
      if (file.empty()) fail(memberPath(path, "file"), "expected a file path, got \"\"");
      return FileMeshSpec{(m_folder / std::filesystem::path(file)).lexically_normal()};
    }
    PrimitiveSpec p;
    read(j, path, "primitive", p.primitive);
    const Keys names = primitiveNames();
    if (!contains(names, p.primitive)) {
      const std::string guess = closestName(p.primitive, names);
      fail(memberPath(path, "primitive"), "expected one of " + quotedList(names) + " (or a 'file' key), got " +
                                              quotedText(p.primitive) +
                                              (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    }
    const Keys valid = primitiveKeys(p.primitive);
    for (const auto& [key, value] : j.items()) {
      if (contains(valid, key)) continue;
      const std::string guess = closestName(key, valid);
      fail(memberPath(path, key), "not a parameter of '" + p.primitive + "' (its keys: " + quotedList(valid) + ")" +
                                      (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
    }
    read(j, path, "radius", p.radius);
    read(j, path, "size", p.size);
    read(j, path, "height", p.height);
    read(j, path, "minor_radius", p.minorRadius);
    read(j, path, "stacks", p.stacks);
    read(j, path, "slices", p.slices);
    read(j, path, "subdivisions", p.subdivisions);
    read(j, path, "sides", p.sides);
    return p;
  }

  Transform transform(const Json& j, const std::string& path) const {
    object(j, path);
    checkKeys(j, path, kTransformKeys);
    Transform t;
    read(j, path, "translate", t.translate);
    read(j, path, "rotate", t.rotate);
    if (const Json* s = find(j, "scale")) {
      const std::string spath = memberPath(path, "scale");
      if (s->is_number()) t.scale = glm::vec3(number(*s, spath));
      else if (s->is_array()) t.scale = vec3(*s, spath);
      else fail(spath, "expected a number or an array of 3 numbers, got " + found(*s));
    }
    return t;
  }

  Object sceneObject(const Json& j, const std::string& path) const {
    object(j, path);
    checkKeys(j, path, kObjectKeys);
    Object o;
    read(j, path, "name", o.name);
    if (const Json* m = find(j, "mesh")) o.mesh = mesh(*m, memberPath(path, "mesh"));
    read(j, path, "normals", o.normals, parseNormalMode, normalModeNames());
    read(j, path, "crease_angle", o.creaseAngle);
    if (!find(j, "crease_angle") && std::holds_alternative<FileMeshSpec>(o.mesh)) o.creaseAngle = kModelFileCreaseAngle;
    read(j, path, "material", o.material);
    if (const Json* m = find(j, "material"); m && o.material.empty())
      fail(memberPath(path, "material"), "expected a material name, got \"\"");
    if (const Json* t = find(j, "transform")) o.transform = transform(*t, memberPath(path, "transform"));
    return o;
  }

  void render(const Json& j, const std::string& path, RenderSettings& r) const {
    object(j, path);
    checkKeys(j, path, kRenderKeys);
    read(j, path, "width", r.width);
    read(j, path, "height", r.height);
    read(j, path, "shading", r.shading, parseShading, shadingNames());
    read(j, path, "interpolation", r.interpolation, parseInterpolation, interpolationNames());
    read(j, path, "samples", r.samples);
    if (const Json* b = find(j, "background"); b && b->is_string()) {
      if (b->get<std::string>() != "none")
        fail(memberPath(path, "background"), "expected an array of 3 numbers or \"none\", got " + found(*b));
      r.transparentBackground = true;
      r.background = glm::vec3(0.0f);
    } else {
      read(j, path, "background", r.background);
    }
    read(j, path, "cull", r.cull, parseCullMode, cullModeNames());
    read(j, path, "encoding", r.encoding, parseEncoding, encodingNames());
    read(j, path, "tone_map", r.toneMap, parseToneMap, kToneMapNames);
    read(j, path, "exposure", r.exposure);
  }

  std::string m_prefix;
  std::filesystem::path m_folder;
};

// ---- writing ----------------------------------------------------------------------------

// The double whose shortest text is the float's shortest text ("0.1", not
// "0.10000000149011612"), provided it reads back as the same float; else the exact value.
double tidy(float x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  double d = 0.0;
  std::from_chars(buf, r.ptr, d);
  return float(d) == x ? d : double(x);
}

Json toJson(glm::vec3 v) { return Json::array({tidy(v.x), tidy(v.y), tidy(v.z)}); }

Json toJson(const Camera& c) {
  Json j;
  j["projection"] = toString(c.projection);
  j["position"] = toJson(c.position);
  j["target"] = toJson(c.target);
  j["up"] = toJson(c.up);
  j["fov_y"] = tidy(c.fovY);
  j["height"] = tidy(c.height);
  j["near"] = tidy(c.near);
  j["far"] = tidy(c.far);
  return j;
}

Json toJson(const Light& l, const std::filesystem::path& folder) {
  Json j;
  j["type"] = lightTypeName(l.type);
  const Keys keys = lightKeys(l.type);
  if (contains(keys, "position")) j["position"] = toJson(l.position);
  if (contains(keys, "direction")) j["direction"] = toJson(l.direction);
  j["color"] = toJson(l.color);
  j["intensity"] = tidy(l.intensity);
  if (contains(keys, "attenuation")) j["attenuation"] = toJson(l.attenuation);
  if (contains(keys, "inner_cone")) {
    j["inner_cone"] = tidy(l.innerCone);
    j["outer_cone"] = tidy(l.outerCone);
  }
  if (l.type == shading::LIGHT_ENVIRONMENT) {
    if (!l.file.empty()) {
      std::filesystem::path f = l.file;
      if (!folder.empty() && !f.lexically_relative(folder).empty()) f = f.lexically_relative(folder);
      j["file"] = f.generic_string();
    } else {
      j["preset"] = l.preset;
    }
    j["rotation"] = tidy(l.rotation);
    j["background"] = l.background;
    j["blur"] = tidy(l.blur);
    j["irradiance"] = l.shIrradiance ? "sh" : "map";
    j["shadows"] = l.shadows.has_value();
    return j;
  }
  if (contains(keys, "shadows")) {
    if (!l.shadows) {
      j["shadows"] = false;
    } else {
      const ShadowSettings& s = *l.shadows;
      j["shadows"] = {{"filter", toString(s.filter)},    {"map_size", s.mapSize},
                      {"pcf_size", s.pcfSize},           {"bias", tidy(s.bias)},
                      {"slope_bias", tidy(s.slopeBias)}, {"normal_offset", tidy(s.normalOffset)},
                      {"light_size", tidy(s.lightSize)}};
    }
  }
  return j;
}

Json toJson(const Material& m) {
  Json j;
  j["model"] = shading::modelName(m.model);
  j["ambient"] = toJson(m.ambient);
  j["diffuse"] = toJson(m.diffuse);
  j["specular"] = toJson(m.specular);
  j["shininess"] = tidy(m.shininess);
  j["base_color"] = toJson(m.baseColor);
  j["metallic"] = tidy(m.metallic);
  j["roughness"] = tidy(m.roughness);
  j["reflectance"] = tidy(m.reflectance);
  j["anisotropy"] = tidy(m.anisotropy);
  j["anisotropy_rotation"] = tidy(m.anisotropyRotation);
  j["alpha_x"] = tidy(m.alphaX);
  j["alpha_y"] = tidy(m.alphaY);
  j["opacity"] = tidy(m.opacity);
  j["emissive"] = toJson(m.emissive);
  j["energy_compensation"] = m.energyCompensation;
  j["double_sided"] = m.doubleSided;
  j["specular_color"] = toJson(m.specularColor);
  j["specular_weight"] = tidy(m.specularWeight);
  if (m.clearcoat != 0.0f) {  // KHR_materials_clearcoat, written where it is on
    j["clearcoat"] = tidy(m.clearcoat);
    j["clearcoat_roughness"] = tidy(m.clearcoatRoughness);
  }
  if (m.sheenColor != glm::vec3(0.0f)) {  // KHR_materials_sheen, written where it is on
    j["sheen_color"] = toJson(m.sheenColor);
    j["sheen_roughness"] = tidy(m.sheenRoughness);
  }
  return j;
}

Json toJson(const MeshSpec& mesh, const std::filesystem::path& folder) {
  Json j;
  if (const auto* f = std::get_if<FileMeshSpec>(&mesh)) {
    std::filesystem::path p = f->file;
    if (!folder.empty() && !p.lexically_relative(folder).empty()) p = p.lexically_relative(folder);
    j["file"] = p.generic_string();
    return j;
  }
  const PrimitiveSpec& p = std::get<PrimitiveSpec>(mesh);
  j["primitive"] = p.primitive;
  for (std::string_view key : primitiveKeys(p.primitive)) {
    const std::string k(key);
    if (key == "radius") j[k] = tidy(p.radius);
    if (key == "size") j[k] = tidy(p.size);
    if (key == "height") j[k] = tidy(p.height);
    if (key == "minor_radius") j[k] = tidy(p.minorRadius);
    if (key == "stacks") j[k] = p.stacks;
    if (key == "slices") j[k] = p.slices;
    if (key == "subdivisions") j[k] = p.subdivisions;
    if (key == "sides") j[k] = p.sides;
  }
  return j;
}

Json toJson(const Object& o, const std::filesystem::path& folder) {
  Json j;
  j["name"] = o.name;
  j["mesh"] = toJson(o.mesh, folder);
  j["normals"] = toString(o.normals);
  j["crease_angle"] = tidy(o.creaseAngle);
  if (!o.material.empty()) j["material"] = o.material;
  Json t;
  t["translate"] = toJson(o.transform.translate);
  t["rotate"] = toJson(o.transform.rotate);
  const glm::vec3 s = o.transform.scale;
  t["scale"] = s.x == s.y && s.y == s.z ? Json(tidy(s.x)) : toJson(s);
  j["transform"] = t;
  return j;
}

Json toJson(const RenderSettings& r) {
  Json j;
  j["width"] = r.width;
  j["height"] = r.height;
  j["shading"] = toString(r.shading);
  j["interpolation"] = toString(r.interpolation);
  j["samples"] = r.samples;
  j["background"] = r.transparentBackground ? Json("none") : toJson(r.background);
  j["cull"] = toString(r.cull);
  j["encoding"] = toString(r.encoding);
  j["tone_map"] = toString(r.toneMap);
  j["exposure"] = tidy(r.exposure);
  return j;
}

// 2-space indented JSON like dump(2), but with arrays of numbers/strings on one line
// ("position": [0.0, 1.2, 7.0]) so that a scene reads like a hand-written one.
void writePretty(const Json& j, int indent, std::string& out) {
  const std::string pad(std::size_t(indent + 2), ' ');
  if (j.is_object() && !j.empty()) {
    out += "{\n";
    bool first = true;
    for (const auto& [key, value] : j.items()) {
      out += first ? "" : ",\n";
      first = false;
      out += pad + Json(key).dump() + ": ";
      writePretty(value, indent + 2, out);
    }
    out += "\n" + std::string(std::size_t(indent), ' ') + "}";
  } else if (j.is_array() && !j.empty()) {
    bool flat = true;
    for (const Json& e : j) flat = flat && e.is_primitive();
    out += flat ? "[" : "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (i > 0) out += flat ? ", " : ",\n";
      if (!flat) out += pad;
      writePretty(j[i], indent + 2, out);
    }
    out += flat ? "]" : "\n" + std::string(std::size_t(indent), ' ') + "]";
  } else {
    out += j.dump();
  }
}

// "scene.json:3:14: invalid JSON: syntax error while parsing ..." from nlohmann's
// "[json.exception.parse_error.101] parse error at line 3, column 14: syntax error ...".
// Its number overflow error ("... number overflow parsing '1e999'") has no position: the
// token's first occurrence in the text gives it.
std::string syntaxMessage(const std::string& file, std::string_view text, const std::string& what) {
  unsigned line = 0, column = 0;
  std::string detail = what;
  if (const auto bracket = what.find("] "); bracket != std::string::npos) detail = what.substr(bracket + 2);
  if (const auto at = what.find(" at line ");
      at != std::string::npos && std::sscanf(what.c_str() + at, " at line %u, column %u", &line, &column) == 2) {
    if (const auto colon = what.find(": ", at); colon != std::string::npos) detail = what.substr(colon + 2);
  } else if (const auto open = what.find(" parsing '"); open != std::string::npos) {
    const std::string token = what.substr(open + 10, what.find('\'', open + 10) - (open + 10));
    if (const auto pos = text.find(token); !token.empty() && pos != std::string_view::npos) {
      line = 1;
      column = 1;
      for (std::size_t i = 0; i < pos; ++i) {
        column = text[i] == '\n' ? 1 : column + 1;
        line += text[i] == '\n' ? 1 : 0;
      }
    }
  }
  const std::string location = line > 0 ? file + ":" + std::to_string(line) + ":" + std::to_string(column) : file;
  return location + ": invalid JSON: " + detail;
}

}  // namespace

Scene parseSceneText(std::string_view text, const std::filesystem::path& sourceFile) {
  const std::string file = sourceFile.empty() ? "<scene>" : sourceFile.string();
  const std::string prefix = sourceFile.empty() ? "" : file + ": ";
  DocumentBuilder document(prefix);
  if (!Json::sax_parse(text, &document, Json::input_format_t::json, /*strict=*/true, /*ignore_comments=*/true)) {
    document.throwIfRuleBroken();
    throw Error(syntaxMessage(file, text, document.syntaxError()));
  }
  Scene scene;
  scene.sourceFile = sourceFile;
  Parser(prefix, sourceFile.parent_path()).scene(document.root(), scene);
  validateScene(scene);
  return scene;
}

Scene loadSceneFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path.string() + ": is a folder, expected a scene file");
  if (const std::uintmax_t size = std::filesystem::file_size(path, ec); !ec && size > kMaxSceneFileBytes)
    throw Error(path.string() + ": is " + std::to_string(size) + " bytes; the limit for a scene file is " +
                std::to_string(kMaxSceneFileBytes >> 20) + " MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  return parseSceneText(text.str(), path);
}

std::string sceneToJsonText(const Scene& scene) {
  const std::filesystem::path folder = scene.sourceFile.parent_path();
  Json j;
  j["camera"] = toJson(scene.camera);
  j["lights"] = Json::array();
  for (const Light& l : scene.lights) j["lights"].push_back(toJson(l, folder));
  j["materials"] = Json::object();
  for (const auto& [name, m] : scene.materials) j["materials"][name] = toJson(m);
  j["objects"] = Json::array();
  for (const Object& o : scene.objects) j["objects"].push_back(toJson(o, folder));
  j["render"] = toJson(scene.render);
  std::string text;
  writePretty(j, 0, text);
  return text + "\n";
}

}  // namespace shadelab::scene
