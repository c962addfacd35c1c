// The CPU reference rasterizer: the pipeline of docs/ARCHITECTURE.md ("The pipeline,
// exactly") in C++, with the same fixed-point coverage, fill rule, depth convention, MSAA
// sample positions, blending and shading code (shaders/shading/brdf.glsl) as the GL backend.
#pragma once

#include <shadelab/render/backend.h>

#include <memory>
#include <vector>

namespace shadelab::render::cpu {

// Renders prepared scenes on the CPU, keeping its frame buffers (sample tiles, transformed
// vertices, bins) and thread arena from frame to frame, so that repeated frames allocate
// only the returned image (nothing at all with the overload that reuses a result). One
// frame at a time per CpuRenderer; separate renderers may render concurrently.
//
// The image is linear RGBA (row 0 at the top, not tone mapped): background =
// scene.render.background with alpha 0; opaque items (render::drawOrder's non-blended steps)
// write alpha 1; blended steps (material opacity < 1, in drawOrder's back-to-front order)
// blend colour = src a + dst (1 - a) and alpha = a + dst_a (1 - a) with a = opacity, testing
// depth without writing it (GL's glBlendFuncSeparate(SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ONE,
// ONE_MINUS_SRC_ALPHA)); samples are averaged per pixel.
// Deterministic: the same image for any options.threads (0 = all hardware threads), and the
// same for both options.strategy values (Tiled: edge functions over 64x64 tiles; Scanline:
// the thesis's per-scanline DDA and bilinear interpolation, eqs. 4-17..4-23).
// With options.countWrites, result.writeCounts holds in .x, per pixel, the largest number
// of times any of its samples was written.
// Shadows (docs/shadows.md) as the GL backend casts them: each light's map layers rendered
// by this rasterizer (scene::computeShadowSetup's matrices, every item, no culling, storing
// shading::shadowDepth), looked up with shading::ShadowSampler where the lighting is (flat:
// at the centroid with the face normal; gouraud: per vertex with its normal; phong: per
// pixel with the triangle's face normal); filter "exact" casts shadow rays (ExactShadows),
// its BVH kept from frame to frame while the items' meshes and transforms are unchanged.
// The statistics count the shadow pass too (as GL's queries span it).
// Throws Error(Usage) for shading `exact` (the lab's ray caster, not a raster mode);
// samples other than 1, 2, 4, 8 or a size outside [1, 16384] trip SHADELAB_ASSERT.
class CpuRenderer {
 public:
  CpuRenderer();
  ~CpuRenderer();
  CpuRenderer(const CpuRenderer&) = delete;
  CpuRenderer& operator=(const CpuRenderer&) = delete;

  RenderResult render(const scene::PreparedScene& scene, const RenderOptions& options);
  // As render(), into `result`, reusing its image's memory when the size is unchanged.
  void render(const scene::PreparedScene& scene, const RenderOptions& options, RenderResult& result);
  // The shadow maps a render of `scene` uses, as gl::GlRenderer::shadowMapImages gives them:
  // one image per layer (scene::shadowLayerNames), map_size square, grey = the stored depth,
  // row 0 the top of the light's view. Empty without maps (exact lights have none).
  std::vector<Image> shadowMapImages(const scene::PreparedScene& scene, const RenderOptions& options = {});

 private:
  struct State;
  void beginFrame(int threads);
  // The frame's shadow setup, its maps (the shadow pass) and, unless mapsOnly, the BVH of
  // filter exact; the shadow pass's counts are added to `stats`.
  void prepareShadows(const scene::PreparedScene& scene, const RenderOptions& options, bool mapsOnly,
                      RenderStats& stats);
  std::unique_ptr<State> m_state;
};

// One frame with a renderer of its own (CpuRenderer::render; buffers are not kept).
RenderResult renderCPU(const scene::PreparedScene& scene, const RenderOptions& options);

}  // namespace shadelab::render::cpu
