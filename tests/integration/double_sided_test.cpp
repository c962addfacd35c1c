// Double-sided materials (glTF's doubleSided, the scene format's double_sided) on both
// backends: a plane seen from behind is drawn and lit with its normal reversed, as glTF 2.0
// specification 3.9.6 asks, by every shading frequency; a single-sided one is culled (or,
// with cull none, lit as its front: black here).
#include "support/render_support.h"
#include "support/scenes.h"
#include "support/shading_reference.h"

#include <shadelab/core/color.h>
#include <shadelab/render/draw_order.h>
#include <shadelab/scene/back_sides.h>
#include <shadelab/scene/prepared_scene.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <cmath>

namespace shadelab {
namespace {

using render::BackendKind;

// The 2 x 2 plane y = 0 (front +y) seen from below by an orthographic camera, 1.8 across;
// image right is +x, up is +z.
scene::Scene planeFromBelow(bool doubleSided, int size = 48) {
  scene::Scene s = test::whiteLambertScene(size);
  s.materials["white"].doubleSided = doubleSided;
  s.objects = {test::primitiveObject("plane", {0.0f, 0.0f, 0.0f}, 2.0f, "white")};
  s.camera.projection = scene::Projection::Orthographic;
  s.camera.position = {0.0f, -5.0f, 0.0f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.up = {0.0f, 0.0f, 1.0f};
  s.camera.height = 1.8f;
  return s;
}

// The world point of the plane that pixel (x, y) sees in planeFromBelow.
glm::vec3 pointSeenFromBelow(const scene::Scene& s, int x, int y) {
  const float h = s.camera.height;
  return {((float(x) + 0.5f) / float(s.render.width) - 0.5f) * h, 0.0f,
          (0.5f - (float(y) + 0.5f) / float(s.render.height)) * h};
}

TEST(DoubleSided, BackOfAPlaneIsLitWithTheReversedNormalByEveryShadingOnBothBackends) {
  // A sun shining up at 30 degrees from the vertical: the back (normal -y) gets n.l = cos 30.
  scene::Scene s = planeFromBelow(true);
  s.lights = {test::directionalLight({std::sin(test::rad(30.0)), std::cos(test::rad(30.0)), 0.0f}, std::nullopt)};
  const float expected = srgbEncode(glm::vec3(float(std::cos(test::rad(30.0))))).x;
  for (const BackendKind backend : {BackendKind::Gl, BackendKind::Cpu})
    for (const scene::Shading shading : {scene::Shading::Flat, scene::Shading::Gouraud, scene::Shading::Phong})
      for (const scene::CullMode cull : {scene::CullMode::Back, scene::CullMode::None}) {
        SCOPED_TRACE(std::string(render::toString(backend)) + " " + std::string(scene::toString(shading)) + " cull " +
                     std::string(scene::toString(cull)));
        s.render.shading = shading;
        s.render.cull = cull;
        const Image img = test::renderScene(s, backend).encoded;
        for (int y = 0; y < img.height(); ++y)
          for (int x = 0; x < img.width(); ++x) {
            ASSERT_NEAR(img.at(x, y).x, expected, 1.0 / 255.0) << x << "," << y;
            ASSERT_EQ(img.at(x, y).w, 1.0f) << x << "," << y;
          }
      }
}

TEST(DoubleSided, SingleSidedBackIsCulledOrLitAsItsFront) {
  scene::Scene s = planeFromBelow(false);
  s.lights = {test::directionalLight({0.0f, 1.0f, 0.0f}, std::nullopt)};
  for (const BackendKind backend : {BackendKind::Gl, BackendKind::Cpu}) {
    SCOPED_TRACE(render::toString(backend));
    s.render.cull = scene::CullMode::Back;
    const Image culled = test::renderScene(s, backend).encoded;
    EXPECT_EQ(culled.at(24, 24).w, 0.0f);  // background
    s.render.cull = scene::CullMode::None;
    const Image front = test::renderScene(s, backend).encoded;
    EXPECT_EQ(front.at(24, 24).w, 1.0f);
    EXPECT_EQ(front.at(24, 24).x, 0.0f);  // the front's normal +y faces away from the light
  }
}

TEST(DoubleSided, CookTorranceBackUnderAPointLightMatchesTheReferenceBrdf) {
  // Per pixel, under a point light below the plane: glTF 2.0 Appendix B.3.5 in double
  // precision (shading_reference.h) with n = -y and v = -y (the orthographic view).
  scene::Scene s = planeFromBelow(true, 64);
  scene::Material& m = s.materials["white"];
  m.model = shading::MODEL_COOK_TORRANCE;
  m.baseColor = {0.8f, 0.4f, 0.2f};
  m.metallic = 0.3f;
  m.roughness = 0.4f;
  const glm::vec3 lightPosition(0.3f, -1.0f, 0.2f);
  s.lights = {test::light(shading::LIGHT_POINT, lightPosition, {0.0f, -1.0f, 0.0f}, 2.0f)};
  s.render.shading = scene::Shading::Phong;
  for (const BackendKind backend : {BackendKind::Gl, BackendKind::Cpu}) {
    SCOPED_TRACE(render::toString(backend));
    const Image img = test::renderScene(s, backend).encoded;
    for (int y = 0; y < img.height(); ++y)
      for (int x = 0; x < img.width(); ++x) {
        const glm::dvec3 p(pointSeenFromBelow(s, x, y));
        const glm::dvec3 toLight = glm::dvec3(lightPosition) - p;
        const glm::dvec3 l = glm::normalize(toLight);
        const glm::dvec3 n(0.0, -1.0, 0.0);
        const glm::dvec3 brdf =
            test::gltfMetallicRoughnessBrdf(glm::dvec3(m.baseColor), m.metallic, m.roughness, n, l, n);
        const glm::dvec3 c = brdf * glm::dot(n, l) * 2.0;  // intensity 2, attenuation (1, 0, 0): none
        const glm::vec3 want = srgbEncode(toneMap(glm::vec3(c), s.render.toneMap, s.render.exposure));
        for (int k = 0; k < 3; ++k) ASSERT_NEAR(img.at(x, y)[k], want[k], 2.0 / 255.0) << x << "," << y << " " << k;
      }
  }
}

TEST(DoubleSided, BackSidesFollowOpaqueItemsAndPrecedeBlendedOnes) {
  scene::Scene s = planeFromBelow(true);
  s.materials["white"].opacity = 0.5f;
  const scene::PreparedScene prepared = scene::prepareScene(s);
  scene::BackSides backSides;
  const scene::PreparedScene& drawn = backSides.expand(prepared);
  ASSERT_EQ(drawn.items.size(), 2u);
  EXPECT_EQ(drawn.items[0].name, drawn.items[1].name + " (back side)");
  const geometry::Mesh& front = *drawn.items[1].mesh;
  const geometry::Mesh& back = *drawn.items[0].mesh;
  ASSERT_EQ(back.indices.size(), front.indices.size());
  for (std::size_t t = 0; t < front.triangleCount(); ++t) {
    EXPECT_EQ(back.indices[3 * t], front.indices[3 * t]);
    EXPECT_EQ(back.indices[3 * t + 1], front.indices[3 * t + 2]);
    EXPECT_EQ(back.indices[3 * t + 2], front.indices[3 * t + 1]);
  }
  for (std::size_t i = 0; i < front.vertexCount(); ++i) {
    EXPECT_EQ(back.normals[i], -front.normals[i]);
    EXPECT_EQ(back.tangents[i], -front.tangents[i]);
  }
  // Both blended, back faces culled, the back side first; the same mesh next frame.
  const std::vector<render::DrawStep> steps = render::drawOrder(drawn);
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].item, 0u);
  EXPECT_EQ(steps[1].item, 1u);
  for (const render::DrawStep& step : steps) {
    EXPECT_EQ(step.cull, render::CullFace::Back);
    EXPECT_TRUE(step.blend);
  }
  const auto backMesh = drawn.items[0].mesh;
  EXPECT_EQ(backSides.expand(prepared).items[0].mesh, backMesh);
  // Opaque: the back side after the item (its insides then fail the depth test).
  scene::PreparedScene opaque = prepared;
  opaque.items[0].material.opacity = 1.0f;
  const scene::PreparedScene& opaqueDrawn = backSides.expand(opaque);
  ASSERT_EQ(opaqueDrawn.items.size(), 2u);
  EXPECT_EQ(opaqueDrawn.items[1].name, opaqueDrawn.items[0].name + " (back side)");
  EXPECT_EQ(opaqueDrawn.items[1].mesh, backMesh);
  // No double-sided item: the scene itself.
  scene::PreparedScene single = prepared;
  single.items[0].material.doubleSided = false;
  EXPECT_EQ(&backSides.expand(single), &single);
}

}  // namespace
}  // namespace shadelab
