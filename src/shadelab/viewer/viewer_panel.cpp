// The Dear ImGui panel: view settings, the viewports, overlays, the material editor and the
// light list. Every edit changes the prepared scene in place (no rebuild of meshes).
#include <shadelab/viewer/viewer_window.h>

#include <shadelab/scene/presets.h>
#include <shadelab/shading/shading.h>

#include <imgui.h>

#include <glm/common.hpp>

#include <algorithm>
#include <cstdio>
#include <numeric>

namespace shadelab::viewer {

namespace fs = std::filesystem;

namespace {

// ImGui::Combo's item list: names separated by and ending in '\0'.
std::string comboItems(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += n + '\0';
  return s + '\0';
}

std::vector<std::string> modelNames() {
  std::vector<std::string> v;
  for (int m = 0; m < shading::kModelCount; ++m) v.emplace_back(shading::modelName(m));
  return v;
}

template <typename T>
std::vector<std::string> toStrings(const std::vector<T>& names) {
  return std::vector<std::string>(names.begin(), names.end());
}

// The rasterizing shading frequencies (the exact ground truth is the lab's).
constexpr scene::Shading kShadings[] = {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong};

bool isPhongFamily(int model) {
  return model == shading::MODEL_LAMBERT || model == shading::MODEL_PHONG || model == shading::MODEL_BLINN_PHONG ||
         model == shading::MODEL_BLINN_PHONG_NORMALIZED;
}

}  // namespace

void ViewerWindow::drawPanel() {
  const ImGuiIO& io = ImGui::GetIO();
  // As tall as its contents, at most the window: the less it covers, the less it costs to
  // draw (on llvmpipe, blending is paid per pixel).
  const float width = 360.0f * io.FontGlobalScale;
  ImGui::SetNextWindowPos(ImVec2(0.0f, 0.0f), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSizeConstraints(ImVec2(width, 0.0f), ImVec2(width, io.DisplaySize.y));
  ImGui::SetNextWindowBgAlpha(0.85f);
  if (!ImGui::Begin("shadelab", &m_showPanel, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::End();
    return;
  }
  bool changed = false;

  ImGui::TextUnformatted(m_file.empty() ? "default scene" : m_file.filename().c_str());
  // Wall time, each part finished: what a frame costs on any driver. The GPU's own time only
  // where the timer query measures it (llvmpipe's reads 0.00 ms: it times command recording).
  if (m_shownFps > 0.0) ImGui::Text("frame %.2f ms (%.0f fps), wall time", m_shownTiming.total, m_shownFps);
  else  // the first frames (shader compilation) are not counted
    ImGui::Text("frame %.2f ms, wall time", m_shownTiming.total);
  ImGui::Text("scene %.2f ms, ui %.2f ms", m_shownTiming.scene, m_shownTiming.ui);
  if (m_shownTiming.gpu) ImGui::Text("GPU %.2f ms (timer query)", *m_shownTiming.gpu);
  else if (m_backend == render::BackendKind::Gl)
    ImGui::TextDisabled("no GPU time (%s: a software rasterizer)",
                        m_glRenderer.substr(0, m_glRenderer.find(' ')).c_str());
  ImGui::Text("%zu triangles x %zu viewport(s)", m_triangles, m_viewports.size());

  if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) {
    int backend = m_backend == render::BackendKind::Cpu ? 1 : 0;
    ImGui::TextUnformatted("renderer");
    ImGui::SameLine();
    bool switched = ImGui::RadioButton("OpenGL", &backend, 0);
    ImGui::SameLine();
    switched |= ImGui::RadioButton("CPU backend", &backend, 1);
    if (switched) setBackend(backend ? render::BackendKind::Cpu : render::BackendKind::Gl);
    int split = int(m_viewports.size());
    if (ImGui::SliderInt("split view", &split, 1, kMaxViewports)) setSplit(split);
    int projection = m_camera.projection() == scene::Projection::Orthographic ? 1 : 0;
    changed |= ImGui::RadioButton("perspective", &projection, 0);
    ImGui::SameLine();
    changed |= ImGui::RadioButton("orthographic (O)", &projection, 1);
    m_camera.setProjection(projection ? scene::Projection::Orthographic : scene::Projection::Perspective);
    if (ImGui::Button("frame all (F)")) {
      m_camera.frame(m_bounds, viewportRects().front().aspect());
      changed = true;
    }
    std::vector<std::string> sampleNames;
    for (int s = 1; s <= maxSamples(); s *= 2) sampleNames.push_back(std::to_string(s) + (s == 1 ? " (off)" : "x"));
    int sampleIndex = 0;
    while ((1 << (sampleIndex + 1)) <= m_samples) ++sampleIndex;
    if (ImGui::Combo("MSAA", &sampleIndex, comboItems(sampleNames).c_str())) {
      m_samples = 1 << sampleIndex;
      changed = true;
    }
    changed |= ImGui::ColorEdit3("background", &m_prepared.render.background.x, ImGuiColorEditFlags_Float);
    changed |= ImGui::SliderFloat("exposure", &m_exposure, 0.05f, 8.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
    if (m_scene.render.toneMap != ToneMap::Clamp)
      ImGui::TextWrapped("The scene asks for tone map '%s'; the viewer shows exposure and clamp.",
                         std::string(toString(m_scene.render.toneMap)).c_str());
  }

  const std::string shadingItems = comboItems({"flat", "gouraud", "phong"});
  const std::string modelItems = comboItems([] {
    std::vector<std::string> v = {"materials' own"};
    for (const std::string& n : modelNames()) v.push_back(n);
    return v;
  }());
  const std::string interpolationItems = comboItems(toStrings(scene::interpolationNames()));
  for (std::size_t i = 0; i < m_viewports.size(); ++i) {
    ViewportSettings& v = m_viewports[i];
    ImGui::PushID(int(i));
    const std::string header =
        (m_viewports.size() > 1 ? "viewport " + std::to_string(i + 1) + ": " : "shading: ") + v.label() + "###viewport";
    if (ImGui::CollapsingHeader(header.c_str(), ImGuiTreeNodeFlags_DefaultOpen)) {
      int s = int(std::find(std::begin(kShadings), std::end(kShadings), v.shading) - std::begin(kShadings));
      if (ImGui::Combo("shading (1/2/3)", &s, shadingItems.c_str())) {
        v.shading = kShadings[s];
        changed = true;
      }
      int m = v.model ? *v.model + 1 : 0;
      if (ImGui::Combo("model (Tab)", &m, modelItems.c_str())) {
        v.model = m == 0 ? std::nullopt : std::optional<int>(m - 1);
        changed = true;
      }
      int interp = int(v.interpolation);
      if (ImGui::Combo("interpolation", &interp, interpolationItems.c_str())) {
        v.interpolation = scene::Interpolation(interp);
        changed = true;
      }
    }
    ImGui::PopID();
  }

  if (ImGui::CollapsingHeader("Overlays")) {
    changed |= ImGui::Checkbox("wireframe (W)", &m_overlays.wireframe);
    changed |= ImGui::Checkbox("face normals", &m_overlays.faceNormals);
    ImGui::SameLine();
    changed |= ImGui::Checkbox("vertex normals (N)", &m_overlays.vertexNormals);
    changed |= ImGui::SliderFloat("normal length", &m_overlays.normalLength, 0.01f, 0.5f, "%.2f x radius");
    changed |= ImGui::Checkbox("light gizmos", &m_overlays.lightGizmos);
    std::vector<std::string> lights = {"none"};
    for (std::size_t i = 0; i < m_prepared.lights.size(); ++i)
      lights.push_back(std::to_string(i + 1) + ": " + std::string(scene::lightTypeName(m_prepared.lights[i].type)));
    int shown = m_shadowMapLight + 1;
    if (ImGui::Combo("shadow map of", &shown, comboItems(lights).c_str())) {
      m_shadowMapLight = shown - 1;
      m_shadowMapDirty = true;
      changed = true;
    }
  }

  if (ImGui::CollapsingHeader("Materials")) {
    for (std::size_t i = 0; i < m_prepared.items.size(); ++i) {
      scene::DrawItem& item = m_prepared.items[i];
      ImGui::PushID(int(i));
      if (ImGui::TreeNode(item.name.c_str())) {
        drawMaterialEditor(item.material);
        ImGui::TreePop();
      }
      ImGui::PopID();
    }
  }

  if (ImGui::CollapsingHeader("Environment")) drawEnvironmentEditor();

  if (ImGui::CollapsingHeader("Lights")) drawLightEditor();

  if (ImGui::CollapsingHeader("Keys")) {
    ImGui::TextWrapped(
        "left drag: orbit   right/middle or shift+left drag: pan   wheel: zoom\n"
        "F frame all   O perspective/orthographic   1/2/3 flat/Gouraud/Phong   Tab next model\n"
        "W wireframe   N vertex normals   H hide panel   P screenshot   Esc quit\n"
        "E next environment   [ ] rotate it by 15 deg   B its background\n"
        "In the split view, keys change the viewport under the cursor. Drop a file to open it\n"
        "(an .hdr or .exr: the environment).");
  }
  ImGui::End();
  if (changed) m_pendingFrames = 2;
}

void ViewerWindow::drawMaterialEditor(scene::Material& material) {
  static const std::vector<std::string> presets = scene::presetNames();
  static const std::string presetItems = comboItems(presets);
  static const std::string modelItems = comboItems(modelNames());
  int preset = -1;
  if (ImGui::Combo("preset", &preset, presetItems.c_str()) && preset >= 0)
    material = *scene::materialPreset(presets[std::size_t(preset)]);
  ImGui::Combo("model", &material.model, modelItems.c_str());
  const int m = material.model;
  const ImGuiColorEditFlags color = ImGuiColorEditFlags_Float;
  if (m != shading::MODEL_COOK_TORRANCE) ImGui::ColorEdit3("ambient", &material.ambient.x, color);
  if (m != shading::MODEL_COOK_TORRANCE) ImGui::ColorEdit3("diffuse", &material.diffuse.x, color);
  if (m != shading::MODEL_COOK_TORRANCE && m != shading::MODEL_LAMBERT && m != shading::MODEL_OREN_NAYAR)
    ImGui::ColorEdit3("specular", &material.specular.x, color);
  if (isPhongFamily(m) && m != shading::MODEL_LAMBERT)
    ImGui::DragFloat("shininess", &material.shininess, 1.0f, 1.0f, 4096.0f);
  if (m == shading::MODEL_KAJIYA_KAY) ImGui::DragFloat("exponent", &material.shininess, 1.0f, 1.0f, 4096.0f);
  if (m == shading::MODEL_COOK_TORRANCE) {
    ImGui::ColorEdit3("base colour", &material.baseColor.x, color);
    ImGui::SliderFloat("metallic", &material.metallic, 0.0f, 1.0f);
    ImGui::SliderFloat("roughness", &material.roughness, 0.0f, 1.0f);
    ImGui::SliderFloat("reflectance", &material.reflectance, 0.0f, 1.0f);
    ImGui::SliderFloat("anisotropy", &material.anisotropy, -1.0f, 1.0f);
    ImGui::Checkbox("energy compensation", &material.energyCompensation);
  }
  if (m == shading::MODEL_OREN_NAYAR) ImGui::SliderFloat("roughness (sigma, rad)", &material.roughness, 0.0f, 1.5f);
  if (m == shading::MODEL_WARD || m == shading::MODEL_ASHIKHMIN_SHIRLEY) {
    const float maxAlpha = m == shading::MODEL_WARD ? 1.0f : 10000.0f;
    ImGui::DragFloat("alpha x / nu", &material.alphaX, 0.005f, 0.001f, maxAlpha);
    ImGui::DragFloat("alpha y / nv", &material.alphaY, 0.005f, 0.001f, maxAlpha);
  }
  if (m == shading::MODEL_COOK_TORRANCE || m == shading::MODEL_WARD || m == shading::MODEL_ASHIKHMIN_SHIRLEY ||
      m == shading::MODEL_KAJIYA_KAY)
    ImGui::SliderFloat("tangent rotation", &material.anisotropyRotation, -180.0f, 180.0f, "%.0f deg");
  ImGui::ColorEdit3("emissive", &material.emissive.x, color);
  ImGui::SliderFloat("opacity", &material.opacity, 0.0f, 1.0f);
  // Every edit arrives with an input event, which already asks for the frames that show it.
}

void ViewerWindow::drawEnvironmentEditor() {
  static const std::string choiceItems = [] {
    std::vector<std::string> v;
    for (EnvironmentChoice c : kEnvironmentChoices) v.emplace_back(environmentChoiceName(c));
    return comboItems(v);
  }();
  const EnvironmentChoice current = environmentChoice(m_prepared);
  int choice = int(std::find(std::begin(kEnvironmentChoices), std::end(kEnvironmentChoices), current) -
                   std::begin(kEnvironmentChoices));
  if (ImGui::Combo("environment (E)", &choice, choiceItems.c_str())) {
    const EnvironmentChoice c = kEnvironmentChoices[choice];
    if (c != EnvironmentChoice::File) chooseEnvironment(c);
    else if (!m_environmentFile.empty()) chooseEnvironment(c, m_environmentFile);
    else reportError("environment: no file yet: type its path below, or drop an .hdr or .exr file on the window");
  }
  // A path relative to the folder the viewer was started in; Enter or "open" loads it.
  const bool entered =
      ImGui::InputTextWithHint("##environmentFile", ".hdr or .exr file, or drop one", m_environmentPath.data(),
                               m_environmentPath.size(), ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("open") || entered) && m_environmentPath[0] != '\0')
    chooseEnvironment(EnvironmentChoice::File, fs::path(m_environmentPath.data()));
  scene::Light* env = environmentLight(m_prepared);
  if (!env || !m_prepared.environment) {
    ImGui::TextDisabled("no environment light: lit by the lights alone");
    return;
  }
  const environment::EquirectMap& map = m_prepared.environment->map();
  ImGui::TextWrapped(
      "%s, %d x %d, %s in %.0f ms (once per content)", m_prepared.environment->name().c_str(), map.width, map.height,
      m_prepared.environment->prefilterCached() ? "prefiltered data read from the disk cache" : "prefiltered",
      m_prepared.environment->prefilterMilliseconds());
  bool changed = ImGui::SliderFloat("rotation ([ ])", &env->rotation, -180.0f, 180.0f, "%.1f deg about +Y");
  changed |=
      ImGui::SliderFloat("intensity##environment", &env->intensity, 0.0f, 100.0f, "%.3f", ImGuiSliderFlags_Logarithmic);
  changed |= ImGui::ColorEdit3("colour##environment", &env->color.x, ImGuiColorEditFlags_Float);
  changed |= ImGui::Checkbox("background (B)", &env->background);
  ImGui::SameLine();
  if (!env->background) ImGui::BeginDisabled();
  changed |= ImGui::SliderFloat("blur", &env->blur, 0.0f, 1.0f, "%.2f");
  if (!env->background) ImGui::EndDisabled();
  int irradiance = env->shIrradiance ? 1 : 0;
  ImGui::TextUnformatted("diffuse from");
  ImGui::SameLine();
  changed |= ImGui::RadioButton("map", &irradiance, 0);
  ImGui::SameLine();
  changed |= ImGui::RadioButton("spherical harmonics", &irradiance, 1);
  env->shIrradiance = irradiance == 1;
  // Sliders typed into (Ctrl+click) are not clamped: keep the scene format's ranges.
  env->intensity = std::max(env->intensity, 0.0f);
  env->color = glm::max(env->color, glm::vec3(0.0f));
  env->blur = std::clamp(env->blur, 0.0f, 1.0f);
  if (changed) environmentEdited();
}

void ViewerWindow::drawLightEditor() {
  // Environment lights are the Environment section's (one per scene, with data to load).
  static const std::string typeItems = [] {
    std::vector<std::string> names = toStrings(scene::lightTypeNames());
    names.pop_back();  // "environment", the last type
    return comboItems(names);
  }();
  bool changed = false;
  const bool full = int(m_prepared.lights.size()) >= scene::kMaxLights;
  ImGui::SetNextItemWidth(120.0f * ImGui::GetIO().FontGlobalScale);
  ImGui::Combo("##newType", &m_newLightType, typeItems.c_str());
  ImGui::SameLine();
  if (full) ImGui::BeginDisabled();
  if (ImGui::Button("add light")) {
    scene::Light l;
    l.type = m_newLightType;
    // Above and in front of the scene, pointing at its centre.
    l.position = m_center + m_radius * glm::vec3(1.0f, 2.0f, 2.0f);
    l.direction = m_center - l.position;
    m_prepared.lights.push_back(l);
    changed = true;
  }
  if (full) ImGui::EndDisabled();
  int remove = -1;
  for (std::size_t i = 0; i < m_prepared.lights.size(); ++i) {
    scene::Light& l = m_prepared.lights[i];
    if (l.type == shading::LIGHT_ENVIRONMENT) {
      ImGui::TextDisabled("%zu: environment (in Environment)", i + 1);
      continue;
    }
    ImGui::PushID(int(i));
    const std::string title = std::to_string(i + 1) + ": " + std::string(scene::lightTypeName(l.type)) + "###light";
    if (ImGui::TreeNode(title.c_str())) {
      changed |= ImGui::Combo("type", &l.type, typeItems.c_str());
      changed |= ImGui::ColorEdit3("colour", &l.color.x, ImGuiColorEditFlags_Float);
      changed |= ImGui::DragFloat("intensity", &l.intensity, 0.01f, 0.0f, 1000.0f);
      const bool positioned = l.type == shading::LIGHT_POINT || l.type == shading::LIGHT_SPOT;
      const bool directed = l.type == shading::LIGHT_DIRECTIONAL || l.type == shading::LIGHT_SPOT;
      if (positioned) changed |= ImGui::DragFloat3("position", &l.position.x, 0.01f * m_radius);
      if (directed) changed |= ImGui::DragFloat3("direction", &l.direction.x, 0.01f);
      if (l.type == shading::LIGHT_SPOT) {
        changed |= ImGui::SliderFloat("inner cone", &l.innerCone, 0.0f, 90.0f, "%.1f deg");
        changed |= ImGui::SliderFloat("outer cone", &l.outerCone, 0.0f, 90.0f, "%.1f deg");
        l.innerCone = std::min(l.innerCone, l.outerCone);
      }
      if (positioned) changed |= ImGui::DragFloat3("attenuation (c, l, q)", &l.attenuation.x, 0.01f, 0.0f, 100.0f);
      if (l.type != shading::LIGHT_AMBIENT) {
        bool shadows = l.shadows.has_value();
        if (ImGui::Checkbox("shadows", &shadows)) {
          if (shadows) l.shadows.emplace();
          else l.shadows.reset();
          changed = true;
        }
        if (l.shadows) {
          scene::ShadowSettings& s = *l.shadows;
          static const std::string filterItems = comboItems(toStrings(scene::shadowFilterNames()));
          int filter = int(s.filter);
          if (ImGui::Combo("filter", &filter, filterItems.c_str())) {
            s.filter = scene::ShadowFilter(filter);
            changed = true;
          }
          changed |= ImGui::DragInt("map size", &s.mapSize, 16.0f, 64, 8192);
          changed |= ImGui::DragInt("pcf size", &s.pcfSize, 0.1f, 1, 15);
          changed |= ImGui::DragFloat("bias", &s.bias, 0.00005f, 0.0f, 0.1f, "%.5f");
          changed |= ImGui::DragFloat("slope bias", &s.slopeBias, 0.01f, 0.0f, 16.0f);
          changed |= ImGui::DragFloat("normal offset", &s.normalOffset, 0.01f, 0.0f, 16.0f, "%.2f texels");
          changed |= ImGui::DragFloat("light size", &s.lightSize, 0.001f, 0.0f, 10.0f);
        }
      }
      if (ImGui::Button("remove")) remove = int(i);
      ImGui::TreePop();
    }
    ImGui::PopID();
  }
  if (remove >= 0) {
    m_prepared.lights.erase(m_prepared.lights.begin() + remove);
    if (m_shadowMapLight >= int(m_prepared.lights.size())) m_shadowMapLight = -1;
    changed = true;
  }
  if (changed) refreshLights();
}

}  // namespace shadelab::viewer
