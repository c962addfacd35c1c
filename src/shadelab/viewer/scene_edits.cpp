#include <shadelab/viewer/scene_edits.h>

#include <shadelab/core/error.h>

#include <algorithm>

namespace shadelab::viewer {

namespace {

std::string objectLabel(const scene::Scene& s, std::size_t j) {
  const std::string path = "objects[" + std::to_string(j) + "]";
  return s.objects[j].name.empty() ? path : path + " ('" + s.objects[j].name + "')";
}

// A materials key not taken yet: `base`, then base-2, base-3, ...
std::string freeMaterialName(const scene::Scene& s, const std::string& base) {
  if (!s.materials.count(base)) return base;
  for (int n = 2;; ++n) {
    const std::string name = base + "-" + std::to_string(n);
    if (!s.materials.count(name)) return name;
  }
}

}  // namespace

SceneToSave sceneWithEdits(const scene::Scene& loaded, const std::vector<scene::Material>& loadedMaterials,
                           const scene::PreparedScene& edited, const ViewState& view) {
  SHADELAB_ASSERT(loadedMaterials.size() == edited.items.size(),
                  "viewer::sceneWithEdits(): one loaded material per item");
  SceneToSave out{loaded, {}};
  scene::Scene& s = out.scene;
  s.camera = view.camera;
  s.lights = edited.lights;
  s.render.background = view.background;
  s.render.exposure = view.exposure;
  s.render.samples = view.samples;
  const bool exactShownAsPhong =
      loaded.render.shading == scene::Shading::Exact && view.shading == scene::Shading::Phong;
  if (!exactShownAsPhong) s.render.shading = view.shading;
  s.render.interpolation = view.interpolation;

  // Each object's edited material, when its items agree on one.
  std::vector<std::optional<scene::Material>> editedMaterial(s.objects.size());
  for (std::size_t j = 0; j < s.objects.size(); ++j) {
    std::vector<std::size_t> items;
    for (std::size_t i = 0; i < edited.items.size(); ++i)
      if (edited.items[i].object == j) items.push_back(i);
    const bool changed = std::any_of(items.begin(), items.end(),
                                     [&](std::size_t i) { return !(edited.items[i].material == loadedMaterials[i]); });
    if (!changed) continue;
    const scene::Material& m = edited.items[items.front()].material;
    if (!std::all_of(items.begin(), items.end(), [&](std::size_t i) { return edited.items[i].material == m; })) {
      out.unsaved.push_back(objectLabel(s, j) +
                            ": its parts' materials were edited apart, and a scene object has one material");
      continue;
    }
    if (s.objects[j].material.empty() &&
        std::any_of(items.begin(), items.end(), [&](std::size_t i) { return edited.items[i].textures != nullptr; })) {
      out.unsaved.push_back(objectLabel(s, j) +
                            ": its material is the model file's, with textures, which a scene material would replace");
      continue;
    }
    editedMaterial[j] = m;
  }
  // Entries made for edits, so that objects that shared a material and were edited alike
  // share the new one: (the material name they were loaded with, the edit, the new key).
  struct NewEntry {
    std::string loadedName;
    scene::Material material;
    std::string key;
  };
  std::vector<NewEntry> made;
  for (std::size_t j = 0; j < s.objects.size(); ++j) {
    if (!editedMaterial[j]) continue;
    scene::Object& o = s.objects[j];
    const scene::Material& m = *editedMaterial[j];
    // The object's own entry, unless another object uses it and does not end up with `m`.
    bool ownEntry = !o.material.empty() && loaded.materials.count(o.material) > 0;
    for (std::size_t k = 0; k < s.objects.size() && ownEntry; ++k)
      if (k != j && loaded.objects[k].material == loaded.objects[j].material)
        ownEntry = editedMaterial[k] && *editedMaterial[k] == m;
    std::string key = ownEntry ? loaded.objects[j].material : "";
    for (const NewEntry& e : made)
      if (key.empty() && !loaded.objects[j].material.empty() && e.loadedName == loaded.objects[j].material &&
          e.material == m)
        key = e.key;
    if (key.empty()) {
      key = freeMaterialName(s, o.name.empty() ? "object-" + std::to_string(j) : o.name);
      made.push_back({loaded.objects[j].material, m, key});
    }
    s.materials[key] = m;
    o.material = key;
  }
  return out;
}

}  // namespace shadelab::viewer
