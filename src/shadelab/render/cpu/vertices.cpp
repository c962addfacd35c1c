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
  shadeLanes(frame.view, step.constants, lanes, false);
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
  // Viewport transform as llvmpipe applies it: ndc * scale + translate.
  const float sx = 0.5f * float(frame.width), sy = 0.5f * float(frame.height);
  const float guard = kGuardBandPixels;
  const float maxX = float(frame.width) + guard, maxY = float(frame.height) + guard;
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
      // kBatch vertices at a time in structure-of-arrays form, so that the compiler vectorizes
      // the transforms: the same operations in the same order as vertexClip's glm code (m[0] x +
      // m[1] y) + (m[2] z + m[3] w), so a clipped triangle's re-projected vertices snap exactly
      // where these do.
      constexpr int kBatch = 16;
      const glm::mat4& m = worldFromObject;
      const glm::mat4& c = clipFromWorld;
      for (std::size_t first = range.begin(); first < range.end(); first += kBatch) {
        const int count = int(std::min<std::size_t>(kBatch, range.end() - first));
        alignas(64) float px[kBatch], py[kBatch], pz[kBatch];
        for (int l = 0; l < kBatch; ++l) {
          const glm::vec3& p = mesh.positions[first + std::size_t(std::min(l, count - 1))];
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
        for (int l = 0; l < count; ++l) {
          WindowVertex w;
          w.x = kOutsideWindow;
          if (cz[l] >= -cw[l] && cw[l] > 0.0f && xw[l] >= -guard && xw[l] <= maxX && yw[l] >= -guard && yw[l] <= maxY) {
            w.x = snapToSubpixel(xw[l]);
            w.y = snapToSubpixel(yw[l]);
            w.z = cz[l] * invW[l] * 0.5f + 0.5f;
            w.invW = invW[l];
          }
          frame.window[base + first + std::size_t(l)] = w;
        }
      }
      if (marks) std::fill(frame.vertexUsed.begin() + std::ptrdiff_t(base + range.begin()),
                             frame.vertexUsed.begin() + std::ptrdiff_t(base + range.end()), std::uint8_t(0));
    });
  }
}

}  // namespace shadelab::render::cpu
