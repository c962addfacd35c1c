// Loop subdivision (C. Loop, "Smooth Subdivision Surfaces Based on Triangles", M.S. thesis,
// University of Utah, 1987) and its limit surface: a smooth surface that a triangle mesh
// defines, sampled at any density. The lab uses it as the "true surface" of a mesh from a
// file, which has no analytic one.
//
// Rules. Vertices are identified by index (weld equal positions first: weldPositions()).
// An edge with two triangles is interior; one with one triangle is a boundary, and one with
// more than two (non-manifold) is treated as a boundary, a crease the surface keeps.
// - Edge points: interior 3/8 (a + b) + 1/8 (c + d) (c, d opposite the edge), else (a + b) / 2.
// - Vertex points: interior vertex of valence n, (1 - n beta) v + beta sum(neighbours),
//   beta = (5/8 - (3/8 + cos(2 pi / n) / 4)^2) / n; on exactly two boundary edges,
//   3/4 v + 1/8 (a + b) with a, b their other ends (a cubic B-spline along the boundary);
//   any other vertex (a corner: one or three or more boundary edges) stays.
// - Each triangle (a, b, c) becomes (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca): the
//   orientation is kept. Old vertices keep their indices; edge points follow.
// Limit (Hoppe et al. 1994, "Piecewise Smooth Surface Reconstruction", and Loop's thesis):
// - position: interior (omega v + sum(neighbours)) / (omega + n), omega = 3 / (8 beta);
//   boundary (a + 4 v + b) / 6; corners stay;
// - normal: interior vertices whose triangles form one fan, neighbours p_0..p_{n-1} in
//   counter-clockwise order: normalize(t1 x t2), t1 = sum cos(2 pi i / n) p_i,
//   t2 = sum sin(2 pi i / n) p_i; elsewhere (boundaries, corners, non-manifold fans) the
//   angle-weighted mean of the adjacent face normals. Oriented as the adjacent faces are.
#pragma once

#include <shadelab/geometry/mesh.h>

#include <vector>

namespace shadelab::geometry {

// Positions and indices only: vertices at bit-for-bit equal positions merged (first
// occurrence kept, in order), triangles that lose an edge to the merge (two equal corners)
// dropped; normals, tangents and UVs are dropped.
Mesh weldPositions(const Mesh& mesh);

// One step of Loop subdivision (positions and indices; the rest is dropped): 4x the triangles.
Mesh loopSubdivide(const Mesh& mesh);

struct LoopLimit {
  std::vector<glm::vec3> positions;  // one per vertex of the mesh
  std::vector<glm::vec3> normals;    // unit
};
LoopLimit loopLimit(const Mesh& mesh);

}  // namespace shadelab::geometry
