#include <shadelab/scene/scene.h>

#include <glm/ext/matrix_clip_space.hpp>
#include <glm/ext/matrix_transform.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>
#include <utility>

namespace shadelab::scene {

glm::mat4 Camera::viewFromWorld() const { return glm::lookAt(position, target, up); }

// GLM's defaults are OpenGL's: right-handed eye space looking down -z, clip z in [-w, w].
glm::mat4 Camera::clipFromView(float aspect) const {
  if (projection == Projection::Orthographic) {
    const float halfHeight = 0.5f * height;
    const float halfWidth = halfHeight * aspect;
    return glm::ortho(-halfWidth, halfWidth, -halfHeight, halfHeight, near, far);
  }
  return glm::perspective(glm::radians(fovY), aspect, near, far);
}

glm::mat4 Transform::matrix() const {
  glm::mat4 m = glm::translate(glm::mat4(1.0f), translate);
  m = glm::rotate(m, glm::radians(rotate.z), glm::vec3(0.0f, 0.0f, 1.0f));
  m = glm::rotate(m, glm::radians(rotate.y), glm::vec3(0.0f, 1.0f, 0.0f));
  m = glm::rotate(m, glm::radians(rotate.x), glm::vec3(1.0f, 0.0f, 0.0f));
  return glm::scale(m, scale);
}

shading::SurfaceMaterial Material::toSurface() const {
  shading::SurfaceMaterial m;
  m.model = model;
  m.ambient = ambient;
  m.diffuse = diffuse;
  m.specular = specular;
  m.shininess = shininess;
  m.baseColor = baseColor;
  m.metallic = metallic;
  m.roughness = roughness;
  m.reflectance = reflectance;
  m.specularColor = specularColor;
  m.specularWeight = specularWeight;
  m.clearcoat = clearcoat;
  m.clearcoatRoughness = clearcoatRoughness;
  m.clearcoatNormal = glm::vec3(0.0f);  // the shading normal; the textured paths may set it
  m.sheenColor = sheenColor;
  m.sheenRoughness = sheenRoughness;
  m.anisotropy = anisotropy;
  m.alphaX = alphaX;
  m.alphaY = alphaY;
  m.energyCompensation = 0.0f;  // a per-pixel quantity (depends on n.v): the backends fill it
  return m;
}

shading::MaterialShading Material::shading() const {
  shading::MaterialShading s;
  s.surface = toSurface();
  s.emissive = shading::surfaceEmission(s.surface, emissive);
  const float rotation = glm::radians(anisotropyRotation);
  s.cosRotation = std::cos(rotation);
  s.sinRotation = std::sin(rotation);
  s.energyCompensation = energyCompensation;
  return s;
}

namespace {

// One table per enum: the file/flag name of each value, in enum order.
constexpr std::pair<std::string_view, Shading> kShadings[] = {
    {"flat", Shading::Flat}, {"gouraud", Shading::Gouraud}, {"phong", Shading::Phong}, {"exact", Shading::Exact}};
constexpr std::pair<std::string_view, Interpolation> kInterpolations[] = {{"perspective", Interpolation::Perspective},
                                                                          {"screen", Interpolation::Screen}};
constexpr std::pair<std::string_view, Projection> kProjections[] = {{"perspective", Projection::Perspective},
                                                                    {"orthographic", Projection::Orthographic}};
constexpr std::pair<std::string_view, NormalMode> kNormalModes[] = {{"analytic", NormalMode::Analytic},
                                                                    {"face", NormalMode::Face},
                                                                    {"mean", NormalMode::Mean},
                                                                    {"area", NormalMode::Area},
                                                                    {"angle", NormalMode::Angle}};
constexpr std::pair<std::string_view, CullMode> kCullModes[] = {{"back", CullMode::Back}, {"none", CullMode::None}};
constexpr std::pair<std::string_view, ShadowFilter> kShadowFilters[] = {{"hard", ShadowFilter::Hard},
                                                                        {"pcf", ShadowFilter::Pcf},
                                                                        {"pcss", ShadowFilter::Pcss},
                                                                        {"exact", ShadowFilter::Exact}};
constexpr std::pair<std::string_view, Encoding> kEncodings[] = {{"srgb", Encoding::Srgb}, {"linear", Encoding::Linear}};
constexpr std::pair<std::string_view, int> kLightTypes[] = {{"ambient", shading::LIGHT_AMBIENT},
                                                            {"directional", shading::LIGHT_DIRECTIONAL},
                                                            {"point", shading::LIGHT_POINT},
                                                            {"spot", shading::LIGHT_SPOT},
                                                            {"environment", shading::LIGHT_ENVIRONMENT}};

template <typename T, std::size_t N>
std::optional<T> lookUp(const std::pair<std::string_view, T> (&table)[N], std::string_view name) {
  for (const auto& [n, v] : table)
    if (n == name) return v;
  return std::nullopt;
}

template <typename T, std::size_t N>
std::string_view nameOf(const std::pair<std::string_view, T> (&table)[N], T value) {
  for (const auto& [n, v] : table)
    if (v == value) return n;
  return "unknown";
}

template <typename T, std::size_t N>
std::vector<std::string_view> namesOf(const std::pair<std::string_view, T> (&table)[N]) {
  std::vector<std::string_view> names;
  for (const auto& entry : table) names.push_back(entry.first);
  return names;
}

}  // namespace

std::optional<Shading> parseShading(std::string_view s) { return lookUp(kShadings, s); }
std::optional<Interpolation> parseInterpolation(std::string_view s) { return lookUp(kInterpolations, s); }
std::optional<Projection> parseProjection(std::string_view s) { return lookUp(kProjections, s); }
std::optional<NormalMode> parseNormalMode(std::string_view s) { return lookUp(kNormalModes, s); }
std::optional<CullMode> parseCullMode(std::string_view s) { return lookUp(kCullModes, s); }
std::optional<ShadowFilter> parseShadowFilter(std::string_view s) { return lookUp(kShadowFilters, s); }
std::optional<Encoding> parseEncoding(std::string_view s) { return lookUp(kEncodings, s); }
std::optional<int> parseLightType(std::string_view s) { return lookUp(kLightTypes, s); }

std::string_view toString(Shading s) { return nameOf(kShadings, s); }
std::string_view toString(Interpolation i) { return nameOf(kInterpolations, i); }
std::string_view toString(Projection p) { return nameOf(kProjections, p); }
std::string_view toString(NormalMode n) { return nameOf(kNormalModes, n); }
std::string_view toString(CullMode c) { return nameOf(kCullModes, c); }
std::string_view toString(ShadowFilter f) { return nameOf(kShadowFilters, f); }
std::string_view toString(Encoding e) { return nameOf(kEncodings, e); }
std::string_view lightTypeName(int type) { return nameOf(kLightTypes, type); }

std::vector<std::string_view> shadingNames() { return namesOf(kShadings); }
std::vector<std::string_view> interpolationNames() { return namesOf(kInterpolations); }
std::vector<std::string_view> projectionNames() { return namesOf(kProjections); }
std::vector<std::string_view> normalModeNames() { return namesOf(kNormalModes); }
std::vector<std::string_view> cullModeNames() { return namesOf(kCullModes); }
std::vector<std::string_view> shadowFilterNames() { return namesOf(kShadowFilters); }
std::vector<std::string_view> encodingNames() { return namesOf(kEncodings); }
std::vector<std::string_view> lightTypeNames() { return namesOf(kLightTypes); }
std::vector<std::string_view> primitiveNames() {
  return {"uv-sphere", "icosphere", "cube", "pyramid", "cone", "cylinder", "plane", "torus"};
}

}  // namespace shadelab::scene
