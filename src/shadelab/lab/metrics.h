// Image metrics of a render against its reference: RMSE, PSNR, maximum error, SSIM, FLIP, the
// highlight's peak value and position, each over the whole image, the interior and the
// silhouette band; and the error heat map.
//
// Units. RMSE, PSNR, maximum error and SSIM compare display-encoded values in [0, 1]: both
// images go through the scene's output transform (exposure, tone map, clamp, sRGB encoding:
// core's applyOutputTransform) first, so they measure what a viewer sees, and PSNR's peak is
// 1. The highlight is measured on linear luminance before tone mapping, so a highlight that
// the display clamps is still measured.
#pragma once

#include <shadelab/core/image.h>
#include <shadelab/scene/scene.h>

#include <glm/vec2.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace shadelab::lab {

// One byte per pixel, row-major with row 0 at the top, non-zero = selected. Empty: every pixel.
using Mask = std::vector<std::uint8_t>;

// What covers each pixel of the reference: `label` the item (-1: background), `mixed` 1
// where the pixel's samples do not all agree (a partly covered pixel).
struct Coverage {
  int width = 0;
  int height = 0;
  std::vector<int> label;
  std::vector<std::uint8_t> mixed;
};

// Label 0 where alpha >= 0.5 and -1 elsewhere, mixed where 0 < alpha < 1: the coverage of
// an image that carries no item labels.
Coverage coverageFromAlpha(const Image& image);

inline constexpr float kSilhouetteBandRadius = 2.0f;

// The silhouette band: pixels within `bandRadius` pixels (Euclidean distance between pixel
// centres) of a coverage edge of the reference, where an edge pixel is a mixed pixel or one
// whose label differs from a 4-neighbour's (both sides of the edge). The interior: covered
// pixels (label >= 0) outside the band. Background outside the band is in neither.
struct Regions {
  Mask interior;
  Mask silhouette;
};
Regions makeRegions(const Coverage& coverage, float bandRadius = kSilhouetteBandRadius);

// The output transform of `settings` applied to a copy: RGB in [0, 1], alpha kept.
Image displayEncoded(const Image& linear, const scene::RenderSettings& settings);

// Over the RGB channels of the masked pixels of two same-sized images.
double meanSquaredError(const Image& a, const Image& b, const Mask& mask = {});
double rootMeanSquaredError(const Image& a, const Image& b, const Mask& mask = {});
// 10 log10(1 / MSE) (peak 1); +infinity for identical images.
double peakSignalToNoise(const Image& a, const Image& b, const Mask& mask = {});
double maxAbsError(const Image& a, const Image& b, const Mask& mask = {});

// SSIM (Wang, Bovik, Sheikh, Simoncelli 2004, "Image Quality Assessment: From Error
// Visibility to Structural Similarity", eq. 13) of the luma Y' = luminance() weights on the
// display-encoded RGB, with the paper's 11x11 Gaussian window (sigma 1.5), K1 = 0.01,
// K2 = 0.03 and L = 1. Near the border the window is cut to the image and renormalized, so
// every pixel has a value. Returns the SSIM map in a width x height vector.
std::vector<float> ssimMap(const Image& a, const Image& b);
inline constexpr float kSsimK1 = 0.01f;
inline constexpr float kSsimK2 = 0.03f;
inline constexpr int kSsimRadius = 5;
inline constexpr float kSsimSigma = 1.5f;
// Mean of the SSIM map over the mask (1 for identical images).
double structuralSimilarity(const Image& a, const Image& b, const Mask& mask = {});

// The highlight of a linear image in a mask: the peak linear luminance among covered pixels
// (alpha > 0) and its position, the centroid of the pixel centres whose luminance is within
// 1% of the peak (so a flat-shaded plateau counts at its middle, not at its first pixel).
struct Highlight {
  bool found = false;
  double peak = 0.0;
  glm::dvec2 position{0.0};
};
inline constexpr double kHighlightPlateau = 0.99;
Highlight findHighlight(const Image& linear, const Mask& mask = {});

struct RegionMetrics {
  std::size_t pixels = 0;
  double rmse = 0.0;
  double psnr = 0.0;  // dB; +infinity when the region matches exactly
  double maxError = 0.0;
  double ssim = 1.0;
  double flip = 0.0;           // mean LDR-FLIP (flip.h); NaN where unknown (results of older versions)
  double peakReference = 0.0;  // linear luminance
  double peakTest = 0.0;
  double peakError = 0.0;  // (test - reference) / reference; 0 without a highlight
  double peakShift = 0.0;  // pixels between the highlights' positions
};

struct Comparison {
  RegionMetrics all;
  RegionMetrics interior;
  RegionMetrics silhouette;
};

// Every metric of `test` against `reference` (both linear, as the renderers return them).
// FLIP reads the display-encoded images as sRGB.
Comparison compareImages(const Image& referenceLinear, const Image& testLinear, const Regions& regions,
                         const scene::RenderSettings& settings);

// The heat map of |test - reference| (the largest channel difference of two display-encoded
// images), scaled so that `fullScale` and above map to the top of the colour map: matplotlib's
// "inferno" (van der Walt & Smith 2015), sampled at 9 stops and interpolated linearly. RGB in
// [0, 1], already display-encoded (write it as PNG as is); alpha 1.
inline constexpr float kHeatMapFullScale = 0.1f;
Image errorHeatMap(const Image& referenceDisplay, const Image& testDisplay, float fullScale = kHeatMapFullScale);
// The colour map itself, t in [0, 1] (clamped).
glm::vec3 heatColor(float t);

}  // namespace shadelab::lab
