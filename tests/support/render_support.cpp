#include "support/render_support.h"

#include <shadelab/core/color.h>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

namespace shadelab::test {

render::Renderer& sharedRenderer() {
  static render::Renderer renderer;
  return renderer;
}

Rendered renderScene(const scene::Scene& scene, render::BackendKind backend, const render::RenderOptions& options) {
  render::RenderOptions o = options;
  o.backend = backend;
  const scene::PreparedScene prepared = scene::prepareScene(scene);
  render::RenderResult r = sharedRenderer().render(prepared, o);
  Rendered out;
  out.linear = r.image;
  out.encoded = std::move(r.image);
  applyOutputTransform(out.encoded, scene.render.toneMap, scene.render.exposure, scene.render.encoding);
  out.stats = r.stats;
  return out;
}

std::vector<std::optional<SurfaceHit>> surfaceSeenByEachPixel(const scene::PreparedScene& scene,
                                                              const render::cpu::Bvh& bvh) {
  const glm::mat4 worldFromClip = glm::inverse(scene.clipFromWorld);
  const int w = scene.render.width, h = scene.render.height;
  std::vector<std::optional<SurfaceHit>> seen;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::vec2 ndc((float(x) + 0.5f) / float(w) * 2.0f - 1.0f, 1.0f - (float(y) + 0.5f) / float(h) * 2.0f);
      const glm::vec4 a = worldFromClip * glm::vec4(ndc, -1.0f, 1.0f), b = worldFromClip * glm::vec4(ndc, 1.0f, 1.0f);
      const glm::vec3 o = glm::vec3(a) / a.w, dir = glm::vec3(b) / b.w - o;
      const std::optional<render::cpu::BvhHit> hit = bvh.intersect(o, dir, 1.0f);
      if (!hit) {
        seen.emplace_back();
        continue;
      }
      const glm::vec3 v0 = bvh.vertex(hit->triangle, 0);
      glm::vec3 ng = glm::normalize(glm::cross(bvh.vertex(hit->triangle, 1) - v0, bvh.vertex(hit->triangle, 2) - v0));
      if (glm::dot(ng, dir) > 0.0f) ng = -ng;
      seen.push_back(SurfaceHit{o + hit->t * dir, ng});
    }
  return seen;
}

}  // namespace shadelab::test
