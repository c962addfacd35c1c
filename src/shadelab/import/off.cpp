#include <shadelab/import/off.h>

#include <shadelab/core/error.h>
#include <shadelab/import/budget.h>
#include <shadelab/import/polygon_mesh.h>
#include <shadelab/import/text_tokens.h>

#include <algorithm>
#include <optional>
#include <span>
#include <vector>

namespace shadelab::import {

namespace {

constexpr std::uint32_t kNoCopy = 0xffffffffu;

// Reads the rest of the current line's tokens.
std::vector<std::string_view> restOfLineTokens(TextTokens& tokens) {
  std::vector<std::string_view> out;
  while (!tokens.atEnd() && !tokens.nextIsOnANewLine()) out.push_back(tokens.next());
  return out;
}

// A colour as the Geomview manual's "OFF Files" gives one: 3 or 4 integers in 0..255 or 3 or
// 4 floats in [0, 1] (RGB and an optional alpha, 1 when absent; floats when any component
// has a decimal point or an exponent; floats outside [0, 1] clamped, as PLY's are), or one
// integer, an index into Geomview's colour map, which is not read: nullopt with a warning.
// `parts` are tokens of the current line of `line`; `what` names the colour in messages.
std::optional<glm::vec4> colourSpec(std::span<const std::string_view> parts, const TextTokens& line,
                                    const std::string& what, ImportedModel& model) {
  if (parts.size() == 1) {
    addWarning(model, line.file() + ": colour-map indices are ignored (Geomview's colour map is not read)");
    return std::nullopt;
  }
  if (parts.size() != 3 && parts.size() != 4)
    line.fail("expected " + what + " of 3 or 4 components (or a colour-map index), got " +
              std::to_string(parts.size()) + " numbers");
  const bool floats = std::any_of(parts.begin(), parts.end(), [](std::string_view t) {
    return t.find_first_of(".eEnN") != std::string_view::npos;  // also nan and inf, refused below
  });
  const std::string_view text(parts.front().data(),
                              std::size_t(parts.back().data() + parts.back().size() - parts.front().data()));
  TextTokens values(text, line.file(), '\0', line.line());
  const std::string component = what + " component";
  glm::vec4 c(1.0f);
  for (std::size_t k = 0; k < parts.size(); ++k)
    c[int(k)] = floats ? std::clamp(values.floatNumber(component.c_str()), 0.0f, 1.0f)
                       : float(values.integer(component.c_str(), 0, 255)) / 255.0f;
  return c;
}

// Per-face colours as vertex colours: each vertex takes the colour of the faces around it;
// where faces of different colours share a vertex, it is copied per colour (position, normal
// and texture coordinate with it), so each face shows its own colour and smooth normals,
// which weld equal positions, stay smooth across the colour boundary.
void faceColoursToVertices(ImportedMesh& mesh, const std::vector<glm::vec4>& triangleColours, Budget& budget) {
  geometry::Mesh& m = mesh.mesh;
  const std::size_t vertexCount = m.positions.size();
  std::vector<glm::vec4>& colours = mesh.colors;
  colours.assign(vertexCount, glm::vec4(1.0f));
  std::vector<bool> assigned(vertexCount, false);
  std::vector<std::uint32_t> nextCopy(vertexCount, kNoCopy);  // the next copy of a vertex, by colour
  const std::size_t perVertex = sizeof(glm::vec3) * (m.normals.empty() ? 1 : 2) +
                                (m.uvs.empty() ? 0 : sizeof(glm::vec2)) + sizeof(glm::vec4) + sizeof(std::uint32_t);
  for (std::size_t k = 0; k < m.indices.size(); ++k) {
    const glm::vec4 c = triangleColours[k / 3];
    std::uint32_t v = m.indices[k];
    if (!assigned[v]) {
      assigned[v] = true;
      colours[v] = c;
      continue;
    }
    while (colours[v] != c && nextCopy[v] != kNoCopy) v = nextCopy[v];
    if (colours[v] != c) {
      budget.chargeBytes(perVertex, "the vertices that face colours split");
      const std::uint32_t copy = std::uint32_t(m.positions.size());
      const std::uint32_t origin = m.indices[k];
      m.positions.push_back(m.positions[origin]);
      if (!m.normals.empty()) m.normals.push_back(m.normals[origin]);
      if (!m.uvs.empty()) m.uvs.push_back(m.uvs[origin]);
      colours.push_back(c);
      assigned.push_back(true);
      nextCopy.push_back(kNoCopy);
      nextCopy[v] = copy;
      v = copy;
    }
    m.indices[k] = v;
  }
}

}  // namespace

ImportedModel parseOff(std::string_view text, const std::filesystem::path& path, const ImportOptions& options) {
  const std::string file = path.string();
  Budget budget(options.limits, file);
  budget.chargeBytes(text.size(), "the file");
  TextTokens tokens(text, file, '#');
  ImportedModel model;
  ImportedMesh mesh;
  mesh.name = path.stem().string();

  // The header keyword [ST][C][N][4][n]OFF, which may run into the vertex count.
  bool st = false, colours = false, normals = false;
  std::string_view head = tokens.peek();
  std::string_view rest;
  if (!head.empty() && (head.front() < '0' || head.front() > '9' || head.find("OFF") != std::string_view::npos)) {
    tokens.next();
    std::string_view k = head;
    if (k.substr(0, 2) == "ST") st = true, k.remove_prefix(2);
    if (k.substr(0, 1) == "C") colours = true, k.remove_prefix(1);
    if (k.substr(0, 1) == "N") normals = true, k.remove_prefix(1);
    if (k.substr(0, 1) == "4" || k.substr(0, 1) == "n")
      tokens.fail("'" + std::string(head.substr(0, 20)) + "': 4D and nD OFF files are not supported");
    if (k.substr(0, 3) != "OFF")
      tokens.fail("not an OFF file: expected a header such as OFF, COFF or NOFF, got '" +
                  std::string(head.substr(0, 20)) + "'");
    rest = k.substr(3);  // "OFF490" (ModelNet): the count follows without a space
    if (rest.empty() && tokens.peek() == "BINARY" && !tokens.nextIsOnANewLine())
      tokens.fail("binary OFF files are not supported");
  }
  std::uint64_t vertexCount = 0;
  if (!rest.empty()) {
    TextTokens counts(rest, file);
    vertexCount = counts.count("the vertex count", 0xfffffffeull);
  } else {
    vertexCount = tokens.count("the vertex count", 0xfffffffeull);
  }
  const std::uint64_t faceCount = tokens.count("the face count", std::uint64_t(1) << 53);
  tokens.count("the edge count", std::uint64_t(1) << 62);  // unused
  // Each vertex takes at least 6 characters ("0 0 0\n"), each face 8: refuse what the text
  // cannot hold before allocating for it.
  if (double(vertexCount) * 6.0 + double(faceCount) * 8.0 > double(text.size()) + 16.0)
    tokens.fail(std::to_string(vertexCount) + " vertices and " + std::to_string(faceCount) +
                " faces do not fit in a file of " + std::to_string(text.size()) + " bytes");
  budget.chargeBytes(vertexCount * (sizeof(glm::vec3) * (normals ? 2 : 1) + (st ? sizeof(glm::vec2) : 0) +
                                    (colours ? sizeof(glm::vec4) : 0)),
                     "the vertices");
  geometry::Mesh& m = mesh.mesh;
  m.positions.resize(std::size_t(vertexCount));
  if (normals) m.normals.resize(std::size_t(vertexCount));
  if (st) m.uvs.resize(std::size_t(vertexCount));
  std::vector<glm::vec4> vertexColours(colours ? std::size_t(vertexCount) : 0, glm::vec4(1.0f));
  bool anyVertexColour = false;
  for (std::size_t i = 0; i < vertexCount; ++i) {
    glm::vec3& p = m.positions[i];
    for (int c = 0; c < 3; ++c) p[c] = tokens.floatNumber("a vertex coordinate");
    if (normals)
      for (int c = 0; c < 3; ++c) m.normals[i][c] = tokens.floatNumber("a vertex normal component");
    if (colours || st) {
      // A colour of 3 or 4 components (or a colour-map index) precedes s t: the line's
      // last two numbers are the texture coordinates.
      const std::vector<std::string_view> extra = restOfLineTokens(tokens);
      if (st && extra.size() < 2) tokens.fail("expected the vertex's texture coordinates s t at the end of the line");
      const std::size_t colourParts = extra.size() - (st ? 2 : 0);
      if (colours) {
        if (colourParts == 0) tokens.fail("expected the vertex's colour (the header says C)");
        if (const auto c = colourSpec(std::span(extra).first(colourParts), tokens, "a vertex colour", model)) {
          vertexColours[i] = *c;
          anyVertexColour = true;
        }
      }
      if (st) {
        TextTokens uv(
            std::string_view(extra[colourParts].data(),
                             std::size_t(extra.back().data() + extra.back().size() - extra[colourParts].data())),
            file, '\0', tokens.line());
        const float s = uv.floatNumber("s"), t = uv.floatNumber("t");
        m.uvs[i] = glm::vec2(s, 1.0f - t);
      }
    }
  }
  budget.chargeBytes(faceCount * sizeof(std::uint32_t) * 3, "the faces");
  std::vector<std::uint32_t> corners;
  std::vector<glm::vec4> triangleColours;  // one per triangle once a face has a colour
  bool anyFaceColour = false;
  for (std::uint64_t f = 0; f < faceCount; ++f) {
    const std::uint64_t n = tokens.count("a face's vertex count", 1u << 20);
    if (double(n) * 2.0 > double(text.size()))
      tokens.fail("a face of " + std::to_string(n) + " vertices is longer than the file");
    corners.resize(std::size_t(n));
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint64_t index = tokens.count("a vertex index", 0xfffffffeull);
      if (index >= vertexCount)
        tokens.fail("face " + std::to_string(f) + ": vertex index " + std::to_string(index) + " is out of range (" +
                    std::to_string(vertexCount) + " vertices)");
      corners[k] = std::uint32_t(index);
    }
    std::optional<glm::vec4> faceColour;
    if (!tokens.atEnd() && !tokens.nextIsOnANewLine())
      faceColour = colourSpec(restOfLineTokens(tokens), tokens, "a face colour", model);
    if (n < 3) addWarning(model, file + ": faces with fewer than 3 vertices are skipped");
    const std::size_t before = m.indices.size() / 3;
    appendFan(m.indices, corners, budget, "face " + std::to_string(f));
    anyFaceColour = anyFaceColour || faceColour;  // from the first, the faces before it are white
    if (anyFaceColour) {
      const std::size_t triangles = m.indices.size() / 3;
      budget.chargeBytes((triangles - triangleColours.size()) * sizeof(glm::vec4), "the face colours");
      triangleColours.resize(before, glm::vec4(1.0f));
      triangleColours.resize(triangles, faceColour.value_or(glm::vec4(1.0f)));
    }
  }
  if (!tokens.atEnd()) {
    tokens.next();
    addWarning(model, tokens.at() + ": data after the last face is ignored");
  }
  if (anyVertexColour) {
    mesh.colors = std::move(vertexColours);
    if (anyFaceColour) addWarning(model, file + ": face colours are ignored where the vertices have colours");
  } else if (anyFaceColour) {
    faceColoursToVertices(mesh, triangleColours, budget);
  }
  normalizeFileNormals(mesh, model, file + ": the vertex normals");
  return finishPolygonModel(std::move(model), std::move(mesh), options, budget, file);
}

}  // namespace shadelab::import
