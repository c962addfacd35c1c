// Inside the lab: what a sweep kind's report says, as data the page writer (report.cpp)
// turns into HTML and Markdown. Each kind computes its findings and claims from the run's
// numbers (report_shading.cpp, report_sweeps.cpp); nothing in them is written in advance.
#pragma once

#include <shadelab/lab/report.h>

#include <algorithm>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace shadelab::lab {

using Attributes = std::vector<std::pair<std::string, std::string>>;  // data-* attributes, names without "data-"

// One sentence with its numbers; `data` repeats them for a test to check against the tables.
struct Finding {
  std::string text;
  Attributes data;
};

// A claim of the thesis (or of the field) and what this run says: "confirmed", "not
// confirmed", "partly" or "not measured", with the numbers behind it.
struct Claim {
  std::string claim;
  std::string verdict;
  std::string evidence;
  Attributes data;
};

struct TableRow {
  std::vector<std::string> cells;
  Attributes data;
};

struct Table {
  std::string name;  // data-table, and the key a test looks for
  std::string caption;
  std::vector<std::string> header;
  std::vector<TableRow> rows;
};

struct NamedPlot {
  std::string name;  // file name part: figures/<subject>-<name>.svg
  Plot plot;
};

// Rows of renders above their heat maps; the first column is the reference, or, where each
// column has its own (`columnReferences`), the first row.
struct ImageGrid {
  std::string caption;
  std::string reference;  // image path relative to the report folder
  std::string referenceLabel = "exact";
  std::vector<std::string> columnReferences;
  std::vector<std::string> columns;
  std::vector<std::string> rowLabels;
  std::vector<std::vector<const CellResult*>> cells;  // [row][column], null where missing
};

struct SubjectReport {
  std::string subject;
  std::vector<std::string> notes;
  std::vector<Table> tables;  // the first is the summary printed by `shadelab compare`
  std::vector<NamedPlot> plots;
  std::vector<ImageGrid> grids;
};

struct ReportContent {
  std::string title;
  std::vector<std::string> method;  // paragraphs
  std::vector<Finding> findings;
  std::vector<Claim> claims;
  std::vector<SubjectReport> subjects;
};

ReportContent reportContent(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info);
ReportContent shadingReport(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info);
ReportContent shadowReport(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info);
ReportContent lightReport(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info);
ReportContent normalReport(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info);
ReportContent environmentReport(const SweepConfig& config, const std::vector<CellResult>& results,
                                const ReportInfo& info);

// ---- shared by the kinds' reports ------------------------------------------------------

// printf into a string.
std::string fmt(const char* format, double v);
std::string dbText(double v);       // "38.2", "inf"
std::string percentText(double v);  // 0.123 -> "12.3%"
std::string msText(double v);       // "0.62", "12.1", "144"
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One algorithm's cells on one backend, sorted by x.
struct Line {
  std::string subject;
  std::string label;  // algorithmLabel
  render::BackendKind backend = render::BackendKind::Cpu;
  std::vector<const CellResult*> cells;
  const CellResult& first() const { return *cells.front(); }
};

// The cells grouped by subject, label (as `labelOf` gives it) and backend, each line sorted
// by `xOf`, in the order their first cells come.
template <typename LabelOf, typename XOf>
std::vector<Line> linesOf(const std::vector<CellResult>& results, LabelOf labelOf, XOf xOf);

std::vector<std::string> subjectsOf(const std::vector<CellResult>& results);
// The backend whose renders stand for the error metrics of `subject` (both backends render
// the same pipeline): the first of the sweep's backends with results for it.
render::BackendKind errorBackend(const SweepConfig& config, const std::vector<CellResult>& results,
                                 const std::string& subject);

std::vector<glm::dvec2> curve(const Line& line, double (*x)(const CellResult&), double (*y)(const CellResult&));
double trianglesOf(const CellResult& c);
double psnrAll(const CellResult& c);
double psnrInterior(const CellResult& c);
double psnrSilhouette(const CellResult& c);
double flipInterior(const CellResult& c);
double wallTime(const CellResult& c);
double cpuTime(const CellResult& c);
double gpuTime(const CellResult& c);
// The share of the squared error over the covered pixels that lies in the silhouette band.
double silhouetteShare(const CellResult& c);

// The time plots of a sweep (wall clock, CPU time; GL timer where meaningful) over `x`.
std::vector<NamedPlot> timePlots(const std::string& subject, const std::vector<Line>& lines, const ReportInfo& info,
                                 const std::string& xLabel, bool logX, double (*x)(const CellResult&));

// Least-squares slope and intercept of y over x.
std::pair<double, double> fitLine(const std::vector<glm::dvec2>& points);

// The template's definition, where linesOf is used.
template <typename LabelOf, typename XOf>
std::vector<Line> linesOf(const std::vector<CellResult>& results, LabelOf labelOf, XOf xOf) {
  std::vector<Line> lines;
  for (const CellResult& r : results) {
    const std::string label = labelOf(r);
    auto it = std::find_if(lines.begin(), lines.end(), [&](const Line& l) {
      return l.subject == r.cell.subject && l.label == label && l.backend == r.cell.backend;
    });
    if (it == lines.end()) {
      lines.push_back({r.cell.subject, label, r.cell.backend, {}});
      it = lines.end() - 1;
    }
    it->cells.push_back(&r);
  }
  for (Line& l : lines)
    std::stable_sort(l.cells.begin(), l.cells.end(),
                     [&](const CellResult* a, const CellResult* b) { return xOf(*a) < xOf(*b); });
  return lines;
}

}  // namespace shadelab::lab
