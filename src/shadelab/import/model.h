// Model import (OBJ/MTL, glTF 2.0 .gltf/.glb) into plain data: meshes with their world
// transforms, materials with texture references, lights and a camera. Nothing here draws or
// decodes images (import/texture.h decodes them on demand); docs/import.md is the reference.
//
// Model files come from the internet, so every loader treats its input as hostile: each
// index, count, offset and length is checked before it is used, every allocation is charged
// against ImportLimits first, external files resolve only inside the model's folder
// (import/paths.h), and every failure throws Error(BadInput) naming the file and the line
// (OBJ/MTL: "<file>:<line>: ...") or the JSON path (glTF: "<file>: accessors[3].count: ...").
#pragma once

#include <shadelab/core/texture.h>
#include <shadelab/geometry/mesh.h>
#include <shadelab/scene/framing.h>
#include <shadelab/scene/mesh_file.h>
#include <shadelab/scene/scene.h>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace shadelab::scene {
class RenderBudget;
}

namespace shadelab::import {

// What a model file may make shadelab allocate; raised with `--max-triangles`/`--max-bytes`
// style flags by the caller. Exceeding a limit is an input error naming the limit.
struct ImportLimits {
  std::size_t maxTriangles = 50'000'000;  // over all meshes, instances counted separately
  std::size_t maxBytes = 4ull << 30;      // files read, buffers, mesh arrays, decoded texels
  int maxTextureSize = 16384;             // texels per side of one image
  // The render this load is part of (import/budget.h): when set, charges go to it and its
  // limits (the same flags) apply to the scene's running total instead of this file's.
  scene::RenderBudget* render = nullptr;
};

struct ImportOptions {
  ImportLimits limits;
  // The scene's `normals` setting. Analytic: keep the file's normals; where a mesh has none,
  // OBJ meshes get angle-weighted vertex normals split at `creaseAngle` and glTF primitives
  // flat normals (glTF 2.0 spec, 3.7.2.1). Face/Mean/Area/Angle: replace every normal.
  scene::NormalMode normals = scene::NormalMode::Analytic;
  float creaseAngle = scene::kModelFileCreaseAngle;  // degrees
};

// KHR_texture_transform: uv' = T(offset) * R(rotation) * S(scale) * uv, the matrix the
// extension's specification gives (rotation counter-clockwise in UV space, radians).
struct TextureTransform {
  glm::vec2 offset{0.0f};
  float rotation = 0.0f;  // radians
  glm::vec2 scale{1.0f};
  glm::mat3 matrix() const;
};

enum class ColorSpace { Srgb, Linear };
// Wrap (Repeat, ClampToEdge, MirroredRepeat) is core/texture.h's shadelab::Wrap.

// An image a model refers to: a file inside the model's folder, or bytes embedded in it
// (a glTF data: URI or bufferView; a .glb's BIN chunk). Not decoded here.
struct ImageSource {
  std::string name;
  std::filesystem::path file;          // empty when embedded
  std::vector<unsigned char> encoded;  // the embedded bytes; empty when `file` is set
  std::string mimeType;                // may be empty
};

struct TextureRef {
  int image = -1;                            // index into ImportedModel::images
  ColorSpace colorSpace = ColorSpace::Srgb;  // Srgb for colour maps, Linear for data maps
  int texCoord = 0;                          // 0: mesh.uvs, 1: ImportedMesh::uvs1
  TextureTransform transform;
  Wrap wrapS = Wrap::Repeat;
  Wrap wrapT = Wrap::Repeat;
  bool mipmaps = true;  // the sampler asks for a mipmapped minification filter (or none given)
  float scale = 1.0f;   // normalTexture.scale, occlusionTexture.strength
};

using scene::AlphaMode;  // Opaque, Mask, Blend (scene/mesh_file.h)

// glTF material extensions as the file gives them, with the specifications' defaults.
// KHR_materials_ior and KHR_materials_specular are rendered through the Material's
// specularColor and specularWeight, clearcoat through clearcoat and clearcoatRoughness, sheen
// through sheenColor and sheenRoughness (the textures of all three through
// scene::MaterialTextures, bound by ModelLibrary), unlit as the model `unlit`.
struct PendingMaterialExtensions {
  struct Specular {  // KHR_materials_specular
    float factor = 1.0f;
    glm::vec3 colorFactor{1.0f};
    std::optional<TextureRef> texture, colorTexture;  // A channel / RGB (sRGB)
  };
  struct Clearcoat {  // KHR_materials_clearcoat
    float factor = 0.0f, roughnessFactor = 0.0f;
    std::optional<TextureRef> texture, roughnessTexture, normalTexture;  // R / G / tangent-space normal
  };
  struct Sheen {  // KHR_materials_sheen
    glm::vec3 colorFactor{0.0f};
    float roughnessFactor = 0.0f;
    std::optional<TextureRef> colorTexture, roughnessTexture;  // RGB (sRGB) / A
  };
  std::optional<float> ior;  // KHR_materials_ior: 1.5 by default; 0 or >= 1
  std::optional<Specular> specular;
  std::optional<Clearcoat> clearcoat;
  std::optional<Sheen> sheen;
  bool unlit = false;  // KHR_materials_unlit: Material::model is MODEL_UNLIT
};

struct ImportedMaterial {
  std::string name;
  scene::Material material;
  std::optional<TextureRef> baseColorTexture;          // OBJ map_Kd, glTF baseColorTexture (sRGB)
  std::optional<TextureRef> metallicRoughnessTexture;  // glTF: B metallic, G roughness (linear)
  std::optional<TextureRef> normalTexture;             // tangent space, linear
  std::optional<TextureRef> occlusionTexture;          // R channel, linear
  std::optional<TextureRef> emissiveTexture;           // sRGB
  std::optional<TextureRef> anisotropyTexture;         // KHR_materials_anisotropy (linear)
  AlphaMode alphaMode = AlphaMode::Opaque;
  float alphaCutoff = 0.5f;
  PendingMaterialExtensions pending;
};

struct ImportedMesh {
  std::string name;
  geometry::Mesh mesh;          // always has normals and tangents after loadModel()
  std::vector<glm::vec2> uvs1;  // a second UV set (glTF TEXCOORD_1); empty or one per position
  // Linear RGBA vertex colours multiplying the base colour (glTF COLOR_0, PLY red/green/blue/
  // alpha; alpha 1 where the file gives RGB); empty or one per position.
  std::vector<glm::vec4> colors;
  int material = -1;  // index into ImportedModel::materials; -1: none (OBJ faces before any usemtl)
  glm::mat4 worldFromObject{1.0f};
  bool hadNormals = false;   // the file gave normals for every vertex
  bool hadTangents = false;  // the file gave tangents for every vertex
};

struct ImportedModel {
  std::vector<ImportedMesh> meshes;
  std::vector<ImportedMaterial> materials;
  std::vector<ImageSource> images;
  std::vector<scene::Light> lights;        // KHR_lights_punctual, in world space
  std::vector<scene::FileCamera> cameras;  // every camera node, in depth-first order
  std::vector<std::string> warnings;       // each distinct warning once, in order
  geometry::Bounds bounds;                 // world space, over every mesh's transformed positions

  std::size_t triangleCount() const;
  std::size_t byteSize() const;  // bytes held by the meshes' arrays
};

// Loads a model, dispatching on the extension (.obj, .gltf, .glb, .ply, .stl, .off;
// case-insensitive),
// completes normals and tangents per `options`, and computes the bounds. Throws
// Error(BadInput) for an unknown extension, a file that cannot be read, malformed content,
// a file with no triangles, or a limit exceeded.
ImportedModel loadModel(const std::filesystem::path& file, const ImportOptions& options);

// Appends `message` to model.warnings unless it is already there; past kMaxWarnings
// distinct warnings only a final "further warnings suppressed" note is kept.
inline constexpr std::size_t kMaxWarnings = 64;
void addWarning(ImportedModel& model, std::string message);

class Budget;

// Phong/Blinn exponent n and microfacet roughness r (alpha = r^2, scene::Material's
// convention), matched through Beckmann's alpha = sqrt(2 / (n + 2)) (Walter et al. 2007,
// "Microfacet Models for Refraction", section 5.2), so that switching an imported material
// to another reflection model keeps its highlight about the same size.
float roughnessFromShininess(float shininess);  // n < 0 counts as 0
float shininessFromRoughness(float roughness);  // r <= 0.01 gives 2/1e-8 - 2, the sharpest

// What the parsers (obj.h, gltf.h) run on each mesh they build: normals per options.normals
// (`flatWhenMissing`: flat normals where the file has none, as glTF requires; otherwise
// angle-weighted ones split at options.creaseAngle), then tangents where missing
// (geometry::generateTangents, from mesh.uvs, or from uvs1 when `tangentsFromUvs1`).
// Charges the memory the new vertices take to `budget` (flat normals before allocating).
void completeMesh(ImportedMesh& mesh, const ImportOptions& options, bool flatWhenMissing, bool tangentsFromUvs1,
                  Budget& budget);

// The last step of every parser: the world-space bounds, and Error(BadInput) "<file>: the
// model has no triangles" for an empty model or one whose transformed positions overflow.
void finishModel(ImportedModel& model, const std::string& fileName);

}  // namespace shadelab::import
