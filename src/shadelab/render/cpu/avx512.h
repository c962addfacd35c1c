// The CPU backend's hand-written AVX-512 code, all of it (avx512.cpp). Each function names
// the portable function it must equal, and does: the same values, bit for bit, from the
// same operations in the same order (never contracted into FMAs where the portable code is
// not), only faster. They run in frames whose FrameContext::isa is Avx512 (the CPU has it:
// isa.h); tests hold each to its portable twin (cpu_backend_test.cpp, shade_kernel_test.cpp).
// Internal.
#pragma once

#include <shadelab/render/cpu/raster.h>

#include <cstddef>
#include <cstdint>

namespace shadelab::render::cpu::avx512 {

// = windowVertices (vertex_stage.cpp) for the first count / 16 * 16 vertices, 16 a vector;
// returns how many it did.
std::size_t windowVertices(const glm::vec3* positions, std::size_t count, const glm::mat4& worldFromObject,
                           const glm::mat4& clipFromWorld, const Viewport& viewport, WindowVertex* out);

// The setup triangles of 16 consecutive triangles, made where setup is simple, which it is
// for nearly every triangle of a mesh seen whole: one sample per pixel, the three vertices in
// the window, a front face that the cull mode keeps (no swap), and either tiny (its coverage
// found here, in 32-bit integers) or a box of more than 8 pixels (kept without a sample
// test). Such a lane's setup triangle is setupTriangle's (primitive_setup.cpp), bit for bit;
// a lane whose triangle is culled, has zero area or covers no sample is dropped; any other
// lane is left to setupTriangle. There is no branch per triangle: on a dense mesh, whether a
// triangle faces the eye and covers a pixel's sample changes from one triangle to the next.
struct SetupBlock {
  // Lane l = 4 L + j's setup triangle in SetupTriangle's layout, 16 bytes at a time: its
  // words 4 g .. 4 g + 3 are piece[g][j][4 L .. 4 L + 3] (a transpose of the lanes' words, so
  // that a kept lane is copied in six 16-byte moves instead of 24 of 4 bytes).
  alignas(64) std::uint32_t piece[6][4][16];
  alignas(64) std::uint32_t vertex[3][16];  // its frame vertex indices
  alignas(64) std::uint32_t tileRect[16];   // its tile rectangle (as ChunkBuilder::keepLast packs it)
  std::uint32_t kept = 0;                   // lanes set up here
  std::uint32_t scalar = 0;                 // lanes for setupTriangle
};
// Triangles indices[3 l .. 3 l + 2] (+ base: frame vertex indices) for l < 16.
void setupTriangles(const FrameContext& frame, const std::uint32_t* indices, std::uint32_t base, CullFace cull,
                    SetupBlock& out);

// = the tiled rasterizer's smallBoxFragments (raster_tiled.cpp) for a one-sample triangle
// whose vertices span under 64 pixels both ways (its box has at most 64 columns), a row as
// one, two or four 16-lane vectors (or two or four narrow rows a vector): the same
// coverage, depths and fragment list, in the same order. Depths are written where they pass
// with `writeDepth`. Returns the list's length.
int boxFragments(const SetupTriangle& tri, const EdgeEquations& e, glm::ivec2 sample, const TileBox& box,
                 bool writeDepth, TileBuffer& tile);
// The same box with its passing pixels' colours written as `color` and their depths, counted
// in tile.fragments: = boxFragments then FlatSink::fragments of an opaque one-sample step.
void boxFlatColor(const SetupTriangle& tri, const EdgeEquations& e, glm::ivec2 sample, const TileBox& box,
                  glm::vec4 color, TileBuffer& tile);

// = ShadeKernels::resolveRow (shade_kernel_body.inc), four pixels a 64-byte streaming store.
void resolveRow(const glm::vec4* colors, const float* depths, int w, glm::vec4 background, glm::vec4* out);

// = ShadeKernels::storeLaneColors for its leading lanes while they come in runs of 16
// consecutive pixels (a span's), four 64-byte stores a run; returns how many lanes it stored.
int storeConsecutiveLanes(const float (*color)[kLanes], const std::uint16_t* pixels, int n, glm::vec4* out);

// = ShadeKernels::storeGouraudColors as compiled for AVX-512 (its interpolation contracted
// into FMAs, fma(dqdY, y, fma(dqdX, x, q0))), eight fragments a vector of doubles and only as
// many vectors as there are fragments (`computed` unused).
void storeGouraudColors(const AttributePlanes& planes, const std::int32_t* dX, const std::int32_t* dY, int computed,
                        int n, const std::uint16_t* pixels, glm::vec4* out);

}  // namespace shadelab::render::cpu::avx512
