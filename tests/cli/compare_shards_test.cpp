// `shadelab compare --shard K/N` and `--merge OUT DIR...`: a sweep of any kind run as shards
// and merged is the sweep run in one go, file for file, timings aside.
#include "support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

namespace shadelab {
namespace {

using nlohmann::json;
using testing::HasSubstr;
namespace fs = std::filesystem;

// The default subjects on the CPU backend, small: the sphere and the cube at 3 levels each,
// 3 shadings: 18 cells.
const std::string kSweep = " --backends cpu --tessellation 3 --size 32 --repeats 0 --models blinn-phong";

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

json readJson(const fs::path& p) { return json::parse(readFile(p)); }

const std::set<std::string> kTimings{"ms", "wall_ms", "cpu_ms"};

// The cells without what a rerun changes: the timings.
json withoutTimings(json cells) {
  for (json& c : cells)
    for (const std::string& t : kTimings) c.erase(t);
  return cells;
}

std::vector<std::string> csvFields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream f(line);
  std::string field;
  while (std::getline(f, field, ',')) fields.push_back(field);
  return fields;
}

// results.csv with the timing columns (named by its header) dropped.
std::vector<std::string> csvWithoutTimings(const fs::path& p) {
  std::vector<std::string> lines;
  std::istringstream in(readFile(p));
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = csvFields(line);
    if (header.empty()) header = fields;
    std::string kept;
    for (std::size_t i = 0; i < fields.size(); ++i)
      if (i >= header.size() || !kTimings.count(header[i])) kept += fields[i] + ",";
    lines.push_back(kept);
  }
  return lines;
}

std::set<std::string> filesIn(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

void run(const std::string& args) {
  const auto r = test::runShadelab(args);
  ASSERT_EQ(r.exitCode, 0) << args << "\n" << r.output;
}

// The merged folder holds what the unsharded one does: results.json and results.csv field
// for field but the timings, every image byte for byte, and a report.
void expectSameSweep(const fs::path& merged, const fs::path& full) {
  const json m = readJson(merged / "results.json"), f = readJson(full / "results.json");
  EXPECT_EQ(withoutTimings(m.at("cells")), withoutTimings(f.at("cells")));
  EXPECT_EQ(m.at("settings"), f.at("settings"));
  EXPECT_EQ(m.at("sweep"), f.at("sweep"));  // kind, axes, command, renderer and machine (one here)
  EXPECT_EQ(csvWithoutTimings(merged / "results.csv"), csvWithoutTimings(full / "results.csv"));
  ASSERT_EQ(filesIn(merged / "images"), filesIn(full / "images"));
  for (const std::string& name : filesIn(full / "images"))
    EXPECT_EQ(readFile(merged / "images" / name), readFile(full / "images" / name)) << name;
  EXPECT_TRUE(fs::exists(merged / "index.html"));
}

TEST(CompareShards, MergedShardsAreTheUnshardedSweep) {
  test::TempDir dir;
  run("compare -o " + (dir / "full").string() + kSweep);
  for (int k = 1; k <= 3; ++k)
    run("compare -o " + (dir / ("s" + std::to_string(k))).string() + kSweep + " --shard " + std::to_string(k) + "/3");
  EXPECT_FALSE(fs::exists(dir / "s1" / "index.html")) << "a shard writes no report of its own";
  const auto merge = test::runShadelab("compare --merge " + (dir / "merged").string() + " " + (dir / "s3").string() +
                                       " " + (dir / "s1").string() + " " + (dir / "s2").string());
  ASSERT_EQ(merge.exitCode, 0) << merge.output;
  EXPECT_THAT(merge.output, HasSubstr("18 cells from 3 shards"));

  const json full = readJson(dir / "full" / "results.json");
  ASSERT_EQ(full.at("cells").size(), 18u);
  expectSameSweep(dir / "merged", dir / "full");
  // Each shard did a third: every third cell in the unsharded order.
  const json s2 = readJson(dir / "s2" / "results.json").at("cells");
  ASSERT_EQ(s2.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(s2[i].at("key"), full.at("cells")[1 + 3 * i].at("key"));
  // The merged folder is a finished unsharded sweep: the unsharded command resumes it.
  const auto resume = test::runShadelab("compare -o " + (dir / "merged").string() + kSweep);
  ASSERT_EQ(resume.exitCode, 0) << resume.output;
  EXPECT_THAT(resume.output, HasSubstr("18 cells, 0 computed now"));
}

TEST(CompareShards, TheMergeRefusesWhatIsNotOneCompleteSweep) {
  test::TempDir dir;
  for (int k = 1; k <= 2; ++k)
    run("compare -o " + (dir / ("s" + std::to_string(k))).string() + kSweep + " --shard " + std::to_string(k) + "/2");
  run("compare -o " + (dir / "other").string() + " --backends cpu --tessellation 2 --size 32 --repeats 0 --shard 2/2");
  const auto merge = [&](const std::string& args) { return test::runShadelab("compare --merge " + args); };
  const std::string s1 = (dir / "s1").string(), s2 = (dir / "s2").string(), out = (dir / "out").string();

  const auto missing = merge(out + " " + s1);
  EXPECT_EQ(missing.exitCode, 2);
  EXPECT_THAT(missing.output, HasSubstr("shard(s) 2 of 2 are missing"));
  const auto twice = merge(out + " " + s1 + " " + s1);
  EXPECT_EQ(twice.exitCode, 2);
  EXPECT_THAT(twice.output, HasSubstr("both hold shard 1/2"));
  const auto other = merge(out + " " + s1 + " " + (dir / "other").string());
  EXPECT_EQ(other.exitCode, 2);
  EXPECT_THAT(other.output, HasSubstr("holds a shard of another sweep"));
  const auto flags = merge(out + " " + s1 + " " + s2 + " --size 64");
  EXPECT_EQ(flags.exitCode, 2);
  EXPECT_THAT(flags.output, HasSubstr("not --size"));

  // A shard with a cell missing (as an interrupted run leaves it) names the rerun.
  json j = readJson(dir / "s2" / "results.json");
  j["cells"].erase(j["cells"].begin());
  test::writeTextFile(dir / "s2" / "results.json", j.dump());
  const auto incomplete = merge(out + " " + s1 + " " + s2);
  EXPECT_EQ(incomplete.exitCode, 2);
  EXPECT_THAT(incomplete.output, HasSubstr("shard 2/2 in '" + s2 + "' is incomplete (8 of 9 cells)"));
  EXPECT_THAT(incomplete.output, HasSubstr("-o " + s2 + " --shard 2/2` again"));
  EXPECT_FALSE(fs::exists(dir / "out" / "results.json"));

  // A shard's folder takes no other shard and no unsharded run.
  const auto wrongShard = test::runShadelab("compare -o " + s1 + kSweep + " --shard 2/2");
  EXPECT_EQ(wrongShard.exitCode, 2);
  EXPECT_THAT(wrongShard.output, HasSubstr("holds shard 1/2 of a sweep (this run: shard 2/2)"));
  EXPECT_EQ(test::runShadelab("compare -o " + s1 + kSweep).exitCode, 2);
  for (const char* bad : {"0/2", "3/2", "1/0", "x", "1/2/3"})
    EXPECT_EQ(test::runShadelab("compare -o " + (dir / "z").string() + kSweep + " --shard " + bad).exitCode, 2) << bad;
  EXPECT_EQ(test::runShadelab("compare" + kSweep).exitCode, 2);  // neither -o nor --merge
}

// The lights sweep, small: the sphere at 2 levels (528, 2024 triangles), flat/gouraud/phong
// x 1, 2 and 8 lights on the CPU: 18 cells, the light count innermost.
const std::string kLights =
    " --sweep lights --backends cpu --tessellation 2 --max-triangles 2000 --lights 1,2,8 --size 32 --repeats 0";

TEST(CompareShards, ALightsSweepShardedAndMergedIsTheUnshardedOne) {
  test::TempDir dir;
  run("compare -o " + (dir / "full").string() + kLights);
  for (int k = 1; k <= 2; ++k)
    run("compare -o " + (dir / ("s" + std::to_string(k))).string() + kLights + " --shard " + std::to_string(k) + "/2");
  const auto merge = test::runShadelab("compare --merge " + (dir / "merged").string() + " " + (dir / "s2").string() +
                                       " " + (dir / "s1").string());
  ASSERT_EQ(merge.exitCode, 0) << merge.output;
  EXPECT_THAT(merge.output, HasSubstr("18 cells from 2 shards"));

  const json full = readJson(dir / "full" / "results.json");
  ASSERT_EQ(full.at("cells").size(), 18u);
  EXPECT_EQ(full.at("sweep").at("kind"), "lights");
  EXPECT_EQ(full.at("sweep").at("light_counts"), json::array({1, 2, 8}));
  expectSameSweep(dir / "merged", dir / "full");
  // Shard 1 has cells 0, 2, 4, ... of the plan's order, where the light count is innermost:
  // 1 and 8 lights of the first shading, then 2 lights of the next.
  const json s1 = readJson(dir / "s1" / "results.json").at("cells");
  ASSERT_EQ(s1.size(), 9u);
  for (std::size_t i = 0; i < 9; ++i) EXPECT_EQ(s1[i].at("key"), full.at("cells")[2 * i].at("key"));
  EXPECT_EQ(s1[0].at("variant").at("lights"), "1");
  EXPECT_EQ(s1[1].at("variant").at("lights"), "8");
  EXPECT_EQ(s1[2].at("variant").at("lights"), "2");
  const auto resume = test::runShadelab("compare -o " + (dir / "merged").string() + kLights);
  ASSERT_EQ(resume.exitCode, 0) << resume.output;
  EXPECT_THAT(resume.output, HasSubstr("18 cells, 0 computed now"));
}

// A normals sweep of a mesh file: the merge reads the file again to list the cells, and
// refuses it when it no longer is the file the shards measured.
TEST(CompareShards, ANormalsSweepOfAMeshFileMergesWhileTheFileStaysTheSame) {
  test::TempDir dir;
  const fs::path mesh = dir / "ellipsoid.obj";
  const std::string original = readFile(fs::path(SHADELAB_TEST_DATA_DIR) / "meshes" / "ellipsoid.obj");
  test::writeTextFile(mesh, original);
  // Loop levels 0 and 1 (80, 320 triangles) x gouraud, phong x mean normals: 4 cells.
  const std::string sweep = " --sweep normals " + mesh.string() +
                            " --normals mean --crease 180 --tessellation 2 --max-triangles 400 --size 32 --repeats 0";
  run("compare -o " + (dir / "full").string() + sweep);
  for (int k = 1; k <= 2; ++k)
    run("compare -o " + (dir / ("s" + std::to_string(k))).string() + sweep + " --shard " + std::to_string(k) + "/2");
  const std::string shards = " " + (dir / "s1").string() + " " + (dir / "s2").string();
  run("compare --merge " + (dir / "merged").string() + shards);
  ASSERT_EQ(readJson(dir / "full" / "results.json").at("cells").size(), 4u);
  expectSameSweep(dir / "merged", dir / "full");

  std::string moved = original;
  moved.replace(moved.find("v -0.630877 0.680521"), 20, "v -0.630877 1.680521");
  test::writeTextFile(mesh, moved);
  const auto changed = test::runShadelab("compare --merge " + (dir / "again").string() + shards);
  EXPECT_EQ(changed.exitCode, 2);
  EXPECT_THAT(changed.output, HasSubstr("the mesh file '" + mesh.string() + "' has changed since this shard ran"));
  EXPECT_FALSE(fs::exists(dir / "again" / "results.json"));
}

// The environment sweep, small: the sphere (2k triangles) and the chart on the CPU in the
// uniform furnace, lambert and cook-torrance (metallic 0, 1) from the map and from SH: per
// source 3 sphere cells and one chart cell, 8 in all.
const std::string kEnvironment =
    " --sweep environment sphere chart --backends cpu --models lambert,cook-torrance --roughness 0.5 --metallic 0,1 "
    "--environments uniform --irradiance map,sh --min-triangles 2000 --max-triangles 2000 --size 32 --exact-samples 16 "
    "--repeats 0";

TEST(CompareShards, AnEnvironmentSweepShardedAndMergedIsTheUnshardedOne) {
  test::TempDir dir;
  run("compare -o " + (dir / "full").string() + kEnvironment);
  for (int k = 1; k <= 3; ++k)
    run("compare -o " + (dir / ("s" + std::to_string(k))).string() + kEnvironment + " --shard " + std::to_string(k) +
        "/3");
  const auto merge = test::runShadelab("compare --merge " + (dir / "merged").string() + " " + (dir / "s2").string() +
                                       " " + (dir / "s1").string() + " " + (dir / "s3").string());
  ASSERT_EQ(merge.exitCode, 0) << merge.output;
  EXPECT_THAT(merge.output, HasSubstr("8 cells from 3 shards"));
  EXPECT_THAT(merge.output, HasSubstr("Accuracy chart, uniform, map irradiance (cpu): mean "));
  const json full = readJson(dir / "full" / "results.json");
  ASSERT_EQ(full.at("cells").size(), 8u);
  EXPECT_EQ(full.at("sweep").at("kind"), "environment");
  EXPECT_EQ(full.at("sweep").at("irradiance"), json::array({"map", "sh"}));
  expectSameSweep(dir / "merged", dir / "full");
  // The chart's cells come last, each with its labelled figure.
  std::string chart = full.at("cells").back().at("key").get<std::string>();
  EXPECT_EQ(chart.substr(0, 6), "chart/");
  std::replace(chart.begin(), chart.end(), '/', '_');
  EXPECT_TRUE(fs::exists(dir / "merged" / "images" / (chart + "-figure.png"))) << chart;
  const auto resume = test::runShadelab("compare -o " + (dir / "merged").string() + kEnvironment);
  ASSERT_EQ(resume.exitCode, 0) << resume.output;
  EXPECT_THAT(resume.output, HasSubstr("8 cells, 0 computed now"));
  // Other exact settings make another sweep: the folder refuses them.
  std::string more = kEnvironment;
  more.replace(more.find("--exact-samples 16"), 18, "--exact-samples 32");
  const auto other = test::runShadelab("compare -o " + (dir / "full").string() + more);
  EXPECT_EQ(other.exitCode, 2);
  EXPECT_THAT(other.output, HasSubstr("exact images have other settings"));
}

TEST(CompareShards, AFolderNamedLikeABuiltInSubjectDoesNotShadowIt) {
  // `compare ... chart -o chart` run twice from the same folder: the second run finds the
  // first one's output folder named "chart" and must still mean the built-in chart.
  test::TempDir dir;
  fs::create_directories(dir / "chart");
  const auto r = test::runShell("cd '" + dir.path().string() + "' && '" + SHADELAB_BINARY_PATH +
                                "' compare -o out --sweep environment chart --backends cpu --environments uniform "
                                "--irradiance map --size 16 --exact-samples 4 --repeats 0");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const json results = readJson(dir / "out" / "results.json");
  ASSERT_EQ(results.at("cells").size(), 1u);
  EXPECT_EQ(results.at("cells").at(0).at("key").get<std::string>().substr(0, 6), "chart/");
}

TEST(CompareShards, ShardsOfAnotherKindOrOtherAxesDoNotMerge) {
  test::TempDir dir;
  // The sphere at 528 triangles, phong, 16 px: one cell per light count.
  const std::string lights =
      " --sweep lights --backends cpu --tessellation 1 --min-triangles 500 --max-triangles 500 --shading phong "
      "--size 16 --repeats 0";
  // The cube on its floor, one cell per map size.
  const std::string shadows =
      " --sweep shadows cube --backends cpu --filters pcf3 --biases default --light-samples 2 --size 16 --repeats 0";
  for (int k = 1; k <= 2; ++k)
    run("compare -o " + (dir / ("shading" + std::to_string(k))).string() + kSweep + " --shard " + std::to_string(k) +
        "/2");
  for (int k = 1; k <= 3; ++k)  // 2 cells in 3 shards: the third has none
    run("compare -o " + (dir / ("lights" + std::to_string(k))).string() + lights + " --lights 1,2 --shard " +
        std::to_string(k) + "/3");
  run("compare -o " + (dir / "lights2b").string() + lights + " --lights 1,4 --shard 2/3");
  run("compare -o " + (dir / "shadows1").string() + shadows + " --map-sizes 256,512 --shard 1/2");
  run("compare -o " + (dir / "shadows2").string() + shadows + " --map-sizes 256,1024 --shard 2/2");
  const auto merge = [&](const std::vector<std::string>& names) {
    std::string args = "compare --merge " + (dir / "out").string();
    for (const std::string& n : names) args += " " + (dir / n).string();
    return test::runShadelab(args);
  };

  const auto kinds = merge({"shading1", "lights2"});
  EXPECT_EQ(kinds.exitCode, 2);
  EXPECT_THAT(kinds.output, HasSubstr("'" + (dir / "lights2").string() + "' holds a shard of a lights sweep, '" +
                                      (dir / "shading1").string() + "' one of a shading sweep"));
  const auto counts = merge({"lights1", "lights2b", "lights3"});
  EXPECT_EQ(counts.exitCode, 2);
  EXPECT_THAT(counts.output, HasSubstr("holds a shard of another sweep than '" + (dir / "lights1").string() +
                                       "' (light_counts: [1,4], not [1,2])"));
  const auto maps = merge({"shadows1", "shadows2"});
  EXPECT_EQ(maps.exitCode, 2);
  EXPECT_THAT(maps.output, HasSubstr("(shadow_map_sizes: [256,1024], not [256,512])"));
  EXPECT_FALSE(fs::exists(dir / "out" / "results.json"));

  // The shards that belong together merge, the empty one too.
  EXPECT_EQ(readJson(dir / "lights3" / "results.json").at("cells").size(), 0u);
  run("compare --merge " + (dir / "out").string() + " " + (dir / "lights1").string() + " " +
      (dir / "lights2").string() + " " + (dir / "lights3").string());
  const json merged = readJson(dir / "out" / "results.json");
  EXPECT_EQ(merged.at("settings").at("sweep"), "lights");
  EXPECT_EQ(merged.at("cells").size(), 2u);
  // The merged lights folder takes no shading sweep.
  const auto into = merge({"shading1", "shading2"});
  EXPECT_EQ(into.exitCode, 2);
  EXPECT_THAT(into.output, HasSubstr("holds a lights sweep (this one: shading)"));
}

}  // namespace
}  // namespace shadelab
