// The directional albedo of KHR_materials_sheen's lobe (brdf.glsl's sheenLobe), the E(x) of
// the extension's albedo scaling, integrated here once. Shared by both backends: C++ calls
// sheenAlbedo, which brdf.glsl declares; the GL backend uploads the table
// (shaders/gl/dfg.glsl reads it with the same bilinear weights).
#pragma once

#include <vector>

namespace shadelab::shading {

// Side of the table: samples at NoV = i / (size - 1) and sheen roughness = j / (size - 1).
inline constexpr int kSheenAlbedoTableSize = 32;

// E(NoV, sheenRoughness) = integral over the hemisphere of l of sheenLobe (D_Charlie V_Charlie
// (n.l), sheen colour 1): what the sheen reflects of a uniform radiance of 1. A midpoint rule
// over the half vector h (dl = 4 (v.h) dh), `steps` polar angles by `steps` azimuths, in
// double precision around brdf.glsl's D_Charlie and charlieLambda; the polar angles cover
// only where D_Charlie exceeds 1e-7 of its peak, a band under the horizon for small alpha.
// Within 0.5% of max(E, 1) of a converged quadrature (the most at grazing views of low
// roughness, where the visibility term falls steeply toward the horizon). NoV in (0, 1].
double integrateSheenAlbedo(float NoV, float sheenRoughness, int steps);

// The steps of the table's entries.
inline constexpr int kSheenAlbedoTableSteps = 64;

// The table, size x size floats, row-major with NoV varying fastest: entry (i, j) at
// [j size + i] is integrateSheenAlbedo(i / (size - 1), j / (size - 1)); the row NoV = 0
// holds the value at NoV = 1e-4. Integrated by the build (see table_build.h), so reading it
// costs nothing. The GL backend uploads it as the R of its tables' layer 1 (width = NoV,
// height = roughness; shaders/gl/dfg.glsl).
const std::vector<float>& sheenAlbedoTable(int* size);
// The table integrated now: what the build stores as sheenAlbedoTable.
std::vector<float> computeSheenAlbedoTable();

// brdf.glsl's sheenAlbedo, in C++: the table bilinearly interpolated (NoV and roughness
// clamped to [0, 1]).
float sheenAlbedo(float NoV, float sheenRoughness);

}  // namespace shadelab::shading
