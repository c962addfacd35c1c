#include <shadelab/import/gltf_materials.h>

#include <shadelab/import/paths.h>

#include <glm/common.hpp>
#include <glm/trigonometric.hpp>

#include <system_error>

namespace shadelab::import::gltf {

namespace fs = std::filesystem;

namespace {

Wrap wrapMode(std::int64_t v) {
  return v == 33071 ? Wrap::ClampToEdge : v == 33648 ? Wrap::MirroredRepeat : Wrap::Repeat;
}

}  // namespace

void MaterialReader::readImages() {
  const json& images = m_doc.array("images");
  const std::string& file = m_doc.fileName();
  m_imageMap.assign(images.size(), -1);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const std::string path = element("images", i);
    const json& img = m_doc.objectAt(images, i, "images");
    ImageSource out;
    out.name = m_doc.string(img, "name", path);
    out.mimeType = m_doc.string(img, "mimeType", path);
    const json* uri = m_doc.find(img, "uri");
    const int bv = m_doc.index(img, "bufferView", path, "bufferViews", false);
    if (uri) {
      if (!uri->is_string()) m_doc.fail(member(path, "uri"), "expected a string, got " + kindOf(*uri));
      const std::string u = uri->get<std::string>();
      const std::string ctx = file + ": " + member(path, "uri");
      if (isDataUri(u)) {
        m_budget.chargeBytes(u.size() / 4 * 3, member(path, "uri"));
        out.encoded = decodeDataUri(u, out.mimeType, ctx);
      } else {
        out.file = resolveInside(m_root, percentDecode(u, ctx), ctx);
        std::error_code ec;
        if (!fs::is_regular_file(out.file, ec)) {
          addWarning(m_model, ctx + ": '" + u + "' not found; materials using it render with their flat colour");
          continue;
        }
        if (out.name.empty()) out.name = u;
      }
    } else if (bv >= 0) {
      const std::span<const unsigned char> bytes = m_buffers.viewBytes(bv);
      m_budget.chargeBytes(bytes.size(), path);
      out.encoded.assign(bytes.begin(), bytes.end());
    } else {
      m_doc.fail(path, "needs a 'uri' or a 'bufferView'");
    }
    m_imageMap[i] = int(m_model.images.size());
    m_model.images.push_back(std::move(out));
  }
}

// A textureInfo (spec 5.30): its texture, sampler and KHR_texture_transform; nullopt (with
// a warning) when its image is missing or not decodable by us.
std::optional<TextureRef> MaterialReader::textureInfo(const json& m, const char* key, const std::string& parent,
                                                      ColorSpace space, const char* scaleKey) {
  const json* info = m_doc.findObject(m, key, parent);
  if (!info) return std::nullopt;
  const std::string& file = m_doc.fileName();
  const std::string path = member(parent, key);
  TextureRef ref;
  ref.colorSpace = space;
  const int t = m_doc.index(*info, "index", path, "textures", true);
  ref.texCoord = int(m_doc.integer(*info, "texCoord", path).value_or(0));
  if (scaleKey) ref.scale = m_doc.number(*info, scaleKey, path, 1.0f);
  const std::string tpath = element("textures", std::size_t(t));
  const json& tex = m_doc.objectAt(m_doc.array("textures"), std::size_t(t), "textures");
  const int source = m_doc.index(tex, "source", tpath, "images", false);
  if (source < 0) {
    addWarning(m_model, file + ": " + tpath + " has no core 'source' image (KHR_texture_basisu or similar); " + path +
                            " is dropped");
    return std::nullopt;
  }
  if (m_imageMap[std::size_t(source)] < 0) return std::nullopt;  // warned in readImages()
  ref.image = m_imageMap[std::size_t(source)];
  const int sampler = m_doc.index(tex, "sampler", tpath, "samplers", false);
  if (sampler >= 0) {
    const std::string spath = element("samplers", std::size_t(sampler));
    const json& s = m_doc.objectAt(m_doc.array("samplers"), std::size_t(sampler), "samplers");
    ref.wrapS = wrapMode(m_doc.integer(s, "wrapS", spath, 0, 65535).value_or(10497));
    ref.wrapT = wrapMode(m_doc.integer(s, "wrapT", spath, 0, 65535).value_or(10497));
    const auto minFilter = m_doc.integer(s, "minFilter", spath, 0, 65535);
    ref.mipmaps = !minFilter || *minFilter >= 9984;
  }
  if (const json* ext = m_doc.findObject(*info, "extensions", path)) {
    const std::string epath = member(path, "extensions");
    if (const json* tt = m_doc.findObject(*ext, "KHR_texture_transform", epath)) {
      const std::string ttp = member(epath, "KHR_texture_transform");
      ref.transform.offset = m_doc.numbers<2>(*tt, "offset", ttp, glm::vec2(0.0f));
      ref.transform.rotation = m_doc.number(*tt, "rotation", ttp, 0.0f);
      ref.transform.scale = m_doc.numbers<2>(*tt, "scale", ttp, glm::vec2(1.0f));
      ref.texCoord = int(m_doc.integer(*tt, "texCoord", ttp).value_or(ref.texCoord));
    }
  }
  if (ref.texCoord > 1) {
    addWarning(m_model, file + ": " + path + " uses TEXCOORD_" + std::to_string(ref.texCoord) +
                            "; only sets 0 and 1 are kept, the texture is dropped");
    return std::nullopt;
  }
  return ref;
}

void MaterialReader::readMaterials() {
  const json& materials = m_doc.array("materials");
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const std::string path = element("materials", i);
    const json& m = m_doc.objectAt(materials, i, "materials");
    m_model.materials.push_back(material(m, path, "material" + std::to_string(i)));
  }
}

int MaterialReader::defaultMaterial() {
  if (m_defaultMaterial < 0) {
    // Spec 3.9.6: "a material with no properties specified"; every default applies.
    m_defaultMaterial = int(m_model.materials.size());
    m_model.materials.push_back(material(json::object(), "(default material)", "default"));
  }
  return m_defaultMaterial;
}

ImportedMaterial MaterialReader::material(const json& m, const std::string& path, const std::string& fallbackName) {
  const std::string& file = m_doc.fileName();
  ImportedMaterial out;
  out.name = m_doc.string(m, "name", path, fallbackName);
  scene::Material& mat = out.material;
  mat.model = shading::MODEL_COOK_TORRANCE;
  glm::vec4 base(1.0f);
  float metallic = 1.0f, roughness = 1.0f;
  if (const json* pbr = m_doc.findObject(m, "pbrMetallicRoughness", path)) {
    const std::string pp = member(path, "pbrMetallicRoughness");
    base = m_doc.numbers<4>(*pbr, "baseColorFactor", pp, glm::vec4(1.0f), 0.0f, 1.0f);
    metallic = m_doc.number(*pbr, "metallicFactor", pp, 1.0f, 0.0f, 1.0f);
    roughness = m_doc.number(*pbr, "roughnessFactor", pp, 1.0f, 0.0f, 1.0f);
    out.baseColorTexture = textureInfo(*pbr, "baseColorTexture", pp, ColorSpace::Srgb);
    out.metallicRoughnessTexture = textureInfo(*pbr, "metallicRoughnessTexture", pp, ColorSpace::Linear);
  }
  out.normalTexture = textureInfo(m, "normalTexture", path, ColorSpace::Linear, "scale");
  out.occlusionTexture = textureInfo(m, "occlusionTexture", path, ColorSpace::Linear, "strength");
  out.emissiveTexture = textureInfo(m, "emissiveTexture", path, ColorSpace::Srgb);
  glm::vec3 emissive = m_doc.numbers<3>(m, "emissiveFactor", path, glm::vec3(0.0f), 0.0f, 1.0f);
  const std::string alpha = m_doc.string(m, "alphaMode", path, "OPAQUE");
  if (alpha == "OPAQUE") out.alphaMode = AlphaMode::Opaque;
  else if (alpha == "MASK") out.alphaMode = AlphaMode::Mask;
  else if (alpha == "BLEND") out.alphaMode = AlphaMode::Blend;
  else m_doc.fail(member(path, "alphaMode"), "'" + alpha + "' is not OPAQUE, MASK or BLEND");
  out.alphaCutoff = m_doc.number(m, "alphaCutoff", path, 0.5f, 0.0f);
  mat.doubleSided = m_doc.boolean(m, "doubleSided", path, false);
  if (const json* ext = m_doc.findObject(m, "extensions", path)) {
    const std::string ep = member(path, "extensions");
    for (auto it = ext->begin(); it != ext->end(); ++it) {
      const std::string& name = it.key();
      if (name == "KHR_materials_anisotropy") {
        const std::string ap = member(ep, "KHR_materials_anisotropy");
        if (!it->is_object()) m_doc.fail(ap, "expected an object, got " + kindOf(*it));
        mat.anisotropy = m_doc.number(*it, "anisotropyStrength", ap, 0.0f, 0.0f, 1.0f);
        mat.anisotropyRotation = glm::degrees(m_doc.number(*it, "anisotropyRotation", ap, 0.0f));
        out.anisotropyTexture = textureInfo(*it, "anisotropyTexture", ap, ColorSpace::Linear);
      } else if (name == "KHR_materials_emissive_strength") {
        const std::string sp = member(ep, "KHR_materials_emissive_strength");
        if (!it->is_object()) m_doc.fail(sp, "expected an object, got " + kindOf(*it));
        emissive *= m_doc.number(*it, "emissiveStrength", sp, 1.0f, 0.0f);
      } else if (name == "KHR_materials_ior" || name == "KHR_materials_specular" || name == "KHR_materials_unlit" ||
                 name == "KHR_materials_clearcoat" || name == "KHR_materials_sheen") {
        readPending(out, name, *it, member(ep, name.c_str()));
      } else if (m_ignoredExtensions.insert(name).second) {
        // Once per extension: extensionsUsed normally announced it already.
        addWarning(m_model, file + ": " + member(ep, name.c_str()) + " is ignored");
      }
    }
  }
  mat.baseColor = glm::vec3(base);
  mat.opacity = out.alphaMode == AlphaMode::Opaque ? 1.0f : base.w;
  mat.metallic = metallic;
  mat.roughness = roughness;
  mat.emissive = emissive;
  mat.reflectance = 0.5f;  // F0 = 0.04: the glTF dielectric (IOR 1.5)
  // KHR_materials_ior's F0 = ((ior - 1) / (ior + 1))^2 enters as a factor of the specular
  // colour, F0 / 0.04 (brdf.glsl's evalCookTorrance clamps the product as the extensions do).
  const PendingMaterialExtensions& pending = out.pending;
  const float ior = pending.ior.value_or(1.5f);
  const float iorF0 = ((ior - 1.0f) / (ior + 1.0f)) * ((ior - 1.0f) / (ior + 1.0f));
  mat.specularColor = (pending.specular ? pending.specular->colorFactor : glm::vec3(1.0f)) * (iorF0 / 0.04f);
  mat.specularWeight = pending.specular ? pending.specular->factor : 1.0f;
  // Their textures, and the sheen's below, multiply these factors per pixel (ModelLibrary
  // binds them, texture.glsl).
  if (pending.clearcoat) {
    mat.clearcoat = pending.clearcoat->factor;
    mat.clearcoatRoughness = pending.clearcoat->roughnessFactor;
  }
  if (pending.sheen) {  // KHR_materials_sheen: black (the default) turns the sheen off
    mat.sheenColor = pending.sheen->colorFactor;
    mat.sheenRoughness = pending.sheen->roughnessFactor;
  }
  // For the other reflection models: the same albedo, a Fresnel-at-normal specular colour
  // and the equivalent Blinn-Phong exponent.
  mat.diffuse = mat.baseColor * (1.0f - metallic);
  mat.ambient = mat.baseColor;
  mat.specular =
      glm::mix(glm::min(0.04f * mat.specularColor, glm::vec3(1.0f)) * mat.specularWeight, mat.baseColor, metallic);
  mat.shininess = shininessFromRoughness(roughness);
  if (pending.unlit) mat.model = shading::MODEL_UNLIT;  // the base colour (and its texture) as is
  m_budget.chargeBytes(sizeof(ImportedMaterial), path);
  return out;
}

// The material extensions of PendingMaterialExtensions, with their specifications' ranges
// and defaults (KHR_materials_ior: "a value of 0 is allowed" besides [1, inf)).
void MaterialReader::readPending(ImportedMaterial& out, const std::string& name, const json& e,
                                 const std::string& path) {
  PendingMaterialExtensions& p = out.pending;
  if (!e.is_object()) m_doc.fail(path, "expected an object, got " + kindOf(e));
  if (name == "KHR_materials_ior") {
    const float ior = m_doc.number(e, "ior", path, 1.5f, 0.0f);
    if (ior != 0.0f && ior < 1.0f)
      m_doc.fail(member(path, "ior"), "is " + json(ior).dump() + "; expected 0 or at least 1");
    p.ior = ior;
  } else if (name == "KHR_materials_specular") {
    PendingMaterialExtensions::Specular s;
    s.factor = m_doc.number(e, "specularFactor", path, 1.0f, 0.0f, 1.0f);
    s.colorFactor = m_doc.numbers<3>(e, "specularColorFactor", path, glm::vec3(1.0f), 0.0f);
    s.texture = textureInfo(e, "specularTexture", path, ColorSpace::Linear);
    s.colorTexture = textureInfo(e, "specularColorTexture", path, ColorSpace::Srgb);
    p.specular = s;
  } else if (name == "KHR_materials_clearcoat") {
    PendingMaterialExtensions::Clearcoat c;
    c.factor = m_doc.number(e, "clearcoatFactor", path, 0.0f, 0.0f, 1.0f);
    c.roughnessFactor = m_doc.number(e, "clearcoatRoughnessFactor", path, 0.0f, 0.0f, 1.0f);
    c.texture = textureInfo(e, "clearcoatTexture", path, ColorSpace::Linear);
    c.roughnessTexture = textureInfo(e, "clearcoatRoughnessTexture", path, ColorSpace::Linear);
    c.normalTexture = textureInfo(e, "clearcoatNormalTexture", path, ColorSpace::Linear, "scale");
    p.clearcoat = c;
  } else if (name == "KHR_materials_sheen") {
    PendingMaterialExtensions::Sheen s;
    s.colorFactor = m_doc.numbers<3>(e, "sheenColorFactor", path, glm::vec3(0.0f), 0.0f, 1.0f);
    s.roughnessFactor = m_doc.number(e, "sheenRoughnessFactor", path, 0.0f, 0.0f, 1.0f);
    s.colorTexture = textureInfo(e, "sheenColorTexture", path, ColorSpace::Srgb);
    s.roughnessTexture = textureInfo(e, "sheenRoughnessTexture", path, ColorSpace::Linear);
    p.sheen = s;
  } else {
    p.unlit = true;
  }
}

}  // namespace shadelab::import::gltf
