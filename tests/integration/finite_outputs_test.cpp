// No accepted scene gives NaN or infinity, on either backend (issue 23). Values the validator
// accepted made NaN or Inf in exit-0 outputs: Ward with alphas of 1e-25, Ashikhmin-Shirley with
// 1e30, a light at 1e20, a sphere scaled [1e30, 1e-30, 1], intensities of 3e38. The ranges of
// scene/validate.h now refuse those; here every range is rendered at its ends, one parameter
// at a time and all of them at once, through every reflection model, light type and tone map,
// and each output must be finite (Renderer::render checks the linear image; the tone mapped
// and exposed ones are checked here).
#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/core/color.h>
#include <shadelab/scene/prepared_scene.h>
#include <shadelab/scene/scene_json.h>
#include <shadelab/scene/validate.h>
#include <shadelab/shading/shading.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace shadelab {
namespace {

using render::BackendKind;
using testing::HasSubstr;

// A sphere on a plane (all of it in front of the camera), lit by one light of each type,
// the sphere's material `m` and every light shadowed (PCSS, PCF and hard).
scene::Scene baseScene(int model) {
  scene::Scene s;
  s.camera.position = {0.0f, 1.5f, 4.0f};
  s.camera.target = {0.0f, 0.3f, 0.0f};
  s.camera.near = 0.5f;
  s.render.width = 24;
  s.render.height = 20;
  scene::Material m;
  m.model = model;
  m.diffuse = m.specular = m.ambient = glm::vec3(0.5f);
  m.baseColor = glm::vec3(0.8f);
  m.roughness = 0.3f;
  s.materials["m"] = m;
  s.objects.push_back(test::primitiveObject("uv-sphere", {0.0f, 0.6f, 0.0f}, 0.6f, "m"));
  s.objects.push_back(test::primitiveObject("plane", {0.0f, 0.0f, 0.0f}, 3.0f, "m"));
  scene::Light ambient;
  ambient.type = shading::LIGHT_AMBIENT;
  ambient.intensity = 0.2f;
  s.lights.push_back(ambient);
  s.lights.push_back(test::directionalLight({0.3f, -1.0f, -0.4f}, test::shadowSettings(scene::ShadowFilter::Pcss, 64)));
  scene::Light point = test::light(shading::LIGHT_POINT, {1.0f, 1.5f, 1.0f}, {0.0f, -1.0f, 0.0f});
  point.shadows = test::shadowSettings(scene::ShadowFilter::Pcf, 32);
  s.lights.push_back(point);
  scene::Light spot = test::light(shading::LIGHT_SPOT, {-1.0f, 2.0f, 0.5f}, {0.4f, -1.0f, -0.2f});
  spot.shadows = test::shadowSettings(scene::ShadowFilter::Hard, 32);
  s.lights.push_back(spot);
  return s;
}

constexpr int kModels[] = {shading::MODEL_LAMBERT,           shading::MODEL_PHONG,
                           shading::MODEL_BLINN_PHONG,       shading::MODEL_BLINN_PHONG_NORMALIZED,
                           shading::MODEL_COOK_TORRANCE,     shading::MODEL_WARD,
                           shading::MODEL_ASHIKHMIN_SHIRLEY, shading::MODEL_KAJIYA_KAY,
                           shading::MODEL_OREN_NAYAR};

std::vector<BackendKind> backends() {
  if (test::glTestsSkipped()) return {BackendKind::Cpu};
  return {BackendKind::Cpu, BackendKind::Gl};
}

bool finite(const Image& img) {
  for (const glm::vec4& p : img.pixels())
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.w)) return false;
  return true;
}

// Renders `s` (validated as a file would be: it must be accepted) on each backend; every
// output finite: the linear image (checked by the renderer), it times the exposure (the PFM)
// and its tone mapped and encoded forms (the PNG).
void expectFiniteOutputs(const scene::Scene& s, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_NO_THROW(scene::validateScene(s));
  const scene::PreparedScene p = scene::prepareScene(s);
  for (BackendKind b : backends()) {
    render::RenderOptions o;
    o.backend = b;
    Image linear;
    try {
      linear = test::sharedRenderer().render(p, o).image;
    } catch (const Error& e) {
      ADD_FAILURE() << render::toString(b) << ": " << e.what();
      continue;
    }
    Image exposed = linear;
    for (glm::vec4& px : exposed.pixels()) px = glm::vec4(glm::vec3(px) * s.render.exposure, px.w);
    EXPECT_TRUE(finite(exposed)) << render::toString(b) << " PFM";
    for (ToneMap t : {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Aces, ToneMap::PbrNeutral}) {
      Image png = linear;
      applyOutputTransform(png, t, s.render.exposure, Encoding::Srgb);
      EXPECT_TRUE(finite(png)) << render::toString(b) << " " << toString(t);
    }
  }
}

using Edit = std::function<void(scene::Scene&)>;

struct Case {
  std::string name;
  Edit edit;
};

void setMaterial(scene::Scene& s, const std::function<void(scene::Material&)>& f) { f(s.materials["m"]); }
void setLights(scene::Scene& s, const std::function<void(scene::Light&)>& f) {
  for (scene::Light& l : s.lights) f(l);
}
void setShadows(scene::Scene& s, const std::function<void(scene::ShadowSettings&)>& f) {
  for (scene::Light& l : s.lights)
    if (l.shadows) f(*l.shadows);
}

// Each parameter at the ends of its accepted range.
std::vector<Case> rangeEnds() {
  using scene::kMaxColor, scene::kMaxCoordinate, scene::kMaxExponent, scene::kMaxExposure, scene::kMaxLength,
      scene::kMinLength, scene::kMinWardAlpha, scene::kMinFieldOfView;
  const glm::vec3 big(kMaxColor);
  std::vector<Case> c = {
      {"alphas smallest",
       [](scene::Scene& s) { setMaterial(s, [](scene::Material& m) { m.alphaX = m.alphaY = kMinWardAlpha; }); }},
      {"alphas largest",
       [](scene::Scene& s) { setMaterial(s, [](scene::Material& m) { m.alphaX = m.alphaY = kMaxExponent; }); }},
      {"alphas mixed",
       [](scene::Scene& s) {
         setMaterial(s, [](scene::Material& m) {
           m.alphaX = kMinWardAlpha;
           m.alphaY = kMaxExponent;
         });
       }},
      {"shininess 0", [](scene::Scene& s) { setMaterial(s, [](scene::Material& m) { m.shininess = 0.0f; }); }},
      {"shininess largest",
       [](scene::Scene& s) { setMaterial(s, [](scene::Material& m) { m.shininess = kMaxExponent; }); }},
      {"colours largest",
       [big](scene::Scene& s) {
         setMaterial(s, [big](scene::Material& m) { m.diffuse = m.specular = m.ambient = m.emissive = big; });
       }},
      {"roughness 0, anisotropy 1",
       [](scene::Scene& s) {
         setMaterial(s, [](scene::Material& m) {
           m.roughness = 0.0f;
           m.anisotropy = 1.0f;
           m.metallic = 1.0f;
         });
       }},
      {"roughness 0, anisotropy -1",
       [](scene::Scene& s) {
         setMaterial(s, [](scene::Material& m) {
           m.roughness = 0.0f;
           m.anisotropy = -1.0f;
           m.energyCompensation = true;
         });
       }},
      {"roughness 1, compensated",
       [](scene::Scene& s) {
         setMaterial(s, [](scene::Material& m) {
           m.roughness = 1.0f;
           m.reflectance = 1.0f;
           m.energyCompensation = true;
         });
       }},
      {"rotation huge",
       [](scene::Scene& s) { setMaterial(s, [](scene::Material& m) { m.anisotropyRotation = 3e38f; }); }},
      {"intensity and colour largest",
       [big](scene::Scene& s) {
         setLights(s, [big](scene::Light& l) {
           l.intensity = kMaxColor;
           l.color = big;
         });
       }},
      {"intensity 0", [](scene::Scene& s) { setLights(s, [](scene::Light& l) { l.intensity = 0.0f; }); }},
      {"lights far away",
       [](scene::Scene& s) {
         setLights(s, [](scene::Light& l) { l.position = glm::vec3(kMaxCoordinate, kMaxCoordinate, -kMaxCoordinate); });
       }},
      {"lights on the surfaces",
       [](scene::Scene& s) {
         s.lights[2].position = {0.0f, 0.0f, 0.0f};  // on the plane
         s.lights[3].position = {0.0f, 1.2f, 0.0f};  // on the sphere's top
         s.lights[3].direction = {0.0f, -1.0f, 0.0f};
       }},
      {"attenuation largest",
       [](scene::Scene& s) { setLights(s, [](scene::Light& l) { l.attenuation = glm::vec3(kMaxColor); }); }},
      {"quadratic attenuation only, smallest",
       [](scene::Scene& s) {
         setLights(s, [](scene::Light& l) {
           l.attenuation = {0.0f, 0.0f, 1e-38f};
           l.intensity = kMaxColor;
         });
       }},
      {"shadow terms largest",
       [](scene::Scene& s) {
         setShadows(s, [](scene::ShadowSettings& sh) {
           sh.bias = sh.slopeBias = sh.normalOffset = kMaxExponent;
           sh.lightSize = kMaxLength;
           sh.pcfSize = 15;
         });
       }},
      {"shadow light smallest",
       [](scene::Scene& s) {
         setShadows(s, [](scene::ShadowSettings& sh) {
           sh.lightSize = kMinLength;
           sh.mapSize = 16;
         });
       }},
      {"field of view smallest", [](scene::Scene& s) { s.camera.fovY = kMinFieldOfView; }},
      {"field of view widest", [](scene::Scene& s) { s.camera.fovY = 179.99f; }},
      {"near and far at the ends",
       [](scene::Scene& s) {
         s.camera.near = kMinLength;
         s.camera.far = kMaxLength;
       }},
      {"camera far away",
       [](scene::Scene& s) {
         s.camera.position = glm::vec3(kMaxCoordinate, kMaxCoordinate, kMaxCoordinate);
         s.camera.far = kMaxLength;
       }},
      {"orthographic, tiny",
       [](scene::Scene& s) {
         s.camera.projection = scene::Projection::Orthographic;
         s.camera.height = kMinLength;
       }},
      {"orthographic, huge",
       [](scene::Scene& s) {
         s.camera.projection = scene::Projection::Orthographic;
         s.camera.height = kMaxLength;
       }},
      {"sphere scaled [1e6, 1e-6, 1]",
       [](scene::Scene& s) {
         s.objects[0].transform.scale = {kMaxLength, kMinLength, 1.0f};
       }},
      {"everything scaled 1e6",
       [](scene::Scene& s) {
         for (scene::Object& o : s.objects) o.transform.scale = glm::vec3(kMaxLength);
         s.camera.far = kMaxLength;
       }},
      {"everything scaled 1e-6",
       [](scene::Scene& s) {
         for (scene::Object& o : s.objects) o.transform.scale = glm::vec3(kMinLength);
       }},
      {"sphere far away and huge",
       [](scene::Scene& s) {
         s.objects[0].transform.translate = glm::vec3(-kMaxCoordinate);
         std::get<scene::PrimitiveSpec>(s.objects[0].mesh).radius = kMaxLength;
       }},
      {"sphere tiny", [](scene::Scene& s) { std::get<scene::PrimitiveSpec>(s.objects[0].mesh).radius = kMinLength; }},
      {"rotation huge", [](scene::Scene& s) { s.objects[0].transform.rotate = glm::vec3(3e38f); }},
      {"exposure largest", [](scene::Scene& s) { s.render.exposure = kMaxExposure; }},
      {"exposure tiny", [](scene::Scene& s) { s.render.exposure = 1e-38f; }},
      {"background largest", [big](scene::Scene& s) { s.render.background = big; }},
      {"screen interpolation, MSAA",
       [](scene::Scene& s) {
         s.render.interpolation = scene::Interpolation::Screen;
         s.render.samples = 4;
       }},
  };
  return c;
}

TEST(FiniteOutputs, EveryRangeEndOnEveryModelAndBackend) {
  for (int model : kModels)
    for (const Case& c : rangeEnds()) {
      scene::Scene s = baseScene(model);
      c.edit(s);
      expectFiniteOutputs(s, std::string(shading::modelName(model)) + ": " + c.name);
    }
}

// The largest values all at once (colours, intensities, exponents, exposure), and the
// brightest light there can be: on the surface, with the smallest quadratic attenuation
// (1 / max(q d^2, 1e-20): 1e20 times 1e12 of radiance), over the sharpest lobes. Their
// products overflow float; the per-light clamp keeps the sum finite (and a shadowed
// point's 0 visibility away from infinity).
TEST(FiniteOutputs, AllLargestValuesAtOnce) {
  for (int model : kModels) {
    for (const char* lobes : {"alphas largest", "alphas smallest"}) {
      scene::Scene s = baseScene(model);
      for (const Case& c : rangeEnds())
        if ((c.name.find("largest") != std::string::npos && c.name.find("alphas") == std::string::npos &&
             c.name != "attenuation largest") ||
            c.name == lobes || c.name == "lights on the surfaces")
          c.edit(s);
      setLights(s, [](scene::Light& l) { l.attenuation = {0.0f, 0.0f, 1e-38f}; });
      expectFiniteOutputs(s, std::string(shading::modelName(model)) + ": all largest, " + lobes);
    }
  }
}

// The values of the issue are refused, naming the key and the range.
TEST(FiniteOutputs, TheValuesThatMadeNaNAreRefused) {
  auto error = [](const std::string& json) {
    try {
      scene::parseSceneText(json, "s.json");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error(R"({"materials": {"w": {"model": "ward", "alpha_x": 1e-25}}})"),
            "s.json: materials.w.alpha_x: expected a number in [0.001, 1e+06], got 1e-25");
  EXPECT_EQ(error(R"({"materials": {"a": {"model": "ashikhmin-shirley", "alpha_y": 1e30}}})"),
            "s.json: materials.a.alpha_y: expected a number in [0.001, 1e+06], got 1e+30");
  EXPECT_EQ(error(R"({"lights": [{"type": "point", "position": [0, 1e20, 0]}]})"),
            "s.json: lights[0].position[1]: expected a number in [-1e+06, 1e+06], got 1e+20");
  EXPECT_EQ(error(R"({"objects": [{"transform": {"scale": [1e30, 1e-30, 1]}}]})"),
            "s.json: objects[0].transform.scale[0]: expected a number in [1e-06, 1e+06], got 1e+30");
  EXPECT_EQ(error(R"({"lights": [{"type": "ambient", "intensity": 3e38}]})"),
            "s.json: lights[0].intensity: expected a number in [0, 1e+06], got 3e+38");
  EXPECT_EQ(error(R"({"render": {"exposure": 1e7}})"),
            "s.json: render.exposure: expected a number in (0, 1e+06], got 1e+07");
}

}  // namespace
}  // namespace shadelab
