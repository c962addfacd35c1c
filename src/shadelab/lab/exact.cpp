#include <shadelab/lab/exact.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/lab/low_discrepancy.h>
// samplePattern(): the one table of MSAA positions, shared with the CPU backend.
#include <shadelab/render/sample_pattern.h>
#include <shadelab/render/shadow_ray.h>
#include <shadelab/shading/energy.h>
#include <shadelab/shading/environment.h>
#include <shadelab/shading/frame.h>
#include <shadelab/shading/lighting.h>
#include <shadelab/shading/sampling.h>
#include <shadelab/shading/shading.h>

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
  if (std::abs(p.x) <= half && std::abs(p.z) <= half)
    out.offer({t, dvec3(p.x, 0.0, p.z), {0.0, 1.0, 0.0}, {1.0, 0.0, 0.0}});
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
    if (ta > tNear) {
      tNear = ta;
      axisNear = a;
    }
    if (tb < tFar) {
      tFar = tb;
      axisFar = a;
    }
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
      h.tangent =
          side * glm::vec4(glm::normalize(glm::mat3(item.worldFromObject) * glm::vec3(near.best->tangent)), 1.0f);
      best = h;
      break;
    }
  }
  return best;
}

// The colour of a hit: shading::shadeAll (shaders/gl/lighting.glsl's shadeAll, the lighting
// sum of both backends) with exact shadow rays for lights that cast shadows, from where the
// CPU backend's start (render::shadowRayOrigin, `lift` the scene's shadowRayLift). Without
// the light that the Monte Carlo part integrates (ImageBasedLight below): the environment,
// and the ambient light of the physically based models.
glm::vec3 shadeHit(const scene::PreparedScene& scene, const std::vector<ItemGeometry>& items,
                   const shading::MaterialShading& material, const SurfaceHit& hit, float lift) {
  std::vector<shading::PunctualLight> lights;
  std::vector<float> visibility;
  for (std::size_t i = 0; i < scene.shadingLights.size(); ++i) {
    const shading::PunctualLight& light = scene.shadingLights[i];
    if (light.type == shading::LIGHT_ENVIRONMENT) continue;
    if (light.type == shading::LIGHT_AMBIENT && shading::isPhysicallyBased(material.surface.model)) continue;
    lights.push_back(light);
    visibility.push_back(1.0f);
    if (light.type == shading::LIGHT_AMBIENT || !scene.lights[i].shadows) continue;
    const bool directional = light.type == shading::LIGHT_DIRECTIONAL;
    const dvec3 start(render::shadowRayOrigin(hit.position, hit.normal, lift));
    const dvec3 toLight = directional ? -dvec3(light.direction) : dvec3(light.position) - start;
    // Every surface blocks light, whichever way it faces.
    if (intersect(scene, items, start, toLight, 0.0, directional ? 1e30 : 1.0, false)) visibility.back() = 0.0f;
  }
  return shading::shadeAll(material, lights.data(), int(lights.size()),
                           {scene.eye, scene.towardCamera, scene.orthographic}, hit.position, hit.normal, hit.tangent,
                           visibility.data());
}

// ---- Image-based light by Monte Carlo ---------------------------------------------------

// What is integrated: the environment light (map, distribution, occlusion) and the ambient
// lights' radiance, a uniform environment for the physically based models.
struct ImageBasedLight {
  bool environment = false;
  shading::EnvironmentLight light{};
  mutable shading::EnvironmentSampler sampler{};  // its lookups are non-const; they change nothing
  const environment::EnvironmentDistribution* distribution = nullptr;
  bool sampleMap = false;  // false for a map that is nowhere brighter than its mean
  bool occluded = false;
  glm::vec3 ambient{0.0f};

  glm::vec3 radiance(glm::vec3 l) const { return sampler.environmentSource(light, l) * light.radiance; }
  glm::vec3 toWorld(glm::vec3 d) const {  // Ry(rotation) d, the inverse of environmentLocal
    return {light.cosRotation * d.x + light.sinRotation * d.z, d.y, -light.sinRotation * d.x + light.cosRotation * d.z};
  }
};

ImageBasedLight imageBasedLight(const scene::PreparedScene& scene) {
  ImageBasedLight ibl;
  for (const shading::PunctualLight& l : scene.shadingLights)
    if (l.type == shading::LIGHT_AMBIENT) ibl.ambient += l.radiance;
  if (scene.environment) {
    ibl.environment = true;
    ibl.light = scene.environmentLighting;
    ibl.sampler = scene.environment->sampler();
    ibl.distribution = &scene.environment->distribution();
    ibl.sampleMap = !ibl.distribution->empty();
    ibl.occluded = scene.lights.at(std::size_t(scene.environmentLight)).shadows.has_value();
  }
  return ibl;
}

float maxComponent(glm::vec3 c) { return std::max(c.x, std::max(c.y, c.z)); }

// One hit's BRDF sampling: the frame, the view in it, the lobe widths and the probability of
// drawing from the GGX lobe rather than the cosine.
struct HitSampling {
  shading::SurfaceMaterial m{};
  shading::ShadingFrame f{};
  glm::vec3 p{0.0f};       // the hit
  glm::vec3 v{0.0f};       // world
  glm::vec3 vLocal{0.0f};  // in (t, b, n)
  float scale = 1.0f;      // 1 / pi for the Phong family (docs/environment.md)
  float pSpecular = 0.0f;
  float alphaT = 1.0f, alphaB = 1.0f;
  bool physicallyBased = false;

  glm::vec3 toLocal(glm::vec3 w) const { return {glm::dot(w, f.t), glm::dot(w, f.b), glm::dot(w, f.n)}; }
  glm::vec3 toWorld(glm::vec3 w) const { return f.t * w.x + f.b * w.y + f.n * w.z; }
  glm::vec3 reflectance(glm::vec3 l) const { return shading::evalReflection(m, f.n, f.t, f.b, l, v) * scale; }

  // The mixture's density at a direction of the local frame.
  float pdf(glm::vec3 l) const {
    if (l.z <= 0.0f) return 0.0f;
    float specular = 0.0f;
    if (pSpecular > 0.0f) {
      const glm::vec3 h = glm::normalize(l + vLocal);
      if (h.z > 0.0f && glm::dot(vLocal, h) > 0.0f) {
        const float D = shading::D_GGX_Anisotropic(h.z, h.x, h.y, alphaT, alphaB);
        const float G1 = 1.0f / (1.0f + shading::lambdaGgx(vLocal, alphaT, alphaB));
        specular = G1 * D / (4.0f * vLocal.z);
      }
    }
    return pSpecular * specular + (1.0f - pSpecular) * l.z * (1.0f / shading::SL_PI);
  }
};

HitSampling hitSampling(const scene::PreparedScene& scene, const shading::MaterialShading& sh, const SurfaceHit& hit) {
  HitSampling hs;
  hs.f = shading::makeShadingFrame(hit.normal, glm::vec3(hit.tangent), hit.tangent.w, sh.cosRotation, sh.sinRotation);
  hs.v = shading::viewVector(hit.position, scene.eye, scene.towardCamera, scene.orthographic);
  hs.p = hit.position;
  hs.m = sh.surface;
  hs.m.energyCompensation =
      sh.energyCompensation ? shading::ggxEnergyCompensation(glm::dot(hit.normal, hs.v), hs.m.roughness) : 0.0f;
  hs.physicallyBased = shading::isPhysicallyBased(hs.m.model);
  hs.scale = hs.physicallyBased ? 1.0f : 1.0f / shading::SL_PI;
  hs.vLocal = hs.toLocal(hs.v);
  // The GGX lobe: the model's own for cook-torrance, ward's slopes and ashikhmin-shirley's
  // exponents, the environment lobes' equivalent width for the rest.
  const shading::EnvironmentLobes lobes = shading::environmentLobes(hs.m, hs.f.n, hs.f.t, hs.f.b, hs.v);
  const shading::SurfaceMaterial& m = hs.m;
  float at = std::max(lobes.roughness * lobes.roughness, 1e-4f), ab = at;
  if (m.model == shading::MODEL_COOK_TORRANCE) {
    const float alpha = shading::ggxAlpha(m.roughness), s = m.anisotropy * m.anisotropy;
    at = m.anisotropy > 0.0f ? glm::mix(alpha, 1.0f, s) : alpha;
    ab = m.anisotropy < 0.0f ? glm::mix(alpha, 1.0f, s) : alpha;
  } else if (m.model == shading::MODEL_WARD) {
    at = std::max(m.alphaX, 1e-4f);
    ab = std::max(m.alphaY, 1e-4f);
  } else if (m.model == shading::MODEL_ASHIKHMIN_SHIRLEY) {
    at = shading::alphaOfBlinnExponent(m.alphaX);
    ab = shading::alphaOfBlinnExponent(m.alphaY);
  }
  hs.alphaT = at;
  hs.alphaB = ab;
  const float specular = luminance(lobes.specular), diffuse = luminance(lobes.diffuse);
  if (hs.vLocal.z > 0.0f && specular > 0.0f)
    hs.pSpecular = diffuse > 0.0f ? std::clamp(specular / (specular + diffuse), 0.05f, 0.95f) : 1.0f;
  return hs;
}

// Whether the ray from the hit toward l reaches the environment.
bool unoccluded(const scene::PreparedScene& scene, const std::vector<ItemGeometry>& items, const HitSampling& hs,
                glm::vec3 l) {
  const dvec3 p(hs.p);
  const dvec3 start = p + dvec3(hs.f.n) * 1e-5 * std::max(1.0, glm::length(p));
  return !intersect(scene, items, start, dvec3(l), 0.0, 1e30, false);
}

// One sample of the integral, the points of index k.
glm::vec3 imageBasedSample(const scene::PreparedScene& scene, const std::vector<ItemGeometry>& items,
                           const ImageBasedLight& ibl, const HitSampling& hs, const OwenSobol& points,
                           std::uint32_t k) {
  glm::vec3 c(0.0f);
  const bool ambient = hs.physicallyBased && maxComponent(ibl.ambient) > 0.0f;
  if (ambient || ibl.environment) {
    // From the BRDF: the GGX lobe's visible normals or the cosine.
    const glm::vec2 u = points.point(k, 0);
    const float choice = points.point(k, 2).x;
    glm::vec3 l;
    if (choice < hs.pSpecular) {
      const glm::vec3 h = shading::sampleGgxVisibleNormal(hs.vLocal, hs.alphaT, hs.alphaB, u);
      l = 2.0f * glm::dot(hs.vLocal, h) * h - hs.vLocal;
    } else {
      l = shading::sampleCosineHemisphere(u);
    }
    const float pb = hs.pdf(l);
    if (pb > 0.0f) {
      const glm::vec3 lw = glm::normalize(hs.toWorld(l));
      const glm::vec3 f = hs.reflectance(lw);
      if (maxComponent(f) > 0.0f) {
        if (ambient) c += ibl.ambient * f / pb;
        if (ibl.environment) {
          const glm::vec3 radiance = ibl.radiance(lw);
          if (maxComponent(radiance) > 0.0f && (!ibl.occluded || unoccluded(scene, items, hs, lw))) {
            const float pe = ibl.distribution->pdf(shading::environmentLocal(ibl.light, lw));
            c += f * radiance * (pb / (pb * pb + pe * pe));  // the power heuristic's weight / pb
          }
        }
      }
    }
  }
  if (ibl.sampleMap) {
    // From the map.
    const environment::EnvironmentDistribution::Sample s = ibl.distribution->sample(points.point(k, 1));
    const glm::vec3 lw = ibl.toWorld(s.direction);
    if (glm::dot(lw, hs.f.n) > 0.0f) {
      const glm::vec3 f = hs.reflectance(lw);
      if (maxComponent(f) > 0.0f) {
        const glm::vec3 radiance = ibl.radiance(lw);
        const float pb = hs.pdf(hs.toLocal(lw));
        if (!ibl.occluded || unoccluded(scene, items, hs, lw)) c += f * radiance * (s.pdf / (pb * pb + s.pdf * s.pdf));
      }
    }
  }
  return c;
}

// Independent randomizations per pixel, for the standard error (exact.h).
constexpr int kReplicates = 16;

// The encoded value's standard error: the change of the output transform across mean +-
// one standard error, halved, in the channel where it is largest.
float encodedError(glm::vec3 mean, glm::vec3 error, const scene::RenderSettings& rs) {
  const auto encode = [&](glm::vec3 x) {
    const glm::vec3 t = toneMap(glm::max(x, glm::vec3(0.0f)), rs.toneMap, rs.exposure);
    return rs.encoding == Encoding::Srgb ? srgbEncode(t) : t;
  };
  return maxComponent(glm::abs(encode(mean + error) - encode(mean - error))) * 0.5f;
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

bool needsMonteCarlo(const scene::PreparedScene& scene) {
  if (scene.environment) return true;
  const bool ambient = std::any_of(scene.shadingLights.begin(), scene.shadingLights.end(), [](const auto& l) {
    return l.type == shading::LIGHT_AMBIENT && maxComponent(l.radiance) > 0.0f;
  });
  return ambient && std::any_of(scene.items.begin(), scene.items.end(), [](const scene::DrawItem& item) {
           return shading::isPhysicallyBased(item.material.model);
         });
}

ExactRender renderExactWithCoverage(const scene::PreparedScene& scene, int threads) {
  ExactOptions options;
  options.threads = threads;
  return renderExactWithCoverage(scene, options);
}

ExactRender renderExactWithCoverage(const scene::PreparedScene& scene, const ExactOptions& options) {
  SHADELAB_ASSERT(options.threads >= 0, "lab::renderExact(): threads must be >= 0");
  SHADELAB_ASSERT(options.samples >= 0 && options.maxSamples > 0, "lab::renderExact(): sample counts must be positive");
  const auto start = std::chrono::steady_clock::now();
  const std::vector<ItemGeometry> items = itemGeometry(scene);
  const int w = scene.render.width, h = scene.render.height;
  const render::SamplePattern& pattern = render::samplePattern(scene.render.samples);
  const glm::dmat4 worldFromClip = glm::inverse(glm::dmat4(scene.clipFromWorld));
  std::vector<shading::MaterialShading> shadingOf;
  for (const scene::DrawItem& item : scene.items) shadingOf.push_back(item.material.shading());
  const float lift = render::shadowRayLift(scene);
  const ImageBasedLight ibl = imageBasedLight(scene);
  const bool monteCarlo = needsMonteCarlo(scene);
  const bool environmentBackground =
      scene.environment && scene.lights.at(std::size_t(scene.environmentLight)).background;

  ExactRender out;
  out.result.image = Image(w, h);
  if (monteCarlo) out.noise = Image(w, h);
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
      // Per MSAA sample: the hit, its deterministic colour (emissive, punctual lights, the
      // background) with alpha, and its BRDF sampling.
      std::array<int, render::kMaxSamples> hitItem{};
      std::array<glm::vec4, render::kMaxSamples> fixed{};
      std::array<std::optional<HitSampling>, render::kMaxSamples> sampling{};
      bool anyHit = false;
      for (int s = 0; s < pattern.count; ++s) {
        const glm::vec2 sp = pattern.positions[std::size_t(s)];
        const double xn = 2.0 * (double(x) + double(sp.x)) / double(w) - 1.0;
        const double yn = 2.0 * (yBase + double(sp.y)) / double(h) - 1.0;
        const dvec3 nearPoint = unproject(xn, yn, -1.0);
        const dvec3 farPoint = unproject(xn, yn, 1.0);
        const std::optional<SurfaceHit> hit =
            intersect(scene, items, nearPoint, farPoint - nearPoint, 0.0, 1.0, cullBack);
        shaded[std::size_t(row)] += hit ? 1 : 0;
        hitItem[std::size_t(s)] = hit ? hit->item : -1;
        if (hit) {
          const shading::MaterialShading& sh = shadingOf[std::size_t(hit->item)];
          fixed[std::size_t(s)] = glm::vec4(shadeHit(scene, items, sh, *hit, lift), 1.0f);
          if (monteCarlo) sampling[std::size_t(s)] = hitSampling(scene, sh, *hit);
          anyHit = true;
        } else if (environmentBackground) {
          const glm::vec3 d = glm::normalize(glm::vec3(farPoint - nearPoint));
          fixed[std::size_t(s)] = glm::vec4(ibl.sampler.environmentBackground(ibl.light, d), 1.0f);
        } else {
          fixed[std::size_t(s)] = background;
        }
      }
      glm::vec4 value(0.0f);
      for (int s = 0; s < pattern.count; ++s) value += fixed[std::size_t(s)];
      value /= float(pattern.count);
      const std::size_t i = std::size_t(row) * std::size_t(w) + std::size_t(x);
      if (monteCarlo && anyHit) {
        // kReplicates independent randomizations, sample n in replicate n mod kReplicates;
        // within one, its k-th sample lights MSAA sample k mod count. The standard error is
        // that of the replicates' means, which sees the quasi-Monte Carlo points' faster
        // convergence (a variance over single samples would not).
        const std::uint32_t pixelSeed = hash32(std::uint32_t(x) * 0x8da6b343u ^ std::uint32_t(row) * 0xd8163841u) ^
                                        hash32(options.seed + 0x2545f491u);
        std::array<OwenSobol, kReplicates> points;
        for (int r = 0; r < kReplicates; ++r) points[std::size_t(r)] = OwenSobol(hash32(pixelSeed + std::uint32_t(r)));
        std::array<glm::dvec3, kReplicates> sums{};
        const bool fixedCount = options.samples > 0;
        const int limit = fixedCount ? options.samples : options.maxSamples;
        int n = 0;
        float error = 0.0f;
        int check = kReplicates * 4;  // then at every doubling
        while (n < limit) {
          const int end = std::min(limit, fixedCount ? limit : check);
          for (; n < end; ++n) {
            const int r = n % kReplicates, k = n / kReplicates;
            const int s = k % pattern.count;
            glm::vec3 e = glm::vec3(fixed[std::size_t(s)]);
            if (sampling[std::size_t(s)])
              e += imageBasedSample(scene, items, ibl, *sampling[std::size_t(s)], points[std::size_t(r)],
                                    std::uint32_t(k / pattern.count));
            sums[std::size_t(r)] += dvec3(e);
          }
          dvec3 total(0.0);
          for (const dvec3& sr : sums) total += sr;
          const dvec3 mean = total / double(n);
          dvec3 spread(0.0);
          for (int r = 0; r < kReplicates; ++r) {
            const int count = n / kReplicates + (r < n % kReplicates ? 1 : 0);
            const dvec3 d = (count > 0 ? sums[std::size_t(r)] / double(count) : mean) - mean;
            spread += d * d;
          }
          const dvec3 se = glm::sqrt(spread / double(kReplicates * (kReplicates - 1)));
          error = encodedError(glm::vec3(mean), glm::vec3(se), scene.render);
          if (fixedCount || error < options.noiseTarget) break;
          check *= 2;
        }
        dvec3 total(0.0);
        for (const dvec3& sr : sums) total += sr;
        value = glm::vec4(glm::vec3(total / double(n)), value.w);
        out.noise.pixels()[i] = glm::vec4(error, float(n), 0.0f, 1.0f);
      }
      out.result.image.pixels()[i] = value;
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
  const int workers = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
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
  if (monteCarlo) {
    MonteCarloStats& mc = out.monteCarlo;
    mc.used = true;
    std::uint64_t pixels = 0, converged = 0;
    double errors = 0.0;
    for (const glm::vec4& p : out.noise.pixels()) {
      if (p.y <= 0.0f) continue;
      ++pixels;
      mc.samples += std::uint64_t(p.y);
      mc.maxSamples = std::max(mc.maxSamples, int(p.y));
      errors += double(p.x);
      mc.maxError = std::max(mc.maxError, p.x);
      converged += p.x < options.noiseTarget ? 1 : 0;
    }
    if (pixels > 0) {
      mc.meanSamples = double(mc.samples) / double(pixels);
      mc.meanError = float(errors / double(pixels));
      mc.converged = double(converged) / double(pixels);
    }
  }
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
