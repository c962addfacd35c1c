#include <shadelab/render/cpu/cpu_backend.h>

#include <shadelab/core/error.h>
#include <shadelab/render/cpu/exact_shadows.h>
#include <shadelab/render/cpu/isa.h>
#include <shadelab/render/cpu/raster.h>
#include <shadelab/render/cpu/reference.h>
#include <shadelab/scene/back_sides.h>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>
#include <glm/trigonometric.hpp>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <optional>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace shadelab::render::cpu {

struct CpuRenderer::State {
  FrameContext frame;
  FrameContext shadowFrame;  // the shadow pass, one map layer at a time
  FrameShadows shadows;
  std::vector<TileBuffer> tiles;        // one per arena slot
  std::vector<TileBuffer> shadowTiles;  // one per arena slot, one sample
  std::vector<std::uint64_t> fragments;
  std::unique_ptr<tbb::task_arena> arena;
  int arenaThreads = 0;
  // Filter exact: the BVH, kept while the items' meshes and transforms stay the same (the
  // meshes are held, so an unchanged pointer is an unchanged mesh).
  std::unique_ptr<ExactShadows> exact;
  std::vector<std::pair<std::shared_ptr<const geometry::Mesh>, glm::mat4>> exactGeometry;
  scene::BackSides backSides;  // double-sided items' back sides (scene/back_sides.h)
};

namespace {

void setSamplePattern(FrameContext& f, int samples) {
  f.samples = &samplePattern(samples);
  f.sampleMinX = f.sampleMinY = kSubpixelOne;
  f.sampleMaxX = f.sampleMaxY = 0;
  for (int s = 0; s < f.samples->count; ++s) {
    const glm::ivec2 p = f.samples->fixed[std::size_t(s)];
    f.sampleMinX = std::min(f.sampleMinX, p.x);
    f.sampleMaxX = std::max(f.sampleMaxX, p.x);
    f.sampleMinY = std::min(f.sampleMinY, p.y);
    f.sampleMaxY = std::max(f.sampleMaxY, p.y);
  }
}

void setViewport(FrameContext& f, int width, int height) {
  SHADELAB_ASSERT(width >= 1 && width <= kMaxViewport && height >= 1 && height <= kMaxViewport,
                  "render::cpu::renderCPU(): width and height must be in [1, 16384]");
  f.width = width;
  f.height = height;
  f.tilesX = (width + kTileSize - 1) / kTileSize;
  f.tilesY = (height + kTileSize - 1) / kTileSize;
}

}  // namespace

void chooseShadingPath(const FrameContext& frame, StepShading& step) {
  const scene::Shading shading = frame.shading;
  if (frame.shadowPass) step.path = ShadingPath::ShadowDepth;
  else if (step.textures) step.path = ShadingPath::Textured;
  else if (shading == scene::Shading::Flat) step.path = ShadingPath::Flat;
  else if (shading == scene::Shading::Gouraud) step.path = ShadingPath::Gouraud;
  else step.path = ShadingPath::Phong;
  // Textured flat and gouraud still light at the centroid or the vertices; textured phong
  // interpolates its varyings (UVs included) per triangle.
  step.vertexOutput = frame.shadowPass                                                     ? VertexOutput::None
                      : shading == scene::Shading::Gouraud                                 ? VertexOutput::Colors
                      : shading == scene::Shading::Flat || step.path == ShadingPath::Phong ? VertexOutput::Attributes
                                                                                           : VertexOutput::None;
  // The layers' maps come after the first kLaneSlots (SlotSampler's) in kSlots.
  const auto noLayerMaps = [](const scene::MaterialTextures& t) {
    for (std::size_t k = kLaneSlots; k < std::size(scene::MaterialTextures::kSlots); ++k)
      if (t.*scene::MaterialTextures::kSlots[k]) return false;
    return true;
  };
  step.texturedLanes = step.path == ShadingPath::Textured && shading == scene::Shading::Phong &&
                       !shading::hasLayers(step.constants.surface) && noLayerMaps(*step.textures) &&
                       SlotSampler::takes(*step.textures);
  if (step.texturedLanes) step.slots = SlotSampler(*step.textures);
  step.flatColors = !frame.shadowPass && shading == scene::Shading::Flat;
  step.deferDepth =
      !frame.shadowPass && (step.blend || (step.textures && step.textures->alphaMode == scene::AlphaMode::Mask));
  step.replacesColor = frame.samples->count == 1 && !step.blend && !frame.countWrites;
}

namespace {

// The steps' shading constants, vertex ranges, paths and setup chunks.
void prepareSteps(const scene::PreparedScene& scene, const std::vector<DrawStep>& drawSteps, FrameContext& f) {
  f.steps.clear();
  f.itemVertexBase.assign(scene.items.size(), SIZE_MAX);
  f.itemStep.assign(scene.items.size(), SIZE_MAX);
  f.chunkCount = 0;
  std::size_t vertexCount = 0;
  for (const DrawStep& drawStep : drawSteps) {
    const std::size_t s = f.steps.size();
    const scene::DrawItem& d = scene.items[drawStep.item];
    SHADELAB_ASSERT(d.mesh != nullptr, "render::cpu::renderCPU(): a draw item has no mesh");
    if (f.itemVertexBase[drawStep.item] == SIZE_MAX) {
      f.itemVertexBase[drawStep.item] = vertexCount;
      f.itemStep[drawStep.item] = s;
      vertexCount += d.mesh->vertexCount();
    }
    StepShading sh;
    sh.item = drawStep.item;
    sh.vertexBase = f.itemVertexBase[drawStep.item];
    sh.cull = drawStep.cull;
    sh.blend = drawStep.blend;
    sh.opacity = d.material.opacity;
    sh.constants = d.material.shading();
    // Vertex colours take the textured path even without maps (scene::DrawItem::colors).
    if (d.textures && (!d.textures->empty() || d.colors)) sh.textures = d.textures.get();
    chooseShadingPath(f, sh);
    f.steps.push_back(sh);
    const std::size_t triangles = d.mesh->triangleCount();
    for (std::size_t first = 0; first < triangles; first += kChunkTriangles) {
      if (f.chunkCount == f.chunks.size()) f.chunks.emplace_back();
      Chunk& chunk = f.chunks[f.chunkCount++];
      chunk.step = std::uint32_t(s);
      chunk.firstTriangle = first;
      chunk.triangleCount = std::min(kChunkTriangles, triangles - first);
    }
  }
  SHADELAB_ASSERT(vertexCount < kClippedBit, "render::cpu::renderCPU(): more than 2^31 vertices");
  f.window.resize(vertexCount);
}

void prepareFrame(const scene::PreparedScene& scene, const RenderOptions& options, FrameContext& f) {
  const scene::RenderSettings& rs = scene.render;
  f.scene = &scene;
  setViewport(f, rs.width, rs.height);
  setSamplePattern(f, rs.samples);
  f.shading = rs.shading;
  f.perspective = rs.interpolation == scene::Interpolation::Perspective;
  f.strategy = options.strategy;
  f.countWrites = options.countWrites;
  f.isa = resolveIsa(options.isa);
  f.kernels = f.isa == CpuIsa::Scalar ? nullptr : &shadeKernels(f.isa);
  f.view.eye = scene.eye;
  f.view.towardCamera = scene.towardCamera;
  f.view.orthographic = scene.orthographic;
  f.view.lights = scene.shadingLights.data();
  f.view.lightCount = int(scene.shadingLights.size());
  f.view.lightShadow = nullptr;
  f.clipFromWorld = scene.clipFromWorld;
  f.clearColor = glm::vec4(rs.background, 0.0f);
  f.view.environment = nullptr;
  if (scene.environment) {
    f.environment.light = scene.environmentLighting;
    f.environment.sampler = scene.environment->sampler();
    f.view.environment = &f.environment;
    // The environment background is composited under the frame afterwards (environmentBackground).
    if (scene.lights.at(std::size_t(scene.environmentLight)).background) f.clearColor = glm::vec4(0.0f);
  }
  f.view.environmentScale = 1.0f;
  f.shadows = nullptr;
  f.shadowPass = false;
  f.depthLight = nullptr;
  prepareSteps(scene, drawOrder(scene), f);
}

// The environment background, as the GL backend draws it before the objects: at each pixel
// centre the ray from the near to the far plane looked up by environmentBackground, alpha 1,
// under the frame (cleared to 0 for it): pixel + (1 - alpha) background, which is what
// blending and coverage over that background give. Pixels the frame covers (alpha 1) need
// no lookup. An affine worldFromClip (an orthographic camera) gives every pixel the same
// ray direction, so one lookup serves them all; otherwise a row's near and far points are
// its ndcY terms plus ndcX times the matrix's first column, summed as glm's product sums
// them (the same doubles as the whole product per pixel).
void environmentBackground(const scene::PreparedScene& scene, const shading::EnvironmentShading& e, Image& image,
                           tbb::task_arena& arena) {
  const glm::dmat4 m = glm::inverse(glm::dmat4(scene.clipFromWorld));
  const glm::mat4& c = scene.clipFromWorld;
  const bool affine = c[0][3] == 0.0f && c[1][3] == 0.0f && c[2][3] == 0.0f;
  const auto direction = [](const glm::dvec4& nearPoint, const glm::dvec4& farPoint) {
    return glm::vec3(glm::normalize(glm::dvec3(farPoint) / farPoint.w - glm::dvec3(nearPoint) / nearPoint.w));
  };
  const glm::vec4 fixed =
      affine ? glm::vec4(e.sampler.environmentBackground(e.light, direction(m * glm::dvec4(0.0, 0.0, -1.0, 1.0),
                                                                            m * glm::dvec4(0.0, 0.0, 1.0, 1.0))),
                         1.0f)
             : glm::vec4(0.0f);
  const int w = image.width(), h = image.height();
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
      for (int row = rows.begin(); row != rows.end(); ++row) {
        const double ndcY = (double(h - 1 - row) + 0.5) / double(h) * 2.0 - 1.0;  // GL window row
        const glm::dvec4 y = m[1] * ndcY;
        const glm::dvec4 nearZw = m[2] * -1.0 + m[3], farZw = m[2] * 1.0 + m[3];
        glm::vec4* px = &image.at(0, row);
        for (int x = 0; x < w; ++x) {
          if (px[x].w == 1.0f) continue;  // covered: + 0 background
          glm::vec4 background = fixed;
          if (!affine) {
            const glm::dvec4 xy = m[0] * ((double(x) + 0.5) / double(w) * 2.0 - 1.0) + y;
            background = glm::vec4(e.sampler.environmentBackground(e.light, direction(xy + nearZw, xy + farZw)), 1.0f);
          }
          px[x] += (1.0f - px[x].w) * background;
        }
      }
    });
  });
}

// The shadow pass (docs/shadows.md, "Rendering a map"): every item in scene order, no
// culling, one sample, perspective-correct world positions, cleared to depth 1 and value 1.
// setViewport, clipFromWorld and depthLight are set per layer.
void prepareShadowFrame(const scene::PreparedScene& scene, const RenderOptions& options, FrameContext& f) {
  f.scene = &scene;
  setSamplePattern(f, 1);
  f.shading = scene::Shading::Phong;  // unused: the steps' path is ShadowDepth
  f.shadowPass = true;
  f.perspective = true;
  f.strategy = options.strategy;
  f.countWrites = false;
  f.isa = resolveIsa(options.isa);
  f.kernels = f.isa == CpuIsa::Scalar ? nullptr : &shadeKernels(f.isa);
  f.view = ShadeFrameConstants{};
  f.clearColor = glm::vec4(1.0f);
  f.shadows = nullptr;
  std::vector<DrawStep> steps(scene.items.size());
  for (std::size_t i = 0; i < steps.size(); ++i) steps[i] = {i, CullFace::None, false};
  prepareSteps(scene, steps, f);
}

// Where rasterizeTiles resolves to: the image (and the write counts), or in the shadow pass
// a map layer (row y of the light's window at texels + y * rowStride).
struct TileTarget {
  Image* image = nullptr;
  Image* writeCounts = nullptr;
  float* texels = nullptr;
  std::size_t rowStride = 0;
  // With one sample and every step opaque, a pixel's colour was written iff its depth is
  // below the cleared 1 (GL_LESS), so the resolve picks colour or background by depth and
  // the tile's colours need no clearing. Blending (and deferred depth) reads or leaves them.
  bool colorByDepth = false;
};

// Places the tile and clears its samples: depth 1, the background colour (unless the resolve
// picks it by depth), no writes; in the shadow pass its texels in the map layer to 1.
void clearTile(const FrameContext& f, std::size_t ti, const TileTarget& target, TileBuffer& tile) {
  tile.x0 = int(ti % std::size_t(f.tilesX)) * kTileSize;
  tile.y0 = int(ti / std::size_t(f.tilesX)) * kTileSize;
  tile.w = std::min(kTileSize, f.width - tile.x0);
  tile.h = std::min(kTileSize, f.height - tile.y0);
  tile.fragments = 0;
  const int samples = f.samples->count;
  if (target.texels) {  // the shadow pass: depths into the map layer (GL rows), one sample
    tile.texels = target.texels + std::size_t(tile.y0) * target.rowStride + std::size_t(tile.x0);
    tile.texelStride = target.rowStride;
    for (int y = 0; y < tile.h; ++y) {
      std::fill_n(tile.depth.begin() + std::ptrdiff_t(tile.index(0, y)), tile.w, 1.0f);
      std::fill_n(tile.texels + std::size_t(y) * tile.texelStride, tile.w, f.clearColor.x);
    }
    return;
  }
  for (int y = 0; y < tile.h; ++y) {
    const std::size_t row = tile.index(0, y) * std::size_t(samples);
    const std::size_t n = std::size_t(tile.w) * std::size_t(samples);
    std::fill_n(tile.depth.begin() + std::ptrdiff_t(row), n, 1.0f);
    if (!target.colorByDepth) std::fill_n(tile.color.begin() + std::ptrdiff_t(row), n, f.clearColor);
    if (f.countWrites) std::fill_n(tile.writes.begin() + std::ptrdiff_t(row), n, std::uint16_t(0));
  }
}

// The tile's triangles from every chunk in submission order through the strategy's
// rasterizer; the phong lanes are lit when the step changes and at the end.
void drawTile(const FrameContext& f, std::size_t ti, TileBuffer& tile) {
  const auto rasterizeBin = f.strategy == RasterStrategy::Scanline ? rasterizeBinScanline : rasterizeBinTiled;
  const StepShading* step = nullptr;
  for (std::size_t c = 0; c < f.chunkCount; ++c) {
    const Chunk& chunk = f.chunks[c];
    if (chunk.binOffsets[ti] == chunk.binOffsets[ti + 1]) continue;
    if (step != &f.steps[chunk.step]) {
      if (step) flushPhongLanes(f, *step, tile);
      step = &f.steps[chunk.step];
    }
    rasterizeBin(f, chunk, ti, tile);
  }
  if (step) flushPhongLanes(f, *step, tile);
}

// The tile's samples into the image: their mean (linear, unclamped), alpha = coverage, and
// the write counts. One sample without write counts: the tile's buffers are swapped out, to
// be resolved while the next tile is lit (TileBuffer::PendingResolve), after the rest of the
// previous one.
void resolveTile(const FrameContext& f, const TileTarget& target, TileBuffer& tile) {
  const int samples = f.samples->count;
  if (samples == 1 && !target.writeCounts) {
    tile.resolvePending(*f.kernels, kTileSize);
    std::swap(tile.depth, tile.pending.depth);
    std::swap(tile.color, tile.pending.color);
    TileBuffer::PendingResolve& p = tile.pending;
    p.out = &target.image->at(tile.x0, f.height - 1 - tile.y0);
    p.outStride = -std::ptrdiff_t(f.width);
    p.w = tile.w;
    p.rows = tile.h;
    p.next = 0;
    p.byDepth = target.colorByDepth;
    p.background = f.clearColor;
    return;
  }
  const float inv = 1.0f / float(samples);
  for (int y = 0; y < tile.h; ++y) {
    const int imageRow = f.height - 1 - (tile.y0 + y);
    glm::vec4* out = &target.image->at(tile.x0, imageRow);
    for (int x = 0; x < tile.w; ++x) {
      const std::size_t base = tile.index(x, y) * std::size_t(samples);
      if (samples == 1) {
        out[x] = tile.color[base];
        continue;
      }
      glm::vec4 sum(0.0f);
      for (int s = 0; s < samples; ++s) sum += tile.color[base + std::size_t(s)];
      out[x] = sum * inv;
    }
    if (!target.writeCounts) continue;
    for (int x = 0; x < tile.w; ++x) {
      const std::size_t base = tile.index(x, y) * std::size_t(samples);
      std::uint16_t maxWrites = 0;
      for (int s = 0; s < samples; ++s) maxWrites = std::max(maxWrites, tile.writes[base + std::size_t(s)]);
      target.writeCounts->at(tile.x0 + x, imageRow) = glm::vec4(float(maxWrites), 0.0f, 0.0f, 1.0f);
    }
  }
}

// Every tile: cleared, drawn, resolved. Each tile writes only its own pixels, so the result
// does not depend on which thread ran it.
void rasterizeTiles(const FrameContext& f, std::vector<TileBuffer>& buffers, TileTarget target,
                    std::vector<std::uint64_t>& fragments) {
  const std::size_t tileCount = std::size_t(f.tilesX) * std::size_t(f.tilesY);
  fragments.assign(tileCount, 0);
  target.colorByDepth =
      !target.texels && f.samples->count == 1 && !f.countWrites &&
      std::none_of(f.steps.begin(), f.steps.end(), [](const StepShading& st) { return st.deferDepth; });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, tileCount, 1),
                    [&](const tbb::blocked_range<std::size_t>& range) {
                      TileBuffer& tile = buffers[std::size_t(tbb::this_task_arena::current_thread_index())];
                      // Nothing is pending between ranges: each resolves its last tile before it returns (a
                      // frame cut short by an error may not have).
                      tile.pending.rows = 0;
                      for (std::size_t ti = range.begin(); ti != range.end(); ++ti) {
                        clearTile(f, ti, target, tile);
                        drawTile(f, ti, tile);
                        fragments[ti] = tile.fragments;
                        if (!target.texels) resolveTile(f, target, tile);  // the shadow pass writes in place
                      }
                      tile.resolvePending(*f.kernels, kTileSize);
#if defined(__SSE2__)
                      // The streaming stores are visible before these tiles count as done (once per range).
                      _mm_sfence();
#endif
                    });
}

bool castsShadows(const scene::PreparedScene& scene) {
  return std::any_of(scene.lights.begin(), scene.lights.end(),
                     [](const scene::Light& l) { return l.shadows && l.type != shading::LIGHT_AMBIENT; });
}

}  // namespace

CpuRenderer::CpuRenderer() : m_state(std::make_unique<State>()) {}
CpuRenderer::~CpuRenderer() = default;

RenderResult CpuRenderer::render(const scene::PreparedScene& scene, const RenderOptions& options) {
  RenderResult result;
  render(scene, options, result);
  return result;
}

void CpuRenderer::beginFrame(int threads) {
  State& st = *m_state;
  if (!st.arena || st.arenaThreads != threads) {
    st.arena = std::make_unique<tbb::task_arena>(threads);
    st.arenaThreads = threads;
  }
  st.tiles.resize(std::size_t(threads));
  st.shadowTiles.resize(std::size_t(threads));
}

void CpuRenderer::prepareShadows(const scene::PreparedScene& scene, const RenderOptions& options, bool mapsOnly,
                                 RenderStats& stats) {
  State& st = *m_state;
  FrameShadows& sh = st.shadows;
  sh.setup = scene::computeShadowSetup(scene);
  sh.lightShadow.assign(scene.shadingLights.size(), -1);
  for (std::size_t i = 0; i < sh.lightShadow.size() && i < sh.setup.lightShadow.size(); ++i)
    sh.lightShadow[i] = sh.setup.lightShadow[i];
  sh.exact = nullptr;
  if (!mapsOnly && sh.setup.hasExact()) {
    bool same = st.exact && st.exactGeometry.size() == scene.items.size();
    for (std::size_t i = 0; same && i < scene.items.size(); ++i)
      same = st.exactGeometry[i].first == scene.items[i].mesh &&
             st.exactGeometry[i].second == scene.items[i].worldFromObject;
    if (!same) {
      st.exact = std::make_unique<ExactShadows>(scene);
      st.exactGeometry.clear();
      for (const scene::DrawItem& d : scene.items) st.exactGeometry.emplace_back(d.mesh, d.worldFromObject);
    }
    sh.exact = st.exact.get();
  }
  if (!sh.setup.hasMaps()) return;
  const std::size_t layerTexels = std::size_t(sh.setup.layerSize) * std::size_t(sh.setup.layerSize);
  const std::size_t texelCount = std::size_t(sh.setup.layerCount) * layerTexels;
  if (sh.texelCount != texelCount) {
    sh.texels.reset();  // before the new allocation: the old one may be large
    sh.texels.reset(new float[texelCount]);
    sh.texelCount = texelCount;
  }
  for (TileBuffer& t : st.shadowTiles)
    if (t.samples != 1 || t.depth.empty() || !t.writes.empty()) t.allocate(1, false);
  FrameContext& sf = st.shadowFrame;
  prepareShadowFrame(scene, options, sf);
  st.arena->execute([&] {
    for (const scene::LightShadow& ls : sh.setup.lights) {
      if (ls.layerCount == 0) continue;  // filter exact: no map
      sf.depthLight = &ls.params;
      setViewport(sf, ls.settings.mapSize, ls.settings.mapSize);
      for (int i = 0; i < ls.layerCount; ++i) {
        sf.clipFromWorld = ls.layerClipFromWorld[std::size_t(i)];
        float* texels = sh.texels.get() + std::size_t(ls.params.layer + i) * layerTexels;
        if (sf.isa == CpuIsa::Scalar) {
          drawReference(sf, nullptr, nullptr, texels, std::size_t(sh.setup.layerSize), stats);
          continue;
        }
        runVertexStage(sf);
        runSetupStage(sf);
        TileTarget target;
        target.texels = texels;
        target.rowStride = std::size_t(sh.setup.layerSize);
        rasterizeTiles(sf, st.shadowTiles, target, st.fragments);
        stats.vertexInvocations += sf.window.size();
        for (std::size_t c = 0; c < sf.chunkCount; ++c) stats.trianglesDrawn += sf.chunks[c].survivors.size();
        for (std::uint64_t n : st.fragments) stats.fragmentInvocations += n;
      }
    }
  });
  sf.depthLight = nullptr;
}

void CpuRenderer::render(const scene::PreparedScene& input, const RenderOptions& options, RenderResult& result) {
  const auto start = std::chrono::steady_clock::now();
  requireRasterShading(input);
  State& st = *m_state;
  const scene::PreparedScene& scene = st.backSides.expand(input);
  FrameContext& f = st.frame;
  prepareFrame(scene, options, f);

  // Every pixel is resolved from a tile (rasterizeTiles), so the image needs no clearing.
  if (result.image.width() != f.width || result.image.height() != f.height)
    result.image = Image(f.width, f.height, Image::kUninitialized);
  if (options.countWrites) {
    if (result.writeCounts.width() != f.width || result.writeCounts.height() != f.height)
      result.writeCounts = Image(f.width, f.height);
  } else {
    result.writeCounts = Image();
  }
  result.stats = RenderStats{};
  RenderStats& stats = result.stats;
  SHADELAB_ASSERT(options.threads >= 0, "render::cpu::renderCPU(): threads must be >= 0");
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  // TBB caps its workers at the hardware's threads; lift the cap for an explicit larger count
  // (the determinism tests run 8 threads on 2 cores).
  std::optional<tbb::global_control> allow;
  if (threads > tbb::info::default_concurrency())
    allow.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  beginFrame(threads);
  // Wakes a worker now, so that it is running when the vertex stage starts rather than
  // joining it late.
  if (threads > 1) st.arena->enqueue([] {});
  for (TileBuffer& t : st.tiles)
    if (t.samples != f.samples->count || t.depth.empty() || t.writes.empty() != !options.countWrites)
      t.allocate(f.samples->count, options.countWrites);
  if (castsShadows(scene)) {
    prepareShadows(scene, options, false, stats);  // the maps first, as GL renders them
    f.shadows = &st.shadows;
    f.view.lightShadow = st.shadows.lightShadow.data();
  }
  Image* writeCounts = options.countWrites ? &result.writeCounts : nullptr;
  if (f.isa == CpuIsa::Scalar) {
    drawReference(f, &result.image, writeCounts, nullptr, 0, stats);
  } else {
    st.arena->execute([&] {
      runVertexStage(f);
      runSetupStage(f);
      TileTarget target;
      target.image = &result.image;
      target.writeCounts = writeCounts;
      rasterizeTiles(f, st.tiles, target, st.fragments);
    });
    stats.vertexInvocations += f.window.size();
    for (std::size_t c = 0; c < f.chunkCount; ++c) stats.trianglesDrawn += f.chunks[c].survivors.size();
    for (std::uint64_t n : st.fragments) stats.fragmentInvocations += n;
  }
  if (f.view.environment && scene.lights.at(std::size_t(scene.environmentLight)).background)
    environmentBackground(scene, f.environment, result.image, *st.arena);
  stats.hasPipelineStatistics = true;
  stats.frameMilliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::vector<Image> CpuRenderer::shadowMapImages(const scene::PreparedScene& scene, const RenderOptions& options) {
  SHADELAB_ASSERT(options.threads >= 0, "render::cpu::CpuRenderer::shadowMapImages(): threads must be >= 0");
  State& st = *m_state;
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  std::optional<tbb::global_control> allow;
  if (threads > tbb::info::default_concurrency())
    allow.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  beginFrame(threads);
  RenderStats stats;
  prepareShadows(scene, options, true, stats);
  const FrameShadows& sh = st.shadows;
  std::vector<Image> images(std::size_t(sh.setup.layerCount));
  const std::size_t layerSize = std::size_t(sh.setup.layerSize);
  for (const scene::LightShadow& ls : sh.setup.lights) {
    const int n = ls.settings.mapSize;
    for (int i = 0; i < ls.layerCount; ++i) {
      const float* layer = sh.texels.get() + std::size_t(ls.params.layer + i) * layerSize * layerSize;
      Image& img = images[std::size_t(ls.params.layer + i)];
      img = Image(n, n);
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const float d = layer[std::size_t(y) * layerSize + std::size_t(x)];
          img.at(x, n - 1 - y) = glm::vec4(d, d, d, 1.0f);
        }
    }
  }
  return images;
}

RenderResult renderCPU(const scene::PreparedScene& scene, const RenderOptions& options) {
  CpuRenderer renderer;
  return renderer.render(scene, options);
}

}  // namespace shadelab::render::cpu
