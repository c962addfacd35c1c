// Wavefront OBJ and MTL (the Alias|Wavefront "Advanced Visualizer" appendices B1 and B2,
// as exporters write them today). Supported: v (x y z, an optional w or r g b ignored),
// vt (stored as (u, 1 - v): shadelab's UV origin is the image's top-left, see
// import/texture.h), vn, f with v, v/vt, v//vn, v/vt/vn and negative (relative) indices, polygons
// triangulated as a fan from their first vertex (convex polygons exactly; concave ones are
// not ear-clipped), g and o (one mesh per group and material), usemtl, mtllib, line
// continuation with '\'. Ignored with a warning: points, lines, curves, surfaces, smoothing
// groups (normals come from the crease angle) and any unknown statement.
// MTL: newmtl, Ka, Kd, Ks, Ke, Ns, d, Tr, illum, map_Kd (with its -o, -s, -clamp options);
// other statements are ignored with a warning. How they map onto scene::Material is in
// docs/import.md ("OBJ materials").
#pragma once

#include <shadelab/import/budget.h>
#include <shadelab/import/model.h>

#include <filesystem>
#include <string_view>

namespace shadelab::import {

// Parses OBJ text. `file` names it in messages ("<file>:<line>: ...") and its folder is
// the root that mtllib and texture paths must stay inside. The result is complete (normals
// and tangents per options, bounds), as loadModel() returns it. A missing MTL file or
// texture is a warning; an escaping one an error.
ImportedModel parseObj(std::string_view text, const std::filesystem::path& file, const ImportOptions& options);

// Parses MTL text, appending its materials to model.materials and the textures it names to
// model.images. `file` names it in messages; `modelFolder` is the root that texture paths
// must stay inside (texture paths are relative to the MTL file's own folder).
void parseMtl(std::string_view text, const std::filesystem::path& file, const std::filesystem::path& modelFolder,
              ImportedModel& model, Budget& budget);

}  // namespace shadelab::import
