#include <shadelab/import/model_library.h>

#include <shadelab/core/error.h>
#include <shadelab/import/model_scene.h>
#include <shadelab/import/texture.h>
#include <shadelab/scene/budget.h>
#include <shadelab/scene/framing.h>

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <set>

namespace shadelab::import {

namespace fs = std::filesystem;

namespace {

// Decodes the images a model's materials use, each (image, colour space, mipmaps) once per
// library (an image file shared by several materials or models is decoded once: K
// references to one 6000x6000 PNG cost one decode); a decode failure becomes a warning and
// the slot is left out (the flat factor renders). Within a render each texture's bytes are
// charged to its budget once; a budget exceeded is an error, not a warning.
class TextureDecoder {
 public:
  using Cache = std::map<std::tuple<std::string, bool, bool>, std::shared_ptr<const Texture>>;

  TextureDecoder(const ImportedModel& model, const std::string& modelKey, const ImportLimits& limits, Cache& cache,
                 std::vector<std::string>& warnings)
      : m_model(model), m_modelKey(modelKey), m_limits(limits), m_cache(cache), m_warnings(warnings) {}

  std::optional<scene::TextureBinding> bind(const std::optional<TextureRef>& ref, const std::string& material,
                                            const char* slot) {
    if (!ref || ref->image < 0 || std::size_t(ref->image) >= m_model.images.size()) return std::nullopt;
    const ImageSource& image = m_model.images[std::size_t(ref->image)];
    std::string source;  // what identifies the image: its file, or its place in this model
    if (!image.file.empty()) {
      std::error_code ec;
      const fs::path canonical = fs::weakly_canonical(image.file, ec);
      source = (ec ? image.file : canonical).string();
    } else {
      source = m_modelKey + "#image" + std::to_string(ref->image);
    }
    const auto key = std::make_tuple(source, ref->colorSpace == ColorSpace::Srgb, ref->mipmaps);
    auto it = m_cache.find(key);
    if (it == m_cache.end()) {
      std::shared_ptr<const Texture> decoded;
      try {
        decoded = std::make_shared<const Texture>(loadTexture(image, ref->colorSpace, m_limits, ref->mipmaps));
        if (m_limits.render) m_limits.render->markCharged(decoded.get());  // charged while decoding
      } catch (const scene::BudgetExceeded&) {
        throw;
      } catch (const Error& e) {
        m_warnings.push_back(std::string(e.what()) + "; material '" + material + "' renders its " + slot +
                             " with the flat factor");
      }
      it = m_cache.emplace(key, std::move(decoded)).first;
    } else if (it->second && m_limits.render) {
      m_limits.render->chargeBytesOnce(it->second.get(), it->second->byteSize(), source);
    }
    if (!it->second) return std::nullopt;
    scene::TextureBinding b;
    b.texture = it->second;
    b.texCoord = ref->texCoord;
    b.uvTransform = ref->transform.matrix();
    b.wrapS = ref->wrapS;
    b.wrapT = ref->wrapT;
    b.scale = ref->scale;
    return b;
  }

  // The material's textures; null when it has none and is opaque (the flat path).
  std::shared_ptr<const scene::MaterialTextures> textures(const ImportedMaterial& m) {
    auto t = std::make_shared<scene::MaterialTextures>();
    t->baseColor = bind(m.baseColorTexture, m.name, "base colour");
    t->metallicRoughness = bind(m.metallicRoughnessTexture, m.name, "metallic-roughness");
    t->normal = bind(m.normalTexture, m.name, "normal map");
    t->occlusion = bind(m.occlusionTexture, m.name, "occlusion");
    t->emissive = bind(m.emissiveTexture, m.name, "emission");
    if (const auto& coat = m.pending.clearcoat) {
      t->clearcoat = bind(coat->texture, m.name, "clearcoat");
      t->clearcoatRoughness = bind(coat->roughnessTexture, m.name, "clearcoat roughness");
      t->clearcoatNormal = bind(coat->normalTexture, m.name, "clearcoat normal map");
    }
    if (const auto& specular = m.pending.specular) {
      t->specular = bind(specular->texture, m.name, "specular weight");
      t->specularColor = bind(specular->colorTexture, m.name, "specular colour");
    }
    if (const auto& sheen = m.pending.sheen) {
      t->sheenColor = bind(sheen->colorTexture, m.name, "sheen colour");
      t->sheenRoughness = bind(sheen->roughnessTexture, m.name, "sheen roughness");
    }
    t->alphaMode = m.alphaMode;
    t->alphaCutoff = m.alphaCutoff;
    if (t->empty() && m.alphaMode != AlphaMode::Mask) return nullptr;
    return t;
  }

 private:
  const ImportedModel& m_model;
  const std::string& m_modelKey;
  const ImportLimits& m_limits;
  Cache& m_cache;
  std::vector<std::string>& m_warnings;
};

// What a loaded model holds: its meshes' bytes (each mesh once) and triangles (each part).
void measure(LoadedModel& model) {
  std::set<const void*> seen;
  for (const scene::MeshFilePart& p : model.parts) {
    model.triangles += p.mesh->triangleCount();
    if (seen.insert(p.mesh.get()).second) model.meshBytes += p.mesh->byteSize();
    if (p.uvs1 && seen.insert(p.uvs1.get()).second) model.meshBytes += p.uvs1->size() * sizeof(glm::vec2);
    if (p.colors && seen.insert(p.colors.get()).second) model.meshBytes += p.colors->size() * sizeof(glm::vec4);
  }
}

// A model loaded before (for this render or an earlier one) costs this render its triangles
// again and its meshes' and textures' bytes once.
void chargeCached(const LoadedModel& model, scene::RenderBudget& render, const std::string& file) {
  render.chargeTriangles(model.triangles, file + ": the model");
  render.chargeBytesOnce(&model, model.meshBytes, file + ": the model's meshes");
  for (const scene::MeshFilePart& p : model.parts) {
    if (!p.textures) continue;
    for (const auto slot : scene::MaterialTextures::kSlots)
      if (const auto& b = (*p.textures).*slot)
        render.chargeBytesOnce(b->texture.get(), b->texture->byteSize(), file + ": a texture");
  }
}

}  // namespace

ModelLibrary::ModelLibrary(ImportOptions options, std::function<void(const std::string&)> warn)
    : m_options(std::move(options)), m_warn(std::move(warn)) {}

const LoadedModel& ModelLibrary::load(const fs::path& file, scene::NormalMode normals, float creaseAngle,
                                      scene::RenderBudget* render) {
  std::error_code ec;
  fs::path key = fs::weakly_canonical(file, ec);
  if (ec) key = file;
  const auto id = std::make_tuple(key.string(), int(normals), creaseAngle);
  auto it = m_models.find(id);
  if (it != m_models.end()) {
    if (render) chargeCached(it->second, *render, file.string());
    return it->second;
  }

  ImportOptions options = m_options;
  options.normals = normals;
  options.creaseAngle = creaseAngle;
  options.limits.render = render;
  const std::uint64_t before = render ? render->bytes() : 0;
  ImportedModel model = loadModel(file, options);
  LoadedModel out;
  out.bounds = model.bounds;
  out.lights = model.lights;
  out.cameras = model.cameras;
  out.warnings = model.warnings;
  // The file's text and the loader's scratch are freed: the render keeps paying only for
  // the meshes (measured below); the textures are charged as they are decoded.
  std::vector<ImportedMesh> meshes = std::move(model.meshes);
  for (ImportedMesh& m : meshes) {
    scene::MeshFilePart part;
    part.name = m.name;
    part.objectFromPart = m.worldFromObject;
    if (m.uvs1.size() == m.mesh.positions.size())
      part.uvs1 = std::make_shared<const std::vector<glm::vec2>>(std::move(m.uvs1));
    if (m.colors.size() == m.mesh.positions.size())
      part.colors = std::make_shared<const std::vector<glm::vec4>>(std::move(m.colors));
    part.mesh = std::make_shared<const geometry::Mesh>(std::move(m.mesh));
    out.parts.push_back(std::move(part));
  }
  measure(out);
  if (render) {
    const std::uint64_t charged = render->bytes() - before;
    if (charged > out.meshBytes) render->refundBytes(charged - out.meshBytes);
    else render->chargeBytes(out.meshBytes - charged, file.string() + ": the model's meshes");
  }
  const std::string modelKey = key.string();
  TextureDecoder decoder(model, modelKey, options.limits, m_textures, out.warnings);
  std::vector<std::shared_ptr<const scene::MaterialTextures>> textures;
  for (const ImportedMaterial& m : model.materials) textures.push_back(decoder.textures(m));
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const int material = meshes[i].material;
    if (material >= 0 && std::size_t(material) < model.materials.size()) {
      out.parts[i].material = model.materials[std::size_t(material)].material;
      out.parts[i].textures = textures[std::size_t(material)];
    }
  }
  // Named once: the loaders' warnings mostly begin with the file (and line) already.
  if (m_warn)
    for (const std::string& w : out.warnings)
      m_warn(w.rfind(file.string() + ":", 0) == 0 ? w : file.string() + ": " + w);
  LoadedModel& stored = m_models.emplace(id, std::move(out)).first->second;
  if (render) render->markCharged(&stored);
  return stored;
}

scene::MeshFileLoader ModelLibrary::loader() {
  return [this](const fs::path& file, scene::NormalMode normals, float crease, scene::RenderBudget& render) {
    return load(file, normals, crease, &render).parts;
  };
}

scene::Scene ModelLibrary::sceneFor(const fs::path& file, int width, int height) {
  const LoadedModel& model = load(file, m_options.normals, m_options.creaseAngle);
  scene::Scene s;
  // The file's first camera (its aspect ratio shaping the image), else automatic framing.
  scene::ImageSize size{width, height, false, false};
  s.camera = scene::resolveCameras({}, model.bounds, model.cameras, size).front();
  s.render.width = size.width;
  s.render.height = size.height;
  s.lights = modelLights(model.lights, s.camera);
  if (model.lights.size() > std::size_t(scene::kMaxLights) && m_warn)
    m_warn(file.string() + ": " + std::to_string(model.lights.size()) + " lights; the first " +
           std::to_string(scene::kMaxLights) + " are used");
  scene::Object o;
  o.name = file.stem().string();
  o.mesh = scene::FileMeshSpec{file};
  o.normals = m_options.normals;
  o.creaseAngle = m_options.creaseAngle;
  s.objects.push_back(o);  // no material: each part keeps the file's
  s.sourceFile = file;
  return s;
}

scene::PreparedScene ModelLibrary::prepare(const scene::Scene& scene) {
  return scene::prepareScene(scene, loader(),
                             scene::RenderLimits{m_options.limits.maxTriangles, m_options.limits.maxBytes});
}

bool isModelFile(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".obj" || ext == ".gltf" || ext == ".glb" || ext == ".ply" || ext == ".stl" || ext == ".off";
}

}  // namespace shadelab::import
