#include <shadelab/lab/report.h>

#include <shadelab/core/image_io.h>

#include <support/test_support.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>

namespace shadelab::lab {
namespace {

namespace fs = std::filesystem;

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Report, Base64MatchesRfc4648TestVectors) {
  const auto enc = [](const std::string& s) { return base64Encode(std::vector<unsigned char>(s.begin(), s.end())); };
  // RFC 4648, section 10.
  EXPECT_EQ(enc(""), "");
  EXPECT_EQ(enc("f"), "Zg==");
  EXPECT_EQ(enc("fo"), "Zm8=");
  EXPECT_EQ(enc("foo"), "Zm9v");
  EXPECT_EQ(enc("foob"), "Zm9vYg==");
  EXPECT_EQ(enc("fooba"), "Zm9vYmE=");
  EXPECT_EQ(enc("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64Encode({0xff, 0xfe, 0x00}), "//4A");
}

TEST(Report, PngInMemoryDecodesToTheSamePixels) {
  test::TempDir dir;
  Image img(5, 3, glm::vec4(0.0f));
  img.at(1, 2) = glm::vec4(1.0f, 0.5f, 0.25f, 1.0f);
  img.at(4, 0) = glm::vec4(2.0f, -1.0f, 0.0f, 1.0f);  // clamped
  const std::vector<unsigned char> png = encodePng(img);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[2], 'N');
  std::ofstream(dir / "a.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  const Image back = readImage(dir / "a.png");
  ASSERT_EQ(back.width(), 5);
  EXPECT_NEAR(back.at(1, 2).x, 1.0f, 1e-6f);
  EXPECT_NEAR(back.at(1, 2).y, 128.0f / 255.0f, 1e-6f);  // round(0.5 * 255)
  EXPECT_NEAR(back.at(1, 2).z, 64.0f / 255.0f, 1e-6f);
  EXPECT_EQ(back.at(4, 0).x, 1.0f);
  EXPECT_EQ(back.at(4, 0).y, 0.0f);
  EXPECT_EQ(pngDataUri(img).rfind("data:image/png;base64,iVBORw0KGgo", 0), 0u);  // the PNG signature in base64
}

TEST(Report, TrianglesToReachInterpolatesInLogTriangles) {
  const std::vector<glm::dvec2> c{{100.0, 30.0}, {1000.0, 50.0}, {10000.0, 60.0}};
  EXPECT_NEAR(*trianglesToReach(c, 40.0), std::pow(10.0, 2.5), 1e-6);  // halfway in dB and in log
  EXPECT_EQ(*trianglesToReach(c, 20.0), 100.0);                        // already there
  EXPECT_NEAR(*trianglesToReach(c, 60.0), 10000.0, 1e-6);
  EXPECT_FALSE(trianglesToReach(c, 61.0).has_value());
  const std::vector<glm::dvec2> exact{{12.0, 30.0}, {48.0, INFINITY}};
  EXPECT_EQ(*trianglesToReach(exact, 40.0), 48.0);
}

TEST(Report, SvgPlotHasAxesTicksSeriesAndLegend) {
  Plot p;
  p.title = "t <&>";
  p.xLabel = "triangles";
  p.yLabel = "PSNR (dB)";
  p.series = {{"flat", {{20, 18}, {2000, 37}, {2e6, 60}}}, {"phong", {{20, 19}, {2000, INFINITY}, {2e6, 80}}}};
  p.guideY = 40.0;
  p.guideLabel = "40 dB";
  const std::string svg = svgPlot(p);
  EXPECT_EQ(svg.rfind("<svg class=\"plot\"", 0), 0u);
  EXPECT_EQ(count(svg, "<g class=\"series\""), 2u);
  EXPECT_EQ(count(svg, "<g class=\"legend\""), 2u);
  EXPECT_EQ(count(svg, "<polyline"), 2u);
  // Series 0 marks its 3 points with circles, series 1 its 2 finite ones with squares; the
  // legend shows each marker once more.
  EXPECT_EQ(count(svg, "<circle"), 3u + 1u);
  EXPECT_EQ(count(svg, "<rect x="), 1u + 2u + 1u);  // the frame, the markers, the legend's
  EXPECT_NE(svg.find("t &lt;&amp;&gt;"), std::string::npos);
  for (const char* tick : {">100<", ">1k<", ">10k<", ">100k<", ">1M<"})
    EXPECT_NE(svg.find(tick), std::string::npos) << tick;
  EXPECT_NE(svg.find("stroke-dasharray=\"5 4\""), std::string::npos);  // the 40 dB guide
  EXPECT_NE(svg.find(">flat<"), std::string::npos);                    // legend
  EXPECT_EQ(svg.find("overlaps"), std::string::npos);
}

TEST(Report, SeriesDifferInColourMarkerAndDash) {
  for (std::size_t i = 0; i < 210; ++i)
    for (std::size_t j = i + 1; j < 210; ++j) {
      const SeriesStyle a = seriesStyle(i), b = seriesStyle(j);
      EXPECT_FALSE(std::string(a.color) == b.color && a.marker == b.marker && std::string(a.dash) == b.dash)
          << i << " " << j;
      if (j == i + 1) {  // neighbours differ in all three
        EXPECT_NE(std::string(a.color), b.color);
        EXPECT_NE(a.marker, b.marker);
        EXPECT_NE(std::string(a.dash), b.dash);
      }
    }
}

TEST(Report, OverlappingSeriesAreNamedInTheLegend) {
  Plot p;
  p.series = {{"phong phong", {{24, 20}, {528, 30}, {2000, 40}}},
              {"phong blinn-phong", {{24, 20.01}, {528, 30.02}, {2000, 40.0}}},  // within a pixel everywhere
              {"gouraud", {{24, 20}, {528, 25}, {2000, 40}}}};                   // apart at 528
  const auto overlaps = overlappingSeries(p);
  ASSERT_EQ(overlaps.size(), 1u);
  EXPECT_EQ(overlaps[0], std::make_pair(std::size_t(1), std::size_t(0)));
  EXPECT_NE(svgPlot(p).find(">phong blinn-phong (overlaps phong phong)<"), std::string::npos);
}

TEST(Report, LogAxesLeaveNonPositiveValuesOutAndSaySo) {
  Plot p;
  p.xLabel = "triangles";
  p.logY = true;
  p.series = {{"gl timer", {{24, 0.0}, {528, 0.0}, {2000, 0.5}, {1e5, 20.0}}}};
  const std::string svg = svgPlot(p);
  EXPECT_NE(svg.find("triangles (2 points &lt;= 0 not on the log axis)"), std::string::npos) << svg;
  // The axis spans the data, 0.5 to 20: ticks 1 and 10, nothing down at 1e-4.
  EXPECT_NE(svg.find(">1<"), std::string::npos);
  EXPECT_NE(svg.find(">10<"), std::string::npos);
  EXPECT_EQ(svg.find(">0.0001<"), std::string::npos);
  EXPECT_EQ(svg.find(">0.001<"), std::string::npos);
}

TEST(Report, SsimShowsTheDigitsThatTellValuesApart) {
  EXPECT_EQ(ssimText(0.81), "0.8100");
  EXPECT_EQ(ssimText(0.99612), "0.9961");       // 1 - s = 0.0039: two digits of it
  EXPECT_EQ(ssimText(0.9999911), "0.9999911");  // 8.9e-6
  EXPECT_NE(ssimText(0.99998), ssimText(0.99999));
  EXPECT_EQ(ssimText(1.0), "1.00000000");
  EXPECT_EQ(gpuTimerIsMeaningful("llvmpipe (LLVM 15.0.6, 256 bits)"), false);
  EXPECT_EQ(gpuTimerIsMeaningful("NVIDIA GeForce RTX 4090/PCIe/SSE2"), true);
}

SweepConfig ciSweep() {
  SweepConfig c;
  c.subjects = defaultSubjects();
  c.models = {shading::MODEL_BLINN_PHONG};
  c.backends = {render::BackendKind::Cpu};
  c.tessellationLevels = 4;
  c.maxTriangles = 5000;
  c.size = 64;
  c.timingRepeats = 0;
  c.threads = 2;
  return c;
}

TEST(Report, ReportIsSelfContained) {
  test::TempDir dir;
  SweepConfig c = ciSweep();
  c.tessellationLevels = 3;
  c.maxTriangles = 2000;
  c.size = 48;
  const SweepOutcome out = runSweep(c, dir.path());
  ReportInfo info;
  info.commandLine = "shadelab compare -o x";
  writeReport(dir.path(), c, out.results, info);
  const std::string html = readText(dir / "index.html");
  // Per subject: the reference + heat-map scale, then a render and a heat map per cell (3
  // shadings x 3 levels).
  EXPECT_EQ(count(html, "<img "), 2u * (2u + 2u * 9u));
  EXPECT_EQ(count(html, "src=\"data:image/png;base64,"), count(html, "<img "));
  EXPECT_EQ(count(html, "src=\"images/"), 0u);  // nothing to fetch
  EXPECT_EQ(count(html, "http://"), count(html, "xmlns=\"http://www.w3.org/2000/svg\""));
  EXPECT_EQ(count(html, "https://"), 0u);
  // Per subject 5 error plots and wall and CPU time; no GL timer plot.
  EXPECT_EQ(count(html, "<svg class=\"plot\""), 2u * 7u);
  EXPECT_NE(html.find("id=\"selfcheck\""), std::string::npos);
  for (const char* f : {"sphere-psnr.svg", "sphere-psnr-interior.svg", "sphere-psnr-silhouette.svg",
                        "sphere-highlight.svg", "sphere-flip-interior.svg", "sphere-time-wall.svg",
                        "sphere-time-cpu.svg", "sphere-grid.png", "cube-psnr-interior.svg", "cube-grid.png"})
    EXPECT_TRUE(fs::exists(dir.path() / "figures" / f)) << f;
  EXPECT_FALSE(fs::exists(dir.path() / "figures" / "sphere-time-gpu.svg"));
  const Image grid = readImage(dir.path() / "figures" / "sphere-grid.png");
  EXPECT_GT(grid.width(), 4 * 48);  // label column + exact + 3 levels
  const std::string md = readText(dir / "report.md");
  EXPECT_NE(md.find("### Findings"), std::string::npos);
  EXPECT_NE(md.find("| claim | verdict | the numbers |"), std::string::npos);
  const std::string table = summaryTable(c, out.results);
  EXPECT_NE(table.find("Findings:"), std::string::npos);
  EXPECT_NE(table.find("cube: per algorithm"), std::string::npos);
  EXPECT_EQ(count(table, "\n  phong "), 2u);  // one Phong row per subject
}

// ---- the report's findings against its own tables -------------------------------------

// The data-* attributes of every element matching `open` (e.g. "<li class=\"finding\"").
std::vector<std::map<std::string, std::string>> elements(const std::string& html, const std::string& open) {
  std::vector<std::map<std::string, std::string>> out;
  const std::regex attribute("data-([a-z0-9-]+)=\"([^\"]*)\"");
  for (std::size_t p = html.find(open); p != std::string::npos; p = html.find(open, p + 1)) {
    const std::string tag = html.substr(p, html.find('>', p) - p);
    std::map<std::string, std::string> a;
    for (auto it = std::sregex_iterator(tag.begin(), tag.end(), attribute); it != std::sregex_iterator(); ++it)
      a[(*it)[1]] = (*it)[2];
    out.push_back(a);
  }
  return out;
}

// The rows of the table called `name` within the section of `subject`.
std::vector<std::map<std::string, std::string>> rows(const std::string& html, const std::string& subject,
                                                     const std::string& name) {
  const std::size_t begin = html.find("<h2 id=\"subject-" + subject + "\">");
  EXPECT_NE(begin, std::string::npos) << subject;
  const std::size_t end = html.find("<h2 id=\"subject-", begin + 1);
  const std::string section = html.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
  const std::size_t t = section.find("data-table=\"" + name + "\"");
  EXPECT_NE(t, std::string::npos) << name;
  const std::string table = section.substr(t, section.find("</table>", t) - t);
  return elements(table, "<tr data-");
}

// results.csv as maps from column names to values.
std::vector<std::map<std::string, std::string>> csvRows(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> out;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    for (std::string c; std::getline(s, c, ',');) cells.push_back(c);
    if (header.empty()) {
      header = cells;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    out.push_back(row);
  }
  return out;
}

// The CI sweep's report opens with findings that its tables and its CSV bear out.
TEST(Report, FindingsAreConsistentWithTheReportsOwnTables) {
  test::TempDir dir;
  SweepConfig c = ciSweep();
  c.models = {shading::MODEL_PHONG, shading::MODEL_BLINN_PHONG};
  const SweepOutcome out = runSweep(c, dir.path());
  writeReport(dir.path(), c, out.results, ReportInfo{});
  const std::string html = readText(dir / "index.html");
  // The findings come first.
  ASSERT_NE(html.find("<h2>Findings</h2>"), std::string::npos);
  EXPECT_LT(html.find("<h2>Findings</h2>"), html.find("<h2>Method</h2>"));
  EXPECT_LT(html.find("<h2>Findings</h2>"), html.find("<table class=\"data\""));
  const auto findings = elements(html, "<li class=\"finding\"");
  std::map<std::string, int> kinds;
  for (const auto& f : findings) ++kinds[f.at("finding")];
  EXPECT_EQ(kinds["cheapest"], 2 * 2);      // 2 subjects x (inside, whole image) on one backend
  EXPECT_EQ(kinds["crossover"], 2);         // per subject and backend
  EXPECT_EQ(kinds["error-origin"], 2 * 2);  // the thesis's level and the finest, per subject
  EXPECT_EQ(kinds["convergence"], 2);

  for (const auto& f : findings) {
    const std::string subject = f.at("subject");
    if (f.at("finding") == "cheapest") {
      // The named algorithm is the one whose first level at 40 dB costs the least CPU time.
      std::string best;
      double bestMs = INFINITY;
      for (const auto& r : rows(html, subject, "cheapest")) {
        if (r.at("backend") != f.at("backend") || r.at("quality") != f.at("quality") || r.at("triangles") == "never")
          continue;
        if (std::stod(r.at("cpu-ms")) < bestMs) bestMs = std::stod(r.at("cpu-ms")), best = r.at("algorithm");
      }
      EXPECT_EQ(f.at("algorithm"), best.empty() ? "none" : best) << subject;
      if (!best.empty()) {
        EXPECT_DOUBLE_EQ(std::stod(f.at("cpu-ms")), bestMs);
      }
    } else if (f.at("finding") == "crossover") {
      std::vector<std::pair<double, double>> ratios;
      for (const auto& r : rows(html, subject, "cost-ratio"))
        if (r.at("backend") == f.at("backend"))
          ratios.emplace_back(std::stod(r.at("triangles")), std::stod(r.at("ratio")));
      ASSERT_FALSE(ratios.empty());
      EXPECT_NEAR(std::stod(f.at("ratio-first")), ratios.front().second, 1e-5 * ratios.front().second);
      EXPECT_NEAR(std::stod(f.at("ratio-last")), ratios.back().second, 1e-5 * ratios.back().second);
      const std::string x = f.at("crossover");
      if (x == "none") {
        EXPECT_GT(ratios.back().second, 1.0);
      } else {
        const double at = std::stod(x);
        for (const auto& [t, ratio] : ratios)
          if (t > at) {
            EXPECT_LE(ratio, 1.0) << t;  // cheaper from the crossover on
          }
        if (at > 0.0) {
          EXPECT_TRUE(
              std::any_of(ratios.begin(), ratios.end(), [&](auto q) { return q.first < at && q.second > 1.0; }));
        }
      }
    } else if (f.at("finding") == "error-origin") {
      // Each share quoted is the error-origin table's at that level.
      std::stringstream shares(f.at("shares"));
      for (std::string item; std::getline(shares, item, ';');) {
        const std::string algorithm = item.substr(0, item.find('='));
        const double share = std::stod(item.substr(item.find('=') + 1));
        bool found = false;
        for (const auto& r : rows(html, subject, "error-origin"))
          if (r.at("algorithm") == algorithm) {
            found = true;
            EXPECT_DOUBLE_EQ(std::stod(r.at("share-" + f.at("triangles"))), share) << algorithm;
          }
        EXPECT_TRUE(found) << algorithm;
      }
    }
  }

  // The claims' verdicts against the CSV, recomputed here: Phong's highlight is right at
  // every level when its peak is within 2% and 1.5 px everywhere.
  const auto claims = elements(html, "<tr class=\"claim\"");
  ASSERT_EQ(claims.size(), 6u);
  bool right = true, facets = true;
  std::map<std::string, double> flatPsnr, smoothPsnr;  // subject/triangles -> interior PSNR
  for (const auto& r : csvRows(dir / "results.csv")) {
    const std::string at = r.at("subject") + "/" + r.at("triangles") + "/" + r.at("model");
    if (r.at("shading") == "phong")
      right = right && std::abs(std::stod(r.at("interior_peak_error"))) <= 0.02 &&
              std::stod(r.at("interior_peak_shift")) <= 1.5;
    if (r.at("shading") == "flat") flatPsnr[at] = std::stod(r.at("interior_psnr"));
    else smoothPsnr[at] = std::min(smoothPsnr.count(at) ? smoothPsnr[at] : INFINITY, std::stod(r.at("interior_psnr")));
  }
  for (const auto& [at, psnr] : flatPsnr) facets = facets && psnr < smoothPsnr.at(at);
  for (const auto& claim : claims) {
    if (claim.at("claim") == "phong-highlight") {
      EXPECT_EQ(claim.at("verdict"), right ? "confirmed" : "partly");
    }
    if (claim.at("claim") == "facets") {
      EXPECT_EQ(claim.at("verdict"), facets ? "confirmed" : "partly");
    }
    if (claim.at("claim") == "screen") {
      EXPECT_EQ(claim.at("verdict"), "not measured");
    }
  }
  // The summary row's 40 dB counts are the CSV's, interpolated here.
  for (const std::string subject : {"sphere", "cube"})
    for (const auto& r : rows(html, subject, "summary")) {
      std::vector<glm::dvec2> curve;
      for (const auto& cell : csvRows(dir / "results.csv"))
        if (cell.at("subject") == subject && r.at("algorithm") == cell.at("shading") + " " + cell.at("model"))
          curve.emplace_back(std::stod(cell.at("triangles")), std::stod(cell.at("interior_psnr")));
      ASSERT_FALSE(curve.empty()) << r.at("algorithm");
      std::optional<double> reach;
      for (std::size_t i = 0; i < curve.size() && !reach; ++i)
        if (curve[i].y >= 40.0)
          reach = i == 0 || !std::isfinite(curve[i].y)
                      ? curve[i].x
                      : std::exp(std::log(curve[i - 1].x) + (40.0 - curve[i - 1].y) / (curve[i].y - curve[i - 1].y) *
                                                                (std::log(curve[i].x) - std::log(curve[i - 1].x)));
      if (!reach) {
        EXPECT_EQ(r.at("reach-interior"), "never");
      } else {
        EXPECT_NEAR(std::stod(r.at("reach-interior")), *reach, 1e-4 * *reach) << subject << " " << r.at("algorithm");
      }
    }
}

}  // namespace
}  // namespace shadelab::lab
