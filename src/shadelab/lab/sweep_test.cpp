#include <shadelab/lab/sweep.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/scene/prepared_scene.h>

#include <support/test_support.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace shadelab::lab {
namespace {

namespace fs = std::filesystem;
using scene::Shading;

// The CI sweep: the default subjects (sphere, cube), CPU backend only, 64 px, 4 levels from
// 20 to 5000 triangles, flat/gouraud/phong x blinn-phong: 3 x 4 sphere cells + 3 x 4 cube cells.
SweepConfig tinySweep() {
  SweepConfig c;
  c.subjects = defaultSubjects();
  c.models = {shading::MODEL_BLINN_PHONG};
  c.backends = {render::BackendKind::Cpu};
  c.tessellationLevels = 4;
  c.minTriangles = 20;
  c.maxTriangles = 5000;
  c.size = 64;
  c.timingRepeats = 0;
  c.threads = 2;
  return c;
}

std::map<std::string, CellResult> byKey(const std::vector<CellResult>& results) {
  std::map<std::string, CellResult> m;
  for (const CellResult& r : results) m[r.cell.key()] = r;
  return m;
}

std::vector<std::string> lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(Shards, EveryCellIsInExactlyOneShardInterleaved) {
  SweepConfig c = tinySweep();
  const std::vector<Cell> all = enumerateCells(c);
  ASSERT_EQ(all.size(), 24u);
  c.shardCount = 5;
  std::vector<std::string> joined(all.size());
  for (c.shardIndex = 0; c.shardIndex < 5; ++c.shardIndex) {
    const std::vector<Cell> shard = enumerateCells(c);
    EXPECT_EQ(shard.size(), c.shardIndex < 4 ? 5u : 4u);  // 24 = 5 + 5 + 5 + 5 + 4
    for (std::size_t i = 0; i < shard.size(); ++i) {
      const std::size_t at = std::size_t(c.shardIndex) + 5 * i;  // cells k, k + N, k + 2N, ...
      ASSERT_LT(at, all.size());
      EXPECT_EQ(shard[i].key(), all[at].key());
      joined[at] = shard[i].key();
    }
  }
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(joined[i], all[i].key()) << i;
  c.shardIndex = 5;
  EXPECT_THROW(validateSweep(c), Error);
  c.shardIndex = -1;
  EXPECT_THROW(validateSweep(c), Error);
}

// Every kind shards its own plan's cells by the same rule: shard k of n has the cells k,
// k + n, k + 2n, ... of the unsharded order, whatever axes the kind adds.
TEST(Shards, EveryKindShardsItsPlanInPlanOrder) {
  for (SweepKind kind : {SweepKind::Shading, SweepKind::Shadows, SweepKind::Lights, SweepKind::Normals}) {
    SweepConfig c = defaultSweep(kind);
    c.tessellationLevels = std::min(c.tessellationLevels, 2);
    const std::vector<Cell> all = enumerateCells(c);
    ASSERT_GT(all.size(), 10u) << toString(kind);
    if (kind != SweepKind::Shading) {
      EXPECT_FALSE(all.front().variant.empty()) << toString(kind);  // the kind's own axes are in the keys
    }
    c.shardCount = 3;
    std::vector<std::string> joined(all.size());
    for (c.shardIndex = 0; c.shardIndex < 3; ++c.shardIndex) {
      const std::vector<Cell> shard = enumerateCells(c);
      EXPECT_EQ(shard.size(), (all.size() - std::size_t(c.shardIndex) + 2) / 3) << toString(kind);
      for (std::size_t i = 0; i < shard.size(); ++i) {
        const std::size_t at = std::size_t(c.shardIndex) + 3 * i;
        ASSERT_LT(at, all.size());
        EXPECT_EQ(shard[i].key(), all[at].key()) << toString(kind);
        joined[at] = shard[i].key();
      }
    }
    for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(joined[i], all[i].key()) << toString(kind) << " " << i;
  }
}

TEST(Tessellation, TargetsAreGeometricAndSphereCountsComeClose) {
  const std::vector<std::uint64_t> t = tessellationTargets(20, 2'000'000, 8);
  ASSERT_EQ(t.size(), 8u);
  EXPECT_EQ(t.front(), 20u);
  EXPECT_EQ(t.back(), 2'000'000u);
  for (std::size_t i = 1; i + 1 < t.size(); ++i)  // a constant ratio, 100000^(1/7)
    EXPECT_NEAR(double(t[i + 1]) / double(t[i]) / std::pow(1e5, 1.0 / 7.0), 1.0, 0.01);  // up to rounding

  scene::Scene s = defaultSubjects()[0].scene;
  const auto primitiveOf = [](const scene::Scene& sc) { return std::get<scene::PrimitiveSpec>(sc.objects[0].mesh); };
  // 2 slices (stacks - 1) with slices = 2 stacks: 20 -> 3 stacks (24), 2M -> 708 (2002224).
  EXPECT_EQ(primitiveOf(tessellate(s, 20)).stacks, 3);
  EXPECT_EQ(scene::primitiveTriangleCount(primitiveOf(tessellate(s, 20))), 24u);
  EXPECT_EQ(primitiveOf(tessellate(s, 2'000'000)).stacks, 708);
  EXPECT_EQ(primitiveOf(tessellate(s, 2'000'000)).slices, 1416);
  EXPECT_EQ(scene::primitiveTriangleCount(primitiveOf(tessellate(s, 2'000'000))), 2'002'224u);
  EXPECT_EQ(tessellationLabel(tessellate(s, 20)), "uv-sphere 3x6");
  // The cube's faces are subdivided: 12 (s + 1)^2 triangles, the closest in ratio.
  const scene::Scene cube = defaultSubjects()[1].scene;
  EXPECT_TRUE(isTessellable(cube));
  EXPECT_EQ(primitiveOf(tessellate(cube, 20)).subdivisions, 0);     // 12 (48 is farther in ratio)
  EXPECT_EQ(primitiveOf(tessellate(cube, 126)).subdivisions, 2);    // 108
  EXPECT_EQ(primitiveOf(tessellate(cube, 5000)).subdivisions, 19);  // 4800
  EXPECT_EQ(tessellationLabel(tessellate(cube, 5000)), "cube 19");
  // A pyramid is exact as it is: one level.
  scene::Scene pyramid = cube;
  scene::PrimitiveSpec pp;
  pp.primitive = "pyramid";
  pyramid.objects[0].mesh = pp;
  EXPECT_FALSE(isTessellable(pyramid));
  EXPECT_EQ(tessellationLabel(pyramid), "exact");
  // Other primitives, each within its rounding of the target.
  for (const char* name : {"cylinder", "cone", "torus", "plane", "icosphere"}) {
    scene::Scene one = s;
    scene::PrimitiveSpec p;
    p.primitive = name;
    one.objects[0].mesh = p;
    const double n =
        double(scene::primitiveTriangleCount(std::get<scene::PrimitiveSpec>(tessellate(one, 10000).objects[0].mesh)));
    EXPECT_NEAR(std::log(n / 10000.0), 0.0, std::string(name) == "icosphere" ? std::log(2.0) : 0.05)
        << name << " " << n;
  }
}

TEST(Sweep, CellsAndKeys) {
  SweepConfig c = tinySweep();
  c.interpolations = {scene::Interpolation::Perspective, scene::Interpolation::Screen};
  c.normals = {scene::NormalMode::Analytic, scene::NormalMode::Mean};
  const std::vector<Cell> cells = enumerateCells(c);
  // Sphere and cube: 4 levels x (flat once + gouraud, phong x 2 interpolations x 2 normals).
  EXPECT_EQ(cells.size(), 72u);
  std::set<std::string> keys;
  for (const Cell& cell : cells) EXPECT_TRUE(keys.insert(cell.key()).second) << cell.key();
  EXPECT_EQ(cells.front().key(), "sphere/flat/blinn-phong/own/-/-/cpu/24");
  EXPECT_EQ(cells[1].key(), "sphere/gouraud/blinn-phong/own/perspective/analytic/cpu/24");
  EXPECT_EQ(cells[1].fileStem(), "sphere_gouraud_blinn-phong_own_perspective_analytic_cpu_24");
  EXPECT_EQ(algorithmLabel(cells[1], c), "gouraud perspective analytic");
  EXPECT_EQ(algorithmLabel(cells.front(), c), "flat");
  EXPECT_EQ(cells.back().subject, "cube");
  EXPECT_EQ(cells.back().triangles, 4800u);

  SweepConfig bad = tinySweep();
  bad.shadings = {Shading::Exact};
  EXPECT_THROW(enumerateCells(bad), Error);
  bad = tinySweep();
  bad.samples = 3;
  EXPECT_THROW(enumerateCells(bad), Error);
}

// A small sweep, as CI runs it: a complete report folder whose numbers behave as theory says.
TEST(Sweep, TinySweepWritesEverythingAndBehavesAsTheorySays) {
  test::TempDir dir;
  const SweepConfig config = tinySweep();
  std::size_t progressCalls = 0;
  SweepCallbacks cb;
  cb.progress = [&](const SweepProgress& p) {
    ++progressCalls;
    EXPECT_EQ(p.total, 24u);
    if (p.last) {
      EXPECT_GE(p.etaSeconds, 0.0);
    }
  };
  const SweepOutcome out = runSweep(config, dir.path(), cb);
  EXPECT_FALSE(out.interrupted);
  EXPECT_EQ(out.total, 24u);
  EXPECT_EQ(out.computed, 24u);
  EXPECT_EQ(out.skipped, 0u);
  EXPECT_EQ(progressCalls, 25u);  // start + one per cell
  ASSERT_EQ(out.results.size(), 24u);

  // Files: JSON round trip, one CSV line per cell with the header's column count, images.
  const std::vector<CellResult> back = readResults(dir.path());
  ASSERT_EQ(back.size(), 24u);
  const std::vector<std::string> csv = lines(dir / "results.csv");
  ASSERT_EQ(csv.size(), 25u);
  const auto columns = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  for (const std::string& l : csv) EXPECT_EQ(columns(l), columns(csv[0])) << l;
  for (const CellResult& r : out.results) {
    EXPECT_EQ(byKey(back).at(r.cell.key()).metrics.all.rmse, r.metrics.all.rmse);
    const Image img = readImage(dir.path() / r.image);
    EXPECT_EQ(img.width(), 64);
    EXPECT_EQ(readImage(dir.path() / r.errorImage).height(), 64);
    EXPECT_GT(r.meshBytes, 0u);
    EXPECT_GT(r.fragmentInvocations, 0u);
    EXPECT_TRUE(r.hasPipelineStatistics);
    EXPECT_GT(r.wallMilliseconds, 0.0);
    EXPECT_GT(r.cpuMilliseconds, 0.0);
    EXPECT_GE(r.metrics.interior.flip, 0.0);
    EXPECT_LE(r.metrics.interior.flip, 1.0);
    EXPECT_EQ(byKey(back).at(r.cell.key()).metrics.interior.flip, r.metrics.interior.flip);
  }
  EXPECT_TRUE(fs::exists(dir.path() / "images" / (referenceStem("sphere", shading::MODEL_BLINN_PHONG, "") + ".png")));

  // Theory: on the sphere Phong's error falls with every level and flat's exceeds Phong's at
  // every level; more triangles cost more vertices and memory.
  std::vector<const CellResult*> phong, flat;
  for (const CellResult& r : out.results) {
    if (r.cell.subject != "sphere") continue;
    if (r.cell.shading == Shading::Phong) phong.push_back(&r);
    if (r.cell.shading == Shading::Flat) flat.push_back(&r);
  }
  ASSERT_EQ(phong.size(), 4u);
  ASSERT_EQ(flat.size(), 4u);
  for (std::size_t i = 0; i < phong.size(); ++i) {
    EXPECT_EQ(phong[i]->cell.triangles, flat[i]->cell.triangles);
    EXPECT_GT(flat[i]->metrics.all.rmse, phong[i]->metrics.all.rmse) << phong[i]->cell.triangles;
    EXPECT_GT(flat[i]->metrics.interior.rmse, phong[i]->metrics.interior.rmse) << phong[i]->cell.triangles;
    if (i == 0) continue;
    EXPECT_GT(phong[i]->cell.triangles, phong[i - 1]->cell.triangles);
    EXPECT_LT(phong[i]->metrics.all.rmse, phong[i - 1]->metrics.all.rmse) << phong[i]->cell.triangles;
    EXPECT_GT(phong[i]->metrics.all.psnr, phong[i - 1]->metrics.all.psnr);
    EXPECT_GT(phong[i]->vertexInvocations, phong[i - 1]->vertexInvocations);
    EXPECT_GT(phong[i]->meshBytes, phong[i - 1]->meshBytes);
  }
  EXPECT_GT(phong.back()->metrics.interior.psnr, 40.0);  // 5040 triangles at 64 px: converged
  // The cube's faces are exact: Phong shading of 12 triangles matches its exact render inside;
  // lighting per vertex and per triangle sees more of its faces with every level.
  std::map<Shading, std::vector<const CellResult*>> cube;
  for (const CellResult& r : out.results)
    if (r.cell.subject == "cube") cube[r.cell.shading].push_back(&r);
  for (const CellResult* r : cube[Shading::Phong]) EXPECT_GT(r->metrics.interior.psnr, 45.0);
  for (Shading sh : {Shading::Flat, Shading::Gouraud}) {
    ASSERT_EQ(cube[sh].size(), 4u);
    for (std::size_t i = 1; i < 4; ++i)
      EXPECT_GT(cube[sh][i]->metrics.interior.psnr, cube[sh][i - 1]->metrics.interior.psnr + 3.0);
  }
}

TEST(Sweep, InterruptedSweepResumesWhereItStopped) {
  test::TempDir full, resumed;
  const SweepConfig config = tinySweep();
  const SweepOutcome reference = runSweep(config, full.path());

  std::size_t finished = 0;
  SweepCallbacks stopAfterFive;
  stopAfterFive.progress = [&](const SweepProgress& p) { finished = p.done; };
  stopAfterFive.stopRequested = [&] { return finished >= 5; };
  const SweepOutcome first = runSweep(config, resumed.path(), stopAfterFive);
  EXPECT_TRUE(first.interrupted);
  EXPECT_EQ(first.computed, 5u);
  EXPECT_EQ(first.results.size(), 5u);
  EXPECT_EQ(readResults(resumed.path()).size(), 5u);
  EXPECT_EQ(lines(resumed / "results.csv").size(), 6u);

  const SweepOutcome second = runSweep(config, resumed.path());
  EXPECT_FALSE(second.interrupted);
  EXPECT_EQ(second.skipped, 5u);
  EXPECT_EQ(second.computed, 19u);
  ASSERT_EQ(second.results.size(), reference.results.size());
  const auto a = byKey(reference.results), b = byKey(second.results);
  for (const auto& [key, r] : a) {
    ASSERT_TRUE(b.count(key)) << key;
    EXPECT_EQ(b.at(key).metrics.all.rmse, r.metrics.all.rmse) << key;  // deterministic renders
    EXPECT_EQ(b.at(key).metrics.silhouette.ssim, r.metrics.silhouette.ssim) << key;
  }
  EXPECT_EQ(lines(resumed / "results.csv").size(), 25u);

  // A third run finds nothing to do; a run with other settings refuses the folder.
  EXPECT_EQ(runSweep(config, resumed.path()).computed, 0u);
  SweepConfig other = config;
  other.size = 32;
  try {
    runSweep(other, resumed.path());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    EXPECT_NE(std::string(e.what()).find("size 64"), std::string::npos) << e.what();
  }
}

TEST(Sweep, MaterialsAndModelsAreApplied) {
  test::TempDir dir;
  SweepConfig c = tinySweep();
  c.subjects = {defaultSubjects()[1]};  // cube
  c.tessellationLevels = 1;
  c.shadings = {Shading::Phong};
  c.models = {shading::MODEL_LAMBERT, shading::MODEL_BLINN_PHONG};
  c.materials = {"default", "no-such-material"};
  EXPECT_THROW(runSweep(c, dir.path()), Error);
  c.materials = {"default"};
  const SweepOutcome out = runSweep(c, dir.path());
  ASSERT_EQ(out.results.size(), 2u);
  // Lambert has no highlight: its peak is the brightest diffuse point, below Blinn-Phong's.
  EXPECT_LT(out.results[0].metrics.all.peakReference, out.results[1].metrics.all.peakReference);
  EXPECT_EQ(out.results[0].cell.key(), "cube/phong/lambert/default/perspective/analytic/cpu/4800");
}

TEST(Sweep, KindsParseAndEveryKindHasDefaults) {
  for (std::string_view name : sweepKindNames()) EXPECT_EQ(toString(*parseSweepKind(name)), name);
  EXPECT_FALSE(parseSweepKind("shadow").has_value());
  for (SweepKind k :
       {SweepKind::Shading, SweepKind::Shadows, SweepKind::Lights, SweepKind::Normals, SweepKind::Environment})
    EXPECT_NO_THROW(validateSweep(defaultSweep(k))) << toString(k);
  // The environment sweep's materials come from its own axes.
  SweepConfig c = tinySweep();
  c.kind = SweepKind::Environment;
  c.materials = {"metal-gold"};
  EXPECT_THROW(enumerateCells(c), Error);
}

TEST(Sweep, AFolderOfAnotherKindIsRefused) {
  test::TempDir dir;
  SweepConfig shading = tinySweep();
  shading.subjects = {defaultSubjects()[0]};
  shading.tessellationLevels = 1;
  shading.shadings = {Shading::Phong};
  runSweep(shading, dir.path());
  SweepConfig lights = shading;
  lights.kind = SweepKind::Lights;
  lights.lightCounts = {1};
  try {
    runSweep(lights, dir.path());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Usage);
    EXPECT_NE(std::string(e.what()).find("holds a shading sweep (this one: lights)"), std::string::npos) << e.what();
  }
}

TEST(Sweep, BadAxisValuesAreUsageErrors) {
  const auto message = [](const SweepConfig& c) {
    try {
      validateSweep(c);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::Usage);
      return std::string(e.what());
    }
    return std::string();
  };
  SweepConfig s = defaultSweep(SweepKind::Shadows);
  s.shadowFilters = {"pcf4"};
  EXPECT_NE(message(s).find("--filters: unknown 'pcf4'"), std::string::npos);
  s = defaultSweep(SweepKind::Shadows);
  s.shadowBiases = {"tiny"};
  EXPECT_NE(message(s).find("--biases: unknown 'tiny'"), std::string::npos);
  SweepConfig l = defaultSweep(SweepKind::Lights);
  l.lightCounts = {65};
  EXPECT_NE(message(l).find("--lights: expected 1 to 64 lights, got 65"), std::string::npos);
  SweepConfig n = defaultSweep(SweepKind::Normals);
  n.creaseAngles = {200.0f};
  EXPECT_NE(message(n).find("--crease"), std::string::npos);
}

}  // namespace
}  // namespace shadelab::lab
