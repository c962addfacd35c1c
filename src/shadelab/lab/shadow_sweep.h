// The shadows sweep: shadow filter x map size x bias settings (scene/shadow_setup.h,
// shaders/shading/shadow.glsl) against the exact shadow of the light as the area light PCSS
// stands for: a sphere of radius `light_size` (directional lights: a cone of angular radius
// atan(light_size)), its visibility ray cast against the analytic shapes from the point each
// pixel centre sees, samples^2 stratified rays (Shirley & Chiu 1997's concentric map of the
// disc the light presents to the point). The hard filter's ideal is that shadow's umbra and
// penumbra mid-line; PCF's width is its kernel's; PCSS aims at the penumbra itself.
//
// A subject has exactly one light with `shadows` (the sweep sets its filter, map size and
// bias per cell). What a render's shadow is: with S the render, U the same render without
// the light's shadows and U0 with that light switched off (linear luminance), the visibility
// is v = (S - U0) / (U - U0), the factor every shading frequency multiplies the light's
// contribution by; it is read where U - U0 > 1e-3 and the exact surface faces the light
// (n . l > 0.1, as docs/shadows.md's comparisons: at grazing light the shadow map's bias and
// the exact surface disagree by definition). The reference image is U0 + v_exact (U - U0) of
// the same backend, so PSNR, SSIM and FLIP measure the shadow's error alone.
#pragma once

#include <shadelab/lab/metrics.h>
#include <shadelab/lab/sweep.h>
#include <shadelab/scene/prepared_scene.h>

#include <string>
#include <vector>

namespace shadelab::lab {

// "cube" and "sphere" resting on a floor under a spot light with PCSS light_size 0.3.
std::vector<Subject> shadowSubjects();

// "iou", "penumbra_px", "penumbra_reference_px", "acne", "peter_panning", "contact_pixels".
std::vector<std::string> shadowMeasureNames();

// The exact visibility per pixel (row-major, row 0 at the top; NaN where nothing is seen) of
// the scene's light with `shadows` (Error(Usage) unless there is exactly one), the distance
// from the seen point to the nearest occluder along the ray to the light's centre (infinity
// when none) and the contact radius there: a quarter of that occluder's bounding radius (its
// mesh's bounds in world space).
struct ExactShadow {
  int width = 0, height = 0;
  std::vector<float> visibility;
  std::vector<float> occluderDistance;
  std::vector<float> contactRadius;
  std::vector<float> facing;  // n . l toward the light's centre at the seen point, 0 where nothing is seen
  Coverage coverage;          // the item each pixel centre sees
};
ExactShadow exactShadow(const scene::PreparedScene& scene, int samplesPerSide, int threads);

// The measures of a test visibility map against the exact one over `compared` pixels:
// - iou: intersection over union of the shadows (v < 0.5), 1 when both are empty;
// - penumbra widths (px): the pixels with 0.1 < v < 0.9 over the length of the shadow's
//   boundary (pixels of v < 0.5 with a compared 4-neighbour of v >= 0.5), of the test and of
//   the reference;
// - acne: the fraction of reference-lit pixels (v_ref >= 0.95) the test darkens by more than
//   0.25;
// - peter_panning: the fraction of contact pixels (v_ref <= 0.05 with the occluder within the
//   contact radius) the test lightens by more than 0.25; contact_pixels their count.
struct ShadowMeasures {
  double iou = 1.0;
  double penumbra = 0.0;
  double penumbraReference = 0.0;
  double acne = 0.0;
  double peterPanning = 0.0;
  double contactPixels = 0.0;
};
ShadowMeasures measureShadow(const ExactShadow& exact, const std::vector<float>& test, const Mask& compared);

}  // namespace shadelab::lab
