#include <shadelab/viewer/orbit_camera.h>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>

namespace shadelab::viewer {
namespace {

constexpr float kPi = 3.14159265358979f;

scene::Camera frontCamera() {
  scene::Camera c;
  c.position = {0.0f, 0.0f, 5.0f};
  c.target = {0.0f, 0.0f, 0.0f};
  return c;
}

void expectNear(glm::vec3 a, glm::vec3 b, float tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(OrbitCamera, StartsAtTheSceneCamera) {
  scene::Camera c = frontCamera();
  c.position = {3.0f, 4.0f, 12.0f};
  c.target = {0.0f, 1.0f, 0.0f};
  const OrbitCamera o(c);
  expectNear(o.eye(), c.position, 1e-5f);
  EXPECT_NEAR(o.distance(), std::sqrt(9.0f + 9.0f + 144.0f), 1e-5f);
  EXPECT_NEAR(o.pitch(), std::asin(3.0f / o.distance()), 1e-6f);
  const scene::Camera back = o.camera();
  EXPECT_EQ(back.near, c.near);
  EXPECT_EQ(back.far, c.far);
  EXPECT_EQ(back.fovY, c.fovY);
}

TEST(OrbitCamera, DragOfAQuarterHeightTurnsAQuarterCircle) {
  OrbitCamera o(frontCamera());
  // 2*pi per viewport height: 100 px of 400 is pi/2; dragging right moves the eye to -x.
  o.orbit(100.0f, 0.0f, 400.0f);
  expectNear(o.eye(), {-5.0f, 0.0f, 0.0f}, 1e-4f);
  EXPECT_NEAR(glm::length(o.eye() - o.target()), 5.0f, 1e-5f);
  o.orbit(-100.0f, 0.0f, 400.0f);
  expectNear(o.eye(), {0.0f, 0.0f, 5.0f}, 1e-4f);
}

TEST(OrbitCamera, DragDownRaisesTheEyeAndPitchStopsShortOfThePole) {
  OrbitCamera o(frontCamera());
  o.orbit(0.0f, 50.0f, 400.0f);  // pi/4 up
  expectNear(o.eye(), {0.0f, 5.0f * std::sin(kPi / 4), 5.0f * std::cos(kPi / 4)}, 1e-4f);
  o.orbit(0.0f, 1000.0f, 400.0f);
  EXPECT_FLOAT_EQ(o.pitch(), OrbitCamera::kMaxPitch);
  const glm::vec3 view = glm::normalize(o.target() - o.eye());
  EXPECT_LT(std::abs(view.y), 1.0f - 1e-4f);  // never parallel to up: lookAt stays defined
}

TEST(OrbitCamera, PanKeepsThePointUnderTheCursor) {
  OrbitCamera o(frontCamera());  // fovY 45, distance 5: the view is 2*5*tan(22.5 deg) high
  const float visible = 2.0f * 5.0f * std::tan(glm::radians(22.5f));
  o.pan(100.0f, 0.0f, 400.0f);  // a quarter of the height to the right: the scene follows
  expectNear(o.target(), {-0.25f * visible, 0.0f, 0.0f}, 1e-5f);
  expectNear(o.eye() - o.target(), {0.0f, 0.0f, 5.0f}, 1e-4f);  // a pan does not turn
  o.pan(0.0f, -200.0f, 400.0f);                                 // up by half the height: the target moves down
  EXPECT_NEAR(o.target().y, -0.5f * visible, 1e-5f);
}

TEST(OrbitCamera, PanIsProportionalToDistance) {
  OrbitCamera nearCam(frontCamera());
  scene::Camera far = frontCamera();
  far.position.z = 20.0f;
  OrbitCamera farCam(far);
  nearCam.pan(10.0f, 0.0f, 400.0f);
  farCam.pan(10.0f, 0.0f, 400.0f);
  EXPECT_NEAR(farCam.target().x / nearCam.target().x, 4.0f, 1e-4f);
}

TEST(OrbitCamera, ZoomDolliesByAConstantFactorWithAMinimum) {
  OrbitCamera o(frontCamera());
  o.zoom(1.0f);
  EXPECT_NEAR(o.distance(), 5.0f * 0.95f, 1e-5f);
  o.zoom(-2.0f);
  EXPECT_NEAR(o.distance(), 5.0f / 0.95f, 1e-5f);
  expectNear(glm::normalize(o.eye() - o.target()), {0.0f, 0.0f, 1.0f}, 1e-6f);  // toward the target
  o.zoom(10000.0f);
  EXPECT_FLOAT_EQ(o.distance(), o.minDistance());
  EXPECT_GT(o.minDistance(), 0.0f);
}

TEST(OrbitCamera, FrameFitsTheBoundingSphere) {
  OrbitCamera o(frontCamera());
  geometry::Bounds b;
  b.extend({1.0f, 1.0f, 1.0f});
  b.extend({3.0f, 3.0f, 3.0f});  // centre (2,2,2), radius sqrt(3)
  o.frame(b, 2.0f);              // wide: the vertical field of view is the narrower one
  expectNear(o.target(), {2.0f, 2.0f, 2.0f}, 1e-6f);
  EXPECT_NEAR(o.distance(), std::sqrt(3.0f) / std::sin(glm::radians(22.5f)), 1e-4f);
  const scene::Camera c = o.camera();
  EXPECT_LT(c.near, o.distance() - std::sqrt(3.0f));
  EXPECT_GT(c.far, o.distance() + std::sqrt(3.0f));
  // Tall: the horizontal field of view is narrower, so the camera backs off further.
  OrbitCamera tall(frontCamera());
  tall.frame(b, 0.5f);
  EXPECT_NEAR(tall.distance(), std::sqrt(3.0f) / std::sin(std::atan(std::tan(glm::radians(22.5f)) * 0.5f)), 1e-4f);
  // Empty bounds change nothing.
  OrbitCamera same(frontCamera());
  same.frame(geometry::Bounds{}, 1.0f);
  expectNear(same.eye(), {0.0f, 0.0f, 5.0f}, 1e-6f);
}

TEST(OrbitCamera, ProjectionToggleKeepsTheApparentSize) {
  OrbitCamera o(frontCamera());
  o.setProjection(scene::Projection::Orthographic);
  EXPECT_NEAR(o.orthoHeight(), 2.0f * 5.0f * std::tan(glm::radians(22.5f)), 1e-5f);
  EXPECT_EQ(o.camera().projection, scene::Projection::Orthographic);
  o.zoom(1.0f);  // orthographic zoom scales the height
  EXPECT_NEAR(o.orthoHeight(), 0.95f * 2.0f * 5.0f * std::tan(glm::radians(22.5f)), 1e-5f);
  o.setProjection(scene::Projection::Perspective);
  EXPECT_NEAR(o.distance(), 5.0f * 0.95f, 1e-4f);
}

TEST(OrbitCamera, ClipPlanesWidenForTheSceneSphere) {
  scene::Camera c = frontCamera();
  c.far = 10.0f;
  OrbitCamera o(c);
  o.setSceneRadius(2.0f);
  EXPECT_FLOAT_EQ(o.camera().far, 5.0f + 4.0f * 2.0f);  // wider than the scene's 10
  EXPECT_FLOAT_EQ(o.camera().near, c.near);             // the scene's 0.1 is already near enough
  o.zoom(-20.0f);                                       // far away: the sphere must stay inside
  EXPECT_GT(o.camera().far, o.distance() + 2.0f);
}

// A viewport narrower than the framing keeps its horizontal extent: the half width at unit
// distance, tan(fovY / 2) * aspect, is the framing's; a wider one keeps the camera.
TEST(FitToAspect, ANarrowViewportKeepsTheFramedWidth) {
  scene::Camera c = frontCamera();
  c.fovY = 45.0f;
  const float framed = 4.0f / 3.0f, narrow = 426.0f / 720.0f;
  const scene::Camera fit = fitToAspect(c, framed, narrow);
  EXPECT_NEAR(std::tan(glm::radians(fit.fovY) / 2.0f) * narrow, std::tan(glm::radians(45.0f) / 2.0f) * framed, 1e-6f);
  EXPECT_GT(fit.fovY, 45.0f);
  EXPECT_EQ(fitToAspect(c, framed, 16.0f / 9.0f).fovY, 45.0f);
  EXPECT_EQ(fitToAspect(c, framed, framed).fovY, 45.0f);
  c.projection = scene::Projection::Orthographic;
  c.height = 3.0f;
  const scene::Camera ortho = fitToAspect(c, framed, narrow);
  EXPECT_NEAR(ortho.height * narrow, 3.0f * framed, 1e-5f);
  EXPECT_EQ(fitToAspect(c, framed, 2.0f).height, 3.0f);
  EXPECT_EQ(ortho.position, c.position);  // only the field of view changes
}

}  // namespace
}  // namespace shadelab::viewer
