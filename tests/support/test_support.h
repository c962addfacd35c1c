// Shared helpers for tests: image statistics, temporary folders, running the binary.
#pragma once

#include <shadelab/core/error.h>
#include <shadelab/core/image.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace shadelab::test {

struct ImageDiff {
  double meanAbs = 0.0;  // mean over pixels and RGB channels of |a - b|
  double maxAbs = 0.0;
  double fractionWithin = 0.0;  // fraction of pixels whose max channel |a - b| <= tolerance
};
// Compares RGB of two images of equal size; `tolerance` is in the images' units.
ImageDiff compareImages(const Image& a, const Image& b, double tolerance);

// |a and b| / |a or b| over the elements of two masks where `domain` holds; 1 when both
// are empty there.
double intersectionOverUnion(const std::vector<bool>& a, const std::vector<bool>& b, const std::vector<bool>& domain);

// The message of the Error(BadInput) that `f` throws; fails the test when it throws none.
template <class F>
std::string badInputMessage(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.exitCode(), ExitCode::BadInput);
    return e.what();
  }
  ADD_FAILURE() << "no Error thrown";
  return {};
}

// A fresh empty folder under the system temp dir, removed at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return m_path; }
  std::filesystem::path operator/(const std::string& name) const { return m_path / name; }

 private:
  std::filesystem::path m_path;
};

// A tmpfs of `bytes` mounted on a fresh folder (a full disk for tests of write failures),
// unmounted at destruction. mounted() is false where the process may not mount one (not
// root, or no CAP_SYS_ADMIN in a container): the test then skips.
class SmallTmpfs {
 public:
  explicit SmallTmpfs(std::size_t bytes);
  ~SmallTmpfs();
  SmallTmpfs(const SmallTmpfs&) = delete;
  SmallTmpfs& operator=(const SmallTmpfs&) = delete;
  bool mounted() const { return m_mounted; }
  const std::filesystem::path& path() const { return m_dir.path(); }
  std::filesystem::path operator/(const std::string& name) const { return m_dir / name; }

 private:
  TempDir m_dir;
  bool m_mounted = false;
};

struct CommandResult {
  int exitCode = -1;
  std::string output;  // stdout and stderr together
};
// Runs the shadelab binary with `args` (a shell-quoted string).
CommandResult runShadelab(const std::string& args);
// Runs a shell command line.
CommandResult runShell(const std::string& commandLine);

// True when the user opted out of GL tests with SHADELAB_SKIP_GL=1 (never in CI).
bool glTestsSkipped();

void writeTextFile(const std::filesystem::path& path, const std::string& text);

}  // namespace shadelab::test
