#include <shadelab/lab/exact.h>

#include <shadelab/core/error.h>
#include <shadelab/lab/metrics.h>
#include <shadelab/render/cpu/cpu_backend.h>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>

namespace shadelab::lab {
namespace {

using scene::PrimitiveSpec;

// One object of `primitive` at the origin under one directional light (travelling along
// `lightDir`), lambert material, orthographic camera on +z whose view is 2.5 units tall.
scene::Scene oneObject(const PrimitiveSpec& primitive, int size, glm::vec3 lightDir) {
  scene::Scene s;
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {0.0f, 0.0f, 5.0f};
  s.camera.target = glm::vec3(0.0f);
  s.camera.height = 2.5f;
  s.camera.near = 1.0f;
  s.camera.far = 10.0f;
  scene::Light l;
  l.type = shading::LIGHT_DIRECTIONAL;
  l.direction = lightDir;
  l.color = glm::vec3(1.0f);
  l.intensity = 1.0f;
  s.lights.push_back(l);
  scene::Material m;
  m.model = shading::MODEL_LAMBERT;
  m.diffuse = {0.8f, 0.6f, 0.4f};
  m.ambient = glm::vec3(0.0f);
  s.materials["m"] = m;
  scene::Object o;
  o.name = "shape";
  o.mesh = primitive;
  o.material = "m";
  s.objects.push_back(o);
  s.render.width = s.render.height = size;
  s.render.background = {0.1f, 0.2f, 0.3f};
  return s;
}

PrimitiveSpec primitive(const std::string& name) {
  PrimitiveSpec p;
  p.primitive = name;
  return p;
}

// A lambert sphere under a directional light equals the closed form
// diffuse * max(n.l, 0) at every pixel centre, n = (x, y, sqrt(1 - x^2 - y^2)).
TEST(Exact, LambertSphereMatchesClosedFormAtEveryPixel) {
  const int size = 96;
  const glm::vec3 dir = glm::normalize(glm::vec3(-1.0f, -2.0f, -3.0f));
  const scene::PreparedScene s = scene::prepareScene(oneObject(primitive("uv-sphere"), size, dir));
  const Image img = renderExact(s, 2).image;
  ASSERT_EQ(img.width(), size);
  int covered = 0;
  for (int r = 0; r < size; ++r)
    for (int x = 0; x < size; ++x) {
      // Pixel centre in world units: the view spans [-1.25, 1.25] in x and y; row 0 on top.
      const double wx = (2.0 * (x + 0.5) / size - 1.0) * 1.25;
      const double wy = (1.0 - 2.0 * (r + 0.5) / size) * 1.25;
      const double rho2 = wx * wx + wy * wy;
      if (std::abs(rho2 - 1.0) < 1e-4) continue;  // on the silhouette itself: float rounding decides
      const glm::vec4 got = img.at(x, r);
      if (rho2 > 1.0) {
        EXPECT_EQ(got, glm::vec4(0.1f, 0.2f, 0.3f, 0.0f)) << x << ", " << r;
        continue;
      }
      ++covered;
      const glm::dvec3 n(wx, wy, std::sqrt(1.0 - rho2));
      const double nl = std::max(0.0, glm::dot(n, -glm::dvec3(dir)));
      EXPECT_NEAR(got.x, 0.8 * nl, 2e-6) << x << ", " << r;
      EXPECT_NEAR(got.y, 0.6 * nl, 2e-6) << x << ", " << r;
      EXPECT_NEAR(got.z, 0.4 * nl, 2e-6) << x << ", " << r;
      EXPECT_EQ(got.w, 1.0f);
    }
  // pi / 4 * (size / 1.25)^2 pixel centres lie inside the unit disc.
  EXPECT_NEAR(covered, 3.14159 / 4.0 * (size / 1.25) * (size / 1.25), 0.02 * covered);
}

TEST(Exact, SameImageForAnyThreadCountAndCoverageIsTheItem) {
  scene::Scene sc = oneObject(primitive("torus"), 48, {0.0f, -1.0f, -1.0f});
  sc.objects[0].transform.rotate = {60.0f, 0.0f, 0.0f};
  sc.render.samples = 4;
  const scene::PreparedScene s = scene::prepareScene(sc);
  const ExactRender a = renderExactWithCoverage(s, 1);
  const ExactRender b = renderExactWithCoverage(s, 3);
  EXPECT_EQ(a.result.image.pixels(), b.result.image.pixels());
  EXPECT_EQ(a.coverage.label, b.coverage.label);
  int mixed = 0, hit = 0;
  for (std::size_t i = 0; i < a.coverage.label.size(); ++i) {
    const float alpha = a.result.image.pixels()[i].w;
    mixed += a.coverage.mixed[i];
    hit += a.coverage.label[i] == 0;
    // The label is the majority of 4 samples: covered when alpha > 1/2, not when < 1/2.
    if (alpha > 0.5f) {
      EXPECT_EQ(a.coverage.label[i], 0);
    } else if (alpha < 0.5f) {
      EXPECT_EQ(a.coverage.label[i], -1);
    }
    EXPECT_EQ(a.coverage.mixed[i] != 0, alpha > 0.0f && alpha < 1.0f);
  }
  EXPECT_GT(mixed, 20);  // the torus's outline and its hole
  EXPECT_GT(hit, 200);
  EXPECT_EQ(a.result.stats.fragmentInvocations,
            std::uint64_t(std::lround(4.0 * double([&] {
                                        double sum = 0.0;
                                        for (const glm::vec4& p : a.result.image.pixels()) sum += double(p.w);
                                        return sum;
                                      }()))));
}

// A ray down -z at (x, y) from z = 10, against a one-object scene.
std::optional<SurfaceHit> shoot(const scene::PreparedScene& s, double x, double y) {
  return intersectScene(s, {x, y, 10.0}, {0.0, 0.0, -1.0}, 0.0, 100.0);
}

TEST(Exact, HitsPointsNormalsAndTangentsOfEachShape) {
  const glm::vec3 light(0.0f, 0.0f, -1.0f);
  struct Case {
    std::string name;
    double x, y;
    float z;            // expected hit depth
    glm::vec3 normal;   // expected outward normal
    glm::vec3 tangent;  // expected analytic tangent (geometry/primitives.h)
  };
  const std::vector<Case> cases{
      // Sphere r 1 at (0.6, 0): phi = atan2(0.6, 0.8), tangent (cos phi, 0, -sin phi).
      {"uv-sphere", 0.6, 0.0, 0.8f, {0.6f, 0.0f, 0.8f}, {0.8f, 0.0f, -0.6f}},
      {"icosphere", 0.0, 0.6, 0.8f, {0.0f, 0.6f, 0.8f}, {1.0f, 0.0f, 0.0f}},
      // Cube side 2: the +Z face, tangent +X.
      {"cube", 0.3, -0.2, 1.0f, {0.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 0.0f}},
      // Cylinder r 1: side at z = 1 (x = 0), tangent (1, 0, 0).
      {"cylinder", 0.0, 0.5, 1.0f, {0.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 0.0f}},
      // Cone r 1, height 2: at y = 0 the radius is 1/2; normal normalize(h cos phi.., r, ..) = (0, 1, 2)/sqrt 5.
      {"cone", 0.0, 0.0, 0.5f, glm::normalize(glm::vec3(0.0f, 1.0f, 2.0f)), {1.0f, 0.0f, 0.0f}},
      // Torus R 1, r 0.25: the outer equator at z = 1.25.
      {"torus", 0.0, 0.0, 1.25f, {0.0f, 0.0f, 1.0f}, {1.0f, 0.0f, 0.0f}},
  };
  for (const Case& c : cases) {
    const scene::PreparedScene s = scene::prepareScene(oneObject(primitive(c.name), 8, light));
    const std::optional<SurfaceHit> h = shoot(s, c.x, c.y);
    ASSERT_TRUE(h.has_value()) << c.name;
    EXPECT_NEAR(h->position.z, c.z, 1e-5f) << c.name;
    EXPECT_NEAR(glm::length(h->normal - c.normal), 0.0f, 1e-5f) << c.name;
    EXPECT_NEAR(glm::length(glm::vec3(h->tangent) - c.tangent), 0.0f, 1e-5f) << c.name;
    EXPECT_EQ(h->tangent.w, 1.0f);
  }
  // Torus: through the hole there is nothing; cube faces' tangents follow geometry::cube.
  const scene::PreparedScene torus = scene::prepareScene(oneObject(primitive("torus"), 8, light));
  scene::Scene rotated = oneObject(primitive("torus"), 8, light);
  rotated.objects[0].transform.rotate = {90.0f, 0.0f, 0.0f};  // hole facing +z
  EXPECT_FALSE(shoot(scene::prepareScene(rotated), 0.0, 0.0).has_value());
  EXPECT_TRUE(shoot(scene::prepareScene(rotated), 1.0, 0.0).has_value());
  // Each face of the cube, shot from outside along its normal: the tangents of geometry::cube.
  const scene::PreparedScene cube = scene::prepareScene(oneObject(primitive("cube"), 8, light));
  const std::vector<std::pair<glm::vec3, glm::vec3>> faces{{{1, 0, 0}, {0, 0, -1}}, {{-1, 0, 0}, {0, 0, 1}},
                                                           {{0, 0, 1}, {1, 0, 0}},  {{0, 0, -1}, {-1, 0, 0}},
                                                           {{0, 1, 0}, {1, 0, 0}},  {{0, -1, 0}, {1, 0, 0}}};
  for (const auto& [n, t] : faces) {
    const glm::dvec3 offset =
        glm::dvec3(0.1, 0.2, 0.3) - glm::dvec3(n) * glm::dot(glm::dvec3(n), glm::dvec3(0.1, 0.2, 0.3));
    const std::optional<SurfaceHit> h = intersectScene(cube, glm::dvec3(n) * 5.0 + offset, -glm::dvec3(n), 0.0, 100.0);
    ASSERT_TRUE(h.has_value());
    EXPECT_NEAR(h->t, 4.0, 1e-9);
    EXPECT_EQ(h->normal, n);
    EXPECT_EQ(glm::vec3(h->tangent), t) << n.x << " " << n.y << " " << n.z;
  }
}

TEST(Exact, BackFacesAreCulledUnlessCullIsNone) {
  scene::Scene sc = oneObject(primitive("plane"), 8, {0.0f, -1.0f, 0.0f});
  sc.objects[0].transform.rotate = {-90.0f, 0.0f, 0.0f};  // +Y -> -Z: facing away from the camera
  EXPECT_FALSE(shoot(scene::prepareScene(sc), 0.0, 0.0).has_value());
  sc.render.cull = scene::CullMode::None;
  const std::optional<SurfaceHit> h = shoot(scene::prepareScene(sc), 0.0, 0.0);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->normal.z, -1.0f, 1e-6f);  // not flipped
}

TEST(Exact, DoubleSidedBacksAreKeptWithTheFrameReversed) {
  scene::Scene sc = oneObject(primitive("plane"), 8, {0.0f, 0.0f, 1.0f});
  sc.objects[0].transform.rotate = {-90.0f, 0.0f, 0.0f};  // +Y -> -Z: facing away from the camera
  sc.materials["m"].doubleSided = true;
  for (const scene::CullMode cull : {scene::CullMode::Back, scene::CullMode::None}) {
    sc.render.cull = cull;
    const scene::PreparedScene prepared = scene::prepareScene(sc);
    const std::optional<SurfaceHit> h = shoot(prepared, 0.0, 0.0);
    ASSERT_TRUE(h.has_value());
    EXPECT_NEAR(h->normal.z, 1.0f, 1e-6f);    // toward the camera
    EXPECT_NEAR(h->tangent.x, -1.0f, 1e-6f);  // the plane's +X tangent reversed, w too
    EXPECT_EQ(h->tangent.w, -1.0f);
    // Lambert red 0.8: lit with n.l = 1 by a light from the camera's side (travelling -z),
    // dark under one from the plane's front side (travelling +z).
    sc.lights[0].direction = {0.0f, 0.0f, -1.0f};
    const Image img = renderExact(scene::prepareScene(sc), 1).image;
    EXPECT_NEAR(img.at(4, 4).x, 0.8f, 1e-6f);
    sc.lights[0].direction = {0.0f, 0.0f, 1.0f};
    EXPECT_NEAR(renderExact(scene::prepareScene(sc), 1).image.at(4, 4).x, 0.0f, 1e-6f);
  }
}

TEST(Exact, UnlitShowsItsBaseColourWhateverTheLights) {
  scene::Scene sc = oneObject(primitive("uv-sphere"), 16, glm::normalize(glm::vec3(-1.0f, -2.0f, -3.0f)));
  scene::Material& m = sc.materials["m"];
  m.model = shading::MODEL_UNLIT;
  m.baseColor = {0.7f, 0.5f, 0.25f};
  m.emissive = {1.0f, 1.0f, 1.0f};  // ignored (KHR_materials_unlit)
  const Image img = renderExact(scene::prepareScene(sc), 1).image;
  for (int y = 6; y < 10; ++y)
    for (int x = 6; x < 10; ++x) EXPECT_EQ(img.rgb(x, y), m.baseColor) << x << "," << y;
}

TEST(Exact, LightsWithShadowsAreBlockedByOtherShapes) {
  // A 4 x 4 plane facing the camera at z = -1 and a ball of radius 0.3 at z = 0.5, lit along
  // (1, 0, -1): the ball's shadow falls around x = 1.5 on the plane, away from the ball's image.
  PrimitiveSpec wall = primitive("plane");
  wall.size = 4.0f;
  scene::Scene sc = oneObject(wall, 64, glm::normalize(glm::vec3(1.0f, 0.0f, -1.0f)));
  sc.camera.height = 4.0f;
  sc.objects[0].transform.rotate = {90.0f, 0.0f, 0.0f};  // +Y -> +Z
  sc.objects[0].transform.translate = {0.0f, 0.0f, -1.0f};
  scene::Object ball;
  ball.name = "ball";
  PrimitiveSpec p = primitive("uv-sphere");
  p.radius = 0.3f;
  ball.mesh = p;
  ball.material = "m";
  ball.transform.translate = {0.0f, 0.0f, 0.5f};
  sc.objects.push_back(ball);
  // Pixel 56 of row 32 sees (1.53, -0.03) on the plane, inside the shadow's ellipse (semi-axes
  // 0.42 in x, 0.3 in y); pixel 8 sees (-1.47, -0.03), in the light.
  const auto pixel = [&](int x) { return renderExact(scene::prepareScene(sc), 1).image.at(x, 32); };
  const float lit = 0.8f * std::sqrt(0.5f);  // n.l = cos 45 degrees
  EXPECT_NEAR(pixel(56).x, lit, 1e-5f);      // lights without `shadows` see everything
  sc.lights[0].shadows = scene::ShadowSettings{};
  EXPECT_EQ(pixel(56).x, 0.0f);  // no ambient light in this scene
  EXPECT_NEAR(pixel(8).x, lit, 1e-5f);
}

TEST(Exact, RejectsShapesItCannotRayCast) {
  const scene::PreparedScene s = scene::prepareScene(oneObject(primitive("pyramid"), 8, {0.0f, -1.0f, 0.0f}));
  try {
    renderExact(s, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'shape' is a pyramid"), std::string::npos) << e.what();
  }
}

// The conventions agree with the rasterizer's: a finely tessellated Phong-shaded sphere seen
// by a perspective camera, with MSAA, matches the exact render within 40 dB inside and
// within 2 pixels' worth of edge error on the silhouette.
TEST(Exact, FineMeshOnTheCpuBackendConvergesToTheExactImage) {
  scene::Scene sc = oneObject(primitive("uv-sphere"), 96, glm::normalize(glm::vec3(-1.0f, -1.0f, -2.0f)));
  sc.camera.projection = scene::Projection::Perspective;
  sc.camera.position = {0.5f, 0.8f, 4.0f};
  sc.materials["m"].model = shading::MODEL_BLINN_PHONG;
  sc.materials["m"].specular = glm::vec3(0.5f);
  std::get<PrimitiveSpec>(sc.objects[0].mesh).stacks = 200;
  std::get<PrimitiveSpec>(sc.objects[0].mesh).slices = 400;
  sc.render.samples = 4;
  sc.render.shading = scene::Shading::Phong;
  const scene::PreparedScene s = scene::prepareScene(sc);
  const ExactRender exact = renderExactWithCoverage(s, 0);
  render::RenderOptions o;
  o.backend = render::BackendKind::Cpu;
  const Image raster = render::cpu::renderCPU(s, o).image;
  const Comparison c = compareImages(exact.result.image, raster, makeRegions(exact.coverage), s.render);
  EXPECT_GT(c.interior.psnr, 50.0);
  EXPECT_GT(c.all.psnr, 35.0);
  EXPECT_GT(c.all.ssim, 0.99);
  EXPECT_LT(c.interior.peakShift, 1.0);
}

}  // namespace
}  // namespace shadelab::lab
