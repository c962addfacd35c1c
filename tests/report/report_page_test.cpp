// The report is a web page, so it is tested as one: `shadelab compare` writes a small report,
// Debian's headless Chromium opens index.html from disk, the page's own check (run on load)
// must find every image loaded and every plot drawn, and a screenshot must show the page.
// Also: Ctrl-C during a sweep keeps what is finished, and a rerun resumes.
#include <shadelab/core/image_io.h>
#include <shadelab/lab/sweep.h>

#include <support/test_support.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

namespace shadelab {
namespace {

namespace fs = std::filesystem;

// As the issue prescribes: no GPU, no network, no first-run UI, a fresh profile.
std::string chromium(const test::TempDir& dir) {
  return "chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
         "--disable-background-networking --disable-component-update --disable-sync --user-data-dir='" +
         (dir / "profile").string() + "'";
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(ReportPage, OpensFromDiskWithEveryImageLoadedAndEveryPlotDrawn) {
  test::TempDir dir;
  const fs::path report = dir / "report";
  const test::CommandResult run = test::runShadelab("compare -o '" + report.string() +
                                                    "' --tessellation 3 --max-triangles 2000 --size 64 --repeats 0");
  ASSERT_EQ(run.exitCode, 0) << run.output;
  EXPECT_NE(run.output.find("Findings:"), std::string::npos) << run.output;  // the summary
  EXPECT_NE(run.output.find("tris for 40 dB inside"), std::string::npos) << run.output;
  const std::string html = readText(report / "index.html");
  const std::size_t images = count(html, "<img ");
  const std::size_t plots = count(html, "<svg class=\"plot\"");
  ASSERT_GT(images, 20u);
  ASSERT_EQ(plots, 14u);  // per subject: 5 error plots, wall clock and CPU time (llvmpipe: no GL timer plot)

  // The DOM after the load event, in a 1400 px wide window: the page's self-check has filled
  // in its counts and the page's width.
  const test::CommandResult dom = test::runShell(chromium(dir) + " --window-size=1400,1000 --dump-dom 'file://" +
                                                 (report / "index.html").string() + "' 2>/dev/null");
  ASSERT_EQ(dom.exitCode, 0) << dom.output.substr(0, 2000);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      dom.output, m,
      std::regex("data-images=\"(\\d+)/(\\d+)\" data-plots=\"(\\d+)/(\\d+)\" data-series=\"([0-9,]+)\" "
                 "data-scroll-width=\"(\\d+)/(\\d+)\"")))
      << "the self-check did not run:\n"
      << dom.output.substr(0, 2000);
  EXPECT_EQ(std::stoul(m[1]), images) << "images that failed to load";
  EXPECT_EQ(std::stoul(m[2]), images);
  EXPECT_EQ(std::stoul(m[3]), plots) << "plots without a drawn series";
  EXPECT_EQ(std::stoul(m[4]), plots);
  EXPECT_EQ(std::stoul(m[7]), 1400u);
  EXPECT_LE(std::stoul(m[6]), 1400u) << "the page scrolls sideways at 1400 px";
  std::vector<std::size_t> seriesPerPlot;
  std::stringstream list(m[5].str());
  for (std::string n; std::getline(list, n, ',');) seriesPerPlot.push_back(std::stoul(n));
  ASSERT_EQ(seriesPerPlot.size(), plots);

  // The screenshot: a page with text, tables and the plots' lines in the first series colour
  // (#4e79a7).
  const fs::path shot = dir / "shot.png";
  const test::CommandResult s =
      test::runShell(chromium(dir) + " --screenshot='" + shot.string() + "' --window-size=1400,8000 'file://" +
                     (report / "index.html").string() + "'");
  ASSERT_TRUE(fs::exists(shot)) << s.output;
  const Image img = readImage(shot);
  ASSERT_EQ(img.width(), 1400);
  ASSERT_EQ(img.height(), 8000);
  std::size_t ink = 0, firstSeries = 0;
  for (const glm::vec4& p : img.pixels()) {
    if (p.x < 0.9f || p.y < 0.9f || p.z < 0.9f) ++ink;
    if (glm::length(glm::vec3(p) - glm::vec3(78.0f, 121.0f, 167.0f) / 255.0f) < 0.06f) ++firstSeries;
  }
  EXPECT_GT(double(ink) / double(img.pixelCount()), 0.05) << "a blank page";
  EXPECT_GT(firstSeries, 200u) << "no plot line drawn";

  // Every series of every plot shows pixels of its own: with #series-check the page draws
  // the plots alone, series k of the page in rgb(30 + 22 (k mod 10), 30 + 22 (k div 10 mod
  // 10), 8 (k div 100)) without antialiasing, each over the ones before it.
  const fs::path check = dir / "series.png";
  const test::CommandResult c =
      test::runShell(chromium(dir) + " --screenshot='" + check.string() + "' --window-size=1400,4000 'file://" +
                     (report / "index.html").string() + "#series-check'");
  ASSERT_TRUE(fs::exists(check)) << c.output;
  const Image plotsOnly = readImage(check);
  std::map<int, std::size_t> pixels;
  for (const glm::vec4& p : plotsOnly.pixels()) {
    const int r = int(std::lround(p.x * 255.0f)), g = int(std::lround(p.y * 255.0f)),
              b = int(std::lround(p.z * 255.0f));
    if ((r - 30) % 22 != 0 || (g - 30) % 22 != 0 || b % 8 != 0 || r < 30 || g < 30 || r > 228 || g > 228) continue;
    ++pixels[(r - 30) / 22 + 10 * ((g - 30) / 22) + 100 * (b / 8)];
  }
  std::size_t k = 0;
  for (std::size_t plot = 0; plot < seriesPerPlot.size(); ++plot)
    for (std::size_t i = 0; i < seriesPerPlot[plot]; ++i, ++k)
      EXPECT_GE(pixels[int(k)], 20u) << "plot " << plot << ", series " << i << " hidden by the others";
}

TEST(ReportPage, CtrlCKeepsFinishedCellsAndARerunResumes) {
  test::TempDir dir;
  const fs::path report = dir / "report";
  const std::string args = "compare -o '" + report.string() +
                           "' --backends cpu --tessellation 6 --max-triangles 500000 --size 64 --repeats 2";
  // Job control (set -m) so that the background job does not start with SIGINT ignored.
  test::writeTextFile(dir / "interrupt.sh",
                      "set -m\n'" + std::string(SHADELAB_BINARY_PATH) + "' " + args + " > '" +
                          (dir / "out.txt").string() + "' 2>&1 &\npid=$!\nfor i in $(seq 1 1200); do [ -s '" +
                          (report / "results.json").string() +
                          "' ] && break; sleep 0.025; done\nkill -INT $pid\nwait $pid\necho \"rc=$?\"\n");
  const test::CommandResult run = test::runShell("bash '" + (dir / "interrupt.sh").string() + "'");
  const std::string out = readText(dir / "out.txt");
  ASSERT_NE(run.output.find("rc=130"), std::string::npos) << run.output << out;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(out, m, std::regex("interrupted: (\\d+) of (\\d+) cells done, rerun to resume")))
      << out;
  const std::size_t done = std::stoul(m[1]), total = std::stoul(m[2]);
  EXPECT_GE(done, 1u);
  EXPECT_LT(done, total);
  EXPECT_EQ(lab::readResults(report).size(), done);  // everything finished was saved
  EXPECT_TRUE(fs::exists(report / "index.html"));    // with a report of it
  EXPECT_NE(readText(report / "index.html").find("interrupted"), std::string::npos);

  const test::CommandResult rerun = test::runShadelab(args);
  ASSERT_EQ(rerun.exitCode, 0) << rerun.output;
  EXPECT_NE(rerun.output.find(std::to_string(total) + " cells, " + std::to_string(done) + " finished before"),
            std::string::npos)
      << rerun.output;
  EXPECT_EQ(lab::readResults(report).size(), total);
  EXPECT_EQ(readText(report / "index.html").find("was interrupted"), std::string::npos);
}

}  // namespace
}  // namespace shadelab
