#include <shadelab/import/gltf.h>

#include <shadelab/core/error.h>
#include <shadelab/import/budget.h>
#include <shadelab/import/gltf_buffers.h>
#include <shadelab/import/gltf_document.h>
#include <shadelab/import/gltf_materials.h>
#include <shadelab/scene/framing.h>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <glm/trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

// The parser proper: extensions, lights, meshes and primitives, the node hierarchy and
// cameras. The JSON access is gltf_document.h, buffers and accessors gltf_buffers.h,
// images, textures and materials gltf_materials.h.

namespace shadelab::import {

namespace fs = std::filesystem;

namespace {

using gltf::element;
using gltf::json;
using gltf::kindOf;
using gltf::member;

constexpr float kPi = std::numbers::pi_v<float>;

// Bytes of DOM per byte of JSON text charged up front (nlohmann::json holds a 16-byte value
// per number, plus container overhead).
constexpr std::uint64_t kJsonDomFactor = 8;

const std::set<std::string>& supportedExtensions() {
  static const std::set<std::string> s = {
      "KHR_lights_punctual",   "KHR_materials_anisotropy", "KHR_materials_clearcoat", "KHR_materials_emissive_strength",
      "KHR_materials_ior",     "KHR_materials_sheen",      "KHR_materials_specular",  "KHR_materials_unlit",
      "KHR_texture_transform", "KHR_mesh_quantization"};
  return s;
}

struct NodeInstance {
  std::size_t node = 0;
  glm::mat4 world{1.0f};
};

class GltfParser {
 public:
  GltfParser(const fs::path& file, const ImportOptions& options)
      : m_file(file.string()),
        m_options(options),
        m_budget(options.limits, file.string()),
        m_doc(file.string()),
        m_buffers(m_doc, file.parent_path(), m_budget),
        m_materials(m_doc, m_buffers, m_budget, file.parent_path(), m_model, m_ignoredExtensions) {}

  ImportedModel parse(std::span<const std::byte> data) {
    const std::span<const unsigned char> bytes(reinterpret_cast<const unsigned char*>(data.data()), data.size());
    gltf::GlbChunks glb;
    if (gltf::isGlb(bytes)) {
      glb = gltf::readGlb(bytes, m_file);
    } else {
      glb.json = std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    }
    m_budget.chargeBytes(data.size() + kJsonDomFactor * glb.json.size(), "the JSON document");
    m_doc.parse(glb.json);
    readAsset();
    readExtensions();
    m_buffers.read(glb);
    m_materials.readImages();
    m_materials.readMaterials();
    readLights();
    m_meshCache.resize(m_doc.array("meshes").size());
    buildScene();
    finishModel(m_model, m_file);
    return std::move(m_model);
  }

 private:
  // ---- top level -----------------------------------------------------------------------

  void readAsset() {
    const json* asset = m_doc.findObject(m_doc.root(), "asset", "");
    if (!asset) m_doc.fail("asset", "is required (a glTF 2.0 file has an asset object with its version)");
    const json* v = m_doc.find(*asset, "version");
    if (!v || !v->is_string()) m_doc.fail("asset.version", "is required, a string such as \"2.0\"");
    const std::string version = v->get<std::string>();
    if (version.substr(0, 2) != "2.") m_doc.fail("asset.version", "is '" + version + "'; only glTF 2.x is supported");
    const std::string minVersion = m_doc.string(*asset, "minVersion", "asset");
    if (!minVersion.empty() && minVersion != "2.0")
      m_doc.fail("asset.minVersion", "is '" + minVersion + "'; this reader implements glTF 2.0");
  }

  void readExtensions() {
    if (const json* req = m_doc.findArray(m_doc.root(), "extensionsRequired", "")) {
      for (std::size_t i = 0; i < req->size(); ++i) {
        const json& e = (*req)[i];
        if (!e.is_string()) m_doc.fail(element("extensionsRequired", i), "expected a string, got " + kindOf(e));
        if (!supportedExtensions().count(e.get<std::string>())) {
          std::string supported;  // the set's order: sorted
          for (const std::string& name : supportedExtensions()) supported += (supported.empty() ? "" : ", ") + name;
          m_doc.fail(element("extensionsRequired", i), "required extension '" + e.get<std::string>() +
                                                           "' is not supported (supported: " + supported + ")");
        }
      }
    }
    if (const json* used = m_doc.findArray(m_doc.root(), "extensionsUsed", "")) {
      for (std::size_t i = 0; i < used->size(); ++i) {
        const json& e = (*used)[i];
        if (!e.is_string()) m_doc.fail(element("extensionsUsed", i), "expected a string, got " + kindOf(e));
        const std::string name = e.get<std::string>();
        if (supportedExtensions().count(name) || !m_ignoredExtensions.insert(name).second) continue;
        addWarning(m_model, m_file + ": extension '" + name + "' is ignored");
      }
    }
    if (const json* skins = m_doc.findArray(m_doc.root(), "skins", ""); skins && !skins->empty())
      addWarning(m_model, m_file + ": skins are ignored; meshes are drawn in their bind pose");
    if (const json* anims = m_doc.findArray(m_doc.root(), "animations", ""); anims && !anims->empty())
      addWarning(m_model, m_file + ": animations are ignored");
  }

  // ---- KHR_lights_punctual -----------------------------------------------------------

  void readLights() {
    const json* ext = m_doc.findObject(m_doc.root(), "extensions", "");
    if (!ext) return;
    const json* lp = m_doc.findObject(*ext, "KHR_lights_punctual", "extensions");
    if (!lp) return;
    const std::string base = "extensions.KHR_lights_punctual";
    const json* lights = m_doc.findArray(*lp, "lights", base);
    if (!lights) return;
    const std::string lpath = member(base, "lights");
    for (std::size_t i = 0; i < lights->size(); ++i) {
      const std::string path = element(lpath, i);
      const json& l = m_doc.objectAt(*lights, i, lpath);
      scene::Light out;
      const std::string type = m_doc.string(l, "type", path);
      if (type == "directional") out.type = shading::LIGHT_DIRECTIONAL;
      else if (type == "point") out.type = shading::LIGHT_POINT;
      else if (type == "spot") out.type = shading::LIGHT_SPOT;
      else m_doc.fail(member(path, "type"), "'" + type + "' is not directional, point or spot");
      out.color = m_doc.numbers<3>(l, "color", path, glm::vec3(1.0f), 0.0f, 1.0f);
      out.intensity = m_doc.number(l, "intensity", path, 1.0f, 0.0f);
      // Point and spot intensities are candela: illuminance falls off as 1/d^2.
      out.attenuation =
          out.type == shading::LIGHT_DIRECTIONAL ? glm::vec3(1.0f, 0.0f, 0.0f) : glm::vec3(0.0f, 0.0f, 1.0f);
      if (m_doc.find(l, "range")) {
        m_doc.number(l, "range", path, 0.0f, 0.0f);
        addWarning(m_model,
                   m_file + ": " + member(path, "range") + " is ignored (the falloff stays 1/d^2 without a cut-off)");
      }
      if (out.type == shading::LIGHT_SPOT) {
        const json* spot = m_doc.findObject(l, "spot", path);
        const std::string sp = member(path, "spot");
        const float kMaxCone = glm::radians(89.9f);
        float inner = spot ? m_doc.number(*spot, "innerConeAngle", sp, 0.0f, 0.0f, kPi / 2.0f) : 0.0f;
        float outer = spot ? m_doc.number(*spot, "outerConeAngle", sp, kPi / 4.0f, 0.0f, kPi / 2.0f) : kPi / 4.0f;
        if (inner >= outer) m_doc.fail(sp, "innerConeAngle must be less than outerConeAngle");
        // scene::Light cones are below 90 degrees (a hemisphere has no cone direction).
        if (outer > kMaxCone) {
          addWarning(m_model, m_file + ": " + member(sp, "outerConeAngle") + " of pi/2 is narrowed to 89.9 degrees");
          outer = kMaxCone;
          inner = std::min(inner, outer);
        }
        out.innerCone = glm::degrees(inner);
        out.outerCone = glm::degrees(outer);
      }
      m_lights.push_back(out);
    }
  }

  // ---- meshes (spec 3.7) -------------------------------------------------------------

  std::vector<ImportedMesh>& mesh(int meshIndex) {
    auto& slot = m_meshCache[std::size_t(meshIndex)];
    if (slot) return *slot;
    slot.emplace();
    const std::string path = element("meshes", std::size_t(meshIndex));
    const json& m = m_doc.objectAt(m_doc.array("meshes"), std::size_t(meshIndex), "meshes");
    const std::string name = m_doc.string(m, "name", path, "mesh" + std::to_string(meshIndex));
    const json* prims = m_doc.findArray(m, "primitives", path);
    if (!prims || prims->empty()) m_doc.fail(member(path, "primitives"), "is required and must not be empty");
    for (std::size_t p = 0; p < prims->size(); ++p) {
      const std::string pp = element(member(path, "primitives"), p);
      std::optional<ImportedMesh> prim = primitive(m_doc.objectAt(*prims, p, member(path, "primitives")), pp);
      if (!prim) continue;
      prim->name = prims->size() > 1 ? name + "#" + std::to_string(p) : name;
      // Generated tangents follow the UVs of the normal map, or of the coat's where the base
      // has none (KHR_materials_clearcoat: both should share one tangent space).
      bool normalMapOnUvs1 = false;
      if (prim->material >= 0) {
        const ImportedMaterial& mat = m_model.materials[std::size_t(prim->material)];
        const auto& coat = mat.pending.clearcoat;
        const std::optional<TextureRef>& map = mat.normalTexture || !coat ? mat.normalTexture : coat->normalTexture;
        normalMapOnUvs1 = map && map->texCoord == 1;
      }
      completeMesh(*prim, m_options, true, normalMapOnUvs1, m_budget);
      slot->push_back(std::move(*prim));
    }
    return *slot;
  }

  template <int N>
  std::vector<glm::vec<N, float>> attribute(const json& attrs, const char* key, const std::string& path,
                                            std::initializer_list<int> types, std::size_t expectedCount) {
    const int a = m_doc.index(attrs, key, path, "accessors", false);
    if (a < 0) return {};
    const std::string ap = member(path, key);
    const std::vector<float> flat = m_buffers.read<float>(a, N, types, ap);
    const std::size_t count = flat.size() / std::size_t(N);
    if (expectedCount != 0 && count != expectedCount)
      m_doc.fail(ap, "accessors[" + std::to_string(a) + "] has " + std::to_string(count) + " elements; POSITION has " +
                         std::to_string(expectedCount));
    std::vector<glm::vec<N, float>> out(count);
    for (std::size_t i = 0; i < count; ++i)
      for (int c = 0; c < N; ++c) {
        const float v = flat[i * std::size_t(N) + std::size_t(c)];
        if (!std::isfinite(v))
          m_doc.fail(ap, "element " + std::to_string(i) + " of accessors[" + std::to_string(a) + "] is not finite (" +
                             std::to_string(v) + ")");
        out[i][c] = v;
      }
    return out;
  }

  // COLOR_0 (glTF 2.0 specification 3.7.2.1, "Meshes"): VEC3 or VEC4, float or normalized
  // unsigned byte or short, linear RGB(A); VEC3 gets alpha 1.
  std::vector<glm::vec4> colors(const json& attrs, const std::string& path, std::size_t expectedCount) {
    const int a = m_doc.index(attrs, "COLOR_0", path, "accessors", false);
    if (a < 0) return {};
    const std::string cp = member(path, "COLOR_0");
    const std::string apath = element("accessors", std::size_t(a));
    const json& accessor = m_doc.objectAt(m_doc.array("accessors"), std::size_t(a), "accessors");
    const std::int64_t type = m_doc.integer(accessor, "componentType", apath).value_or(0);
    if (type != 5126 && !m_doc.boolean(accessor, "normalized", apath, false))
      m_doc.fail(cp, apath + " must be float or normalized unsigned byte or short");
    const std::string shape = m_doc.string(accessor, "type", apath);
    std::vector<glm::vec4> out;
    if (shape == "VEC4") {
      out = attribute<4>(attrs, "COLOR_0", path, {5121, 5123, 5126}, expectedCount);
    } else if (shape == "VEC3") {
      for (const glm::vec3& c : attribute<3>(attrs, "COLOR_0", path, {5121, 5123, 5126}, expectedCount))
        out.emplace_back(c, 1.0f);
    } else {
      m_doc.fail(cp, apath + " is " + shape + "; expected VEC3 or VEC4");
    }
    // Floats are clamped to [0, 1], the normalized types' range and the base colour's.
    for (glm::vec4& c : out) c = glm::clamp(c, glm::vec4(0.0f), glm::vec4(1.0f));
    return out;
  }

  std::optional<ImportedMesh> primitive(const json& prim, const std::string& path) {
    const int mode = int(m_doc.integer(prim, "mode", path, 0, 6).value_or(4));
    if (mode < 4) {
      addWarning(m_model, m_file + ": " + path + ": points and lines (mode " + std::to_string(mode) +
                              ") are not drawn; skipped");
      return std::nullopt;
    }
    const json* attrs = m_doc.findObject(prim, "attributes", path);
    if (!attrs) m_doc.fail(path, "'attributes' is required");
    const std::string ap = member(path, "attributes");
    if (!m_doc.find(*attrs, "POSITION")) m_doc.fail(ap, "POSITION is required");
    if (m_doc.find(prim, "targets")) addWarning(m_model, m_file + ": morph targets are ignored");
    for (auto it = attrs->begin(); it != attrs->end(); ++it) {
      const std::string& k = it.key();
      if (k.rfind("COLOR_", 0) == 0 && k != "COLOR_0")
        addWarning(m_model,
                   m_file + ": " + member(ap, k.c_str()) + " is ignored (only COLOR_0 multiplies the base colour)");
      if (k.rfind("JOINTS_", 0) == 0 || k.rfind("WEIGHTS_", 0) == 0)
        addWarning(m_model, m_file + ": skinning attributes are ignored");
    }
    // Float or KHR_mesh_quantization's integer types; the core spec's normalized types for UVs.
    const auto anyType = {5120, 5121, 5122, 5123, 5126};
    ImportedMesh out;
    geometry::Mesh& mesh = out.mesh;
    mesh.positions = attribute<3>(*attrs, "POSITION", ap, anyType, 0);
    const std::size_t n = mesh.positions.size();
    if (n >= 0xffffffffu) m_doc.fail(member(ap, "POSITION"), "more than 2^32 - 2 vertices");
    mesh.normals = attribute<3>(*attrs, "NORMAL", ap, {5120, 5122, 5126}, n);
    std::vector<glm::vec4> tangents = attribute<4>(*attrs, "TANGENT", ap, {5120, 5122, 5126}, n);
    mesh.uvs = attribute<2>(*attrs, "TEXCOORD_0", ap, anyType, n);
    out.uvs1 = attribute<2>(*attrs, "TEXCOORD_1", ap, anyType, n);
    out.colors = colors(*attrs, ap, n);
    for (glm::vec3& v : mesh.normals) {
      const float len = glm::length(v);
      if (!(len > 0.0f) || !std::isfinite(len)) {
        addWarning(m_model,
                   m_file + ": " + member(ap, "NORMAL") + " has zero-length normals; flat normals are used instead");
        mesh.normals.clear();
        break;
      }
      v /= len;
    }
    for (glm::vec4& t : tangents) {
      const float len = glm::length(glm::vec3(t));
      if (!(len > 0.0f) || !std::isfinite(len)) {
        addWarning(m_model,
                   m_file + ": " + member(ap, "TANGENT") + " has zero-length tangents; tangents are generated");
        tangents.clear();
        break;
      }
      t = glm::vec4(glm::vec3(t) / len, t.w < 0.0f ? -1.0f : 1.0f);
    }
    out.hadNormals = !mesh.normals.empty();
    // Tangents only mean something with the normals they were made for.
    out.hadTangents = out.hadNormals && !tangents.empty();
    if (out.hadTangents) mesh.tangents = std::move(tangents);

    std::vector<std::uint32_t> idx;
    const int indices = m_doc.index(prim, "indices", path, "accessors", false);
    if (indices >= 0) {
      idx = m_buffers.read<std::uint32_t>(indices, 1, {5121, 5123, 5125}, member(path, "indices"));
      for (std::size_t i = 0; i < idx.size(); ++i)
        if (idx[i] >= n)
          m_doc.fail(member(path, "indices"), "index " + std::to_string(idx[i]) + " at element " + std::to_string(i) +
                                                  " is out of range (POSITION has " + std::to_string(n) + " vertices)");
    } else {
      m_budget.chargeBytes(n * sizeof(std::uint32_t), path);
      idx.resize(n);
      for (std::size_t i = 0; i < n; ++i) idx[i] = std::uint32_t(i);
    }
    // Triangle lists, strips and fans (spec 3.7.2.1, "Topology types").
    if (mode == 4) {
      if (idx.size() % 3 != 0)
        m_doc.fail(indices >= 0 ? member(path, "indices") : member(ap, "POSITION"),
                   std::to_string(idx.size()) + " vertices do not make whole triangles (not a multiple of 3)");
      mesh.indices = std::move(idx);
    } else if (idx.size() >= 3) {
      const std::size_t tris = idx.size() - 2;
      m_budget.chargeBytes(tris * 3 * sizeof(std::uint32_t), path);
      mesh.indices.reserve(tris * 3);
      for (std::size_t i = 0; i < tris; ++i) {
        if (mode == 5) {
          const bool odd = i % 2 == 1;
          mesh.indices.insert(mesh.indices.end(), {idx[i], idx[i + (odd ? 2 : 1)], idx[i + (odd ? 1 : 2)]});
        } else {
          mesh.indices.insert(mesh.indices.end(), {idx[i + 1], idx[i + 2], idx[0]});
        }
      }
    }
    if (mesh.indices.empty()) {
      addWarning(m_model, m_file + ": " + path + " has no triangles; skipped");
      return std::nullopt;
    }
    out.material = m_doc.index(prim, "material", path, "materials", false);
    if (out.material < 0) out.material = m_materials.defaultMaterial();  // spec 3.9.6
    return out;
  }

  // ---- nodes and the scene (spec 3.5) --------------------------------------------------

  glm::mat4 localMatrix(const json& node, const std::string& path) {
    if (m_doc.find(node, "matrix")) {
      const json& m = *m_doc.find(node, "matrix");
      const std::string mp = member(path, "matrix");
      if (!m.is_array() || m.size() != 16) m_doc.fail(mp, "expected an array of 16 numbers, got " + kindOf(m));
      glm::mat4 out;
      for (int i = 0; i < 16; ++i)
        glm::value_ptr(out)[i] =
            m_doc.numberValue(m[std::size_t(i)], element(mp, std::size_t(i)), -std::numeric_limits<float>::max(),
                              std::numeric_limits<float>::max());
      return out;  // column-major, as glTF stores it
    }
    const glm::vec3 t = m_doc.numbers<3>(node, "translation", path, glm::vec3(0.0f));
    const glm::vec4 r = m_doc.numbers<4>(node, "rotation", path, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
    const glm::vec3 s = m_doc.numbers<3>(node, "scale", path, glm::vec3(1.0f));
    const float len = glm::length(r);
    if (!(len > 0.0f)) m_doc.fail(member(path, "rotation"), "is the zero quaternion; expected a unit quaternion");
    const glm::quat q(r.w / len, r.x / len, r.y / len, r.z / len);
    // T * R * S (spec 3.5.2).
    glm::mat4 m = glm::mat4_cast(q);
    m[0] *= s.x;
    m[1] *= s.y;
    m[2] *= s.z;
    m[3] = glm::vec4(t, 1.0f);
    return m;
  }

  std::vector<int> sceneRoots(const std::vector<int>& parent) {
    const json& scenes = m_doc.array("scenes");
    std::vector<int> roots;
    if (scenes.empty()) {
      for (std::size_t i = 0; i < parent.size(); ++i)
        if (parent[i] < 0) roots.push_back(int(i));
      return roots;
    }
    const int s =
        m_doc.find(m_doc.root(), "scene") ? m_doc.indexValue(*m_doc.find(m_doc.root(), "scene"), "scene", "scenes") : 0;
    const std::string sp = element("scenes", std::size_t(s));
    const json& scene = m_doc.objectAt(scenes, std::size_t(s), "scenes");
    if (const json* nodes = m_doc.findArray(scene, "nodes", sp))
      for (std::size_t i = 0; i < nodes->size(); ++i) {
        const int n = m_doc.indexValue((*nodes)[i], element(member(sp, "nodes"), i), "nodes");
        if (parent[std::size_t(n)] >= 0)
          m_doc.fail(element(member(sp, "nodes"), i), "node " + std::to_string(n) + " is a child of node " +
                                                          std::to_string(parent[std::size_t(n)]) +
                                                          "; scenes list root nodes only");
        roots.push_back(n);
      }
    return roots;
  }

  void buildScene() {
    const json& nodes = m_doc.array("nodes");
    // Every node has at most one parent (spec 3.5.1), which with the visit check below also
    // rules out cycles.
    std::vector<int> parent(nodes.size(), -1);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const std::string path = element("nodes", i);
      const json& node = m_doc.objectAt(nodes, i, "nodes");
      if (const json* children = m_doc.findArray(node, "children", path))
        for (std::size_t k = 0; k < children->size(); ++k) {
          const std::string cp = element(member(path, "children"), k);
          const int c = m_doc.indexValue((*children)[k], cp, "nodes");
          if (std::size_t(c) == i) m_doc.fail(cp, "a node cannot be its own child");
          if (parent[std::size_t(c)] >= 0)
            m_doc.fail(
                cp, "node " + std::to_string(c) + " already has parent node " + std::to_string(parent[std::size_t(c)]));
          parent[std::size_t(c)] = int(i);
        }
    }
    // Depth first with an explicit stack: a deep hierarchy cannot overflow the call stack.
    std::vector<NodeInstance> order;
    std::vector<char> visited(nodes.size(), 0);
    std::vector<NodeInstance> stack;
    const std::vector<int> roots = sceneRoots(parent);
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({std::size_t(*it), glm::mat4(1.0f)});
    while (!stack.empty()) {
      const NodeInstance top = stack.back();
      stack.pop_back();
      const std::string path = element("nodes", top.node);
      if (visited[top.node]) m_doc.fail(path, "is reached twice (listed twice in the scene, or part of a cycle)");
      visited[top.node] = 1;
      const json& node = nodes[top.node];
      const glm::mat4 world = top.world * localMatrix(node, path);
      order.push_back({top.node, world});
      if (const json* children = m_doc.find(node, "children"))
        for (std::size_t k = children->size(); k-- > 0;)
          stack.push_back({std::size_t((*children)[k].get<std::int64_t>()), world});
    }
    // How often each mesh is instanced, so that its last instance can take the cached copy.
    std::vector<std::size_t> uses(m_meshCache.size(), 0);
    for (const NodeInstance& inst : order) {
      const int m = m_doc.index(nodes[inst.node], "mesh", element("nodes", inst.node), "meshes", false);
      if (m >= 0) ++uses[std::size_t(m)];
    }
    for (const NodeInstance& inst : order) {
      const std::string path = element("nodes", inst.node);
      const json& node = nodes[inst.node];
      const int m = m_doc.index(node, "mesh", path, "meshes", false);
      if (m >= 0) instantiate(m, inst.world, --uses[std::size_t(m)] == 0, path);
      const int cam = m_doc.index(node, "camera", path, "cameras", false);
      if (cam >= 0) m_model.cameras.push_back(camera(cam, node, inst.world, path));
      if (const json* ext = m_doc.findObject(node, "extensions", path))
        if (const json* lp = m_doc.findObject(*ext, "KHR_lights_punctual", member(path, "extensions"))) {
          const std::string lpath = member(member(path, "extensions"), "KHR_lights_punctual");
          const json* li = m_doc.find(*lp, "light");
          if (!li) m_doc.fail(lpath, "'light' is required");
          if (!li->is_number_integer() || li->get<std::int64_t>() < 0 ||
              std::uint64_t(li->get<std::int64_t>()) >= m_lights.size())
            m_doc.fail(member(lpath, "light"),
                       li->dump() + " is out of range (" + std::to_string(m_lights.size()) + " lights)");
          scene::Light light = m_lights[std::size_t(li->get<std::int64_t>())];
          light.position = glm::vec3(inst.world[3]);
          const glm::vec3 dir = glm::mat3(inst.world) * glm::vec3(0.0f, 0.0f, -1.0f);
          const float len = glm::length(dir);
          light.direction = len > 0.0f && std::isfinite(len) ? dir / len : glm::vec3(0.0f, 0.0f, -1.0f);
          m_model.lights.push_back(light);
        }
    }
  }

  void instantiate(int meshIndex, const glm::mat4& world, bool last, const std::string& path) {
    std::vector<ImportedMesh>& prims = mesh(meshIndex);
    const bool mirrored = glm::determinant(glm::mat3(world)) < 0.0f;
    for (ImportedMesh& prim : prims) {
      m_budget.chargeTriangles(prim.mesh.triangleCount(), member(path, "mesh"));
      if (!last)
        m_budget.chargeBytes(
            prim.mesh.byteSize() + prim.uvs1.size() * sizeof(glm::vec2) + prim.colors.size() * sizeof(glm::vec4),
            member(path, "mesh"));
      ImportedMesh out = last ? std::move(prim) : prim;
      out.worldFromObject = world;
      if (mirrored) {
        // Front faces become clockwise in world space; reversing each triangle restores
        // counter-clockwise, and w keeps the bitangent cross(n, t) * w pointing along +v.
        for (std::size_t i = 0; i + 2 < out.mesh.indices.size(); i += 3)
          std::swap(out.mesh.indices[i + 1], out.mesh.indices[i + 2]);
        for (glm::vec4& t : out.mesh.tangents) t.w = -t.w;
      }
      m_model.meshes.push_back(std::move(out));
    }
    if (last) prims.clear();
  }

  // A camera node (spec 3.10): the camera looks down its node's -z with +y up; the glTF
  // angles in radians become degrees.
  scene::FileCamera camera(int idx, const json& node, const glm::mat4& world, const std::string& nodePath) {
    const std::string path = element("cameras", std::size_t(idx));
    const json& c = m_doc.objectAt(m_doc.array("cameras"), std::size_t(idx), "cameras");
    scene::FileCamera named;
    named.index = idx;
    named.name = m_doc.string(c, "name", path, m_doc.string(node, "name", nodePath, "camera " + std::to_string(idx)));
    scene::Camera& out = named.camera;
    const std::string type = m_doc.string(c, "type", path);
    const float big = std::numeric_limits<float>::max();
    if (type == "perspective") {
      const json* p = m_doc.findObject(c, "perspective", path);
      if (!p) m_doc.fail(path, "'perspective' is required for type perspective");
      const std::string pp = member(path, "perspective");
      out.projection = scene::Projection::Perspective;
      const float yfov = m_doc.number(*p, "yfov", pp, -1.0f, 0.0f, kPi);
      if (!(yfov > 0.0f && yfov < kPi)) m_doc.fail(member(pp, "yfov"), "is required, in (0, pi) radians");
      out.fovY = glm::degrees(yfov);
      if (m_doc.find(*p, "aspectRatio")) {
        named.aspectRatio = m_doc.number(*p, "aspectRatio", pp, 0.0f, 0.0f, 1e4f);
        if (!(*named.aspectRatio >= 1e-4f)) m_doc.fail(member(pp, "aspectRatio"), "must be > 0");
      }
      out.near = m_doc.number(*p, "znear", pp, -1.0f, 0.0f, big);
      if (!(out.near > 0.0f)) m_doc.fail(member(pp, "znear"), "is required and must be > 0");
      // An infinite projection (no zfar) gets a far plane 10^4 near planes away.
      out.far = m_doc.number(*p, "zfar", pp, out.near * 1e4f, 0.0f, big);
    } else if (type == "orthographic") {
      const json* o = m_doc.findObject(c, "orthographic", path);
      if (!o) m_doc.fail(path, "'orthographic' is required for type orthographic");
      const std::string op = member(path, "orthographic");
      out.projection = scene::Projection::Orthographic;
      // xmag and ymag are half the view's width and height; they "SHOULD NOT be negative",
      // so their magnitudes are used.
      const float ymag = std::abs(m_doc.number(*o, "ymag", op, 0.0f, -big / 2.0f, big / 2.0f));
      if (!(ymag > 0.0f)) m_doc.fail(member(op, "ymag"), "is required and must not be 0");
      out.height = 2.0f * ymag;
      if (m_doc.find(*o, "xmag")) {
        const float xmag = std::abs(m_doc.number(*o, "xmag", op, 0.0f, -big / 2.0f, big / 2.0f));
        if (!(xmag > 0.0f)) m_doc.fail(member(op, "xmag"), "must not be 0");
        const float aspect = xmag / ymag;
        if (!(aspect >= 1e-4f && aspect <= 1e4f)) m_doc.fail(member(op, "xmag"), "xmag / ymag is outside [1e-4, 1e4]");
        named.aspectRatio = aspect;
      }
      out.near = m_doc.number(*o, "znear", op, 0.0f, 0.0f, big);
      out.far = m_doc.number(*o, "zfar", op, 100.0f, 0.0f, big);
      // A znear of 0 is valid for glTF's orthographic cameras, not for scene cameras.
      if (out.near <= 0.0f) out.near = std::min(out.far * 1e-6f, 1e-6f);
    } else {
      m_doc.fail(member(path, "type"), "'" + type + "' is not perspective or orthographic");
    }
    if (!(out.far > out.near)) m_doc.fail(path, "zfar must be greater than znear");
    out.position = glm::vec3(world[3]);
    const glm::vec3 forward = glm::mat3(world) * glm::vec3(0.0f, 0.0f, -1.0f);
    const glm::vec3 up = glm::mat3(world) * glm::vec3(0.0f, 1.0f, 0.0f);
    if (!(glm::length(forward) > 0.0f) || !(glm::length(up) > 0.0f) || !std::isfinite(glm::length(forward)) ||
        !std::isfinite(glm::length(up)) || !std::isfinite(out.position.x + out.position.y + out.position.z))
      m_doc.fail(path, "its node's transform is degenerate (zero scale) or not finite");
    out.target = out.position + glm::normalize(forward);
    out.up = glm::normalize(up);
    if (std::abs(glm::dot(glm::normalize(forward), out.up)) > 0.9999f)
      m_doc.fail(path, "its node's transform makes the camera's up parallel to its view direction");
    return named;
  }

  std::string m_file;
  ImportOptions m_options;
  Budget m_budget;
  ImportedModel m_model;
  std::set<std::string> m_ignoredExtensions;
  gltf::Document m_doc;
  gltf::Buffers m_buffers;
  gltf::MaterialReader m_materials;
  std::vector<scene::Light> m_lights;
  std::vector<std::optional<std::vector<ImportedMesh>>> m_meshCache;
};

}  // namespace

ImportedModel parseGltf(std::span<const std::byte> data, const fs::path& file, const ImportOptions& options) {
  return GltfParser(file, options).parse(data);
}

}  // namespace shadelab::import
