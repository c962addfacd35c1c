#include <shadelab/import/off.h>

#include <shadelab/core/error.h>
#include <shadelab/import/budget.h>
#include <shadelab/import/polygon_mesh.h>
#include <shadelab/import/text_tokens.h>

#include <vector>

namespace shadelab::import {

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
  budget.chargeBytes(vertexCount * (sizeof(glm::vec3) * (normals ? 2 : 1) + (st ? sizeof(glm::vec2) : 0)),
                     "the vertices");
  geometry::Mesh& m = mesh.mesh;
  m.positions.resize(std::size_t(vertexCount));
  if (normals) m.normals.resize(std::size_t(vertexCount));
  if (st) m.uvs.resize(std::size_t(vertexCount));
  for (std::size_t i = 0; i < vertexCount; ++i) {
    glm::vec3& p = m.positions[i];
    for (int c = 0; c < 3; ++c) p[c] = tokens.floatNumber("a vertex coordinate");
    if (normals)
      for (int c = 0; c < 3; ++c) m.normals[i][c] = tokens.floatNumber("a vertex normal component");
    if (colours || st) {
      // A colour of 3 or 4 components (or a colour-map index) precedes s t: the line's
      // last two numbers are the texture coordinates.
      std::vector<std::string_view> extra;
      while (!tokens.atEnd() && !tokens.nextIsOnANewLine()) extra.push_back(tokens.next());
      if (colours) addWarning(model, file + ": vertex colours are ignored");
      if (st) {
        if (extra.size() < 2) tokens.fail("expected the vertex's texture coordinates s t at the end of the line");
        const std::string last2 = std::string(extra[extra.size() - 2]) + " " + std::string(extra.back());
        TextTokens uv(last2, tokens.at());
        const float s = uv.floatNumber("s"), t = uv.floatNumber("t");
        m.uvs[i] = glm::vec2(s, 1.0f - t);
      }
    }
  }
  budget.chargeBytes(faceCount * sizeof(std::uint32_t) * 3, "the faces");
  std::vector<std::uint32_t> corners;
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
    if (!tokens.atEnd() && !tokens.nextIsOnANewLine()) {
      addWarning(model, file + ": face colours are ignored");
      tokens.skipLine();
    }
    if (n < 3) addWarning(model, file + ": faces with fewer than 3 vertices are skipped");
    appendFan(m.indices, corners, budget, "face " + std::to_string(f));
  }
  if (!tokens.atEnd()) {
    tokens.next();
    addWarning(model, tokens.at() + ": data after the last face is ignored");
  }
  normalizeFileNormals(mesh, model, file + ": the vertex normals");
  return finishPolygonModel(std::move(model), std::move(mesh), options, budget, file);
}

}  // namespace shadelab::import
