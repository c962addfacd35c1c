// Textured steps' fragments, as shaders/gl/scene.frag shades them with TEXTURES: the UVs and
// their analytic screen derivatives from the triangle's plane gradients (shaders/gl/
// textures.glsl's uvFootprint takes the same from screen differences of affine quantities),
// the level of detail and material formulas of shading/texture.glsl, and core/texture.h's
// sampleTrilinear, the filter the GL backend's textureLod applies. Phong fragments of a
// material without layers (StepShading::texturedLanes) go into the tile's lanes as fragment
// lists: their footprints, taps and material inputs computed side by side by the kernels
// (texture_lanes.cpp, the same values as the one-fragment functions here), their texels read
// here, lit 64 at a time like untextured ones (ShadeLanes::textures); a coat's or sheen's
// fragment is lit alone in all lanes (shadeTexturedPhong).
#include <shadelab/render/cpu/fragment_stage.h>

#include <shadelab/core/error.h>
#include <shadelab/core/texture.h>
#include <shadelab/shading/texture.h>

#include <glm/geometric.hpp>

#include <algorithm>

namespace shadelab::render::cpu {

UvFootprint uvFootprint(const AttributePlanes& planes, std::int32_t dX, std::int32_t dY) {
  const double x = double(dX), y = double(dY);
  const auto plane = [&](int k) { return planes.q0[k] + planes.dqdX[k] * x + planes.dqdY[k] * y; };
  const int last = planes.count;  // 1 / w_clip's plane
  const double r = planes.perspective ? plane(last) : 1.0;
  const float rf = float(r);
  const float drx = planes.perspective ? float(planes.dqdX[last] * kSubpixelOne) : 0.0f;
  const float dry = planes.perspective ? float(planes.dqdY[last] * kSubpixelOne) : 0.0f;
  UvFootprint f;
  if (planes.count == kTexturedPlanes)
    for (int k = 0; k < 4; ++k) f.vertexColor[k] = float(plane(4 + k) / r);
  for (int set = 0; set < 2; ++set) {
    const int k = 2 * set;
    const glm::vec2 uv(float(plane(k) / r), float(plane(k + 1) / r));
    const glm::vec2 dqx(float(planes.dqdX[k] * kSubpixelOne), float(planes.dqdX[k + 1] * kSubpixelOne));
    const glm::vec2 dqy(float(planes.dqdY[k] * kSubpixelOne), float(planes.dqdY[k + 1] * kSubpixelOne));
    f.uv[std::size_t(set)] = uv;
    f.ddx[std::size_t(set)] = shading::perspectiveUvDerivative(uv, rf, dqx, drx);
    f.ddy[std::size_t(set)] = shading::perspectiveUvDerivative(uv, rf, dqy, dry);
  }
  return f;
}

using Slots = scene::MaterialTextures;
static_assert(Slots::kSlots[kBaseColorSlot] == &Slots::baseColor &&
              Slots::kSlots[kMetallicRoughnessSlot] == &Slots::metallicRoughness &&
              Slots::kSlots[kNormalSlot] == &Slots::normal && Slots::kSlots[kOcclusionSlot] == &Slots::occlusion &&
              Slots::kSlots[kEmissiveSlot] == &Slots::emissive);

namespace {

// Where the slot's texture is read at the footprint: its transformed UV, trilinear at the
// level of detail of its derivatives.
TrilinearTaps slotTaps(const scene::TextureBinding& slot, const UvFootprint& f) {
  const std::size_t set = slot.texCoord == 1 ? 1 : 0;
  const glm::mat3& m = slot.uvTransform;
  const glm::vec3 row0(m[0][0], m[1][0], m[2][0]);
  const glm::vec3 row1(m[0][1], m[1][1], m[2][1]);
  const MipLevel& level0 = slot.texture->levels.front();
  const float lod = shading::textureLodFromDerivatives(shading::transformUvDerivative(row0, row1, f.ddx[set]),
                                                       shading::transformUvDerivative(row0, row1, f.ddy[set]),
                                                       glm::vec2(float(level0.width), float(level0.height)));
  return trilinearTaps(*slot.texture, shading::transformUv(row0, row1, f.uv[set]), lod, slot.wrapS, slot.wrapT);
}

// Whether two slots are read at the same texels at every footprint.
bool readAlike(const scene::TextureBinding& a, const scene::TextureBinding& b) {
  return (a.texCoord == 1) == (b.texCoord == 1) && a.uvTransform == b.uvTransform && a.wrapS == b.wrapS &&
         a.wrapT == b.wrapT && sameLevelSizes(*a.texture, *b.texture);
}

}  // namespace

glm::vec4 sampleSlot(const std::optional<scene::TextureBinding>& slot, const UvFootprint& f) {
  if (!slot) return glm::vec4(1.0f);
  return sampleTaps(*slot->texture, slotTaps(*slot, f));
}

SlotSampler::SlotSampler(const scene::MaterialTextures& textures) {
  for (std::size_t k = 0; k < kLaneSlots; ++k) {
    const std::optional<scene::TextureBinding>& slot = textures.*scene::MaterialTextures::kSlots[k];
    if (!slot) continue;
    int group = -1;
    for (int g = 0; g < m_groups && group < 0; ++g)
      if (readAlike(*slot, *m_first[std::size_t(g)])) group = g;
    if (group < 0) {
      m_first[std::size_t(m_groups)] = &*slot;
      const glm::mat3& m = slot->uvTransform;
      const MipLevel& level0 = slot->texture->levels.front();
      TapGroup& t = m_tapGroups[std::size_t(m_groups)];
      t.set = slot->texCoord == 1 ? 1 : 0;
      t.row0 = glm::vec3(m[0][0], m[1][0], m[2][0]);
      t.row1 = glm::vec3(m[0][1], m[1][1], m[2][1]);
      t.size = glm::vec2(float(level0.width), float(level0.height));
      t.last = int(slot->texture->levels.size()) - 1;
      t.wrapS = slot->wrapS;
      t.wrapT = slot->wrapT;
      group = m_groups++;
    }
    m_maps[std::size_t(m_mapCount++)] = {k, group, slot->texture.get()};
  }
}

bool SlotSampler::takes(const scene::MaterialTextures& textures) {
  for (std::size_t k = 0; k < kLaneSlots; ++k) {
    const std::optional<scene::TextureBinding>& slot = textures.*scene::MaterialTextures::kSlots[k];
    if (!slot) continue;
    const std::vector<MipLevel>& levels = slot->texture->levels;
    if (levels.empty() || levels.size() > 32) return false;
    for (std::size_t l = 0; l < levels.size(); ++l)
      if (levels[l].width != std::max(1, levels[0].width >> l) ||
          levels[l].height != std::max(1, levels[0].height >> l))
        return false;
  }
  return true;
}

namespace {

void setLaneTaps(TapLanes& lanes, int i, const TrilinearTaps& t) {
  lanes.level[i] = t.level;
  lanes.two[i] = t.two ? 1 : 0;
  lanes.t[i] = t.t;
  for (int k = 0; k < (t.two ? 2 : 1); ++k) {
    const BilinearTaps& b = t.taps[k];
    lanes.i0[k][i] = b.i0;
    lanes.i1[k][i] = b.i1;
    lanes.j0[k][i] = b.j0;
    lanes.j1[k][i] = b.j1;
    lanes.ax[k][i] = b.ax;
    lanes.ay[k][i] = b.ay;
  }
}

}  // namespace

void SlotSampler::taps(const ShadeKernels& kernels, const UvLanes& uv, int n, Taps& out) const {
  for (int g = 0; g < m_groups; ++g) {
    const TapGroup& group = m_tapGroups[std::size_t(g)];
    TapLanes& lanes = out.group[g];
    // The footprints side by side; the logarithm (libm's log2f, as textureLodFromDerivatives
    // calls it) one lane at a time.
    kernels.footprintLanes(group, uv, n, lanes.lod);
    for (int i = 0; i < n; ++i) lanes.lod[i] = shading::textureLodFromFootprintSquared(lanes.lod[i]);
    kernels.tapLanes(group, uv, n, lanes);
    const scene::TextureBinding& first = *m_first[std::size_t(g)];
    for (int i = 0; i < n; ++i)
      if (lanes.outside[i])
        setLaneTaps(lanes, i,
                    trilinearTaps(*first.texture, glm::vec2(lanes.uv[0][i], lanes.uv[1][i]), lanes.lod[i], first.wrapS,
                                  first.wrapT));
  }
  // Map by map, as read() reads them; the four texels of each level a lane reads.
  for (int k = 0; k < m_mapCount; ++k) {
    const Texture& texture = *m_maps[std::size_t(k)].texture;
    const TapLanes& t = out.group[m_maps[std::size_t(k)].group];
    for (int i = 0; i < n; ++i)
      for (int l = 0; l <= t.two[i]; ++l) {
        const MipLevel& level = texture.levels[std::size_t(t.level[i] + l)];
        const std::size_t w = std::size_t(level.width);
        const glm::vec4* row0 = level.texels.data() + std::size_t(t.j0[l][i]) * w;
        const glm::vec4* row1 = level.texels.data() + std::size_t(t.j1[l][i]) * w;
        for (const glm::vec4* texel : {row0 + t.i0[l][i], row0 + t.i1[l][i], row1 + t.i0[l][i], row1 + t.i1[l][i]})
          prefetchTexel(texel);
      }
  }
}

void SlotSampler::read(const Taps& taps, int n, float (*texels)[4][kLanes]) const {
  for (int k = 0; k < m_mapCount; ++k) {
    const Map& m = m_maps[std::size_t(k)];
    const TapLanes& t = taps.group[m.group];
    float(*rows)[kLanes] = texels[m.slot];
    for (int i = 0; i < n; ++i) {
      const glm::vec4 texel = sampleTaps(*m.texture, t.level[i], t.two[i] != 0, t.t[i],
                                         {t.i0[0][i], t.i1[0][i], t.j0[0][i], t.j1[0][i], t.ax[0][i], t.ay[0][i]},
                                         {t.i0[1][i], t.i1[1][i], t.j0[1][i], t.j1[1][i], t.ax[1][i], t.ay[1][i]});
      for (int c = 0; c < 4; ++c) rows[c][i] = texel[c];
    }
  }
}

namespace {

// An absent map's texels: vec4(1) in every lane.
struct OneTexels {
  alignas(64) float rows[4][kLanes];
};
const OneTexels kOneTexels = [] {
  OneTexels t;
  for (float(&row)[kLanes] : t.rows) std::fill_n(row, kLanes, 1.0f);
  return t;
}();

}  // namespace

void SlotSampler::point(const float (*texels)[4][kLanes], TexturedLaneInputs& inputs) const {
  for (std::size_t k = 0; k < kLaneSlots; ++k) inputs.texels[k] = kOneTexels.rows;
  for (int k = 0; k < m_mapCount; ++k) inputs.texels[m_maps[std::size_t(k)].slot] = texels[m_maps[std::size_t(k)].slot];
}

shading::SurfaceMaterial texturedSurface(const shading::SurfaceMaterial& m, const scene::MaterialTextures& tex,
                                         const UvFootprint& uv, glm::vec4 base, glm::vec3 n, glm::vec4 tangent) {
  shading::SurfaceMaterial r = shading::texturedMaterial(m, base, sampleSlot(tex.metallicRoughness, uv));
  r = shading::texturedLayers(r, sampleSlot(tex.clearcoat, uv), sampleSlot(tex.clearcoatRoughness, uv),
                              sampleSlot(tex.specular, uv), sampleSlot(tex.specularColor, uv),
                              sampleSlot(tex.sheenColor, uv), sampleSlot(tex.sheenRoughness, uv));
  r.clearcoatNormal = shading::texturedCoatNormal(n, glm::vec3(tangent), tangent.w, tex.clearcoatNormal.has_value(),
                                                  sampleSlot(tex.clearcoatNormal, uv),
                                                  tex.clearcoatNormal ? tex.clearcoatNormal->scale : 1.0f);
  return r;
}

namespace {

// The samples' depths of a mask cut-out's fragment that the test passed, as the rasterizer
// tested them (pixel corner + sample offset).
void writeMaskDepths(const FrameContext& frame, const SetupTriangle& tri, const DepthPlane& zPlane, TileBuffer& tile,
                     std::size_t fragment) {
  const std::int64_t X = std::int64_t(tile.fragDX[fragment]) + tri.x[0] - kHalfPixel;
  const std::int64_t Y = std::int64_t(tile.fragDY[fragment]) + tri.y[0] - kHalfPixel;
  const unsigned samples = tile.fragMask[fragment];
  float* depth = &tile.depth[std::size_t(tile.fragPixel[fragment]) * std::size_t(tile.samples)];
  const SamplePattern& pattern = *frame.samples;
  for (int s = 0; s < tile.samples; ++s)
    if (samples & (1u << s))
      depth[s] = zPlane.at(X + pattern.fixed[std::size_t(s)].x, Y + pattern.fixed[std::size_t(s)].y);
}

// Phong with textures: every map at one fragment (its interpolated values column i of
// `interpolated`), the fragment alone in all lanes; returns its colour.
glm::vec3 shadeTexturedPhong(const FrameContext& frame, const StepShading& step, const float (*interpolated)[kLanes],
                             int i, glm::vec3 ng, const UvFootprint& uv, glm::vec4 base, ShadeLanes& lanes) {
  const scene::MaterialTextures& tex = *step.textures;
  glm::vec3 nn(interpolated[kLaneN][i], interpolated[kLaneN + 1][i], interpolated[kLaneN + 2][i]);
  nn = glm::normalize(nn);
  for (int l = 0; l < kLanes; ++l) {
    for (int k = 0; k < kLaneValues; ++k) lanes.values[k][l] = interpolated[k][i];
    for (int k = 0; k < 3; ++k) {
      lanes.values[kLaneN + k][l] = nn[k];
      lanes.geometricNormal[k][l] = ng[k];
    }
  }
  // The shadow lookup keeps the geometric (unperturbed) normal.
  if (frame.shadows) shadowLanes(frame, lanes, 1, true);
  if (tex.normal) {
    const glm::vec3 t(interpolated[kLaneT][i], interpolated[kLaneT + 1][i], interpolated[kLaneT + 2][i]);
    const glm::vec3 pn =
        shading::perturbNormal(nn, t, interpolated[kLaneT + 3][i], sampleSlot(tex.normal, uv), tex.normal->scale);
    for (int l = 0; l < kLanes; ++l)
      for (int k = 0; k < 3; ++k) lanes.values[kLaneN + k][l] = pn[k];
  }
  ShadeConstants constants = step.constants;
  constants.surface = texturedSurface(step.constants.surface, tex, uv, base, nn,
                                      glm::vec4(interpolated[kLaneT][i], interpolated[kLaneT + 1][i],
                                                interpolated[kLaneT + 2][i], interpolated[kLaneT + 3][i]));
  constants.emissive =
      shading::surfaceEmission(constants.surface, step.constants.emissive * glm::vec3(sampleSlot(tex.emissive, uv)));
  ShadeFrameConstants view = frame.view;
  std::array<shading::PunctualLight, scene::kMaxLights> occludedLights;
  if (tex.occlusion) {
    // lightOcclusion scales an ambient light's shadeLight result, which is linear in its
    // radiance (ambientResponse * radiance): scale the radiance instead; the environment's
    // by environmentScale.
    const float occlusionR = sampleSlot(tex.occlusion, uv).x;
    for (int k = 0; k < frame.view.lightCount; ++k) {
      occludedLights[std::size_t(k)] = frame.view.lights[k];
      occludedLights[std::size_t(k)].radiance *=
          shading::lightOcclusion(frame.view.lights[k].type, occlusionR, tex.occlusion->scale);
    }
    view.lights = occludedLights.data();
    view.environmentScale = shading::lightOcclusion(shading::LIGHT_AMBIENT, occlusionR, tex.occlusion->scale);
  }
  lanes.count = 1;  // the fragment alone: the per-lane loops need not repeat it
  frame.kernels->shade(view, constants, lanes, true);
  return glm::vec3(lanes.color[0][0], lanes.color[1][0], lanes.color[2][0]);
}

// A mask cut-out's lanes [l0, l0 + count) (fragments from `first`): the discarded ones (alpha
// 0: no colour, no depth) taken out, the others moved down in order, their depths written
// (unless the step blends); returns how many are kept.
int keepUndiscarded(const FrameContext& frame, const StepShading& step, const SetupTriangle& tri,
                    const DepthPlane& zPlane, TileBuffer& tile, int first, int l0, int count) {
  ShadeLanes& s = tile.lanes;
  LaneTextures& t = s.textures;
  int kept = 0;
  for (int i = 0; i < count; ++i) {
    const int from = l0 + i, to = l0 + kept;
    if (tile.laneAlpha[std::size_t(from)] == 0.0f) continue;
    if (!step.blend) writeMaskDepths(frame, tri, zPlane, tile, std::size_t(first + i));
    ++kept;
    if (to == from) continue;
    for (float(&row)[kLanes] : s.values) row[to] = row[from];
    for (float(&row)[kLanes] : s.visibility) row[to] = row[from];
    for (int k = 0; k < 3; ++k) {
      t.base[k][to] = t.base[k][from];
      t.emissive[k][to] = t.emissive[k][from];
    }
    for (float(&row)[kLanes] : t.metallicRoughness) row[to] = row[from];
    t.occlusion[to] = t.occlusion[from];
    tile.lanePixel[std::size_t(to)] = tile.lanePixel[std::size_t(from)];
    tile.laneMask[std::size_t(to)] = tile.laneMask[std::size_t(from)];
    tile.laneAlpha[std::size_t(to)] = tile.laneAlpha[std::size_t(from)];
  }
  return kept;
}

// Phong with textures in the tile's lanes (StepShading::texturedLanes): the fragment list
// straight into the lanes, as many at a time as they have room for: interpolated, its maps'
// taps and texels and its material inputs computed side by side (the kernels'
// texturedLaneInputs), its shadows looked up one fragment at a time (about the normal before
// the normal map, as shadeTexturedPhong); a mask's discarded fragments taken out again.
void appendTexturedLanes(const FrameContext& frame, const StepShading& step, const SetupTriangle& tri,
                         const std::array<Varyings, 3>& v, TileBuffer& tile, int n) {
  const scene::MaterialTextures& tex = *step.textures;
  const AttributePlanes uvPlanes = attributePlanes(tri, v, kVaryingUv, kTexturedPlanes, frame.perspective);
  const AttributePlanes planes = attributePlanes(tri, v, kVaryingPosition, kLaneValues, frame.perspective);
  const glm::vec3 ng = frame.shadows ? faceNormal(v) : glm::vec3(0.0f);
  const bool mask = tex.alphaMode == scene::AlphaMode::Mask;
  const DepthPlane zPlane(tri);
  shading::ShadowSampler sampler = frame.shadows ? shadowSampler(frame) : shading::ShadowSampler{};
  SlotSampler::Taps taps;
  UvLanes uv;
  alignas(64) float texels[kLaneSlots][4][kLanes];
  TexturedLaneInputs inputs;
  step.slots.point(texels, inputs);
  inputs.emissive = step.constants.emissive;
  inputs.baseColor = step.constants.surface.baseColor;
  inputs.unlit = step.constants.surface.model == shading::MODEL_UNLIT;
  inputs.normalMap = tex.normal.has_value();
  inputs.normalScale = tex.normal ? tex.normal->scale : 1.0f;
  inputs.occlusionStrength = tex.occlusion ? tex.occlusion->scale : 0.0f;
  ShadeLanes& s = tile.lanes;
  for (int first = 0; first < n;) {
    const int l0 = tile.laneCount;
    const int count = std::min(kLanes - l0, n - first);
    const std::int32_t* dX = &tile.fragDX[std::size_t(first)];
    const std::int32_t* dY = &tile.fragDY[std::size_t(first)];
    frame.kernels->interpolate(planes, dX, dY, count, &s.values[0][l0]);
    frame.kernels->uvLanes(uvPlanes, dX, dY, count, uv);
    step.slots.taps(*frame.kernels, uv, count, taps);
    step.slots.read(taps, count, texels);
    for (int i = 0; i < count; ++i) {
      const int l = l0 + i;
      if (frame.shadows) {
        const glm::vec3 nn =
            glm::normalize(glm::vec3(s.values[kLaneN][l], s.values[kLaneN + 1][l], s.values[kLaneN + 2][l]));
        const glm::vec3 p(s.values[kLaneP][l], s.values[kLaneP + 1][l], s.values[kLaneP + 2][l]);
        float visibility[kShadowRows];
        shadowVisibility(frame, sampler, p, phongShadowNormal(nn, ng), visibility);
        for (std::size_t k = 0; k < frame.shadows->setup.lights.size(); ++k) s.visibility[k][l] = visibility[k];
      }
      const std::size_t f = std::size_t(first + i);
      tile.lanePixel[std::size_t(l)] = tile.fragPixel[f];
      tile.laneMask[std::size_t(l)] = tile.fragMask[f];
      tile.laneAlpha[std::size_t(l)] =
          shading::surfaceAlpha(int(tex.alphaMode), step.opacity,
                                inputs.texels[kBaseColorSlot][3][i] * uv.vertexColor[3][i], tex.alphaCutoff);
    }
    frame.kernels->texturedLaneInputs(inputs, uv, count, s, l0);
    int kept = count;
    if (mask) kept = keepUndiscarded(frame, step, tri, zPlane, tile, first, l0, count);
    tile.laneCount = l0 + kept;
    first += count;
    if (tile.laneCount == kLanes) flushPhongLanes(frame, step, tile);
  }
}

}  // namespace

void TexturedSink::fragments(int n) {
  const FrameContext& frame = m_frame;
  const StepShading& step = m_step;
  const SetupTriangle& tri = m_tri;
  TileBuffer& tile = m_tile;
  const scene::MaterialTextures& tex = *step.textures;
  const std::array<Varyings, 3> v = m_source.varyings(tri);
  SHADELAB_ASSERT(frame.view.lightCount <= scene::kMaxLights,
                  "render::cpu::TexturedSink::fragments(): too many lights");
  if (step.texturedLanes) return appendTexturedLanes(frame, step, tri, v, tile, n);
  const AttributePlanes uvPlanes = attributePlanes(tri, v, kVaryingUv, kTexturedPlanes, frame.perspective);
  const bool flat = frame.shading == scene::Shading::Flat;
  const bool gouraud = frame.shading == scene::Shading::Gouraud;
  const AttributePlanes planes = flat      ? AttributePlanes{}
                                 : gouraud ? attributePlanes(tri, v, kVaryingColor, 3, frame.perspective)
                                           : attributePlanes(tri, v, kVaryingPosition, kLaneValues, frame.perspective);
  const glm::vec3 flatColor = flat ? m_source.flatColor() : glm::vec3(0.0f);
  const glm::vec3 ng = !flat && !gouraud && frame.shadows ? faceNormal(v) : glm::vec3(0.0f);
  const bool mask = tex.alphaMode == scene::AlphaMode::Mask;
  const bool writeDepth = mask && !step.blend;
  const DepthPlane zPlane(tri);
  alignas(64) ShadeLanes lanes;
  float interpolated[kLaneValues][kLanes];
  for (int first = 0; first < n; first += kLanes) {
    const int count = std::min(kLanes, n - first);
    if (!flat)
      frame.kernels->interpolate(planes, &tile.fragDX[std::size_t(first)], &tile.fragDY[std::size_t(first)], count,
                                 &interpolated[0][0]);
    for (int i = 0; i < count; ++i) {
      const std::size_t f = std::size_t(first + i);
      const UvFootprint uv = uvFootprint(uvPlanes, tile.fragDX[f], tile.fragDY[f]);
      const glm::vec4 base = sampleSlot(tex.baseColor, uv) * uv.vertexColor;
      const float alpha = shading::surfaceAlpha(int(tex.alphaMode), step.opacity, base.w, tex.alphaCutoff);
      if (mask && alpha == 0.0f) continue;  // discard: no colour, no depth
      if (writeDepth) writeMaskDepths(frame, tri, zPlane, tile, f);
      // Flat and gouraud: GL_MODULATE, the base colour texel times the colour lit at the
      // centroid or the vertices; phong: every map, lit here.
      const glm::vec3 color =
          flat      ? flatColor * glm::vec3(base)
          : gouraud ? glm::vec3(interpolated[0][i], interpolated[1][i], interpolated[2][i]) * glm::vec3(base)
                    : shadeTexturedPhong(frame, step, interpolated, i, ng, uv, base, lanes);
      writeFragment(frame, step, tile, tile.fragPixel[f], tile.fragMask[f], color, alpha);
    }
  }
}

}  // namespace shadelab::render::cpu
