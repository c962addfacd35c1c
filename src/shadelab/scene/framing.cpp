#include <shadelab/scene/framing.h>

#include <shadelab/core/error.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace shadelab::scene {

namespace {

struct Box {
  glm::vec3 center{0.0f};
  float diagonal = std::sqrt(3.0f);
  std::array<glm::vec3, 8> corners;
};

// Empty, zero-size or non-finite bounds count as a unit cube at their centre (or the origin).
Box boxOf(const geometry::Bounds& bounds) {
  geometry::Bounds b = bounds;
  glm::vec3 c(0.0f);
  if (!b.empty() && std::isfinite(b.center().x) && std::isfinite(b.center().y) && std::isfinite(b.center().z))
    c = b.center();
  const float diagonal = b.empty() ? 0.0f : glm::length(b.extent());
  if (!(diagonal > 0.0f) || !std::isfinite(diagonal)) {
    b.min = c - glm::vec3(0.5f);
    b.max = c + glm::vec3(0.5f);
  }
  Box box;
  box.center = c;
  box.diagonal = glm::length(b.extent());
  for (int i = 0; i < 8; ++i)
    box.corners[std::size_t(i)] =
        glm::vec3((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y, (i & 4) ? b.max.z : b.min.z);
  return box;
}

// The camera's frame: `back` from the target toward the camera, `right`, `up`.
struct Basis {
  glm::vec3 back, right, up;
};

Basis basisOf(Orbit orbit) {
  Basis f;
  f.back = orbitDirection(orbit);
  f.right = glm::normalize(glm::cross(orbitUp(orbit), f.back));
  f.up = glm::cross(f.back, f.right);
  return f;
}

// Near and far planes enclosing the corners seen from `position` along -back, with margins.
void enclose(Camera& c, const Box& box, glm::vec3 back) {
  float nearest = std::numeric_limits<float>::max(), farthest = 0.0f;
  for (const glm::vec3& p : box.corners) {
    const float depth = glm::dot(c.position - p, back);
    nearest = std::min(nearest, depth);
    farthest = std::max(farthest, depth);
  }
  c.far = std::max(farthest, 0.0f) + 0.5f * box.diagonal;
  c.near = std::max(0.5f * nearest, c.far * 1e-4f);
}

// Perspective: the smallest distance d from `target` along back at which every corner lies
// within `fill` of the image: |x| <= fill tan(half x fov) (d - z), likewise for y.
float fitDistance(const Box& box, const Basis& f, glm::vec3 target, float tanX, float tanY, float fill) {
  float d = 0.0f, zMax = -std::numeric_limits<float>::max();
  for (const glm::vec3& p : box.corners) {
    const glm::vec3 r = p - target;
    const float z = glm::dot(r, f.back);
    zMax = std::max(zMax, z);
    d = std::max(
        {d, z + std::abs(glm::dot(r, f.right)) / (fill * tanX), z + std::abs(glm::dot(r, f.up)) / (fill * tanY)});
  }
  // Never inside the box: the nearest corner at least 5% of the diagonal in front.
  return std::max(d, zMax + 0.05f * box.diagonal);
}

// Orthographic: the height at which every corner lies within `fill` of the image around
// `target`.
float fitHeight(const Box& box, const Basis& f, glm::vec3 target, float aspect, float fill) {
  float half = 0.0f;
  for (const glm::vec3& p : box.corners) {
    const glm::vec3 r = p - target;
    half = std::max({half, std::abs(glm::dot(r, f.up)) / fill, std::abs(glm::dot(r, f.right)) / (fill * aspect)});
  }
  return 2.0f * half;
}

// The camera at distance d from the target along back (orthographic: outside the box).
Camera place(const Box& box, const Basis& f, glm::vec3 target, float distance, const Framing& framing) {
  Camera c;
  c.projection = framing.projection;
  c.fovY = framing.fovY;
  c.target = target;
  c.position = target + f.back * distance;
  c.up = f.up;
  enclose(c, box, f.back);
  return c;
}

}  // namespace

std::optional<Orbit> namedView(std::string_view name) {
  if (name == "front") return Orbit{0.0f, 0.0f};
  if (name == "back") return Orbit{180.0f, 0.0f};
  if (name == "right") return Orbit{90.0f, 0.0f};
  if (name == "left") return Orbit{-90.0f, 0.0f};
  if (name == "top") return Orbit{0.0f, 90.0f};
  if (name == "bottom") return Orbit{0.0f, -90.0f};
  if (name == "iso") return Orbit{45.0f, float(glm::degrees(std::atan(1.0 / std::sqrt(2.0))))};
  return std::nullopt;
}

std::vector<std::string_view> namedViewNames() { return {"front", "back", "left", "right", "top", "bottom", "iso"}; }

glm::vec3 orbitDirection(Orbit o) {
  const double az = glm::radians(double(o.azimuth)), el = glm::radians(double(o.elevation));
  return glm::vec3(glm::dvec3(std::sin(az) * std::cos(el), std::sin(el), std::cos(az) * std::cos(el)));
}

glm::vec3 orbitUp(Orbit o) {
  const double az = glm::radians(double(o.azimuth)), el = glm::radians(double(o.elevation));
  return glm::vec3(glm::dvec3(-std::sin(az) * std::sin(el), std::cos(el), -std::cos(az) * std::sin(el)));
}

Camera frameBounds(const geometry::Bounds& bounds, Orbit orbit, const Framing& framing) {
  const Box box = boxOf(bounds);
  const Basis f = basisOf(orbit);
  glm::vec3 target = box.center;
  if (framing.projection == Projection::Orthographic) {
    // Centre the projected box exactly, then fit its larger relative extent.
    float xMin = std::numeric_limits<float>::max(), xMax = -xMin, yMin = xMin, yMax = -xMin, zMax = -xMin;
    for (const glm::vec3& p : box.corners) {
      const glm::vec3 r = p - target;
      xMin = std::min(xMin, glm::dot(r, f.right));
      xMax = std::max(xMax, glm::dot(r, f.right));
      yMin = std::min(yMin, glm::dot(r, f.up));
      yMax = std::max(yMax, glm::dot(r, f.up));
      zMax = std::max(zMax, glm::dot(r, f.back));
    }
    target += f.right * (0.5f * (xMin + xMax)) + f.up * (0.5f * (yMin + yMax));
    Camera c = place(box, f, target, zMax + box.diagonal, framing);
    c.height = fitHeight(box, f, target, framing.aspect, framing.fill);
    return c;
  }
  // Perspective. With the camera at distance d along back from the target, moved sideways
  // by (sx, sy) from the box's centre, corner k (x, y, z in the camera's frame about the
  // centre; depth w = d - z) is in view when |x - sx| <= fill tan(half x fov) w (likewise y).
  // Per axis that is feasible from d >= (max(x + f z) - min(x - f z)) / (2 f), f = fill tan;
  // at the larger of the two bounds the limiting axis has exactly one shift, which puts its
  // extreme corners at -fill and +fill. The other axis's shift centres its projection:
  // max (y - s)/w + min (y - s)/w = 0, decreasing in s, found by bisection.
  const double tanY = std::tan(0.5 * glm::radians(double(framing.fovY)));
  const double tanX = tanY * double(framing.aspect);
  struct Corner {
    double x, y, z;
  };
  std::array<Corner, 8> k;
  double zMax = -std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < 8; ++i) {
    const glm::vec3 r = box.corners[i] - box.center;
    k[i] = {glm::dot(r, f.right), glm::dot(r, f.up), glm::dot(r, f.back)};
    zMax = std::max(zMax, k[i].z);
  }
  auto bound = [&](double Corner::*axis, double tan) {
    const double fv = double(framing.fill) * tan;
    double hi = -std::numeric_limits<double>::max(), lo = std::numeric_limits<double>::max();
    for (const Corner& c : k) {
      hi = std::max(hi, c.*axis + fv * c.z);
      lo = std::min(lo, c.*axis - fv * c.z);
    }
    return (hi - lo) / (2.0 * fv);
  };
  // Never inside the box: the nearest corner at least 5% of the diagonal in front.
  const double d = std::max({bound(&Corner::x, tanX), bound(&Corner::y, tanY), zMax + 0.05 * double(box.diagonal)});
  auto centre = [&](double Corner::*axis) {
    double lo = std::numeric_limits<double>::max(), hi = -lo;
    for (const Corner& c : k) {
      lo = std::min(lo, c.*axis);
      hi = std::max(hi, c.*axis);
    }
    for (int i = 0; i < 100 && hi - lo > 1e-12 * (std::abs(hi) + std::abs(lo) + 1e-30); ++i) {
      const double s = 0.5 * (lo + hi);
      double most = -std::numeric_limits<double>::max(), least = -most;
      for (const Corner& c : k) {
        const double v = (c.*axis - s) / (d - c.z);
        most = std::max(most, v);
        least = std::min(least, v);
      }
      (most + least > 0.0 ? lo : hi) = s;
    }
    return 0.5 * (lo + hi);
  };
  target += f.right * float(centre(&Corner::x)) + f.up * float(centre(&Corner::y));
  return place(box, f, target, float(d), framing);
}

std::vector<Camera> frameTurntable(const geometry::Bounds& bounds, Orbit start, int frames, const Framing& framing) {
  const Box box = boxOf(bounds);
  const float tanY = std::tan(0.5f * glm::radians(framing.fovY));
  std::vector<Basis> bases;
  float distance = 0.0f, height = 0.0f;
  for (int i = 0; i < frames; ++i) {
    const Basis f = basisOf(Orbit{start.azimuth + 360.0f * float(i) / float(frames), start.elevation});
    bases.push_back(f);
    distance = std::max(distance, fitDistance(box, f, box.center, tanY * framing.aspect, tanY, framing.fill));
    height = std::max(height, fitHeight(box, f, box.center, framing.aspect, framing.fill));
  }
  // Orthographic: outside the box (every corner is within half the diagonal of the centre).
  if (framing.projection == Projection::Orthographic) distance = 1.5f * box.diagonal;
  std::vector<Camera> out;
  for (const Basis& f : bases) {
    Camera c = place(box, f, box.center, distance, framing);
    c.height = height;
    out.push_back(c);
  }
  return out;
}

std::vector<Camera> turntable(const Camera& camera, glm::vec3 pivot, int frames) {
  std::vector<Camera> out;
  for (int i = 0; i < frames; ++i) {
    const glm::mat4 r =
        glm::rotate(glm::mat4(1.0f), glm::radians(360.0f * float(i) / float(frames)), glm::vec3(0, 1, 0));
    Camera c = camera;
    c.position = pivot + glm::vec3(r * glm::vec4(camera.position - pivot, 0.0f));
    c.target = pivot + glm::vec3(r * glm::vec4(camera.target - pivot, 0.0f));
    c.up = glm::vec3(r * glm::vec4(camera.up, 0.0f));
    out.push_back(c);
  }
  return out;
}

Camera withProjection(const Camera& camera, Projection projection) {
  Camera c = camera;
  if (projection == camera.projection) return c;
  const float distance = glm::length(camera.target - camera.position);
  c.projection = projection;
  if (projection == Projection::Orthographic) c.height = 2.0f * distance * std::tan(0.5f * glm::radians(camera.fovY));
  else c.fovY = glm::degrees(2.0f * std::atan(0.5f * camera.height / distance));
  return c;
}

geometry::Bounds worldBounds(const PreparedScene& prepared) {
  geometry::Bounds b;
  for (const DrawItem& item : prepared.items)
    for (const glm::vec3& p : item.mesh->positions) b.extend(glm::vec3(item.worldFromObject * glm::vec4(p, 1.0f)));
  return b;
}

std::vector<Camera> resolveCameras(const CameraRequest& request, const geometry::Bounds& bounds,
                                   const std::vector<FileCamera>& fileCameras, ImageSize& size) {
  // The file camera asked for, if any.
  const FileCamera* chosen = nullptr;
  if (!request.camera.empty() && request.camera != "auto") {
    for (const FileCamera& c : fileCameras)
      if (c.name == request.camera) chosen = &c;
    if (!chosen && request.camera.find_first_not_of("0123456789") == std::string::npos && request.camera.size() < 10) {
      const int index = std::stoi(request.camera);
      for (const FileCamera& c : fileCameras)
        if (c.index == index && !chosen) chosen = &c;
    }
    if (!chosen) {
      std::string list;
      for (const FileCamera& c : fileCameras)
        list += (list.empty() ? "" : ", ") + std::to_string(c.index) + " '" + c.name + "'";
      throw Error("--camera: no camera '" + request.camera + "' in the file (" +
                      (list.empty() ? std::string("it has none") : "it has " + list) + "; or auto)",
                  ErrorKind::Usage);
    }
    if (request.orbit)
      throw Error("--camera " + request.camera + " and --view/--orbit choose different cameras; give one of them",
                  ErrorKind::Usage);
  } else if (request.camera.empty() && !request.orbit && !fileCameras.empty()) {
    chosen = &fileCameras.front();
  }

  Camera base;
  const bool automatic = chosen == nullptr;
  Framing framing;
  framing.projection = request.projection.value_or(chosen ? chosen->camera.projection : Projection::Perspective);
  if (chosen) {
    base = chosen->camera;
    // The same view with its target on the view ray at the depth of the model's centre, so
    // that a change of projection, position or a turntable keeps the model in view.
    const glm::vec3 forward = glm::normalize(base.target - base.position);
    const float depth = glm::dot(boxOf(bounds).center - base.position, forward);
    if (depth > 0.0f && std::isfinite(depth)) base.target = base.position + forward * depth;
    base = withProjection(base, framing.projection);
    if (chosen->aspectRatio && !(size.widthGiven && size.heightGiven)) {
      const float a = *chosen->aspectRatio;
      if (size.widthGiven) size.height = std::clamp(int(std::lround(float(size.width) / a)), 1, 16384);
      else size.width = std::clamp(int(std::lround(float(size.height) * a)), 1, 16384);
    }
  }
  if (request.fovY) {
    if (framing.projection == Projection::Orthographic)
      throw Error("--fov: the camera is orthographic (it has a height, not a field of view)", ErrorKind::Usage);
    framing.fovY = *request.fovY;
    base.fovY = *request.fovY;
  }
  framing.aspect = float(size.width) / float(size.height);
  const Orbit orbit = request.orbit.value_or(kDefaultOrbit);
  const bool placed = request.position || request.target;
  if (automatic) base = frameBounds(bounds, orbit, framing);
  if (request.position) base.position = *request.position;
  if (request.target) base.target = *request.target;
  else if (request.position && automatic) base.target = boxOf(bounds).center;
  if (placed) {
    if (glm::length(base.target - base.position) <= 0.0f)
      throw Error("--camera-position and --camera-target: the camera would stand on the point it looks at",
                  ErrorKind::Usage);
    const glm::vec3 forward = glm::normalize(base.target - base.position);
    if (std::abs(glm::dot(forward, glm::normalize(base.up))) > 0.9999f)
      base.up = std::abs(forward.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, -1);
    if (automatic || request.position) {
      // The box must still lie between the clip planes from the new place.
      const Box box = boxOf(bounds);
      enclose(base, box, -forward);
      if (!(base.far > base.near)) base.far = base.near * 2.0f;
    }
  }
  if (request.turntable <= 1) return {base};
  if (automatic && !placed) return frameTurntable(bounds, orbit, request.turntable, framing);
  return turntable(base, boxOf(bounds).center, request.turntable);
}

}  // namespace shadelab::scene
