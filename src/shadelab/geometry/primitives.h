// Procedural primitives, centred at the origin, with the exact analytic normals of the shape.
//
// Shared conventions (every function below):
// - Right-handed, y up. Triangles are counter-clockwise seen from outside, so the outward
//   face normal of (a, b, c) is (b-a) x (c-a).
// - normals: unit, outward, the analytic normal of the shape at the vertex (for faceted
//   shapes the face's normal, with vertices duplicated per face: hard edges).
// - tangents: unit xyz along increasing u, w = +1 everywhere (no mirrored UVs), so the
//   bitangent cross(n, t) * w points along increasing v. Never NaN, also at poles and apices.
// - Angles around the y axis: phi = 2 pi u, and a point at phi lies at (sin phi, 0, cos phi)
//   times its distance from the axis: u = 0 at +Z, u = 0.25 at +X, i.e. u increases
//   counter-clockwise seen from +Y (a right-handed rotation about +Y).
// - Seams: where u wraps from 1 back to 0 the vertices are duplicated (u = 0 and u = 1) with
//   bit-identical positions, so welding by exact position (generateVertexNormals) joins them.
// - Invalid parameters (non-positive or non-finite sizes, too few segments) are programmer
//   errors and trip SHADELAB_ASSERT; the scene layer validates user input first.
#pragma once

#include <shadelab/geometry/mesh.h>

namespace shadelab::geometry {

// UV sphere. stacks >= 2 latitude bands, slices >= 3 longitude segments.
// Layout: `slices` south-pole vertices, then stacks - 1 rings (south to north) of slices + 1
// vertices each (the last repeats the first at u = 1: seam), then `slices` north-pole
// vertices. Ring i (1..stacks-1) lies at v = i / stacks, y = -radius cos(pi v).
// Poles: one vertex per slice, all at (0, +-radius, 0), with u at the slice's middle
// ((j + 0.5) / slices), normal (0, +-1, 0) and the tangent of that longitude, so each pole
// is one ring of `slices` triangles, none degenerate. v runs 0 (south) to 1 (north).
// Triangles: 2 * slices * (stacks - 1); vertices: 2 * slices + (stacks - 1) * (slices + 1).
// Tangent: (cos phi, 0, -sin phi), along the circles of latitude.
Mesh uvSphere(float radius, int stacks, int slices);

// Icosphere: a regular icosahedron (vertices on the unit sphere, Kahler's orientation with
// the 12 vertices at (+-1, +-phi, 0) and cyclic permutations) whose triangles are split into
// four `subdivisions` times (0..9), vertices projected back onto the sphere.
// 20 * 4^subdivisions triangles. Normal = position / radius.
// UVs are the sphere's equirectangular mapping (same u, v as uvSphere); vertices of
// triangles that straddle the seam are duplicated with u + 1, and a vertex on the y axis
// (a pole, present from subdivisions >= 1) is duplicated per triangle with u the mean of
// that triangle's other two corners, so no triangle's UVs wrap or collapse.
// Tangent: around the y axis as on the uvSphere, at the poles that of the vertex's u.
Mesh icosphere(float radius, int subdivisions);

// Axis-aligned cube of side `size`: 24 vertices (4 per face, hard edges), 12 triangles.
// Each face is the quad c0 c1 c2 c3 = (-t-b, +t-b, +t+b, -t+b) (t = tangent, b = cross(n, t))
// at UV (0,0) (1,0) (1,1) (0,1), split into (c0, c1, c2) and (c0, c2, c3): corners c0 and c2
// touch two triangles of the face, c1 and c3 one. With `subdivisions` = s > 0 each face is a
// grid of (s + 1)^2 such quads (same orientation and split; UVs across the face, vertices
// of a face shared within it): 6 (s + 2)^2 vertices, 12 (s + 1)^2 triangles; the surface and
// its normals are the same, only lighting evaluated per vertex or per triangle sees more of it. Face tangents: +X face -Z, -X face +Z,
// +Z face +X, -Z face -X (u to the right seen from outside with y up), +Y and -Y faces +X.
//
//        +Y (t +X, v to -Z)
//         ______
//        /     /|
//       /_____/ | +X (t -Z)
//       |     | |
//  -X   | +Z  | /
//       |_____|/
//        -Y (t +X, v to +Z)
Mesh cube(float size, int subdivisions = 0);

// Pyramid with a regular `sides`-gon base (sides >= 3; many sides approximate a cone with
// facets), axis +Y: base corners at distance `radius` from the axis at phi_j = 2 pi j / sides
// (corner 0 at +Z), y = -height/2; apex (0, height/2, 0).
// Side face j is one triangle (base_j, base_j+1, apex) with its own three vertices and the
// face normal normalize(height sin phi_m, apothem, height cos phi_m) (phi_m the face's middle
// angle, apothem = radius cos(pi / sides)); UV: base_j (j/sides, 0), base_j+1
// ((j+1)/sides, 0), apex ((j+0.5)/sides, 1); tangent along the base edge.
// Base cap: a centre vertex plus `sides` corners (no seam), normal -Y, fanned into `sides`
// triangles; UV planar (0.5 + x / (2 radius), 0.5 + z / (2 radius)), tangent +X.
// Triangles: 2 * sides; vertices: 3 * sides + sides + 1.
Mesh pyramid(float radius, float height, int sides);

// Cone with a smooth side, axis +Y, base circle of `radius` at y = -height/2, apex at
// y = +height/2; segments >= 3.
// Side: a ring of segments + 1 base vertices (seam duplicated) at v = 0 and `segments` apex
// vertices, one per segment at that segment's middle u, v = 1, so every side triangle
// (base_j, base_j+1, apex_j) gets the analytic normal normalize(height sin phi, radius,
// height cos phi) at each of its corners (no singular shared apex normal).
// Base cap as pyramid()'s (hard edge to the side). Triangles: 2 * segments.
Mesh cone(float radius, float height, int segments);

// Cylinder, axis +Y, from y = -height/2 to +height/2; segments >= 3.
// Side: a bottom and a top ring of segments + 1 vertices (seam duplicated), v = 0 bottom,
// v = 1 top, normal (sin phi, 0, cos phi), tangent (cos phi, 0, -sin phi); each segment is
// two triangles (b_j, b_j+1, t_j+1), (b_j, t_j+1, t_j).
// Caps (hard edges): a centre vertex plus `segments` rim vertices each, fanned; normal
// +-Y, tangent +X, planar UV 0.5 + x / (2 radius) and 0.5 -+ z / (2 radius) (v along
// cross(n, +X): -Z on the top cap, +Z on the bottom cap). Triangles: 4 * segments.
Mesh cylinder(float radius, float height, int segments);

// Square of side `size` in the XZ plane (y = 0) facing +Y; subdivisions >= 0 extra cuts per
// direction, giving (subdivisions + 1)^2 quads of two triangles each on a grid of
// (subdivisions + 2)^2 vertices, rows ordered by v. Normal +Y, tangent +X,
// u = 0.5 + x / size, v = 0.5 - z / size (v along cross(+Y, +X) = -Z).
Mesh plane(float size, int subdivisions);

// Torus around the +Y axis: tube centre circle of majorRadius in the XZ plane, tube radius
// minorRadius (0 < minorRadius < majorRadius, a ring torus); majorSegments, minorSegments
// >= 3. Grid of (majorSegments + 1) x (minorSegments + 1) vertices, both seams duplicated.
// u = phi / 2 pi around the y axis; v = theta / 2 pi around the tube, theta = 0 on the outer
// equator and increasing upward first. Normal cos theta (sin phi, 0, cos phi) +
// sin theta (0, 1, 0); tangent (cos phi, 0, -sin phi).
// Triangles: 2 * majorSegments * minorSegments.
Mesh torus(float majorRadius, float minorRadius, int majorSegments, int minorSegments);

}  // namespace shadelab::geometry
