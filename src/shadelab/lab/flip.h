// LDR-FLIP (Andersson, Nilsson, Akenine-Moller, Oskarsson, Astrom, Fairchild 2020, "FLIP: A
// Difference Evaluator for Alternating Images", Proc. ACM Comput. Graph. Interact. Tech.
// 3(2), article 15): a per-pixel error in [0, 1] approximating the difference a viewer sees
// when flipping between a test image and its reference, implemented from the paper.
//
// Inputs: display-encoded sRGB values in [0, 1] (clamped), alpha ignored. The viewing
// condition is the paper's default: a 0.7 m wide 3840-pixel monitor seen from 0.7 m,
// kFlipPixelsPerDegree = 0.7 * 3840 / 0.7 * pi / 180 = 67.02 pixels per degree.
//
// Colour pipeline (paper section 4):
//   1. sRGB -> linear RGB (IEC 61966-2-1) -> CIE XYZ (D65) -> YyCxCz, the linear opponent space
//      of S-CIELAB: Yy = 116 Y/Yn - 16, Cx = 500 (X/Xn - Y/Yn), Cz = 200 (Y/Yn - Z/Zn), with
//      the white (Xn, Yn, Zn) the XYZ of linear RGB (1, 1, 1).
//   2. Each channel convolved with its contrast sensitivity function, in the spatial domain a
//      sum of two Gaussians, g(r) = a1 sqrt(pi/b1) exp(-pi^2 r^2 / b1) + a2 sqrt(pi/b2)
//      exp(-pi^2 r^2 / b2), r in degrees; (a1, b1, a2, b2) = (1, 0.0047, 0, 1e-5) for Yy,
//      (1, 0.0053, 0, 1e-5) for Cx, (34.1, 0.04, 13.5, 0.025) for Cz; the kernels reach
//      ceil(3 sqrt(0.04 / (2 pi^2)) ppd) pixels and are normalized to sum 1; the image is
//      extended by its edge values.
//   3. Back to linear RGB, clamped to [0, 1], to CIELAB (same white), Hunt-adjusted
//      (a* and b* times 0.01 L*), and compared with HyAB: |dL| + sqrt(da^2 + db^2).
//   4. Compressed, dE^qc with qc = 0.7, and redistributed against cmax = (HyAB between
//      Hunt-adjusted green and blue)^qc: dE / (pc cmax) * pt below pc cmax, else
//      pt + (dE - pc cmax) / (cmax - pc cmax) (1 - pt); pc = 0.4, pt = 0.95. Result dEc.
// Feature pipeline (section 5), on the unfiltered normalized achromatic channel
// (Yy + 16) / 116 = Y / Yn:
//   5. Edges: the first derivative of a Gaussian of sigma = 0.5 w ppd (w = 0.082 degrees),
//      points: its second derivative ((x^2 / sigma^2 - 1) times the Gaussian), each over
//      ceil(3 sigma) pixels, positive weights normalized to sum 1 and negative ones to -1,
//      applied along x and along y (edge-extended image); per pixel the magnitudes |(gx, gy)|.
//   6. dEf = (max(| |edges_ref| - |edges_test| |, | |points_ref| - |points_test| |) / sqrt(2))^qf,
//      qf = 0.5.
// FLIP = dEc^(1 - dEf).
#pragma once

#include <shadelab/core/image.h>

#include <vector>

namespace shadelab::lab {

inline constexpr double kFlipPixelsPerDegree = 0.7 * 3840.0 / 0.7 * 3.14159265358979323846 / 180.0;

// The FLIP map of `test` against `reference` (same size), width * height values in [0, 1],
// row-major with row 0 at the top.
std::vector<float> flipMap(const Image& reference, const Image& test, double pixelsPerDegree = kFlipPixelsPerDegree);

// The two halves of the map, for tests and for reading a result: dEc (colour, step 4) and
// dEf (features, step 6).
std::vector<float> flipColorDifference(const Image& reference, const Image& test,
                                       double pixelsPerDegree = kFlipPixelsPerDegree);
std::vector<float> flipFeatureDifference(const Image& reference, const Image& test,
                                         double pixelsPerDegree = kFlipPixelsPerDegree);

}  // namespace shadelab::lab
