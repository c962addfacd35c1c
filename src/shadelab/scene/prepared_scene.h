// A scene made ready to draw: meshes built (or loaded), per-object matrices computed once on
// the CPU, lights resolved to the shading layer's form. Both backends and the lab draw a
// PreparedScene; nothing here knows OpenGL.
#pragma once

#include <shadelab/environment/environment.h>
#include <shadelab/geometry/mesh.h>
#include <shadelab/scene/budget.h>
#include <shadelab/scene/mesh_file.h>
#include <shadelab/scene/scene.h>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace shadelab::scene {

inline constexpr int kMaxLights = 64;

// Objects are split per material; imported models may yield several items per object.
struct DrawItem {
  std::string name;
  std::shared_ptr<const geometry::Mesh> mesh;  // normals and tangents always present
  glm::mat4 worldFromObject{1.0f};
  glm::mat3 normalFromObject{1.0f};  // inverse transpose of worldFromObject's 3x3
  Material material;
  // Textures multiplying the material's factors (scene/mesh_file.h); null: flat colours.
  std::shared_ptr<const MaterialTextures> textures;
  // A second UV set for textures with texCoord 1, one per position; null: none.
  std::shared_ptr<const std::vector<glm::vec2>> uvs1;
  // Vertex colours (glTF COLOR_0), one per position, multiplying the base colour texel as
  // the glTF specification's base colour = factor x texture x COLOR_0 (3.9.2); null: none.
  // An item with colours has `textures` (empty ones when its material has none), so both
  // backends draw it on their textured path, which interpolates the colour per pixel.
  std::shared_ptr<const std::vector<glm::vec4>> colors;
  // The primitive it was built from, for exact ray casting in the lab; empty for files.
  std::optional<PrimitiveSpec> primitive;
  std::size_t object = 0;  // index of the scene object it was made from (Scene::objects)
};

// Whether an item is drawn blended, after the opaque ones (render::drawOrder): glTF alpha
// mode BLEND even at opacity 1, or opacity < 1 unless the mode is MASK (cut out, opaque).
inline bool isBlended(const DrawItem& item) {
  const AlphaMode mode = item.textures ? item.textures->alphaMode : AlphaMode::Opaque;
  return mode == AlphaMode::Blend || (mode != AlphaMode::Mask && item.material.opacity < 1.0f);
}

struct PreparedScene {
  RenderSettings render;
  Camera camera;
  std::vector<Light> lights;                          // as in the file
  std::vector<shading::PunctualLight> shadingLights;  // same order, resolved
  std::vector<DrawItem> items;
  std::filesystem::path sourceFile;
  // The environment light's data and parameters (prepareEnvironment); null without one.
  std::shared_ptr<const environment::Environment> environment;
  int environmentLight = -1;  // its index in `lights`
  shading::EnvironmentLight environmentLighting{};

  glm::mat4 viewFromWorld{1.0f};
  glm::mat4 clipFromView{1.0f};
  glm::mat4 clipFromWorld{1.0f};
  glm::vec3 eye{0.0f};                       // camera position
  glm::vec3 towardCamera{0.0f, 0.0f, 1.0f};  // orthographic V: the constant direction to the eye
  bool orthographic = false;

  std::size_t triangleCount() const;
};

// Converts one light; `direction` normalized, cones to cosines, radiance = color*intensity.
shading::PunctualLight resolveLight(const Light& light);

// Sets scene.environment, environmentLight and environmentLighting from the environment
// light in scene.lights (loaded through environment::loadEnvironment's cache), or clears
// them when there is none; for prepareScene and for editors that change scene.lights.
// Throws Error(BadInput) "<scene file>: lights[i]: <map file>: <reason>" for a map that
// cannot be used.
void prepareEnvironment(PreparedScene& scene);

// environmentLighting from the loaded environment and its light's parameters (color,
// intensity, rotation, blur, irradiance): after those changed, nothing is loaded again. A
// no-op without an environment.
void updateEnvironmentLighting(PreparedScene& scene);

// Validates the scene (validateScene: so flag overrides and code-built scenes obey the file's
// rules), then builds every mesh with the requested normals and tangents: primitives here,
// model files through `loader` (one DrawItem per part, worldFromObject = transform *
// objectFromPart; the loader applies the normals setting with each format's rules).
// One RenderBudget of `limits` covers it all: every primitive's triangles are charged
// before anything is built (20 icospheres of 5.2M triangles each fail at once), each
// primitive's bytes are checked against an upper bound before it is built and charged
// exactly after, and model files charge theirs (textures included) while they load.
// Throws Error(BadInput) for an invalid scene, a mesh that would exceed kMaxTrianglesPerMesh,
// a budget exceeded ("<scene>: objects[3].mesh: ..."), a file when no loader is given, or
// one that cannot load: "<scene>: objects[3].mesh.file: <the loader's message>".
// Normals of primitives: Analytic keeps the primitive's; Face: geometry::generateFaceNormals;
// Mean/Area/Angle: generateVertexNormals with the object's crease angle, then generateTangents.
PreparedScene prepareScene(const Scene& scene, const MeshFileLoader& loader = {}, RenderLimits limits = {});

// Puts `camera` (already valid: validateScene's rules) in the prepared scene and derives its
// matrices for `aspect` (0: the prepared image's width / height), as prepareScene does:
// another view of the same prepared meshes (a turntable's frames, a camera chosen after
// loading, a viewer's viewport).
void setCamera(PreparedScene& prepared, const Camera& camera, float aspect = 0.0f);

inline constexpr std::size_t kMaxTrianglesPerMesh = 50'000'000;

// The number of triangles the primitive's mesh will have: the exact counts documented in
// geometry/primitives.h, computed without building it (saturating, never overflowing).
// Meant for counts in their valid ranges (as validateScene guarantees).
std::uint64_t primitiveTriangleCount(const PrimitiveSpec& primitive);

// Throws Error(BadInput) when primitiveTriangleCount(primitive) > kMaxTrianglesPerMesh, with
// the message "<context>.<key>: 400000 stacks x 64 slices would make 51.2M triangles; the
// limit is 50M" (`context` e.g. "scene.json: objects[2].mesh"; <key> the largest count).
void checkTriangleBudget(const PrimitiveSpec& primitive, const std::string& context);

}  // namespace shadelab::scene
