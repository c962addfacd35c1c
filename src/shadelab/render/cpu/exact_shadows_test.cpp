// Exact shadows on tessellated curved surfaces (the BVH's own tests are in bvh_test.cpp).
#include <shadelab/render/cpu/cpu_backend.h>
#include <shadelab/render/cpu/exact_shadows.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/prepared_scene.h>

#include <gtest/gtest.h>

#include <algorithm>

namespace shadelab::render::cpu {
namespace {

float luminance(const Image& image, int x, int y) {
  const glm::vec4 c = image.at(x, y);
  return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

// scenes/shadows.json under its ambient light and its spot only, the spot's shadows exact
// (the README's shadow figure) or none; with `torusOnly` its torus alone.
scene::Scene spotScene(bool shadows, bool torusOnly = false) {
  scene::Scene s = *scene::shippedScene("shadows");
  if (torusOnly) std::erase_if(s.objects, [](const scene::Object& o) { return o.name != "ring"; });
  std::vector<scene::Light> lights;
  for (scene::Light l : s.lights) {
    if (l.type == shading::LIGHT_SPOT) {
      l.shadows.reset();
      if (shadows) {
        l.shadows.emplace();
        l.shadows->filter = scene::ShadowFilter::Exact;
      }
    }
    if (l.type == shading::LIGHT_AMBIENT || l.type == shading::LIGHT_SPOT) lights.push_back(l);
  }
  s.lights = lights;
  s.render.width = 1200;
  s.render.height = 900;
  return s;
}

// Where two facets of the torus meet in a concave edge and the spot grazes them, rays from
// near the edge met the neighbouring facet a hair from their start and drew dotted lines
// along the torus's edges (367 pixels at 1200 x 900); ExactShadows::lift starts them clear
// of it. A speckle: a pixel of the torus that loses over a tenth of its light to the shadow
// while each of its four neighbours keeps over 97 % of theirs (real shadow edges darken
// runs of pixels).
TEST(ExactShadows, TessellatedSurfacesHaveNoSpeckle) {
  CpuRenderer renderer;
  RenderOptions options;
  const Image shadowed = renderer.render(scene::prepareScene(spotScene(true)), options).image;
  const Image lit = renderer.render(scene::prepareScene(spotScene(false)), options).image;
  const Image torus = renderer.render(scene::prepareScene(spotScene(false, true)), options).image;  // alpha: coverage
  const auto kept = [&](int x, int y) { return luminance(shadowed, x, y) / std::max(1e-6f, luminance(lit, x, y)); };
  int torusPixels = 0, speckles = 0;
  for (int y = 1; y + 1 < lit.height(); ++y)
    for (int x = 1; x + 1 < lit.width(); ++x) {
      if (torus.at(x, y).w < 1.0f || luminance(lit, x, y) < 0.05f) continue;
      ++torusPixels;
      if (kept(x, y) >= 0.9f) continue;
      speckles += kept(x - 1, y) > 0.97f && kept(x + 1, y) > 0.97f && kept(x, y - 1) > 0.97f && kept(x, y + 1) > 0.97f;
    }
  EXPECT_GT(torusPixels, 20000);
  EXPECT_EQ(speckles, 0);
}

}  // namespace
}  // namespace shadelab::render::cpu
