#include <shadelab/viewer/orbit_camera.h>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>

namespace shadelab::viewer {

namespace {

constexpr float kTwoPi = 6.28318530718f;

// The clip planes a sphere of `radius` around a target at `distance` needs.
float nearFor(float distance, float radius) { return std::max(1e-4f * radius, distance - 2.0f * radius) * 0.5f; }

}  // namespace

OrbitCamera::OrbitCamera(const scene::Camera& c)
    : m_projection(c.projection),
      m_target(c.target),
      m_fovY(c.fovY),
      m_orthoHeight(c.height),
      m_near(c.near),
      m_far(c.far) {
  const glm::vec3 offset = c.position - c.target;
  m_distance = glm::length(offset);
  if (m_distance <= 0.0f) {
    m_distance = 1.0f;
    return;
  }
  const glm::vec3 d = offset / m_distance;
  m_pitch = std::clamp(std::asin(std::clamp(d.y, -1.0f, 1.0f)), -kMaxPitch, kMaxPitch);
  m_yaw = std::atan2(d.x, d.z);
  m_minDistance = std::min(1e-3f * m_distance, m_near);
}

glm::vec3 OrbitCamera::eye() const {
  const float cp = std::cos(m_pitch);
  return m_target + m_distance * glm::vec3(cp * std::sin(m_yaw), std::sin(m_pitch), cp * std::cos(m_yaw));
}

void OrbitCamera::orbit(float dx, float dy, float viewportHeight) {
  if (viewportHeight <= 0.0f) return;
  m_yaw -= kTwoPi * dx / viewportHeight;
  m_yaw = std::remainder(m_yaw, kTwoPi);
  m_pitch = std::clamp(m_pitch + kTwoPi * dy / viewportHeight, -kMaxPitch, kMaxPitch);
}

void OrbitCamera::pan(float dx, float dy, float viewportHeight) {
  if (viewportHeight <= 0.0f) return;
  // World units per pixel at the target's depth: the visible height over the pixel height.
  const float visibleHeight = m_projection == scene::Projection::Orthographic
                                  ? m_orthoHeight
                                  : 2.0f * m_distance * std::tan(0.5f * glm::radians(m_fovY));
  const float perPixel = visibleHeight / viewportHeight;
  const glm::vec3 forward = glm::normalize(m_target - eye());
  const glm::vec3 right = glm::normalize(glm::cross(forward, glm::vec3(0.0f, 1.0f, 0.0f)));
  const glm::vec3 up = glm::cross(right, forward);
  m_target += perPixel * (-dx * right + dy * up);
}

void OrbitCamera::zoom(float steps) {
  const float factor = std::pow(kZoomPerStep, steps);
  m_distance = std::max(m_distance * factor, m_minDistance);
  m_orthoHeight = std::max(m_orthoHeight * factor, m_minDistance);
}

void OrbitCamera::frame(const geometry::Bounds& bounds, float aspect) {
  if (bounds.empty()) return;
  const float radius = std::max(0.5f * glm::length(bounds.extent()), 1e-4f);
  m_target = bounds.center();
  // The sphere fits when its radius subtends at most half the narrower field of view.
  const float halfY = 0.5f * glm::radians(m_fovY);
  const float halfX = std::atan(std::tan(halfY) * aspect);
  m_distance = radius / std::sin(std::min(halfX, halfY));
  m_orthoHeight = 2.0f * radius * std::max(1.0f, 1.0f / aspect);
  m_minDistance = 1e-3f * radius;
  m_sceneRadius = radius;
  m_near = nearFor(m_distance, radius);
  m_far = m_distance + 4.0f * radius;
}

void OrbitCamera::setProjection(scene::Projection projection) {
  if (projection == m_projection) return;
  const float t = std::tan(0.5f * glm::radians(m_fovY));
  if (projection == scene::Projection::Orthographic) m_orthoHeight = 2.0f * m_distance * t;
  else m_distance = std::max(0.5f * m_orthoHeight / t, m_minDistance);
  m_projection = projection;
}

scene::Camera OrbitCamera::camera() const {
  scene::Camera c;
  c.projection = m_projection;
  c.position = eye();
  c.target = m_target;
  c.up = glm::vec3(0.0f, 1.0f, 0.0f);
  c.fovY = m_fovY;
  c.height = m_orthoHeight;
  c.near = m_near;
  c.far = m_far;
  if (m_sceneRadius > 0.0f) {
    c.near = std::min(c.near, nearFor(m_distance, m_sceneRadius));
    c.far = std::max(c.far, m_distance + 4.0f * m_sceneRadius);
  }
  return c;
}

scene::Camera fitToAspect(scene::Camera camera, float framedAspect, float aspect) {
  if (!(aspect > 0.0f) || !(aspect < framedAspect)) return camera;
  const float widen = framedAspect / aspect;
  if (camera.projection == scene::Projection::Orthographic) {
    camera.height *= widen;
  } else {
    // tan(fovY / 2) * aspect is the horizontal half extent at unit distance.
    const float half = std::atan(std::tan(glm::radians(camera.fovY) * 0.5f) * widen);
    camera.fovY = std::min(glm::degrees(2.0f * half), 179.0f);
  }
  return camera;
}

}  // namespace shadelab::viewer
