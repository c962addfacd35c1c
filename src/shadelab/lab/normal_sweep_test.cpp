#include <shadelab/lab/normal_sweep.h>

#include <shadelab/lab/report.h>

#include <support/test_support.h>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace shadelab::lab {
namespace {

namespace fs = std::filesystem;

const fs::path kEllipsoid = fs::path(SHADELAB_TEST_DATA_DIR) / "meshes" / "ellipsoid.obj";

TEST(NormalSweep, AMeshSubjectIsTheFilesWeldedTrianglesFramed) {
  const Subject s = meshSubject(kEllipsoid);
  EXPECT_EQ(s.name, "ellipsoid");
  ASSERT_TRUE(s.mesh);
  EXPECT_EQ(s.mesh->positions.size(), 42u);
  EXPECT_EQ(s.mesh->triangleCount(), 80u);
  EXPECT_GT(glm::length(s.scene.camera.position - s.scene.camera.target), 1.2f);  // outside the ellipsoid
  EXPECT_FALSE(s.scene.lights.empty());
}

// The CI normals sweep: the ellipsoid at Loop levels 0 and 1 (80, 320 triangles) against
// level 2 with its limit normals, and the analytic cube at two levels (12, 432 triangles).
TEST(NormalSweep, CiSizedSweepOnAMeshAndAnAnalyticShape) {
  test::TempDir dir;
  SweepConfig c = defaultSweep(SweepKind::Normals);
  c.subjects = {meshSubject(kEllipsoid), defaultSubjects()[1]};
  c.normals = {scene::NormalMode::Analytic, scene::NormalMode::Mean, scene::NormalMode::Angle};
  c.creaseAngles = {180.0f, 60.0f};
  c.tessellationLevels = 2;
  c.minTriangles = 12;
  c.maxTriangles = 400;
  c.size = 64;
  c.timingRepeats = 0;
  c.threads = 2;
  const SweepOutcome out = runSweep(c, dir.path());
  std::map<std::string, const CellResult*> by;
  for (const CellResult& r : out.results) by[r.cell.key()] = &r;
  // Mesh: no analytic normals (its reference has the limit's); 2 levels x 2 weightings x 2
  // creases x 2 shadings. Cube: 2 levels x (analytic + 2 x 2) x 2 shadings.
  EXPECT_EQ(out.results.size(), 16u + 20u);
  const auto at = [&](const std::string& key) {
    EXPECT_TRUE(by.count(key)) << key;
    return by.count(key) ? by.at(key) : nullptr;
  };
  // The finer level is nearer the limit surface: errors fall.
  for (const char* w : {"mean", "angle"}) {
    const CellResult* coarse = at(std::string("ellipsoid/phong/blinn-phong/own/perspective/") + w + "/cpu/80/180");
    const CellResult* fine = at(std::string("ellipsoid/phong/blinn-phong/own/perspective/") + w + "/cpu/320/180");
    if (coarse && fine) {
      EXPECT_GT(fine->metrics.interior.psnr, coarse->metrics.interior.psnr + 3.0) << w;
    }
  }
  // The cube's faces meet at 90 degrees: generated normals smooth across them unless split,
  // and split at 60 degrees they are the analytic ones.
  const CellResult* smooth = at("cube/gouraud/blinn-phong/own/perspective/angle/cpu/432/180");
  const CellResult* split = at("cube/gouraud/blinn-phong/own/perspective/angle/cpu/432/60");
  const CellResult* analytic = at("cube/gouraud/blinn-phong/own/perspective/analytic/cpu/432/-");
  ASSERT_TRUE(smooth && split && analytic);
  EXPECT_LT(smooth->metrics.interior.psnr, analytic->metrics.interior.psnr - 20.0);
  EXPECT_NEAR(split->metrics.interior.psnr, analytic->metrics.interior.psnr, 0.5);

  // The report says what the mesh's reference is.
  ReportInfo info;
  writeReport(dir.path(), c, out.results, info);
  std::ifstream in(dir.path() / "index.html");
  std::stringstream html;
  html << in.rdbuf();
  EXPECT_NE(html.str().find("No analytic surface: the reference is Loop level 2 (1.28k triangles)"), std::string::npos);
}

}  // namespace
}  // namespace shadelab::lab
