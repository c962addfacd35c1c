// What the PLY, OFF and STL readers share: one mesh of polygons over a vertex array, fan
// triangulated, its file normals checked, then completed like every imported mesh (normals
// per ImportOptions, crease-angle vertex normals where the file has none; MikkTSpace
// tangents) into a model. Internal to the import layer.
#pragma once

#include <shadelab/import/budget.h>
#include <shadelab/import/model.h>

#include <cstdint>
#include <span>
#include <string>

namespace shadelab::import {

// Appends the fan (c0 c1 c2), (c0 c2 c3), ... of a polygon of at least 3 corners, charging
// its triangles and index bytes to `budget` first.
void appendFan(std::vector<std::uint32_t>& indices, std::span<const std::uint32_t> corners, Budget& budget,
               const std::string& where);

// Normalizes the file's normals; a zero-length one drops them all with a warning (the mesh
// then gets generated ones).
void normalizeFileNormals(ImportedMesh& mesh, ImportedModel& model, const std::string& where);

// The model of one mesh: completeMesh() (crease-angle normals where the file has none),
// then finishModel() ("the model has no triangles" for an empty one).
ImportedModel finishPolygonModel(ImportedModel model, ImportedMesh mesh, const ImportOptions& options, Budget& budget,
                                 const std::string& file);

}  // namespace shadelab::import
