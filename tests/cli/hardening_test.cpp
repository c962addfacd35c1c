// The `shadelab` command against hostile scene files, command lines and output paths
// (issue 23): bounded work and memory, messages naming the file and JSON path, the
// documented exit codes, and no partial output.
#include "support/test_support.h"

#include <shadelab/core/image_io.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace shadelab {
namespace {

using testing::HasSubstr;
using testing::Not;
namespace fs = std::filesystem;

bool hasNoTemporaryFile(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return false;
  return true;
}

// `{"camera": [[[[...]]]]}` 100,000 deep (200 kB) crashed with SIGSEGV.
TEST(CliHardening, DeeplyNestedJsonIsBadInputWithAShortMessage) {
  test::TempDir dir;
  test::writeTextFile(dir / "deep.json", "{\"camera\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
  const auto r = test::runShadelab("render " + (dir / "deep.json").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("deep.json: camera[0][0]"));
  EXPECT_THAT(r.output, HasSubstr("nested deeper than 32 levels"));
  EXPECT_LT(r.output.size(), 400u);
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}

}  // namespace
}  // namespace shadelab
