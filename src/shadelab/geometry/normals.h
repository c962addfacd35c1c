// Face and vertex normals of triangle meshes.
//
// Orientation: triangles are counter-clockwise seen from the front, so the outward normal
// of (a, b, c) is along (b-a) x (c-a) (thesis eq. 4-4).
// Degenerate triangles: a triangle is degenerate when |(b-a) x (c-a)| is within the float
// rounding error of computing it from positions of magnitude m:
// 8 eps (|b-a| |c-a| + m (|b-a| + |c-a|)) (zero area, collinear up to rounding, or a
// sliver whose plane float cannot resolve). It has no normal: faceNormal() returns the
// zero vector, and it contributes nothing to vertex normals.
// No function here produces NaN for finite input; where the generators below cannot compute
// a normal they use kFallbackNormal (+Y).
// Preconditions of the generators (asserted, SHADELAB_ASSERT): 3 in-range indices per
// triangle; normals, uvs and tangents each empty or one per position; generateVertexNormals
// also finite positions (it sorts them to weld) and a crease angle that is not NaN.
#pragma once

#include <shadelab/geometry/mesh.h>

#include <glm/vec3.hpp>

namespace shadelab::geometry {

inline const glm::vec3 kFallbackNormal{0.0f, 1.0f, 0.0f};

// normalize((b-a) x (c-a)) (thesis eq. 4-4); the zero vector for a degenerate triangle.
glm::vec3 faceNormal(glm::vec3 a, glm::vec3 b, glm::vec3 c);

// Normal of the quad a b c d split into (a, b, c) and (a, c, d): the normalized mean of the
// two triangles' face normals (thesis eq. 4-11). For a planar quad that is its plane's
// normal; for a non-planar one the bisector. Zero vector if both halves are degenerate or
// their normals cancel.
glm::vec3 quadNormal(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d);

// Interior angle in radians at p of the triangle (p, q, r), in [0, pi]; 0 when an edge has
// zero length. atan2(|e1 x e2|, e1 . e2) stays accurate near 0 and pi where acos does not.
float cornerAngle(glm::vec3 p, glm::vec3 q, glm::vec3 r);

// How adjacent faces are weighted in a vertex normal.
enum class NormalWeighting {
  Mean,   // unweighted mean of the adjacent face normals (thesis eq. 4-12; Gouraud 1971)
  Area,   // weighted by triangle area (the sum of the unnormalized cross products)
  Angle,  // weighted by the triangle's angle at the vertex (Thurmer & Wuthrich 1998)
};

// Gives every triangle its own three vertices carrying its face normal (a faceted look):
// positions, uvs and tangents are copied per corner, indices become 0, 1, 2, ...
// Degenerate triangles get kFallbackNormal. Tangents, if present, are re-orthonormalized
// against the face normal keeping their handedness (orthonormalizeTangent()).
void generateFaceNormals(Mesh& mesh);

// Smooth vertex normals. Vertices with bit-for-bit equal positions (+0 and -0 alike) are
// welded for the computation, so UV seams and a 24-vertex cube's corners are smoothed
// across; the vertices themselves stay separate.
//
// creaseAngleDegrees < 180: at each triangle corner only those adjacent faces (around the
// welded position) whose normals lie within the crease angle of this triangle's normal
// contribute; a vertex whose corners end up with different normals is split, the copies
// appended after the existing vertices (the mesh may grow; indices are remapped). At 180
// or more every adjacent face contributes and no vertex is split.
//
// Degenerate triangles contribute nothing and never cause a split (their corners keep the
// vertex); a vertex used only by them takes the uncreased normal of its welded position,
// and one with no contribution at all kFallbackNormal. Tangents, if
// present, are re-orthonormalized against the new normals keeping their handedness.
void generateVertexNormals(Mesh& mesh, NormalWeighting weighting, float creaseAngleDegrees = 180.0f);

}  // namespace shadelab::geometry
