// Energy of the GGX specular lobe: its single-scattering directional albedo E_ss and the
// multiple-scattering compensation that brdf.glsl's evalCookTorrance applies.
#pragma once

#include <vector>

namespace shadelab::shading {

// Side of the E_ss table: samples at NoV = i / (size - 1) and roughness = j / (size - 1).
inline constexpr int kGgxAlbedoTableSize = 32;

// Samples used per table entry (Hammersley points, GGX visible normals importance sampled).
inline constexpr int kGgxAlbedoTableSamples = 8192;

// E_ss(NoV, roughness) = integral over l of D * V * (n.l) with F = 1: the fraction of light
// the single-scattering GGX lobe of evalCookTorrance (glTF 2.0 Appendix B: alpha =
// roughness^2, height-correlated Smith) reflects toward all directions when seen from a
// direction with n.v = NoV. Computed directly by importance sampling GGX visible normals
// (integrateGgxSpecularAlbedo); the table entries below are exactly this.
float integrateGgxSpecularAlbedo(float NoV, float roughness, int samples);

// E_ss bilinearly interpolated from the table; NoV and roughness are clamped to [0, 1]. The row NoV = 0 holds the value at NoV = 1e-4.
float ggxSpecularAlbedo(float NoV, float roughness);

// brdf.glsl's ggxEnergyCompensationFactor of ggxSpecularAlbedo: the value the backends store
// in SurfaceMaterial::energyCompensation, so that the specular lobe becomes
// f_ss (1 + F0 (1 / E_ss - 1)) (see evalCookTorrance).
float ggxEnergyCompensation(float NoV, float roughness);

// The whole E_ss table, size x size floats, row-major with NoV varying fastest: entry
// (i, j) at [j * size + i] is E_ss(i / (size - 1), j / (size - 1)). The GL backend uploads it
// as the A of its tables' layer 0 (width = NoV, height = roughness; shaders/gl/dfg.glsl).
// Integrated by the build (see table_build.h), so reading it costs nothing.
const std::vector<float>& ggxSpecularAlbedoTable(int* size);
// The table integrated now: what the build stores as ggxSpecularAlbedoTable.
std::vector<float> computeGgxSpecularAlbedoTable();

}  // namespace shadelab::shading
