#include <shadelab/lab/exact.h>

#include <shadelab/core/error.h>
// samplePattern(): the one table of MSAA positions, shared with the CPU backend.
#include <shadelab/render/sample_pattern.h>
#include <shadelab/render/shadow_ray.h>
#include <shadelab/shading/lighting.h>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>
#include <glm/trigonometric.hpp>

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

namespace shadelab::lab {

namespace {

using glm::dvec3;

enum class Shape { Sphere, Plane, Cube, Cylinder, Cone, Torus };

std::optional<Shape> shapeOf(const std::string& primitive) {
  if (primitive == "uv-sphere" || primitive == "icosphere") return Shape::Sphere;
  if (primitive == "plane") return Shape::Plane;
  if (primitive == "cube") return Shape::Cube;
  if (primitive == "cylinder") return Shape::Cylinder;
  if (primitive == "cone") return Shape::Cone;
  if (primitive == "torus") return Shape::Torus;
  return std::nullopt;
}

// An object-space hit: ray parameter, point, outward normal (any length) and tangent.
struct ObjectHit {
  double t = 0.0;
  dvec3 p{0.0};
  dvec3 n{0.0};
  dvec3 tangent{1.0, 0.0, 0.0};
};

// Around the +Y axis, along increasing u (geometry/primitives.h): (cos phi, 0, -sin phi)
// with phi = atan2(x, z); +X on the axis itself.
dvec3 aroundY(const dvec3& p) {
  const double r = std::sqrt(p.x * p.x + p.z * p.z);
  return r > 0.0 ? dvec3(p.z / r, 0.0, -p.x / r) : dvec3(1.0, 0.0, 0.0);
}

// Keeps the hit with the smallest t in (tMin, tMax).
struct Nearest {
  double tMin, tMax;
  std::optional<ObjectHit> best;
  void offer(const ObjectHit& h) {
    if (h.t > tMin && h.t < tMax && (!best || h.t < best->t)) best = h;
  }
};

// Real roots of a t^2 + b t + c = 0 (a != 0), stable form (Press et al., Numerical Recipes,
// section 5.6).
int solveQuadratic(double a, double b, double c, double& t0, double& t1) {
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0 || a == 0.0) return 0;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  t0 = q / a;
  t1 = q != 0.0 ? c / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  return 2;
}

void sphereHits(const scene::PrimitiveSpec& s, const dvec3& o, const dvec3& d, Nearest& out) {
  const double r = double(s.radius);
  double t0, t1;
  if (!solveQuadratic(glm::dot(d, d), 2.0 * glm::dot(o, d), glm::dot(o, o) - r * r, t0, t1)) return;
  for (double t : {t0, t1}) {
    const dvec3 p = o + t * d;
    out.offer({t, p, p, aroundY(p)});
  }
}

void planeHits(const scene::PrimitiveSpec& s, const dvec3& o, const dvec3& d, Nearest& out) {
  if (d.y == 0.0) return;
  const double t = -o.y / d.y, half = 0.5 * double(s.size);
  const dvec3 p = o + t * d;
  if (std::abs(p.x) <= half && std::abs(p.z) <= half) out.offer({t, dvec3(p.x, 0.0, p.z), {0.0, 1.0, 0.0}, {1.0, 0.0, 0.0}});
}

// Slabs (Kay & Kajiya 1986): the entry and exit faces of the box [-h, h]^3.
void cubeHits(const scene::PrimitiveSpec& s, const dvec3& o, const dvec3& d, Nearest& out) {
  const double h = 0.5 * double(s.size);
  double tNear = -std::numeric_limits<double>::infinity(), tFar = std::numeric_limits<double>::infinity();
  int axisNear = -1, axisFar = -1;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (std::abs(o[a]) > h) return;
      continue;
    }
    double ta = (-h - o[a]) / d[a], tb = (h - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    if (ta > tNear) { tNear = ta; axisNear = a; }
    if (tb < tFar) { tFar = tb; axisFar = a; }
  }
  if (tNear > tFar) return;
  const auto face = [&](double t, int axis) {
    const dvec3 p = o + t * d;
    dvec3 n(0.0);
    n[axis] = p[axis] > 0.0 ? 1.0 : -1.0;
    // Face tangents of geometry::cube: +X -Z, -X +Z, +Z +X, -Z -X, +-Y +X.
    dvec3 tangent(1.0, 0.0, 0.0);
    if (axis == 0) tangent = dvec3(0.0, 0.0, -n.x);
    if (axis == 2) tangent = dvec3(n.z, 0.0, 0.0);
    out.offer({t, p, n, tangent});
  };
  if (axisNear >= 0) face(tNear, axisNear);
  if (axisFar >= 0) face(tFar, axisFar);
}

// A disc cap at height y with normal +-Y.
void capHit(double y, double radius, double ny, const dvec3& o, const dvec3& d, Nearest& out) {
  if (d.y == 0.0) return;
  const double t = (y - o.y) / d.y;
  const dvec3 p = o + t * d;
  if (p.x * p.x + p.z * p.z <= radius * radius) out.offer({t, dvec3(p.x, y, p.z), {0.0, ny, 0.0}, {1.0, 0.0, 0.0}});
}

void cylinderHits(const scene::PrimitiveSpec& s, const dvec3& o, const dvec3& d, Nearest& out) {
  const double r = double(s.radius), h = 0.5 * double(s.height);
  double t0, t1;
  if (solveQuadratic(d.x * d.x + d.z * d.z, 2.0 * (o.x * d.x + o.z * d.z), o.x * o.x + o.z * o.z - r * r, t0, t1))
    for (double t : {t0, t1}) {
      const dvec3 p = o + t * d;
      if (std::abs(p.y) <= h) out.offer({t, p, {p.x, 0.0, p.z}, aroundY(p)});
    }
  capHit(h, r, 1.0, o, d, out);
  capHit(-h, r, -1.0, o, d, out);
}

// The side x^2 + z^2 = k^2 (h/2 - y)^2 with k = radius / height, for y in [-h/2, h/2]; its
// gradient (x, k^2 (h/2 - y), z) is the outward normal (h sin phi, r, h cos phi) scaled.
void coneHits(const scene::PrimitiveSpec& s, const dvec3& o, const dvec3& d, Nearest& out) {
  const double r = double(s.radius), hh = double(s.height), top = 0.5 * hh;
  const double k2 = (r / hh) * (r / hh);
  const double oy = top - o.y;  // apex height above the ray origin
  double t0, t1;
  if (solveQuadratic(d.x * d.x + d.z * d.z - k2 * d.y * d.y, 2.0 * (o.x * d.x + o.z * d.z + k2 * oy * d.y),
                     o.x * o.x + o.z * o.z - k2 * oy * oy, t0, t1))
    for (double t : {t0, t1}) {
      const dvec3 p = o + t * d;
      if (p.y >= -top && p.y <= top) out.offer({t, p, {p.x, k2 * (top - p.y), p.z}, aroundY(p)});
    }
  capHit(-top, r, -1.0, o, d, out);
}

// Sphere tracing (Hart 1996, "Sphere Tracing") on the torus's exact distance
// | (|p.xz| - R, p.y) | - r, stepping by its absolute value so that the march never crosses
// the surface from either side; the first crossing after tMin is the hit.
void torusHits(const scene::PrimitiveSpec& s, const dvec3& o, const dvec3& d, Nearest& out) {
  const double big = double(s.radius), small = double(s.minorRadius);
  const double len = glm::length(d);
  if (len == 0.0) return;
  const dvec3 u = d / len;
  const auto distance = [&](const dvec3& p) {
    const double q = std::sqrt(p.x * p.x + p.z * p.z) - big;
    return std::sqrt(q * q + p.y * p.y) - small;
  };
  // Start where the ray enters the bounding sphere (radius R + r), if later than tMin.
  const double bound = big + small;
  double b0, b1;
  if (!solveQuadratic(1.0, 2.0 * glm::dot(o, u), glm::dot(o, o) - bound * bound, b0, b1)) return;
  double s0 = std::max(out.tMin * len, b0), sEnd = std::min(out.tMax * len, b1);
  if (s0 >= sEnd) return;
  const double eps = 1e-9 * bound;
  double sCur = s0;
  for (int i = 0; i < 4096 && sCur < sEnd; ++i) {
    const dvec3 p = o + sCur * u;
    const double dist = std::abs(distance(p));
    if (dist < eps) {
      if (sCur / len <= out.tMin) {  // still on the surface we started from: step off it
        sCur += 16.0 * eps;
        continue;
      }
      const dvec3 axis = dvec3(p.x, 0.0, p.z);
      const double al = glm::length(axis);
      const dvec3 centre = al > 0.0 ? axis * (big / al) : dvec3(big, 0.0, 0.0);
      out.offer({sCur / len, p, p - centre, aroundY(p)});
      return;
    }
    sCur += dist;
  }
}

struct ItemGeometry {
  Shape shape = Shape::Sphere;
  const scene::PrimitiveSpec* spec = nullptr;
  glm::dmat4 objectFromWorld{1.0};
};

std::vector<ItemGeometry> itemGeometry(const scene::PreparedScene& scene) {
  checkExactSupported(scene);
  std::vector<ItemGeometry> g;
  for (const scene::DrawItem& item : scene.items) {
    ItemGeometry ig;
    ig.shape = *shapeOf(item.primitive->primitive);
    ig.spec = &*item.primitive;
    ig.objectFromWorld = glm::inverse(glm::dmat4(item.worldFromObject));
    g.push_back(ig);
  }
  return g;
}

std::optional<SurfaceHit> intersect(const scene::PreparedScene& scene, const std::vector<ItemGeometry>& items,
                                    const dvec3& origin, const dvec3& direction, double tMin, double tMax,
                                    bool cullBack) {
  std::optional<SurfaceHit> best;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const ItemGeometry& g = items[i];
    const dvec3 o(g.objectFromWorld * glm::dvec4(origin, 1.0));
    const dvec3 d(g.objectFromWorld * glm::dvec4(direction, 0.0));
    double lo = tMin;
    const double hi = best ? best->t : tMax;
    // At most a few surfaces per shape along a ray: retry past a culled hit.
    for (int attempt = 0; attempt < 4; ++attempt) {
      Nearest near{lo, hi, std::nullopt};
      switch (g.shape) {
        case Shape::Sphere: sphereHits(*g.spec, o, d, near); break;
        case Shape::Plane: planeHits(*g.spec, o, d, near); break;
        case Shape::Cube: cubeHits(*g.spec, o, d, near); break;
        case Shape::Cylinder: cylinderHits(*g.spec, o, d, near); break;
        case Shape::Cone: coneHits(*g.spec, o, d, near); break;
        case Shape::Torus: torusHits(*g.spec, o, d, near); break;
      }
      if (!near.best) break;
      const scene::DrawItem& item = scene.items[i];
      const glm::vec3 n = glm::normalize(item.normalFromObject * glm::vec3(near.best->n));
      const bool back = glm::dot(glm::dvec3(n), direction) > 0.0;
      if (cullBack && back && !item.material.doubleSided) {
        lo = near.best->t;
        continue;
      }
      // A double-sided material's back is lit with the frame reversed (scene/back_sides.h).
      const float side = back && item.material.doubleSided ? -1.0f : 1.0f;
      SurfaceHit h;
      h.t = near.best->t;
      h.item = int(i);
      h.position = glm::vec3(origin + h.t * direction);
      h.normal = side * n;
      h.tangent = side * glm::vec4(glm::normalize(glm::mat3(item.worldFromObject) * glm::vec3(near.best->tangent)), 1.0f);
      best = h;
      break;
    }
  }
  return best;
}

// The colour of a hit: shading::shadeAll (shaders/gl/lighting.glsl's shadeAll, the lighting
// sum of both backends) with exact shadow rays for lights that cast shadows, from where the
// CPU backend's start (render::shadowRayOrigin, `lift` the scene's shadowRayLift).
glm::vec3 shadeHit(const scene::PreparedScene& scene, const std::vector<ItemGeometry>& items,
                   const shading::MaterialShading& material, const SurfaceHit& hit, float lift) {
  std::vector<float> visibility(scene.shadingLights.size(), 1.0f);
  for (std::size_t i = 0; i < scene.shadingLights.size(); ++i) {
    const shading::PunctualLight& light = scene.shadingLights[i];
    if (light.type == shading::LIGHT_AMBIENT || !scene.lights[i].shadows) continue;
    const bool directional = light.type == shading::LIGHT_DIRECTIONAL;
    const dvec3 start(render::shadowRayOrigin(hit.position, hit.normal, lift));
    const dvec3 toLight = directional ? -dvec3(light.direction) : dvec3(light.position) - start;
    // Every surface blocks light, whichever way it faces.
    if (intersect(scene, items, start, toLight, 0.0, directional ? 1e30 : 1.0, false)) visibility[i] = 0.0f;
  }
  return shading::shadeAll(material, scene.shadingLights.data(), int(scene.shadingLights.size()),
                           {scene.eye, scene.towardCamera, scene.orthographic}, hit.position, hit.normal, hit.tangent,
                           visibility.data());
}

}  // namespace

void checkExactSupported(const scene::PreparedScene& scene) {
  for (const scene::DrawItem& item : scene.items) {
    if (!item.primitive)
      throw Error("exact shading: object '" + item.name +
                  "' is a mesh file; the ground truth needs an analytic primitive (uv-sphere, icosphere, plane, "
                  "cube, cylinder, cone or torus)");
    if (!shapeOf(item.primitive->primitive))
      throw Error("exact shading: object '" + item.name + "' is a " + item.primitive->primitive +
                  "; the ground truth needs an analytic primitive (uv-sphere, icosphere, plane, cube, cylinder, "
                  "cone or torus)");
  }
}

std::optional<SurfaceHit> intersectScene(const scene::PreparedScene& scene, glm::dvec3 origin, glm::dvec3 direction,
                                         double tMin, double tMax) {
  return intersect(scene, itemGeometry(scene), origin, direction, tMin, tMax,
                   scene.render.cull == scene::CullMode::Back);
}

ExactRender renderExactWithCoverage(const scene::PreparedScene& scene, int threads) {
  SHADELAB_ASSERT(threads >= 0, "lab::renderExact(): threads must be >= 0");
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ItemGeometry> items = itemGeometry(scene);
  const int w = scene.render.width, h = scene.render.height;
  const render::SamplePattern& pattern = render::samplePattern(scene.render.samples);
  const glm::dmat4 worldFromClip = glm::inverse(glm::dmat4(scene.clipFromWorld));
  std::vector<shading::MaterialShading> shadingOf;
  for (const scene::DrawItem& item : scene.items) shadingOf.push_back(item.material.shading());
  const float lift = render::shadowRayLift(scene);

  ExactRender out;
  out.result.image = Image(w, h);
  out.coverage.width = w;
  out.coverage.height = h;
  out.coverage.label.assign(std::size_t(w) * std::size_t(h), -1);
  out.coverage.mixed.assign(std::size_t(w) * std::size_t(h), 0);
  const glm::vec4 background(scene.render.background, 0.0f);
  const auto unproject = [&](double xn, double yn, double zn) {
    const glm::dvec4 q = worldFromClip * glm::dvec4(xn, yn, zn, 1.0);
    return dvec3(q) / q.w;
  };
  const bool cullBack = scene.render.cull == scene::CullMode::Back;
  std::vector<std::uint64_t> shaded(std::size_t(h), 0);  // per row, for the statistics
  const auto renderRow = [&](int row) {
    const double yBase = double(h - 1 - row);  // GL window row
    for (int x = 0; x < w; ++x) {
      glm::vec4 sum(0.0f);
      std::array<int, render::kMaxSamples> hitItem{};
      for (int s = 0; s < pattern.count; ++s) {
        const glm::vec2 sp = pattern.positions[std::size_t(s)];
        const double xn = 2.0 * (double(x) + double(sp.x)) / double(w) - 1.0;
        const double yn = 2.0 * (yBase + double(sp.y)) / double(h) - 1.0;
        const dvec3 nearPoint = unproject(xn, yn, -1.0);
        const dvec3 farPoint = unproject(xn, yn, 1.0);
        const std::optional<SurfaceHit> hit = intersect(scene, items, nearPoint, farPoint - nearPoint, 0.0, 1.0, cullBack);
        shaded[std::size_t(row)] += hit ? 1 : 0;
        hitItem[std::size_t(s)] = hit ? hit->item : -1;
        sum += hit ? glm::vec4(shadeHit(scene, items, shadingOf[std::size_t(hit->item)], *hit, lift), 1.0f) : background;
      }
      const std::size_t i = std::size_t(row) * std::size_t(w) + std::size_t(x);
      out.result.image.pixels()[i] = pattern.count == 1 ? sum : sum / float(pattern.count);
      // The label is the item most samples hit (ties: the earliest sample's).
      int bestCount = 0;
      bool mixed = false;
      for (int s = 0; s < pattern.count; ++s) {
        const int item = hitItem[std::size_t(s)];
        if (item != hitItem[0]) mixed = true;
        const int count = int(std::count(hitItem.begin(), hitItem.begin() + pattern.count, item));
        if (count > bestCount) {
          bestCount = count;
          out.coverage.label[i] = item;
        }
      }
      out.coverage.mixed[i] = mixed ? 1 : 0;
    }
  };
  const int workers = threads > 0 ? threads : tbb::info::default_concurrency();
  std::optional<tbb::global_control> allow;
  if (workers > tbb::info::default_concurrency())
    allow.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(workers));
  tbb::task_arena arena(workers);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 1), [&](const tbb::blocked_range<int>& r) {
      for (int row = r.begin(); row != r.end(); ++row) renderRow(row);
    });
  });
  for (std::uint64_t n : shaded) out.result.stats.fragmentInvocations += n;
  out.result.stats.frameMilliseconds =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

render::RenderResult renderExact(const scene::PreparedScene& scene, int threads) {
  return renderExactWithCoverage(scene, threads).result;
}

}  // namespace shadelab::lab

namespace shadelab::lab {

std::optional<SurfaceHit> primaryHit(const scene::PreparedScene& scene, double xWindow, double yWindow) {
  const glm::dmat4 worldFromClip = glm::inverse(glm::dmat4(scene.clipFromWorld));
  const double xn = 2.0 * xWindow / double(scene.render.width) - 1.0;
  const double yn = 2.0 * yWindow / double(scene.render.height) - 1.0;
  const glm::dvec4 n = worldFromClip * glm::dvec4(xn, yn, -1.0, 1.0), f = worldFromClip * glm::dvec4(xn, yn, 1.0, 1.0);
  const glm::dvec3 nearPoint = glm::dvec3(n) / n.w, farPoint = glm::dvec3(f) / f.w;
  return intersectScene(scene, nearPoint, farPoint - nearPoint, 0.0, 1.0);
}

}  // namespace shadelab::lab
