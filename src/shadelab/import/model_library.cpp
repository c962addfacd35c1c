#include <shadelab/import/model_library.h>

#include <shadelab/core/error.h>
#include <shadelab/import/model_scene.h>
#include <shadelab/import/texture.h>
#include <shadelab/scene/framing.h>

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cctype>

namespace shadelab::import {

namespace fs = std::filesystem;

namespace {

// Decodes the images a model's materials use, each (image, colour space, mipmaps) once; a
// decode failure becomes a warning and the slot is left out (the flat factor renders).
class TextureDecoder {
 public:
  TextureDecoder(const ImportedModel& model, const ImportLimits& limits, std::vector<std::string>& warnings)
      : m_model(model), m_limits(limits), m_warnings(warnings) {}

  std::optional<scene::TextureBinding> bind(const std::optional<TextureRef>& ref, const std::string& material,
                                            const char* slot) {
    if (!ref || ref->image < 0 || std::size_t(ref->image) >= m_model.images.size()) return std::nullopt;
    const auto key = std::make_tuple(ref->image, ref->colorSpace == ColorSpace::Srgb, ref->mipmaps);
    auto it = m_decoded.find(key);
    if (it == m_decoded.end()) {
      std::shared_ptr<const Texture> decoded;
      try {
        decoded = std::make_shared<const Texture>(
            loadTexture(m_model.images[std::size_t(ref->image)], ref->colorSpace, m_limits, ref->mipmaps));
      } catch (const Error& e) {
        m_warnings.push_back(std::string(e.what()) + "; material '" + material + "' renders its " + slot +
                             " with the flat factor");
      }
      it = m_decoded.emplace(key, std::move(decoded)).first;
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
    t->alphaMode = m.alphaMode;
    t->alphaCutoff = m.alphaCutoff;
    if (t->empty() && m.alphaMode != AlphaMode::Mask) return nullptr;
    return t;
  }

 private:
  const ImportedModel& m_model;
  const ImportLimits& m_limits;
  std::vector<std::string>& m_warnings;
  std::map<std::tuple<int, bool, bool>, std::shared_ptr<const Texture>> m_decoded;
};

}  // namespace

ModelLibrary::ModelLibrary(ImportOptions options, std::function<void(const std::string&)> warn)
    : m_options(std::move(options)), m_warn(std::move(warn)) {}

const LoadedModel& ModelLibrary::load(const fs::path& file, scene::NormalMode normals, float creaseAngle) {
  std::error_code ec;
  fs::path key = fs::weakly_canonical(file, ec);
  if (ec) key = file;
  const auto id = std::make_tuple(key.string(), int(normals), creaseAngle);
  auto it = m_models.find(id);
  if (it != m_models.end()) return it->second;

  ImportOptions options = m_options;
  options.normals = normals;
  options.creaseAngle = creaseAngle;
  ImportedModel model = loadModel(file, options);
  LoadedModel out;
  out.bounds = model.bounds;
  out.lights = model.lights;
  out.cameras = model.cameras;
  out.warnings = model.warnings;
  TextureDecoder decoder(model, options.limits, out.warnings);
  std::vector<std::shared_ptr<const scene::MaterialTextures>> textures;
  for (const ImportedMaterial& m : model.materials) textures.push_back(decoder.textures(m));
  for (ImportedMesh& m : model.meshes) {
    scene::MeshFilePart part;
    part.name = m.name;
    part.objectFromPart = m.worldFromObject;
    if (m.material >= 0 && std::size_t(m.material) < model.materials.size()) {
      part.material = model.materials[std::size_t(m.material)].material;
      part.textures = textures[std::size_t(m.material)];
    }
    if (m.uvs1.size() == m.mesh.positions.size())
      part.uvs1 = std::make_shared<const std::vector<glm::vec2>>(std::move(m.uvs1));
    part.mesh = std::make_shared<const geometry::Mesh>(std::move(m.mesh));
    out.parts.push_back(std::move(part));
  }
  // Named once: the loaders' warnings mostly begin with the file (and line) already.
  if (m_warn)
    for (const std::string& w : out.warnings) m_warn(w.rfind(file.string() + ":", 0) == 0 ? w : file.string() + ": " + w);
  return m_models.emplace(id, std::move(out)).first->second;
}

scene::MeshFileLoader ModelLibrary::loader() {
  return [this](const fs::path& file, scene::NormalMode normals, float crease) {
    return load(file, normals, crease).parts;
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

scene::PreparedScene ModelLibrary::prepare(const scene::Scene& scene) { return scene::prepareScene(scene, loader()); }

bool isModelFile(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".obj" || ext == ".gltf" || ext == ".glb" || ext == ".ply" || ext == ".stl" || ext == ".off";
}

}  // namespace shadelab::import
