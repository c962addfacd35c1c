// The ground truth: shading `exact`. Every sample of every pixel casts a ray to the exact
// analytic surface of each draw item's primitive and shades the true normal and tangent
// there with the very call the rasterizers use (brdf.glsl's shadeLight in the frame of
// frame.glsl), so a polygonal render differs from it only by its geometry and its
// interpolation. The reference "image of the true surface".
#pragma once

#include <shadelab/lab/metrics.h>
#include <shadelab/render/backend.h>
#include <shadelab/scene/prepared_scene.h>

#include <glm/vec3.hpp>

#include <cstdint>
#include <optional>

namespace shadelab::lab {

// Conventions, as docs/ARCHITECTURE.md "The pipeline, exactly":
// - Pixel (x, r) of the image (row 0 at the top) is GL window row H-1-r; its samples lie at
//   the MSAA positions of render::samplePattern(samples) from the pixel's bottom-left
//   corner (one sample: the centre). The ray of window point (x_w, y_w) runs from the near
//   to the far plane through it: NDC (2 x_w / W - 1, 2 y_w / H - 1, -1 .. 1) unprojected by
//   inverse(clipFromWorld), so perspective and orthographic cameras need no special case and
//   only the frustum between near and far is seen.
// - Rays are intersected in object space (transformed by inverse(worldFromObject), which
//   leaves the ray parameter unchanged), in double precision.
// - World normal normalize(normalFromObject * n), world tangent normalize(mat3(worldFromObject)
//   * t) with w = +1; the analytic tangents follow geometry/primitives.h: around the +Y axis
//   (cos phi, 0, -sin phi) on the sphere, cylinder and cone sides and the torus; +X on the
//   plane and on caps; on the cube per face (+X face -Z, -X face +Z, +Z +X, -Z -X, +-Y +X).
// - `cull: back` drops hits whose outward normal faces away from the ray (the plane seen from
//   below; insides of closed shapes); `none` keeps them, normals not flipped. A double-sided
//   material's such hits are kept whatever the cull mode, their normal and tangent (w too)
//   negated, as the rasterizers draw its back side (scene/back_sides.h).
// - Colour per sample = emissive + sum over lights of shadeLight, with the cook-torrance
//   energy compensation when the material asks; averaged over the pixel's samples (linear,
//   unclamped). Background: render.background with alpha 0; alpha = covered fraction.
// - Shadows: a light with `shadows` set is blocked (visibility 0) where a ray from the
//   surface point toward it hits any item first: the exact, hard shadow. Lights without
//   `shadows` see everything, as in the rasterizers.
// - Opacity is ignored: every item is opaque.
// - Image-based light (docs/environment.md) is integrated by Monte Carlo: the environment
//   light, and the ambient lights' uniform environment for the physically based models, as
//   integral f(l) L(l) V(l) dl (f / pi for the Phong family; L the map's bilinear radiance,
//   environmentSource; V the occlusion by the scene's own items when the environment light
//   has `shadows`, ambient light never occluded). Each sample draws one direction from the
//   BRDF (a mixture of GGX visible normals, Heitz 2018, at the model's lobe width, and the
//   cosine, weighted by the environment lobes' weights) and one from the map
//   (environment::EnvironmentDistribution), combined by the power heuristic (Veach 1997,
//   section 9.2.4, exponent 2), with randomized quasi-Monte Carlo points (low_discrepancy.h) seeded by
//   the pixel and ExactOptions::seed: the same image for any thread count. A pixel's samples
//   form 16 independent randomizations, and its standard error is that of their 16 means
//   (so it measures the quasi-Monte Carlo error, not a single sample's variance); it takes
//   64 samples, then doubles them until the standard error of its encoded value (the
//   scene's exposure, tone map and sRGB) is below the noise target in every channel, or a
//   stated count.
//   Missed rays show the environment's background as the rasterizers do.
// Supported primitives: uv-sphere and icosphere (both the sphere of their radius), plane,
// cube, cylinder (with caps), cone (with its base) and torus. Any other item (pyramid, a mesh
// file) throws Error(BadInput) naming it.

// The exact surface point a ray hits, in world space.
struct SurfaceHit {
  double t = 0.0;  // ray parameter
  int item = -1;   // index into PreparedScene::items
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f};  // unit, outward (toward the ray on a double-sided material's back)
  glm::vec4 tangent{1.0f, 0.0f, 0.0f, 1.0f};
};

// The nearest hit with t in (tMin, tMax) of the world ray origin + t * direction, after
// culling by scene.render.cull; nullopt when none.
std::optional<SurfaceHit> intersectScene(const scene::PreparedScene& scene, glm::dvec3 origin, glm::dvec3 direction,
                                         double tMin, double tMax);

struct ExactOptions {
  int threads = 0;                    // 0: all hardware threads
  std::uint32_t seed = 0;             // of the Monte Carlo points
  int samples = 0;                    // Monte Carlo samples per pixel; 0: until noiseTarget
  float noiseTarget = 0.5f / 255.0f;  // standard error of the encoded value, each channel
  int maxSamples = 16384;             // with samples = 0: the most a pixel takes
};

// What the Monte Carlo integration did (all zero when the scene needs none).
struct MonteCarloStats {
  bool used = false;
  std::uint64_t samples = 0;  // over all pixels
  double meanSamples = 0.0;   // per pixel that took any
  int maxSamples = 0;
  float meanError = 0.0f;  // the pixels' standard errors (encoded), mean and largest
  float maxError = 0.0f;
  double converged = 1.0;  // the fraction of those pixels below the noise target
};

struct ExactRender {
  render::RenderResult result;  // stats: frameMilliseconds (wall), fragmentInvocations (shaded samples)
  Coverage coverage;            // per pixel: the item most samples hit, and whether they disagree
  // Monte Carlo: per pixel the standard error of its encoded value (the largest channel's)
  // in x and its sample count in y; empty when the scene needs no integration.
  Image noise;
  MonteCarloStats monteCarlo;
};

// Renders `scene` exactly; deterministic: the same image for any thread count (each pixel is
// computed independently).
ExactRender renderExactWithCoverage(const scene::PreparedScene& scene, const ExactOptions& options);
ExactRender renderExactWithCoverage(const scene::PreparedScene& scene, int threads);
render::RenderResult renderExact(const scene::PreparedScene& scene, int threads);

// Whether rendering `scene` exactly integrates image-based light by Monte Carlo: it has an
// environment light, or ambient light and a physically based material.
bool needsMonteCarlo(const scene::PreparedScene& scene);

// Throws Error(BadInput) naming the first item the exact renderer cannot ray cast.
void checkExactSupported(const scene::PreparedScene& scene);

}  // namespace shadelab::lab

namespace shadelab::lab {

// The surface the camera sees through GL window point (xWindow, yWindow) (pixel (x, r) of
// the image, row 0 at the top, has its centre at (x + 0.5, H - 0.5 - r)): the ray and the
// culling renderExact uses; nullopt where it sees the background.
std::optional<SurfaceHit> primaryHit(const scene::PreparedScene& scene, double xWindow, double yWindow);

}  // namespace shadelab::lab
