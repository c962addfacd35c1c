// The vertex stage: transform and viewport into 16-byte window positions. What the fragments
// need of a vertex (gouraud: its colour, lit through shade_kernel.h with shadows; flat and
// phong: its world position, normal and tangent) is computed after setup, once per vertex and only for
// the vertices of surviving triangles (shadeUsedVertices): the back half of a closed mesh and
// the triangles that cover no sample cost nothing there, and the ~6 triangles sharing a
// vertex read it instead of recomputing it. vertexVaryings recomputes a vertex's varyings
// where they are not stored (textured phong, clipping, the shadow pass).
#include <shadelab/core/error.h>
#include <shadelab/render/cpu/pipeline.h>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace shadelab::render::cpu {

namespace {

// As shaders/gl/scene.vert: world position, normal and tangent of vertex i of the item.
struct VertexAttributes {
  glm::vec3 position, normal;
  glm::vec4 tangent;
};
inline VertexAttributes vertexAttributes(const scene::DrawItem& d, std::size_t i) {
  const geometry::Mesh& mesh = *d.mesh;
  const glm::vec4 world = d.worldFromObject * glm::vec4(mesh.positions[i], 1.0f);
  return {glm::vec3(world), glm::normalize(d.normalFromObject * mesh.normals[i]),
          glm::vec4(glm::mat3(d.worldFromObject) * glm::vec3(mesh.tangents[i]), mesh.tangents[i].w)};
}
// Into the varyings' layout (the first kLaneValues floats of a Varyings or a VertexValues).
inline void storeAttributes(const VertexAttributes& a, float* out) {
  for (int k = 0; k < 3; ++k) {
    out[kVaryingPosition + k] = a.position[k];
    out[kVaryingNormal + k] = a.normal[k];
  }
  for (int k = 0; k < 4; ++k) out[kVaryingTangent + k] = a.tangent[k];
}

// The viewport transform as llvmpipe applies it (ndc * scale + translate, scale = translate)
// and the far edges of the guard band.
struct Viewport {
  float sx, sy, maxX, maxY;
};

// Window positions of `count` vertices, kBatch at a time in structure-of-arrays form, so that
// the compiler vectorizes the transforms: the same operations in the same order as
// vertexClip's glm code, (m[0] x + m[1] y) + (m[2] z + m[3] w), so a clipped triangle's
// re-projected vertices snap exactly where these do.
void windowVertices(const glm::vec3* positions, std::size_t count, const glm::mat4& m, const glm::mat4& c,
                    const Viewport& vp, WindowVertex* out) {
  constexpr int kBatch = 16;
  const float guard = kGuardBandPixels;
  const float sx = vp.sx, sy = vp.sy;
  for (std::size_t first = 0; first < count; first += kBatch) {
    const int n = int(std::min<std::size_t>(kBatch, count - first));
    alignas(64) float px[kBatch], py[kBatch], pz[kBatch];
    for (int l = 0; l < kBatch; ++l) {
      const glm::vec3& p = positions[first + std::size_t(std::min(l, n - 1))];
      px[l] = p.x;
      py[l] = p.y;
      pz[l] = p.z;
    }
    alignas(64) float cz[kBatch], cw[kBatch], invW[kBatch], xw[kBatch], yw[kBatch];
    for (int l = 0; l < kBatch; ++l) {
      float world[4], clip[4];
      for (int r = 0; r < 4; ++r) world[r] = (m[0][r] * px[l] + m[1][r] * py[l]) + (m[2][r] * pz[l] + m[3][r] * 1.0f);
      for (int r = 0; r < 4; ++r)
        clip[r] = (c[0][r] * world[0] + c[1][r] * world[1]) + (c[2][r] * world[2] + c[3][r] * world[3]);
      cz[l] = clip[2];
      cw[l] = clip[3];
      invW[l] = 1.0f / clip[3];
      xw[l] = clip[0] * invW[l] * sx + sx;
      yw[l] = clip[1] * invW[l] * sy + sy;
    }
    for (int l = 0; l < n; ++l) {
      WindowVertex w;
      w.x = kOutsideWindow;
      if (cz[l] >= -cw[l] && cw[l] > 0.0f && xw[l] >= -guard && xw[l] <= vp.maxX && yw[l] >= -guard && yw[l] <= vp.maxY) {
        w.x = snapToSubpixel(xw[l]);
        w.y = snapToSubpixel(yw[l]);
        w.z = cz[l] * invW[l] * 0.5f + 0.5f;
        w.invW = invW[l];
      }
      out[first + std::size_t(l)] = w;
    }
  }
}

#if defined(SHADELAB_AVX512_PATHS)
SHADELAB_AVX512_BEGIN
// windowVertices for the first count / 16 * 16 vertices in AVX-512 vectors, 16 vertices a
// vector, with the same operations in the same order, so bit for bit the same window
// positions. Returns how many it did. (The compiler leaves windowVertices' loads of
// the 12-byte positions, its guard-band tests and its 16-byte stores scalar: the 1M vertices
// of the 2M-triangle sphere took 4.8 ms on one thread, 0.9 ms here.)
__attribute__((SHADELAB_AVX512_EXACT)) std::size_t windowVertices16(const glm::vec3* positions, std::size_t count,
                                                                   const glm::mat4& m, const glm::mat4& c,
                                                                   const Viewport& vp, WindowVertex* out) {
  SHADELAB_AVX512_EXACT_BODY
  static_assert(sizeof(glm::vec3) == 12 && sizeof(WindowVertex) == 16);
  // Element 3 l + k of the 48 floats of 16 positions: permutation indices into two vectors.
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i three = _mm512_mullo_epi32(lane, _mm512_set1_epi32(3));
  const float guard = kGuardBandPixels;
  const std::size_t full = count / 16 * 16;
  for (std::size_t first = 0; first < full; first += 16) {
    const float* f = &positions[first].x;
    const __m512 a = _mm512_loadu_ps(f), b = _mm512_loadu_ps(f + 16), d = _mm512_loadu_ps(f + 32);
    __m512 p[3];
    for (int k = 0; k < 3; ++k) {
      // Elements 3 l + k below 32 come from (a, b), the others from d at 3 l + k - 32.
      const __m512i e = _mm512_add_epi32(three, _mm512_set1_epi32(k));
      const __m512 ab = _mm512_permutex2var_ps(a, e, b);
      const __mmask16 fromD = _mm512_cmpge_epi32_mask(e, _mm512_set1_epi32(32));
      p[k] = _mm512_mask_permutexvar_ps(ab, fromD, _mm512_sub_epi32(e, _mm512_set1_epi32(32)), d);
    }
    __m512 world[4], clip[4];
    for (int r = 0; r < 4; ++r)
      world[r] = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(m[0][r]), p[0]), _mm512_mul_ps(_mm512_set1_ps(m[1][r]), p[1])),
                               _mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(m[2][r]), p[2]), _mm512_mul_ps(_mm512_set1_ps(m[3][r]), _mm512_set1_ps(1.0f))));
    for (int r = 0; r < 4; ++r)
      clip[r] = _mm512_add_ps(
          _mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(c[0][r]), world[0]), _mm512_mul_ps(_mm512_set1_ps(c[1][r]), world[1])),
          _mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(c[2][r]), world[2]), _mm512_mul_ps(_mm512_set1_ps(c[3][r]), world[3])));
    const __m512 invW = _mm512_div_ps(_mm512_set1_ps(1.0f), clip[3]);
    const __m512 xw = _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(clip[0], invW), _mm512_set1_ps(vp.sx)), _mm512_set1_ps(vp.sx));
    const __m512 yw = _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(clip[1], invW), _mm512_set1_ps(vp.sy)), _mm512_set1_ps(vp.sy));
    __mmask16 inside = _mm512_cmp_ps_mask(clip[2], _mm512_sub_ps(_mm512_setzero_ps(), clip[3]), _CMP_GE_OQ);
    inside &= _mm512_cmp_ps_mask(clip[3], _mm512_setzero_ps(), _CMP_GT_OQ);
    inside &= _mm512_cmp_ps_mask(xw, _mm512_set1_ps(-guard), _CMP_GE_OQ) & _mm512_cmp_ps_mask(xw, _mm512_set1_ps(vp.maxX), _CMP_LE_OQ);
    inside &= _mm512_cmp_ps_mask(yw, _mm512_set1_ps(-guard), _CMP_GE_OQ) & _mm512_cmp_ps_mask(yw, _mm512_set1_ps(vp.maxY), _CMP_LE_OQ);
    // snapToSubpixel: round to nearest even (the default rounding mode, as cvtss2si).
    const __m512i x = _mm512_mask_blend_epi32(inside, _mm512_set1_epi32(kOutsideWindow),
                                              _mm512_cvtps_epi32(_mm512_mul_ps(xw, _mm512_set1_ps(float(kSubpixelOne)))));
    const __m512i y = _mm512_maskz_mov_epi32(inside, _mm512_cvtps_epi32(_mm512_mul_ps(yw, _mm512_set1_ps(float(kSubpixelOne)))));
    const __m512 z = _mm512_maskz_mov_ps(inside, _mm512_add_ps(_mm512_mul_ps(_mm512_mul_ps(clip[2], invW), _mm512_set1_ps(0.5f)),
                                                               _mm512_set1_ps(0.5f)));
    const __m512 w = _mm512_maskz_mov_ps(inside, invW);
    // Transposed into 16-byte vertices: (x, y, z, w) per lane.
    const __m512i xi = x, yi = y, zi = _mm512_castps_si512(z), wi = _mm512_castps_si512(w);
    const __m512i xy0 = _mm512_unpacklo_epi32(xi, yi), xy1 = _mm512_unpackhi_epi32(xi, yi);
    const __m512i zw0 = _mm512_unpacklo_epi32(zi, wi), zw1 = _mm512_unpackhi_epi32(zi, wi);
    // Per 128-bit lane q: vertices 4q, 4q+1 (r0), 4q+2, 4q+3 (r2) ...
    const __m512i r0 = _mm512_unpacklo_epi64(xy0, zw0), r1 = _mm512_unpackhi_epi64(xy0, zw0);
    const __m512i r2 = _mm512_unpacklo_epi64(xy1, zw1), r3 = _mm512_unpackhi_epi64(xy1, zw1);
    // r0 holds vertex 4q in 128-bit lane q, r1 4q+1, r2 4q+2, r3 4q+3.
    const __m512i s0 = _mm512_shuffle_i32x4(r0, r1, 0x88), s1 = _mm512_shuffle_i32x4(r2, r3, 0x88);
    const __m512i s2 = _mm512_shuffle_i32x4(r0, r1, 0xdd), s3 = _mm512_shuffle_i32x4(r2, r3, 0xdd);
    // s0 = (v0, v8, v1, v9)... reorder to (v0, v1, v2, v3):
    const __m512i o0 = _mm512_shuffle_i32x4(s0, s1, 0x88), o2 = _mm512_shuffle_i32x4(s0, s1, 0xdd);
    const __m512i o1 = _mm512_shuffle_i32x4(s2, s3, 0x88), o3 = _mm512_shuffle_i32x4(s2, s3, 0xdd);
    __m512i* dst = reinterpret_cast<__m512i*>(out + first);
    _mm512_storeu_si512(dst, o0);
    _mm512_storeu_si512(dst + 1, o1);
    _mm512_storeu_si512(dst + 2, o2);
    _mm512_storeu_si512(dst + 3, o3);
  }
  return full;
}
SHADELAB_AVX512_END
#else
std::size_t windowVertices16(const glm::vec3*, std::size_t, const glm::mat4&, const glm::mat4&, const Viewport&,
                             WindowVertex*) {
  return 0;
}
#endif

}  // namespace

Varyings vertexVaryings(const FrameContext& frame, const StepShading& step, std::uint32_t vertex) {
  const scene::DrawItem& d = frame.scene->items[step.item];
  const geometry::Mesh& mesh = *d.mesh;
  const std::size_t i = vertex - step.vertexBase;
  Varyings v{};
  storeAttributes(vertexAttributes(d, i), v.data());
  if (step.textures) {
    if (!mesh.uvs.empty()) {
      v[kVaryingUv] = mesh.uvs[i].x;
      v[kVaryingUv + 1] = mesh.uvs[i].y;
    }
    if (d.uvs1) {
      v[kVaryingUv + 2] = (*d.uvs1)[i].x;
      v[kVaryingUv + 3] = (*d.uvs1)[i].y;
    }
  }
  return v;
}

void lightVertices(const FrameContext& frame, const StepShading& step, const std::uint32_t* vertices, int count,
                   glm::vec3* colors) {
  const scene::DrawItem& d = frame.scene->items[step.item];
  ShadeLanes lanes;
  for (int l = 0; l < kLanes; ++l) {
    const VertexAttributes a = vertexAttributes(d, vertices[std::min(l, count - 1)] - step.vertexBase);
    for (int k = 0; k < 3; ++k) {
      lanes.values[kLaneP + k][l] = a.position[k];
      lanes.values[kLaneN + k][l] = a.normal[k];
    }
    for (int k = 0; k < 4; ++k) lanes.values[kLaneT + k][l] = a.tangent[k];
  }
  if (frame.shadows) shadowLanes(frame, lanes, count, false);  // per vertex, ng = n
  frame.kernels->shade(frame.view, step.constants, lanes, false);
  for (int l = 0; l < count; ++l) colors[l] = glm::vec3(lanes.color[0][l], lanes.color[1][l], lanes.color[2][l]);
}

void shadeUsedVertices(FrameContext& frame) {
  for (std::size_t item = 0; item < frame.scene->items.size(); ++item) {
    if (frame.itemVertexBase[item] == SIZE_MAX) continue;  // not drawn
    const std::size_t base = frame.itemVertexBase[item];
    const StepShading& step = frame.steps[frame.itemStep[item]];
    const UsedVertexData data = usedVertexData(frame, step);
    if (data == UsedVertexData::None) continue;
    const scene::DrawItem& d = frame.scene->items[item];
    tbb::parallel_for(tbb::blocked_range<std::size_t>(base, base + d.mesh->vertexCount(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& range) {
      if (data == UsedVertexData::Values) {
        for (std::size_t v = range.begin(); v != range.end(); ++v) {
          if (!frame.vertexUsed[v]) continue;
          storeAttributes(vertexAttributes(d, v - base), frame.vertexValues[v].data());
        }
        return;
      }
      std::array<std::uint32_t, kLanes> batch{};
      std::array<glm::vec3, kLanes> colors{};
      int n = 0;
      const auto light = [&] {
        lightVertices(frame, step, batch.data(), n, colors.data());
        for (int l = 0; l < n; ++l) frame.vertexColors[batch[std::size_t(l)]] = colors[std::size_t(l)];
        n = 0;
      };
      for (std::size_t v = range.begin(); v != range.end(); ++v) {
        if (!frame.vertexUsed[v]) continue;
        batch[std::size_t(n++)] = std::uint32_t(v);
        if (n == kLanes) light();
      }
      if (n > 0) light();
    });
  }
}

glm::vec4 vertexClip(const FrameContext& frame, const StepShading& step, std::uint32_t vertex) {
  const scene::DrawItem& d = frame.scene->items[step.item];
  const glm::vec4 world = d.worldFromObject * glm::vec4(d.mesh->positions[vertex - step.vertexBase], 1.0f);
  return frame.clipFromWorld * world;
}

void runVertexStage(FrameContext& frame) {
  const scene::PreparedScene& scene = *frame.scene;
  const Viewport viewport{0.5f * float(frame.width), 0.5f * float(frame.height), float(frame.width) + kGuardBandPixels,
                          float(frame.height) + kGuardBandPixels};
  bool marks = false;  // whether any step's setup marks its used vertices
  for (const StepShading& step : frame.steps) marks |= usedVertexData(frame, step) != UsedVertexData::None;
  frame.vertexUsed.resize(marks ? frame.window.size() : 0);
  frame.vertexColors.resize(frame.shading == scene::Shading::Gouraud && marks ? frame.window.size() : 0);
  frame.vertexValues.resize(frame.shading != scene::Shading::Gouraud && marks ? frame.window.size() : 0);
  for (std::size_t item = 0; item < scene.items.size(); ++item) {
    if (frame.itemVertexBase[item] == SIZE_MAX) continue;  // not drawn
    const scene::DrawItem& d = scene.items[item];
    const geometry::Mesh& mesh = *d.mesh;
    SHADELAB_ASSERT(mesh.normals.size() == mesh.positions.size() && mesh.tangents.size() == mesh.positions.size(),
                    "render::cpu::renderCPU(): a draw item's mesh lacks normals or tangents");
    const std::size_t base = frame.itemVertexBase[item];
    const glm::mat4 worldFromObject = d.worldFromObject, clipFromWorld = frame.clipFromWorld;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.positions.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& range) {
      const std::size_t done = frame.isa == CpuIsa::Avx512 ? windowVertices16(mesh.positions.data() + range.begin(), range.size(),
                                                               worldFromObject, clipFromWorld, viewport,
                                                               frame.window.data() + base + range.begin())
                                            : 0;
      windowVertices(mesh.positions.data() + range.begin() + done, range.size() - done, worldFromObject,
                     clipFromWorld, viewport, frame.window.data() + base + range.begin() + done);
      if (marks) std::fill(frame.vertexUsed.begin() + std::ptrdiff_t(base + range.begin()),
                             frame.vertexUsed.begin() + std::ptrdiff_t(base + range.end()), std::uint8_t(0));
    });
  }
}

}  // namespace shadelab::render::cpu
