// The body of the kernels of shade_kernel.h, included by each shade_kernel_<isa>.cpp inside a
// namespace of its own with SHADELAB_TARGET defined as that set's target attribute and
// SHADELAB_KERNEL as that plus `flatten, noinline`: each lane loop is a function of its own
// into which shadeLight and everything it calls is inlined (a flattened function holding
// every loop grows past GCC's inlining limits). Include only from those files.

// One light over every lane, the model and light type fixed (-1: as the data says); with
// `Textured`, each lane's material and ambient occlusion from s.textures.
template <int Model, int LightType, bool Anisotropic, bool Textured>
SHADELAB_KERNEL void lightLanes(const SurfaceMaterial& material, const PunctualLight& light, ShadeLanes& s,
                                const float* compensation, const float (*b)[kLanes], const float (*v)[kLanes],
                                const float* __restrict visibility) {
  for (int i = 0; i < kLanes; ++i) {
    SurfaceMaterial m = material;
    PunctualLight l = light;
    textureLane<Textured>(m, s, i);
    specializeLane<Model, Anisotropic, LightType>(m, l, compensation[i]);
    if constexpr (Textured) {
      if (l.type == shading::LIGHT_AMBIENT) l.radiance *= s.textures.occlusion[i];
    }
    const glm::vec3 p(s.values[kLaneP][i], s.values[kLaneP + 1][i], s.values[kLaneP + 2][i]);
    const glm::vec3 n(s.values[kLaneN][i], s.values[kLaneN + 1][i], s.values[kLaneN + 2][i]);
    const glm::vec3 t(s.values[kLaneT][i], s.values[kLaneT + 1][i], s.values[kLaneT + 2][i]);
    const glm::vec3 bb(b[0][i], b[1][i], b[2][i]);
    const glm::vec3 vv(v[0][i], v[1][i], v[2][i]);
    const glm::vec3 c = shading::shadeLight(m, l, p, n, t, bb, vv, visibility[i] * float(kByteLaneOnes[i]));
    s.color[0][i] += c.x;
    s.color[1][i] += c.y;
    s.color[2][i] += c.z;
  }
}

// The models whose ambient response (brdf.glsl's ambientResponse: a uniform environment)
// calls what GCC cannot vectorize: cook-torrance's DFG table lookup (shading::dfgTerms, out
// of line) and oren-nayar's acos.
template <int Model>
inline constexpr bool kScalarAmbient = Model == shading::MODEL_COOK_TORRANCE || Model == shading::MODEL_OREN_NAYAR;

// An ambient light over every lane for those models: shadeLight one lane at a time.
SHADELAB_TARGET void ambientLanes(const SurfaceMaterial& material, const PunctualLight& light, ShadeLanes& s,
                                  const float* compensation, const float (*b)[kLanes], const float (*v)[kLanes]) {
  for (int i = 0; i < s.count; ++i) {
    SurfaceMaterial m = material;
    PunctualLight l = light;
    if (s.textured) {
      textureLane<true>(m, s, i);
      l.radiance *= s.textures.occlusion[i];
    }
    m.energyCompensation = compensation[i];
    const glm::vec3 n(s.values[kLaneN][i], s.values[kLaneN + 1][i], s.values[kLaneN + 2][i]);
    const glm::vec3 t(s.values[kLaneT][i], s.values[kLaneT + 1][i], s.values[kLaneT + 2][i]);
    const glm::vec3 bb(b[0][i], b[1][i], b[2][i]);
    const glm::vec3 vv(v[0][i], v[1][i], v[2][i]);
    const glm::vec3 c = shading::shadeLight(m, l, glm::vec3(0.0f), n, t, bb, vv, 1.0f);
    s.color[0][i] += c.x;
    s.color[1][i] += c.y;
    s.color[2][i] += c.z;
  }
}

template <int Model, bool Textured, bool Anisotropic = false>
SHADELAB_TARGET void lightLanesByType(const SurfaceMaterial& m, const PunctualLight& light, ShadeLanes& s,
                                      const float* ec, const float (*b)[kLanes], const float (*v)[kLanes],
                                      const float* vis) {
  switch (light.type) {
    case shading::LIGHT_AMBIENT:
      if constexpr (kScalarAmbient<Model>) return ambientLanes(m, light, s, ec, b, v);
      else return lightLanes<Model, shading::LIGHT_AMBIENT, Anisotropic, Textured>(m, light, s, ec, b, v, vis);
    case shading::LIGHT_DIRECTIONAL:
      return lightLanes<Model, shading::LIGHT_DIRECTIONAL, Anisotropic, Textured>(m, light, s, ec, b, v, vis);
    case shading::LIGHT_POINT:
      return lightLanes<Model, shading::LIGHT_POINT, Anisotropic, Textured>(m, light, s, ec, b, v, vis);
    case shading::LIGHT_SPOT:
      return lightLanes<Model, shading::LIGHT_SPOT, Anisotropic, Textured>(m, light, s, ec, b, v, vis);
    default: return lightLanes<Model, -1, Anisotropic, Textured>(m, light, s, ec, b, v, vis);
  }
}

// frameLanes<true, false, false> and lightLanes of the first light in one loop, for a
// perspective view and a model that reads no tangent frame, without energy compensation
// (phong's common case): n and V stay in registers instead of going through memory between
// the two loops, and the colour is written once; with `More` (lights after the first) n
// and V are stored for them as frameLanes stores them. The same operations on the same
// values (t and b, which these models do not read, are zero), but GCC contracts the one
// loop into FMAs not quite as the two: a lane may differ from theirs in the last bits (up
// to 4.2e-6 in renders in [0, 1]).
template <int Model, int LightType, bool More>
SHADELAB_KERNEL void frameAndLightLanes(const ShadeFrameConstants& f, const ShadeConstants& k, ShadeLanes& __restrict s,
                                        float (*__restrict v)[kLanes], const float* __restrict visibility) {
  // Copied out of the structures so that the stores below cannot alias them.
  const glm::vec3 eye = f.eye, towardCamera = f.towardCamera, emissive = k.emissive;
  const SurfaceMaterial material = k.surface;
  const PunctualLight light = f.lights[0];
  for (int i = 0; i < kLanes; ++i) {
    SurfaceMaterial m = material;
    PunctualLight l = light;
    specializeLane<Model, false, LightType>(m, l, 0.0f);
    const glm::vec3 p(s.values[kLaneP][i], s.values[kLaneP + 1][i], s.values[kLaneP + 2][i]);
    const glm::vec3 n =
        glm::normalize(glm::vec3(s.values[kLaneN][i], s.values[kLaneN + 1][i], s.values[kLaneN + 2][i]));
    const glm::vec3 vv = shading::viewVector(p, eye, towardCamera, false);
    const glm::vec3 c =
        shading::shadeLight(m, l, p, n, glm::vec3(0.0f), glm::vec3(0.0f), vv, visibility[i] * float(kByteLaneOnes[i]));
    if constexpr (More) {
      s.values[kLaneN][i] = n.x;
      s.values[kLaneN + 1][i] = n.y;
      s.values[kLaneN + 2][i] = n.z;
      v[0][i] = vv.x;
      v[1][i] = vv.y;
      v[2][i] = vv.z;
    }
    s.color[0][i] = emissive.x + c.x;
    s.color[1][i] = emissive.y + c.y;
    s.color[2][i] = emissive.z + c.z;
  }
}

template <int Model, bool More>
SHADELAB_TARGET bool frameAndLightByType(const ShadeFrameConstants& f, const ShadeConstants& k, ShadeLanes& s,
                                         float (*v)[kLanes], const float* vis) {
  switch (f.lights[0].type) {
    case shading::LIGHT_AMBIENT:
      if constexpr (kScalarAmbient<Model>) return false;  // frameLanes, then ambientLanes
      else frameAndLightLanes<Model, shading::LIGHT_AMBIENT, More>(f, k, s, v, vis);
      return true;
    case shading::LIGHT_DIRECTIONAL:
      frameAndLightLanes<Model, shading::LIGHT_DIRECTIONAL, More>(f, k, s, v, vis);
      return true;
    case shading::LIGHT_POINT: frameAndLightLanes<Model, shading::LIGHT_POINT, More>(f, k, s, v, vis); return true;
    case shading::LIGHT_SPOT: frameAndLightLanes<Model, shading::LIGHT_SPOT, More>(f, k, s, v, vis); return true;
    default: return false;
  }
}

// frameAndLightLanes where it applies (the caller has checked the frame and compensation):
// false, and nothing done, for another model or light type.
template <bool More>
SHADELAB_TARGET bool frameAndLightByModel(const ShadeFrameConstants& f, const ShadeConstants& k, ShadeLanes& s,
                                          float (*v)[kLanes], const float* vis) {
  switch (k.surface.model) {
    case shading::MODEL_LAMBERT: return frameAndLightByType<shading::MODEL_LAMBERT, More>(f, k, s, v, vis);
    case shading::MODEL_PHONG: return frameAndLightByType<shading::MODEL_PHONG, More>(f, k, s, v, vis);
    case shading::MODEL_BLINN_PHONG: return frameAndLightByType<shading::MODEL_BLINN_PHONG, More>(f, k, s, v, vis);
    case shading::MODEL_BLINN_PHONG_NORMALIZED:
      return frameAndLightByType<shading::MODEL_BLINN_PHONG_NORMALIZED, More>(f, k, s, v, vis);
    case shading::MODEL_COOK_TORRANCE: return frameAndLightByType<shading::MODEL_COOK_TORRANCE, More>(f, k, s, v, vis);
    case shading::MODEL_OREN_NAYAR: return frameAndLightByType<shading::MODEL_OREN_NAYAR, More>(f, k, s, v, vis);
    default: return false;
  }
}

// The frame of shaders/gl/lighting.glsl's shadeAll for every lane; without `TangentFrame`
// (a model that reads only n: shading::usesTangentFrame) t is left as it is and b zero.
template <bool Normalize, bool Orthographic, bool TangentFrame>
SHADELAB_KERNEL void frameLanes(const ShadeFrameConstants& f, const ShadeConstants& k, ShadeLanes& __restrict s,
                                float (*__restrict b)[kLanes], float (*__restrict v)[kLanes]) {
  // Copied out of the structures so that the stores below cannot alias them.
  const float cosRotation = k.cosRotation, sinRotation = k.sinRotation;
  const glm::vec3 eye = f.eye, towardCamera = f.towardCamera, emissive = k.emissive;
  for (int i = 0; i < kLanes; ++i) {
    glm::vec3 n(s.values[kLaneN][i], s.values[kLaneN + 1][i], s.values[kLaneN + 2][i]);
    // Re-normalized: interpolation shortens the normal (the thesis listing's slip).
    if constexpr (Normalize) n = glm::normalize(n);
    const glm::vec3 p(s.values[kLaneP][i], s.values[kLaneP + 1][i], s.values[kLaneP + 2][i]);
    const glm::vec3 vv = shading::viewVector(p, eye, towardCamera, Orthographic);
    s.values[kLaneN][i] = n.x;
    s.values[kLaneN + 1][i] = n.y;
    s.values[kLaneN + 2][i] = n.z;
    if constexpr (TangentFrame) {
      const glm::vec3 t(s.values[kLaneT][i], s.values[kLaneT + 1][i], s.values[kLaneT + 2][i]);
      const shading::ShadingFrame fr =
          shading::makeShadingFrame(n, t, s.values[kLaneT + 3][i], cosRotation, sinRotation);
      s.values[kLaneT][i] = fr.t.x;
      s.values[kLaneT + 1][i] = fr.t.y;
      s.values[kLaneT + 2][i] = fr.t.z;
      b[0][i] = fr.b.x;
      b[1][i] = fr.b.y;
      b[2][i] = fr.b.z;
    } else {
      b[0][i] = b[1][i] = b[2][i] = 0.0f;
    }
    v[0][i] = vv.x;
    v[1][i] = vv.y;
    v[2][i] = vv.z;
    s.color[0][i] = emissive.x;
    s.color[1][i] = emissive.y;
    s.color[2][i] = emissive.z;
  }
  // KHR_materials_clearcoat: the emission seen through the coat, in a loop of its own (in
  // the loop above, the per-lane coat test left it scalar for every material).
  if (shading::hasClearcoat(k.surface)) {
    const SurfaceMaterial material = k.surface;
    for (int i = 0; i < s.count; ++i) {
      const glm::vec3 n(s.values[kLaneN][i], s.values[kLaneN + 1][i], s.values[kLaneN + 2][i]);
      const glm::vec3 e = shading::coatedEmission(material, emissive, n, glm::vec3(v[0][i], v[1][i], v[2][i]));
      s.color[0][i] = e.x;
      s.color[1][i] = e.y;
      s.color[2][i] = e.z;
    }
  }
}

// The environment light's lanes between environmentLanes' stages: each lane's lobes
// (environmentLobes), where its lookups read (environment.glsl's taps), and E(n) / pi.
struct EnvironmentLaneData {
  float diffuse[3][kLanes];
  float specular[3][kLanes];
  float direction[3][kLanes];
  float roughness[kLanes];
  // KHR_materials_clearcoat's lobe (its weight 0 without a coat): looked up per lane below.
  float coat[kLanes];
  float coatDirection[3][kLanes];
  float coatRoughness[kLanes];
  // environmentRadianceTaps: [0] the lower level's tap, [1] the upper's, `upper` its weight;
  // [2] the irradiance level's tap (irradiance from the map rather than the harmonics).
  std::int32_t x[3][kLanes];
  std::int32_t y[3][kLanes];
  float wx[3][kLanes];
  float wy[3][kLanes];
  float upper[kLanes];
  float irradiance[3][kLanes];  // from the harmonics
};

// Each lane's lobes, the model fixed: environmentLobes, with cook-torrance's DFG terms read
// inline from the table (dfgTermsFrom) instead of through dfgTerms, a call out of line.
// Without `Textured`, cook-torrance's lookup roughness (the same for every lane) is computed
// before the loop: GCC leaves a loop with that lane-invariant select in it scalar.
template <int Model, bool Anisotropic, bool Textured>
SHADELAB_KERNEL void environmentLobeLanes(const SurfaceMaterial& material, const ShadeLanes& s,
                                          const float* compensation, const float (*b)[kLanes], const float (*v)[kLanes],
                                          const float* dfg, EnvironmentLaneData& __restrict o) {
  float invariantRoughness = 0.0f;
  if constexpr (Model == shading::MODEL_COOK_TORRANCE && !Textured) {
    SurfaceMaterial m = material;
    specializeMaterial<Model, Anisotropic>(m, 0.0f);
    invariantRoughness = shading::cookTorranceLookupRoughness(m);
  }
  for (int i = 0; i < kLanes; ++i) {
    SurfaceMaterial m = material;
    textureLane<Textured>(m, s, i);
    specializeMaterial<Model, Anisotropic>(m, compensation[i]);
    const glm::vec3 n(s.values[kLaneN][i], s.values[kLaneN + 1][i], s.values[kLaneN + 2][i]);
    const glm::vec3 t(s.values[kLaneT][i], s.values[kLaneT + 1][i], s.values[kLaneT + 2][i]);
    const glm::vec3 bb(b[0][i], b[1][i], b[2][i]);
    const glm::vec3 vv(v[0][i], v[1][i], v[2][i]);
    shading::EnvironmentLobes lobes;
    if constexpr (Model == shading::MODEL_COOK_TORRANCE) {
      const float roughness = Textured ? shading::cookTorranceLookupRoughness(m) : invariantRoughness;
      const glm::vec3 terms = shading::dfgTermsFrom(dfg, shading::environmentNoV(n, vv), roughness);
      lobes = shading::cookTorranceLobesWith(m, n, t, bb, vv, roughness, terms);
    } else {
      lobes = shading::environmentLobes(m, n, t, bb, vv);
    }
    o.diffuse[0][i] = lobes.diffuse.x;
    o.diffuse[1][i] = lobes.diffuse.y;
    o.diffuse[2][i] = lobes.diffuse.z;
    o.specular[0][i] = lobes.specular.x;
    o.specular[1][i] = lobes.specular.y;
    o.specular[2][i] = lobes.specular.z;
    o.direction[0][i] = lobes.direction.x;
    o.direction[1][i] = lobes.direction.y;
    o.direction[2][i] = lobes.direction.z;
    o.roughness[i] = lobes.roughness;
    o.coat[i] = lobes.coat;
    o.coatDirection[0][i] = lobes.coatDirection.x;
    o.coatDirection[1][i] = lobes.coatDirection.y;
    o.coatDirection[2][i] = lobes.coatDirection.z;
    o.coatRoughness[i] = lobes.coatRoughness;
  }
}

// Each lane's taps of the prefiltered radiance about its lobes' direction, and its E(n) / pi
// from the harmonics or the irradiance level's tap.
template <bool Harmonics>
SHADELAB_KERNEL void environmentTapLanes(const shading::EnvironmentLight& e, const ShadeLanes& s,
                                         EnvironmentLaneData& __restrict o) {
  for (int i = 0; i < kLanes; ++i) {
    const glm::vec3 d(o.direction[0][i], o.direction[1][i], o.direction[2][i]);
    const shading::EnvironmentRadianceTaps r = shading::environmentRadianceTaps(e, d, o.roughness[i]);
    o.x[0][i] = r.lower.x;
    o.y[0][i] = r.lower.y;
    o.wx[0][i] = r.lower.wx;
    o.wy[0][i] = r.lower.wy;
    o.x[1][i] = r.upper.x;
    o.y[1][i] = r.upper.y;
    o.wx[1][i] = r.upper.wx;
    o.wy[1][i] = r.upper.wy;
    o.upper[i] = r.w;
    const glm::vec3 n(s.values[kLaneN][i], s.values[kLaneN + 1][i], s.values[kLaneN + 2][i]);
    if constexpr (Harmonics) {
      const glm::vec3 c = shading::shIrradiance(e, n);
      o.irradiance[0][i] = c.x;
      o.irradiance[1][i] = c.y;
      o.irradiance[2][i] = c.z;
    } else {
      const shading::EnvironmentTap p = shading::environmentLevelTap(e, e.levelCount, shading::environmentLocal(e, n));
      o.x[2][i] = p.x;
      o.y[2][i] = p.y;
      o.wx[2][i] = p.wx;
      o.wy[2][i] = p.wy;
    }
  }
}

// Lane i's tap k of `o`.
inline shading::EnvironmentTap laneTap(const EnvironmentLaneData& o, int k, int i) {
  shading::EnvironmentTap p;
  p.x = o.x[k][i];
  p.y = o.y[k][i];
  p.wx = o.wx[k][i];
  p.wy = o.wy[k][i];
  return p;
}

// environmentLobeLanes of m's model (with `Textured`, each lane's material from s.textures).
template <bool Textured>
SHADELAB_TARGET void environmentLobesByModel(const SurfaceMaterial& m, const ShadeLanes& s, const float* compensation,
                                             const float (*b)[kLanes], const float (*v)[kLanes], const float* dfg,
                                             EnvironmentLaneData& o) {
  switch (m.model) {
    case shading::MODEL_LAMBERT:
      environmentLobeLanes<shading::MODEL_LAMBERT, false, Textured>(m, s, compensation, b, v, dfg, o);
      break;
    case shading::MODEL_PHONG:
      environmentLobeLanes<shading::MODEL_PHONG, false, Textured>(m, s, compensation, b, v, dfg, o);
      break;
    case shading::MODEL_BLINN_PHONG:
      environmentLobeLanes<shading::MODEL_BLINN_PHONG, false, Textured>(m, s, compensation, b, v, dfg, o);
      break;
    case shading::MODEL_BLINN_PHONG_NORMALIZED:
      environmentLobeLanes<shading::MODEL_BLINN_PHONG_NORMALIZED, false, Textured>(m, s, compensation, b, v, dfg, o);
      break;
    case shading::MODEL_WARD:
      environmentLobeLanes<shading::MODEL_WARD, false, Textured>(m, s, compensation, b, v, dfg, o);
      break;
    case shading::MODEL_ASHIKHMIN_SHIRLEY:
      environmentLobeLanes<shading::MODEL_ASHIKHMIN_SHIRLEY, false, Textured>(m, s, compensation, b, v, dfg, o);
      break;
    case shading::MODEL_KAJIYA_KAY:
      environmentLobeLanes<shading::MODEL_KAJIYA_KAY, false, Textured>(m, s, compensation, b, v, dfg, o);
      break;
    case shading::MODEL_OREN_NAYAR:
      environmentLobeLanes<shading::MODEL_OREN_NAYAR, false, Textured>(m, s, compensation, b, v, dfg, o);
      break;
    case shading::MODEL_COOK_TORRANCE:
      // A coat or a sheen takes the general kernel: the cook-torrance ones are compiled without.
      if (shading::hasLayers(m)) environmentLobeLanes<-1, true, Textured>(m, s, compensation, b, v, dfg, o);
      else if (m.anisotropy == 0.0f)
        environmentLobeLanes<shading::MODEL_COOK_TORRANCE, false, Textured>(m, s, compensation, b, v, dfg, o);
      else environmentLobeLanes<shading::MODEL_COOK_TORRANCE, true, Textured>(m, s, compensation, b, v, dfg, o);
      break;
    default: environmentLobeLanes<-1, true, Textured>(m, s, compensation, b, v, dfg, o); break;
  }
}

// environmentLanes' texel reads and sum for lanes without a coat (its lobe weight 0 in every
// lane): one loop over the lanes in use, the reads through int offsets (gathers), the
// specular lookup read whatever its weight (environmentReflected leaves it out where the
// weight is 0, as the one-lane form does).
template <bool Harmonics, bool Textured>
SHADELAB_KERNEL void environmentValueLanes(const ShadeFrameConstants& f, const shading::EnvironmentShading& e,
                                           ShadeLanes& __restrict s, const EnvironmentLaneData& __restrict o) {
  // Copied out of the structures so that the stores below cannot alias them.
  shading::EnvironmentSamplerOf<int> sampler = shading::withIntOffsets(e.sampler);
  const shading::EnvironmentLight light = e.light;
  const float environmentScale = f.environmentScale;
  for (int i = 0; i < s.count; ++i) {
    // A textured lane's occlusion scales the environment as ambient light (lightOcclusion).
    const float scale = Textured ? environmentScale * s.textures.occlusion[i] : environmentScale;
    shading::EnvironmentLobes lobes;
    lobes.diffuse = glm::vec3(o.diffuse[0][i], o.diffuse[1][i], o.diffuse[2][i]);
    lobes.specular = glm::vec3(o.specular[0][i], o.specular[1][i], o.specular[2][i]);
    lobes.coat = 0.0f;
    shading::EnvironmentRadianceTaps r;
    r.lower = laneTap(o, 0, i);
    r.upper = laneTap(o, 1, i);
    r.w = o.upper[i];
    const glm::vec3 irradiance = Harmonics ? glm::vec3(o.irradiance[0][i], o.irradiance[1][i], o.irradiance[2][i])
                                           : sampler.environmentTapValue(laneTap(o, 2, i));
    const glm::vec3 radiance = sampler.environmentRadianceValue(r);
    const glm::vec3 c = shading::environmentReflected(light, lobes, irradiance, radiance, glm::vec3(0.0f)) * scale;
    s.color[0][i] += c.x;
    s.color[1][i] += c.y;
    s.color[2][i] += c.z;
  }
}

// The environment light over every lane, after the lights as shadeAllWith adds it
// (shadeEnvironment in stages): the lobes and the lookups' taps in loops over the lanes,
// then the texel reads and the sum, in a loop over the lanes without a coat
// (environmentValueLanes) and one lane at a time with one.
SHADELAB_TARGET void environmentLanes(const ShadeFrameConstants& f, const SurfaceMaterial& m, ShadeLanes& s,
                                      const float* compensation, const float (*b)[kLanes], const float (*v)[kLanes]) {
  const shading::EnvironmentShading& e = *f.environment;
  alignas(64) EnvironmentLaneData o;
  const float* dfg = shading::dfgTable(nullptr).data();
  if (s.textured) environmentLobesByModel<true>(m, s, compensation, b, v, dfg, o);
  else environmentLobesByModel<false>(m, s, compensation, b, v, dfg, o);
  const bool harmonics = e.light.irradiance == shading::ENVIRONMENT_IRRADIANCE_SH;
  if (harmonics) environmentTapLanes<true>(e.light, s, o);
  else environmentTapLanes<false>(e.light, s, o);
  if (!shading::hasClearcoat(m) && shading::fitsIntOffsets(e.sampler, e.light)) {
    const int variant = (harmonics ? 2 : 0) | (s.textured ? 1 : 0);
    switch (variant) {
      case 0: environmentValueLanes<false, false>(f, e, s, o); break;
      case 1: environmentValueLanes<false, true>(f, e, s, o); break;
      case 2: environmentValueLanes<true, false>(f, e, s, o); break;
      default: environmentValueLanes<true, true>(f, e, s, o); break;
    }
    return;
  }
  for (int i = 0; i < s.count; ++i) {
    // A textured lane's occlusion scales the environment as ambient light (lightOcclusion).
    const float scale = s.textured ? f.environmentScale * s.textures.occlusion[i] : f.environmentScale;
    shading::EnvironmentLobes lobes;
    lobes.diffuse = glm::vec3(o.diffuse[0][i], o.diffuse[1][i], o.diffuse[2][i]);
    lobes.specular = glm::vec3(o.specular[0][i], o.specular[1][i], o.specular[2][i]);
    lobes.coat = o.coat[i];
    shading::EnvironmentRadianceTaps r;
    r.lower = laneTap(o, 0, i);
    r.upper = laneTap(o, 1, i);
    r.w = o.upper[i];
    const glm::vec3 irradiance = harmonics ? glm::vec3(o.irradiance[0][i], o.irradiance[1][i], o.irradiance[2][i])
                                           : e.sampler.environmentTapValue(laneTap(o, 2, i));
    const glm::vec3 radiance =
        shading::hasSpecularLobe(lobes) ? e.sampler.environmentRadianceValue(r) : glm::vec3(0.0f);
    const glm::vec3 coatRadiance =
        lobes.coat > 0.0f ? e.sampler.environmentRadiance(
                                e.light, glm::vec3(o.coatDirection[0][i], o.coatDirection[1][i], o.coatDirection[2][i]),
                                o.coatRoughness[i])
                          : glm::vec3(0.0f);
    const glm::vec3 c = shading::environmentReflected(e.light, lobes, irradiance, radiance, coatRadiance) * scale;
    s.color[0][i] += c.x;
    s.color[1][i] += c.y;
    s.color[2][i] += c.z;
  }
}

// Lights [first, f.lightCount) of the frame over every lane, m's model and each light's type
// fixed per loop (with `Textured`, each lane's material from s.textures).
template <bool Textured>
SHADELAB_TARGET void lightsLanes(const ShadeFrameConstants& f, const SurfaceMaterial& m, ShadeLanes& s, int first,
                                 const float* compensation, const float (*b)[kLanes], const float (*v)[kLanes]) {
  for (int l = first; l < f.lightCount; ++l) {
    const PunctualLight& light = f.lights[l];
    if (light.type == shading::LIGHT_ENVIRONMENT) continue;  // environmentLanes, below
    const float* vis = visibilityRow(f, s, l);
    switch (m.model) {
      case shading::MODEL_LAMBERT:
        lightLanesByType<shading::MODEL_LAMBERT, Textured>(m, light, s, compensation, b, v, vis);
        break;
      case shading::MODEL_PHONG:
        lightLanesByType<shading::MODEL_PHONG, Textured>(m, light, s, compensation, b, v, vis);
        break;
      case shading::MODEL_BLINN_PHONG:
        lightLanesByType<shading::MODEL_BLINN_PHONG, Textured>(m, light, s, compensation, b, v, vis);
        break;
      case shading::MODEL_BLINN_PHONG_NORMALIZED:
        lightLanesByType<shading::MODEL_BLINN_PHONG_NORMALIZED, Textured>(m, light, s, compensation, b, v, vis);
        break;
      case shading::MODEL_COOK_TORRANCE:
        // A coat or a sheen takes the general kernel: the cook-torrance ones are compiled without.
        if (shading::hasLayers(m)) {
          lightLanesByType<-1, Textured, true>(m, light, s, compensation, b, v, vis);
        } else if (m.anisotropy == 0.0f) {
          lightLanesByType<shading::MODEL_COOK_TORRANCE, Textured>(m, light, s, compensation, b, v, vis);
        } else {
          lightLanesByType<shading::MODEL_COOK_TORRANCE, Textured, true>(m, light, s, compensation, b, v, vis);
        }
        break;
      case shading::MODEL_WARD:
        lightLanesByType<shading::MODEL_WARD, Textured>(m, light, s, compensation, b, v, vis);
        break;
      case shading::MODEL_ASHIKHMIN_SHIRLEY:
        lightLanesByType<shading::MODEL_ASHIKHMIN_SHIRLEY, Textured>(m, light, s, compensation, b, v, vis);
        break;
      case shading::MODEL_KAJIYA_KAY:
        lightLanesByType<shading::MODEL_KAJIYA_KAY, Textured>(m, light, s, compensation, b, v, vis);
        break;
      case shading::MODEL_OREN_NAYAR:
        lightLanesByType<shading::MODEL_OREN_NAYAR, Textured>(m, light, s, compensation, b, v, vis);
        break;
      default: lightLanes<-1, -1, true, Textured>(m, light, s, compensation, b, v, vis); break;
    }
  }
}

SHADELAB_TARGET void shadeLanesBody(const ShadeFrameConstants& f, const ShadeConstants& k, ShadeLanes& s,
                                    bool normalizeNormal) {
  float frameB[3][kLanes];
  float v[3][kLanes];
  const float(*b)[kLanes] = frameB;
  const bool tangentFrame = shading::usesTangentFrame(k.surface);
  // The lights summed by frameAndLightLanes: 0 or the first.
  int summed = 0;
  // (Not for an orthographic view: GCC left a loop with the view's test in it scalar.)
  // (Nor for a coat, since frameAndLightLanes writes the emission uncoated, or a sheen: its
  // cook-torrance kernels are compiled without either; nor for textured lanes.)
  if (normalizeNormal && !f.orthographic && !tangentFrame && !k.energyCompensation && f.lightCount > 0 &&
      !f.environment && !shading::hasLayers(k.surface) && !s.textured) {
    const float* vis = visibilityRow(f, s, 0);
    if (f.lightCount == 1) {
      if (frameAndLightByModel<false>(f, k, s, v, vis)) return;
    } else if (frameAndLightByModel<true>(f, k, s, v, vis)) {
      summed = 1;
      b = kZeroLanes;
    }
  }
  if (summed == 0) {
    const int variant = (normalizeNormal ? 4 : 0) | (f.orthographic ? 2 : 0) | (tangentFrame ? 1 : 0);
    switch (variant) {
      case 0: frameLanes<false, false, false>(f, k, s, frameB, v); break;
      case 1: frameLanes<false, false, true>(f, k, s, frameB, v); break;
      case 2: frameLanes<false, true, false>(f, k, s, frameB, v); break;
      case 3: frameLanes<false, true, true>(f, k, s, frameB, v); break;
      case 4: frameLanes<true, false, false>(f, k, s, frameB, v); break;
      case 5: frameLanes<true, false, true>(f, k, s, frameB, v); break;
      case 6: frameLanes<true, true, false>(f, k, s, frameB, v); break;
      default: frameLanes<true, true, true>(f, k, s, frameB, v); break;
    }
    if (s.textured)  // each lane's own emission (textured lanes have no coat over it)
      for (int c = 0; c < 3; ++c) std::copy_n(s.textures.emissive[c], kLanes, s.color[c]);
  }
  float energy[kLanes];
  const float* compensation = kZeroLanes[0];
  if (k.energyCompensation) {
    for (int i = 0; i < kLanes; ++i) {
      SurfaceMaterial m = k.surface;
      if (s.textured) textureLane<true>(m, s, i);
      const glm::vec3 n(s.values[kLaneN][i], s.values[kLaneN + 1][i], s.values[kLaneN + 2][i]);
      energy[i] = shading::ggxEnergyCompensation(glm::dot(n, glm::vec3(v[0][i], v[1][i], v[2][i])), m.roughness);
    }
    compensation = energy;
  }
  const SurfaceMaterial& m = k.surface;
  if (s.textured) lightsLanes<true>(f, m, s, summed, compensation, b, v);
  else lightsLanes<false>(f, m, s, summed, compensation, b, v);
  if (f.environment) environmentLanes(f, m, s, compensation, b, v);
}

// interpolateBody's loop, inlined into the kernels that call it (with their target).
template <int Count, bool Perspective>
inline void interpolateValues(const AttributePlanes& a, const std::int32_t* dX, const std::int32_t* dY, int n,
                              float* out) {
  for (int i = 0; i < n; ++i) {
    const double x = double(dX[i]), y = double(dY[i]);
    if constexpr (Perspective) {
      const double inv = 1.0 / (a.q0[Count] + a.dqdX[Count] * x + a.dqdY[Count] * y);
      for (int k = 0; k < Count; ++k) out[k * kLanes + i] = float((a.q0[k] + a.dqdX[k] * x + a.dqdY[k] * y) * inv);
    } else {
      for (int k = 0; k < Count; ++k) out[k * kLanes + i] = float(a.q0[k] + a.dqdX[k] * x + a.dqdY[k] * y);
    }
  }
}

template <int Count, bool Perspective>
SHADELAB_KERNEL void interpolateBody(const AttributePlanes& a, const std::int32_t* dX, const std::int32_t* dY, int n,
                                     float* out) {
  interpolateValues<Count, Perspective>(a, dX, dY, n, out);
}

// interpolateBody along a row (one dY): the dY terms once, then one FMA per value.
template <int Count, bool Perspective>
SHADELAB_KERNEL void interpolateRowBody(const AttributePlanes& a, const std::int32_t* dX, std::int32_t dY, int n,
                                        float* out) {
  double row[kMaxPlanes];
  for (int k = 0; k <= Count; ++k) row[k] = a.q0[k] + a.dqdY[k] * double(dY);
  for (int i = 0; i < n; ++i) {
    const double x = double(dX[i]);
    if constexpr (Perspective) {
      const double inv = 1.0 / (row[Count] + a.dqdX[Count] * x);
      for (int k = 0; k < Count; ++k) out[k * kLanes + i] = float((row[k] + a.dqdX[k] * x) * inv);
    } else {
      for (int k = 0; k < Count; ++k) out[k * kLanes + i] = float(row[k] + a.dqdX[k] * x);
    }
  }
}

SHADELAB_TARGET void interpolateRowDispatch(const AttributePlanes& a, const std::int32_t* dX, std::int32_t dY, int n,
                                            float* out) {
  switch (a.count) {
    case kLaneValues:
      if (a.perspective) interpolateRowBody<kLaneValues, true>(a, dX, dY, n, out);
      else interpolateRowBody<kLaneValues, false>(a, dX, dY, n, out);
      break;
    case kLaneValuesUntangented:
      if (a.perspective) interpolateRowBody<kLaneValuesUntangented, true>(a, dX, dY, n, out);
      else interpolateRowBody<kLaneValuesUntangented, false>(a, dX, dY, n, out);
      break;
    default:
      if (a.perspective) interpolateRowBody<3, true>(a, dX, dY, n, out);
      else interpolateRowBody<3, false>(a, dX, dY, n, out);
      break;
  }
}

SHADELAB_TARGET void interpolateDispatch(const AttributePlanes& a, const std::int32_t* dX, const std::int32_t* dY,
                                         int n, float* out) {
  switch (a.count) {
    case kLaneValues:
      if (a.perspective) interpolateBody<kLaneValues, true>(a, dX, dY, n, out);
      else interpolateBody<kLaneValues, false>(a, dX, dY, n, out);
      break;
    case kLaneValuesUntangented:
      if (a.perspective) interpolateBody<kLaneValuesUntangented, true>(a, dX, dY, n, out);
      else interpolateBody<kLaneValuesUntangented, false>(a, dX, dY, n, out);
      break;
    default:  // 3: a colour or a position
      if (a.perspective) interpolateBody<3, true>(a, dX, dY, n, out);
      else interpolateBody<3, false>(a, dX, dY, n, out);
      break;
  }
}

// DepthPlane::at along a row, in the same order of operations: contraction into FMAs would
// round differently from the scanline strategy's DepthPlane::at.
SHADELAB_NO_CONTRACT SHADELAB_KERNEL void spanDepthsBody(double z0, double dzdX, double zY, std::int32_t dX0, int count,
                                                         float* z) {
#if defined(__clang__)
#pragma clang fp contract(off)
#endif
  for (int i = 0; i < count; ++i) z[i] = float(z0 + dzdX * double(dX0 + i * kSubpixelOne) + zY);
}

// ShadeKernels::depthTestSpan. Most spans pass whole (the nearest surface, or the first drawn):
// that case is counted first and then written without compaction, in loops that vectorize.
SHADELAB_KERNEL int depthTestSpanBody(const float* z, float* depth, int count, std::int32_t dX0,
                                      std::uint16_t firstPixel, std::int32_t* dX, std::uint16_t* pixels) {
  int failed = 0;
  for (int i = 0; i < count; ++i) failed += z[i] < depth[i] ? 0 : 1;
  if (failed == 0) {
    for (int i = 0; i < count; ++i) {
      depth[i] = z[i];
      dX[i] = dX0 + i * kSubpixelOne;
      pixels[i] = std::uint16_t(firstPixel + i);
    }
    return count;
  }
  int passed = 0;
  for (int i = 0; i < count; ++i) {
    if (z[i] < depth[i]) {  // GL_LESS
      depth[i] = z[i];
      dX[passed] = dX0 + i * kSubpixelOne;
      pixels[passed] = std::uint16_t(firstPixel + i);
      ++passed;
    }
  }
  return passed;
}

// resolveRow: four pixels (64 bytes) per step as two AVX2 or four SSE streaming stores
// (SHADELAB_STREAM_BYTES; the AVX-512 one is avx512::resolveRow); single pixels up to the
// first 64-byte boundary and after the last.
#if SHADELAB_STREAM_BYTES != 64  // AVX-512: avx512::resolveRow
SHADELAB_KERNEL void resolveRowBody(const glm::vec4* colors, const float* depths, int w, glm::vec4 background,
                                    glm::vec4* out) {
#if !defined(__SSE2__)
  for (int x = 0; x < w; ++x) out[x] = depths && !(depths[x] < 1.0f) ? background : colors[x];
#else
  const __m128 bg = _mm_loadu_ps(&background.x);
  const auto pixel = [&](int x) {
    _mm_stream_ps(&out[x].x, depths && !(depths[x] < 1.0f) ? bg : _mm_loadu_ps(&colors[x].x));
  };
  int x = 0;
  for (; x < w && (reinterpret_cast<std::uintptr_t>(out + x) & 63) != 0; ++x) pixel(x);
  for (; x + 4 <= w; x += 4) {
    // Per pixel, all ones where its colour was written.
    const __m128i written =
        depths ? _mm_castps_si128(_mm_cmplt_ps(_mm_loadu_ps(depths + x), _mm_set1_ps(1.0f))) : _mm_set1_epi32(-1);
    const auto select = [&](int i, __m128i mask) {
      const __m128 m = _mm_castsi128_ps(mask);
      return _mm_or_ps(_mm_and_ps(m, _mm_loadu_ps(&colors[x + i].x)), _mm_andnot_ps(m, bg));
    };
    const __m128 p0 = select(0, _mm_shuffle_epi32(written, 0x00)), p1 = select(1, _mm_shuffle_epi32(written, 0x55));
    const __m128 p2 = select(2, _mm_shuffle_epi32(written, 0xaa)), p3 = select(3, _mm_shuffle_epi32(written, 0xff));
#if SHADELAB_STREAM_BYTES == 32
    _mm256_stream_ps(&out[x].x, _mm256_setr_m128(p0, p1));
    _mm256_stream_ps(&out[x + 2].x, _mm256_setr_m128(p2, p3));
#else
    _mm_stream_ps(&out[x].x, p0);
    _mm_stream_ps(&out[x + 1].x, p1);
    _mm_stream_ps(&out[x + 2].x, p2);
    _mm_stream_ps(&out[x + 3].x, p3);
#endif
  }
  for (; x < w; ++x) pixel(x);
#endif
}
#endif

// storeLaneColors: lanes transposed from rows of r, g, b (and 1) to pixels.
// storeLaneColorsBody's loop, inlined into the kernels that call it.
SHADELAB_TARGET inline void storeColors(const float (*color)[kLanes], const std::uint16_t* pixels, int n,
                                        glm::vec4* out) {
  int l = 0;
#if SHADELAB_STREAM_BYTES == 64
  l = avx512::storeConsecutiveLanes(color, pixels, n, out);  // runs of 16 consecutive pixels
#endif
#if defined(__SSE2__)
  for (; l + 4 <= n; l += 4) {
    __m128 r = _mm_loadu_ps(&color[0][l]), g = _mm_loadu_ps(&color[1][l]), b = _mm_loadu_ps(&color[2][l]);
    __m128 a = _mm_set1_ps(1.0f);
    _MM_TRANSPOSE4_PS(r, g, b, a);
    _mm_storeu_ps(&out[pixels[l]].x, r);
    _mm_storeu_ps(&out[pixels[l + 1]].x, g);
    _mm_storeu_ps(&out[pixels[l + 2]].x, b);
    _mm_storeu_ps(&out[pixels[l + 3]].x, a);
  }
#endif
  for (; l < n; ++l) out[pixels[l]] = glm::vec4(color[0][l], color[1][l], color[2][l], 1.0f);
}

SHADELAB_KERNEL void storeLaneColorsBody(const float (*color)[kLanes], const std::uint16_t* pixels, int n,
                                         glm::vec4* out) {
  storeColors(color, pixels, n, out);
}

// Gouraud's fragments straight into the tile (storeGouraudColors): interpolateBody of the
// three colour planes, then storeLaneColorsBody of the first n, in one call (one dispatch
// instead of two, and the colours stay in this kernel). The AVX-512 table takes
// avx512::storeGouraudColors instead.
#if SHADELAB_STREAM_BYTES != 64  // AVX-512: avx512::storeGouraudColors
SHADELAB_KERNEL void storeGouraudBody(const AttributePlanes& a, const std::int32_t* dX, const std::int32_t* dY,
                                      int computed, int n, const std::uint16_t* pixels, glm::vec4* out) {
  alignas(64) float rgb[3][kLanes];
  if (a.perspective) interpolateValues<3, true>(a, dX, dY, computed, &rgb[0][0]);
  else interpolateValues<3, false>(a, dX, dY, computed, &rgb[0][0]);
  storeColors(rgb, pixels, n, out);
}
#endif
