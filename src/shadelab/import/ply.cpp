#include <shadelab/import/ply.h>

#include <shadelab/core/error.h>
#include <shadelab/import/budget.h>
#include <shadelab/import/polygon_mesh.h>
#include <shadelab/import/text_tokens.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <set>

namespace shadelab::import {

namespace {

enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<Type> parseType(std::string_view s) {
  if (s == "char" || s == "int8") return Type::Int8;
  if (s == "uchar" || s == "uint8") return Type::UInt8;
  if (s == "short" || s == "int16") return Type::Int16;
  if (s == "ushort" || s == "uint16") return Type::UInt16;
  if (s == "int" || s == "int32") return Type::Int32;
  if (s == "uint" || s == "uint32") return Type::UInt32;
  if (s == "float" || s == "float32") return Type::Float32;
  if (s == "double" || s == "float64") return Type::Float64;
  return std::nullopt;
}

std::size_t sizeOf(Type t) {
  switch (t) {
    case Type::Int8:
    case Type::UInt8: return 1;
    case Type::Int16:
    case Type::UInt16: return 2;
    case Type::Float64: return 8;
    default: return 4;
  }
}

bool isInteger(Type t) { return t != Type::Float32 && t != Type::Float64; }

std::pair<std::int64_t, std::int64_t> rangeOf(Type t) {
  switch (t) {
    case Type::Int8: return {-128, 127};
    case Type::UInt8: return {0, 255};
    case Type::Int16: return {-32768, 32767};
    case Type::UInt16: return {0, 65535};
    case Type::Int32: return {std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()};
    default: return {0, std::numeric_limits<std::uint32_t>::max()};
  }
}

// A colour property's value in [0, 1]: integers as fractions of their type's largest value
// (uchar 255 is 1, the common case), floats as they are, clamped.
float colourComponent(Type type, double x) {
  double scale = 1.0;
  switch (type) {
    case Type::Int8: scale = 127.0; break;
    case Type::UInt8: scale = 255.0; break;
    case Type::Int16: scale = 32767.0; break;
    case Type::UInt16: scale = 65535.0; break;
    case Type::Int32: scale = 2147483647.0; break;
    case Type::UInt32: scale = 4294967295.0; break;
    case Type::Float32:
    case Type::Float64: break;
  }
  return float(std::clamp(x / scale, 0.0, 1.0));
}

struct Property {
  std::string name;
  Type type = Type::Float32;
  bool list = false;
  Type countType = Type::UInt8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
  int line = 0;
};

enum class Format { Ascii, LittleEndian, BigEndian };

class PlyParser {
 public:
  PlyParser(std::string_view data, const std::filesystem::path& file, const ImportOptions& options)
      : m_data(data),
        m_file(file.string()),
        m_options(options),
        m_budget(options.limits, file.string()),
        m_tokens(data, file.string()) {}

  ImportedModel parse() {
    readHeader();
    ImportedMesh mesh;
    mesh.name = std::filesystem::path(m_file).stem().string();
    for (const Element& e : m_elements) {
      if (e.name == "vertex") readVertices(e, mesh);
      else if (e.name == "face") readFaces(e);
      else {
        addWarning(m_model, m_file + ": element '" + e.name + "' (" + std::to_string(e.count) + ") is ignored");
        // An element without properties holds no data, however many instances it declares.
        checkCount(e);
        if (!e.properties.empty())
          for (std::uint64_t i = 0; i < e.count; ++i) skipInstance(e, i);
      }
    }
    if (m_format == Format::Ascii && !m_tokens.atEnd()) {
      m_tokens.next();
      addWarning(m_model, m_tokens.at() + ": data after the last element is ignored");
    }
    // Faces last: an element order with faces first is legal.
    const std::size_t vertices = mesh.mesh.positions.size();
    std::size_t at = 0;
    for (std::size_t f = 0; f < m_faceSizes.size(); ++f) {
      const std::span<const std::uint32_t> corners(m_corners.data() + at, m_faceSizes[f]);
      at += m_faceSizes[f];
      for (std::uint32_t c : corners)
        if (c >= vertices)
          throw Error(m_file + ": face " + std::to_string(f) + ": vertex index " + std::to_string(c) +
                      " is out of range (" + std::to_string(vertices) + " vertices)");
      appendFan(mesh.mesh.indices, corners, m_budget, "face " + std::to_string(f));
    }
    normalizeFileNormals(mesh, m_model, m_file + ": the vertex normals");
    return finishPolygonModel(std::move(m_model), std::move(mesh), m_options, m_budget, m_file);
  }

 private:
  // ---- header -------------------------------------------------------------------------

  void readHeader() {
    m_budget.chargeBytes(m_data.size(), "the file");
    if (m_tokens.next() != "ply") throw Error(m_file + ": not a PLY file (it must start with 'ply')");
    bool haveFormat = false;
    while (true) {
      const std::string_view word = m_tokens.expect("a header line, or end_header");
      if (word == "end_header") break;
      if (word == "comment" || word == "obj_info") {
        m_tokens.restOfLine();
      } else if (word == "format") {
        const std::string_view f = m_tokens.expect("a format");
        if (f == "ascii") m_format = Format::Ascii;
        else if (f == "binary_little_endian") m_format = Format::LittleEndian;
        else if (f == "binary_big_endian") m_format = Format::BigEndian;
        else m_tokens.fail("format '" + std::string(f) + "' is not ascii, binary_little_endian or binary_big_endian");
        const std::string_view version = m_tokens.expect("the format's version");
        if (version != "1.0") m_tokens.fail("format version '" + std::string(version) + "'; only 1.0 is supported");
        haveFormat = true;
      } else if (word == "element") {
        Element e;
        e.line = m_tokens.line();
        e.name = std::string(m_tokens.expect("an element name"));
        e.count = m_tokens.count("the element count", std::uint64_t(1) << 53);
        for (const Element& o : m_elements)
          if (o.name == e.name) m_tokens.fail("element '" + e.name + "' is declared twice");
        m_elements.push_back(std::move(e));
      } else if (word == "property") {
        if (m_elements.empty()) m_tokens.fail("a property before any element");
        Property p;
        std::string_view t = m_tokens.expect("a property type");
        if (t == "list") {
          p.list = true;
          const std::string_view c = m_tokens.expect("the list's count type");
          const auto ct = parseType(c);
          if (!ct || !isInteger(*ct)) m_tokens.fail("list count type '" + std::string(c) + "' is not an integer type");
          p.countType = *ct;
          t = m_tokens.expect("the list's item type");
        }
        const auto type = parseType(t);
        if (!type)
          m_tokens.fail("unknown property type '" + std::string(t) +
                        "' (expected char, uchar, short, ushort, int, uint, float, double or int8 ... float64)");
        p.type = *type;
        p.name = std::string(m_tokens.expect("a property name"));
        m_elements.back().properties.push_back(std::move(p));
      } else {
        m_tokens.fail("unknown header keyword '" + std::string(word.substr(0, 40)) + "'");
      }
      if (!m_tokens.nextIsOnANewLine())
        m_tokens.fail("unexpected '" + std::string(m_tokens.peek().substr(0, 40)) + "' at the end of the line");
    }
    if (!haveFormat) m_tokens.fail("the header has no format line");
    m_binaryAt = m_tokens.offsetAfterLine();
  }

  // ---- reading values -----------------------------------------------------------------

  [[noreturn]] void fail(const std::string& where, const std::string& message) const {
    if (m_format == Format::Ascii) m_tokens.fail(where + ": " + message);
    throw Error(m_file + ": " + where + ": " + message);
  }

  // The bytes or characters left, for refusing counts the data cannot hold before allocating.
  std::size_t remaining() const { return m_format == Format::Ascii ? m_data.size() : m_data.size() - m_binaryAt; }

  double value(Type type, const std::string& where) {
    if (m_format == Format::Ascii) {
      if (isInteger(type)) {
        const auto [lo, hi] = rangeOf(type);
        return double(m_tokens.integer(where.c_str(), lo, hi));
      }
      return type == Type::Float32 ? double(m_tokens.floatNumber(where.c_str())) : m_tokens.number(where.c_str());
    }
    const std::size_t n = sizeOf(type);
    if (m_data.size() - m_binaryAt < n) throw Error(m_file + ": " + where + ": the file ends (truncated binary data)");
    unsigned char b[8];
    std::memcpy(b, m_data.data() + m_binaryAt, n);
    m_binaryAt += n;
    if ((m_format == Format::BigEndian) == (std::endian::native == std::endian::little))
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    switch (type) {
      case Type::Int8: {
        std::int8_t v;
        std::memcpy(&v, b, 1);
        return v;
      }
      case Type::UInt8: return b[0];
      case Type::Int16: {
        std::int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case Type::UInt16: {
        std::uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case Type::Int32: {
        std::int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case Type::UInt32: {
        std::uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case Type::Float32: {
        float v;
        std::memcpy(&v, b, 4);
        if (!std::isfinite(v)) throw Error(m_file + ": " + where + ": not a finite number");
        return v;
      }
      case Type::Float64: {
        double v;
        std::memcpy(&v, b, 8);
        if (!std::isfinite(v)) throw Error(m_file + ": " + where + ": not a finite number");
        return v;
      }
    }
    return 0.0;
  }

  std::uint64_t listCount(const Property& p, const std::string& where) {
    const double n = value(p.countType, where + " count");
    if (n < 0.0) fail(where, "the list has " + std::to_string(std::int64_t(n)) + " entries");
    // Each entry takes at least one byte (binary) or two characters (ASCII).
    if (n * double(m_format == Format::Ascii ? 2 : sizeOf(p.type)) > double(remaining()) + 2.0)
      fail(where, "a list of " + std::to_string(std::uint64_t(n)) + " entries is longer than the rest of the file");
    return std::uint64_t(n);
  }

  // Refuses an element count the rest of the file cannot hold (before anything is allocated
  // for it): each instance takes at least one value.
  void checkCount(const Element& e) const {
    std::size_t minimum = 0;
    for (const Property& p : e.properties)
      minimum += m_format == Format::Ascii ? 2 : p.list ? sizeOf(p.countType) : sizeOf(p.type);
    if (minimum > 0 && double(e.count) * double(minimum) > double(remaining()) + 2.0)
      throw Error(m_file + ":" + std::to_string(e.line) + ": element '" + e.name + "' declares " +
                  std::to_string(e.count) + " instances of at least " + std::to_string(minimum) +
                  " bytes, more than the file holds");
  }

  void skipInstance(const Element& e, std::uint64_t i) {
    for (const Property& p : e.properties) {
      const std::string where = e.name + " " + std::to_string(i) + " " + p.name;
      const std::uint64_t n = p.list ? listCount(p, where) : 1;
      for (std::uint64_t k = 0; k < n; ++k) value(p.type, where);
    }
  }

  // ---- vertices and faces -------------------------------------------------------------

  void readVertices(const Element& e, ImportedMesh& mesh) {
    checkCount(e);
    // Which property feeds which attribute: 0-2 position, 3-5 normal, 6-7 uv, 8-11 colour
    // (RGBA), -1 none.
    static const std::pair<const char*, int> kNames[] = {
        {"x", 0},         {"y", 1},         {"z", 2},   {"nx", 3},    {"ny", 4},        {"nz", 5},
        {"u", 6},         {"v", 7},         {"s", 6},   {"t", 7},     {"texture_u", 6}, {"texture_v", 7},
        {"texture_s", 6}, {"texture_t", 7}, {"red", 8}, {"green", 9}, {"blue", 10},     {"alpha", 11},
        {"r", 8},         {"g", 9},         {"b", 10},  {"a", 11}};
    std::vector<int> slot(e.properties.size(), -1);
    int have = 0;
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const Property& p = e.properties[i];
      for (const auto& [name, s] : kNames)
        if (p.name == name && !p.list && !(have & (1 << s))) {
          slot[i] = s;
          have |= 1 << s;
        }
      if (slot[i] < 0) addWarning(m_model, m_file + ": vertex property '" + p.name + "' is ignored");
    }
    if ((have & 7) != 7)
      throw Error(m_file + ":" + std::to_string(e.line) + ": element vertex needs properties x, y and z");
    const bool normals = (have & 0x38) == 0x38, uvs = (have & 0xC0) == 0xC0, colors = (have & 0x700) == 0x700;
    if ((have & 0x38) && !normals) addWarning(m_model, m_file + ": vertex normals need nx, ny and nz; ignored");
    if ((have & 0xF00) && !colors) addWarning(m_model, m_file + ": vertex colours need red, green and blue; ignored");
    if ((have & 0xC0) && !uvs) addWarning(m_model, m_file + ": texture coordinates need both u and v; ignored");
    if (e.count >= 0xffffffffull) throw Error(m_file + ": more than 2^32 - 2 vertices");
    m_budget.chargeBytes(e.count * (sizeof(glm::vec3) * (normals ? 2 : 1) + (uvs ? sizeof(glm::vec2) : 0) +
                                    (colors ? sizeof(glm::vec4) : 0)),
                         "element vertex");
    mesh.mesh.positions.resize(std::size_t(e.count));
    if (normals) mesh.mesh.normals.resize(std::size_t(e.count));
    if (uvs) mesh.mesh.uvs.resize(std::size_t(e.count));
    if (colors) mesh.colors.resize(std::size_t(e.count));
    float v[12] = {};
    v[11] = 1.0f;  // alpha where the file gives none
    for (std::uint64_t i = 0; i < e.count; ++i) {
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        const std::string where = "vertex " + std::to_string(i) + " " + p.name;
        if (p.list) {
          const std::uint64_t n = listCount(p, where);
          for (std::uint64_t j = 0; j < n; ++j) value(p.type, where);
          continue;
        }
        const double x = value(p.type, where);
        if (slot[k] >= 0) {
          if (std::abs(x) > double(std::numeric_limits<float>::max())) fail(where, "is outside the float range");
          v[slot[k]] = slot[k] >= 8 ? colourComponent(p.type, x) : float(x);
        }
      }
      mesh.mesh.positions[std::size_t(i)] = glm::vec3(v[0], v[1], v[2]);
      if (normals) mesh.mesh.normals[std::size_t(i)] = glm::vec3(v[3], v[4], v[5]);
      if (uvs) mesh.mesh.uvs[std::size_t(i)] = glm::vec2(v[6], 1.0f - v[7]);
      if (colors) mesh.colors[std::size_t(i)] = glm::vec4(v[8], v[9], v[10], v[11]);
    }
  }

  void readFaces(const Element& e) {
    checkCount(e);
    int indexProperty = -1;
    for (std::size_t i = 0; i < e.properties.size(); ++i) {
      const Property& p = e.properties[i];
      if ((p.name == "vertex_indices" || p.name == "vertex_index") && indexProperty < 0) {
        if (!p.list || !isInteger(p.type))
          throw Error(m_file + ":" + std::to_string(e.line) + ": face property " + p.name +
                      " must be a list of integers");
        indexProperty = int(i);
      } else {
        addWarning(m_model, m_file + ": face property '" + p.name + "' is ignored");
      }
    }
    if (indexProperty < 0 && e.count > 0)
      throw Error(m_file + ":" + std::to_string(e.line) + ": element face needs a list property vertex_indices");
    m_budget.chargeBytes(e.count * sizeof(std::uint32_t), "element face");
    m_faceSizes.reserve(std::size_t(e.count));
    for (std::uint64_t f = 0; f < e.count; ++f) {
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const Property& p = e.properties[k];
        const std::string where = "face " + std::to_string(f) + " " + p.name;
        const std::uint64_t n = p.list ? listCount(p, where) : 1;
        if (int(k) != indexProperty) {
          for (std::uint64_t j = 0; j < n; ++j) value(p.type, where);
          continue;
        }
        m_budget.chargeBytes(n * sizeof(std::uint32_t), where);
        for (std::uint64_t j = 0; j < n; ++j) {
          const double index = value(p.type, where);
          if (index < 0.0 || index >= double(0xffffffffu))
            fail(where, "vertex index " + std::to_string(std::int64_t(index)) + " is out of range");
          if (n >= 3) m_corners.push_back(std::uint32_t(index));
        }
        if (n >= 3) m_faceSizes.push_back(std::uint32_t(n));
        else addWarning(m_model, m_file + ": faces with fewer than 3 vertices are skipped");
      }
    }
  }

  std::string_view m_data;
  std::string m_file;
  ImportOptions m_options;
  Budget m_budget;
  TextTokens m_tokens;
  ImportedModel m_model;
  Format m_format = Format::Ascii;
  std::vector<Element> m_elements;
  std::size_t m_binaryAt = 0;
  std::vector<std::uint32_t> m_corners;    // every face's vertex indices, in order
  std::vector<std::uint32_t> m_faceSizes;  // their counts (3 or more)
};

}  // namespace

ImportedModel parsePly(std::string_view data, const std::filesystem::path& file, const ImportOptions& options) {
  return PlyParser(data, file, options).parse();
}

}  // namespace shadelab::import
