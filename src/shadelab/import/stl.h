// STL, the stereolithography format (3D Systems, "StereoLithography Interface
// Specification", 1989), ASCII and binary. Binary: an 80-byte header, a little-endian
// uint32 triangle count and 50 bytes per triangle (normal, three vertices, a 16-bit
// attribute); a file whose size is exactly 84 + 50 count is binary even when its header
// begins with "solid" (as many exporters write). ASCII: solid ... facet normal ... outer
// loop, vertex x y z (three or more: polygons are fan triangulated), endloop, endfacet,
// endsolid, keywords in any case, several solids in one file. The facet normals are not
// used (files often leave them zero); vertices with equal positions are welded, so the
// mesh gets crease-angle vertex normals like an OBJ without normals. Attribute bytes
// (colour in some exporters) are ignored.
#pragma once

#include <shadelab/import/model.h>

#include <filesystem>
#include <string_view>

namespace shadelab::import {

// Parses an STL file's bytes; `file` names it in messages ("<file>:<line>: ..." for ASCII,
// "<file>: triangle 12: ..." for binary). The result is complete (normals per options;
// tangents; bounds).
ImportedModel parseStl(std::string_view data, const std::filesystem::path& file, const ImportOptions& options);

}  // namespace shadelab::import
