#include <shadelab/scene/prepared_scene.h>

#include <shadelab/core/error.h>
#include <shadelab/geometry/normals.h>
#include <shadelab/geometry/primitives.h>
#include <shadelab/geometry/tangents.h>
#include <shadelab/scene/presets.h>
#include <shadelab/scene/validate.h>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace shadelab::scene {

namespace {

constexpr std::uint64_t kSaturated = std::uint64_t(1) << 62;

geometry::Mesh buildPrimitive(const PrimitiveSpec& p) {
  namespace g = geometry;
  const std::string& k = p.primitive;
  if (k == "uv-sphere") return g::uvSphere(p.radius, p.stacks, p.slices);
  if (k == "icosphere") return g::icosphere(p.radius, p.subdivisions);
  if (k == "cube") return g::cube(p.size, p.subdivisions);
  if (k == "pyramid") return g::pyramid(p.radius, p.height, p.sides);
  if (k == "cone") return g::cone(p.radius, p.height, p.slices);
  if (k == "cylinder") return g::cylinder(p.radius, p.height, p.slices);
  if (k == "plane") return g::plane(p.size, p.subdivisions);
  SHADELAB_ASSERT(k == "torus", "scene::prepareScene(): unknown primitive (validateScene() lets none through)");
  return g::torus(p.radius, p.minorRadius, p.slices, p.stacks);
}

// Applies a primitive object's normal mode; afterwards the mesh has normals and tangents.
// (Model files get theirs from the loader, which knows each format's rules.)
void applyNormals(geometry::Mesh& mesh, const Object& object) {
  using geometry::NormalWeighting;
  const NormalMode mode = object.normals;
  switch (mode) {
    case NormalMode::Analytic: break;
    case NormalMode::Face: geometry::generateFaceNormals(mesh); break;
    case NormalMode::Mean:
    case NormalMode::Area:
    case NormalMode::Angle: {
      const NormalWeighting w = mode == NormalMode::Mean   ? NormalWeighting::Mean
                                : mode == NormalMode::Area ? NormalWeighting::Area
                                                           : NormalWeighting::Angle;
      geometry::generateVertexNormals(mesh, w, object.creaseAngle);
      geometry::generateTangents(mesh);  // from the UVs, for the new normals and vertices
      break;
    }
  }
  if (mesh.tangents.size() != mesh.positions.size()) geometry::generateTangents(mesh);
}

// The counts of geometry/primitives.h, in double precision: exact below 2^53, and no
// overflow above.
double triangleEstimate(const PrimitiveSpec& p) {
  const std::string& k = p.primitive;
  auto n = [](int x) { return double(std::max(x, 0)); };
  if (k == "uv-sphere") return 2.0 * n(p.slices) * n(p.stacks - 1);
  if (k == "icosphere") return 20.0 * std::pow(4.0, n(p.subdivisions));
  if (k == "cube") return 12.0 * (n(p.subdivisions) + 1.0) * (n(p.subdivisions) + 1.0);
  if (k == "pyramid") return 2.0 * n(p.sides);
  if (k == "cone") return 2.0 * n(p.slices);
  if (k == "cylinder") return 4.0 * n(p.slices);
  if (k == "plane") return 2.0 * (n(p.subdivisions) + 1.0) * (n(p.subdivisions) + 1.0);
  if (k == "torus") return 2.0 * n(p.slices) * n(p.stacks);
  return 0.0;
}

}  // namespace

std::uint64_t primitiveTriangleCount(const PrimitiveSpec& p) {
  const double n = triangleEstimate(p);
  return n >= double(kSaturated) ? kSaturated : std::uint64_t(n);
}

void checkTriangleBudget(const PrimitiveSpec& p, const std::string& context) {
  const double n = triangleEstimate(p);
  if (n <= double(kMaxTrianglesPerMesh)) return;
  const std::string& k = p.primitive;
  std::string key, counts;
  auto two = [&](const char* a, int na, const char* b, int nb) {
    key = na >= nb ? a : b;
    counts = std::to_string(na) + " " + a + " x " + std::to_string(nb) + " " + b;
  };
  auto one = [&](const char* a, int na) {
    key = a;
    counts = std::to_string(na) + " " + a;
  };
  if (k == "uv-sphere" || k == "torus") two("stacks", p.stacks, "slices", p.slices);
  else if (k == "icosphere" || k == "plane" || k == "cube") one("subdivisions", p.subdivisions);
  else if (k == "pyramid") one("sides", p.sides);
  else one("slices", p.slices);
  throw Error(context + "." + key + ": " + counts + " would make " + humanCount(n) + " triangles; the limit is " +
              humanCount(double(kMaxTrianglesPerMesh)));
}

shading::PunctualLight resolveLight(const Light& light) {
  shading::PunctualLight out;
  out.type = light.type;
  out.radiance = light.color * light.intensity;
  out.position = light.position;
  const float len = glm::length(light.direction);
  out.direction = len > 0.0f ? light.direction / len : glm::vec3(0.0f, -1.0f, 0.0f);
  out.attenuation = light.attenuation;
  out.cosInner = std::cos(glm::radians(light.innerCone));
  out.cosOuter = std::cos(glm::radians(light.outerCone));
  return out;
}

void prepareEnvironment(PreparedScene& scene) {
  scene.environment.reset();
  scene.environmentLight = -1;
  scene.environmentLighting = shading::EnvironmentLight{};
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    if (l.type != shading::LIGHT_ENVIRONMENT) continue;
    environment::EnvironmentSource source;
    source.file = l.file;
    source.preset = l.preset;
    try {
      scene.environment = environment::loadEnvironment(source);
    } catch (const Error& e) {
      const std::string prefix = scene.sourceFile.empty() ? std::string() : scene.sourceFile.string() + ": ";
      throw Error(prefix + "lights[" + std::to_string(i) + "]: " + e.what(), e.kind());
    }
    scene.environmentLight = int(i);
    updateEnvironmentLighting(scene);
    return;
  }
}

void updateEnvironmentLighting(PreparedScene& scene) {
  if (!scene.environment || scene.environmentLight < 0) return;
  const Light& l = scene.lights.at(std::size_t(scene.environmentLight));
  scene.environmentLighting =
      scene.environment->shadingLight(l.color * l.intensity, l.rotation, l.blur, l.shIrradiance);
}

std::size_t PreparedScene::triangleCount() const {
  std::size_t n = 0;
  for (const DrawItem& item : items) n += item.mesh->triangleCount();
  return n;
}

namespace {

// An upper bound of what building the primitive (its normals included) will hold: at most
// three vertices per triangle where normals are generated (faces unwelded or split at
// creases), at most two plus a few otherwise (every primitive of geometry/primitives.h).
std::uint64_t primitiveByteBound(const PrimitiveSpec& p, NormalMode normals) {
  const std::uint64_t t = primitiveTriangleCount(p);
  const std::uint64_t vertices = normals == NormalMode::Analytic ? 2 * t + 64 : 3 * t;
  constexpr std::uint64_t kVertexBytes = sizeof(glm::vec3) * 2 + sizeof(glm::vec4) + sizeof(glm::vec2);
  return vertices * kVertexBytes + t * 3 * sizeof(std::uint32_t);
}

}  // namespace

PreparedScene prepareScene(const Scene& scene, const MeshFileLoader& loader, RenderLimits limits) {
  PreparedScene out;
  out.render = scene.render;
  if (out.render.transparentBackground) out.render.background = glm::vec3(0.0f);
  out.camera = scene.camera;
  out.lights = scene.lights;
  out.sourceFile = scene.sourceFile;
  validateScene(scene);  // also checks every primitive's triangle count before building it
  for (const Light& light : scene.lights) out.shadingLights.push_back(resolveLight(light));

  const std::string prefix = scene.sourceFile.empty() ? std::string() : scene.sourceFile.string() + ": ";
  auto objectPath = [](std::size_t i) { return "objects[" + std::to_string(i) + "]"; };
  RenderBudget budget(limits);
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    if (const auto* p = std::get_if<PrimitiveSpec>(&scene.objects[i].mesh))
      budget.chargeTriangles(primitiveTriangleCount(*p), prefix + objectPath(i) + ".mesh");

  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& object = scene.objects[i];
    const std::string path = objectPath(i);
    const std::string name = object.name.empty() ? path : object.name;
    const std::optional<Material> named =
        object.material.empty() ? std::nullopt : lookUpMaterial(scene, object.material);
    const std::optional<Material> fallback = lookUpMaterial(scene, object.material);
    SHADELAB_ASSERT(fallback.has_value(), "scene::prepareScene(): material not validated");
    const glm::mat4 worldFromObject = object.transform.matrix();

    if (const auto* p = std::get_if<PrimitiveSpec>(&object.mesh)) {
      budget.requireBytes(primitiveByteBound(*p, object.normals), prefix + path + ".mesh");
      geometry::Mesh mesh = buildPrimitive(*p);
      applyNormals(mesh, object);
      budget.chargeBytes(mesh.byteSize(), prefix + path + ".mesh");
      DrawItem item;
      item.name = name;
      item.object = i;
      item.material = *fallback;
      item.primitive = *p;
      item.mesh = std::make_shared<const geometry::Mesh>(std::move(mesh));
      item.worldFromObject = worldFromObject;
      item.normalFromObject = glm::inverseTranspose(glm::mat3(item.worldFromObject));
      out.items.push_back(std::move(item));
      continue;
    }
    const auto& file = std::get<FileMeshSpec>(object.mesh);
    const std::string where = (prefix.empty() ? std::string("scene: ") : prefix) + path + ".mesh.file: ";
    if (!loader) throw Error(where + "'" + file.file.string() + "': this program reads no model files");
    std::vector<MeshFilePart> parts;
    try {
      parts = loader(file.file, object.normals, object.creaseAngle, budget);
    } catch (const Error& e) {
      // The loader names the model file (and its line or JSON path); the scene file and the
      // object say where it was asked for.
      throw Error(where + e.what(), e.kind());
    }
    for (MeshFilePart& part : parts) {
      SHADELAB_ASSERT(part.mesh && part.mesh->normals.size() == part.mesh->positions.size() &&
                          part.mesh->tangents.size() == part.mesh->positions.size(),
                      "scene::prepareScene(): a loaded mesh lacks normals or tangents");
      DrawItem item;
      item.name = name + "/" + part.name;
      item.object = i;
      item.material = named ? *named : part.material ? *part.material : *fallback;
      if (!named) item.textures = std::move(part.textures);  // the file's material's
      item.uvs1 = std::move(part.uvs1);
      item.colors = std::move(part.colors);
      if (item.colors && !item.textures) item.textures = std::make_shared<const MaterialTextures>();
      item.mesh = std::move(part.mesh);
      item.worldFromObject = worldFromObject * part.objectFromPart;
      item.normalFromObject = glm::inverseTranspose(glm::mat3(item.worldFromObject));
      out.items.push_back(std::move(item));
    }
  }

  setCamera(out, scene.camera);
  prepareEnvironment(out);
  return out;
}

void setCamera(PreparedScene& prepared, const Camera& camera, float aspect) {
  if (!(aspect > 0.0f)) aspect = float(prepared.render.width) / float(prepared.render.height);
  prepared.camera = camera;
  prepared.viewFromWorld = camera.viewFromWorld();
  prepared.clipFromView = camera.clipFromView(aspect);
  prepared.clipFromWorld = prepared.clipFromView * prepared.viewFromWorld;
  prepared.eye = camera.position;
  prepared.towardCamera = glm::normalize(camera.position - camera.target);
  prepared.orthographic = camera.projection == Projection::Orthographic;
}

}  // namespace shadelab::scene
