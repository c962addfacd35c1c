// The vertex stage, shaders/gl/scene.vert, in two halves: before setup, gl_Position of every
// vertex through the viewport into 16-byte window positions (runVertexStage); after setup,
// what the step's fragments read of a vertex (StepShading::vertexOutput: gouraud's colour, lit
// through the lane kernel with shadows; flat's and phong's world position, normal and
// tangent), once per vertex and only for the vertices of surviving triangles
// (shadeUsedVertices): the back half of a closed mesh and the triangles that cover no sample
// cost nothing there, and the ~6 triangles sharing a vertex read it instead of recomputing
// it. vertexVaryings recomputes a vertex's varyings where they are not stored (textured
// phong, clipping, the shadow pass).
#include <shadelab/core/error.h>
#include <shadelab/render/cpu/avx512.h>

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
      if (cz[l] >= -cw[l] && cw[l] > 0.0f && xw[l] >= -guard && xw[l] <= vp.maxX && yw[l] >= -guard &&
          yw[l] <= vp.maxY) {
        w.x = snapToSubpixel(xw[l]);
        w.y = snapToSubpixel(yw[l]);
        w.z = cz[l] * invW[l] * 0.5f + 0.5f;
        w.invW = invW[l];
      }
      out[first + std::size_t(l)] = w;
    }
  }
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
    const glm::vec4 color = d.colors ? (*d.colors)[i] : glm::vec4(1.0f);
    for (int k = 0; k < 4; ++k) v[std::size_t(kVaryingVertexColor + k)] = color[k];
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
    const VertexOutput data = step.vertexOutput;
    if (data == VertexOutput::None) continue;
    const scene::DrawItem& d = frame.scene->items[item];
    tbb::parallel_for(tbb::blocked_range<std::size_t>(base, base + d.mesh->vertexCount(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                        if (data == VertexOutput::Attributes) {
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
                          for (int l = 0; l < n; ++l)
                            frame.vertexColors[batch[std::size_t(l)]] = colors[std::size_t(l)];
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
  bool colors = false, attributes = false;  // whether a step's vertex output is one of them
  for (const StepShading& step : frame.steps) {
    colors |= step.vertexOutput == VertexOutput::Colors;
    attributes |= step.vertexOutput == VertexOutput::Attributes;
  }
  const bool marks = colors || attributes;  // setup marks the vertices that surviving triangles use
  frame.vertexUsed.resize(marks ? frame.window.size() : 0);
  frame.vertexColors.resize(colors ? frame.window.size() : 0);
  frame.vertexValues.resize(attributes ? frame.window.size() : 0);
  for (std::size_t item = 0; item < scene.items.size(); ++item) {
    if (frame.itemVertexBase[item] == SIZE_MAX) continue;  // not drawn
    const scene::DrawItem& d = scene.items[item];
    const geometry::Mesh& mesh = *d.mesh;
    SHADELAB_ASSERT(mesh.normals.size() == mesh.positions.size() && mesh.tangents.size() == mesh.positions.size(),
                    "render::cpu::renderCPU(): a draw item's mesh lacks normals or tangents");
    const std::size_t base = frame.itemVertexBase[item];
    const glm::mat4 worldFromObject = d.worldFromObject, clipFromWorld = frame.clipFromWorld;
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, mesh.positions.size(), 4096),
        [&](const tbb::blocked_range<std::size_t>& range) {
          const std::size_t done =
              frame.isa == CpuIsa::Avx512
                  ? avx512::windowVertices(mesh.positions.data() + range.begin(), range.size(), worldFromObject,
                                           clipFromWorld, viewport, frame.window.data() + base + range.begin())
                  : 0;
          windowVertices(mesh.positions.data() + range.begin() + done, range.size() - done, worldFromObject,
                         clipFromWorld, viewport, frame.window.data() + base + range.begin() + done);
          if (marks)
            std::fill(frame.vertexUsed.begin() + std::ptrdiff_t(base + range.begin()),
                      frame.vertexUsed.begin() + std::ptrdiff_t(base + range.end()), std::uint8_t(0));
        });
  }
}

}  // namespace shadelab::render::cpu
