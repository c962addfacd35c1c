// Image-based lighting (docs/environment.md) on both backends, one test per behaviour with the
// backend as its parameter: the white furnace, the orientation of the map on a mirror, the
// background, the ambient light's meaning for physically based models. The backends'
// agreement: tests/integration/cross_backend_test.cpp.
#include "support/render_support.h"
#include "support/scenes.h"

#include <shadelab/environment/environment.h>
#include <shadelab/scene/prepared_scene.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

#include <cmath>

namespace shadelab {
namespace {

using render::BackendKind;

class Environment : public testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    if (GetParam() == BackendKind::Gl && test::glTestsSkipped()) GTEST_SKIP() << "SHADELAB_SKIP_GL=1";
  }
  // The linear image (not tone mapped).
  Image render(const scene::PreparedScene& p) const {
    render::RenderOptions o;
    o.backend = GetParam();
    return test::sharedRenderer().render(p, o).image;
  }
  Image render(const scene::Scene& s) const { return render(scene::prepareScene(s)); }
};

// The furnace sphere, finely tessellated: interpolated normals close to the sphere's.
scene::Scene sphereIn(const scene::Material& material, int size = 64) {
  scene::PrimitiveSpec mesh;
  mesh.stacks = 96;
  mesh.slices = 192;
  return test::sphereInEnvironment(material, size, mesh);
}

scene::Material lambert(float albedo) {
  scene::Material m;
  m.model = shading::MODEL_LAMBERT;
  m.diffuse = glm::vec3(albedo);
  return m;
}

scene::Material metal(float roughness, bool compensation) {
  scene::Material m;
  m.model = shading::MODEL_COOK_TORRANCE;
  m.baseColor = glm::vec3(1.0f);
  m.metallic = 1.0f;
  m.roughness = roughness;
  m.energyCompensation = compensation;
  return m;
}

// The pixels whose centre sees the sphere at n.v >= cosLimit (away from the silhouette,
// where the mesh's interpolated normals differ most from the sphere's).
template <class F>
void forInterior(int size, float cosLimit, F&& f) {
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const float px = ((float(x) + 0.5f) / float(size) - 0.5f) * 2.2f,
                  py = (0.5f - (float(y) + 0.5f) / float(size)) * 2.2f;
      const float r2 = px * px + py * py;
      if (r2 < 1.0f && std::sqrt(1.0f - r2) >= cosLimit) f(x, y, glm::vec3(px, py, std::sqrt(1.0f - r2)));
    }
}

TEST_P(Environment, WhiteLambertInAUniformEnvironmentIsOne) {
  const Image img = render(sphereIn(lambert(1.0f)));
  int n = 0;
  forInterior(64, 0.05f, [&](int x, int y, glm::vec3) {
    EXPECT_NEAR(img.at(x, y).x, 1.0f, 1e-3f) << x << "," << y;
    ++n;
  });
  EXPECT_GT(n, 2500);
}

TEST_P(Environment, WhiteRoughMetalWithCompensationIsOne) {
  const Image on = render(sphereIn(metal(1.0f, true)));
  const Image off = render(sphereIn(metal(1.0f, false)));
  forInterior(64, 0.2f, [&](int x, int y, glm::vec3 n) {
    EXPECT_NEAR(on.at(x, y).x, 1.0f, 0.02f) << x << "," << y;
    // Without it the single-scattering lobe loses E_ss's complement: 1 - ln 2 at normal
    // incidence for roughness 1 (energy_test.cpp), more at grazing.
    EXPECT_LT(off.at(x, y).x, 0.9f);
    if (n.z > 0.999f) {
      EXPECT_NEAR(off.at(x, y).x, 1.0 - std::log(2.0), 0.01);
    }
  });
}

TEST_P(Environment, AmbientLightOnPhysicallyBasedModelsIsAUniformEnvironment) {
  scene::Material gold;
  gold.model = shading::MODEL_COOK_TORRANCE;
  gold.baseColor = {1.0f, 0.78f, 0.34f};
  gold.metallic = 1.0f;
  gold.roughness = 0.4f;
  scene::Scene env = sphereIn(gold);
  env.lights[0].intensity = 0.7f;
  scene::Scene ambient = env;
  ambient.lights[0] = scene::Light{};
  ambient.lights[0].type = shading::LIGHT_AMBIENT;
  ambient.lights[0].intensity = 0.7f;
  const Image a = render(env), b = render(ambient);
  forInterior(64, 0.05f, [&](int x, int y, glm::vec3) {
    EXPECT_NEAR(a.at(x, y).x, b.at(x, y).x, 1e-5f);
    EXPECT_NEAR(a.at(x, y).z, b.at(x, y).z, 1e-5f);
  });
  // A metal reflects it through Fresnel: gold's blue is far below its red.
  EXPECT_GT(b.at(32, 32).x, 2.0f * b.at(32, 32).z);
}

TEST_P(Environment, OneBrightTexelLandsWhereAMirrorReflectsIt) {
  // The texel at (u, v) ~ (0.6, 0.55): its direction d reaches the eye from the sphere point
  // whose normal is normalize(d + v), v = +Z.
  environment::EquirectMap map(256, 128);
  const int tx = int(0.6f * 256.0f), ty = int((1.0f - 0.55f) * 128.0f);
  map.set(tx, ty, glm::vec3(5000.0f));
  const glm::vec3 d = environment::texelDirection(map, tx, ty);
  const glm::vec3 n = glm::normalize(d + glm::vec3(0.0f, 0.0f, 1.0f));
  const int size = 128;
  const float ex = (n.x / 2.2f + 0.5f) * float(size), ey = (0.5f - n.y / 2.2f) * float(size);
  scene::PreparedScene p = scene::prepareScene(sphereIn(metal(0.0f, false), size));
  test::useEnvironmentMap(p, map);
  const Image img = render(p);
  int bx = 0, by = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      if (img.at(x, y).x > img.at(bx, by).x) {
        bx = x;
        by = y;
      }
  EXPECT_NEAR(float(bx) + 0.5f, ex, 1.5f);
  EXPECT_NEAR(float(by) + 0.5f, ey, 1.5f);
  EXPECT_GT(img.at(bx, by).x, 10.0f);
}

TEST_P(Environment, BackgroundShowsTheMapAndItsBlur) {
  scene::Scene s = sphereIn(lambert(0.5f), 32);
  s.lights[0].preset = "studio";
  s.lights[0].background = true;
  s.lights[0].intensity = 0.5f;
  s.lights[0].rotation = 30.0f;
  s.camera.projection = scene::Projection::Perspective;
  s.camera.fovY = 100.0f;
  s.objects.clear();
  for (float blur : {0.0f, 0.4f}) {
    s.lights[0].blur = blur;
    const scene::PreparedScene p = scene::prepareScene(s);
    const Image img = render(p);
    shading::EnvironmentSampler sampler = p.environment->sampler();
    const glm::mat4 worldFromClip = glm::inverse(p.clipFromWorld);
    for (int y : {3, 16, 29})
      for (int x : {2, 17, 30}) {
        const glm::vec2 ndc((float(x) + 0.5f) / 32.0f * 2.0f - 1.0f, 1.0f - (float(y) + 0.5f) / 32.0f * 2.0f);
        const glm::vec4 a = worldFromClip * glm::vec4(ndc, -1.0f, 1.0f), b = worldFromClip * glm::vec4(ndc, 1.0f, 1.0f);
        const glm::vec3 dir = glm::normalize(glm::vec3(b) / b.w - glm::vec3(a) / a.w);
        const glm::vec3 want = sampler.environmentBackground(p.environmentLighting, dir);
        EXPECT_NEAR(img.at(x, y).x, want.x, 1e-3f * want.x + 1e-5f) << blur << " " << x << "," << y;
        EXPECT_NEAR(img.at(x, y).z, want.z, 1e-3f * want.z + 1e-5f);
        EXPECT_EQ(img.at(x, y).w, 1.0f);  // the environment is opaque
      }
  }
}

INSTANTIATE_TEST_SUITE_P(BothBackends, Environment, testing::Values(BackendKind::Gl, BackendKind::Cpu),
                         [](const testing::TestParamInfo<BackendKind>& info) {
                           return std::string(render::toString(info.param));
                         });

}  // namespace
}  // namespace shadelab
