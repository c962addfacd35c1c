// The render entry point's own checks (issue 23), on both backends: the request's options,
// and every output free of NaN and infinity (an internal error, exit 1, whichever backend).
#include "support/render_support.h"

#include <shadelab/render/backend.h>
#include <shadelab/render/renderer.h>
#include <shadelab/scene/default_scene.h>
#include <shadelab/scene/prepared_scene.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

namespace shadelab {
namespace {

using render::BackendKind;
using testing::HasSubstr;

std::vector<BackendKind> backends() {
  if (test::glTestsSkipped()) return {BackendKind::Cpu};
  return {BackendKind::Cpu, BackendKind::Gl};
}

TEST(Renderer, ThreadsAreBoundedAsAUsageError) {
  scene::Scene s = scene::cubeScene();
  s.render.width = s.render.height = 16;
  const scene::PreparedScene p = scene::prepareScene(s);
  for (int threads : {-1, render::kMaxThreads + 1, 8000}) {
    render::RenderOptions o;
    o.backend = BackendKind::Cpu;
    o.threads = threads;
    try {
      test::sharedRenderer().render(p, o);
      ADD_FAILURE() << threads;
    } catch (const Error& e) {
      EXPECT_EQ(e.exitCode(), ExitCode::Usage);
      EXPECT_THAT(e.what(),
                  HasSubstr("--threads: expected 0 (all hardware threads) to 256, got " + std::to_string(threads)));
    }
  }
  render::RenderOptions o;
  o.backend = BackendKind::Cpu;
  o.threads = render::kMaxThreads;
  EXPECT_EQ(test::sharedRenderer().render(p, o).image.width(), 16);
}

// A scene made to give NaN behind the validator's back (a light of infinite radiance meets
// a black material: inf * 0): each backend's output is refused as an internal error naming
// the backend and the first bad pixel.
TEST(Renderer, AnOutputWithNaNOrInfinityIsAnInternalError) {
  scene::Scene s = scene::cubeScene();
  s.render.width = s.render.height = 16;
  s.sourceFile = "cube.json";
  scene::PreparedScene p = scene::prepareScene(s);
  for (shading::PunctualLight& l : p.shadingLights) l.radiance = glm::vec3(std::numeric_limits<float>::infinity());
  for (BackendKind b : backends()) {
    render::RenderOptions o;
    o.backend = b;
    try {
      test::sharedRenderer().render(p, o);
      ADD_FAILURE() << render::toString(b);
    } catch (const Error& e) {
      EXPECT_EQ(e.exitCode(), ExitCode::Internal);
      EXPECT_THAT(e.what(), HasSubstr("internal error: the " + std::string(render::toString(b)) +
                                      " backend's image of cube.json: "));
      EXPECT_THAT(e.what(), HasSubstr("NaN or infinite values (the first at ("));
    }
  }
}

}  // namespace
}  // namespace shadelab
