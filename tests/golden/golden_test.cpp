// The CPU backend against its golden images (tests/data/golden: every reflection model x
// shading frequency on a sphere, a textured and a shadowed scene, as goldens.txt lists them,
// made by scripts/update-goldens.sh with the reference path). A change to a shared formula
// file moves both backends together, so their agreement cannot see it; these images do, and
// fail until the images are regenerated on purpose.
//
// Thresholds, per image of linear RGB: the largest difference at most 1e-4 and the mean at
// most 1e-6. Renders of the same code differ from the goldens by the rounding of another
// libm and of the fast paths' kernels (FMA contraction, libmvec): measured at most 1.5e-5
// (reference_test.cpp). A formula's change moves pixels by far more: an f0 of 0.16 -> 0.17,
// or a model's exponent off by one, moves a sphere's pixels by 1e-3 or more.
#include "support/test_support.h"

#include <shadelab/core/image_io.h>
#include <shadelab/import/model_library.h>
#include <shadelab/render/cpu/cpu_backend.h>
#include <shadelab/scene/scene_json.h>
#include <shadelab/shading/shading.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace shadelab {
namespace {

namespace fs = std::filesystem;

const fs::path kGoldenDir = fs::path(SHADELAB_TEST_DATA_DIR) / "golden";
constexpr double kMaxTolerance = 1e-4;
constexpr double kMeanTolerance = 1e-6;

struct Golden {
  std::string name, scene, shading, model;
};

std::vector<Golden> goldens() {
  std::vector<Golden> out;
  std::ifstream in(kGoldenDir / "goldens.txt");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Golden g;
    fields >> g.name >> g.scene >> g.shading >> g.model;
    out.push_back(g);
  }
  return out;
}

// As `shadelab render SCENE --backend cpu --shading S [--model M]` renders it (the linear
// image that PFM output writes, exposure 1).
Image renderGolden(const Golden& g, render::CpuIsa isa) {
  scene::Scene s = scene::loadSceneFile(kGoldenDir / g.scene);
  s.render.shading = *scene::parseShading(g.shading);
  import::ImportOptions options;
  options.normals = scene::NormalMode::Analytic;
  import::ModelLibrary models(options, [](const std::string&){});
  scene::PreparedScene prepared = models.prepare(s);
  if (g.model != "-")
    for (scene::DrawItem& item : prepared.items) item.material.model = *shading::parseModel(g.model);
  render::RenderOptions o;
  o.backend = render::BackendKind::Cpu;
  o.isa = isa;
  return render::cpu::renderCPU(prepared, o).image;
}

class GoldenImages : public testing::TestWithParam<render::CpuIsa> {};

TEST_P(GoldenImages, TheCpuBackendRendersEachGoldenImage) {
  const std::vector<Golden> all = goldens();
  ASSERT_EQ(all.size(), 29u) << "goldens.txt: 9 models x 3 frequencies, textured, shadowed";
  for (const Golden& g : all) {
    SCOPED_TRACE(g.name);
    const Image golden = readImage(kGoldenDir / (g.name + ".pfm"));
    const Image got = renderGolden(g, GetParam());
    ASSERT_EQ(got.width(), golden.width());
    ASSERT_EQ(got.height(), golden.height());
    double worst = 0.0, sum = 0.0;
    for (std::size_t i = 0; i < got.pixels().size(); ++i)
      for (int c = 0; c < 3; ++c) {
        const double d = std::abs(double(got.pixels()[i][c]) - double(golden.pixels()[i][c]));
        worst = std::max(worst, d);
        sum += d;
      }
    const double mean = sum / double(3 * got.pixels().size());
    EXPECT_LE(worst, kMaxTolerance) << "regenerate with scripts/update-goldens.sh if the change is meant";
    EXPECT_LE(mean, kMeanTolerance);
    std::printf("[ measured ] %-40s %s: max %.3g, mean %.3g\n", g.name.c_str(),
                std::string(render::toString(GetParam())).c_str(), worst, mean);
  }
}

// The reference path the goldens were made with, and the fast path this CPU runs.
INSTANTIATE_TEST_SUITE_P(ReferenceAndFast, GoldenImages, testing::Values(render::CpuIsa::Scalar, render::CpuIsa::Auto),
                         [](const testing::TestParamInfo<render::CpuIsa>& info) {
                           return std::string(render::toString(info.param));
                         });

}  // namespace
}  // namespace shadelab
