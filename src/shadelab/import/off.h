// OFF, Geomview's Object File Format (the Geomview manual, "OFF Files"), as the Princeton
// Shape Benchmark, ModelNet and the Stanford models' OFF versions write it: a header
// keyword [ST][C][N]OFF (optional; ModelNet's "OFF<count>" run-together form included),
// the counts "vertices faces edges", then per vertex x y z [nx ny nz if N] [a colour if C]
// [s t if ST], per face "n i1 ... in [a colour]". '#' starts a comment. Polygons are fan
// triangulated; texture coordinates are stored as (s, 1 - t); vertex colours, or else face
// colours (vertices copied where faces of different colours meet), become
// ImportedMesh::colors (docs/import.md). Not supported (an error naming it): 4OFF, nOFF and
// OFF BINARY.
#pragma once

#include <shadelab/import/model.h>

#include <filesystem>
#include <string_view>

namespace shadelab::import {

// Parses OFF text; `file` names it in messages ("<file>:<line>: ..."). The result is
// complete (normals per options, crease-angle normals where the file has none; tangents;
// bounds).
ImportedModel parseOff(std::string_view text, const std::filesystem::path& file, const ImportOptions& options);

}  // namespace shadelab::import
