// Shadows (docs/shadows.md) on both backends, one test per behaviour with the backend as its
// parameter: the cube's shadow against its analytic projection, shadows evaluated where the
// lighting is, shadows on an unshadowed surface changing nothing, each backend's maps
// against exact shadow rays on the shipped shadows scene, no acne on planes facing each kind
// of light, the six faces of a point light's cube map, spot cones, the filters' edges, the
// maps' depths. Filter "exact" runs on the CPU
// backend only (GL refuses it: render/gl/shadows_test.cpp). Backend-specific behaviour stays
// with each backend's tests; the backends' agreement: tests/integration.
#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/render/cpu/exact_shadows.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/shadow_setup.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace shadelab {
namespace {

using render::BackendKind;
using scene::ShadowFilter;
using test::cubeOnAFloorFromAbove;
using test::directionalLight;
using test::intersectionOverUnion;
using test::kCubeShadowSunDirection;
using test::primitiveObject;
using test::shadowSettings;
using test::topDownCamera;
using test::topDownFloorPoint;
using test::whiteLambertScene;
using test::whitePlaneFromAbove;

class Shadows : public testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    if (GetParam() == BackendKind::Gl && test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  }
  // The linear image (not tone mapped).
  Image render(const scene::Scene& s) const {
    render::RenderOptions o;
    o.backend = GetParam();
    return test::sharedRenderer().render(scene::prepareScene(s), o).image;
  }
  std::vector<Image> shadowMaps(const scene::Scene& s) const {
    render::RenderOptions o;
    o.backend = GetParam();
    return test::sharedRenderer().shadowMapImages(scene::prepareScene(s), o);
  }
  // The filters that cast a shadow on this backend, among `filters` (GL has no exact one).
  std::vector<ShadowFilter> filters(std::initializer_list<ShadowFilter> filters) const {
    std::vector<ShadowFilter> out;
    for (ShadowFilter f : filters)
      if (f != ShadowFilter::Exact || GetParam() == BackendKind::Cpu) out.push_back(f);
    return out;
  }
};

// The floor's shadow (under half its lit value) against the cube's analytic shadow, pixels
// within 1.5 pixels of the cube's footprint left out (its top hides them): IoU >= 0.97 with
// a map (within its texels), >= 0.995 with shadow rays (one a pixel against the very box).
// No peter-panning: across the footprint's edges on the shadow side (+x, +z), at most one lit
// pixel between the cube and its shadow.
TEST_P(Shadows, CubeShadowMatchesItsAnalyticProjectionAndTouchesTheCube) {
  for (ShadowFilter filter : filters({ShadowFilter::Hard, ShadowFilter::Exact})) {
    SCOPED_TRACE(std::string(scene::toString(filter)));
    const scene::Scene s = cubeOnAFloorFromAbove(shadowSettings(filter, 1024));
    const Image img = render(s);
    const int n = s.render.width;
    const float pixel = s.camera.height / float(n);
    const float lit = glm::dot(glm::vec3(0.0f, 1.0f, 0.0f), -kCubeShadowSunDirection);
    std::vector<bool> rendered, analytic, domain;
    std::size_t shadowPixels = 0;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const glm::vec3 q = topDownFloorPoint(s, x, y);
        domain.push_back(std::abs(q.x) > 0.5f + 1.5f * pixel || std::abs(q.z) > 0.5f + 1.5f * pixel);
        rendered.push_back(img.at(x, y).x < 0.5f * lit);
        analytic.push_back(test::rayHitsBox(q, -kCubeShadowSunDirection, std::numeric_limits<float>::infinity(),
                                            test::kFloorCubeMin, test::kFloorCubeMax));
        shadowPixels += domain.back() && analytic.back() ? 1 : 0;
      }
    ASSERT_GT(shadowPixels, 4000u);
    EXPECT_GE(test::intersectionOverUnion(rendered, analytic, domain), filter == ShadowFilter::Exact ? 0.995 : 0.97);
    // The lit pixels from the cube's +x edge along row k (alongRow), or from its +z edge down
    // column k, to its shadow.
    const auto gapPastEdge = [&](int k, bool alongRow) {
      const auto past = [&](int i) {
        return alongRow ? topDownFloorPoint(s, i, k).x > 0.5f : topDownFloorPoint(s, k, i).z > 0.5f;
      };
      const auto shadowed = [&](int i) { return rendered[std::size_t(alongRow ? k * n + i : i * n + k)]; };
      int i = 0;
      while (!past(i)) ++i;
      int gap = 0;
      while (i < n && !shadowed(i)) ++gap, ++i;
      return gap;
    };
    int edgesChecked = 0;
    for (int k = 0; k < n; ++k) {
      const glm::vec3 q = topDownFloorPoint(s, k, k);
      if (std::abs(q.z) < 0.5f - 2.0f * pixel) {  // row k crosses the +x edge
        EXPECT_LE(gapPastEdge(k, true), 1) << "row " << k;
        ++edgesChecked;
      }
      if (std::abs(q.x) < 0.5f - 2.0f * pixel) {  // column k crosses the +z edge
        EXPECT_LE(gapPastEdge(k, false), 1) << "column " << k;
        ++edgesChecked;
      }
    }
    EXPECT_GT(edgesChecked, 100);
  }
}

// On a two-triangle floor, flat shading evaluates the shadow once per triangle (the floor
// takes at most two values) and Gouraud once per vertex (its corners are all lit, so none);
// Phong shows the cube's shadow.
TEST_P(Shadows, ShadowsAreEvaluatedWhereTheLightingIs) {
  for (ShadowFilter filter : filters({ShadowFilter::Hard, ShadowFilter::Exact})) {
    SCOPED_TRACE(std::string(scene::toString(filter)));
    scene::Scene s = cubeOnAFloorFromAbove(shadowSettings(filter, 1024), 96);
    s.render.shading = scene::Shading::Phong;
    EXPECT_GT(test::floorValuesAroundTheCube(s, render(s)).size(), 1u);
    s.render.shading = scene::Shading::Flat;
    EXPECT_LE(test::floorValuesAroundTheCube(s, render(s)).size(), 2u);
    s.render.shading = scene::Shading::Gouraud;
    EXPECT_EQ(test::floorValuesAroundTheCube(s, render(s)).size(), 1u);
  }
}

// A surface nothing shadows looks the same with shadows on, for every filter: bit for bit on
// the CPU backend (the same code with visibility 1), within 1e-6 on GL (another program,
// compiled with SHADOWS, whose arithmetic llvmpipe may order differently).
TEST_P(Shadows, ShadowsOnAnUnshadowedSurfaceChangeNothing) {
  scene::Scene s = test::whitePlaneFromAbove(64);
  s.lights = {test::directionalLight({0.3f, -1.0f, 0.2f}, std::nullopt)};
  const Image plain = render(s);
  for (ShadowFilter filter :
       filters({ShadowFilter::Hard, ShadowFilter::Pcf, ShadowFilter::Pcss, ShadowFilter::Exact})) {
    s.lights[0].shadows = shadowSettings(filter, 512);
    EXPECT_LE(test::compareImages(render(s), plain, 0.0).maxAbs, GetParam() == BackendKind::Cpu ? 0.0 : 1e-6)
        << scene::toString(filter);
  }
}

// scenes/shadows.json, one light at a time: the shadow mask (under half the unshadowed
// value) of the map's hard and PCF shadows, and on the CPU backend of its shadow rays,
// against that of a shadow ray from the point each pixel's centre sees (the BVH), IoU >= 0.97
// over the surfaces that face the light (ng.l > 0.1: at the terminator, where the smooth
// shading normal is lit and the facet faces away, a ray shadows what the map's bias keeps
// lit, docs/shadows.md).
TEST_P(Shadows, ShadowsAgreeWithExactShadowRaysOnTheShadowsScene) {
  scene::Scene file = test::shippedShadowsScene(200, 150);
  file.render.toneMap = ToneMap::Clamp;
  std::vector<std::size_t> casters;
  for (std::size_t i = 0; i < file.lights.size(); ++i)
    if (file.lights[i].shadows) casters.push_back(i);
  ASSERT_EQ(casters.size(), 3u);  // one light of each kind
  const scene::PreparedScene prepared = scene::prepareScene(file);
  const render::cpu::ExactShadows exact(prepared);
  const int w = file.render.width, h = file.render.height;
  const std::vector<std::optional<test::SurfaceHit>> seen = test::surfaceSeenByEachPixel(prepared, exact.bvh());
  for (std::size_t light : casters) {
    scene::Scene one = file;
    one.lights = {file.lights[light]};
    scene::Scene open = one;
    open.lights[0].shadows.reset();
    const Image unshadowed = render(open);
    const shading::PunctualLight resolved = prepared.shadingLights[light];
    std::vector<bool> reference, domain;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const auto& s = seen[std::size_t(y * w + x)];
        const glm::vec3 l = s ? shading::sampleLight(resolved, s->point).l : glm::vec3(0.0f);
        const glm::vec4 u = unshadowed.at(x, y);
        domain.push_back(s.has_value() && glm::dot(s->normal, l) > 0.1f && u.x + u.y + u.z > 0.01f);
        reference.push_back(s && exact.visibility(resolved, s->point, s->normal) == 0.0f);
      }
    std::size_t shadowPixels = 0;
    for (std::size_t i = 0; i < reference.size(); ++i) shadowPixels += domain[i] && reference[i] ? 1 : 0;
    EXPECT_GT(shadowPixels, 500u) << "lights[" << light << "]";
    for (ShadowFilter filter : filters({ShadowFilter::Hard, ShadowFilter::Pcf, ShadowFilter::Exact})) {
      one.lights[0].shadows->filter = filter;
      const Image img = render(one);
      std::vector<bool> shadowed;
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const glm::vec4 c = img.at(x, y), u = unshadowed.at(x, y);
          shadowed.push_back(c.x + c.y + c.z < 0.5f * (u.x + u.y + u.z));
        }
      EXPECT_GE(test::intersectionOverUnion(shadowed, reference, domain), 0.97)
          << "lights[" << light << "], " << scene::toString(filter);
    }
  }
}

// The world point that pixel (x, y)'s centre sees on the plane through the camera target
// perpendicular to the view (orthographic cameras).
glm::vec3 orthoPixelPoint(const scene::Scene& s, int x, int y) {
  const glm::vec3 forward = glm::normalize(s.camera.target - s.camera.position);
  const glm::vec3 right = glm::normalize(glm::cross(forward, s.camera.up));
  const glm::vec3 up = glm::cross(right, forward);
  const float h = s.camera.height, w = h * float(s.render.width) / float(s.render.height);
  const float sx = ((float(x) + 0.5f) / float(s.render.width) - 0.5f) * w;
  const float sy = (0.5f - (float(y) + 0.5f) / float(s.render.height)) * h;
  return s.camera.target + right * sx + up * sy;
}

// --- Acne ---------------------------------------------------------------------------------

// The fraction of the surface's lit pixels that shadows darken (under half their value).
double falselyShadowed(const Image& shadowed, const Image& unshadowed) {
  std::size_t lit = 0, dark = 0;
  for (int y = 0; y < shadowed.height(); ++y)
    for (int x = 0; x < shadowed.width(); ++x) {
      const float u = unshadowed.at(x, y).x;
      if (u <= 0.01f) continue;
      ++lit;
      dark += shadowed.at(x, y).x < 0.5f * u ? 1 : 0;
    }
  EXPECT_GT(lit, std::size_t(shadowed.width() * shadowed.height() / 4));
  return lit == 0 ? 1.0 : double(dark) / double(lit);
}

// A lone plane lit at 30 degrees from its normal (and at 60), by each kind of light: under
// 0.1% of its pixels shadowed, at 512 and 2048 texels, for every filter.
TEST_P(Shadows, APlaneFacingTheLightDoesNotShadowItself) {
  for (float degrees : {30.0f, 60.0f}) {
    const float a = glm::radians(degrees);
    const glm::vec3 toLight(std::sin(a), std::cos(a), 0.3f * std::sin(a));
    for (int kind : {shading::LIGHT_DIRECTIONAL, shading::LIGHT_SPOT, shading::LIGHT_POINT}) {
      scene::Scene s = whitePlaneFromAbove(128);
      scene::Light l;
      l.type = kind;
      l.direction = glm::normalize(-toLight);
      l.position = 3.0f * glm::normalize(toLight);  // the plane's centre sees it at `degrees`
      l.innerCone = 30.0f;
      l.outerCone = 40.0f;
      s.lights = {l};
      const Image unshadowed = render(s);
      for (int mapSize : {512, 2048}) {
        for (ShadowFilter filter : {ShadowFilter::Hard, ShadowFilter::Pcf, ShadowFilter::Pcss}) {
          s.lights[0].shadows = shadowSettings(filter, mapSize);
          EXPECT_LT(falselyShadowed(render(s), unshadowed), 0.001)
              << degrees << " degrees, " << scene::lightTypeName(kind) << ", map " << mapSize << ", "
              << scene::toString(filter);
        }
      }
    }
  }
}

// --- A point light in a closed box --------------------------------------------------------

// Six inward-facing walls of a box [-2, 2]^3, a point light near its centre and a small
// cube between it and each wall: each wall shows that cube's shadow where the light
// projects it, and is lit elsewhere. Each wall is viewed from outside, through its back
// face (Lambert does not depend on the view).
TEST_P(Shadows, APointLightInABoxShadowsEachOfTheSixWalls) {
  // The camera's up for each of test::kBoxWalls.
  const glm::vec3 ups[6] = {{0, 1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, -1}, {0, 1, 0}, {0, 1, 0}};
  const glm::vec3 light(0.1f, 0.2f, -0.1f);
  scene::Scene s = whiteLambertScene(96);
  s.render.cull = scene::CullMode::None;
  std::vector<glm::vec3> casters;
  for (const test::BoxWall& w : test::kBoxWalls) casters.push_back(test::addWallAndItsCaster(s, w, light, "white"));
  scene::Light bulb;
  bulb.type = shading::LIGHT_POINT;
  bulb.position = light;
  bulb.shadows = shadowSettings(ShadowFilter::Pcf, 256);
  s.lights = {bulb};
  for (int k = 0; k < 6; ++k) {
    const test::BoxWall& w = test::kBoxWalls[k];
    s.camera.projection = scene::Projection::Orthographic;
    s.camera.position = 6.0f * w.axis;
    s.camera.target = 2.0f * w.axis;
    s.camera.up = ups[k];
    s.camera.height = 3.9f;  // just inside the wall
    const Image img = render(s);
    scene::Scene open = s;
    open.lights[0].shadows.reset();
    const Image unshadowed = render(open);
    // The caster's centre projected from the light onto the wall.
    const glm::vec3 d = casters[std::size_t(k)] - light;
    const glm::vec3 hit = light + d * ((2.0f - glm::dot(light, w.axis)) / glm::dot(d, w.axis));
    int dark = 0, darkFar = 0;
    float nearestDark = 1e9f;
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 96; ++x) {
        const glm::vec3 q = orthoPixelPoint(s, x, y);
        if (img.at(x, y).x >= 0.5f * unshadowed.at(x, y).x) continue;
        ++dark;
        nearestDark = std::min(nearestDark, glm::distance(q, hit));
        darkFar += glm::distance(q, hit) > 0.9f ? 1 : 0;  // the shadow is about 0.8 wide
      }
    EXPECT_GT(dark, 150) << "wall " << k;
    EXPECT_LT(nearestDark, 0.05f) << "wall " << k << ": the shadow covers the projected centre";
    EXPECT_EQ(darkFar, 0) << "wall " << k << ": no shadow elsewhere";
  }
}

// --- A spot light -------------------------------------------------------------------------

// A sphere in a downward spot whose shadow would reach beyond the outer cone: the shadow
// lies inside the cone, and matches the analytic one there.
TEST_P(Shadows, ASpotLightsShadowLiesInsideItsCone) {
  scene::Scene s = whiteLambertScene(160);
  test::addSpotOverASphere(s, "white", 4, shadowSettings(ShadowFilter::Hard, 1024));
  topDownCamera(s, 0.6f, 0.0f, 3.2f);
  const scene::Light spot = s.lights[0];
  const Image img = render(s);
  scene::Scene open = s;
  open.lights[0].shadows.reset();
  const Image unshadowed = render(open);
  const float pixel = s.camera.height / 160.0f;
  std::vector<bool> rendered, analytic, domain;
  int outside = 0;
  for (int y = 0; y < 160; ++y)
    for (int x = 0; x < 160; ++x) {
      const glm::vec3 q = orthoPixelPoint(s, x, y);
      const bool dark = img.at(x, y).x < 0.5f * unshadowed.at(x, y).x;
      const float angle = glm::degrees(std::atan2(std::hypot(q.x, q.z), spot.position.y));
      // Beyond the cone plus a pixel, nothing is shadowed (nothing is lit).
      if (dark && angle > 25.0f + glm::degrees(pixel / 3.0f)) ++outside;
      const glm::vec3 toLight = spot.position - q, toCentre = test::kSpotSphereCentre - q;
      const float along = glm::dot(toCentre, glm::normalize(toLight));
      const float r = test::kSpotSphereRadius;
      const bool blocked = along > 0.0f && glm::length(toCentre - along * glm::normalize(toLight)) < r;
      const bool onSphere = std::hypot(q.x - test::kSpotSphereCentre.x, q.z - test::kSpotSphereCentre.z) < r + pixel;
      domain.push_back(!onSphere && unshadowed.at(x, y).x > 0.01f);
      rendered.push_back(dark);
      analytic.push_back(blocked);
    }
  EXPECT_EQ(outside, 0);
  std::size_t shadowPixels = 0;
  for (std::size_t i = 0; i < analytic.size(); ++i) shadowPixels += domain[i] && analytic[i] ? 1 : 0;
  EXPECT_GT(shadowPixels, 300u);
  EXPECT_GE(intersectionOverUnion(rendered, analytic, domain), 0.9);  // a faceted sphere against the exact one
}

// --- Filters ------------------------------------------------------------------------------

// Along image rows across a straight shadow edge (a square slab's edge, 1 above the floor),
// hard shadows jump from 0 to lit, PCF and PCSS ramp up monotonically (PCSS within 1%)
// through several levels.
TEST_P(Shadows, PcfAndPcssEdgesAreGradedHardEdgesAreNot) {
  scene::Scene s = whiteLambertScene(96);
  s.objects = {primitiveObject("plane", {0.0f, 0.0f, 0.0f}, 6.0f, "white"),
               primitiveObject("plane", {0.0f, 1.0f, 0.0f}, 2.0f, "white")};
  const glm::vec3 dir = glm::normalize(glm::vec3(0.3f, -1.0f, 0.1f));
  topDownCamera(s, 1.3f, 0.0f, 0.5f);  // the edge x = 1 falls at x = 1.3 on the floor
  const float lit = -dir.y;
  for (ShadowFilter filter : {ShadowFilter::Hard, ShadowFilter::Pcf, ShadowFilter::Pcss}) {
    scene::ShadowSettings ss = shadowSettings(filter, 256);
    ss.pcfSize = 5;
    ss.lightSize = 0.1f;
    s.lights = {directionalLight(dir, ss)};
    const Image img = render(s);
    int rampRows = 0;
    for (int y = 8; y < 88; y += 8) {
      std::set<int> levels;
      bool monotone = true;
      for (int x = 0; x < 96; ++x) {
        const float v = img.at(x, y).x / lit;
        // PCSS's kernel follows the blockers' mean depth, which drifts along the slab: 1%.
        const float slack = filter == ShadowFilter::Pcss ? 0.01f : 1e-5f;
        if (x > 0 && v < img.at(x - 1, y).x / lit - slack) monotone = false;
        if (v > 0.02f && v < 0.98f) levels.insert(int(std::lround(v * 100.0f)));
      }
      EXPECT_LT(img.at(0, y).x, 0.02f * lit) << "row " << y << ": shadowed on the left";
      EXPECT_GT(img.at(95, y).x, 0.98f * lit) << "row " << y << ": lit on the right";
      if (filter == ShadowFilter::Hard) {
        EXPECT_TRUE(levels.empty()) << "row " << y;
      } else {
        EXPECT_TRUE(monotone) << scene::toString(filter) << ", row " << y;
        rampRows += levels.size() >= 3 ? 1 : 0;
      }
    }
    if (filter != ShadowFilter::Hard) {
      EXPECT_EQ(rampRows, 10) << scene::toString(filter);
    }
  }
}

// --- Shading frequency = shadow frequency ---------------------------------------------------

// --- Maps, limits, errors -----------------------------------------------------------------

// The maps: a directional light's over a cube on a floor, and a point light 2 above the
// cube's top. Directional: depths in (0, 1) where the floor and the cube are, the box's
// margin clear (1). The point light's +y face sees nothing; its -y face sees the cube's top
// (distance 2 at its centre) over exactly the texels whose centres' directions cross it, the
// floor (distance 3 below) around it.
TEST_P(Shadows, ShadowMapsHoldTheNearestSurfacesLightDepth) {
  scene::Scene s = cubeOnAFloorFromAbove(shadowSettings(ShadowFilter::Pcf, 128));
  scene::Light bulb;
  bulb.type = shading::LIGHT_POINT;
  bulb.position = {0.0f, 3.0f, 0.0f};
  bulb.shadows = shadowSettings(ShadowFilter::Hard, 64);
  s.lights.push_back(bulb);
  const std::vector<Image> maps = shadowMaps(s);
  ASSERT_EQ(maps.size(), 7u);
  EXPECT_EQ(maps[0].width(), 128);
  for (std::size_t i = 1; i < 7; ++i) EXPECT_EQ(maps[i].width(), 64);
  int clear = 0;
  float nearest = 1.0f;
  for (const glm::vec4& t : maps[0].pixels()) {
    clear += t.x == 1.0f ? 1 : 0;
    nearest = std::min(nearest, t.x);
  }
  EXPECT_GT(nearest, 0.0f);
  EXPECT_GE(clear, 4 * 127);
  EXPECT_LT(clear, 128 * 128 / 2);
  for (int i = 0; i < 128; ++i) EXPECT_EQ(maps[0].at(i, 0).x, 1.0f);
  for (const glm::vec4& t : maps[3].pixels()) EXPECT_EQ(t.x, 1.0f);  // +y: nothing above the light
  const float far = scene::computeShadowSetup(scene::prepareScene(s)).lights[1].far;
  const Image& down = maps[4];
  int top = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      // The direction through the texel centre, in face coordinates (-1, 1) of the -y face.
      const float sx = (float(x) + 0.5f) / 32.0f - 1.0f, sy = (float(y) + 0.5f) / 32.0f - 1.0f;
      const float d = down.at(x, y).x * far;
      const bool onTop = std::abs(sx) < 0.25f && std::abs(sy) < 0.25f;
      top += onTop ? 1 : 0;
      EXPECT_NEAR(d, (onTop ? 2.0f : 3.0f) * std::sqrt(1.0f + sx * sx + sy * sy), 1e-4f) << x << " " << y;
    }
  EXPECT_EQ(top, 256);
}

INSTANTIATE_TEST_SUITE_P(BothBackends, Shadows, testing::Values(BackendKind::Gl, BackendKind::Cpu),
                         [](const testing::TestParamInfo<BackendKind>& info) {
                           return std::string(render::toString(info.param));
                         });

}  // namespace
}  // namespace shadelab
