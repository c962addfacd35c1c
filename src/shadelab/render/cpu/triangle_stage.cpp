// The triangle stage, shaders/gl/flat.geom: flat shading once per surviving triangle (clipped
// pieces of one triangle get its colour), at the centroid of its world positions, with the
// face normal (thesis eq. 4-4) and the summed tangent with the first vertex's handedness,
// shadows too. The vertices' world positions and tangents are the vertex stage's output
// (shadeUsedVertices).
#include <shadelab/render/cpu/pipeline.h>

#include <shadelab/shading/frame.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>

namespace shadelab::render::cpu {

namespace {

// One chunk's surviving triangles, kLanes at a time.
void lightTriangles(const FrameContext& frame, Chunk& chunk) {
  const StepShading& step = frame.steps[chunk.step];
  const std::vector<std::uint32_t>& indices = frame.scene->items[step.item].mesh->indices;
  const std::size_t base = step.vertexBase;
  const std::size_t n = chunk.survivors.size();
  chunk.flatColors.resize(n);
  ShadeLanes lanes;
  for (std::size_t first = 0; first < n; first += kLanes) {
    const int count = int(std::min<std::size_t>(kLanes, n - first));
    for (int l = 0; l < kLanes; ++l) {
      const std::uint32_t s = chunk.survivors[first + std::size_t(std::min(l, count - 1))];
      const std::size_t tri = (s & kClippedBit) ? chunk.clipped[s & ~kClippedBit].original : chunk.firstTriangle + s;
      std::array<glm::vec3, 3> p{};
      glm::vec3 tangent(0.0f);
      float handedness = 1.0f;
      for (std::size_t k = 0; k < 3; ++k) {
        const VertexValues& a = frame.vertexValues[base + indices[3 * tri + k]];
        p[k] = glm::vec3(a[kVaryingPosition], a[kVaryingPosition + 1], a[kVaryingPosition + 2]);
        tangent += glm::vec3(a[kVaryingTangent], a[kVaryingTangent + 1], a[kVaryingTangent + 2]);
        if (k == 0) handedness = a[kVaryingTangent + 3];
      }
      const glm::vec3 normal = shading::triangleFaceNormal(p[0], p[1], p[2]);
      const glm::vec3 centroid = (p[0] + p[1] + p[2]) * (1.0f / 3.0f);
      for (int k = 0; k < 3; ++k) {
        lanes.values[kLaneP + k][l] = centroid[k];
        lanes.values[kLaneN + k][l] = normal[k];
        lanes.values[kLaneT + k][l] = tangent[k];
      }
      lanes.values[kLaneT + 3][l] = handedness;
    }
    if (frame.shadows) shadowLanes(frame, lanes, count, false);  // at the centroid, ng = the face normal
    frame.kernels->shade(frame.view, step.constants, lanes, false);
    for (int l = 0; l < count; ++l)
      chunk.flatColors[first + std::size_t(l)] = glm::vec3(lanes.color[0][l], lanes.color[1][l], lanes.color[2][l]);
  }
}

}  // namespace

void runTriangleStage(FrameContext& frame) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, frame.chunkCount, 1),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      for (std::size_t c = range.begin(); c != range.end(); ++c)
                        if (frame.steps[frame.chunks[c].step].flatColors) lightTriangles(frame, frame.chunks[c]);
                    });
}

}  // namespace shadelab::render::cpu
