// The CPU backend's reference path (`--isa scalar`, CpuIsa::Scalar): the pipeline of
// docs/ARCHITECTURE.md ("The pipeline, exactly") as plain code, one triangle and one pixel at
// a time, in the manner of tinyrenderer's our_gl.cpp: a vertex shader, a triangle shader and
// a fragment shader named after the GL stage files, a rasterizer that tests every sample of
// the triangle's box, no tiles, threads, bins, lanes or vector code. It shares with the fast
// paths what defines the rules (the frame's steps and shading paths, clipping, the fixed-point
// triangle setup and its top-left rule, the depth plane, the sample pattern, the shading and
// texture formulas) and nothing of how they are made fast, so the fast paths are tested
// against it (reference_test.cpp). Internal.
#pragma once

#include <shadelab/render/cpu/pipeline.h>

namespace shadelab::render::cpu {

// Draws the frame's steps (prepared as for the fast paths) into `image` (linear RGBA, row 0
// the top; `writeCounts` as RenderResult's when not null), or in the shadow pass
// (frame.shadowPass) the light depths into the map layer `texels` (row y at texels + y *
// rowStride), adding what it draws to `stats`.
void drawReference(const FrameContext& frame, Image* image, Image* writeCounts, float* texels, std::size_t rowStride,
                   RenderStats& stats);

}  // namespace shadelab::render::cpu
