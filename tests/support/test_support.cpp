#include "support/test_support.h"

#include <sys/mount.h>
#include <sys/wait.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <stdexcept>

namespace shadelab::test {

ImageDiff compareImages(const Image& a, const Image& b, double tolerance) {
  if (a.width() != b.width() || a.height() != b.height()) throw std::invalid_argument("compareImages(): sizes differ");
  ImageDiff d;
  std::size_t within = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < a.pixelCount(); ++i) {
    double worst = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double e = std::abs(double(a.pixels()[i][c]) - double(b.pixels()[i][c]));
      sum += e;
      worst = std::max(worst, e);
    }
    d.maxAbs = std::max(d.maxAbs, worst);
    if (worst <= tolerance) ++within;
  }
  const double n = double(std::max<std::size_t>(a.pixelCount(), 1));
  d.meanAbs = sum / (3.0 * n);
  d.fractionWithin = double(within) / n;
  return d;
}

double intersectionOverUnion(const std::vector<bool>& a, const std::vector<bool>& b, const std::vector<bool>& domain) {
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!domain[i]) continue;
    both += a[i] && b[i] ? 1 : 0;
    either += a[i] || b[i] ? 1 : 0;
  }
  return either == 0 ? 1.0 : double(both) / double(either);
}

TempDir::TempDir() {
  std::random_device rd;
  m_path = std::filesystem::temp_directory_path() / ("shadelab-test-" + std::to_string(rd()) + std::to_string(rd()));
  std::filesystem::create_directories(m_path);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(m_path, ec);
}

SmallTmpfs::SmallTmpfs(std::size_t bytes) {
  const std::string options = "size=" + std::to_string(bytes);
  m_mounted = ::mount("tmpfs", m_dir.path().c_str(), "tmpfs", MS_NOSUID | MS_NODEV, options.c_str()) == 0;
}

SmallTmpfs::~SmallTmpfs() {
  if (m_mounted) ::umount2(m_dir.path().c_str(), MNT_DETACH);
}

CommandResult runShadelab(const std::string& args) {
  return runShell(std::string("'") + SHADELAB_BINARY_PATH + "' " + args);
}

CommandResult runShell(const std::string& commandLine) {
  const std::string cmd = "(" + commandLine + ") 2>&1";
  CommandResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) throw std::runtime_error("runShadelab(): popen failed");
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

bool glTestsSkipped() {
  const char* v = std::getenv("SHADELAB_SKIP_GL");
  return v && std::string(v) == "1";
}

void writeTextFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("writeTextFile(): cannot write " + path.string());
}

}  // namespace shadelab::test
