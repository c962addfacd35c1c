// The environment sweep: image-based light's real-time approximation (split-sum prefiltered
// radiance and the DFG LUT for the specular lobes, irradiance from the map's irradiance level
// or from order-2 spherical harmonics; docs/environment.md) against the exact renderer's
// Monte Carlo answer (lab/exact.h), per model x roughness x metallic x environment x
// irradiance source x backend. Subjects: "sphere" (one unit sphere, orthographic, lit by the
// environment alone, no background) and "chart", the accuracy chart of issue 18: twelve
// spheres, grey, gold and blue at roughness 0.05, 0.3, 0.6, 1.0, each keeping its own
// material (the sweep's models, roughness and metallic do not apply to it). A scene file of
// analytic primitives is a subject too: its lights are replaced by the environment and its
// items take the sweep's materials.
//
// Errors are measured as a viewer sees them: both images through the scene's output transform
// (exposure, tone map, sRGB), the largest channel's |difference| in 1/255 units, over the
// interiors (covered pixels 2 px or more from a silhouette, metrics.h), split where split
// sum is known to fail: the centre (n.v >= 0.7) and the grazing rim (n.v < 0.3), n the exact
// surface's normal and v the direction to the eye.
#pragma once

#include <shadelab/core/image.h>
#include <shadelab/environment/equirect.h>
#include <shadelab/lab/metrics.h>
#include <shadelab/lab/sweep.h>
#include <shadelab/scene/scene.h>

#include <string>
#include <vector>

namespace shadelab::lab {

// "sphere" and "chart" (above).
std::vector<Subject> environmentSubjects();
inline constexpr const char* kChartSubject = "chart";

// "mean", "p99", "max" (interior), "centre_mean" (interior, n.v >= 0.7), "grazing_mean"
// (n.v < 0.3, on the pixels both images cover: the rim lies mostly in the silhouette band),
// "signed_mean" (real time minus exact, > 0 where real time is brighter), all sRGB 1/255;
// "exact_noise" (the exact image's mean standard error, 1/255), "exact_samples" (per covered
// pixel), "sun_share" (the share of the environment's power that its brightest 1% of solid
// angle sends: 0.01 for the uniform furnace, near 1 for a sky with a direct sun).
std::vector<std::string> environmentMeasureNames();

// The short name of an environment in keys, labels and file names: a file's stem
// ("royal_esplanade_1k"), a preset's name.
std::string environmentLabel(const std::string& environment);
bool isEnvironmentFile(const std::string& environment);

// The light of a cell: `environment` (a preset name or a file) alone, no background.
scene::Light environmentLight(const std::string& environment, bool shIrradiance);

// The material of a cell of `model`: cook-torrance grey (0.5, dielectric) blended to gold
// (metal-gold's F0) by `metallic`; the other models take their lobe from the roughness r
// (alpha = max(r^2, 0.01)): Blinn-Phong and Kajiya-Kay exponent 2 / alpha^2 - 2 (at most
// 10000; Phong a quarter of it), Ward's slopes alpha, Ashikhmin-Shirley's exponents as
// Blinn-Phong's, Oren-Nayar's sigma r; grey 0.5 diffuse (0.45 where a specular term adds),
// specular 0.3 (Ashikhmin-Shirley's Rs 0.04). Compensation off: the split sum alone.
scene::Material environmentMaterial(int model, float roughness, float metallic);

// Loads every environment file of an environment sweep (a no-op for other kinds), so that a
// missing or malformed one fails before anything is written: Error(BadInput) naming it.
void loadSweepEnvironments(const SweepConfig& config);

// What the errors are computed from, for tests: the largest channel's |test - reference| of
// two display-encoded images in 1/255 units over `mask`.
struct ErrorStats {
  std::size_t pixels = 0;
  double mean = 0.0;
  double p99 = 0.0;
  double max = 0.0;
  double signedMean = 0.0;  // mean over the pixels of the channels' mean (test - reference)
};
ErrorStats errorStats(const Image& referenceDisplay, const Image& testDisplay, const Mask& mask);

// The share of the power of `map` (radiance times solid angle, luminance) that its brightest
// `fraction` of solid angle sends.
double brightestShare(const environment::EquirectMap& map, double fraction);

}  // namespace shadelab::lab
