// Textured steps' fragments, as shaders/gl/scene.frag shades them with TEXTURES: the UVs and
// their analytic screen derivatives from the triangle's plane gradients (shaders/gl/
// textures.glsl's uvFootprint takes the same from screen differences of affine quantities),
// the level of detail and material formulas of shading/texture.glsl, and core/texture.h's
// sampleTrilinear, the filter the GL backend's textureLod applies. Phong fragments of a
// material without layers (StepShading::texturedLanes) are sampled here and gathered into the
// tile's lanes with their materials (ShadeLanes::textures), lit 64 at a time like untextured
// ones; a coat's or sheen's fragment is lit alone in all lanes (shadeTexturedPhong).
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

// Lane i of `lanes` as trilinearTaps returns it.
TrilinearTaps laneTaps(const TapLanes& lanes, int i) {
  TrilinearTaps t;
  t.level = lanes.level[i];
  t.two = lanes.two[i] != 0;
  t.t = lanes.t[i];
  for (int k = 0; k < 2; ++k)
    t.taps[k] = {lanes.i0[k][i], lanes.i1[k][i], lanes.j0[k][i], lanes.j1[k][i], lanes.ax[k][i], lanes.ay[k][i]};
  return t;
}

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
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < m_mapCount; ++k)
      prefetchTaps(*m_maps[std::size_t(k)].texture, laneTaps(out.group[m_maps[std::size_t(k)].group], i));
}

void SlotSampler::read(const Taps& taps, int i, std::array<glm::vec4, kLaneSlots>& texels) const {
  for (int k = 0; k < m_mapCount; ++k) {
    const Map& m = m_maps[std::size_t(k)];
    texels[m.slot] = sampleTaps(*m.texture, laneTaps(taps.group[m.group], i));
  }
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

// Phong with textures in the tile's lanes (StepShading::texturedLanes): fragment f (column
// i of `interpolated`) with its maps sampled and its shadows looked up (about the normal
// before the normal map, as shadeTexturedPhong), appended to the lanes with its material.
void appendTexturedLane(const FrameContext& frame, const StepShading& step, const float (*interpolated)[kLanes], int i,
                        glm::vec3 ng, const std::array<glm::vec4, kLaneSlots>& texels, glm::vec4 base, float alpha,
                        shading::ShadowSampler& sampler, TileBuffer& tile, std::size_t f) {
  const scene::MaterialTextures& tex = *step.textures;
  ShadeLanes& s = tile.lanes;
  LaneTextures& t = s.textures;
  const int l = tile.laneCount;
  for (int k = 0; k < kLaneValues; ++k) s.values[k][l] = interpolated[k][i];
  const glm::vec3 nn =
      glm::normalize(glm::vec3(interpolated[kLaneN][i], interpolated[kLaneN + 1][i], interpolated[kLaneN + 2][i]));
  if (frame.shadows) {
    float visibility[kShadowRows];
    const glm::vec3 p(interpolated[kLaneP][i], interpolated[kLaneP + 1][i], interpolated[kLaneP + 2][i]);
    shadowVisibility(frame, sampler, p, phongShadowNormal(nn, ng), visibility);
    for (std::size_t k = 0; k < frame.shadows->setup.lights.size(); ++k) s.visibility[k][l] = visibility[k];
  }
  const glm::vec3 tangent(interpolated[kLaneT][i], interpolated[kLaneT + 1][i], interpolated[kLaneT + 2][i]);
  const glm::vec3 n = tex.normal ? shading::perturbNormal(nn, tangent, interpolated[kLaneT + 3][i], texels[kNormalSlot],
                                                          tex.normal->scale)
                                 : nn;
  for (int k = 0; k < 3; ++k) s.values[kLaneN + k][l] = n[k];
  const glm::vec4 mr = texels[kMetallicRoughnessSlot];
  // surfaceEmission reads the textured material's base colour for unlit ones only.
  const glm::vec3 textureEmission = step.constants.emissive * glm::vec3(texels[kEmissiveSlot]);
  const glm::vec3 emissive =
      step.constants.surface.model == shading::MODEL_UNLIT
          ? shading::surfaceEmission(shading::texturedMaterial(step.constants.surface, base, mr), textureEmission)
          : textureEmission;
  for (int k = 0; k < 3; ++k) {
    t.base[k][l] = base[k];
    t.emissive[k][l] = emissive[k];
  }
  t.metallicRoughness[0][l] = mr.y;
  t.metallicRoughness[1][l] = mr.z;
  t.occlusion[l] = tex.occlusion
                       ? shading::lightOcclusion(shading::LIGHT_AMBIENT, texels[kOcclusionSlot].x, tex.occlusion->scale)
                       : 1.0f;
  tile.lanePixel[std::size_t(l)] = tile.fragPixel[f];
  tile.laneMask[std::size_t(l)] = tile.fragMask[f];
  tile.laneAlpha[std::size_t(l)] = alpha;
  if (++tile.laneCount == kLanes) flushPhongLanes(frame, step, tile);
}

}  // namespace

void TexturedSink::fragments(int n) {
  const FrameContext& frame = m_frame;
  const StepShading& step = m_step;
  const SetupTriangle& tri = m_tri;
  TileBuffer& tile = m_tile;
  const scene::MaterialTextures& tex = *step.textures;
  const std::array<Varyings, 3> v = m_source.varyings(tri);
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
  SHADELAB_ASSERT(frame.view.lightCount <= scene::kMaxLights,
                  "render::cpu::TexturedSink::fragments(): too many lights");
  const bool inLanes = step.texturedLanes;
  shading::ShadowSampler sampler = frame.shadows ? shadowSampler(frame) : shading::ShadowSampler{};
  std::array<glm::vec4, kLaneSlots> texels;
  texels.fill(glm::vec4(1.0f));  // absent maps (SlotSampler::read writes the present ones)
  SlotSampler::Taps taps;
  UvLanes uvLanes;
  alignas(64) ShadeLanes lanes;
  float interpolated[kLaneValues][kLanes];
  for (int first = 0; first < n; first += kLanes) {
    const int count = std::min(kLanes, n - first);
    if (!flat)
      frame.kernels->interpolate(planes, &tile.fragDX[std::size_t(first)], &tile.fragDY[std::size_t(first)], count,
                                 &interpolated[0][0]);
    if (inLanes) {
      frame.kernels->uvLanes(uvPlanes, &tile.fragDX[std::size_t(first)], &tile.fragDY[std::size_t(first)], count,
                             uvLanes);
      step.slots.taps(*frame.kernels, uvLanes, count, taps);
    }
    for (int i = 0; i < count; ++i) {
      const std::size_t f = std::size_t(first + i);
      if (inLanes) {
        step.slots.read(taps, i, texels);
        const glm::vec4 vertexColor(uvLanes.vertexColor[0][i], uvLanes.vertexColor[1][i], uvLanes.vertexColor[2][i],
                                    uvLanes.vertexColor[3][i]);
        const glm::vec4 base = texels[kBaseColorSlot] * vertexColor;
        const float alpha = shading::surfaceAlpha(int(tex.alphaMode), step.opacity, base.w, tex.alphaCutoff);
        if (mask && alpha == 0.0f) continue;  // discard: no colour, no depth
        if (writeDepth) writeMaskDepths(frame, tri, zPlane, tile, f);
        appendTexturedLane(frame, step, interpolated, i, ng, texels, base, alpha, sampler, tile, f);
        continue;
      }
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
