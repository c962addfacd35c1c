#include <shadelab/scene/validate.h>

#include <shadelab/core/error.h>
#include <shadelab/environment/presets.h>
#include <shadelab/scene/messages.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/presets.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace shadelab::scene {

namespace {

std::string vecText(glm::vec3 v) {
  // Appended piecewise: `"[" + std::string` trips GCC 12's false -Wrestrict (PR 105329).
  std::string out("[");
  out += formatNumber(v.x);
  out += ", ";
  out += formatNumber(v.y);
  out += ", ";
  out += formatNumber(v.z);
  out += "]";
  return out;
}

class Validator {
 public:
  explicit Validator(const Scene& scene)
      : m_scene(scene), m_prefix(scene.sourceFile.empty() ? "" : scene.sourceFile.string() + ": ") {}

  void run() {
    camera(m_scene.camera);
    int environments = 0;
    for (std::size_t i = 0; i < m_scene.lights.size(); ++i)
      if (m_scene.lights[i].type == shading::LIGHT_ENVIRONMENT && ++environments > 1)
        fail("lights[" + std::to_string(i) + "].type", "expected at most one environment light, got a second");
    if (m_scene.lights.size() > std::size_t(kMaxLights))
      fail("lights",
           "expected at most " + std::to_string(kMaxLights) + " lights, got " + std::to_string(m_scene.lights.size()));
    for (std::size_t i = 0; i < m_scene.lights.size(); ++i)
      light(m_scene.lights[i], "lights[" + std::to_string(i) + "]");
    for (const auto& [name, m] : m_scene.materials) {
      if (name.empty()) fail("materials", "expected non-empty material names, got \"\"");
      material(m, memberPath("materials", name));
    }
    for (std::size_t i = 0; i < m_scene.objects.size(); ++i)
      object(m_scene.objects[i], "objects[" + std::to_string(i) + "]");
    render(m_scene.render);
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw Error(m_prefix + path + ": " + message, ErrorKind::BadInput, path);
  }

  void finite(const std::string& path, float x) const {
    if (!std::isfinite(x)) fail(path, "expected a finite number, got " + formatNumber(x));
  }
  void positive(const std::string& path, float x) const {
    if (!(std::isfinite(x) && x > 0.0f)) fail(path, "expected a positive number, got " + formatNumber(x));
  }
  void nonNegative(const std::string& path, float x) const {
    if (!(std::isfinite(x) && x >= 0.0f)) fail(path, "expected a non-negative number, got " + formatNumber(x));
  }
  // [lo, hi]; `hiOpen` makes it [lo, hi), `loOpen` (lo, ...
  void inRange(const std::string& path, float x, float lo, float hi, bool loOpen = false, bool hiOpen = false) const {
    const bool ok = std::isfinite(x) && (loOpen ? x > lo : x >= lo) && (hiOpen ? x < hi : x <= hi);
    if (!ok)
      fail(path, std::string("expected a number in ") + (loOpen ? "(" : "[") + formatNumber(lo) + ", " +
                     formatNumber(hi) + (hiOpen ? ")" : "]") + ", got " + formatNumber(x));
  }
  void integer(const std::string& path, int n, int lo, int hi) const {
    if (n < lo || n > hi)
      fail(path,
           "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(n));
  }
  void atLeast(const std::string& path, int n, int lo) const {
    if (n < lo) fail(path, "expected an integer >= " + std::to_string(lo) + ", got " + std::to_string(n));
  }
  void finite(const std::string& path, glm::vec3 v) const {
    for (int i = 0; i < 3; ++i) finite(path + "[" + std::to_string(i) + "]", v[i]);
  }
  void color(const std::string& path, glm::vec3 c) const {
    for (int i = 0; i < 3; ++i) inRange(path + "[" + std::to_string(i) + "]", c[i], 0.0f, kMaxColor);
  }
  // A point: each coordinate within +-kMaxCoordinate.
  void point(const std::string& path, glm::vec3 v) const {
    for (int i = 0; i < 3; ++i) inRange(path + "[" + std::to_string(i) + "]", v[i], -kMaxCoordinate, kMaxCoordinate);
  }
  void length(const std::string& path, float x) const { inRange(path, x, kMinLength, kMaxLength); }
  void direction(const std::string& path, glm::vec3 d) const {
    point(path, d);
    if (!(glm::length(d) > 0.0f)) fail(path, "expected a non-zero vector, got " + vecText(d));
  }

  void camera(const Camera& c) const {
    point("camera.position", c.position);
    point("camera.target", c.target);
    direction("camera.up", c.up);
    const glm::vec3 view = c.target - c.position;
    if (!(glm::length(view) > 0.0f))
      fail("camera.target", "expected a point other than camera.position, got " + vecText(c.target));
    const float s = glm::length(glm::cross(glm::normalize(view), glm::normalize(c.up)));
    if (!(s > 1e-4f))
      fail("camera.up", "expected a vector not parallel to the view direction target - position = " + vecText(view) +
                            ", got " + vecText(c.up));
    inRange("camera.fov_y", c.fovY, kMinFieldOfView, 180.0f, false, true);
    length("camera.height", c.height);
    length("camera.near", c.near);
    length("camera.far", c.far);
    if (!(c.far > c.near))
      fail("camera.far",
           "expected a number greater than camera.near (" + formatNumber(c.near) + "), got " + formatNumber(c.far));
  }

  void light(const Light& l, const std::string& path) const {
    const std::string_view type = lightTypeName(l.type);
    if (!parseLightType(type)) fail(path + ".type", "unknown light type " + std::to_string(l.type));
    color(path + ".color", l.color);
    inRange(path + ".intensity", l.intensity, 0.0f, kMaxColor);
    if (l.type == shading::LIGHT_AMBIENT) {
      if (l.shadows) fail(path + ".shadows", "an ambient light casts no shadows");
      return;
    }
    if (l.type == shading::LIGHT_ENVIRONMENT) {
      if (l.file.empty()) {
        const std::vector<std::string> names = environment::environmentPresetNames();
        if (std::find(names.begin(), names.end(), l.preset) == names.end()) {
          const std::string guess = closestName(l.preset, std::vector<std::string_view>(names.begin(), names.end()));
          fail(path + ".preset", "unknown environment preset '" + l.preset + "'; expected one of " +
                                     quotedList(std::vector<std::string_view>(names.begin(), names.end())) +
                                     (guess.empty() ? "" : "; did you mean '" + guess + "'?"));
        }
      }
      finite(path + ".rotation", l.rotation);
      inRange(path + ".blur", l.blur, 0.0f, 1.0f);
      if (l.shadows && !(*l.shadows == ShadowSettings{}))
        fail(path + ".shadows", "an environment light's shadows are on or off (exact occlusion); it has no shadow map");
      return;
    }
    if (l.type != shading::LIGHT_POINT) direction(path + ".direction", l.direction);
    if (l.type != shading::LIGHT_DIRECTIONAL) {
      point(path + ".position", l.position);
      for (int i = 0; i < 3; ++i)
        inRange(path + ".attenuation[" + std::to_string(i) + "]", l.attenuation[i], 0.0f, kMaxColor);
      if (!(l.attenuation.x > 0.0f || l.attenuation.y > 0.0f || l.attenuation.z > 0.0f))
        fail(path + ".attenuation", "expected at least one positive coefficient, got " + vecText(l.attenuation));
    }
    if (l.type == shading::LIGHT_SPOT) {
      inRange(path + ".inner_cone", l.innerCone, 0.0f, 90.0f, false, true);
      inRange(path + ".outer_cone", l.outerCone, 0.0f, 90.0f, false, true);
      if (l.innerCone > l.outerCone)
        fail(path + ".inner_cone",
             "expected at most outer_cone (" + formatNumber(l.outerCone) + "), got " + formatNumber(l.innerCone));
    }
    if (l.shadows) {
      const ShadowSettings& s = *l.shadows;
      const std::string p = path + ".shadows";
      integer(p + ".map_size", s.mapSize, 16, 16384);
      integer(p + ".pcf_size", s.pcfSize, 1, 15);
      inRange(p + ".bias", s.bias, 0.0f, kMaxExponent);
      inRange(p + ".slope_bias", s.slopeBias, 0.0f, kMaxExponent);
      inRange(p + ".normal_offset", s.normalOffset, 0.0f, kMaxExponent);
      length(p + ".light_size", s.lightSize);
    }
  }

  void material(const Material& m, const std::string& path) const {
    if (shading::modelName(m.model) == "unknown") fail(path + ".model", "unknown model " + std::to_string(m.model));
    color(path + ".ambient", m.ambient);
    color(path + ".diffuse", m.diffuse);
    color(path + ".specular", m.specular);
    inRange(path + ".shininess", m.shininess, 0.0f, kMaxExponent);
    for (int i = 0; i < 3; ++i) inRange(path + ".base_color[" + std::to_string(i) + "]", m.baseColor[i], 0.0f, 1.0f);
    inRange(path + ".metallic", m.metallic, 0.0f, 1.0f);
    // Oren-Nayar reads roughness as the slope angle sigma in radians, up to pi/2.
    inRange(path + ".roughness", m.roughness, 0.0f, m.model == shading::MODEL_OREN_NAYAR ? 1.5707964f : 1.0f);
    inRange(path + ".reflectance", m.reflectance, 0.0f, 1.0f);
    color(path + ".specular_color", m.specularColor);
    inRange(path + ".specular_weight", m.specularWeight, 0.0f, 1.0f);
    inRange(path + ".clearcoat", m.clearcoat, 0.0f, 1.0f);
    inRange(path + ".clearcoat_roughness", m.clearcoatRoughness, 0.0f, 1.0f);
    for (int c = 0; c < 3; ++c) inRange(path + ".sheen_color[" + std::to_string(c) + "]", m.sheenColor[c], 0.0f, 1.0f);
    inRange(path + ".sheen_roughness", m.sheenRoughness, 0.0f, 1.0f);
    inRange(path + ".anisotropy", m.anisotropy, -1.0f, 1.0f);
    finite(path + ".anisotropy_rotation", m.anisotropyRotation);
    // Whatever the model (--model may switch it later): Ward's slopes and Ashikhmin-Shirley's
    // exponents share the keys.
    inRange(path + ".alpha_x", m.alphaX, kMinWardAlpha, kMaxExponent);
    inRange(path + ".alpha_y", m.alphaY, kMinWardAlpha, kMaxExponent);
    inRange(path + ".opacity", m.opacity, 0.0f, 1.0f);
    color(path + ".emissive", m.emissive);
  }

  void primitive(const PrimitiveSpec& p, const std::string& path) const {
    const std::string& k = p.primitive;
    bool known = false;
    for (std::string_view name : primitiveNames()) known = known || name == k;
    if (!known)
      fail(path + ".primitive", "expected one of " + quotedList(primitiveNames()) + ", got '" + excerpt(k) + "'");
    if (k == "cube" || k == "plane") length(path + ".size", p.size);
    else length(path + ".radius", p.radius);
    if (k == "pyramid" || k == "cone" || k == "cylinder") length(path + ".height", p.height);
    if (k == "uv-sphere") {
      atLeast(path + ".stacks", p.stacks, 2);
      atLeast(path + ".slices", p.slices, 3);
    } else if (k == "icosphere") {
      integer(path + ".subdivisions", p.subdivisions, 0, 9);
    } else if (k == "pyramid") {
      atLeast(path + ".sides", p.sides, 3);
    } else if (k == "cone" || k == "cylinder") {
      atLeast(path + ".slices", p.slices, 3);
    } else if (k == "plane" || k == "cube") {
      atLeast(path + ".subdivisions", p.subdivisions, 0);
    } else if (k == "torus") {
      if (!(std::isfinite(p.minorRadius) && p.minorRadius >= kMinLength && p.minorRadius < p.radius))
        fail(path + ".minor_radius", "expected a number in [" + formatNumber(kMinLength) + ", radius = " +
                                         formatNumber(p.radius) + "), got " + formatNumber(p.minorRadius));
      atLeast(path + ".slices", p.slices, 3);
      atLeast(path + ".stacks", p.stacks, 3);
    }
    checkTriangleBudget(p, m_prefix + path);
  }

  void object(const Object& o, const std::string& path) const {
    if (const auto* p = std::get_if<PrimitiveSpec>(&o.mesh)) {
      primitive(*p, path + ".mesh");
    } else if (std::get<FileMeshSpec>(o.mesh).file.empty()) {
      fail(path + ".mesh.file", "expected a file path, got \"\"");
    }
    inRange(path + ".crease_angle", o.creaseAngle, 0.0f, 180.0f);
    if (!lookUpMaterial(m_scene, o.material)) {
      std::vector<std::string_view> names;
      for (const auto& entry : m_scene.materials) names.push_back(entry.first);
      const std::vector<std::string> presets = presetNames();
      for (const std::string& n : presets) names.push_back(n);
      const std::string guess = closestName(o.material, names);
      fail(path + ".material",
           "unknown material '" + excerpt(o.material) + "'" +
               (guess.empty() ? "; expected a name from 'materials' or a preset" : "; did you mean '" + guess + "'?"));
    }
    point(path + ".transform.translate", o.transform.translate);
    finite(path + ".transform.rotate", o.transform.rotate);
    const glm::vec3 s = o.transform.scale;
    if (s.x == s.y && s.y == s.z)  // written as one number, or may as well have been
      length(path + ".transform.scale", s.x);
    for (int i = 0; i < 3; ++i) length(path + ".transform.scale[" + std::to_string(i) + "]", s[i]);
  }

  void render(const RenderSettings& r) const {
    integer("render.width", r.width, 1, 16384);
    integer("render.height", r.height, 1, 16384);
    if (r.samples != 1 && r.samples != 2 && r.samples != 4 && r.samples != 8)
      fail("render.samples", "expected one of 1, 2, 4, 8, got " + std::to_string(r.samples));
    color("render.background", r.background);
    inRange("render.exposure", r.exposure, 0.0f, kMaxExposure, true);
  }

  const Scene& m_scene;
  std::string m_prefix;
};

}  // namespace

void validateScene(const Scene& scene) { Validator(scene).run(); }

}  // namespace shadelab::scene
