// The fast paths against the reference path (--isa scalar, reference.h), on scenes that take
// every loop of the rasterizers and every sink: every instruction set this CPU has and both
// strategies cover and write the very same samples as the reference (equal write counts,
// fragment and triangle counts, alpha), and their colours agree to 5e-5, relative above 1
// (the fast paths' kernels contract products into FMAs and call libmvec's vector pow, exp and
// log where the reference calls libm's: measured at most 1.5e-5, on the highlight of the
// normal-mapped anisotropic cook-torrance; a wrong term or a wrong pixel is off by far more).
#include <shadelab/render/cpu/cpu_backend.h>

#include "support/scenes.h"

#include <shadelab/core/error.h>
#include <shadelab/render/cpu/isa.h>
#include <shadelab/scene/prepared_scene.h>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace shadelab::render::cpu {
namespace {

using scene::Shading;

constexpr float kColorTolerance = 5e-5f;

RenderResult renderWith(const scene::PreparedScene& s, CpuIsa isa, RasterStrategy strategy = RasterStrategy::Tiled) {
  RenderOptions o;
  o.backend = BackendKind::Cpu;
  o.isa = isa;
  o.strategy = strategy;
  o.threads = 2;
  o.countWrites = true;
  return renderCPU(s, o);
}

// Renders `s` with the reference and with every fast path, and checks them against it.
void expectFastPathsMatchTheReference(const scene::PreparedScene& s, const std::string& what) {
  SCOPED_TRACE(what);
  const RenderResult reference = renderWith(s, CpuIsa::Scalar);
  ASSERT_GT(reference.stats.fragmentInvocations, 200u) << "the scene draws something";
  for (CpuIsa isa : {CpuIsa::X86_64, CpuIsa::Avx2, CpuIsa::Avx512}) {
    if (!cpuHas(isa)) continue;
    for (RasterStrategy strategy : {RasterStrategy::Tiled, RasterStrategy::Scanline}) {
      const std::string path =
          std::string(toString(isa)) + (strategy == RasterStrategy::Tiled ? " tiled" : " scanline");
      const RenderResult fast = renderWith(s, isa, strategy);
      EXPECT_EQ(fast.stats.fragmentInvocations, reference.stats.fragmentInvocations) << path;
      EXPECT_EQ(fast.stats.trianglesDrawn, reference.stats.trianglesDrawn) << path;
      EXPECT_EQ(fast.stats.vertexInvocations, reference.stats.vertexInvocations) << path;
      ASSERT_EQ(fast.writeCounts.pixels(), reference.writeCounts.pixels()) << path << ": the samples written";
      float worst = 0.0f;
      for (std::size_t i = 0; i < fast.image.pixels().size(); ++i) {
        const glm::vec4 a = fast.image.pixels()[i], b = reference.image.pixels()[i];
        ASSERT_EQ(a.w, b.w) << path << ", pixel " << i << ": alpha";
        for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(a[k] - b[k]) / std::max(1.0f, std::abs(b[k])));
      }
      EXPECT_LE(worst, kColorTolerance) << path;
      std::printf("[ measured ] %s, %s: largest difference from the reference %.3g\n", what.c_str(), path.c_str(),
                  double(worst));
    }
  }
}

scene::Material material(int model) {
  scene::Material m;
  m.model = model;
  m.diffuse = m.ambient = m.baseColor = {0.7f, 0.45f, 0.3f};
  m.specular = {0.4f, 0.4f, 0.4f};
  m.shininess = 40.0f;
  m.roughness = 0.4f;
  m.metallic = 0.3f;
  m.anisotropy = model == shading::MODEL_COOK_TORRANCE ? 0.5f : 0.0f;
  m.anisotropyRotation = 20.0f;
  m.energyCompensation = true;
  m.emissive = {0.01f, 0.02f, 0.0f};
  return m;
}

scene::Object object(const std::string& primitive, glm::vec3 translate, float size, const std::string& materialName) {
  scene::Object o = test::primitiveObject(primitive, translate, size, materialName);
  return o;
}

// A sphere, a cube, a torus and a floor reaching behind the eye (near-plane clipping) under
// an ambient, a point, a directional and a spot light; a translucent sphere in front.
scene::Scene mixedScene(int model, Shading shading) {
  scene::Scene s;
  s.camera.position = {0.4f, 1.0f, 3.5f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.fovY = 55.0f;
  s.camera.near = 0.3f;
  s.lights = {test::light(shading::LIGHT_AMBIENT, {}, {0, -1, 0}, 0.1f),
              test::light(shading::LIGHT_POINT, {1.5f, 2.0f, 2.0f}, {0, -1, 0}, 6.0f),
              test::light(shading::LIGHT_DIRECTIONAL, {}, {-0.4f, -1.0f, -0.5f}, 0.6f),
              test::light(shading::LIGHT_SPOT, {-1.0f, 2.5f, 1.0f}, {0.4f, -1.0f, -0.4f}, 8.0f)};
  s.materials["m"] = material(model);
  scene::Material glass = material(model);
  glass.opacity = 0.45f;
  s.materials["glass"] = glass;
  scene::Object sphere = object("uv-sphere", {-0.8f, 0.1f, 0.0f}, 0.7f, "m");
  std::get<scene::PrimitiveSpec>(sphere.mesh).stacks = 24;
  std::get<scene::PrimitiveSpec>(sphere.mesh).slices = 48;
  scene::Object floor = object("plane", {0.0f, -0.7f, 0.0f}, 30.0f, "m");
  std::get<scene::PrimitiveSpec>(floor.mesh).subdivisions = 5;
  scene::Object front = object("uv-sphere", {0.5f, 0.0f, 1.2f}, 0.4f, "glass");
  s.objects = {sphere, object("cube", {0.9f, -0.2f, -0.5f}, 0.9f, "m"), object("torus", {0.0f, 0.8f, -1.0f}, 0.8f, "m"),
               floor, front};
  s.render.width = 120;
  s.render.height = 90;
  s.render.shading = shading;
  s.render.background = {0.1f, 0.2f, 0.3f};
  return s;
}

TEST(Reference, EveryModelAndFrequencyMatchesTheFastPaths) {
  for (int model = 0; model < shading::kModelCount; ++model)
    for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong})
      expectFastPathsMatchTheReference(
          scene::prepareScene(mixedScene(model, shading)),
          std::string(shading::modelName(model)) + ", " + std::string(scene::toString(shading)));
}

TEST(Reference, MsaaScreenInterpolationAndOrthographicMatchTheFastPaths) {
  for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
    scene::Scene s = mixedScene(shading::MODEL_BLINN_PHONG, shading);
    const std::string name(scene::toString(shading));
    for (int samples : {2, 4, 8}) {
      s.render.samples = samples;
      expectFastPathsMatchTheReference(scene::prepareScene(s), name + ", x" + std::to_string(samples));
    }
    s.render.samples = 1;
    s.render.interpolation = scene::Interpolation::Screen;
    expectFastPathsMatchTheReference(scene::prepareScene(s), name + ", screen");
    s.render.interpolation = scene::Interpolation::Perspective;
    s.render.cull = scene::CullMode::None;
    s.camera.projection = scene::Projection::Orthographic;
    s.camera.height = 4.0f;
    expectFastPathsMatchTheReference(scene::prepareScene(s), name + ", orthographic, cull none");
  }
}

// Dense meshes whose triangles cover a pixel or two (setup's tiny coverage, the vector rows),
// next to large ones (spans).
TEST(Reference, TinyTrianglesMatchTheFastPaths) {
  for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
    scene::Scene s = mixedScene(shading::MODEL_COOK_TORRANCE, shading);
    std::get<scene::PrimitiveSpec>(s.objects[0].mesh).stacks = 160;
    std::get<scene::PrimitiveSpec>(s.objects[0].mesh).slices = 320;
    scene::PrimitiveSpec& torus = std::get<scene::PrimitiveSpec>(s.objects[2].mesh);
    torus.slices = 200;
    torus.stacks = 80;
    expectFastPathsMatchTheReference(scene::prepareScene(s), std::string(scene::toString(shading)));
  }
}

// Every texture slot of a material without layers (base colour, metallic-roughness,
// normal, occlusion, emissive, the last two on the second UV set) on the sphere, the torus
// and the floor, and a MASK cut-out on the cube and on the translucent sphere (blended).
void textureMixedScene(scene::PreparedScene& p) {
  MipLevel mr;
  mr.width = mr.height = 8;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) mr.texels.push_back(glm::vec4(0.0f, 0.2f + 0.1f * float(x), float(y) / 7.0f, 1.0f));
  auto all = std::make_shared<scene::MaterialTextures>();
  all->baseColor = test::textureBinding(test::textureOf(test::srgbChecker(16, 4)));
  all->metallicRoughness = test::textureBinding(test::textureOf(std::move(mr)), Wrap::ClampToEdge);
  all->normal = test::textureBinding(test::textureOf(test::quadrantNormalMap()), Wrap::MirroredRepeat);
  // Occlusion and emissive read alike (the same size, wrap and UV set): SlotSampler shares
  // their taps; the others differ from each other in one of those.
  all->occlusion = test::textureBinding(test::textureOf(test::srgbChecker(8, 1)));
  all->occlusion->texCoord = 1;
  all->occlusion->scale = 0.8f;
  all->emissive = test::textureBinding(test::textureOf(test::srgbChecker(8, 2)));
  all->emissive->texCoord = 1;
  auto mask = std::make_shared<scene::MaterialTextures>();
  mask->baseColor = test::textureBinding(test::textureOf(test::srgbChecker(16, 2, 0.0f)));
  mask->alphaMode = scene::AlphaMode::Mask;
  for (std::size_t i : {0u, 2u, 3u}) {
    p.items[i].textures = all;
    auto uvs1 = std::make_shared<std::vector<glm::vec2>>();
    for (const glm::vec2& uv : p.items[i].mesh->uvs) uvs1->push_back(glm::vec2(uv.y, 1.0f - uv.x) * 2.0f);
    p.items[i].uvs1 = uvs1;
  }
  p.items[1].textures = mask;
  p.items[4].textures = mask;  // the translucent sphere: a cut-out that blends
}

TEST(Reference, TexturedFragmentsMatchTheFastPaths) {
  for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
    scene::PreparedScene p = scene::prepareScene(mixedScene(shading::MODEL_COOK_TORRANCE, shading));
    textureMixedScene(p);
    expectFastPathsMatchTheReference(p, std::string(scene::toString(shading)));
  }
}

// Textured phong fragments are lit 64 at a time with their own materials (the lanes'
// textures): every model, with shadow maps on the point and spot lights and the studio
// environment over the ambient, point, directional and spot lights (the occlusion map
// scales the ambient and the environment light lane by lane).
TEST(Reference, TexturedLanesUnderShadowsAndAnEnvironmentMatchTheFastPaths) {
  for (int model = 0; model < shading::kModelCount; ++model) {
    scene::Scene s = mixedScene(model, Shading::Phong);
    s.lights[1].shadows = test::shadowSettings(scene::ShadowFilter::Pcf, 256);
    s.lights[3].shadows = test::shadowSettings(scene::ShadowFilter::Pcf, 256);
    scene::Light env;
    env.type = shading::LIGHT_ENVIRONMENT;
    env.preset = "studio";
    env.intensity = 0.6f;
    env.background = false;
    s.lights.push_back(env);
    scene::PreparedScene p = scene::prepareScene(s);
    textureMixedScene(p);
    expectFastPathsMatchTheReference(p, std::string(shading::modelName(model)) + ", textured, shadows, studio");
  }
}

TEST(Reference, ShadowsMatchTheFastPaths) {
  for (scene::ShadowFilter filter :
       {scene::ShadowFilter::Hard, scene::ShadowFilter::Pcf, scene::ShadowFilter::Pcss, scene::ShadowFilter::Exact}) {
    for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
      scene::Scene s = mixedScene(shading::MODEL_BLINN_PHONG, shading);
      s.lights[1].shadows = test::shadowSettings(filter, 256);
      s.lights[2].shadows = test::shadowSettings(filter, 256);
      s.lights[3].shadows = test::shadowSettings(filter, 256);
      expectFastPathsMatchTheReference(
          scene::prepareScene(s), std::string(scene::toString(filter)) + ", " + std::string(scene::toString(shading)));
    }
  }
}

// The shadow maps themselves: the reference's shadow pass writes the fast paths' depths.
TEST(Reference, ShadowMapsMatchTheFastPaths) {
  scene::Scene s = mixedScene(shading::MODEL_LAMBERT, Shading::Phong);
  s.lights[1].shadows = test::shadowSettings(scene::ShadowFilter::Pcf, 128);
  s.lights[3].shadows = test::shadowSettings(scene::ShadowFilter::Pcf, 128);
  const scene::PreparedScene p = scene::prepareScene(s);
  CpuRenderer renderer;
  RenderOptions o;
  o.isa = CpuIsa::Scalar;
  const std::vector<Image> reference = renderer.shadowMapImages(p, o);
  ASSERT_EQ(reference.size(), 7u);  // the point light's six faces and the spot's one
  o.isa = CpuIsa::Auto;
  const std::vector<Image> fast = renderer.shadowMapImages(p, o);
  ASSERT_EQ(fast.size(), reference.size());
  for (std::size_t i = 0; i < fast.size(); ++i) {
    float worst = 0.0f;
    int written = 0;
    for (std::size_t k = 0; k < fast[i].pixels().size(); ++k) {
      worst = std::max(worst, std::abs(fast[i].pixels()[k].x - reference[i].pixels()[k].x));
      written += reference[i].pixels()[k].x < 1.0f ? 1 : 0;
    }
    EXPECT_LE(worst, 1e-6f) << "layer " << i;
    if (i == 6) {
      EXPECT_GT(written, 1000) << "the spot's map shows the scene";
    }
  }
}

TEST(Reference, ExactShadingIsRefusedToo) {
  scene::PreparedScene p = scene::prepareScene(mixedScene(shading::MODEL_LAMBERT, Shading::Phong));
  p.render.shading = Shading::Exact;
  EXPECT_THROW(renderWith(p, CpuIsa::Scalar), Error);
}

}  // namespace
}  // namespace shadelab::render::cpu
