// The split-sum "DFG" terms of image-based lighting (Karis 2013, "Real Shading in Unreal
// Engine 4"), integrated here once: what the cook-torrance lobe of brdf.glsl reflects of a
// uniform environment, split so that the Fresnel colour F0 and the diffuse colour can be
// applied per pixel. Shared by both backends (the GL backend uploads the table; C++ calls
// dfgTerms, which brdf.glsl declares) and used by shaders/shading/environment.glsl.
#pragma once

#include <shadelab/shading/glsl_compat.h>
#include <shadelab/shading/table_lookup.h>

#include <vector>

namespace shadelab::shading {

// Side of the table: samples at NoV = i / (size - 1) and roughness = j / (size - 1).
inline constexpr int kDfgTableSize = 32;
// Samples per entry: Hammersley points, GGX visible normals for A and B, cosine for C.
inline constexpr int kDfgTableSamples = 2048;

// For a view with n.v = NoV and perceptual roughness r (alpha = ggxAlpha(r)), with
// Fc = (1 - v.h)^5 (the Schlick weight) and l over the hemisphere:
//   A = integral of (1 - Fc) D V (n.l) dl,     B = integral of Fc D V (n.l) dl,
//   C = 1/pi integral of (1 - Fc) (n.l) dl     (independent of r),
// D and V being brdf.glsl's D_GGX and V_SmithGGXCorrelated. Then the specular lobe with
// Schlick Fresnel reflects F0 A + B of a uniform radiance of 1 (A + B = E_ss, the single-
// scattering albedo), and the diffuse lobe (1 - F) c_diff / pi reflects c_diff (1 - F0) C,
// exactly: 1 - F = (1 - F0)(1 - Fc). NoV must be in (0, 1].
vec3 integrateDfg(float NoV, float roughness, int samples);

// The table, size x size RGB triples (A, B, C), row-major with NoV varying fastest: entry
// (i, j) at [3 (j size + i)] is integrateDfg(i / (size - 1), j / (size - 1)); the row
// NoV = 0 holds the value at NoV = 1e-4. Integrated by the build (computeDfgTable; see
// table_build.h), so reading it costs nothing. The GL backend uploads it as the RGB of its
// tables' layer 0 (width = NoV, height = roughness; shaders/gl/dfg.glsl).
const std::vector<float>& dfgTable(int* size);
// The table integrated now: what the build stores as dfgTable.
std::vector<float> computeDfgTable();

// The table bilinearly interpolated (NoV and roughness clamped to [0, 1]): the C++ side of
// the dfgTerms that shaders/shading/brdf.glsl declares (shaders/gl/dfg.glsl is the GLSL
// side, a bilinear texture lookup of the same numbers).
vec3 dfgTerms(float NoV, float roughness);

// dfgTerms read from `table` = dfgTable(...).data(): inline, for loops over many lookups
// (indexed from `table` by an int, the form GCC vectorizes into gathers).
inline vec3 dfgTermsFrom(const float* table, float NoV, float roughness) {
  return bilinearTableLookup(kDfgTableSize, NoV, roughness, [&](int i, int j) {
    const int k = 3 * (j * kDfgTableSize + i);
    return vec3(table[k], table[k + 1], table[k + 2]);
  });
}

}  // namespace shadelab::shading
