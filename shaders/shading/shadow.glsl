// Shadow-map lookup and filtering: the one definition both backends run (docs/shadows.md).
// Same dialect as brdf.glsl (rules at its top).
//
// Two parts. Part 1: types, constants and pure math. Part 2: the filters, which read texels
// through `float shadowTexel(int layer, int x, int y)`, defined by the includer: in GLSL a
// texelFetch on the one sampler2DArray (shaders/gl/shadow_maps.glsl); in C++ a member of
// shading::ShadowSampler, inside whose body part 2 is included (src/shadelab/shading/shadow.h).
// Defining SL_SHADOW_PART as 1 or 2 includes one part; GLSL includes both.
//
// Maps: every map layer is layerSize x layerSize texels of light depth (float); a light with
// map_size N uses texels [0, N) x [0, N) of its layers, x along the light's window x, y along
// its window y (up). A texel holds shadowDepth() of the nearest surface at its centre,
// cleared to 1 (nothing). Directional and spot lights use one layer, point lights six: the
// cube faces +x -x +y -y +z -z, with OpenGL's face convention (cubeFaceAxes in
// shading/cube_face.glsl, which is included before this file).

#if !defined(SL_SHADOW_PART) || SL_SHADOW_PART == 1

const int SHADOW_FILTER_HARD = 0;
const int SHADOW_FILTER_PCF = 1;
const int SHADOW_FILTER_PCSS = 2;
const int SHADOW_FILTER_EXACT = 3;  // ray cast against the triangles (CPU backend); no map

const int SHADOW_PROJECTION_ORTHOGRAPHIC = 0;  // directional lights
const int SHADOW_PROJECTION_PERSPECTIVE = 1;   // spot lights
const int SHADOW_PROJECTION_CUBE = 2;          // point lights (and spots wider than 60 degrees)

// tan(theta) of the slope-scaled bias is capped here (theta = 84 degrees): the bias stays
// finite at grazing light, where n.l, and so the light's contribution, is near 0 anyway.
const float SHADOW_MAX_SLOPE = 10.0f;
// PCSS: the blocker search and filter radii are capped at this many texels; the search
// uses at most SEARCH_SIDE^2 taps (one per texel when they fit), the filter always
// FILTER_SIDE^2, spread evenly over its square, so that its result varies smoothly with the
// penumbra's estimate (a tap count that changed with it would step the ramp).
const float PCSS_MAX_RADIUS = 16.0f;
const int PCSS_SEARCH_SIDE = 8;
const int PCSS_FILTER_SIDE = 12;

// One light's shadow map and filter, as the lookup reads it (scene/shadow_setup.h fills it).
// Light depth: orthographic, the window depth of lightClipFromWorld (linear along the light's
// direction, 0 at the fitted near plane, 1 at far); perspective and cube, the distance to
// `position` divided by the fitted far distance.
struct ShadowLight {
  int layer;           // first layer; -1: no map (shadows off, or filter exact)
  int projection;      // SHADOW_PROJECTION_*
  int filterMode;      // SHADOW_FILTER_* ("filter" is reserved in GLSL)
  int mapSize;         // texels per side used in each layer
  int pcfSize;         // pcf: kernel width in texels
  float bias;          // constant depth bias, light depth units
  float slopeBias;     // extra bias, in texels of the receiver plane's depth slope
  float normalOffset;  // lookup offset along the geometric normal, in texels (world size)
  float lightSize;     // pcss: the light's radius (world units); directional: tan of its angular radius
  mat4 lightClipFromWorld;  // orthographic, perspective: world -> the light's clip space
  vec3 position;            // perspective, cube: the light
  float depthScale;         // light depth units per world unit
  float texelWorld;         // orthographic: a texel's world size (its larger side)
  float texelPerDistance;   // perspective, cube: a texel's world size per unit of distance
  float nearDepth;          // the light depth of the map's near plane (pcss blocker search)
};

// Where a point falls in a light's map: texel coordinates (continuous, texel (i, j) covers
// [i, i+1) x [j, j+1)), the layer, and its light depth.
struct ShadowCoord {
  int layer;
  float x;
  float y;
  float depth;
  bool inside;  // false outside the light's frustum: lit
};

// What a map texel stores for a surface at p, and what a receiver at p is compared with.
SL_INLINE float shadowDepth(SL_IN(ShadowLight) s, vec3 p) {
  if (s.projection == SHADOW_PROJECTION_ORTHOGRAPHIC) {
    vec4 c = s.lightClipFromWorld * vec4(p, 1.0f);
    return c.z * 0.5f + 0.5f;
  }
  return length(p - s.position) * s.depthScale;
}

// The world size of one texel at p.
SL_INLINE float shadowTexelWorld(SL_IN(ShadowLight) s, vec3 p) {
  if (s.projection == SHADOW_PROJECTION_ORTHOGRAPHIC) return s.texelWorld;
  return s.texelPerDistance * length(p - s.position);
}

SL_INLINE ShadowCoord shadowCoord(SL_IN(ShadowLight) s, vec3 p) {
  ShadowCoord c;
  c.depth = shadowDepth(s, p);
  c.layer = s.layer;
  float size = float(s.mapSize);
  if (s.projection == SHADOW_PROJECTION_CUBE) {
    vec3 d = p - s.position;
    int face = cubeFaceOf(d);
    vec3 a = cubeFaceAxes(face, d);
    float ma = max(a.z, 1e-30f);
    c.layer = s.layer + face;
    c.x = (a.x / ma * 0.5f + 0.5f) * size;
    c.y = (a.y / ma * 0.5f + 0.5f) * size;
    c.inside = a.z > 0.0f;
    return c;
  }
  vec4 q = s.lightClipFromWorld * vec4(p, 1.0f);
  float w = q.w > 0.0f ? q.w : 1.0f;
  c.x = (q.x / w * 0.5f + 0.5f) * size;
  c.y = (q.y / w * 0.5f + 0.5f) * size;
  c.inside = q.w > 0.0f && abs(q.x) <= q.w && abs(q.y) <= q.w;
  return c;
}

// The receiver plane's light-depth change per texel of lateral distance: the texel's world
// size times tan(theta) (theta between the geometric normal ng and l, toward the light),
// in depth units. It plays the part of glPolygonOffset's depth slope, computed from the
// receiver (as in Isidoro 2006, "Shadow Mapping: GPU-based Tips and Techniques", receiver
// plane depth bias, here in its isotropic bound).
SL_INLINE float shadowDepthSlope(SL_IN(ShadowLight) s, vec3 p, vec3 ng, vec3 l) {
  float c = dot(ng, l);
  float tanTheta = c > 0.0f ? min(sqrt(max(1.0f - c * c, 0.0f)) / c, SHADOW_MAX_SLOPE) : SHADOW_MAX_SLOPE;
  return shadowTexelWorld(s, p) * s.depthScale * tanTheta;
}

// The bias for a tap whose texel centre lies `texelDistance` texels from the receiver's
// point: constant + slope * (slopeBias + distance). The distance term bounds how far the
// receiver's own plane departs from its depth at that texel centre, so wide kernels (PCF,
// PCSS) do not shadow the plane they are evaluated on; slopeBias adds a margin of texels.
SL_INLINE float shadowBias(SL_IN(ShadowLight) s, float slope, float texelDistance) {
  return s.bias + slope * (s.slopeBias + texelDistance);
}

// Fernando 2005, "Percentage-Closer Soft Shadows": penumbra width (d_receiver - d_blocker)
// w_light / d_blocker, here the radius in world units at the receiver for a light of
// radius lightSize. Directional lights (parallel): lightSize (d_receiver - d_blocker), with
// lightSize the tangent of the light's angular radius.
SL_INLINE float pcssPenumbraWorld(SL_IN(ShadowLight) s, float receiverDepth, float blockerDepth) {
  float dr = receiverDepth / s.depthScale;
  float db = blockerDepth / s.depthScale;
  if (s.projection == SHADOW_PROJECTION_ORTHOGRAPHIC) return s.lightSize * max(dr - db, 0.0f);
  return s.lightSize * max(dr - db, 0.0f) / max(db, 1e-6f);
}

// Taps spread over [-r, r]: the side count (at most `cap`; one per texel when it fits) and
// the offset of tap i of n.
SL_INLINE int shadowGridSide(float r, int cap) { return min(int(ceil(2.0f * r)) + 1, cap); }
SL_INLINE float shadowGridOffset(int i, int n, float r) {
  return n > 1 ? -r + 2.0f * r * float(i) / float(n - 1) : 0.0f;
}

#endif

#if !defined(SL_SHADOW_PART) || SL_SHADOW_PART == 2

// One explicit comparison at texel (x, y) (clamped to the light's map): 1 lit, 0 shadowed.
SL_INLINE float shadowTap(SL_IN(ShadowLight) s, SL_IN(ShadowCoord) c, float slope, int x, int y) {
  int tx = clamp(x, 0, s.mapSize - 1);
  int ty = clamp(y, 0, s.mapSize - 1);
  float dx = float(tx) + 0.5f - c.x;
  float dy = float(ty) + 0.5f - c.y;
  float bias = shadowBias(s, slope, sqrt(dx * dx + dy * dy));
  return c.depth - bias > shadowTexel(c.layer, tx, ty) ? 0.0f : 1.0f;
}

// Reeves et al. 1987, "Rendering Antialiased Shadows with Depth Maps": the fraction of the
// pcfSize x pcfSize texels nearest the receiver's point that do not occlude it (box filter).
SL_INLINE float shadowPcf(SL_IN(ShadowLight) s, SL_IN(ShadowCoord) c, float slope) {
  int k = s.pcfSize;
  int x0 = int(floor(c.x - 0.5f * float(k) + 0.5f));
  int y0 = int(floor(c.y - 0.5f * float(k) + 0.5f));
  float lit = 0.0f;
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) lit += shadowTap(s, c, slope, x0 + i, y0 + j);
  return lit / float(k * k);
}

// Fernando 2005: (1) blocker search over the region through which the light's disc is seen
// from the receiver, as far as the map's near plane; (2) penumbra radius from the blockers'
// mean depth; (3) PCF over that radius. Radii in texels at the receiver (the same
// expression gives the search cone's radius at the blocker's depth, for both projections).
SL_INLINE float shadowPcss(SL_IN(ShadowLight) s, SL_IN(ShadowCoord) c, float slope, vec3 p) {
  float texel = shadowTexelWorld(s, p);
  float rs = clamp(pcssPenumbraWorld(s, c.depth, s.nearDepth) / texel, 0.5f, PCSS_MAX_RADIUS);
  int n = shadowGridSide(rs, PCSS_SEARCH_SIDE);
  float blockerSum = 0.0f;
  float blockers = 0.0f;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      int tx = clamp(int(floor(c.x + shadowGridOffset(i, n, rs))), 0, s.mapSize - 1);
      int ty = clamp(int(floor(c.y + shadowGridOffset(j, n, rs))), 0, s.mapSize - 1);
      float dx = float(tx) + 0.5f - c.x;
      float dy = float(ty) + 0.5f - c.y;
      float stored = shadowTexel(c.layer, tx, ty);
      if (c.depth - shadowBias(s, slope, sqrt(dx * dx + dy * dy)) > stored) {
        blockerSum += stored;
        blockers += 1.0f;
      }
    }
  }
  if (blockers == 0.0f) return 1.0f;
  float rp = clamp(pcssPenumbraWorld(s, c.depth, blockerSum / blockers) / texel, 0.5f, PCSS_MAX_RADIUS);
  int m = PCSS_FILTER_SIDE;
  float lit = 0.0f;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < m; ++i)
      lit += shadowTap(s, c, slope, int(floor(c.x + shadowGridOffset(i, m, rp))),
                       int(floor(c.y + shadowGridOffset(j, m, rp))));
  return lit / float(m * m);
}

// The light's visibility at p in [0, 1]; ng the unit geometric normal (on the side of the
// shading normal), l the unit direction toward the light. The lookup point is p moved
// normalOffset texels (their world size at p) along ng (normal offset shadows: Holbert
// 2011, "Saying 'Goodbye' to Shadow Acne", GDC poster); the comparisons use shadowBias.
// Filter "exact" has no map: 1 here.
SL_INLINE float shadowVisibility(SL_IN(ShadowLight) s, vec3 p, vec3 ng, vec3 l) {
  if (s.layer < 0) return 1.0f;
  vec3 q = p + ng * (s.normalOffset * shadowTexelWorld(s, p));
  ShadowCoord c = shadowCoord(s, q);
  if (!c.inside) return 1.0f;
  float slope = shadowDepthSlope(s, q, ng, l);
  if (s.filterMode == SHADOW_FILTER_PCF) return shadowPcf(s, c, slope);
  if (s.filterMode == SHADOW_FILTER_PCSS) return shadowPcss(s, c, slope, q);
  return shadowTap(s, c, slope, int(floor(c.x)), int(floor(c.y)));
}

#endif
