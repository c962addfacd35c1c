#include <shadelab/core/image_io.h>

#include "support/test_support.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <limits>
#include <string>

namespace shadelab {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

// The error `f` throws (ErrorKind and message); fails the test when it throws none.
template <class F>
Error errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no Error thrown";
  return Error("");
}

bool onlyFile(const fs::path& dir, const std::string& name) {
  int n = 0;
  bool found = false;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++n;
    found = found || e.path().filename() == name;
  }
  return n == 1 && found;
}

bool empty(const fs::path& dir) { return fs::directory_iterator(dir) == fs::directory_iterator(); }

// A gradient with enough entropy that its PNG is about as large as its pixels.
Image noisyImage(int w, int h) {
  Image img(w, h);
  unsigned state = 12345;
  for (glm::vec4& p : img.pixels()) {
    for (int c = 0; c < 4; ++c) {
      state = state * 1664525u + 1013904223u;
      p[c] = float(state >> 8) / float(1 << 24);
    }
  }
  return img;
}

// /dev/full accepts open and fails every write with ENOSPC: a small write is buffered and
// fails at the close, a large one at the write itself.
TEST(OutputFile, ReportsAFullDiskAtTheWriteAndAtTheClose) {
  {
    OutputFile out("/dev/full", "out.png");
    out.write("PNG", 3);
    const Error e = errorOf([&] { out.close(); });
    EXPECT_EQ(e.exitCode(), ExitCode::BadInput);
    EXPECT_THAT(e.what(), HasSubstr("cannot write 'out.png': No space left on device"));
  }
  {
    OutputFile out("/dev/full", "out.pfm");
    const std::string big(1 << 20, 'x');
    const Error e = errorOf([&] { out.write(big); });
    EXPECT_THAT(e.what(), HasSubstr("cannot write 'out.pfm': No space left on device"));
  }
  const Error missing = errorOf([] { OutputFile("/nonexistent-folder/x.png", "x.png"); });
  EXPECT_THAT(missing.what(), HasSubstr("cannot write 'x.png': No such file or directory"));
}

// A real full disk: a 64 kB tmpfs. Each writer fails with the system's reason and leaves
// nothing behind, neither the target nor its temporary file.
TEST(ImageWriters, AFullDiskIsAnErrorAndLeavesNoFile) {
  test::SmallTmpfs disk(64 * 1024);
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const Image img = noisyImage(256, 256);  // 192 kB of RGB, 768 kB of PFM
  for (const char* name : {"a.png", "a.pfm"}) {
    const Error e = errorOf([&] { writeImage(disk / name, img); });
    EXPECT_EQ(e.exitCode(), ExitCode::BadInput) << name;
    EXPECT_THAT(e.what(),
                HasSubstr(std::string("cannot write '") + (disk / name).string() + "': No space left on device"));
    EXPECT_TRUE(empty(disk.path())) << name;
  }
  const Error text = errorOf([&] { writeFile(disk / "big.json", std::string(200 * 1024, ' ')); });
  EXPECT_THAT(text.what(), HasSubstr("No space left on device"));
  EXPECT_TRUE(empty(disk.path()));
  // What fits is written whole.
  writeImage(disk / "small.png", noisyImage(16, 16));
  EXPECT_TRUE(onlyFile(disk.path(), "small.png"));
  EXPECT_EQ(readImage(disk / "small.png").width(), 16);
}

TEST(ImageWriters, ATargetThatIsAFolderIsAnInputErrorNotAnInternalOne) {
  test::TempDir dir;
  fs::create_directory(dir / "out.png");
  const Error e = errorOf([&] { writePng(dir / "out.png", noisyImage(4, 4)); });
  EXPECT_EQ(e.exitCode(), ExitCode::BadInput);
  EXPECT_THAT(e.what(), HasSubstr("cannot write '" + (dir / "out.png").string() + "': Is a directory"));
  EXPECT_TRUE(onlyFile(dir.path(), "out.png"));
}

TEST(ImageWriters, RefuseNaNAndInfinityAsAnInternalError) {
  test::TempDir dir;
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    Image img(8, 4, glm::vec4(0.5f));
    img.at(5, 2).y = bad;
    img.at(7, 3).w = bad;
    for (const char* name : {"a.png", "a.pfm"}) {
      const Error e = errorOf([&] { writeImage(dir / name, img); });
      EXPECT_EQ(e.exitCode(), ExitCode::Internal);
      EXPECT_THAT(e.what(), HasSubstr("2 pixels hold NaN or infinite values (the first at (5, 2)"));
    }
  }
  EXPECT_TRUE(empty(dir.path()));
}

// Over several of requireFinite's blocks of pixels: every non-finite value counted, the first
// one named, the largest finite values and denormals let through.
TEST(ImageWriters, RequireFiniteCountsEveryBadPixelOfALargeImage) {
  Image img(40, 30, glm::vec4(0.25f));
  img.at(3, 0).x = std::numeric_limits<float>::max();
  img.at(4, 0) = glm::vec4(-std::numeric_limits<float>::max());
  img.at(5, 0).z = std::numeric_limits<float>::denorm_min();
  EXPECT_NO_THROW(requireFinite(img, "the image"));
  img.at(17, 9).z = std::numeric_limits<float>::quiet_NaN();
  img.at(39, 29).w = -std::numeric_limits<float>::infinity();
  img.at(0, 20) = glm::vec4(std::numeric_limits<float>::infinity());
  const Error e = errorOf([&] { requireFinite(img, "the image"); });
  EXPECT_EQ(e.exitCode(), ExitCode::Internal);
  EXPECT_THAT(
      e.what(),
      HasSubstr("the image: 3 pixels hold NaN or infinite values (the first at (17, 9): (0.25, 0.25, nan, 0.25))"));
}

TEST(ImageWriters, RoundTripAndLeaveOnlyTheTarget) {
  test::TempDir dir;
  Image img(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) img.at(x, y) = glm::vec4(float(x) / 4.0f, float(y) / 2.0f, 0.25f, 1.0f);
  writePfm(dir / "a.pfm", img);
  const Image back = readImage(dir / "a.pfm");
  EXPECT_EQ(test::compareImages(img, back, 0.0).maxAbs, 0.0);
  writePng(dir / "a.png", img);
  const Image png = readImage(dir / "a.png");
  EXPECT_LE(test::compareImages(img, png, 0.5 / 255.0).maxAbs, 0.5 / 255.0 + 1e-7);
  fs::remove(dir / "a.pfm");
  EXPECT_TRUE(onlyFile(dir.path(), "a.png"));
}

// SIGTERM or SIGINT while the temporary file exists: the process ends by the signal, as
// before, and the temporary file is gone.
void writeAndSignal(const fs::path& target, int sig) {
  writeFileAtomically(target, [&](const fs::path& tmp) {
    OutputFile out(tmp, target);
    out.write(std::string(100000, 'x'));
    std::raise(sig);
    out.close();
  });
}

TEST(WriteFileAtomically, SigtermAndSigintRemoveTheTemporaryFile) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  for (int sig : {SIGTERM, SIGINT}) {
    test::TempDir dir;
    EXPECT_EXIT(writeAndSignal(dir / "out.png", sig), testing::KilledBySignal(sig), "");
    EXPECT_TRUE(empty(dir.path())) << "signal " << sig;
  }
}

// A signal the process ignores does not end it: the file is written whole.
TEST(WriteFileAtomically, AnIgnoredSignalLeavesTheWriteToFinish) {
  test::TempDir dir;
  const auto previous = std::signal(SIGTERM, SIG_IGN);
  writeAndSignal(dir / "out.bin", SIGTERM);
  std::signal(SIGTERM, previous);
  EXPECT_TRUE(onlyFile(dir.path(), "out.bin"));
  EXPECT_EQ(fs::file_size(dir / "out.bin"), 100000u);
}

// A program's own handler (the lab's: a first Ctrl-C sets a flag) decides: the write goes
// on and completes; the handler is the program's again afterwards.
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void setInterrupted(int) { g_interrupted = 1; }

TEST(WriteFileAtomically, AProgramsOwnHandlerRunsAndTheFileIsKept) {
  test::TempDir dir;
  const auto previous = std::signal(SIGINT, setInterrupted);
  g_interrupted = 0;
  writeAndSignal(dir / "out.bin", SIGINT);
  EXPECT_EQ(g_interrupted, 1);
  EXPECT_EQ(std::signal(SIGINT, previous), &setInterrupted);
  EXPECT_TRUE(onlyFile(dir.path(), "out.bin"));
}

}  // namespace
}  // namespace shadelab
