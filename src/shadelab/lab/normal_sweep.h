// The normals sweep (sweep.h): vertex-normal weighting (geometry/normals.h: mean, area,
// angle) x crease angle x tessellation, under Gouraud and Phong shading, against the exact
// image on analytic shapes and, for meshes from files, against their finest tessellation.
//
// A mesh file has no analytic surface; its stand-in is the Loop subdivision limit surface of
// the file's welded triangles (geometry/subdivision.h). Level k is the file's mesh subdivided
// k times with every vertex moved onto the limit surface (level 0: the file's own vertices,
// moved), so all levels sample one smooth surface, as the sphere's tessellations sample the
// sphere. The sweep's levels are those with at most --max-triangles triangles (at most
// --tessellation of them); the reference is the next level, shaded per pixel with the limit
// surface's exact normals at its vertices, on the CPU backend. The report says so. Loop's
// limit surface is smooth everywhere (it rounds a file's sharp edges), so on a mesh a crease
// angle is measured against a smooth surface; the analytic cube and cylinder carry the
// hard edges.
#pragma once

#include <shadelab/lab/sweep.h>

#include <filesystem>

namespace shadelab::lab {

// A subject for a mesh file (OBJ, glTF): its meshes merged in world space and welded
// (geometry::weldPositions), framed by scene::frameBounds from the default orbit and lit by
// a three-point rig of directional lights (key, fill, rim) plus ambient 0.08, placed
// relative to the camera, with the built-in sphere's material; named after the file's stem.
// Throws Error(BadInput) as import::loadModel does.
Subject meshSubject(const std::filesystem::path& file);

}  // namespace shadelab::lab
