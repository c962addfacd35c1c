// The material side of a glTF file (import/gltf.h): images (spec 3.8.3), textures and
// samplers (3.8), materials (3.9) and the material extensions shadelab reads. Internal to
// the import layer.
#pragma once

#include <shadelab/import/budget.h>
#include <shadelab/import/gltf_buffers.h>
#include <shadelab/import/gltf_document.h>
#include <shadelab/import/model.h>

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace shadelab::import::gltf {

class MaterialReader {
 public:
  // `ignoredExtensions` collects the extensions already warned about (shared with the rest
  // of the parser, so that each is named once).
  MaterialReader(const Document& doc, const Buffers& buffers, Budget& budget, std::filesystem::path root,
                 ImportedModel& model, std::set<std::string>& ignoredExtensions)
      : m_doc(doc),
        m_buffers(buffers),
        m_budget(budget),
        m_root(std::move(root)),
        m_model(model),
        m_ignoredExtensions(ignoredExtensions) {}

  // `images` into model.images; a missing external image is a warning and is left out (the
  // materials using it render their flat factors).
  void readImages();
  // `materials` into model.materials, in file order.
  void readMaterials();
  // The index in model.materials of glTF's default material (spec 3.9.6: metallic-roughness
  // with every default: base colour 1, metallic 1, roughness 1), appended at the first call;
  // for primitives without a material.
  int defaultMaterial();

 private:
  ImportedMaterial material(const json& m, const std::string& path, const std::string& fallbackName);
  void readPending(ImportedMaterial& out, const std::string& name, const json& extension, const std::string& path);
  std::optional<TextureRef> textureInfo(const json& m, const char* key, const std::string& parent, ColorSpace space,
                                        const char* scaleKey = nullptr);

  const Document& m_doc;
  const Buffers& m_buffers;
  Budget& m_budget;
  std::filesystem::path m_root;
  ImportedModel& m_model;
  std::set<std::string>& m_ignoredExtensions;
  std::vector<int> m_imageMap;  // images[i] -> index into model.images; -1 when missing
  int m_defaultMaterial = -1;
};

}  // namespace shadelab::import::gltf
