#include <shadelab/import/stl.h>

#include <shadelab/core/error.h>
#include <shadelab/geometry/exact_key.h>
#include <shadelab/import/budget.h>
#include <shadelab/import/polygon_mesh.h>
#include <shadelab/import/text_tokens.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <vector>

namespace shadelab::import {

namespace {

// Vertices by position, -0 and +0 alike: STL repeats every shared corner.
class Welder {
 public:
  explicit Welder(geometry::Mesh& mesh) : m_mesh(mesh) {}
  std::uint32_t add(glm::vec3 p) {
    const auto [it, inserted] = m_ids.emplace(Key::of({p.x, p.y, p.z}), std::uint32_t(m_mesh.positions.size()));
    if (inserted) m_mesh.positions.push_back(p);
    return it->second;
  }
  void reserve(std::size_t n) { m_ids.reserve(n); }

 private:
  using Key = geometry::ExactKey<3>;
  geometry::Mesh& m_mesh;
  std::unordered_map<Key, std::uint32_t, Key::Hash> m_ids;
};

// Bytes a welded vertex and its hash entry may take, charged per corner before reading.
constexpr std::uint64_t kBytesPerCorner = sizeof(glm::vec3) * 2 + sizeof(glm::vec4) + 48;

std::uint32_t readU32(const unsigned char* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

bool startsWithSolid(std::string_view data) {
  std::size_t i = 0;
  while (i < data.size() && (data[i] == ' ' || data[i] == '\t' || data[i] == '\r' || data[i] == '\n')) ++i;
  return data.size() - i >= 5 && equalsIgnoringCase(data.substr(i, 5), "solid");
}

void readBinary(std::string_view data, const std::string& file, Budget& budget, ImportedMesh& mesh) {
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  const std::uint64_t count = readU32(bytes + 80);
  budget.chargeTriangles(count, "the triangles");
  budget.chargeBytes(count * 3 * (kBytesPerCorner + sizeof(std::uint32_t)), "the triangles");
  Welder welder(mesh.mesh);
  welder.reserve(std::size_t(count));
  mesh.mesh.indices.reserve(std::size_t(count) * 3);
  for (std::uint64_t t = 0; t < count; ++t) {
    const unsigned char* rec = bytes + 84 + 50 * t;
    std::uint32_t corner[3];
    for (int k = 0; k < 3; ++k) {
      glm::vec3 p;
      std::memcpy(&p, rec + 12 + 12 * k, 12);
      if (std::endian::native != std::endian::little)
        for (int c = 0; c < 3; ++c) p[c] = std::bit_cast<float>(__builtin_bswap32(std::bit_cast<std::uint32_t>(p[c])));
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw Error(file + ": triangle " + std::to_string(t) + ": vertex " + std::to_string(k) + " is not finite");
      corner[k] = welder.add(p);
    }
    mesh.mesh.indices.insert(mesh.mesh.indices.end(), {corner[0], corner[1], corner[2]});
  }
}

void readAscii(std::string_view data, const std::string& file, Budget& budget, ImportedMesh& mesh,
               ImportedModel& model) {
  TextTokens tokens(data, file);
  Welder welder(mesh.mesh);
  std::vector<std::uint32_t> corners;
  std::uint64_t facets = 0;
  while (!tokens.atEnd()) {
    tokens.expectWord("solid", true);
    if (!tokens.nextIsOnANewLine()) tokens.restOfLine();  // the solid's name
    while (true) {
      const std::string_view w = tokens.expect("facet or endsolid");
      if (equalsIgnoringCase(w, "endsolid")) {
        if (!tokens.atEnd() && !tokens.nextIsOnANewLine()) tokens.restOfLine();
        break;
      }
      if (!equalsIgnoringCase(w, "facet"))
        tokens.fail("expected 'facet' or 'endsolid', got '" + std::string(w.substr(0, 40)) + "'");
      tokens.expectWord("normal", true);
      for (int c = 0; c < 3; ++c) tokens.floatNumber("a facet normal component");  // not used
      tokens.expectWord("outer", true);
      tokens.expectWord("loop", true);
      corners.clear();
      while (true) {
        const std::string_view v = tokens.expect("vertex or endloop");
        if (equalsIgnoringCase(v, "endloop")) break;
        if (!equalsIgnoringCase(v, "vertex"))
          tokens.fail("expected 'vertex' or 'endloop', got '" + std::string(v.substr(0, 40)) + "'");
        glm::vec3 p;
        for (int c = 0; c < 3; ++c) p[c] = tokens.floatNumber("a vertex coordinate");
        budget.chargeBytes(kBytesPerCorner, "facet " + std::to_string(facets));
        corners.push_back(welder.add(p));
      }
      tokens.expectWord("endfacet", true);
      if (corners.size() < 3) addWarning(model, tokens.at() + ": facets with fewer than 3 vertices are skipped");
      if (corners.size() > 3) addWarning(model, file + ": facets with more than 3 vertices are fan triangulated");
      appendFan(mesh.mesh.indices, corners, budget, "facet " + std::to_string(facets));
      ++facets;
    }
  }
}

}  // namespace

ImportedModel parseStl(std::string_view data, const std::filesystem::path& path, const ImportOptions& options) {
  const std::string file = path.string();
  Budget budget(options.limits, file);
  budget.chargeBytes(data.size(), "the file");
  ImportedModel model;
  ImportedMesh mesh;
  mesh.name = path.stem().string();
  const bool binarySize =
      data.size() >= 84 &&
      std::uint64_t(data.size()) ==
          84 + 50 * std::uint64_t(readU32(reinterpret_cast<const unsigned char*>(data.data()) + 80));
  if (binarySize) {
    readBinary(data, file, budget, mesh);
  } else if (startsWithSolid(data)) {
    readAscii(data, file, budget, mesh, model);
  } else if (data.size() < 84) {
    throw Error(file + ": not an STL file: " + std::to_string(data.size()) +
                " bytes, too short for a binary STL header and not ASCII ('solid ...')");
  } else {
    const std::uint64_t count = readU32(reinterpret_cast<const unsigned char*>(data.data()) + 80);
    throw Error(file + ": binary STL header says " + std::to_string(count) + " triangles, which take " +
                std::to_string(84 + 50 * count) + " bytes, but the file has " + std::to_string(data.size()) +
                " (truncated?)");
  }
  return finishPolygonModel(std::move(model), std::move(mesh), options, budget, file);
}

}  // namespace shadelab::import
