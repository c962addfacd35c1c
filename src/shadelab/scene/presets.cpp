#include <shadelab/scene/presets.h>

#include <glm/vec3.hpp>

#include <array>

namespace shadelab::scene {

namespace {

struct ClassicEntry {
  std::string_view name;
  glm::vec3 ambient, diffuse, specular;
  float shininessFraction;  // the table's value; GL_SHININESS = 128 x this
};

// Mark J. Kilgard, teapots.c (Silicon Graphics, 1994; OpenGL Red Book / GLUT sample), as
// tabulated by F. Devernay, http://devernay.free.fr/cours/opengl/materials.html (copied in
// shared/data/reference-tables/opengl_materials_kilgard_teapots.csv). The numbers were
// display values fed straight to the fixed-function pipeline, which lit in whatever space
// the framebuffer held; we take them as linear reflectances, as that pipeline did (so they
// render darker here, after sRGB encoding, than on a 1994 monitor). Names: the table's, with
// '-' for ' '.
constexpr std::array<ClassicEntry, 24> kClassic = {{
    {"emerald", {0.0215f, 0.1745f, 0.0215f}, {0.07568f, 0.61424f, 0.07568f}, {0.633f, 0.727811f, 0.633f}, 0.6f},
    {"jade", {0.135f, 0.2225f, 0.1575f}, {0.54f, 0.89f, 0.63f}, {0.316228f, 0.316228f, 0.316228f}, 0.1f},
    {"obsidian", {0.05375f, 0.05f, 0.06625f}, {0.18275f, 0.17f, 0.22525f}, {0.332741f, 0.328634f, 0.346435f}, 0.3f},
    {"pearl", {0.25f, 0.20725f, 0.20725f}, {1.0f, 0.829f, 0.829f}, {0.296648f, 0.296648f, 0.296648f}, 0.088f},
    {"ruby", {0.1745f, 0.01175f, 0.01175f}, {0.61424f, 0.04136f, 0.04136f}, {0.727811f, 0.626959f, 0.626959f}, 0.6f},
    {"turquoise", {0.1f, 0.18725f, 0.1745f}, {0.396f, 0.74151f, 0.69102f}, {0.297254f, 0.30829f, 0.306678f}, 0.1f},
    {"brass",
     {0.329412f, 0.223529f, 0.027451f},
     {0.780392f, 0.568627f, 0.113725f},
     {0.992157f, 0.941176f, 0.807843f},
     0.21794872f},
    {"bronze", {0.2125f, 0.1275f, 0.054f}, {0.714f, 0.4284f, 0.18144f}, {0.393548f, 0.271906f, 0.166721f}, 0.2f},
    {"chrome", {0.25f, 0.25f, 0.25f}, {0.4f, 0.4f, 0.4f}, {0.774597f, 0.774597f, 0.774597f}, 0.6f},
    {"copper", {0.19125f, 0.0735f, 0.0225f}, {0.7038f, 0.27048f, 0.0828f}, {0.256777f, 0.137622f, 0.086014f}, 0.1f},
    {"gold", {0.24725f, 0.1995f, 0.0745f}, {0.75164f, 0.60648f, 0.22648f}, {0.628281f, 0.555802f, 0.366065f}, 0.4f},
    {"silver", {0.19225f, 0.19225f, 0.19225f}, {0.50754f, 0.50754f, 0.50754f}, {0.508273f, 0.508273f, 0.508273f}, 0.4f},
    {"black-plastic", {0.0f, 0.0f, 0.0f}, {0.01f, 0.01f, 0.01f}, {0.5f, 0.5f, 0.5f}, 0.25f},
    {"cyan-plastic",
     {0.0f, 0.1f, 0.06f},
     {0.0f, 0.50980392f, 0.50980392f},
     {0.50196078f, 0.50196078f, 0.50196078f},
     0.25f},
    {"green-plastic", {0.0f, 0.0f, 0.0f}, {0.1f, 0.35f, 0.1f}, {0.45f, 0.55f, 0.45f}, 0.25f},
    {"red-plastic", {0.0f, 0.0f, 0.0f}, {0.5f, 0.0f, 0.0f}, {0.7f, 0.6f, 0.6f}, 0.25f},
    {"white-plastic", {0.0f, 0.0f, 0.0f}, {0.55f, 0.55f, 0.55f}, {0.7f, 0.7f, 0.7f}, 0.25f},
    {"yellow-plastic", {0.0f, 0.0f, 0.0f}, {0.5f, 0.5f, 0.0f}, {0.6f, 0.6f, 0.5f}, 0.25f},
    {"black-rubber", {0.02f, 0.02f, 0.02f}, {0.01f, 0.01f, 0.01f}, {0.4f, 0.4f, 0.4f}, 0.078125f},
    {"cyan-rubber", {0.0f, 0.05f, 0.05f}, {0.4f, 0.5f, 0.5f}, {0.04f, 0.7f, 0.7f}, 0.078125f},
    {"green-rubber", {0.0f, 0.05f, 0.0f}, {0.4f, 0.5f, 0.4f}, {0.04f, 0.7f, 0.04f}, 0.078125f},
    {"red-rubber", {0.05f, 0.0f, 0.0f}, {0.5f, 0.4f, 0.4f}, {0.7f, 0.04f, 0.04f}, 0.078125f},
    {"white-rubber", {0.05f, 0.05f, 0.05f}, {0.5f, 0.5f, 0.5f}, {0.7f, 0.7f, 0.7f}, 0.078125f},
    {"yellow-rubber", {0.05f, 0.05f, 0.0f}, {0.5f, 0.5f, 0.4f}, {0.7f, 0.7f, 0.04f}, 0.078125f},
}};

struct MetalEntry {
  std::string_view name;
  glm::vec3 f0;  // linear RGB specular reflectance at normal incidence
};

// Linear F0 of metals: Real-Time Rendering, 4th ed. (Akenine-Moller et al. 2018), Table 9.2,
// as transcribed in shared/data/reference-tables/f0_reference.csv (from a third-party copy,
// not checked against the book; Unity's "Metal Reflectance" node agrees within 0.016).
constexpr std::array<MetalEntry, 9> kMetals = {{
    {"metal-gold", {1.000f, 0.782f, 0.344f}},
    {"metal-silver", {0.972f, 0.960f, 0.915f}},
    {"metal-copper", {0.955f, 0.638f, 0.538f}},
    {"metal-aluminium", {0.913f, 0.922f, 0.924f}},
    {"metal-iron", {0.562f, 0.565f, 0.578f}},
    {"metal-chromium", {0.549f, 0.556f, 0.554f}},
    {"metal-titanium", {0.542f, 0.497f, 0.449f}},
    {"metal-nickel", {0.660f, 0.609f, 0.526f}},
    {"metal-platinum", {0.673f, 0.637f, 0.585f}},
}};
constexpr float kMetalRoughness = 0.3f;

Material classic(const ClassicEntry& e) {
  Material m;
  m.model = shading::MODEL_PHONG;  // the thesis's model; teapots.c itself lit with Blinn-Phong
  m.ambient = e.ambient;
  m.diffuse = e.diffuse;
  m.specular = e.specular;
  m.shininess = e.shininessFraction * 128.0f;  // teapots.c: GL_SHININESS = shine * 128
  m.baseColor = e.diffuse;
  return m;
}

// A cook-torrance dielectric: reflectance 0.5 gives F0 = 0.16 * 0.5^2 = 0.04, the plastic /
// glass range of Hoffman 2010, Table 1 (0.03..0.05).
Material dielectric(glm::vec3 baseColor, float roughness) {
  Material m;
  m.model = shading::MODEL_COOK_TORRANCE;
  m.baseColor = baseColor;
  m.diffuse = baseColor;
  m.ambient = baseColor;
  m.metallic = 0.0f;
  m.roughness = roughness;
  m.reflectance = 0.5f;
  return m;
}

Material metal(glm::vec3 f0, float roughness) {
  Material m = dielectric(f0, roughness);
  m.metallic = 1.0f;
  return m;
}

struct NamedMaterial {
  std::string_view name;
  Material material;
};

// The physically based and special-purpose presets (our choices, not measured data).
std::vector<NamedMaterial> otherPresets() {
  const glm::vec3 grey(0.5f);
  std::vector<NamedMaterial> out;
  // The thesis's three surfaces, differing only in roughness.
  out.push_back({"ideal", dielectric(grey, 0.05f)});
  out.push_back({"medium-rough", dielectric(grey, 0.4f)});
  out.push_back({"rough", dielectric(grey, 0.8f)});
  out.push_back({"plastic", dielectric({0.8f, 0.05f, 0.05f}, 0.3f)});
  Material brushed = metal(kMetals[3].f0, 0.4f);  // aluminium
  brushed.anisotropy = 0.8f;                      // rougher along the tangent
  out.push_back({"brushed-aluminium", brushed});
  Material hair;
  hair.model = shading::MODEL_KAJIYA_KAY;
  hair.diffuse = {0.25f, 0.15f, 0.07f};
  hair.ambient = hair.diffuse;
  hair.baseColor = hair.diffuse;
  hair.specular = {0.3f, 0.3f, 0.3f};
  hair.shininess = 80.0f;
  out.push_back({"hair", hair});
  Material rubber;
  rubber.model = shading::MODEL_OREN_NAYAR;
  rubber.diffuse = {0.3f, 0.3f, 0.3f};
  rubber.ambient = rubber.diffuse;
  rubber.baseColor = rubber.diffuse;
  rubber.specular = glm::vec3(0.0f);
  rubber.roughness = 0.5f;  // Oren-Nayar sigma, radians (about 29 degrees)
  out.push_back({"rubber", rubber});
  return out;
}

}  // namespace

std::optional<Material> materialPreset(std::string_view name) {
  if (name == "default") return Material{};
  for (const ClassicEntry& e : kClassic)
    if (e.name == name) return classic(e);
  for (const MetalEntry& e : kMetals)
    if (e.name == name) return metal(e.f0, kMetalRoughness);
  for (const NamedMaterial& p : otherPresets())
    if (p.name == name) return p.material;
  return std::nullopt;
}

std::vector<std::string> presetNames() {
  std::vector<std::string> names{"default"};
  for (const ClassicEntry& e : kClassic) names.emplace_back(e.name);
  for (const MetalEntry& e : kMetals) names.emplace_back(e.name);
  for (const NamedMaterial& p : otherPresets()) names.emplace_back(p.name);
  return names;
}

std::optional<Material> lookUpMaterial(const Scene& scene, std::string_view name) {
  if (name.empty()) return materialPreset("default");
  if (auto it = scene.materials.find(std::string(name)); it != scene.materials.end()) return it->second;
  return materialPreset(name);
}

}  // namespace shadelab::scene
