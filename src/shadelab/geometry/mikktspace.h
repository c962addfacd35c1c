// MikkTSpace tangents (M. S. Mikkelsen, "Simulation of Wrinkled Surfaces Revisited",
// master's thesis, University of Copenhagen, 2008; the behaviour of its reference
// implementation mikktspace.c as documented there), the tangent space the glTF 2.0
// specification (3.7.2.1) asks for when a file gives none and that Blender and most tools
// bake normal maps against. Written from that description, not copied:
//
//  1. Vertices are welded by value (position, normal and texture coordinate all equal), so
//     the adjacency does not depend on how the file indexes them.
//  2. Triangles with two welded corners the same are degenerate: their corners take the
//     tangent space of the first good triangle that shares the welded vertex.
//  3. Per triangle, the first-order derivatives dP/du (vOs) and dP/dv (vOt) are normalized,
//     with the sign of the UV area; the orientation is preserving when that area is > 0. A
//     triangle whose UV area or derivative is zero is "group with any": it contributes no
//     tangent and takes the orientation of the first group it joins.
//  4. Around each welded vertex, triangles connected through shared edges (matched in
//     opposite directions) and of one orientation form a group; a mirrored UV seam, a UV
//     seam and a hard normal edge therefore separate groups.
//  5. A group's tangent is the sum of its triangles' vOs, each projected into the plane of
//     the vertex normal, normalized and weighted by the triangle's angle at the vertex
//     (projected into that plane too), normalized; the bitangent sign is +1 for preserving
//     groups and -1 otherwise (the reference's angular threshold of 180 degrees, so every
//     triangle of a group whose projected vOs and vOt are not exactly opposite counts).
//
// Deviations, each only where the reference's output is not a tangent: a corner in no group
// (a zero-UV-area triangle not adjacent to a good one) gets orthonormalizeTangent((1, 0, 0),
// n) instead of the unprojected (1, 0, 0); a mesh without texture coordinates gets
// anyPerpendicular(n).
#pragma once

#include <shadelab/geometry/mesh.h>

#include <glm/vec2.hpp>

#include <cstdint>
#include <span>
#include <vector>

namespace shadelab::geometry {

// The texture coordinates' convention: glTF's (and shadelab's) v runs down the image, while
// the MikkTSpace tools that bake normal maps (Blender) work with v up. With VDown, v is
// negated before the algorithm, which is MikkTSpace on the baking tool's coordinates: the
// same tangents, and the bitangent cross(n, t) w pointing up the image (toward decreasing
// v), glTF's convention for normal textures ("+Y is up").
enum class UvConvention { VDown, VUp };

// One tangent per triangle corner (3 per triangle, in index order), xyz unit and
// perpendicular to that corner's normal, w = +-1. `uvs` has one entry per position (the UV
// set the normal map uses); mesh.normals one unit normal per position.
std::vector<glm::vec4> mikkTSpaceCornerTangents(const Mesh& mesh, std::span<const glm::vec2> uvs,
                                                UvConvention convention = UvConvention::VDown);

// How many vertices applyCornerTangents() will add: corners of one vertex whose tangents
// differ (a mirrored UV seam through shared vertices) need a vertex each.
std::size_t extraVerticesFor(const Mesh& mesh, std::span<const glm::vec4> cornerTangents);

// Sets mesh.tangents from per-corner tangents, splitting a vertex whose corners disagree
// (the copies appended at the end, the indices of those corners redirected). Returns, for
// each vertex of the result, the vertex it was copied from (the identity for the first
// mesh.positions.size()), so that attributes held outside the mesh can follow.
std::vector<std::uint32_t> applyCornerTangents(Mesh& mesh, std::span<const glm::vec4> cornerTangents);

}  // namespace shadelab::geometry
