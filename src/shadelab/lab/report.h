// The report of a sweep: one self-contained index.html that opens from disk (images as
// base64 PNG data URIs, plots as inline SVG, no scripts or styles fetched from anywhere),
// report.md (the findings and summary tables in Markdown, for docs), the plots as .svg files
// and an image grid as .png under figures/, and the summary printed by `shadelab compare`.
//
// The page opens with its findings, computed from the run's own numbers by the sweep kind's
// report (report_kinds.h): each finding and each claim carries its numbers as data-*
// attributes, and each summary table row its values, so a test can hold the text to the
// tables it came from.
#pragma once

#include <shadelab/core/image.h>
#include <shadelab/lab/sweep.h>

#include <glm/vec2.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace shadelab::lab {

// ---- building blocks -------------------------------------------------------------------

// RFC 4648 base64, with padding.
std::string base64Encode(const std::vector<unsigned char>& bytes);
// An 8-bit RGB PNG of display-encoded values (round(clamp(v, 0, 1) * 255)), in memory.
std::vector<unsigned char> encodePng(const Image& display);
std::string pngDataUri(const Image& display);
// "&", "<", ">", '"' escaped for HTML text and attributes.
std::string escapeHtml(const std::string& text);

struct PlotSeries {
  std::string name;
  std::vector<glm::dvec2> points;  // non-finite points (and <= 0 on log axes) are left out
};

struct Plot {
  std::string title;
  std::string xLabel;
  std::string yLabel;
  bool logX = true;
  bool logY = false;
  std::vector<PlotSeries> series;
  std::optional<double> guideY;  // a dashed horizontal line (e.g. 40 dB)
  std::string guideLabel;
};

// How series i is drawn: a colour (Tableau 10), a hollow marker shape and a dash pattern,
// cycling with coprime periods (10, 7, 3), so consecutive series differ in all three and no
// two of the first 210 share all three.
struct SeriesStyle {
  const char* color;
  int marker;        // 0..6: circle, square, triangle, diamond, inverted triangle, plus, cross
  const char* dash;  // SVG stroke-dasharray, "" for solid
};
SeriesStyle seriesStyle(std::size_t i);

// Series whose every drawn point lies within 1.5 px of a point of an earlier series at the
// same x: {later, earlier} index pairs (the legend says "overlaps <earlier>").
std::vector<std::pair<std::size_t, std::size_t>> overlappingSeries(const Plot& plot, int width = 640, int height = 380);

// An SVG line plot: axes with ticks (decades on log axes: 10, 100, 1k, ...; 1-2-5 steps on
// linear ones; a log axis spans the data only, no floor below it), one polyline with hollow
// markers per series in a <g class="series" data-name=...>, a legend on the right saying
// which series overlap, and how many points a log axis left out (<= 0). The root is
// <svg class="plot">; the legend widens the image for long names.
std::string svgPlot(const Plot& plot, int width = 640, int height = 380);

// The triangle count at which `psnrByTriangles` (x = triangles ascending, y = PSNR in dB)
// first reaches `targetDb`: interpolated linearly in log(triangles) between the levels on
// either side; the first level's count when it already reaches it; nullopt when none does.
std::optional<double> trianglesToReach(const std::vector<glm::dvec2>& psnrByTriangles, double targetDb);

// Number formats of the report: "20", "1.5k", "2M"; SSIM with as many decimals as it takes
// for 1 - SSIM to show two significant digits (at least 4, at most 8).
std::string humanCount(double n);
std::string ssimText(double ssim);

// ---- the report ------------------------------------------------------------------------

struct ReportInfo {
  std::string commandLine;  // the command that made the sweep
  std::string glRenderer;   // GL_RENDERER of the GL backend (empty when not used)
  std::string machine;      // CPU model and thread count, for the record
  std::string date;         // when the report was written
  bool complete = true;     // false: an interrupted sweep (the page says so)
};

// False for software rasterizers (llvmpipe, softpipe, SwiftShader), whose GL timer query
// times command recording only, not the rasterizer threads' work: the report then leaves GL
// timer columns out and shows wall clock and CPU time.
bool gpuTimerIsMeaningful(const std::string& glRenderer);

inline constexpr double kPsnrTarget = 40.0;  // dB: the "good enough" line of plots and tables

// Writes dir/figures (the plots as <subject>-<name>.svg, <subject>-grid.png), dir/index.html
// and dir/report.md from the finished cells; images are read from the files the sweep wrote
// into dir/images. Throws Error when one is missing.
void writeReport(const std::filesystem::path& dir, const SweepConfig& config, const std::vector<CellResult>& results,
                 const ReportInfo& info);

// The summary printed by `shadelab compare`: the findings, then each subject's summary table.
std::string summaryTable(const SweepConfig& config, const std::vector<CellResult>& results,
                         const ReportInfo& info = {});

}  // namespace shadelab::lab
