// The `shadelab` command against hostile scene files, command lines and output paths
// (issue 23): bounded work and memory, messages naming the file and JSON path, the
// documented exit codes, and no partial output.
#include "support/test_support.h"

#include <shadelab/core/image_io.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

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

// A 1.1 kB scene of 20 icospheres at subdivision 9 ran the machine out of memory: one
// budget covers the render, and the error names the scene file, the JSON path and the flag.
TEST(CliHardening, OneBudgetCoversTheWholeScene) {
  test::TempDir dir;
  std::string objects;
  for (int i = 0; i < 20; ++i)
    objects += std::string(i ? "," : "") + R"({"mesh": {"primitive": "icosphere", "subdivisions": 9}})";
  test::writeTextFile(dir / "spheres.json", R"({"objects": [)" + objects + "]}");
  const auto r = test::runShadelab("render " + (dir / "spheres.json").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("spheres.json: objects[9].mesh: 5.24M triangles and 47.2M elsewhere in the scene; "
                                  "the limit is 50M (raise it with --max-triangles)"));
  EXPECT_FALSE(fs::exists(dir / "out.png"));
  // The flags apply to primitives and model files alike.
  test::writeTextFile(dir / "cubes.json",
                      R"({"objects": [{"mesh": {"primitive": "cube"}}, {"mesh": {"primitive": "cube"}}]})");
  const auto small = test::runShadelab("render " + (dir / "cubes.json").string() + " --max-triangles 20 -o " +
                                       (dir / "out.png").string());
  EXPECT_EQ(small.exitCode, 3) << small.output;
  EXPECT_THAT(small.output,
              HasSubstr("cubes.json: objects[1].mesh: 12 triangles and 12 elsewhere in the scene; the limit is 20"));
  test::writeTextFile(dir / "tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  test::writeTextFile(dir / "two.json",
                      R"({"objects": [{"mesh": {"primitive": "cube"}}, {"mesh": {"file": "tet.obj"}}]})");
  const auto file = test::runShadelab("render " + (dir / "two.json").string() + " --max-triangles 15 -o " +
                                      (dir / "out.png").string());
  EXPECT_EQ(file.exitCode, 3) << file.output;
  EXPECT_THAT(file.output, HasSubstr("two.json: objects[1].mesh.file: " + (dir / "tet.obj").string() +
                                     ": f: 4 triangles and 12 elsewhere in the scene; the limit is 15"));
  EXPECT_EQ(test::runShadelab("render " + (dir / "two.json").string() +
                              " --max-triangles 16 --width 32 --height 32 -o " + (dir / "out.png").string())
                .exitCode,
            0);
}

// A mesh file that cannot be read names the scene file and objects[i].mesh.file.
TEST(CliHardening, ABadMeshFileNamesTheSceneAndThePath) {
  test::TempDir dir;
  test::writeTextFile(dir / "s.json",
                      R"({"objects": [{"mesh": {"primitive": "cube"}}, {"mesh": {"file": "gone.obj"}}]})");
  const auto r = test::runShadelab("render " + (dir / "s.json").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_THAT(r.output,
              HasSubstr((dir / "s.json").string() + ": objects[1].mesh.file: " + (dir / "gone.obj").string()));
  test::writeTextFile(dir / "bad.obj", "v 0 0 0\nf 1 2 3\n");
  test::writeTextFile(dir / "s.json", R"({"objects": [{"mesh": {"file": "bad.obj"}}]})");
  const auto bad = test::runShadelab("render " + (dir / "s.json").string() + " -o " + (dir / "out.png").string());
  EXPECT_EQ(bad.exitCode, 3) << bad.output;
  EXPECT_THAT(bad.output,
              HasSubstr((dir / "s.json").string() + ": objects[0].mesh.file: " + (dir / "bad.obj").string() + ":2:"));
  EXPECT_FALSE(fs::exists(dir / "out.png"));
}

// Runs shadelab with bash's file size limit (`ulimit -f`, KiB) and SIGXFSZ ignored, so that a
// write past the limit fails with EFBIG ("File too large"), as on a full disk.
test::CommandResult runWithFileSizeLimit(int kib, const std::string& args) {
  return test::runShell("bash -c 'ulimit -f " + std::to_string(kib) +
                        "; trap \"\" XFSZ; exec \"" SHADELAB_BINARY_PATH "\" " + args + "'");
}

bool everyPngReadable(const fs::path& dir) {
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".png") continue;
    try {
      if (readImage(e.path()).empty()) return false;
    } catch (const Error&) {
      ADD_FAILURE() << "unreadable: " << e.path();
      return false;
    }
  }
  return true;
}

// A PNG or PFM written past the disk's end was truncated and the run said "wrote", exit 0:
// now every write and the close are checked, the reason is given, exit 3, and nothing is
// left behind (the target or its temporary file).
TEST(CliHardening, AWriteFailureIsAnErrorAndLeavesNoFile) {
  test::TempDir dir;
  for (const char* name : {"big.pfm", "big.png"}) {
    const fs::path out = dir / name;
    const auto r = runWithFileSizeLimit(64, "render --backend cpu --width 1024 --height 768 -o " + out.string());
    EXPECT_EQ(r.exitCode, 3) << r.output;
    EXPECT_THAT(r.output, HasSubstr("cannot write '" + out.string() + "': File too large"));
    EXPECT_THAT(r.output, Not(HasSubstr("wrote")));
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

// A real full disk where the test may mount a 256 kB tmpfs.
TEST(CliHardening, AFullDiskIsAnErrorAndLeavesNoFile) {
  test::SmallTmpfs disk(256 * 1024);
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const fs::path out = disk / "big.pfm";
  const auto r = test::runShadelab("render --backend cpu --width 512 --height 512 -o " + out.string());
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cannot write '" + out.string() + "': No space left on device"));
  EXPECT_TRUE(fs::is_empty(disk.path()));
  const auto fig =
      test::runShadelab("figure --backend cpu --samples 1 --panel-size 1024 -o " + (disk / "fig.png").string());
  EXPECT_EQ(fig.exitCode, 3) << fig.output;
  EXPECT_THAT(fig.output, HasSubstr("No space left on device"));
  EXPECT_TRUE(fs::is_empty(disk.path()));
}

// `figure`, `--debug shadow-map` and `compare` left empty PNGs.
TEST(CliHardening, FigureShadowMapsAndCompareCheckTheirWrites) {
  test::TempDir dir;
  const auto fig = runWithFileSizeLimit(32, "figure --backend cpu --panel-size 256 -o " + (dir / "fig.png").string());
  EXPECT_EQ(fig.exitCode, 3) << fig.output;
  EXPECT_THAT(fig.output, HasSubstr("cannot write '" + (dir / "fig.png").string() + "': File too large"));
  EXPECT_TRUE(fs::is_empty(dir.path()));

  const auto scene = test::runShadelab("scene shadows");
  ASSERT_EQ(scene.exitCode, 0);
  test::writeTextFile(dir / "shadows.json", scene.output);
  const auto maps = runWithFileSizeLimit(16, "render " + (dir / "shadows.json").string() +
                                                 " --backend cpu --width 16 --height 16 --debug shadow-map -o " +
                                                 (dir / "s.png").string());
  EXPECT_EQ(maps.exitCode, 3) << maps.output;
  EXPECT_THAT(maps.output, HasSubstr("s-light1.png': File too large"));
  EXPECT_TRUE(hasNoTemporaryFile(dir.path()));
  EXPECT_FALSE(fs::exists(dir / "s-light1.png"));
  EXPECT_TRUE(everyPngReadable(dir.path()));

  const fs::path report = dir / "report";
  const auto cmp = runWithFileSizeLimit(16,
                                        "compare --backends cpu --models phong --shading phong --tessellation 1 "
                                        "--size 64 --repeats 0 -o " +
                                            report.string());
  EXPECT_EQ(cmp.exitCode, 3) << cmp.output;
  EXPECT_THAT(cmp.output, HasSubstr("File too large"));
  EXPECT_TRUE(hasNoTemporaryFile(report));
  EXPECT_TRUE(everyPngReadable(report));
}

TEST(CliHardening, AnOutputPathThatIsAFolderIsAUsageError) {
  test::TempDir dir;
  fs::create_directory(dir / "out.png");
  for (const char* cmd : {"render --width 16 --height 16", "figure --panel-size 32"}) {
    const auto r = test::runShadelab(std::string(cmd) + " --backend cpu -o " + (dir / "out.png").string());
    EXPECT_EQ(r.exitCode, 2) << cmd << r.output;
    EXPECT_THAT(r.output, HasSubstr("output '" + (dir / "out.png").string() + "' is a folder"));
  }
  EXPECT_TRUE(fs::is_directory(dir / "out.png"));
  EXPECT_TRUE(fs::is_empty(dir / "out.png"));
}

TEST(CliHardening, FlagValuesAreBlamedOnTheFlag) {
  test::TempDir dir;
  for (const char* bad : {"nan", "inf", "-1", "0", "2e6", "1.5x"}) {
    const auto r = test::runShadelab(std::string("render --exposure ") + bad + " -o " + (dir / "a.png").string());
    EXPECT_EQ(r.exitCode, 2) << bad << r.output;
    EXPECT_THAT(r.output, HasSubstr(std::string("--exposure: expected a number in (0, 1e+06], got ") + bad));
    EXPECT_THAT(r.output, Not(HasSubstr("render.exposure")));
  }
  for (const char* cmd : {"render --backend cpu", "figure --backend cpu"}) {
    const auto r = test::runShadelab(std::string(cmd) + " --threads 8000 -o " + (dir / "a.png").string());
    EXPECT_EQ(r.exitCode, 2) << cmd << r.output;
    EXPECT_THAT(r.output, HasSubstr("--threads: Value 8000 not in range 0 to 256"));
  }
  const auto cmp = test::runShadelab("compare --threads 8000 -o " + (dir / "rep").string());
  EXPECT_EQ(cmp.exitCode, 2) << cmp.output;
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

// SIGTERM or SIGINT while the output is being written: the process ends by the signal and
// removes its temporary file. The PNG of 6144x6144 takes seconds to encode, with the
// temporary file open all along; the test signals once it appears.
TEST(CliHardening, SigtermAndSigintRemoveTheTemporaryOutput) {
  for (int sig : {SIGTERM, SIGINT}) {
    test::TempDir dir;
    const fs::path out = dir / "big.png";
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      std::signal(SIGINT, SIG_DFL);
      const std::string o = out.string();
      execl(SHADELAB_BINARY_PATH, "shadelab", "render", "--backend", "cpu", "--width", "6144", "--height", "6144", "-o",
            o.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    const std::string tmp = "big.png.tmp." + std::to_string(pid) + ".";
    bool seen = false;
    for (int i = 0; i < 1200 && !seen; ++i) {
      for (const auto& e : fs::directory_iterator(dir.path()))
        seen = seen || e.path().filename().string().rfind(tmp, 0) == 0;
      if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_TRUE(seen) << "the temporary file never appeared";
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    if (seen) {
      EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << "status " << status;
      EXPECT_TRUE(fs::is_empty(dir.path())) << "signal " << sig;
    }
  }
}

}  // namespace
}  // namespace shadelab
