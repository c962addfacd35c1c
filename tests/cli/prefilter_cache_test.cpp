// The prefilter's disk cache across processes (environment/prefilter_cache.h): a model with
// no lights of its own gets the studio environment; the first `shadelab render` writes its
// prefiltered data to $SHADELAB_CACHE_DIR, later ones read them and render the same bytes,
// and a damaged file is replaced.
#include "support/test_support.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace shadelab {
namespace {

namespace fs = std::filesystem;

std::string readAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<fs::path> filesIn(const fs::path& dir) {
  std::vector<fs::path> out;
  if (fs::exists(dir))
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  return out;
}

TEST(CliPrefilterCache, SecondRenderReadsTheCacheAndMatchesTheFirst) {
  const test::TempDir dir;
  const fs::path cache = dir / "cache";
  const auto render = [&](const std::string& out) {
    return test::runShell("SHADELAB_CACHE_DIR='" + cache.string() + "' '" + SHADELAB_BINARY_PATH + "' render '" +
                          SHADELAB_TEST_DATA_DIR + "/meshes/ellipsoid.obj' --backend cpu --width 96 --height 72 -o '" +
                          (dir / out).string() + "'");
  };
  const auto cold = render("cold.pfm");
  ASSERT_EQ(cold.exitCode, 0) << cold.output;
  const std::vector<fs::path> files = filesIn(cache);
  ASSERT_EQ(files.size(), 1u);  // the studio's prefiltered data, no temporary left
  EXPECT_EQ(files[0].filename().string().rfind("prefilter-", 0), 0u) << files[0];
  const std::string written = readAll(files[0]);
  const auto warm = render("warm.pfm");
  ASSERT_EQ(warm.exitCode, 0) << warm.output;
  EXPECT_EQ(readAll(dir / "warm.pfm"), readAll(dir / "cold.pfm"));
  EXPECT_EQ(readAll(files[0]), written);
  // Truncated (a process killed while copying it, a full disk): replaced, same image.
  std::filesystem::resize_file(files[0], written.size() / 2);
  const auto repaired = render("repaired.pfm");
  ASSERT_EQ(repaired.exitCode, 0) << repaired.output;
  EXPECT_EQ(readAll(dir / "repaired.pfm"), readAll(dir / "cold.pfm"));
  EXPECT_EQ(readAll(files[0]), written);
}

TEST(CliPrefilterCache, EmptyCacheDirTurnsItOff) {
  const test::TempDir dir;
  const auto r = test::runShell("cd '" + dir.path().string() + "' && HOME='" + dir.path().string() +
                                "' XDG_CACHE_HOME= SHADELAB_CACHE_DIR= '" + SHADELAB_BINARY_PATH + "' render '" +
                                SHADELAB_TEST_DATA_DIR +
                                "/meshes/ellipsoid.obj' --backend cpu --width 32 --height 24 " + "-o out.png");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir / ".cache"));
  EXPECT_EQ(filesIn(dir.path()).size(), 1u);  // out.png alone
}

}  // namespace
}  // namespace shadelab
