// Shadow map setup (light-space fits, layers) and the shared lookup (shaders/shading/
// shadow.glsl compiled as C++ through shading/shadow.h) on small maps in memory.
#include <shadelab/scene/shadow_setup.h>

#include <shadelab/core/error.h>
#include <shadelab/shading/shadow.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>
#include <random>

namespace shadelab::scene {
namespace {

using ::testing::HasSubstr;

Object primitiveObject(const char* name, glm::vec3 translate, glm::vec3 rotate = glm::vec3(0.0f)) {
  Object o;
  PrimitiveSpec p;
  p.primitive = name;
  o.mesh = p;
  o.transform.translate = translate;
  o.transform.rotate = rotate;
  return o;
}

Light light(int type, bool shadows, ShadowFilter filter = ShadowFilter::Pcf, int mapSize = 256) {
  Light l;
  l.type = type;
  l.position = {0.5f, 4.0f, 1.0f};
  l.direction = glm::normalize(glm::vec3(-0.4f, -1.0f, -0.3f));
  if (shadows) {
    ShadowSettings s;
    s.filter = filter;
    s.mapSize = mapSize;
    l.shadows = s;
  }
  return l;
}

// A floor and three objects, rotated so that no box is axis-aligned.
Scene objectsOnAFloor() {
  Scene s;
  Object floor = primitiveObject("plane", {0.0f, 0.0f, 0.0f});
  std::get<PrimitiveSpec>(floor.mesh).size = 6.0f;
  s.objects = {floor, primitiveObject("cube", {-1.0f, 1.0f, 0.0f}, {20.0f, 30.0f, 0.0f}),
               primitiveObject("uv-sphere", {1.2f, 1.0f, -0.5f}),
               primitiveObject("torus", {0.0f, 0.5f, 1.5f}, {70.0f, 0.0f, 0.0f})};
  return s;
}

std::vector<glm::vec3> worldVertices(const PreparedScene& p) {
  std::vector<glm::vec3> out;
  for (const DrawItem& item : p.items)
    for (const glm::vec3& v : item.mesh->positions) out.push_back(glm::vec3(item.worldFromObject * glm::vec4(v, 1.0f)));
  return out;
}

glm::vec4 clip(const glm::mat4& m, glm::vec3 p) { return m * glm::vec4(p, 1.0f); }

TEST(ShadowSetup, LightsWithoutShadowsGetNoMaps) {
  Scene s = objectsOnAFloor();
  s.lights = {light(shading::LIGHT_AMBIENT, false), light(shading::LIGHT_POINT, false)};
  const ShadowSetup setup = computeShadowSetup(prepareScene(s));
  EXPECT_TRUE(setup.lights.empty());
  EXPECT_FALSE(setup.hasMaps());
  EXPECT_EQ(setup.layerCount, 0);
  EXPECT_THAT(setup.lightShadow, ::testing::ElementsAre(-1, -1));
}

TEST(ShadowSetup, AssignsLayersInLightOrderAndSkipsExactAndAmbient) {
  Scene s = objectsOnAFloor();
  s.lights = {light(shading::LIGHT_AMBIENT, false),
              light(shading::LIGHT_DIRECTIONAL, true, ShadowFilter::Hard, 512),
              light(shading::LIGHT_POINT, false),
              light(shading::LIGHT_POINT, true, ShadowFilter::Pcf, 128),
              light(shading::LIGHT_SPOT, true, ShadowFilter::Exact, 1024),
              light(shading::LIGHT_SPOT, true, ShadowFilter::Pcss, 64)};
  const ShadowSetup setup = computeShadowSetup(prepareScene(s));
  EXPECT_THAT(setup.lightShadow, ::testing::ElementsAre(-1, 0, -1, 1, 2, 3));
  ASSERT_EQ(setup.lights.size(), 4u);
  EXPECT_EQ(setup.lights[0].params.layer, 0);
  EXPECT_EQ(setup.lights[0].layerCount, 1);
  EXPECT_EQ(setup.lights[0].params.projection, shading::SHADOW_PROJECTION_ORTHOGRAPHIC);
  EXPECT_EQ(setup.lights[0].params.filterMode, shading::SHADOW_FILTER_HARD);
  EXPECT_EQ(setup.lights[1].params.layer, 1);
  EXPECT_EQ(setup.lights[1].layerCount, 6);
  EXPECT_EQ(setup.lights[1].params.projection, shading::SHADOW_PROJECTION_CUBE);
  EXPECT_EQ(setup.lights[2].params.layer, -1);  // exact: ray cast, no map
  EXPECT_EQ(setup.lights[2].layerCount, 0);
  EXPECT_EQ(setup.lights[2].params.filterMode, shading::SHADOW_FILTER_EXACT);
  EXPECT_EQ(setup.lights[3].params.layer, 7);
  EXPECT_EQ(setup.lights[3].params.projection, shading::SHADOW_PROJECTION_PERSPECTIVE);
  EXPECT_EQ(setup.lights[3].params.mapSize, 64);
  EXPECT_EQ(setup.layerCount, 8);
  EXPECT_EQ(setup.layerSize, 512);  // the largest map among those with layers (not the exact one's)
  EXPECT_TRUE(setup.hasExact());
  EXPECT_THAT(shadowLayerNames(setup), ::testing::ElementsAre("light1", "light3-px", "light3-nx", "light3-py",
                                                              "light3-ny", "light3-pz", "light3-nz", "light5"));
}

TEST(ShadowSetup, MoreThanEightShadowLightsIsAnErrorNamingTheNinth) {
  Scene s = objectsOnAFloor();
  s.lights.assign(9, light(shading::LIGHT_DIRECTIONAL, true));
  s.sourceFile = "scene.json";
  s.lights.insert(s.lights.begin(), light(shading::LIGHT_POINT, false));
  EXPECT_NO_THROW(computeShadowSetup(prepareScene([&] {
    Scene t = s;
    t.lights.pop_back();
    return t;
  }())));
  try {
    computeShadowSetup(prepareScene(s));
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("scene.json: lights[9].shadows: at most 8 lights may cast shadows"));
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
  }
}

TEST(ShadowSetup, DirectionalBoxHoldsEveryVertexAndTouchesEachSideWithinTwoTexels) {
  Scene s = objectsOnAFloor();
  s.lights = {light(shading::LIGHT_DIRECTIONAL, true, ShadowFilter::Pcf, 256)};
  const PreparedScene p = prepareScene(s);
  const ShadowSetup setup = computeShadowSetup(p);
  ASSERT_EQ(setup.lights.size(), 1u);
  const LightShadow& ls = setup.lights[0];
  const glm::mat4& m = ls.params.lightClipFromWorld;
  EXPECT_EQ(ls.layerClipFromWorld[0], m);
  glm::vec3 lo(1e9f), hi(-1e9f);
  float depthLo = 1e9f, depthHi = -1e9f;
  for (glm::vec3 v : worldVertices(p)) {
    const glm::vec4 c = clip(m, v);
    ASSERT_FLOAT_EQ(c.w, 1.0f);
    lo = glm::min(lo, glm::vec3(c));
    hi = glm::max(hi, glm::vec3(c));
    const float d = shading::shadowDepth(ls.params, v);
    depthLo = std::min(depthLo, d);
    depthHi = std::max(depthHi, d);
  }
  const float texel = 2.0f / 256.0f;  // in NDC
  for (int a = 0; a < 2; ++a) {
    EXPECT_GE(lo[a], -1.0f + 0.99f * texel);  // a texel of margin
    EXPECT_LE(hi[a], 1.0f - 0.99f * texel);
    EXPECT_LT(lo[a], -1.0f + 1.01f * texel);  // and no more: tight
    EXPECT_GT(hi[a], 1.0f - 1.01f * texel);
  }
  EXPECT_GT(depthLo, 0.0f);
  EXPECT_LT(depthHi, 1.0f);
  EXPECT_LT(depthLo, 0.02f);  // 1% of the box's largest side of padding
  EXPECT_GT(depthHi, 0.98f);
  // The light's axis is the depth axis: moving along the direction raises the depth only.
  const glm::vec3 q(0.3f, 0.4f, 0.5f);
  const glm::vec4 a = clip(m, q), b = clip(m, q + s.lights[0].direction);
  EXPECT_NEAR(a.x, b.x, 1e-5f);
  EXPECT_NEAR(a.y, b.y, 1e-5f);
  EXPECT_NEAR(shading::shadowDepth(ls.params, q + s.lights[0].direction) - shading::shadowDepth(ls.params, q),
              ls.params.depthScale, 1e-5f);
  EXPECT_NEAR(ls.params.depthScale, 1.0f / (ls.far - ls.near), 1e-6f);
}

TEST(ShadowSetup, SpotFrustumInscribesTheOuterConeWithATexelToSpare) {
  Scene s = objectsOnAFloor();
  Light spot = light(shading::LIGHT_SPOT, true, ShadowFilter::Pcf, 128);
  spot.outerCone = 35.0f;
  spot.innerCone = 25.0f;
  s.lights = {spot};
  const PreparedScene p = prepareScene(s);
  const LightShadow ls = computeShadowSetup(p).lights.at(0);
  EXPECT_EQ(ls.params.projection, shading::SHADOW_PROJECTION_PERSPECTIVE);
  const glm::vec3 axis = p.shadingLights[0].direction;
  const glm::vec3 side = glm::normalize(glm::cross(axis, glm::vec3(0.0f, 1.0f, 0.0f)));
  const glm::vec3 up = glm::cross(side, axis);
  const float edge = 1.0f - 2.0f / 128.0f;  // the cone touches the square a texel inside
  for (int k = 0; k < 16; ++k) {
    const float phi = glm::radians(22.5f * float(k));
    const glm::vec3 rim = std::cos(glm::radians(35.0f)) * axis +
                          std::sin(glm::radians(35.0f)) * (std::cos(phi) * side + std::sin(phi) * up);
    const glm::vec4 c = clip(ls.params.lightClipFromWorld, spot.position + 2.0f * rim);
    const float r = std::hypot(c.x / c.w, c.y / c.w);
    EXPECT_NEAR(r, edge, 1e-4f) << k;  // the rim is a circle of that radius in the map
  }
  // Distances: far beyond every vertex, depth = distance / far.
  for (glm::vec3 v : worldVertices(p)) ASSERT_LT(glm::distance(v, spot.position), ls.far);
  EXPECT_NEAR(ls.near, ls.far / 1000.0f, 1e-6f);
  const glm::vec3 q = spot.position + 1.7f * axis;
  EXPECT_NEAR(shading::shadowDepth(ls.params, q), 1.7f / ls.far, 1e-6f);
  EXPECT_NEAR(shading::shadowTexelWorld(ls.params, q), 1.7f * 2.0f * std::tan(glm::radians(35.0f)) / (128.0f - 2.0f),
              1e-5f);
}

TEST(ShadowSetup, SpotsWiderThanSixtyDegreesGetACubeMap) {
  Scene s = objectsOnAFloor();
  Light spot = light(shading::LIGHT_SPOT, true);
  spot.innerCone = 50.0f;
  spot.outerCone = 60.5f;
  s.lights = {spot};
  EXPECT_EQ(computeShadowSetup(prepareScene(s)).lights.at(0).params.projection, shading::SHADOW_PROJECTION_CUBE);
  s.lights[0].outerCone = 60.0f;
  EXPECT_EQ(computeShadowSetup(prepareScene(s)).lights.at(0).params.projection, shading::SHADOW_PROJECTION_PERSPECTIVE);
}

// The face convention against the OpenGL 3.3 specification, Table 3.21, by hand.
TEST(ShadowLookup, CubeFacesFollowTheOpenGlTable) {
  struct Case {
    glm::vec3 d;
    int face;
    float s, t;
  };
  const Case cases[] = {{{1.0f, 0.2f, 0.4f}, 0, 0.3f, 0.4f}, {{-1.0f, 0.2f, 0.4f}, 1, 0.7f, 0.4f},
                        {{0.2f, 1.0f, 0.4f}, 2, 0.6f, 0.7f}, {{0.2f, -1.0f, 0.4f}, 3, 0.6f, 0.3f},
                        {{0.2f, 0.4f, 1.0f}, 4, 0.6f, 0.3f}, {{0.2f, 0.4f, -1.0f}, 5, 0.4f, 0.3f}};
  shading::ShadowLight s{};
  s.projection = shading::SHADOW_PROJECTION_CUBE;
  s.layer = 10;
  s.mapSize = 100;
  s.position = glm::vec3(1.0f, 2.0f, 3.0f);
  s.depthScale = 0.1f;
  for (const Case& c : cases) {
    EXPECT_EQ(shading::cubeFaceOf(c.d), c.face);
    const shading::ShadowCoord sc = shading::shadowCoord(s, s.position + 2.0f * c.d);
    EXPECT_EQ(sc.layer, 10 + c.face);
    EXPECT_NEAR(sc.x, 100.0f * c.s, 1e-4f) << c.face;
    EXPECT_NEAR(sc.y, 100.0f * c.t, 1e-4f) << c.face;
    EXPECT_TRUE(sc.inside);
    EXPECT_NEAR(sc.depth, 0.2f * glm::length(c.d), 1e-6f);
  }
}

// Each face's render matrix puts a point where the lookup reads it, at the depth it stores.
TEST(ShadowSetup, CubeFaceMatricesRenderWhereTheLookupReads) {
  Scene s = objectsOnAFloor();
  s.lights = {light(shading::LIGHT_POINT, true, ShadowFilter::Hard, 64)};
  const LightShadow ls = computeShadowSetup(prepareScene(s)).lights.at(0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 1000; ++i) {
    const glm::vec3 d(u(rng), u(rng), u(rng));
    if (glm::length(d) < 0.05f) continue;
    const float r = ls.near + (ls.far - ls.near) * (0.5f * u(rng) + 0.5f);
    const glm::vec3 p = ls.params.position + r * glm::normalize(d);
    const shading::ShadowCoord c = shading::shadowCoord(ls.params, p);
    const glm::vec4 q = clip(ls.layerClipFromWorld[std::size_t(c.layer)], p);
    ASSERT_GT(q.w, 0.0f);
    EXPECT_NEAR((q.x / q.w * 0.5f + 0.5f) * 64.0f, c.x, 1e-3f);
    EXPECT_NEAR((q.y / q.w * 0.5f + 0.5f) * 64.0f, c.y, 1e-3f);
    EXPECT_GE(q.z / q.w, -1.0f - 1e-5f);  // between the near and far planes
    EXPECT_LE(q.z / q.w, 1.0f + 1e-5f);
    EXPECT_NEAR(c.depth, r / ls.far, 1e-5f);
  }
}

// --- The shared lookup on maps in memory --------------------------------------------------

// An orthographic light whose clip space is world space: x, y in [-1, 1] map to the N x N
// texels, depth = (z + 1) / 2; the light shines toward -z.
shading::ShadowLight identityLight(int mapSize, int filter) {
  shading::ShadowLight s{};
  s.layer = 0;
  s.projection = shading::SHADOW_PROJECTION_ORTHOGRAPHIC;
  s.filterMode = filter;
  s.mapSize = mapSize;
  s.pcfSize = 3;
  const ShadowSettings defaults;
  s.bias = defaults.bias;
  s.slopeBias = defaults.slopeBias;
  s.normalOffset = defaults.normalOffset;
  s.lightSize = defaults.lightSize;
  s.lightClipFromWorld = glm::mat4(1.0f);
  s.depthScale = 0.5f;
  s.texelWorld = 2.0f / float(mapSize);
  return s;
}
const glm::vec3 kTowardLight(0.0f, 0.0f, -1.0f);

float texelCentre(int i, int n) { return -1.0f + 2.0f * (float(i) + 0.5f) / float(n); }

TEST(ShadowLookup, HardAndPcfOnAStepEdgeGiveExactFractions) {
  const int n = 8;
  std::vector<float> map(n * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) map[std::size_t(y * n + x)] = x < 4 ? 0.2f : 1.0f;  // an occluder over x < 4
  shading::ShadowSampler sampler{map.data(), n};
  shading::ShadowLight s = identityLight(n, shading::SHADOW_FILTER_HARD);
  auto at = [&](float texelX) {
    const glm::vec3 p(-1.0f + 2.0f * texelX / float(n), 0.0f, 0.2f);  // depth 0.6
    return sampler.shadowVisibility(s, p, kTowardLight, kTowardLight);
  };
  EXPECT_EQ(at(3.5f), 0.0f);
  EXPECT_EQ(at(4.5f), 1.0f);
  s.filterMode = shading::SHADOW_FILTER_PCF;
  EXPECT_FLOAT_EQ(at(1.5f), 0.0f);
  EXPECT_FLOAT_EQ(at(3.5f), 1.0f / 3.0f);  // columns 2, 3, 4
  EXPECT_FLOAT_EQ(at(4.5f), 2.0f / 3.0f);  // columns 3, 4, 5
  EXPECT_FLOAT_EQ(at(5.5f), 1.0f);
  s.pcfSize = 2;
  EXPECT_FLOAT_EQ(at(4.0f), 0.5f);  // on the edge: columns 3 and 4
  EXPECT_FLOAT_EQ(at(4.6f), 1.0f);  // columns 4 and 5
  s.layer = -1;                     // no map
  EXPECT_EQ(at(1.5f), 1.0f);
}

// A plane whose normal is theta from the light, its own depth in every texel: no acne with
// the default bias settings; with no bias and its slope ignored (ng = l), half of it
// shadows itself.
TEST(ShadowLookup, ATiltedPlaneDoesNotShadowItselfWithTheDefaults) {
  const int n = 512;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.15f, 0.15f);
  for (float degrees : {0.0f, 30.0f, 60.0f, 80.0f}) {
    const float theta = glm::radians(degrees);
    const glm::vec3 ng(std::sin(theta), 0.0f, -std::cos(theta));  // the plane z = x tan(theta)
    std::vector<float> map(std::size_t(n) * n);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) map[std::size_t(y * n + x)] = 0.5f + 0.5f * texelCentre(x, n) * std::tan(theta);
    shading::ShadowSampler sampler{map.data(), n};
    for (int filter : {shading::SHADOW_FILTER_HARD, shading::SHADOW_FILTER_PCF, shading::SHADOW_FILTER_PCSS}) {
      shading::ShadowLight s = identityLight(n, filter);
      s.pcfSize = 5;
      int lit = 0, litUnbiased = 0;
      const int samples = 2000;
      for (int i = 0; i < samples; ++i) {
        const float x = u(rng), y = u(rng);
        const glm::vec3 p(x, y, x * std::tan(theta));
        lit += sampler.shadowVisibility(s, p, ng, kTowardLight) == 1.0f ? 1 : 0;
        shading::ShadowLight raw = s;
        raw.filterMode = shading::SHADOW_FILTER_HARD;
        raw.bias = raw.slopeBias = raw.normalOffset = 0.0f;
        litUnbiased += sampler.shadowVisibility(raw, p, kTowardLight, kTowardLight) == 1.0f ? 1 : 0;
      }
      EXPECT_EQ(lit, samples) << degrees << " degrees, filter " << filter;
      if (degrees > 0.0f) {
        EXPECT_LT(litUnbiased, samples * 3 / 4) << degrees << " degrees";
      }
    }
  }
}

// Fernando 2005: the penumbra's width grows with the receiver's distance from the blocker,
// 2 lightSize (d_receiver - d_blocker) for a directional light.
TEST(ShadowLookup, PcssPenumbraWidthFollowsTheBlockerDistance) {
  const int n = 512;
  std::vector<float> map(std::size_t(n) * n);
  const float blockerZ = -0.6f;  // world z of an occluding half-plane over x < 0
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) map[std::size_t(y * n + x)] = x < n / 2 ? 0.5f + 0.5f * blockerZ : 1.0f;
  shading::ShadowSampler sampler{map.data(), n};
  shading::ShadowLight s = identityLight(n, shading::SHADOW_FILTER_PCSS);
  s.lightSize = 0.02f;
  for (float receiverZ : {-0.4f, 0.0f, 0.4f}) {
    // Visibility along x across the edge; the width of its ramp from 0 to 1.
    float first = 1e9f, last = -1e9f, previous = 0.0f;
    for (int i = 0; i <= 2000; ++i) {
      const float x = -0.2f + 0.4f * float(i) / 2000.0f;
      const float v = sampler.shadowVisibility(s, glm::vec3(x, 0.0f, receiverZ), kTowardLight, kTowardLight);
      EXPECT_GE(v, previous) << "monotone across the penumbra, x " << x;
      previous = v;
      if (v > 0.0f && v < 1.0f) {
        first = std::min(first, x);
        last = std::max(last, x);
      }
    }
    const float expected = 2.0f * s.lightSize * (receiverZ - blockerZ);
    EXPECT_NEAR(last - first, expected, 2.5f * s.texelWorld) << "receiver z " << receiverZ;
  }
}

}  // namespace
}  // namespace shadelab::scene
