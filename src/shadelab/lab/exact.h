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
// Supported primitives: uv-sphere and icosphere (both the sphere of their radius), plane,
// cube, cylinder (with caps), cone (with its base) and torus. Any other item (pyramid, a mesh
// file) throws Error(BadInput) naming it.

// The exact surface point a ray hits, in world space.
struct SurfaceHit {
  double t = 0.0;          // ray parameter
  int item = -1;           // index into PreparedScene::items
  glm::vec3 position{0.0f};
  glm::vec3 normal{0.0f};  // unit, outward (toward the ray on a double-sided material's back)
  glm::vec4 tangent{1.0f, 0.0f, 0.0f, 1.0f};
};

// The nearest hit with t in (tMin, tMax) of the world ray origin + t * direction, after
// culling by scene.render.cull; nullopt when none.
std::optional<SurfaceHit> intersectScene(const scene::PreparedScene& scene, glm::dvec3 origin,
                                         glm::dvec3 direction, double tMin, double tMax);

struct ExactRender {
  render::RenderResult result;  // stats: frameMilliseconds (wall), fragmentInvocations (shaded samples)
  Coverage coverage;            // per pixel: the item most samples hit, and whether they disagree
};

// Renders `scene` exactly on `threads` threads (0: all hardware threads); deterministic: the
// same image for any thread count (each pixel is computed independently).
ExactRender renderExactWithCoverage(const scene::PreparedScene& scene, int threads);
render::RenderResult renderExact(const scene::PreparedScene& scene, int threads);

// Throws Error(BadInput) naming the first item the exact renderer cannot ray cast.
void checkExactSupported(const scene::PreparedScene& scene);

}  // namespace shadelab::lab

namespace shadelab::lab {

// The surface the camera sees through GL window point (xWindow, yWindow) (pixel (x, r) of
// the image, row 0 at the top, has its centre at (x + 0.5, H - 0.5 - r)): the ray and the
// culling renderExact uses; nullopt where it sees the background.
std::optional<SurfaceHit> primaryHit(const scene::PreparedScene& scene, double xWindow, double yWindow);

}  // namespace shadelab::lab
