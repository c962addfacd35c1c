#include <shadelab/lab/normal_sweep.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/geometry/normals.h>
#include <shadelab/geometry/subdivision.h>
#include <shadelab/geometry/tangents.h>
#include <shadelab/import/model.h>
#include <shadelab/lab/sweep_plan.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/framing.h>
#include <shadelab/scene/presets.h>

#include <glm/geometric.hpp>

#include <cstdio>

namespace shadelab::lab {

namespace fs = std::filesystem;

namespace {

// Key, fill and rim directional lights placed relative to the camera, plus an ambient light:
// key 1.0 from the camera's upper left, fill 0.4 from its right, rim 0.6 from behind above,
// ambient 0.08. Punctual light from three sides shows the normals' errors as highlights
// that move and shading that bends, which an environment's average would smooth away.
std::vector<scene::Light> threePointRig(const scene::Camera& camera) {
  const glm::vec3 f = glm::normalize(camera.target - camera.position);
  const glm::vec3 r = glm::normalize(glm::cross(f, camera.up));
  const glm::vec3 u = glm::cross(r, f);
  auto directional = [](glm::vec3 travel, float intensity) {
    scene::Light l;
    l.type = shading::LIGHT_DIRECTIONAL;
    l.direction = glm::normalize(travel);
    l.intensity = intensity;
    return l;
  };
  scene::Light ambient;
  ambient.type = shading::LIGHT_AMBIENT;
  ambient.intensity = 0.08f;
  // Each light travels from where it stands toward the model.
  return {ambient, directional(f - 0.8f * u + 0.7f * r, 1.0f), directional(f + 0.2f * u - 0.9f * r, 0.4f),
          directional(-f - 0.9f * u, 0.6f)};
}

}  // namespace

Subject meshSubject(const fs::path& file) {
  import::ImportOptions options;
  const import::ImportedModel model = import::loadModel(file, options);
  geometry::Mesh merged;
  for (const import::ImportedMesh& m : model.meshes) {
    const auto first = std::uint32_t(merged.positions.size());
    for (const glm::vec3& p : m.mesh.positions)
      merged.positions.push_back(glm::vec3(m.worldFromObject * glm::vec4(p, 1.0f)));
    for (std::uint32_t i : m.mesh.indices) merged.indices.push_back(first + i);
  }
  auto mesh = std::make_shared<geometry::Mesh>(geometry::weldPositions(merged));
  if (mesh->triangleCount() == 0) throw Error(file.string() + ": no triangles to measure normals on");
  scene::Scene s = scene::sphereScene();
  scene::Framing framing;
  framing.aspect = 1.0f;
  s.camera = scene::frameBounds(geometry::computeBounds(*mesh), scene::kDefaultOrbit, framing);
  s.lights = threePointRig(s.camera);
  scene::Object o = s.objects.at(0);
  o.name = "mesh";
  o.mesh = scene::FileMeshSpec{file};
  o.transform = {};
  s.objects = {o};
  return {file.stem().string(), s, file, mesh};
}

namespace {

std::string creaseText(float degrees) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%g", double(degrees));
  return buf;
}

geometry::NormalWeighting weightingOf(scene::NormalMode mode) {
  return mode == scene::NormalMode::Mean   ? geometry::NormalWeighting::Mean
         : mode == scene::NormalMode::Area ? geometry::NormalWeighting::Area
                                           : geometry::NormalWeighting::Angle;
}

// The Loop levels of a mesh subject, subdivided on demand, with their limit surfaces.
struct MeshLevels {
  std::vector<geometry::Mesh> control;  // level k's subdivided mesh
  std::vector<geometry::LoopLimit> limit;
  const geometry::Mesh& at(std::size_t k) {
    while (control.size() <= k) control.push_back(geometry::loopSubdivide(control.back()));
    while (limit.size() <= k) limit.push_back(geometry::loopLimit(control[limit.size()]));
    return control[k];
  }
};

class NormalPlan final : public PreparedScenePlan {
 public:
  using PreparedScenePlan::PreparedScenePlan;

  // Mesh subjects: the levels with at most maxTriangles (at least level 0, at most
  // tessellationLevels of them); the reference is the next.
  int meshLevelCount(const Subject& s) const {
    int k = 1;
    std::uint64_t t = s.mesh->triangleCount();
    while (k < m_config.tessellationLevels && t * 4 <= m_config.maxTriangles) ++k, t *= 4;
    return k;
  }

  std::vector<CellGroup> groups() const override {
    std::vector<CellGroup> groups;
    for (const Subject& subject : m_config.subjects) {
      std::vector<CellGroup> levels;
      if (subject.mesh) {
        for (int k = 0; k < meshLevelCount(subject); ++k) levels.push_back({&subject, sized(subject, m_config), {}, k});
      } else {
        for (scene::Scene& s : levelScenes(subject, m_config)) levels.push_back({&subject, std::move(s), {}, 0});
      }
      for (scene::NormalMode mode : m_config.normals) {
        if (subject.mesh && mode == scene::NormalMode::Analytic) continue;  // no analytic normals: the reference's
        std::vector<std::string> creases{"-"};
        if (mode != scene::NormalMode::Analytic) {
          creases.clear();
          for (float c : m_config.creaseAngles) creases.push_back(creaseText(c));
        }
        for (const std::string& crease : creases)
          for (const CellGroup& level : levels) {
            CellGroup g = level;
            for (scene::Object& o : g.scene.objects) {
              o.normals = mode;
              if (crease != "-") o.creaseAngle = std::stof(crease);
            }
            for (Cell c : withAxis(baseCells(m_config, subject, level.scene, mode), "crease", {crease})) {
              if (c.shading == scene::Shading::Flat) continue;  // flat reads no vertex normals
              if (subject.mesh) {
                c.triangles = std::uint64_t(subject.mesh->triangleCount()) << (2 * level.level);
                c.tessellation = "loop " + std::to_string(level.level);
              }
              g.cells.push_back(c);
            }
            groups.push_back(std::move(g));
          }
      }
    }
    return groups;
  }

 private:
  scene::PreparedScene prepare(const CellGroup& group) override {
    if (!group.subject->mesh) return PreparedScenePlan::prepare(group);
    const scene::Object o = group.scene.objects.at(0);
    return meshScene(*group.subject, group.level, [&](geometry::Mesh& mesh) {
      geometry::generateVertexNormals(mesh, weightingOf(o.normals), o.creaseAngle);
    });
  }

  // The subject's scene with level k of its mesh on the limit surface, normals by `normals`.
  template <typename Normals>
  scene::PreparedScene meshScene(const Subject& subject, int k, Normals normals) {
    MeshLevels& levels = m_levels[subject.name];
    if (levels.control.empty()) levels.control.push_back(*subject.mesh);
    geometry::Mesh mesh = levels.at(std::size_t(k));
    mesh.positions = levels.limit[std::size_t(k)].positions;
    normals(mesh);
    geometry::generateTangents(mesh);
    scene::Scene s = sized(subject, m_config);
    const scene::Object object = s.objects.at(0);
    s.objects.clear();
    scene::PreparedScene prepared = scene::prepareScene(s);
    scene::DrawItem item;
    item.name = object.name;
    item.mesh = std::make_shared<const geometry::Mesh>(std::move(mesh));
    item.material = *scene::lookUpMaterial(subject.scene, object.material);
    prepared.items.push_back(std::move(item));
    return prepared;
  }

  Reference makeReference(const Cell& cell, const std::string& stem) override {
    if (!m_group->subject->mesh) return PreparedScenePlan::makeReference(cell, stem);
    const Subject& subject = *m_group->subject;
    const int finest = meshLevelCount(subject);
    scene::PreparedScene fine = meshScene(subject, finest, [&](geometry::Mesh& mesh) {
      mesh.normals = m_levels[subject.name].limit[std::size_t(finest)].normals;
    });
    applyMaterial(fine, {fine.items[0].material}, subject.scene, cell.model, cell.material);
    fine.render.shading = scene::Shading::Phong;
    fine.render.interpolation = scene::Interpolation::Perspective;
    Image image = m_renderer->render(fine, renderOptions(m_config, render::BackendKind::Cpu)).image;
    writePng(m_dir / "images" / (stem + ".png"), displayEncoded(image, fine.render));
    Regions regions = makeRegions(coverageFromAlpha(image));
    return Reference{std::move(image), std::move(regions)};
  }

  std::map<std::string, MeshLevels> m_levels;
};

}  // namespace

std::unique_ptr<SweepPlan> makeNormalPlan(const SweepConfig& config, const fs::path& dir) {
  return std::make_unique<NormalPlan>(config, dir);
}

}  // namespace shadelab::lab
