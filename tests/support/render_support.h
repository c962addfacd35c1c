// Test helpers that render (link the render layer).
#pragma once

#include "support/test_support.h"

#include <shadelab/render/cpu/bvh.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene.h>

#include <glm/vec3.hpp>

#include <optional>
#include <vector>

namespace shadelab::test {

// The cross-backend criterion (docs/ARCHITECTURE.md): the mean absolute difference
// of the encoded GL and CPU images at most 0.5/255, at least 99.5% of the pixels within 2/255.
constexpr double kCrossBackendMeanTolerance = 0.5 / 255.0;
constexpr double kCrossBackendPixelTolerance = 2.0 / 255.0;
constexpr double kCrossBackendFractionWithin = 0.995;

// The one Renderer (one GL context, made on first use) of the test binary.
render::Renderer& sharedRenderer();

// Renders `scene` on `backend` and returns the output as written to a PNG (tone mapped,
// encoded per scene.render.encoding, values in [0, 1]) and the linear image, with
// sharedRenderer().
struct Rendered {
  Image encoded;
  Image linear;
  render::RenderStats stats;
};
Rendered renderScene(const scene::Scene& scene, render::BackendKind backend = render::BackendKind::Gl,
                     const render::RenderOptions& options = {});

// What each pixel's centre sees through `scene`'s camera, row by row from the top: the
// nearest triangle of `bvh` (built from `scene`), its point and its geometric normal turned
// toward the camera; nothing where the ray misses.
struct SurfaceHit {
  glm::vec3 point;
  glm::vec3 normal;
};
std::vector<std::optional<SurfaceHit>> surfaceSeenByEachPixel(const scene::PreparedScene& scene,
                                                              const render::cpu::Bvh& bvh);

}  // namespace shadelab::test
