// PLY, the Stanford polygon file format (Greg Turk, "The PLY Polygon File Format", 1994):
// ASCII, binary_little_endian and binary_big_endian 1.0. Read: element vertex with x, y, z,
// optional nx, ny, nz and texture coordinates (u v, s t, texture_u texture_v or texture_s
// texture_t; stored as (u, 1 - v), v running down the image as everywhere in shadelab);
// element face with the list vertex_indices (or vertex_index), polygons fan triangulated.
// Every other element and property is read past (its values still checked for being
// there) with a warning naming it: vertex colours, edges, materials, tristrips.
#pragma once

#include <shadelab/import/model.h>

#include <filesystem>
#include <string_view>

namespace shadelab::import {

// Parses a PLY file's bytes. `file` names it in messages ("<file>:<line>: ..." in the
// header and ASCII body, "<file>: vertex 12: ..." in a binary body). The result is complete
// (normals per options, crease-angle normals where the file has none; tangents; bounds).
ImportedModel parsePly(std::string_view data, const std::filesystem::path& file, const ImportOptions& options);

}  // namespace shadelab::import
