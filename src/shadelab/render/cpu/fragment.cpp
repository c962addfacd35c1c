#include <shadelab/render/cpu/fragment.h>

#include <shadelab/core/error.h>
#include <shadelab/shading/shadow.h>

#include <glm/geometric.hpp>

#include <algorithm>

namespace shadelab::render::cpu {

void TileBuffer::allocate(int sampleCount, bool countWrites) {
  const std::size_t n = std::size_t(kTilePixels);
  samples = sampleCount;
  depth.resize(n * std::size_t(sampleCount));
  color.resize(n * std::size_t(sampleCount));
  writes.resize(countWrites ? n * std::size_t(sampleCount) : 0);
  mask.assign(n, 0);
  const std::size_t list = n + std::size_t(kFragmentListSlack);
  fragPixel.resize(list);
  fragMask.resize(list);
  fragDX.resize(list);
  fragDY.resize(list);
  laneCount = 0;
  laneStep = nullptr;
  pending.depth.resize(n);
  pending.color.resize(n);
  pending.rows = pending.next = 0;
}

void TileBuffer::resolvePendingRows(const ShadeKernels& kernels, int rows) {
  for (; rows > 0 && pending.next < pending.rows; --rows, ++pending.next) {
    const std::size_t row = index(0, pending.next);
    kernels.resolveRow(&pending.color[row], pending.byDepth ? &pending.depth[row] : nullptr, pending.w, pending.background,
               pending.out + pending.outStride * pending.next);
  }
}

std::array<Varyings, 3> TriangleSource::varyings(const SetupTriangle& tri) const {
  const std::uint32_t s = chunk->survivors[survivor];
  if (s & kClippedBit) return chunk->clipped[s & ~kClippedBit].varyings;
  std::array<Varyings, 3> v{};
  if (!step->textures && usedVertexData(*frame, *step) == UsedVertexData::Values) {
    for (std::size_t i = 0; i < 3; ++i)
      std::copy_n(frame->vertexValues[tri.vertex[i]].begin(), kLaneValues, v[i].begin());
    return v;
  }
  const bool gouraud = frame->shading == scene::Shading::Gouraud;
  for (std::size_t i = 0; i < 3; ++i) {
    if (gouraud) {
      if (step->textures) v[i] = vertexVaryings(*frame, *step, tri.vertex[i]);  // for the UVs
      const glm::vec3 c = frame->vertexColors[tri.vertex[i]];
      for (int k = 0; k < 3; ++k) v[i][std::size_t(kVaryingColor + k)] = c[k];
    } else {
      v[i] = vertexVaryings(*frame, *step, tri.vertex[i]);
    }
  }
  return v;
}

std::array<const float*, 3> TriangleSource::vertexData(const SetupTriangle& tri, int offset,
                                                      std::array<Varyings, 3>& scratch) const {
  const auto at = [offset](const std::array<Varyings, 3>& v) {
    return std::array<const float*, 3>{&v[0][std::size_t(offset)], &v[1][std::size_t(offset)], &v[2][std::size_t(offset)]};
  };
  const std::uint32_t s = chunk->survivors[survivor];
  if (s & kClippedBit) return at(chunk->clipped[s & ~kClippedBit].varyings);
  if (!step->textures) {
    const UsedVertexData used = usedVertexData(*frame, *step);
    if (used == UsedVertexData::Colors && offset == kVaryingColor)
      return {&frame->vertexColors[tri.vertex[0]].x, &frame->vertexColors[tri.vertex[1]].x,
              &frame->vertexColors[tri.vertex[2]].x};
    if (used == UsedVertexData::Values && offset < kLaneValues)
      return {frame->vertexValues[tri.vertex[0]].data() + offset, frame->vertexValues[tri.vertex[1]].data() + offset,
              frame->vertexValues[tri.vertex[2]].data() + offset};
  }
  scratch = varyings(tri);
  return at(scratch);
}

AttributePlanes attributePlanes(const SetupTriangle& t, const std::array<Varyings, 3>& v, int offset, int count,
                                bool perspective) {
  return attributePlanes(t, {&v[0][std::size_t(offset)], &v[1][std::size_t(offset)], &v[2][std::size_t(offset)]}, count,
                         perspective);
}

namespace {

// attributePlanes for a count known at compile time. Each plane straight from its three
// values, in registers: through a stack array of the values, which the compiler wrote a
// double at a time and read two at a time, every triangle paid store-forwarding stalls (the
// planes were 7% of a 200k-triangle gouraud frame).
template <int Count>
void planesBody(const SetupTriangle& t, const std::array<const float*, 3>& v, bool perspective, AttributePlanes& p) {
  const double dx1 = double(t.x[1] - t.x[0]), dy1 = double(t.y[1] - t.y[0]);
  const double dx2 = double(t.x[2] - t.x[0]), dy2 = double(t.y[2] - t.y[0]);
  const double invArea = 1.0 / double(t.area2);
  const auto plane = [&](int k, double q0, double q1, double q2) {
    const double d1 = q1 - q0, d2 = q2 - q0;
    p.q0[k] = q0;
    p.dqdX[k] = (d1 * dy2 - d2 * dy1) * invArea;
    p.dqdY[k] = (d2 * dx1 - d1 * dx2) * invArea;
  };
  const double w0 = perspective ? double(t.invW[0]) : 1.0, w1 = perspective ? double(t.invW[1]) : 1.0,
               w2 = perspective ? double(t.invW[2]) : 1.0;
  for (int k = 0; k < Count; ++k) plane(k, double(v[0][k]) * w0, double(v[1][k]) * w1, double(v[2][k]) * w2);
  plane(Count, w0, w1, w2);  // used with perspective only
}

}  // namespace

AttributePlanes attributePlanes(const SetupTriangle& t, const std::array<const float*, 3>& v, int count,
                                bool perspective) {
  AttributePlanes p;
  attributePlanesInto(t, v, count, perspective, p);
  return p;
}

void attributePlanesInto(const SetupTriangle& t, const std::array<const float*, 3>& v, int count, bool perspective,
                         AttributePlanes& p) {
  p.count = count;
  p.perspective = perspective;
  switch (count) {
    case 3: planesBody<3>(t, v, perspective, p); break;
    case 4: planesBody<4>(t, v, perspective, p); break;
    case kLaneValuesUntangented: planesBody<kLaneValuesUntangented>(t, v, perspective, p); break;
    case kLaneValues: planesBody<kLaneValues>(t, v, perspective, p); break;
    default: SHADELAB_ASSERT(false, "render::cpu::attributePlanes(): 3, 4, 6 or 10 values");
  }
}

DepthPlane::DepthPlane(const SetupTriangle& t) : z0(t.z[0]), x0(t.x[0]), y0(t.y[0]) {
  const double dx1 = double(t.x[1] - t.x[0]), dy1 = double(t.y[1] - t.y[0]);
  const double dx2 = double(t.x[2] - t.x[0]), dy2 = double(t.y[2] - t.y[0]);
  const double invArea = 1.0 / double(t.area2);
  const double dz1 = double(t.z[1]) - z0, dz2 = double(t.z[2]) - z0;
  dzdX = (dz1 * dy2 - dz2 * dy1) * invArea;
  dzdY = (dz2 * dx1 - dz1 * dx2) * invArea;
}

void flushFragments(const FrameContext& frame, TileBuffer& tile) {
  if (tile.laneCount == 0) return;
  // Unused lanes repeat the last fragment, so that every lane holds finite values.
  for (int l = tile.laneCount; l < kLanes; ++l)
    for (int k = 0; k < kLaneValues; ++k) tile.lanes.values[k][l] = tile.lanes.values[k][tile.laneCount - 1];
  if (frame.shadows) shadowLanes(frame, tile.lanes, tile.laneCount, true);
  frame.kernels->shade(frame.view, tile.laneStep->constants, tile.lanes, true);
  const ShadeLanes& s = tile.lanes;
  if (replacesColor(frame, *tile.laneStep, tile)) {
    frame.kernels->storeLaneColors(s.color, tile.lanePixel.data(), tile.laneCount, tile.color.data());
    tile.fragments += std::uint64_t(tile.laneCount);
    tile.resolvePending(*frame.kernels, 1);  // a row of the previous tile per batch of lit lanes
  } else {
    for (int l = 0; l < tile.laneCount; ++l)
      writeFragment(frame, *tile.laneStep, tile, tile.lanePixel[std::size_t(l)], tile.laneMask[std::size_t(l)],
                    glm::vec3(s.color[0][l], s.color[1][l], s.color[2][l]));
  }
  tile.laneCount = 0;
}

glm::vec3 faceNormal(const std::array<Varyings, 3>& v) {
  return faceNormal({&v[0][kVaryingPosition], &v[1][kVaryingPosition], &v[2][kVaryingPosition]});
}

glm::vec3 faceNormal(const std::array<const float*, 3>& positions) {
  const auto position = [&](std::size_t i) { return glm::vec3(positions[i][0], positions[i][1], positions[i][2]); };
  return faceNormal(position(0), position(1), position(2));
}

glm::vec3 faceNormal(glm::vec3 p0, glm::vec3 p1, glm::vec3 p2) {
  const glm::vec3 n = glm::cross(p1 - p0, p2 - p0);
  const float len = glm::length(n);
  return len > 0.0f ? n / len : glm::vec3(0.0f);
}

void pushPhongFragment(const FrameContext& frame, const StepShading& step, TileBuffer& tile, std::uint16_t pixel,
                       unsigned mask, const std::array<float, kLaneValues>& values, glm::vec3 faceNormal) {
  if (tile.laneStep != &step) {
    flushFragments(frame, tile);
    tile.laneStep = &step;
  }
  const int l = tile.laneCount;
  for (int k = 0; k < kLaneValues; ++k) tile.lanes.values[k][l] = values[std::size_t(k)];
  for (int k = 0; k < 3; ++k) tile.lanes.geometricNormal[k][l] = faceNormal[k];
  tile.lanePixel[std::size_t(l)] = pixel;
  tile.laneMask[std::size_t(l)] = std::uint8_t(mask);
  if (++tile.laneCount == kLanes) flushFragments(frame, tile);
}

void emitFragments(const FrameContext& frame, const TriangleSource& source, const SetupTriangle& tri,
                   TileBuffer& tile, int n) {
  const StepShading& step = *source.step;
  if (frame.depthLight) {
    // As shaders/gl/shadow_depth.frag: the light depth of the (perspective-correct) world position.
    const AttributePlanes planes = attributePlanes(tri, source.varyings(tri), kVaryingPosition, 3, true);
    float p[3][kLanes];
    for (int first = 0; first < n; first += kLanes) {
      const int count = std::min(kLanes, n - first);
      frame.kernels->interpolate(planes, &tile.fragDX[std::size_t(first)], &tile.fragDY[std::size_t(first)], count, &p[0][0]);
      for (int i = 0; i < count; ++i)
        writeDepthTexel(tile, tile.fragPixel[std::size_t(first + i)],
                        shading::shadowDepth(*frame.depthLight, glm::vec3(p[0][i], p[1][i], p[2][i])));
    }
    return;
  }
  if (step.textures) {
    emitTexturedFragments(frame, source, tri, tile, n);
    return;
  }
  if (frame.shading == scene::Shading::Flat) {
    const glm::vec3 c = source.flatColor();
    for (int i = 0; i < n; ++i) writeFragment(frame, step, tile, tile.fragPixel[std::size_t(i)], tile.fragMask[std::size_t(i)], c);
    return;
  }
  std::array<Varyings, 3> scratch;
  if (frame.shading == scene::Shading::Gouraud) {
    const AttributePlanes planes = attributePlanes(tri, source.vertexData(tri, kVaryingColor, scratch), 3, frame.perspective);
    float colors[3][kLanes];
    const bool direct = replacesColor(frame, step, tile);
    for (int first = 0; first < n; first += kLanes) {
      const int count = std::min(kLanes, n - first);
      // Whole blocks of kFragmentListSlack fragments, the ones past `count` computed and not
      // stored (`colors` has kLanes): the kernels' remainder loop is one double division per
      // fragment (200k gouraud 2% faster).
      constexpr int kBlock = kFragmentListSlack;
      const int computed = std::min(kLanes, (count + kBlock - 1) / kBlock * kBlock);
      if (direct) {
        frame.kernels->storeGouraudColors(planes, &tile.fragDX[std::size_t(first)], &tile.fragDY[std::size_t(first)], computed, count,
                           &tile.fragPixel[std::size_t(first)], tile.color.data());
        tile.fragments += std::uint64_t(count);
        continue;
      }
      frame.kernels->interpolate(planes, &tile.fragDX[std::size_t(first)], &tile.fragDY[std::size_t(first)], computed,
                       &colors[0][0]);
      for (int i = 0; i < count; ++i)
        writeFragment(frame, step, tile, tile.fragPixel[std::size_t(first + i)], tile.fragMask[std::size_t(first + i)],
                      glm::vec3(colors[0][i], colors[1][i], colors[2][i]));
    }
    return;
  }
  if (tile.laneStep != &step) {
    flushFragments(frame, tile);
    tile.laneStep = &step;
  }
  const std::array<const float*, 3> v = source.vertexData(tri, kVaryingPosition, scratch);
  pushPhongFragmentList(frame, tile, attributePlanes(tri, v, phongValueCount(step), frame.perspective), n,
                        tile.fragMask.data(), frame.shadows ? faceNormal(v) : glm::vec3(0.0f));
}

void pushPhongFragmentList(const FrameContext& frame, TileBuffer& tile, const AttributePlanes& planes, int n,
                           const std::uint8_t* masks, glm::vec3 faceNormal) {
  for (int first = 0; first < n;) {
    const int count = std::min(kLanes - tile.laneCount, n - first);
    frame.kernels->interpolate(planes, &tile.fragDX[std::size_t(first)], &tile.fragDY[std::size_t(first)], count,
                     &tile.lanes.values[0][tile.laneCount]);
    for (int i = 0; i < count; ++i) {
      tile.lanePixel[std::size_t(tile.laneCount + i)] = tile.fragPixel[std::size_t(first + i)];
      tile.laneMask[std::size_t(tile.laneCount + i)] = masks ? masks[first + i] : std::uint8_t(1);
    }
    if (frame.shadows)
      for (int k = 0; k < 3; ++k) std::fill_n(&tile.lanes.geometricNormal[k][tile.laneCount], count, faceNormal[k]);
    tile.laneCount += count;
    first += count;
    if (tile.laneCount == kLanes) flushFragments(frame, tile);
  }
}

}  // namespace shadelab::render::cpu
