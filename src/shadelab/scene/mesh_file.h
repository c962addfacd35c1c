// Meshes from model files. The scene layer cannot read OBJ or glTF itself (the import layer
// sits above it and uses the scene's types), so prepareScene takes a MeshFileLoader: the
// import layer provides one (import::ModelLibrary::loader()); without one, a scene that
// names a file is refused.
#pragma once

#include <shadelab/core/texture.h>
#include <shadelab/geometry/mesh.h>
#include <shadelab/scene/scene.h>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace shadelab::scene {

// glTF 2.0 alphaMode (specification 3.9.4); OBJ materials with d < 1 are Blend.
enum class AlphaMode { Opaque, Mask, Blend };

// One texture of a material, decoded and ready to sample (both backends sample it the same
// way: shaders/shading/texture.glsl computes the level of detail, core/texture.h filters).
struct TextureBinding {
  std::shared_ptr<const Texture> texture;  // linear RGBA mip chain; never null
  int texCoord = 0;                        // 0: mesh->uvs, 1: DrawItem::uvs1
  // KHR_texture_transform: the UV sampled is (uvTransform * (u, v, 1)).xy; row 2 is (0, 0, 1).
  glm::mat3 uvTransform{1.0f};
  Wrap wrapS = Wrap::Repeat;
  Wrap wrapT = Wrap::Repeat;
  float scale = 1.0f;  // normal maps: their scale; occlusion: occlusionTexture.strength
};

// A material's textures; each multiplies the factor the Material holds (glTF 2.0
// specification 3.9): base colour (RGB x baseColor, diffuse and ambient; A x opacity),
// metallic-roughness (B x metallic, G x roughness), a tangent-space normal map, occlusion
// (R, applied to ambient light only) and emissive (RGB x emissive); the cook-torrance layers'
// KHR_materials_clearcoat (R x clearcoat, G x clearcoatRoughness, the coat's own normal map)
// and KHR_materials_specular (A x specularWeight, RGB x specularColor); KHR_materials_sheen's
// (RGB x sheenColor, A x sheenRoughness). An absent slot (or a
// texture that failed to decode: the loader warns) leaves the flat factor.
struct MaterialTextures {
  std::optional<TextureBinding> baseColor;
  std::optional<TextureBinding> metallicRoughness;
  std::optional<TextureBinding> normal;
  std::optional<TextureBinding> occlusion;
  std::optional<TextureBinding> emissive;
  std::optional<TextureBinding> clearcoat;           // R
  std::optional<TextureBinding> clearcoatRoughness;  // G
  std::optional<TextureBinding> clearcoatNormal;     // tangent space, with its scale
  std::optional<TextureBinding> specular;            // A
  std::optional<TextureBinding> specularColor;       // RGB (decoded from sRGB)
  std::optional<TextureBinding> sheenColor;          // RGB (decoded from sRGB)
  std::optional<TextureBinding> sheenRoughness;      // A
  AlphaMode alphaMode = AlphaMode::Opaque;
  float alphaCutoff = 0.5f;  // Mask: alpha below it is discarded

  // Every slot, in declaration order (the GL backend's texture units follow it).
  static constexpr std::optional<TextureBinding> MaterialTextures::*kSlots[] = {
      &MaterialTextures::baseColor,          &MaterialTextures::metallicRoughness, &MaterialTextures::normal,
      &MaterialTextures::occlusion,          &MaterialTextures::emissive,          &MaterialTextures::clearcoat,
      &MaterialTextures::clearcoatRoughness, &MaterialTextures::clearcoatNormal,   &MaterialTextures::specular,
      &MaterialTextures::specularColor,      &MaterialTextures::sheenColor,        &MaterialTextures::sheenRoughness};

  bool empty() const {
    for (auto slot : kSlots)
      if (this->*slot) return false;
    return true;
  }
};

// One mesh of a model file, with normals and tangents complete (the loader applies the
// format's rules and the object's `normals` setting).
struct MeshFilePart {
  std::string name;
  std::shared_ptr<const geometry::Mesh> mesh;
  glm::mat4 objectFromPart{1.0f};    // the file's node hierarchy
  std::optional<Material> material;  // the file's; used unless the object names one
  // The file material's textures (null: none); dropped when the object names a material.
  std::shared_ptr<const MaterialTextures> textures = nullptr;
  // A second UV set (glTF TEXCOORD_1), one per position; null when the file has none.
  std::shared_ptr<const std::vector<glm::vec2>> uvs1 = nullptr;
  // Linear RGBA vertex colours (glTF COLOR_0), one per position; null when the file has none.
  std::shared_ptr<const std::vector<glm::vec4>> colors = nullptr;
};

class RenderBudget;

// path (resolved against the scene file's folder), normals setting, crease angle (degrees),
// and the render's budget (scene/budget.h), which the loader charges the file's triangles
// (each time) and bytes (once per render) to.
using MeshFileLoader =
    std::function<std::vector<MeshFilePart>(const std::filesystem::path&, NormalMode, float, RenderBudget&)>;

}  // namespace shadelab::scene
