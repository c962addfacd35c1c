// The body of ShadeKernels' textured-lane kernels (uvLanes, footprintLanes, tapLanes),
// included by texture_lanes.cpp once per instruction set inside a namespace of its own, with
// SHADELAB_KERNEL as shade_kernel_body.inc's. Include only from there.
// uvFootprint (textured.cpp), lane by lane: the planes in double, each value divided by the
// 1 / w_clip plane (with `Perspective`) and rounded to float once, the derivatives from the
// planes' gradients.
template <bool Perspective>
SHADELAB_KERNEL void uvLanesBody(const AttributePlanes& a, const std::int32_t* dX, const std::int32_t* dY, int n,
                                 UvLanes& __restrict out) {
  constexpr int kLast = kTexturedPlanes;  // 1 / w_clip's plane
  const float drx = Perspective ? float(a.dqdX[kLast] * kSubpixelOne) : 0.0f;
  const float dry = Perspective ? float(a.dqdY[kLast] * kSubpixelOne) : 0.0f;
  glm::vec2 dqx[2], dqy[2];
  for (int set = 0; set < 2; ++set) {
    dqx[set] = glm::vec2(float(a.dqdX[2 * set] * kSubpixelOne), float(a.dqdX[2 * set + 1] * kSubpixelOne));
    dqy[set] = glm::vec2(float(a.dqdY[2 * set] * kSubpixelOne), float(a.dqdY[2 * set + 1] * kSubpixelOne));
  }
  double q0[kLast + 1], qx[kLast + 1], qy[kLast + 1];
  for (int k = 0; k <= kLast; ++k) {
    q0[k] = a.q0[k];
    qx[k] = a.dqdX[k];
    qy[k] = a.dqdY[k];
  }
  for (int i = 0; i < n; ++i) {
    const double x = double(dX[i]), y = double(dY[i]);
    double r = 1.0;
    if constexpr (Perspective) r = q0[kLast] + qx[kLast] * x + qy[kLast] * y;
    const float rf = float(r);
    for (int k = 0; k < 4; ++k) out.vertexColor[k][i] = float((q0[4 + k] + qx[4 + k] * x + qy[4 + k] * y) / r);
    for (int set = 0; set < 2; ++set) {
      const int k = 2 * set;
      const glm::vec2 uv(float((q0[k] + qx[k] * x + qy[k] * y) / r),
                         float((q0[k + 1] + qx[k + 1] * x + qy[k + 1] * y) / r));
      const glm::vec2 ddx = shading::perspectiveUvDerivative(uv, rf, dqx[set], drx);
      const glm::vec2 ddy = shading::perspectiveUvDerivative(uv, rf, dqy[set], dry);
      out.uv[set][0][i] = uv.x;
      out.uv[set][1][i] = uv.y;
      out.ddx[set][0][i] = ddx.x;
      out.ddx[set][1][i] = ddx.y;
      out.ddy[set][0][i] = ddy.x;
      out.ddy[set][1][i] = ddy.y;
    }
  }
}

void uvLanes(const AttributePlanes& a, const std::int32_t* dX, const std::int32_t* dY, int n, UvLanes& out) {
  if (a.perspective) uvLanesBody<true>(a, dX, dY, n, out);
  else uvLanesBody<false>(a, dX, dY, n, out);
}

// The level of detail's first part (textureFootprintSquared) of the group's maps.
SHADELAB_KERNEL void footprintLanes(const TapGroup& g, const UvLanes& in, int n, float* __restrict rho2) {
  const glm::vec3 row0 = g.row0, row1 = g.row1;
  const glm::vec2 size = g.size;
  const float(*ddx)[kLanes] = in.ddx[g.set];
  const float(*ddy)[kLanes] = in.ddy[g.set];
  for (int i = 0; i < n; ++i) {
    rho2[i] = shading::textureFootprintSquared(
        shading::transformUvDerivative(row0, row1, glm::vec2(ddx[0][i], ddx[1][i])),
        shading::transformUvDerivative(row0, row1, glm::vec2(ddy[0][i], ddy[1][i])), size);
  }
}

// floor(x) for |x| < 2^23: x rounded to an integer by adding and taking away 2^23 (with x's
// sign), then 1 less where that rounded up. (floorf, which SSE2 lacks, and float(int(x)),
// which GCC turns into truncf, left the loops scalar.)
inline float floorSmall(float x) {
  const float magic = x < 0.0f ? -8388608.0f : 8388608.0f;
  const float r = (x + magic) - magic;
  return r > x ? r - 1.0f : r;
}

// How an axis's taps wrap in the lanes (wrapIndex, core/texture.cpp): repeat on a power-of-two
// size (then every level's) as a mask, clamp-to-edge as a clamp; any other mode only where
// neither tap leaves the level.
struct LaneWrap {
  std::int32_t repeat, clamp;  // 0 or 1
};
inline LaneWrap laneWrap(Wrap mode, float size) {
  const std::uint32_t s = std::uint32_t(size);
  return {mode == Wrap::Repeat && (s & (s - 1)) == 0, mode == Wrap::ClampToEdge};
}
// Tap i of a level `size` wide (i and i + 1 of bilinearTaps) as wrapIndex wraps it, and
// whether the lane's kernel may take it (else trilinearTaps does).
inline std::int32_t wrappedTap(std::int32_t i, std::int32_t size, LaneWrap wrap) {
  const std::int32_t repeated = i & (size - 1);
  const std::int32_t clamped = i < 0 ? 0 : (i > size - 1 ? size - 1 : i);
  return wrap.repeat ? repeated : (wrap.clamp ? clamped : i);
}

// bilinearTaps (core/texture.cpp) on a level of size (w, h), the taps wrapped as `wrapS` and
// `wrapT` say; false, and the taps left to trilinearTaps, where a tap wraps in a mode the lanes
// do not take or a coordinate is too large for an int. Without branches (selects and bitwise
// ands), so that the lanes' loop vectorizes.
inline bool unwrappedTaps(glm::vec2 uv, float w, float h, LaneWrap wrapS, LaneWrap wrapT, std::int32_t (&i)[2],
                          std::int32_t (&j)[2], float& ax, float& ay) {
  const float x = uv.x * w - 0.5f;
  const float y = uv.y * h - 0.5f;
  const bool smallX = std::abs(x) < 8388608.0f, smallY = std::abs(y) < 8388608.0f;  // false for NaN
  const bool small = smallX & smallY;
  const float fx0 = floorSmall(small ? x : 0.0f), fy0 = floorSmall(small ? y : 0.0f);
  const std::int32_t i0 = std::int32_t(fx0), j0 = std::int32_t(fy0), wi = std::int32_t(w), hi = std::int32_t(h);
  i[0] = wrappedTap(i0, wi, wrapS);
  i[1] = wrappedTap(i0 + 1, wi, wrapS);
  j[0] = wrappedTap(j0, hi, wrapT);
  j[1] = wrappedTap(j0 + 1, hi, wrapT);
  ax = x - fx0;
  ay = y - fy0;
  // Both taps of each axis inside the level (0 <= i0 and i0 + 1 < w), or wrapped here.
  const bool insideX = (wrapS.repeat | wrapS.clamp) | ((fx0 >= 0.0f) & (fx0 + 1.0f < w));
  const bool insideY = (wrapT.repeat | wrapT.clamp) | ((fy0 >= 0.0f) & (fy0 + 1.0f < h));
  return small & insideX & insideY;
}

// trilinearTaps lane by lane: the levels, then the taps (in one loop, GCC left it scalar).
SHADELAB_KERNEL void tapLanes(const TapGroup& g, const UvLanes& in, int n, TapLanes& __restrict t) {
  const std::int32_t lastLevel = g.last;
  const float last = float(lastLevel);
  for (int i = 0; i < n; ++i) {
    const float lod = t.lod[i];
    // trilinearTaps's clamp: std::clamp as selects, std::isfinite as a comparison.
    const float nonFinite = lod > 0.0f ? last : 0.0f;
    const float low = lod < 0.0f ? 0.0f : lod;
    const float clamped = last < low ? last : low;
    const float l = std::abs(lod) <= FLT_MAX ? clamped : nonFinite;
    const std::int32_t level = std::int32_t(l);  // l >= 0: its floor
    const float frac = l - float(level);
    t.level[i] = level;
    t.t[i] = frac;
    t.two[i] = (level < lastLevel) & (frac != 0.0f);
  }
  const glm::vec3 row0 = g.row0, row1 = g.row1;
  const float w0 = g.size.x, h0 = g.size.y;
  const LaneWrap wrapS = laneWrap(g.wrapS, w0), wrapT = laneWrap(g.wrapT, h0);
  const float(*uvs)[kLanes] = in.uv[g.set];
  for (int i = 0; i < n; ++i) {
    const glm::vec2 uv = shading::transformUv(row0, row1, glm::vec2(uvs[0][i], uvs[1][i]));
    const std::int32_t level = t.level[i], two = t.two[i];
    std::int32_t inside = 1;
    for (int k = 0; k < 2; ++k) {
      // GL's level sizes: max(1, floor(size / 2^level)), the power of two made from its exponent.
      const float scale = std::bit_cast<float>((127 - (level + k)) << 23);
      const float sw = floorSmall(w0 * scale), sh = floorSmall(h0 * scale);
      const float w = sw < 1.0f ? 1.0f : sw, h = sh < 1.0f ? 1.0f : sh;
      std::int32_t ii[2], jj[2];
      float ax, ay;
      const std::int32_t unwrapped = unwrappedTaps(uv, w, h, wrapS, wrapT, ii, jj, ax, ay);
      inside &= k == 0 ? unwrapped : unwrapped | (1 - two);
      t.i0[k][i] = ii[0];
      t.i1[k][i] = ii[1];
      t.j0[k][i] = jj[0];
      t.j1[k][i] = jj[1];
      t.ax[k][i] = ax;
      t.ay[k][i] = ay;
    }
    t.uv[0][i] = uv.x;
    t.uv[1][i] = uv.y;
    t.outside[i] = 1 - inside;
  }
}

// appendTexturedLanes' material inputs, lane by lane: with `NormalMap`, glTF's tangent-space
// normal (perturbNormal) about the normalized interpolated normal; `Unlit`: the emission is
// the textured base colour (surfaceEmission).
template <bool NormalMap, bool Unlit>
SHADELAB_KERNEL void texturedLaneInputsBody(const TexturedLaneInputs& c, const UvLanes& uv, int n,
                                            ShadeLanes& __restrict s, int first) {
  const float(*baseTexel)[kLanes] = c.texels[kBaseColorSlot];
  const float(*mr)[kLanes] = c.texels[kMetallicRoughnessSlot];
  const float(*normal)[kLanes] = c.texels[kNormalSlot];
  const float(*occlusion)[kLanes] = c.texels[kOcclusionSlot];
  const float(*emission)[kLanes] = c.texels[kEmissiveSlot];
  const glm::vec3 emissive = c.emissive, baseColor = c.baseColor;
  const float scale = c.normalScale, strength = c.occlusionStrength;
  LaneTextures& t = s.textures;
  float(*values)[kLanes] = s.values;
  for (int i = 0; i < n; ++i) {
    const int j = first + i;
    const glm::vec3 nn = glm::normalize(glm::vec3(values[kLaneN][j], values[kLaneN + 1][j], values[kLaneN + 2][j]));
    glm::vec3 pn = nn;
    if constexpr (NormalMap) {
      const glm::vec3 tangent(values[kLaneT][j], values[kLaneT + 1][j], values[kLaneT + 2][j]);
      const glm::vec4 texel(normal[0][i], normal[1][i], normal[2][i], normal[3][i]);
      pn = shading::perturbNormal(nn, tangent, values[kLaneT + 3][j], texel, scale);
    }
    values[kLaneN][j] = pn.x;
    values[kLaneN + 1][j] = pn.y;
    values[kLaneN + 2][j] = pn.z;
    const glm::vec4 base =
        glm::vec4(baseTexel[0][i], baseTexel[1][i], baseTexel[2][i], baseTexel[3][i]) *
        glm::vec4(uv.vertexColor[0][i], uv.vertexColor[1][i], uv.vertexColor[2][i], uv.vertexColor[3][i]);
    const glm::vec3 e =
        Unlit ? baseColor * glm::vec3(base) : emissive * glm::vec3(emission[0][i], emission[1][i], emission[2][i]);
    for (int k = 0; k < 3; ++k) {
      t.base[k][j] = base[k];
      t.emissive[k][j] = e[k];
    }
    t.metallicRoughness[0][j] = mr[1][i];
    t.metallicRoughness[1][j] = mr[2][i];
    t.occlusion[j] = shading::lightOcclusion(shading::LIGHT_AMBIENT, occlusion[0][i], strength);
  }
}

void texturedLaneInputs(const TexturedLaneInputs& c, const UvLanes& uv, int n, ShadeLanes& s, int first) {
  if (c.normalMap) {
    if (c.unlit) texturedLaneInputsBody<true, true>(c, uv, n, s, first);
    else texturedLaneInputsBody<true, false>(c, uv, n, s, first);
  } else {
    if (c.unlit) texturedLaneInputsBody<false, true>(c, uv, n, s, first);
    else texturedLaneInputsBody<false, false>(c, uv, n, s, first);
  }
}
