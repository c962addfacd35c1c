#include <shadelab/scene/framing.h>

#include <shadelab/core/error.h>

#include "support/test_support.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <memory>

namespace shadelab::scene {
namespace {

geometry::Bounds box(glm::vec3 a, glm::vec3 b) {
  geometry::Bounds out;
  out.extend(a);
  out.extend(b);
  return out;
}

// The normalized-device-coordinate rectangle the box's eight corners project to.
struct Projected {
  glm::vec2 min{1e30f}, max{-1e30f};
  bool inFront = true;
  float maxDepth = -1e30f, minDepth = 1e30f;  // NDC z
};

Projected project(const geometry::Bounds& b, const Camera& c, float aspect) {
  const glm::mat4 clipFromWorld = c.clipFromView(aspect) * c.viewFromWorld();
  Projected p;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 q((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
    const glm::vec4 clip = clipFromWorld * glm::vec4(q, 1.0f);
    p.inFront = p.inFront && clip.w > 0.0f;
    const glm::vec3 ndc = glm::vec3(clip) / clip.w;
    p.min = glm::min(p.min, glm::vec2(ndc));
    p.max = glm::max(p.max, glm::vec2(ndc));
    p.minDepth = std::min(p.minDepth, ndc.z);
    p.maxDepth = std::max(p.maxDepth, ndc.z);
  }
  return p;
}

TEST(Framing, NamedViewsLookFromTheirSides) {
  auto dir = [](const char* name) { return orbitDirection(*namedView(name)); };
  auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 1e-6f; };
  EXPECT_TRUE(near(dir("front"), {0, 0, 1}));  // glTF: the front of an asset faces +z
  EXPECT_TRUE(near(dir("back"), {0, 0, -1}));
  EXPECT_TRUE(near(dir("right"), {1, 0, 0}));
  EXPECT_TRUE(near(dir("left"), {-1, 0, 0}));
  EXPECT_TRUE(near(dir("top"), {0, 1, 0}));
  EXPECT_TRUE(near(dir("bottom"), {0, -1, 0}));
  EXPECT_TRUE(near(dir("iso"), glm::normalize(glm::vec3(1, 1, 1))));  // the isometric diagonal
  EXPECT_FALSE(namedView("side"));
  // Up: world +y for level views; the top view has the front (+z) at the bottom of the image.
  EXPECT_TRUE(near(orbitUp(*namedView("front")), {0, 1, 0}));
  EXPECT_TRUE(near(orbitUp(*namedView("top")), {0, 0, -1}));
  EXPECT_TRUE(near(orbitUp(*namedView("bottom")), {0, 0, 1}));
  for (std::string_view v : namedViewNames())
    EXPECT_NEAR(glm::dot(orbitUp(*namedView(v)), orbitDirection(*namedView(v))), 0.0f, 1e-6f) << v;
}

TEST(Framing, TheProjectedBoxFillsTheLimitingAxisCentred) {
  // Every corner in view, the projected box spanning 90% of the image along the axis that
  // limits it (so at least 80% of the shorter side for these shapes), centred.
  const geometry::Bounds boxes[] = {box({-1, -1, -1}, {1, 1, 1}), box({-1, -2, -3}, {4, 5, 6}),
                                    box({0, 0, 0}, {10, 1, 1}), box({0, 0, 0}, {0.01f, 0.02f, 0.005f}),
                                    box({100, 0, 0}, {101, 3, 0.1f})};
  const Orbit orbits[] = {kDefaultOrbit, {0, 0}, {45, 35.26f}, {180, -20}, {0, 90}, {-90, 0}, {30, -89}};
  for (Projection projection : {Projection::Perspective, Projection::Orthographic})
    for (float aspect : {0.5f, 4.0f / 3.0f, 2.0f})
      for (float fov : {20.0f, 45.0f, 90.0f})
        for (const geometry::Bounds& b : boxes)
          for (const Orbit& o : orbits) {
            SCOPED_TRACE(testing::Message()
                         << "projection " << int(projection) << " aspect " << aspect << " fov " << fov << " box "
                         << b.min.x << ".." << b.max.x << " orbit " << o.azimuth << "," << o.elevation);
            Framing f;
            f.projection = projection;
            f.fovY = fov;
            f.aspect = aspect;
            const Camera c = frameBounds(b, o, f);
            const Projected p = project(b, c, aspect);
            ASSERT_TRUE(p.inFront);
            EXPECT_GE(p.minDepth, -1.0f);  // between the clip planes
            EXPECT_LE(p.maxDepth, 1.0f);
            const float halfX = std::max(std::abs(p.min.x), std::abs(p.max.x));
            const float halfY = std::max(std::abs(p.min.y), std::abs(p.max.y));
            EXPECT_LE(std::max(halfX, halfY), 0.9f + 1e-4f);
            if (std::max(halfX, halfY) < 0.9f - 2e-3f) {
              // Only where a wide lens would have to enter the box: then the nearest corner
              // is the 5% of the diagonal in front of the camera that frameBounds keeps.
              ASSERT_EQ(projection, Projection::Perspective);
              const glm::vec3 back = glm::normalize(c.position - c.target);
              float nearest = 1e30f;
              for (int i = 0; i < 8; ++i)
                nearest = std::min(
                    nearest, glm::dot(c.position - glm::vec3((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y,
                                                             (i & 4) ? b.max.z : b.min.z),
                                      back));
              EXPECT_NEAR(nearest, 0.05f * glm::length(b.extent()), 1e-3f * glm::length(b.extent()));
            }
            EXPECT_NEAR(p.min.x + p.max.x, 0.0f, 2e-3f);  // centred
            EXPECT_NEAR(p.min.y + p.max.y, 0.0f, 2e-3f);
          }
}

TEST(Framing, AutomaticFramingOfACubeFillsEightyPercentOfTheShorterSide) {
  // The acceptance figure, for the default view of a cube in a landscape image.
  const geometry::Bounds b = box({-1, -1, -1}, {1, 1, 1});
  Framing f;
  f.aspect = 640.0f / 480.0f;
  const Projected p = project(b, frameBounds(b, kDefaultOrbit, f), f.aspect);
  EXPECT_GE((p.max.y - p.min.y) / 2.0f, 0.8f);
}

TEST(Framing, TurntableFramesCircleTheBoxAtOneDistance) {
  const geometry::Bounds b = box({-1, 0, -0.5f}, {3, 2, 0.5f});
  Framing f;
  f.aspect = 1.0f;
  const std::vector<Camera> frames = frameTurntable(b, {10, 20}, 8, f);
  ASSERT_EQ(frames.size(), 8u);
  float maxHalf = 0.0f;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Camera& c = frames[i];
    EXPECT_LT(glm::length(c.target - b.center()), 1e-5f);
    EXPECT_NEAR(glm::length(c.position - c.target), glm::length(frames[0].position - frames[0].target), 1e-4f);
    const glm::vec3 dir = glm::normalize(c.position - c.target);
    EXPECT_LT(glm::length(dir - orbitDirection({10.0f + 45.0f * float(i), 20.0f})), 1e-5f) << i;
    const Projected p = project(b, c, 1.0f);
    EXPECT_LE(std::max({-p.min.x, p.max.x, -p.min.y, p.max.y}), 0.9f + 1e-4f) << i;
    maxHalf = std::max({maxHalf, -p.min.x, p.max.x, -p.min.y, p.max.y});
  }
  EXPECT_NEAR(maxHalf, 0.9f, 1e-3f);  // the widest frame fits exactly
}

TEST(Framing, TurntableOfACameraTurnsItAboutTheVerticalAxisThroughThePivot) {
  Camera c;
  c.position = {1, 2, 5};
  c.target = {1, 0, 0};
  const std::vector<Camera> frames = turntable(c, {1, 0, 0}, 4);
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_LT(glm::length(frames[0].position - c.position), 1e-6f);
  EXPECT_LT(glm::length(frames[1].position - glm::vec3(6, 2, 0)), 1e-5f);  // +90 deg about +y
  EXPECT_LT(glm::length(frames[2].position - glm::vec3(1, 2, -5)), 1e-5f);
  for (const Camera& f : frames) EXPECT_LT(glm::length(f.target - c.target), 1e-5f);
}

TEST(Framing, ChangingTheProjectionKeepsTheTargetPlanesHeight) {
  Camera c;
  c.position = {0, 0, 4};
  c.target = {0, 0, 0};
  c.fovY = 90.0f;
  const Camera o = withProjection(c, Projection::Orthographic);
  EXPECT_EQ(o.projection, Projection::Orthographic);
  EXPECT_NEAR(o.height, 8.0f, 1e-5f);  // 2 * 4 * tan(45)
  EXPECT_NEAR(withProjection(o, Projection::Perspective).fovY, 90.0f, 1e-4f);
}

TEST(Framing, WorldBoundsTransformEveryPosition) {
  PreparedScene s;
  auto mesh = std::make_shared<geometry::Mesh>();
  mesh->positions = {{-1.0f, -1.0f, -1.0f}, {1.0f, 1.0f, 1.0f}};
  DrawItem a;
  a.mesh = mesh;
  a.worldFromObject = glm::mat4(1.0f);
  a.worldFromObject[3] = glm::vec4(10.0f, 0.0f, 0.0f, 1.0f);
  a.worldFromObject[0].x = 2.0f;  // x scaled by 2
  s.items.push_back(a);
  const geometry::Bounds b = worldBounds(s);
  EXPECT_LT(glm::length(b.min - glm::vec3(8.0f, -1.0f, -1.0f)), 1e-6f);
  EXPECT_LT(glm::length(b.max - glm::vec3(12.0f, 1.0f, 1.0f)), 1e-6f);
  EXPECT_TRUE(worldBounds(PreparedScene{}).empty());
}

// ---- choosing a camera -----------------------------------------------------------------

std::vector<FileCamera> twoCameras() {
  FileCamera a{"wide", 0, {}, 1.5f};
  a.camera.position = {0, 0, 10};
  FileCamera b{"top", 1, {}, std::nullopt};
  b.camera.position = {0, 10, 0};
  b.camera.up = {0, 0, -1};
  b.camera.projection = Projection::Orthographic;
  b.camera.height = 3.0f;
  return {a, b};
}

TEST(ResolveCameras, TheFirstFileCameraByDefaultItsAspectShapingTheImage) {
  const geometry::Bounds b = box({-1, -1, -1}, {1, 1, 1});
  ImageSize size;
  const std::vector<Camera> c = resolveCameras({}, b, twoCameras(), size);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].position, glm::vec3(0, 0, 10));
  EXPECT_EQ(size.width, 720);  // 480 * 1.5
  EXPECT_EQ(size.height, 480);
  ImageSize given{1000, 480, true, false};
  resolveCameras({}, b, twoCameras(), given);
  EXPECT_EQ(given.height, 667);  // a given width keeps the aspect: 1000 / 1.5
  ImageSize both{300, 300, true, true};
  resolveCameras({}, b, twoCameras(), both);
  EXPECT_EQ(both.width, 300);  // both given: the viewport's aspect (yfov kept)
}

TEST(ResolveCameras, ByNameOrIndexAutoAndOverrides) {
  const geometry::Bounds b = box({-1, -1, -1}, {1, 1, 1});
  ImageSize size;
  CameraRequest r;
  r.camera = "top";
  EXPECT_EQ(resolveCameras(r, b, twoCameras(), size)[0].projection, Projection::Orthographic);
  r.camera = "1";
  EXPECT_EQ(resolveCameras(r, b, twoCameras(), size)[0].position, glm::vec3(0, 10, 0));
  // The target moves along the view ray to the model's depth: the same view.
  EXPECT_LT(glm::length(resolveCameras(r, b, twoCameras(), size)[0].target - glm::vec3(0, 0, 0)), 1e-5f);
  r.camera = "auto";
  size = ImageSize{};
  const Camera a = resolveCameras(r, b, twoCameras(), size)[0];
  EXPECT_EQ(size.width, 640);  // automatic framing keeps the viewport
  EXPECT_LT(glm::length(glm::normalize(a.position - a.target) - orbitDirection(kDefaultOrbit)), 1e-5f);
  // --view implies automatic framing; position and target override.
  CameraRequest v;
  v.orbit = namedView("right");
  v.target = glm::vec3(0.5f, 0, 0);
  const Camera right = resolveCameras(v, b, twoCameras(), size)[0];
  EXPECT_EQ(right.target, glm::vec3(0.5f, 0, 0));
  EXPECT_GT(right.position.x, 1.0f);
  CameraRequest p;
  p.position = glm::vec3(0, 0, -7);
  const Camera behind = resolveCameras(p, b, {}, size)[0];
  EXPECT_EQ(behind.position, glm::vec3(0, 0, -7));
  EXPECT_LT(glm::length(behind.target), 1e-6f);  // the model's centre
  EXPECT_LT(behind.near, 6.0f);                  // the box stays between the planes
  EXPECT_GT(behind.far, 8.0f);
  // --fov, --projection, --turntable.
  CameraRequest t;
  t.fovY = 30.0f;
  t.turntable = 5;
  const std::vector<Camera> spin = resolveCameras(t, b, {}, size);
  ASSERT_EQ(spin.size(), 5u);
  EXPECT_EQ(spin[3].fovY, 30.0f);
  CameraRequest o;
  o.camera = "wide";
  o.projection = Projection::Orthographic;
  EXPECT_EQ(resolveCameras(o, b, twoCameras(), size)[0].projection, Projection::Orthographic);
}

TEST(ResolveCameras, BadRequestsAreUsageErrorsNamingTheFlag) {
  const geometry::Bounds b = box({-1, -1, -1}, {1, 1, 1});
  auto message = [&](const CameraRequest& r) -> std::string {
    ImageSize size;
    try {
      resolveCameras(r, b, twoCameras(), size);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Usage);
      return e.what();
    }
    return "";
  };
  CameraRequest unknown;
  unknown.camera = "7";
  EXPECT_EQ(message(unknown), "--camera: no camera '7' in the file (it has 0 'wide', 1 'top'; or auto)");
  CameraRequest both;
  both.camera = "wide";
  both.orbit = namedView("front");
  EXPECT_EQ(message(both), "--camera wide and --view/--orbit choose different cameras; give one of them");
  CameraRequest same;
  same.position = glm::vec3(1, 2, 3);
  same.target = glm::vec3(1, 2, 3);
  EXPECT_EQ(message(same), "--camera-position and --camera-target: the camera would stand on the point it looks at");
  CameraRequest fov;
  fov.camera = "top";
  fov.fovY = 40.0f;
  EXPECT_EQ(message(fov), "--fov: the camera is orthographic (it has a height, not a field of view)");
}

}  // namespace
}  // namespace shadelab::scene
