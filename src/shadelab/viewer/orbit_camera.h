// The viewer's camera: an orbit around a target point, with the feel of three.js's
// OrbitControls (examples/jsm/controls/OrbitControls.js) and Blender's viewport: a drag of
// the whole viewport height turns the camera by 2*pi, the wheel dollies toward the target by
// a constant factor per step, a pan moves the target in the view plane so that the point
// under the cursor follows it. Undamped: every input moves the camera at once, so that a
// drag of N pixels always gives the same view (the tests rely on it).
//
// World up is +y (docs/ARCHITECTURE.md). Yaw is the azimuth about +y measured from +z toward
// +x, pitch the elevation above the xz plane, both radians: the eye sits at
// target + distance * (cos(pitch) sin(yaw), sin(pitch), cos(pitch) cos(yaw)).
#pragma once

#include <shadelab/geometry/mesh.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene.h>

namespace shadelab::viewer {

class OrbitCamera {
 public:
  // Pitch stays inside +-kMaxPitch so that the view direction never becomes parallel to up.
  static constexpr float kMaxPitch = 1.5533430f;  // 89 degrees
  // The wheel's dolly factor per step (OrbitControls' 0.95 ^ zoomSpeed with zoomSpeed 1).
  static constexpr float kZoomPerStep = 0.95f;

  OrbitCamera() = default;
  // Takes the scene camera's eye, target, field of view, orthographic height and clip planes.
  // Its up vector is replaced by +y (an orbit needs a fixed up).
  explicit OrbitCamera(const scene::Camera& camera);

  // Turns the eye about the target by a drag of (dx, dy) pixels in a viewport `height`
  // pixels high: right moves the eye to the left (the scene turns with the cursor), down
  // raises it.
  void orbit(float dx, float dy, float viewportHeight);
  // Moves target and eye in the view plane by (dx, dy) pixels (y down), scaled so that a
  // point at the target's depth stays under the cursor.
  void pan(float dx, float dy, float viewportHeight);
  // Dollies toward the target by kZoomPerStep^steps (positive steps: closer), never nearer
  // than minDistance(); orthographic views scale their height by the same factor.
  void zoom(float steps);
  // Frames the sphere around `bounds` for a viewport of aspect width / height: target at
  // its centre, the whole sphere inside the smaller field of view; clip planes and the
  // minimum distance follow the sphere's radius. Empty bounds leave the camera unchanged.
  void frame(const geometry::Bounds& bounds, float aspect);
  // The radius of the scene's bounding sphere, which camera() keeps between the clip planes
  // (frame() sets it too).
  void setSceneRadius(float radius) { m_sceneRadius = radius; }
  // Perspective <-> orthographic, keeping the apparent size of objects at the target.
  void setProjection(scene::Projection projection);

  scene::Projection projection() const { return m_projection; }
  glm::vec3 target() const { return m_target; }
  glm::vec3 eye() const;
  float distance() const { return m_distance; }
  float yaw() const { return m_yaw; }
  float pitch() const { return m_pitch; }
  float orthoHeight() const { return m_orthoHeight; }
  float minDistance() const { return m_minDistance; }

  // The scene camera for this view. near/far are the scene's, widened when needed so that a
  // sphere of radius sceneRadius() around the target stays between them.
  scene::Camera camera() const;

 private:
  scene::Projection m_projection = scene::Projection::Perspective;
  glm::vec3 m_target{0.0f};
  float m_distance = 5.0f;
  float m_yaw = 0.0f;
  float m_pitch = 0.0f;
  float m_fovY = 45.0f;  // degrees, as in scene::Camera
  float m_orthoHeight = 4.0f;
  float m_near = 0.1f;
  float m_far = 100.0f;
  float m_minDistance = 1e-3f;
  float m_sceneRadius = 0.0f;
};

// The camera for a viewport of `aspect` (width / height) whose view was framed for
// `framedAspect` (the scene's render width / height): a narrower viewport widens the vertical
// field of view (orthographic: the height) so that the horizontal one stays and nothing the
// framing showed at the sides is cut off (the split view's tall columns); a viewport at
// least as wide keeps the camera as it is.
scene::Camera fitToAspect(scene::Camera camera, float framedAspect, float aspect);

}  // namespace shadelab::viewer
