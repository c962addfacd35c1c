#include <shadelab/render/cpu/fragment_stage.h>

#include <shadelab/core/error.h>
#include <shadelab/shading/frame.h>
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
  pending.depth.resize(n);
  pending.color.resize(n);
  pending.rows = pending.next = 0;
}

void TileBuffer::resolvePendingRows(const ShadeKernels& kernels, int rows) {
  for (; rows > 0 && pending.next < pending.rows; --rows, ++pending.next) {
    const std::size_t row = index(0, pending.next);
    kernels.resolveRow(&pending.color[row], pending.byDepth ? &pending.depth[row] : nullptr, pending.w,
                       pending.background, pending.out + pending.outStride * pending.next);
  }
}

std::array<Varyings, 3> TriangleSource::varyings(const SetupTriangle& tri) const {
  const std::uint32_t s = chunk->survivors[survivor];
  if (s & kClippedBit) return chunk->clipped[s & ~kClippedBit].varyings;
  std::array<Varyings, 3> v{};
  if (!step->textures && step->vertexOutput == VertexOutput::Attributes) {
    for (std::size_t i = 0; i < 3; ++i)
      std::copy_n(frame->vertexValues[tri.vertex[i]].begin(), kLaneValues, v[i].begin());
    return v;
  }
  const bool colors = step->vertexOutput == VertexOutput::Colors;
  for (std::size_t i = 0; i < 3; ++i) {
    if (colors) {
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
    return std::array<const float*, 3>{&v[0][std::size_t(offset)], &v[1][std::size_t(offset)],
                                       &v[2][std::size_t(offset)]};
  };
  const std::uint32_t s = chunk->survivors[survivor];
  if (s & kClippedBit) return at(chunk->clipped[s & ~kClippedBit].varyings);
  if (!step->textures) {
    if (step->vertexOutput == VertexOutput::Colors && offset == kVaryingColor)
      return {&frame->vertexColors[tri.vertex[0]].x, &frame->vertexColors[tri.vertex[1]].x,
              &frame->vertexColors[tri.vertex[2]].x};
    if (step->vertexOutput == VertexOutput::Attributes && offset < kLaneValues)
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

// attributePlanes for a count known at compile time, each plane straight from its three
// values in registers (a stack array of the values, written a double at a time and read two
// at a time, stalls every triangle on store forwarding).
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

// Below this many fragments a one-sample triangle's values come from interpolateFew rather
// than from planes (most triangles of a dense mesh have one or two).
inline constexpr int kFewFragments = 3;

// The linear function the attribute planes describe, evaluated at one fragment (window offset
// dX, dY from vertex 0) from its edge functions instead: value = sum_i E_i q_i / sum_i E_i w_i
// (q_i the vertex value times w_i = 1/w_clip with perspective, else w_i = 1 and the sum of
// E_i is area2). For a triangle with a fragment or two this is less work than making the
// planes; it runs in double like them, so it rounds to the same floats.
// Writes value k to out[k * kLanes].
template <int Count>
void interpolateFew(const SetupTriangle& t, const std::array<const float*, 3>& v, bool perspective, std::int32_t dX,
                    std::int32_t dY, float* out) {
  const std::int64_t X = std::int64_t(t.x[0]) + dX, Y = std::int64_t(t.y[0]) + dY;
  double w[3];
  for (std::size_t i = 0; i < 3; ++i) {
    const std::size_t j = (i + 1) % 3, k = (i + 2) % 3;
    const double e =
        double((std::int64_t(t.x[k]) - t.x[j]) * (Y - t.y[j]) - (std::int64_t(t.y[k]) - t.y[j]) * (X - t.x[j]));
    w[i] = perspective ? e * double(t.invW[i]) : e;
  }
  const double inv = 1.0 / (perspective ? w[0] + w[1] + w[2] : double(t.area2));
  for (int k = 0; k < Count; ++k)
    out[k * kLanes] = float((double(v[0][k]) * w[0] + double(v[1][k]) * w[1] + double(v[2][k]) * w[2]) * inv);
}

// Whether a list of n fragments takes interpolateFew: one sample, opaque, no write counts
// (StepShading::replacesColor) and unclipped (its vertices' data in the vertex stage's output).
bool fewFragments(const StepShading& step, const TriangleSource& source, int n) {
  return n < kFewFragments && step.replacesColor && !source.clipped();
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
    case kTexturedPlanes: planesBody<kTexturedPlanes>(t, v, perspective, p); break;
    case kLaneValuesUntangented: planesBody<kLaneValuesUntangented>(t, v, perspective, p); break;
    case kLaneValues: planesBody<kLaneValues>(t, v, perspective, p); break;
    default: SHADELAB_ASSERT(false, "render::cpu::attributePlanes(): 3, 4, 6, 8 or 10 values");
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

glm::vec3 faceNormal(const std::array<const float*, 3>& positions) {
  const auto position = [&](std::size_t i) { return glm::vec3(positions[i][0], positions[i][1], positions[i][2]); };
  return shading::triangleFaceNormal(position(0), position(1), position(2));
}

void FlatSink::fragments(int n) {
  for (int i = 0; i < n; ++i)
    writeFragment(m_frame, m_step, m_tile, m_tile.fragPixel[std::size_t(i)], m_tile.fragMask[std::size_t(i)], m_color);
}

void GouraudSink::span(const SpanRow& s) {
  if (!m_planesReady) {
    std::array<Varyings, 3> scratch;
    attributePlanesInto(m_tri, m_source.vertexData(m_tri, kVaryingColor, scratch), 3, m_frame.perspective, m_planes);
    m_planesReady = true;
  }
  // Runs of at least this many pixels that all pass the depth test store their colours four
  // at a time; shorter ones (a dense mesh's) are cheaper one by one.
  constexpr int kBatchedSpanMinPixels = 32;
  float* depth = spanDepth(s);
  const int firstPixel = spanPixel(s);
  glm::vec4* color = &m_tile.color[std::size_t(firstPixel)];
  std::int32_t dX[kLanes];
  std::uint16_t pixel[kLanes];
  float rgb[3][kLanes];
  for (int i0 = 0; i0 < s.count; i0 += kLanes) {
    const int lanes = std::min(kLanes, s.count - i0);
    // The pixels before the kernel call, not after: GCC keeps their 16-bit base across the
    // call in a 16-bit stack slot and broadcasts it with a 32-bit load, which waits for the
    // store to retire (no store forwarding from a narrower store).
    for (int j = 0; j < lanes; ++j) {
      dX[j] = s.dX0 + (i0 + j) * kSubpixelOne;
      pixel[j] = std::uint16_t(firstPixel + i0 + j);
    }
    m_frame.kernels->interpolateRow(m_planes, dX, s.dY, lanes, &rgb[0][0]);
    float* runDepth = depth + i0;
    int failed = 0;  // none, the common case
    if (lanes >= kBatchedSpanMinPixels)
      for (int j = 0; j < lanes; ++j) failed += s.z[i0 + j] < runDepth[j] ? 0 : 1;
    if (lanes >= kBatchedSpanMinPixels && failed == 0) {
      for (int j = 0; j < lanes; ++j) runDepth[j] = s.z[i0 + j];
      m_frame.kernels->storeLaneColors(rgb, pixel, lanes, m_tile.color.data());
      m_tile.fragments += std::uint64_t(lanes);
      continue;
    }
    for (int j = 0; j < lanes; ++j) {
      if (s.z[i0 + j] < runDepth[j]) {  // GL_LESS
        runDepth[j] = s.z[i0 + j];
        color[i0 + j] = glm::vec4(rgb[0][j], rgb[1][j], rgb[2][j], 1.0f);
        ++m_tile.fragments;
      }
    }
  }
}

void GouraudSink::fragments(int n) {
  std::array<Varyings, 3> scratch;
  const std::array<const float*, 3> v = m_source.vertexData(m_tri, kVaryingColor, scratch);
  if (fewFragments(m_step, m_source, n)) {
    float rgb[3][kLanes];
    for (int i = 0; i < n; ++i) {
      interpolateFew<3>(m_tri, v, m_frame.perspective, m_tile.fragDX[std::size_t(i)], m_tile.fragDY[std::size_t(i)],
                        &rgb[0][0]);
      writeFragment(m_frame, m_step, m_tile, m_tile.fragPixel[std::size_t(i)], 1u,
                    glm::vec3(rgb[0][0], rgb[1][0], rgb[2][0]));
    }
    return;
  }
  const AttributePlanes planes = attributePlanes(m_tri, v, 3, m_frame.perspective);
  float colors[3][kLanes];
  for (int first = 0; first < n; first += kLanes) {
    const int count = std::min(kLanes, n - first);
    // Whole blocks of kFragmentListSlack fragments, the ones past `count` computed and not
    // stored (`colors` has kLanes): the kernels' remainder loop is a double division per
    // fragment.
    constexpr int kBlock = kFragmentListSlack;
    const int computed = std::min(kLanes, (count + kBlock - 1) / kBlock * kBlock);
    const std::int32_t* dX = &m_tile.fragDX[std::size_t(first)];
    const std::int32_t* dY = &m_tile.fragDY[std::size_t(first)];
    if (m_step.replacesColor) {
      m_frame.kernels->storeGouraudColors(planes, dX, dY, computed, count, &m_tile.fragPixel[std::size_t(first)],
                                          m_tile.color.data());
      m_tile.fragments += std::uint64_t(count);
      continue;
    }
    m_frame.kernels->interpolate(planes, dX, dY, computed, &colors[0][0]);
    for (int i = 0; i < count; ++i)
      writeFragment(m_frame, m_step, m_tile, m_tile.fragPixel[std::size_t(first + i)],
                    m_tile.fragMask[std::size_t(first + i)], glm::vec3(colors[0][i], colors[1][i], colors[2][i]));
  }
}

void PhongSink::prepare() {
  std::array<Varyings, 3> scratch;
  const std::array<const float*, 3> v = m_source.vertexData(m_tri, kVaryingPosition, scratch);
  attributePlanesInto(m_tri, v, phongValueCount(m_step), m_frame.perspective, m_planes);
  if (m_frame.shadows) m_geometricNormal = faceNormal(v);
  m_planesReady = true;
}

void PhongSink::span(const SpanRow& s) {
  if (!m_planesReady) prepare();
  std::int32_t dX[kTileSize];
  std::uint16_t pixel[kTileSize];
  const int passed = m_frame.kernels->depthTestSpan(s.z, spanDepth(s), s.count, s.dX0, spanPixel(s), dX, pixel);
  TileBuffer& tile = m_tile;
  for (int j = 0; j < passed;) {
    const int l = tile.laneCount, n = std::min(kLanes - l, passed - j);
    m_frame.kernels->interpolateRow(m_planes, dX + j, s.dY, n, &tile.lanes.values[0][l]);
    std::copy_n(pixel + j, n, &tile.lanePixel[std::size_t(l)]);
    std::fill_n(&tile.laneMask[std::size_t(l)], n, std::uint8_t(1));
    if (m_frame.shadows)
      for (int k = 0; k < 3; ++k) std::fill_n(&tile.lanes.geometricNormal[k][l], n, m_geometricNormal[k]);
    tile.laneCount += n;
    j += n;
    if (tile.laneCount == kLanes) flushPhongLanes(m_frame, m_step, tile);
  }
}

void PhongSink::fragments(int n) {
  TileBuffer& tile = m_tile;
  if (fewFragments(m_step, m_source, n)) {
    std::array<Varyings, 3> scratch;
    const std::array<const float*, 3> v = m_source.vertexData(m_tri, kVaryingPosition, scratch);
    const glm::vec3 ng = m_frame.shadows ? faceNormal(v) : glm::vec3(0.0f);
    for (int i = 0; i < n; ++i) {
      const int l = tile.laneCount;
      interpolateFew<kLaneValues>(m_tri, v, m_frame.perspective, tile.fragDX[std::size_t(i)],
                                  tile.fragDY[std::size_t(i)], &tile.lanes.values[0][l]);
      tile.lanePixel[std::size_t(l)] = tile.fragPixel[std::size_t(i)];
      tile.laneMask[std::size_t(l)] = 1u;
      if (m_frame.shadows)
        for (int k = 0; k < 3; ++k) tile.lanes.geometricNormal[k][l] = ng[k];
      if (++tile.laneCount == kLanes) flushPhongLanes(m_frame, m_step, tile);
    }
    return;
  }
  prepare();
  for (int first = 0; first < n;) {
    const int count = std::min(kLanes - tile.laneCount, n - first);
    m_frame.kernels->interpolate(m_planes, &tile.fragDX[std::size_t(first)], &tile.fragDY[std::size_t(first)], count,
                                 &tile.lanes.values[0][tile.laneCount]);
    std::copy_n(&tile.fragPixel[std::size_t(first)], count, &tile.lanePixel[std::size_t(tile.laneCount)]);
    std::copy_n(&tile.fragMask[std::size_t(first)], count, &tile.laneMask[std::size_t(tile.laneCount)]);
    if (m_frame.shadows)
      for (int k = 0; k < 3; ++k)
        std::fill_n(&tile.lanes.geometricNormal[k][tile.laneCount], count, m_geometricNormal[k]);
    tile.laneCount += count;
    first += count;
    if (tile.laneCount == kLanes) flushPhongLanes(m_frame, m_step, tile);
  }
}

void flushPhongLanes(const FrameContext& frame, const StepShading& step, TileBuffer& tile) {
  if (tile.laneCount == 0) return;
  // Unused lanes repeat the last fragment, so that every lane holds finite values.
  ShadeLanes& s = tile.lanes;
  const int last = tile.laneCount - 1;
  for (int l = tile.laneCount; l < kLanes; ++l)
    for (int k = 0; k < kLaneValues; ++k) s.values[k][l] = s.values[k][last];
  s.textured = step.texturedLanes;
  if (s.textured) {
    // The textured sink looked up each fragment's shadows as it came (with its normal before
    // the normal map) and filled its textures' lanes.
    LaneTextures& t = s.textures;
    for (int l = tile.laneCount; l < kLanes; ++l) {
      for (int k = 0; k < 3; ++k) {
        t.base[k][l] = t.base[k][last];
        t.emissive[k][l] = t.emissive[k][last];
      }
      t.metallicRoughness[0][l] = t.metallicRoughness[0][last];
      t.metallicRoughness[1][l] = t.metallicRoughness[1][last];
      t.occlusion[l] = t.occlusion[last];
      if (frame.shadows)
        for (int k = 0; k < kShadowRows; ++k) s.visibility[k][l] = s.visibility[k][last];
    }
  } else if (frame.shadows) {
    shadowLanes(frame, s, tile.laneCount, true);
  }
  frame.kernels->shade(frame.view, step.constants, s, true);
  if (step.replacesColor) {
    frame.kernels->storeLaneColors(s.color, tile.lanePixel.data(), tile.laneCount, tile.color.data());
    tile.fragments += std::uint64_t(tile.laneCount);
    tile.resolvePending(*frame.kernels, 1);  // a row of the previous tile per batch of lit lanes
  } else {
    for (int l = 0; l < tile.laneCount; ++l)
      writeFragment(frame, step, tile, tile.lanePixel[std::size_t(l)], tile.laneMask[std::size_t(l)],
                    glm::vec3(s.color[0][l], s.color[1][l], s.color[2][l]),
                    step.texturedLanes ? tile.laneAlpha[std::size_t(l)] : step.opacity);
  }
  tile.laneCount = 0;
}

void ShadowDepthSink::span(const SpanRow& s) {
  if (!m_planesReady) {
    std::array<Varyings, 3> scratch;
    attributePlanesInto(m_tri, m_source.vertexData(m_tri, kVaryingPosition, scratch), 3, true, m_planes);
    m_planesReady = true;
  }
  float* depth = spanDepth(s);
  float* texels =
      m_tile.texels + std::size_t(s.row - m_tile.y0) * m_tile.texelStride + std::size_t(s.first - m_tile.x0);
  std::int32_t dX[kLanes];
  float p[3][kLanes];
  for (int i0 = 0; i0 < s.count; i0 += kLanes) {
    const int lanes = std::min(kLanes, s.count - i0);
    for (int j = 0; j < lanes; ++j) dX[j] = s.dX0 + (i0 + j) * kSubpixelOne;
    m_frame.kernels->interpolateRow(m_planes, dX, s.dY, lanes, &p[0][0]);
    for (int j = 0; j < lanes; ++j) {
      if (s.z[i0 + j] < depth[i0 + j]) {  // GL_LESS
        depth[i0 + j] = s.z[i0 + j];
        texels[i0 + j] = shading::shadowDepth(*m_frame.depthLight, glm::vec3(p[0][j], p[1][j], p[2][j]));
        ++m_tile.fragments;
      }
    }
  }
}

void ShadowDepthSink::fragments(int n) {
  const AttributePlanes planes = attributePlanes(m_tri, m_source.varyings(m_tri), kVaryingPosition, 3, true);
  float p[3][kLanes];
  for (int first = 0; first < n; first += kLanes) {
    const int count = std::min(kLanes, n - first);
    m_frame.kernels->interpolate(planes, &m_tile.fragDX[std::size_t(first)], &m_tile.fragDY[std::size_t(first)], count,
                                 &p[0][0]);
    for (int i = 0; i < count; ++i) {
      const std::uint16_t pixel = m_tile.fragPixel[std::size_t(first + i)];
      ++m_tile.fragments;
      m_tile.texels[std::size_t(pixel / kTileSize) * m_tile.texelStride + std::size_t(pixel % kTileSize)] =
          shading::shadowDepth(*m_frame.depthLight, glm::vec3(p[0][i], p[1][i], p[2][i]));
    }
  }
}

}  // namespace shadelab::render::cpu
