#include <shadelab/import/obj.h>

#include <shadelab/core/error.h>
#include <shadelab/import/paths.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <system_error>

namespace shadelab::import {

namespace fs = std::filesystem;

namespace {

constexpr std::uint32_t kNone = 0xffffffffu;

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

// The next whitespace-separated token of `s`, consumed; empty at the end.
std::string_view nextToken(std::string_view& s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  std::size_t n = 0;
  while (n < s.size() && !isSpace(s[n])) ++n;
  std::string_view token = s.substr(0, n);
  s.remove_prefix(n);
  return token;
}

// Splits text into logical lines: '\n' ends a line, a trailing '\' joins the next one, and
// each line remembers the number of its first physical line.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : m_text(text) {}
  bool next(std::string& line, int& number) {
    if (m_pos >= m_text.size()) return false;
    line.clear();
    number = m_line + 1;
    while (m_pos < m_text.size()) {
      std::size_t end = m_text.find('\n', m_pos);
      if (end == std::string_view::npos) end = m_text.size();
      std::string_view physical = m_text.substr(m_pos, end - m_pos);
      m_pos = end + 1;
      ++m_line;
      if (!physical.empty() && physical.back() == '\r') physical.remove_suffix(1);
      if (!physical.empty() && physical.back() == '\\') {
        physical.remove_suffix(1);
        line.append(physical);
        line += ' ';
        continue;
      }
      line.append(physical);
      break;
    }
    return true;
  }

 private:
  std::string_view m_text;
  std::size_t m_pos = 0;
  int m_line = 0;
};

// The text after a UTF-8 byte order mark; refuses UTF-16 and UTF-32 text.
std::string_view skipBom(std::string_view text, const std::string& file) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") return text.substr(3);
  if (text.size() >= 2 && (text.substr(0, 2) == "\xFE\xFF" || text.substr(0, 2) == "\xFF\xFE"))
    throw Error(file + ": UTF-16 text is not supported; save the file as UTF-8");
  return text;
}

// The base class of both parsers: line-numbered errors, warnings once per kind, and number
// parsing.
class TextParser {
 public:
  // Warnings go to `warnings` (the model being read; only stored here, as the OBJ parser's
  // own member is constructed after its base).
  TextParser(std::string file, ImportedModel& warnings) : m_file(std::move(file)), m_warnings(warnings) {}

 protected:
  [[noreturn]] void fail(const std::string& message) const {
    throw Error(m_file + ":" + std::to_string(m_line) + ": " + message);
  }
  std::string at() const { return m_file + ":" + std::to_string(m_line); }

  // A finite float; `what` names it in the message.
  float parseFloat(std::string_view token, const char* what) const {
    if (token.empty()) fail(std::string("expected ") + what + ", got the end of the line");
    std::string_view t = token;
    if (t.front() == '+') t.remove_prefix(1);
    float v = 0.0f;
    const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec == std::errc::result_out_of_range)
      fail(std::string(what) + " '" + std::string(token) + "' is out of the float range");
    if (ec != std::errc() || ptr != t.data() + t.size())
      fail(std::string("expected ") + what + " (a number), got '" + std::string(token) + "'");
    if (!std::isfinite(v)) fail(std::string(what) + " is '" + std::string(token) + "'; expected a finite number");
    return v;
  }

  // Adds `message` to the model's warnings the first time `key` comes up in this file.
  void warnOnce(const std::string& key, const std::string& message) {
    if (m_warned.insert(key).second) addWarning(m_warnings, message);
  }

  std::string m_file;
  int m_line = 0;

 private:
  ImportedModel& m_warnings;
  std::set<std::string> m_warned;
};

// ---- MTL -----------------------------------------------------------------------------------

struct MtlValues {
  glm::vec3 ka{0.0f}, kd{0.8f}, ks{0.0f}, ke{0.0f};
  float ns = 1.0f;
  float d = 1.0f;
  bool hasD = false;
  int illum = 2;
};

scene::Material toMaterial(const MtlValues& v) {
  scene::Material m;
  // illum 0: colour without ambient; 1: diffuse with ambient; 2 and up: Blinn's highlight
  // (MTL spec, "illum"); the reflective/refractive modes 3-10 keep only that.
  m.model = v.illum >= 2 ? shading::MODEL_BLINN_PHONG : shading::MODEL_LAMBERT;
  m.ambient = v.illum == 0 ? glm::vec3(0.0f) : v.ka;
  m.diffuse = v.kd;
  m.specular = v.illum >= 2 ? v.ks : glm::vec3(0.0f);
  m.shininess = v.ns;
  m.baseColor = v.kd;
  m.metallic = 0.0f;
  m.roughness = roughnessFromShininess(v.ns);
  m.opacity = v.d;
  m.emissive = v.ke;
  return m;
}

class MtlParser : TextParser {
 public:
  MtlParser(const fs::path& file, const fs::path& root, ImportedModel& model, Budget& budget)
      : TextParser(file.string(), model),
        m_fileFolder(file.parent_path()),
        m_root(root),
        m_model(model),
        m_budget(budget) {}

  void parse(std::string_view text) {
    LineReader reader(skipBom(text, m_file));
    std::string line;
    while (reader.next(line, m_line)) {
      if (line.find('\0') != std::string::npos) fail("NUL byte; not a text MTL file");
      statement(line);
    }
    flush();
  }

 private:
  glm::vec3 color(std::string_view rest, const char* key) {
    const std::string_view first = nextToken(rest);
    if (first == "spectral" || first == "xyz") {
      warnOnce(std::string(key) + " " + std::string(first),
               std::string(key) + " " + std::string(first) + " colours are not supported; using the default");
      return glm::vec3(-1.0f);
    }
    glm::vec3 c;
    c.x = parseFloat(first, key);
    const std::string_view g = nextToken(rest);
    if (g.empty()) return glm::vec3(std::max(c.x, 0.0f));  // one value: grey
    c.y = parseFloat(g, key);
    c.z = parseFloat(nextToken(rest), key);
    if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f) {
      warnOnce(std::string(key) + "<0", at() + ": negative " + key + " components clamped to 0");
      c = glm::max(c, glm::vec3(0.0f));
    }
    return c;
  }

  void statement(std::string_view line) {
    std::string_view rest = line;
    const std::string_view key = nextToken(rest);
    if (key.empty() || key.front() == '#') return;
    if (key == "newmtl") {
      flush();
      const std::string_view name = trim(rest);
      if (name.empty()) warnOnce("newmtl-empty", at() + ": newmtl without a name; 'usemtl' without a name selects it");
      m_current.emplace();
      m_currentName = std::string(name);
      m_currentLine = m_line;
      m_values = MtlValues{};
      m_texture.reset();
      return;
    }
    if (!m_current) {
      warnOnce("before-newmtl", at() + ": statements before the first newmtl are ignored");
      return;
    }
    if (key == "Ka" || key == "Kd" || key == "Ks" || key == "Ke") {
      const glm::vec3 c = color(rest, std::string(key).c_str());
      if (c.x < 0.0f) return;
      (key == "Ka" ? m_values.ka : key == "Kd" ? m_values.kd : key == "Ks" ? m_values.ks : m_values.ke) = c;
    } else if (key == "Ns") {
      const float ns = parseFloat(nextToken(rest), "Ns");
      if (ns < 0.0f) fail("Ns is " + std::to_string(ns) + "; expected a shininess >= 0");
      m_values.ns = ns;
    } else if (key == "d" || key == "Tr") {
      std::string_view t = nextToken(rest);
      if (t == "-halo") t = nextToken(rest);
      float v = parseFloat(t, key == "d" ? "d" : "Tr");
      if (v < 0.0f || v > 1.0f) {
        warnOnce("d-range", at() + ": " + std::string(key) + " outside [0, 1] clamped");
        v = std::clamp(v, 0.0f, 1.0f);
      }
      if (key == "d") {
        m_values.d = v;
        m_values.hasD = true;
      } else if (!m_values.hasD) {
        m_values.d = 1.0f - v;  // Tr is transparency, 1 - d; d wins when both are given
      }
    } else if (key == "illum") {
      const float v = parseFloat(nextToken(rest), "illum");
      if (v < 0.0f || v > 10.0f || v != std::floor(v)) fail("illum must be an integer in [0, 10]");
      m_values.illum = int(v);
      if (m_values.illum > 2)
        warnOnce("illum>2", at() + ": illum " + std::to_string(m_values.illum) +
                                " (reflection/refraction) is rendered as illum 2 (blinn-phong)");
    } else if (key == "map_Kd") {
      m_texture = textureRef(rest);
    } else {
      warnOnce("key:" + std::string(key), at() + ": MTL statement '" + std::string(key) + "' is ignored");
    }
  }

  // map_Kd [-options] file: -o and -s become the texture transform, -clamp on the wrap mode;
  // other options are skipped with their arguments.
  std::optional<TextureRef> textureRef(std::string_view rest) {
    TextureRef ref;
    ref.colorSpace = ColorSpace::Srgb;
    static const std::map<std::string_view, int> kArgs = {
        {"-blendu", 1},  {"-blendv", 1}, {"-bm", 1},     {"-boost", 1}, {"-cc", 1},        {"-clamp", 1},
        {"-imfchan", 1}, {"-mm", 2},     {"-texres", 1}, {"-type", 1},  {"-colorspace", 1}};
    while (true) {
      std::string_view probe = rest;
      const std::string_view option = nextToken(probe);
      if (option.empty() || option.front() != '-') break;
      rest = probe;
      if (option == "-o" || option == "-s" || option == "-t") {
        // 1 to 3 numbers follow.
        float v[3] = {option == "-s" ? 1.0f : 0.0f, option == "-s" ? 1.0f : 0.0f, 0.0f};
        for (int i = 0; i < 3; ++i) {
          std::string_view peek = rest;
          const std::string_view t = nextToken(peek);
          float x = 0.0f;
          if (t.empty() || std::from_chars(t.data(), t.data() + t.size(), x).ptr != t.data() + t.size()) {
            if (i == 0) fail("map_Kd " + std::string(option) + " needs a number");
            break;
          }
          v[i] = parseFloat(t, "texture option");
          rest = peek;
        }
        if (option == "-o") ref.transform.offset = {v[0], v[1]};
        if (option == "-s") ref.transform.scale = {v[0], v[1]};
        continue;
      }
      const auto it = kArgs.find(option);
      if (it == kArgs.end()) {
        // Its argument count is unknown, so the file name cannot be found reliably.
        addWarning(m_model, at() + ": unknown map_Kd option '" + std::string(option) + "'; the texture is dropped");
        return std::nullopt;
      }
      for (int i = 0; i < it->second; ++i) {
        const std::string_view arg = nextToken(rest);
        if (arg.empty()) fail("map_Kd " + std::string(option) + " needs an argument");
        if (option == "-clamp") ref.wrapS = ref.wrapT = arg == "on" ? Wrap::ClampToEdge : Wrap::Repeat;
      }
    }
    std::string name(trim(rest));
    if (name.empty()) fail("map_Kd needs a file name");
    // Exporters on Windows write '\' separators.
    std::replace(name.begin(), name.end(), '\\', '/');
    const fs::path folderFromRoot = m_fileFolder.lexically_relative(m_root);
    const std::string ref2 =
        (folderFromRoot.empty() || folderFromRoot == "." ? fs::path(name) : folderFromRoot / name).generic_string();
    const fs::path path = resolveInside(m_root, ref2, at() + ": map_Kd");
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      addWarning(m_model, at() + ": texture '" + name + "' not found; material '" + m_currentName +
                              "' renders with its flat colour Kd");
      return std::nullopt;
    }
    ref.image = imageFor(path, name);
    return ref;
  }

  int imageFor(const fs::path& path, const std::string& name) {
    for (std::size_t i = 0; i < m_model.images.size(); ++i)
      if (m_model.images[i].file == path) return int(i);
    ImageSource image;
    image.name = name;
    image.file = path;
    m_model.images.push_back(std::move(image));
    return int(m_model.images.size() - 1);
  }

  void flush() {
    if (!m_current) return;
    for (const ImportedMaterial& m : m_model.materials)
      if (m.name == m_currentName) {
        addWarning(m_model, m_file + ":" + std::to_string(m_currentLine) + ": material '" + m_currentName +
                                "' defined again; the first definition is used");
        m_current.reset();
        return;
      }
    m_budget.chargeBytes(sizeof(ImportedMaterial), at() + ": newmtl");
    ImportedMaterial& m = *m_current;
    m.name = m_currentName;
    m.material = toMaterial(m_values);
    m.baseColorTexture = m_texture;
    if (m_values.d < 1.0f) m.alphaMode = AlphaMode::Blend;
    m_model.materials.push_back(std::move(m));
    m_current.reset();
  }

  fs::path m_fileFolder;
  fs::path m_root;
  ImportedModel& m_model;
  Budget& m_budget;
  std::optional<ImportedMaterial> m_current;
  std::string m_currentName;
  int m_currentLine = 0;
  MtlValues m_values;
  std::optional<TextureRef> m_texture;
};

// ---- OBJ -----------------------------------------------------------------------------------

struct CornerKey {
  std::uint32_t v, t, n;
  bool operator==(const CornerKey&) const = default;
};

std::uint64_t hashKey(const CornerKey& k) {
  // splitmix64's finalizer over the packed key (Steele et al. 2014).
  std::uint64_t x =
      (std::uint64_t(k.v) << 32) ^ (std::uint64_t(k.t) << 16) ^ std::uint64_t(k.n) ^ (std::uint64_t(k.n) << 48);
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

// One output mesh (a group x material) and the map from OBJ corners to its vertices: an
// open-addressing table (linear probing, load <= 1/2) of vertex indices keyed by `keys`.
struct MeshBuilder {
  ImportedMesh mesh;
  std::vector<CornerKey> keys;
  std::vector<std::uint32_t> slots;
  std::size_t cornersWithoutUv = 0;
  std::size_t cornersWithoutNormal = 0;
  bool badNormal = false;

  std::uint32_t find(const CornerKey& k, bool& isNew) {
    if (keys.size() * 2 >= slots.size()) grow();
    const std::size_t mask = slots.size() - 1;
    std::size_t i = std::size_t(hashKey(k)) & mask;
    while (slots[i] != kNone) {
      if (keys[slots[i]] == k) {
        isNew = false;
        return slots[i];
      }
      i = (i + 1) & mask;
    }
    isNew = true;
    slots[i] = std::uint32_t(keys.size());
    keys.push_back(k);
    return slots[i];
  }

  void grow() {
    std::vector<std::uint32_t> old(std::max<std::size_t>(64, slots.size() * 2), kNone);
    old.swap(slots);
    const std::size_t mask = slots.size() - 1;
    for (std::uint32_t idx = 0; idx < keys.size(); ++idx) {
      std::size_t i = std::size_t(hashKey(keys[idx])) & mask;
      while (slots[i] != kNone) i = (i + 1) & mask;
      slots[i] = idx;
    }
  }
};

class ObjParser : TextParser {
 public:
  ObjParser(const fs::path& file, const ImportOptions& options)
      : TextParser(file.string(), m_model),
        m_options(options),
        m_root(file.parent_path()),
        m_budget(options.limits, file.string()) {}

  ImportedModel parse(std::string_view text) {
    m_budget.chargeBytes(text.size(), "the OBJ text");
    LineReader reader(skipBom(text, m_file));
    std::string line;
    while (reader.next(line, m_line)) {
      if (line.find('\0') != std::string::npos) fail("NUL byte; not a text OBJ file");
      statement(line);
    }
    finish();
    return std::move(m_model);
  }

 private:
  void statement(std::string_view line) {
    std::string_view rest = line;
    const std::string_view key = nextToken(rest);
    if (key.empty() || key.front() == '#') return;
    if (key == "v") {
      glm::vec3 p;
      p.x = parseFloat(nextToken(rest), "x");
      p.y = parseFloat(nextToken(rest), "y");
      p.z = parseFloat(nextToken(rest), "z");
      checkCount(m_positions.size(), "vertices");
      m_budget.chargeBytes(sizeof(glm::vec3), "v");
      m_positions.push_back(p);
    } else if (key == "vt") {
      glm::vec2 t;
      t.x = parseFloat(nextToken(rest), "u");
      const std::string_view v = nextToken(rest);
      // OBJ's v runs up the image, shadelab's (glTF's) down from the top row.
      t.y = 1.0f - (v.empty() ? 0.0f : parseFloat(v, "v"));
      checkCount(m_uvs.size(), "texture coordinates");
      m_budget.chargeBytes(sizeof(glm::vec2), "vt");
      m_uvs.push_back(t);
    } else if (key == "vn") {
      glm::vec3 n;
      n.x = parseFloat(nextToken(rest), "x");
      n.y = parseFloat(nextToken(rest), "y");
      n.z = parseFloat(nextToken(rest), "z");
      checkCount(m_normals.size(), "normals");
      m_budget.chargeBytes(sizeof(glm::vec3), "vn");
      m_normals.push_back(n);
    } else if (key == "f") {
      face(rest);
    } else if (key == "g" || key == "o") {
      const std::string_view name = trim(rest);
      m_group = name.empty() ? "default" : std::string(name);
      m_builder = nullptr;
    } else if (key == "usemtl") {
      const std::string name(trim(rest));
      m_material = -1;
      for (std::size_t i = 0; i < m_model.materials.size(); ++i)
        if (m_model.materials[i].name == name) m_material = int(i);
      if (m_material < 0)
        warnOnce("usemtl:" + name,
                 at() + ": material '" + name + "' is not defined in any mtllib; the default material is used");
      m_builder = nullptr;
    } else if (key == "mtllib") {
      mtllib(rest);
    } else if (key == "l" || key == "p") {
      warnOnce("lines", at() + ": points and lines are not drawn; ignored");
    } else if (key == "s") {
      // Smoothing groups: normals come from the crease angle instead.
    } else {
      warnOnce("key:" + std::string(key), at() + ": OBJ statement '" + std::string(key) + "' is ignored");
    }
  }

  void checkCount(std::size_t n, const char* what) {
    if (n >= std::size_t(kNone) - 1) fail(std::string("more than 2^32 - 2 ") + what);
  }

  // One index of a corner: 1-based, or negative counting back from the last one defined.
  std::uint32_t index(std::string_view token, std::size_t count, const char* what) {
    long long i = 0;
    const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), i);
    if (ec != std::errc() || ptr != token.data() + token.size())
      fail(std::string("expected a ") + what + " index, got '" + std::string(token) + "'");
    if (i == 0) fail(std::string(what) + " index 0; OBJ indices start at 1");
    const long long resolved = i > 0 ? i - 1 : (long long)count + i;
    if (resolved < 0 || resolved >= (long long)count)
      fail(std::string(what) + " index " + std::string(token) + " is out of range (" + std::to_string(count) +
           " defined so far)");
    return std::uint32_t(resolved);
  }

  void face(std::string_view rest) {
    m_corners.clear();
    while (true) {
      const std::string_view token = nextToken(rest);
      if (token.empty()) break;
      CornerKey k{kNone, kNone, kNone};
      const std::size_t s1 = token.find('/');
      k.v = index(token.substr(0, s1), m_positions.size(), "vertex");
      if (s1 != std::string_view::npos) {
        const std::string_view after = token.substr(s1 + 1);
        const std::size_t s2 = after.find('/');
        const std::string_view t = after.substr(0, s2);
        if (!t.empty()) k.t = index(t, m_uvs.size(), "texture coordinate");
        if (s2 != std::string_view::npos) {
          const std::string_view n = after.substr(s2 + 1);
          if (n.empty() || n.find('/') != std::string_view::npos)
            fail("malformed face corner '" + std::string(token) + "' (expected v, v/vt, v//vn or v/vt/vn)");
          k.n = index(n, m_normals.size(), "normal");
        }
      }
      m_corners.push_back(k);
    }
    if (m_corners.size() < 3) fail("a face needs at least 3 vertices, got " + std::to_string(m_corners.size()));
    const std::size_t triangles = m_corners.size() - 2;
    m_budget.chargeTriangles(triangles, "f");
    m_budget.chargeBytes(triangles * 3 * sizeof(std::uint32_t), "f");
    MeshBuilder& b = builder();
    std::uint32_t first = 0, previous = 0;
    for (std::size_t i = 0; i < m_corners.size(); ++i) {
      const std::uint32_t v = vertex(b, m_corners[i]);
      if (i == 0) first = v;
      if (i >= 2) {
        b.mesh.mesh.indices.push_back(first);
        b.mesh.mesh.indices.push_back(previous);
        b.mesh.mesh.indices.push_back(v);
      }
      previous = v;
    }
  }

  std::uint32_t vertex(MeshBuilder& b, const CornerKey& k) {
    bool isNew = false;
    const std::uint32_t v = b.find(k, isNew);
    if (!isNew) return v;
    // The vertex's arrays, its generated normal and tangent, and the table's key and slots.
    m_budget.chargeBytes(
        sizeof(glm::vec3) * 2 + sizeof(glm::vec2) + sizeof(glm::vec4) + sizeof(CornerKey) + 2 * sizeof(std::uint32_t),
        "f");
    geometry::Mesh& mesh = b.mesh.mesh;
    if (mesh.positions.size() >= std::size_t(kNone) - 1) fail("a mesh with more than 2^32 - 2 vertices");
    mesh.positions.push_back(m_positions[k.v]);
    mesh.uvs.push_back(k.t == kNone ? glm::vec2(0.0f) : m_uvs[k.t]);
    if (k.t == kNone) ++b.cornersWithoutUv;
    glm::vec3 n(0.0f, 1.0f, 0.0f);
    if (k.n == kNone) {
      ++b.cornersWithoutNormal;
    } else {
      const float len = glm::length(m_normals[k.n]);
      if (len > 0.0f && std::isfinite(len)) n = m_normals[k.n] / len;
      else b.badNormal = true;
    }
    mesh.normals.push_back(n);
    return v;
  }

  MeshBuilder& builder() {
    if (m_builder) return *m_builder;
    const auto key = std::make_pair(m_group, m_material);
    auto it = m_index.find(key);
    if (it == m_index.end()) {
      it = m_index.emplace(key, m_builders.size()).first;
      m_builders.emplace_back();
      MeshBuilder& b = m_builders.back();
      b.mesh.name = m_group;
      b.mesh.material = m_material;
    }
    m_builder = &m_builders[it->second];
    return *m_builder;
  }

  // mtllib a.mtl [b.mtl ...]: names are tried whole first (a name with spaces), then split.
  void mtllib(std::string_view rest) {
    const std::string whole(trim(rest));
    if (whole.empty()) fail("mtllib needs a file name");
    std::vector<std::string> names;
    std::error_code ec;
    std::string wholeRef = whole;
    std::replace(wholeRef.begin(), wholeRef.end(), '\\', '/');
    if (fs::is_regular_file(resolveInside(m_root, wholeRef, at() + ": mtllib"), ec)) {
      names.push_back(wholeRef);
    } else {
      while (true) {
        std::string name(nextToken(rest));
        if (name.empty()) break;
        std::replace(name.begin(), name.end(), '\\', '/');
        names.push_back(name);
      }
    }
    for (const std::string& name : names) {
      const fs::path path = resolveInside(m_root, name, at() + ": mtllib");
      if (!fs::is_regular_file(path, ec)) {
        addWarning(m_model, at() + ": material library '" + name +
                                "' not found; its materials render with the default material");
        continue;
      }
      if (!m_loadedLibraries.insert(path.string()).second) continue;
      const std::string text = readFileLimited(path, m_budget.limits().maxBytes);
      m_budget.chargeBytes(text.size(), "mtllib '" + name + "'");
      MtlParser(path, m_root, m_model, m_budget).parse(text);
    }
  }

  void finish() {
    // The file's arrays are copied into the meshes by now; freed before normals are made.
    m_positions = {};
    m_normals = {};
    m_uvs = {};
    std::map<std::string, std::size_t> meshesPerGroup;
    for (const auto& entry : m_index) ++meshesPerGroup[entry.first.first];
    for (MeshBuilder& b : m_builders) {
      ImportedMesh& out = b.mesh;
      if (out.mesh.indices.empty()) continue;
      const std::size_t vertices = out.mesh.positions.size();
      if (b.cornersWithoutUv == vertices) {
        out.mesh.uvs.clear();
      } else if (b.cornersWithoutUv > 0) {
        warnOnce("uv:" + out.name, m_file + ": mesh '" + out.name +
                                       "' has texture coordinates on only some corners; the rest get (0, 0)");
      }
      out.hadNormals = b.cornersWithoutNormal == 0 && !b.badNormal;
      if (!out.hadNormals) {
        if (b.cornersWithoutNormal < vertices)
          warnOnce("n:" + out.name, m_file + ": mesh '" + out.name + "' has " +
                                        (b.badNormal ? "zero-length normals" : "normals on only some corners") +
                                        "; all its normals are generated");
        out.mesh.normals.clear();
      }
      out.hadTangents = false;
      // The lookup table is only needed while parsing.
      b.keys = {};
      b.slots = {};
      if (meshesPerGroup[out.name] > 1)
        out.name.append("/").append(out.material >= 0 ? m_model.materials[std::size_t(out.material)].name
                                                      : std::string("default"));
      completeMesh(out, m_options, false, false, m_budget);
      m_model.meshes.push_back(std::move(out));
    }
    m_builders.clear();
    finishModel(m_model, m_file);
  }

  ImportOptions m_options;
  fs::path m_root;
  Budget m_budget;
  ImportedModel m_model;
  std::vector<glm::vec3> m_positions, m_normals;
  std::vector<glm::vec2> m_uvs;
  std::vector<CornerKey> m_corners;
  std::vector<MeshBuilder> m_builders;  // std::vector: m_builder is re-fetched after growth
  std::map<std::pair<std::string, int>, std::size_t> m_index;
  MeshBuilder* m_builder = nullptr;
  std::string m_group = "default";
  int m_material = -1;
  std::set<std::string> m_loadedLibraries;
};

}  // namespace

ImportedModel parseObj(std::string_view text, const fs::path& file, const ImportOptions& options) {
  return ObjParser(file, options).parse(text);
}

void parseMtl(std::string_view text, const fs::path& file, const fs::path& modelFolder, ImportedModel& model,
              Budget& budget) {
  MtlParser(file, modelFolder, model, budget).parse(text);
}

}  // namespace shadelab::import
