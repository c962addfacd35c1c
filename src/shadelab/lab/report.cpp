#include <shadelab/lab/report.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/core/text.h>
#include <shadelab/lab/report_content.h>

#include <stb/stb_image_write.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

namespace shadelab::lab {

namespace fs = std::filesystem;

// ---- building blocks -------------------------------------------------------------------

std::string base64Encode(const std::vector<unsigned char>& bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t b0 = bytes[i];
    const std::uint32_t b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0u;
    const std::uint32_t b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0u;
    const std::uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

std::vector<unsigned char> encodePng(const Image& display) {
  SHADELAB_ASSERT(!display.empty(), "lab::encodePng(): empty image");
  std::vector<unsigned char> rgb(display.pixelCount() * 3);
  for (std::size_t i = 0; i < display.pixelCount(); ++i)
    for (int c = 0; c < 3; ++c)
      rgb[i * 3 + std::size_t(c)] =
          static_cast<unsigned char>(std::lround(std::clamp(display.pixels()[i][c], 0.0f, 1.0f) * 255.0f));
  std::vector<unsigned char> png;
  const auto append = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<unsigned char>*>(context);
    const auto* p = static_cast<const unsigned char*>(data);
    out->insert(out->end(), p, p + size);
  };
  if (!stbi_write_png_to_func(append, &png, display.width(), display.height(), 3, rgb.data(), display.width() * 3))
    throw Error("cannot encode a PNG image", ErrorKind::Internal);
  return png;
}

std::string pngDataUri(const Image& display) { return "data:image/png;base64," + base64Encode(encodePng(display)); }

std::string escapeHtml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string humanCount(double n) {
  if (n >= 1e6) return fmt(n >= 1e7 ? "%.0fM" : "%.3gM", n / 1e6);
  if (n >= 1e3) return fmt(n >= 1e4 ? "%.0fk" : "%.3gk", n / 1e3);
  return fmt("%.3g", n);
}

std::string ssimText(double s) {
  if (!std::isfinite(s)) return "n/a";
  const double gap = 1.0 - s;
  // Below 5e-9 (and for a float map's 1 + rounding) 8 decimals say "1 to every digit shown".
  const int decimals = gap > 5e-9 ? std::clamp(int(std::ceil(-std::log10(gap))) + 1, 4, 8) : 8;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, s);
  return buf;
}

std::string dbText(double v) { return std::isnan(v) ? "n/a" : std::isfinite(v) ? fmt("%.1f", v) : "inf"; }
std::string percentText(double v) {
  if (!std::isfinite(v)) return "n/a";
  return fmt(std::abs(v) >= 0.1 || v == 0.0 ? "%.1f%%" : "%.2f%%", 100.0 * v);
}
std::string msText(double v) {
  if (!std::isfinite(v)) return "n/a";
  return fmt(v >= 100.0 ? "%.0f" : v >= 10.0 ? "%.1f" : v >= 0.1 ? "%.2f" : "%.3f", v);
}

bool gpuTimerIsMeaningful(const std::string& glRenderer) {
  for (const char* software : {"llvmpipe", "softpipe", "SwiftShader", "swrast"})
    if (glRenderer.find(software) != std::string::npos) return false;
  return !glRenderer.empty();
}

namespace {

// Tableau 10 (Tableau Software's default categorical palette).
constexpr const char* kColors[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                   "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
constexpr const char* kDashes[] = {"", "7 3", "2 3"};
constexpr int kMarkers = 7;

// 1-2-5 steps giving about `count` intervals over `span`.
double niceStep(double span, int count) {
  const double raw = span / double(count);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / p;
  return (f < 1.5 ? 1.0 : f < 3.5 ? 2.0 : f < 7.5 ? 5.0 : 10.0) * p;
}

struct Axis {
  bool log = false;
  double lo = 0.0, hi = 1.0;  // in axis units (log10 for log axes)
  double map(double v) const { return log ? std::log10(v) : v; }
  // Ticks in data units with their labels.
  std::vector<std::pair<double, std::string>> ticks(bool counts) const {
    std::vector<std::pair<double, std::string>> t;
    if (log) {
      for (int k = int(std::floor(lo)); k <= int(std::ceil(hi)); ++k)
        for (double m : {1.0, 2.0, 5.0}) {
          const double v = m * std::pow(10.0, double(k));
          const double a = std::log10(v);
          if (a < lo - 1e-9 || a > hi + 1e-9) continue;
          if (m != 1.0 && hi - lo > 2.0) continue;  // decades only on wide axes
          t.emplace_back(v, counts ? humanCount(v) : fmt("%g", v));
        }
    } else {
      const double step = niceStep(hi - lo, 5);
      for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step)
        t.emplace_back(v, fmt("%g", std::abs(v) < step * 1e-6 ? 0.0 : v));
    }
    return t;
  }
};

bool usable(const glm::dvec2& p, const Plot& plot) {
  return std::isfinite(p.x) && std::isfinite(p.y) && (!plot.logX || p.x > 0.0) && (!plot.logY || p.y > 0.0);
}

// The plot's frame: data ranges mapped to the drawing area.
struct Frame {
  double left = 62, top = 34, bottom = 48, pw = 0, ph = 0;
  Axis ax, ay;
  bool any = false;
  double px(double v) const { return left + (ax.map(v) - ax.lo) / (ax.hi - ax.lo) * pw; }
  double py(double v) const { return top + ph - (ay.map(v) - ay.lo) / (ay.hi - ay.lo) * ph; }
};

Frame frameOf(const Plot& plot, double plotWidth, double height) {
  Frame f;
  f.pw = plotWidth;
  f.ph = height - f.top - f.bottom;
  f.ax.log = plot.logX;
  f.ay.log = plot.logY;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  for (const PlotSeries& s : plot.series)
    for (const glm::dvec2& p : s.points) {
      if (!usable(p, plot)) continue;
      const double x = f.ax.map(p.x), y = f.ay.map(p.y);
      if (!f.any) {
        x0 = x1 = x;
        y0 = y1 = y;
        f.any = true;
      }
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  if (plot.guideY && (!plot.logY || *plot.guideY > 0.0) && f.any) {
    y0 = std::min(y0, f.ay.map(*plot.guideY));
    y1 = std::max(y1, f.ay.map(*plot.guideY));
  }
  if (!f.any) x0 = y0 = 0.0, x1 = y1 = 1.0;
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  const double padX = 0.04 * (x1 - x0), padY = 0.06 * (y1 - y0);
  f.ax.lo = x0 - padX;
  f.ax.hi = x1 + padX;
  f.ay.lo = y0 - padY;
  f.ay.hi = y1 + padY;
  return f;
}

constexpr double kPlotAreaWidth = 450.0;

// A hollow marker of shape `m` centred at (x, y).
std::string marker(int m, double x, double y, const char* color) {
  const double r = 4.2;
  const std::string stroke = std::string("\" fill=\"none\" stroke=\"") + color + "\" stroke-width=\"1.6\"/>\n";
  const auto pt = [](double a, double b) { return fmt("%.1f", a) + "," + fmt("%.1f", b) + " "; };
  switch (m) {
    case 0: return "<circle cx=\"" + fmt("%.1f", x) + "\" cy=\"" + fmt("%.1f", y) + "\" r=\"" + fmt("%.1f", r) + stroke;
    case 1:
      return "<rect x=\"" + fmt("%.1f", x - r) + "\" y=\"" + fmt("%.1f", y - r) + "\" width=\"" + fmt("%.1f", 2 * r) +
             "\" height=\"" + fmt("%.1f", 2 * r) + stroke;
    case 2:
      return "<polygon points=\"" + pt(x, y - 1.2 * r) + pt(x + 1.1 * r, y + 0.8 * r) + pt(x - 1.1 * r, y + 0.8 * r) +
             stroke;
    case 3:
      return "<polygon points=\"" + pt(x, y - 1.3 * r) + pt(x + 1.3 * r, y) + pt(x, y + 1.3 * r) + pt(x - 1.3 * r, y) +
             stroke;
    case 4:
      return "<polygon points=\"" + pt(x, y + 1.2 * r) + pt(x + 1.1 * r, y - 0.8 * r) + pt(x - 1.1 * r, y - 0.8 * r) +
             stroke;
    case 5:
      return "<path d=\"M" + pt(x - 1.3 * r, y) + "L" + pt(x + 1.3 * r, y) + "M" + pt(x, y - 1.3 * r) + "L" +
             pt(x, y + 1.3 * r) + stroke;
    default:
      return "<path d=\"M" + pt(x - r, y - r) + "L" + pt(x + r, y + r) + "M" + pt(x - r, y + r) + "L" +
             pt(x + r, y - r) + stroke;
  }
}

}  // namespace

SeriesStyle seriesStyle(std::size_t i) { return {kColors[i % 10], int(i % kMarkers), kDashes[i % 3]}; }

std::vector<std::pair<std::size_t, std::size_t>> overlappingSeries(const Plot& plot, int, int height) {
  const Frame f = frameOf(plot, kPlotAreaWidth, double(height));
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t j = 1; j < plot.series.size(); ++j)
    for (std::size_t i = 0; i < j; ++i) {
      bool all = true;
      std::size_t drawn = 0;
      for (const glm::dvec2& p : plot.series[j].points) {
        if (!usable(p, plot)) continue;
        ++drawn;
        bool near = false;
        for (const glm::dvec2& q : plot.series[i].points)
          if (usable(q, plot) && std::abs(f.px(p.x) - f.px(q.x)) < 1.5 && std::abs(f.py(p.y) - f.py(q.y)) < 1.5)
            near = true;
        all = all && near;
      }
      if (drawn > 0 && all) {
        out.emplace_back(j, i);
        break;
      }
    }
  return out;
}

std::string svgPlot(const Plot& plot, int width, int height) {
  const std::vector<std::pair<std::size_t, std::size_t>> overlaps = overlappingSeries(plot, width, height);
  std::vector<std::string> legend;
  std::size_t longest = 0, leftOut = 0;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    std::string name = plot.series[i].name;
    for (const auto& [later, earlier] : overlaps)
      if (later == i) name += " (overlaps " + plot.series[earlier].name + ")";
    legend.push_back(name);
    longest = std::max(longest, name.size());
    for (const glm::dvec2& p : plot.series[i].points)
      leftOut += std::isfinite(p.x) && std::isfinite(p.y) && !usable(p, plot) ? 1 : 0;
  }
  // The legend's width from its longest name (about 6.6 px per character at 12 px).
  const double legendWidth = std::max(150.0, 6.6 * double(longest) + 56.0);
  const int svgWidth = std::max(width, int(62 + kPlotAreaWidth + legendWidth));
  const int svgHeight = std::max(height, int(34 + 18 * plot.series.size() + 40));
  const Frame f = frameOf(plot, kPlotAreaWidth, double(height));
  std::ostringstream o;
  o << "<svg class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << svgWidth << "\" height=\"" << svgHeight
    << "\" viewBox=\"0 0 " << svgWidth << " " << svgHeight << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  o << "<text x=\"" << f.left + f.pw / 2 << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\">"
    << escapeHtml(plot.title) << "</text>\n";
  o << "<g class=\"axes\">\n";
  for (const auto& [v, label] : f.ax.ticks(true)) {
    const double x = f.px(v);
    o << "<line x1=\"" << x << "\" y1=\"" << f.top << "\" x2=\"" << x << "\" y2=\"" << f.top + f.ph
      << "\" stroke=\"#e4e4e4\"/>\n<text x=\"" << x << "\" y=\"" << f.top + f.ph + 16 << "\" text-anchor=\"middle\">"
      << escapeHtml(label) << "</text>\n";
  }
  for (const auto& [v, label] : f.ay.ticks(false)) {
    const double y = f.py(v);
    o << "<line x1=\"" << f.left << "\" y1=\"" << y << "\" x2=\"" << f.left + f.pw << "\" y2=\"" << y
      << "\" stroke=\"#e4e4e4\"/>\n<text x=\"" << f.left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">"
      << escapeHtml(label) << "</text>\n";
  }
  o << "<rect x=\"" << f.left << "\" y=\"" << f.top << "\" width=\"" << f.pw << "\" height=\"" << f.ph
    << "\" fill=\"none\" stroke=\"#444\"/>\n";
  std::string xLabel = plot.xLabel;
  if (leftOut > 0)
    xLabel += " (" + std::to_string(leftOut) + " point" + (leftOut > 1 ? "s" : "") + " <= 0 not on the log axis)";
  o << "<text x=\"" << f.left + f.pw / 2 << "\" y=\"" << height - 10 << "\" text-anchor=\"middle\">"
    << escapeHtml(xLabel) << "</text>\n";
  o << "<text transform=\"translate(16 " << f.top + f.ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << escapeHtml(plot.yLabel) << "</text>\n";
  if (plot.guideY && f.any) {
    const double y = f.py(*plot.guideY);
    o << "<line x1=\"" << f.left << "\" y1=\"" << y << "\" x2=\"" << f.left + f.pw << "\" y2=\"" << y
      << "\" stroke=\"#888\" stroke-dasharray=\"5 4\"/>\n<text x=\"" << f.left + 4 << "\" y=\"" << y - 4
      << "\" fill=\"#666\">" << escapeHtml(plot.guideLabel) << "</text>\n";
  }
  o << "</g>\n";
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const PlotSeries& s = plot.series[i];
    const SeriesStyle st = seriesStyle(i);
    const std::string dash = *st.dash ? std::string(" stroke-dasharray=\"") + st.dash + "\"" : "";
    o << "<g class=\"series\" data-name=\"" << escapeHtml(s.name) << "\">\n<polyline fill=\"none\" stroke=\""
      << st.color << "\" stroke-width=\"1.8\"" << dash << " points=\"";
    for (const glm::dvec2& p : s.points)
      if (usable(p, plot)) o << fmt("%.1f", f.px(p.x)) << "," << fmt("%.1f", f.py(p.y)) << " ";
    o << "\"/>\n";
    for (const glm::dvec2& p : s.points)
      if (usable(p, plot)) o << marker(st.marker, f.px(p.x), f.py(p.y), st.color);
    const double lx = f.left + f.pw + 12, ly = f.top + 8 + 18.0 * double(i);
    o << "</g>\n<g class=\"legend\"><line x1=\"" << lx << "\" y1=\"" << ly << "\" x2=\"" << lx + 30 << "\" y2=\"" << ly
      << "\" stroke=\"" << st.color << "\" stroke-width=\"1.8\"" << dash << "/>\n"
      << marker(st.marker, lx + 15, ly, st.color) << "<text x=\"" << lx + 36 << "\" y=\"" << ly + 4 << "\">"
      << escapeHtml(legend[i]) << "</text></g>\n";
  }
  o << "</svg>\n";
  return o.str();
}

std::optional<double> trianglesToReach(const std::vector<glm::dvec2>& psnrByTriangles, double targetDb) {
  for (std::size_t i = 0; i < psnrByTriangles.size(); ++i) {
    const glm::dvec2 b = psnrByTriangles[i];
    if (!(b.y >= targetDb)) continue;               // NaN never reaches
    if (i == 0 || !std::isfinite(b.y)) return b.x;  // an exact match: no slope to follow
    const glm::dvec2 a = psnrByTriangles[i - 1];
    const double f = (targetDb - a.y) / (b.y - a.y);
    return std::exp(std::log(a.x) + f * (std::log(b.x) - std::log(a.x)));
  }
  return std::nullopt;
}

// ---- shared by the kinds' reports ------------------------------------------------------

std::vector<std::string> subjectsOf(const std::vector<CellResult>& results) {
  std::vector<std::string> s;
  for (const CellResult& r : results)
    if (std::find(s.begin(), s.end(), r.cell.subject) == s.end()) s.push_back(r.cell.subject);
  return s;
}

render::BackendKind errorBackend(const SweepConfig& config, const std::vector<CellResult>& results,
                                 const std::string& subject) {
  for (render::BackendKind b : config.backends)
    for (const CellResult& r : results)
      if (r.cell.subject == subject && r.cell.backend == b) return b;
  return config.backends.front();
}

std::vector<glm::dvec2> curve(const Line& l, double (*x)(const CellResult&), double (*y)(const CellResult&)) {
  std::vector<glm::dvec2> p;
  for (const CellResult* c : l.cells) p.emplace_back(x(*c), y(*c));
  return p;
}

double trianglesOf(const CellResult& c) { return double(c.cell.triangles); }
double psnrAll(const CellResult& c) { return c.metrics.all.psnr; }
double psnrInterior(const CellResult& c) { return c.metrics.interior.psnr; }
double psnrSilhouette(const CellResult& c) { return c.metrics.silhouette.psnr; }
double flipInterior(const CellResult& c) { return c.metrics.interior.flip; }
double wallTime(const CellResult& c) { return c.wallMilliseconds; }
double cpuTime(const CellResult& c) { return c.cpuMilliseconds; }
double gpuTime(const CellResult& c) { return c.milliseconds; }

double silhouetteShare(const CellResult& c) {
  const auto sse = [](const RegionMetrics& r) { return r.rmse * r.rmse * 3.0 * double(r.pixels); };
  const double band = sse(c.metrics.silhouette), inside = sse(c.metrics.interior);
  return band + inside > 0.0 ? band / (band + inside) : kNaN;
}

std::vector<NamedPlot> timePlots(const std::string& subject, const std::vector<Line>& lines, const ReportInfo& info,
                                 const std::string& xLabel, bool logX, double (*x)(const CellResult&)) {
  const auto plot = [&](const std::string& title, const std::string& yLabel, double (*y)(const CellResult&),
                        bool glOnly) {
    Plot p;
    p.title = subject + ": " + title;
    p.xLabel = xLabel;
    p.yLabel = yLabel;
    p.logX = logX;
    p.logY = true;
    for (const Line& l : lines)
      if (l.subject == subject && (!glOnly || l.backend == render::BackendKind::Gl))
        p.series.push_back({l.label + " " + std::string(render::toString(l.backend)), curve(l, x, y)});
    return p;
  };
  std::vector<NamedPlot> out{
      {"time-wall", plot("wall clock per frame", "ms per frame (wall clock)", wallTime, false)},
      {"time-cpu", plot("CPU time per frame, all threads", "ms per frame (CPU time)", cpuTime, false)}};
  if (gpuTimerIsMeaningful(info.glRenderer))
    out.push_back({"time-gpu", plot("GPU time per frame (GL timer query)", "ms per frame (GPU)", gpuTime, true)});
  return out;
}

std::pair<double, double> fitLine(const std::vector<glm::dvec2>& points) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const glm::dvec2& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    n += 1;
    sx += p.x;
    sy += p.y;
    sxx += p.x * p.x;
    sxy += p.x * p.y;
  }
  const double d = n * sxx - sx * sx;
  if (n < 2 || d == 0.0) return {kNaN, kNaN};
  const double slope = (n * sxy - sx * sy) / d;
  return {slope, (sy - slope * sx) / n};
}

ReportContent reportContent(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info) {
  switch (config.kind) {
    case SweepKind::Shadows: return shadowReport(config, results, info);
    case SweepKind::Lights: return lightReport(config, results, info);
    case SweepKind::Normals: return normalReport(config, results, info);
    case SweepKind::Environment: return environmentReport(config, results, info);
    default: return shadingReport(config, results, info);
  }
}

// ---- writing it ------------------------------------------------------------------------

namespace {

Image loadImage(const fs::path& dir, const std::string& relative) {
  const fs::path p = dir / relative;
  if (!fs::exists(p)) throw Error("report: image '" + p.string() + "' is missing; rerun the sweep to remake it");
  return readImage(p);
}

std::string fileDataUri(const fs::path& dir, const std::string& relative) {
  const fs::path p = dir / relative;
  std::ifstream in(p, std::ios::binary);
  if (!in) throw Error("report: image '" + p.string() + "' is missing; rerun the sweep to remake it");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return "data:image/png;base64," + base64Encode(bytes);
}

// Box-filter downscaling by an integer factor (thumbnails of display-encoded images).
Image shrink(const Image& img, int factor) {
  if (factor <= 1) return img;
  Image out(img.width() / factor, img.height() / factor);
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x) {
      glm::vec4 s(0.0f);
      for (int j = 0; j < factor; ++j)
        for (int i = 0; i < factor; ++i) s += img.at(x * factor + i, y * factor + j);
      out.at(x, y) = s / float(factor * factor);
    }
  return out;
}

// The heat map's colour bar.
Image heatScale(int width, int height) {
  Image bar(width, height);
  for (int x = 0; x < width; ++x)
    for (int y = 0; y < height; ++y) bar.at(x, y) = glm::vec4(heatColor(float(x) / float(width - 1)), 1.0f);
  return bar;
}

// The grid as one PNG: thumbnails at most 160 px, renders above their heat maps.
Image gridImage(const fs::path& dir, const ImageGrid& grid, const std::string& title) {
  const bool perColumn = !grid.columnReferences.empty();
  const Image ref = loadImage(dir, perColumn ? grid.columnReferences.front() : grid.reference);
  const int factor = std::max(1, (std::max(ref.width(), ref.height()) + 159) / 160);
  const int tw = ref.width() / factor, th = ref.height() / factor;
  const int scale = 2, gap = 6, caption = textHeight(scale) + 6, header = 2 * caption + 10;
  int labelW = textWidth(grid.referenceLabel, scale) + 2 * gap;
  for (const std::string& l : grid.rowLabels) labelW = std::max(labelW, textWidth(l, scale) + 2 * gap);
  // One column for the reference, or one row of references.
  const int cols = int(grid.columns.size()) + (perColumn ? 0 : 1);
  const int firstRow = perColumn ? 1 : 0, firstCol = perColumn ? 0 : 1;
  const int rowH = 2 * th + caption + 2 * gap;
  Image out(labelW + cols * (tw + gap) + gap, header + int(grid.rowLabels.size() + std::size_t(firstRow)) * rowH + gap,
            glm::vec4(0.12f, 0.12f, 0.12f, 1.0f));
  const glm::vec4 white(0.95f, 0.95f, 0.95f, 1.0f), grey(0.7f, 0.7f, 0.7f, 1.0f);
  drawText(out, gap, 6, title, scale, white);
  const int x0 = labelW;
  if (!perColumn) drawText(out, x0 + gap, 6 + caption, grid.referenceLabel, scale, grey);
  for (std::size_t c = 0; c < grid.columns.size(); ++c)
    drawText(out, x0 + gap + int(c + std::size_t(firstCol)) * (tw + gap), 6 + caption, grid.columns[c], scale, grey);
  if (perColumn) {
    drawText(out, gap, header + th / 2, grid.referenceLabel, scale, white);
    for (std::size_t c = 0; c < grid.columnReferences.size(); ++c)
      out.blit(shrink(loadImage(dir, grid.columnReferences[c]), factor), x0 + gap + int(c) * (tw + gap), header);
  } else {
    out.blit(shrink(ref, factor), x0 + gap, header);
  }
  out.blit(heatScale(tw, 10), x0 + gap, header + th + gap);
  drawText(out, x0 + gap, header + th + gap + 14, "0", scale, grey);
  const std::string top = fmt(">=%g", double(kHeatMapFullScale));
  drawText(out, x0 + gap + tw - textWidth(top, scale), header + th + gap + 14, top, scale, grey);
  for (std::size_t r = 0; r < grid.rowLabels.size(); ++r) {
    const int y = header + int(r + std::size_t(firstRow)) * rowH;
    drawText(out, gap, y + th / 2, grid.rowLabels[r], scale, white);
    for (std::size_t c = 0; c < grid.columns.size(); ++c) {
      const CellResult* cell = grid.cells[r][c];
      if (!cell) continue;
      const int x = x0 + gap + int(c + std::size_t(firstCol)) * (tw + gap);
      out.blit(shrink(loadImage(dir, cell->image), factor), x, y);
      out.blit(shrink(loadImage(dir, cell->errorImage), factor), x, y + th + gap / 2);
      drawText(out, x, y + 2 * th + gap, dbText(cell->metrics.all.psnr) + " dB", scale, grey);
    }
  }
  return out;
}

std::string attributes(const Attributes& data) {
  std::string s;
  for (const auto& [k, v] : data) s += " data-" + k + "=\"" + escapeHtml(v) + "\"";
  return s;
}

void htmlTable(std::ostringstream& h, const Table& t) {
  h << "<table class=\"data\" data-table=\"" << escapeHtml(t.name) << "\">\n";
  if (!t.caption.empty()) h << "<caption>" << escapeHtml(t.caption) << "</caption>\n";
  h << "<tr>";
  for (const std::string& c : t.header) h << "<th>" << escapeHtml(c) << "</th>";
  h << "</tr>\n";
  for (const TableRow& r : t.rows) {
    h << "<tr" << attributes(r.data) << ">";
    for (std::size_t i = 0; i < r.cells.size(); ++i)
      h << (i == 0 ? "<td>" : "<td class=\"n\">") << escapeHtml(r.cells[i]) << "</td>";
    h << "</tr>\n";
  }
  h << "</table>\n";
}

void markdownTable(std::ostringstream& m, const Table& t) {
  if (!t.caption.empty()) m << "*" << t.caption << "*\n\n";
  m << "|";
  for (const std::string& c : t.header) m << " " << c << " |";
  m << "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) m << (i == 0 ? "---|" : "---:|");
  m << "\n";
  for (const TableRow& r : t.rows) {
    m << "|";
    for (const std::string& c : r.cells) m << " " << c << " |";
    m << "\n";
  }
  m << "\n";
}

// The generic record of every cell.
Table allCellsTable(const SweepConfig& config, const std::vector<CellResult>& results, const std::string& subject,
                    const ReportInfo& info) {
  Table t;
  t.name = "cells";
  t.header = {"algorithm", "backend", "triangles"};
  const std::vector<std::string> axes = sweepVariantAxes(config.kind);
  for (const std::string& a : axes) t.header.push_back(a);
  for (const char* c :
       {"PSNR", "interior", "band", "SSIM inside", "FLIP inside", "max error", "peak error", "wall ms", "CPU ms"})
    t.header.push_back(c);
  const bool gpu = gpuTimerIsMeaningful(info.glRenderer);
  if (gpu) t.header.push_back("GPU ms");
  const std::vector<std::string> measures = sweepMeasureNames(config.kind);
  for (const std::string& m : measures) t.header.push_back(m);
  t.header.push_back("vertex inv.");
  t.header.push_back("fragment inv.");
  for (const CellResult& r : results) {
    if (r.cell.subject != subject) continue;
    TableRow row;
    row.cells = {algorithmLabel(r.cell, config), std::string(render::toString(r.cell.backend)),
                 std::to_string(r.cell.triangles)};
    for (const std::string& a : axes) row.cells.push_back(r.cell.variantValue(a));
    row.cells.insert(
        row.cells.end(),
        {dbText(r.metrics.all.psnr), dbText(r.metrics.interior.psnr), dbText(r.metrics.silhouette.psnr),
         ssimText(r.metrics.interior.ssim), fmt("%.4f", r.metrics.interior.flip), fmt("%.3f", r.metrics.all.maxError),
         fmt("%+.1f%%", 100.0 * r.metrics.interior.peakError), msText(r.wallMilliseconds), msText(r.cpuMilliseconds)});
    if (gpu) row.cells.push_back(r.cell.backend == render::BackendKind::Gl ? msText(r.milliseconds) : "-");
    for (const std::string& m : measures) row.cells.push_back(fmt("%.4g", r.measure(m)));
    row.cells.push_back(r.hasPipelineStatistics ? std::to_string(r.vertexInvocations) : "n/a");
    row.cells.push_back(r.hasPipelineStatistics ? std::to_string(r.fragmentInvocations) : "n/a");
    row.data = {{"key", r.cell.key()}};
    t.rows.push_back(std::move(row));
  }
  return t;
}

const char* kStyle =
    "body{font-family:sans-serif;margin:24px auto;color:#222;max-width:1340px;padding:0 12px}\n"
    "table{border-collapse:collapse;margin:8px 0 20px}td,th{border:1px solid #ccc;padding:3px 6px;font-size:13px}\n"
    "th{background:#f0f0f0}td.n{text-align:right;font-variant-numeric:tabular-nums}caption{text-align:left;"
    "font-size:13px;color:#444;padding:2px 0}\n"
    "table.cells td,table.cells th{font-size:11px;padding:2px 4px}\n"
    ".grid{table-layout:fixed;width:100%}.grid td,.grid "
    "th{text-align:center;vertical-align:top;padding:2px;font-size:11px;"
    "overflow-wrap:anywhere}.grid th.row{width:11%;text-align:left}\n"
    ".grid img{display:block;width:100%;max-width:192px;margin:0 auto}.grid .cap{font-size:11px;color:#555}\n"
    ".plots{display:flex;flex-wrap:wrap;gap:8px}.plots svg{border:1px solid #ddd;width:calc(50% - 6px);height:auto}\n"
    "ul.findings li{margin:4px 0}.verdict{font-weight:bold}.v-confirmed{color:#2a7d2a}.v-not-confirmed{color:#b02a2a}"
    ".v-partly{color:#a06a00}.v-not-measured{color:#777}\n"
    "#selfcheck{color:#666;font-size:12px}.warn{color:#b00}.wide{overflow-wrap:anywhere}\n";

// The page's own check once loaded (the report test reads it from the DOM): images loaded,
// plots with every series drawn, the page's width against the window's. With #series-check
// in the URL the plots are redrawn for the screenshot test: every series in a colour of its
// own (series k of the page: rgb(30 + 22 (k mod 10), 30 + 22 ((k div 10) mod 10), 8 (k div
// 100))), no antialiasing, axes, legends and everything else hidden.
const char* kScript =
    "<script>\nwindow.addEventListener('load', function () {\n"
    "  var images = document.images, loaded = 0;\n"
    "  for (var i = 0; i < images.length; ++i) if (images[i].complete && images[i].naturalWidth > 0) ++loaded;\n"
    "  var plots = document.querySelectorAll('svg.plot'), drawn = 0, series = [];\n"
    "  plots.forEach(function (p) {\n"
    "    var s = p.querySelectorAll('g.series'), ok = s.length > 0;\n"
    "    s.forEach(function (g) { var b = g.getBBox(); if (!(b.width > 0 && b.height > 0)) ok = false; });\n"
    "    series.push(s.length);\n"
    "    if (ok) ++drawn;\n  });\n"
    "  var e = document.getElementById('selfcheck');\n"
    "  e.setAttribute('data-images', loaded + '/' + images.length);\n"
    "  e.setAttribute('data-plots', drawn + '/' + plots.length);\n"
    "  e.setAttribute('data-series', series.join(','));\n"
    "  e.setAttribute('data-scroll-width', document.documentElement.scrollWidth + '/' + window.innerWidth);\n"
    "  e.textContent = 'self-check: ' + loaded + ' of ' + images.length + ' images loaded, ' + drawn + ' of ' +\n"
    "      plots.length + ' plots drawn';\n"
    "  if (location.hash !== '#series-check') return;\n"
    "  var k = 0;\n"
    "  document.body.style.margin = '0';\n"
    "  document.querySelectorAll('body > :not(.plots)').forEach(function (c) { c.style.display = 'none'; });\n"
    "  document.querySelectorAll('.plots').forEach(function (c) { c.style.display = 'flex'; c.style.gap = '0'; });\n"
    "  plots.forEach(function (p) {\n"
    "    p.style.border = 'none';\n"
    "    p.querySelectorAll('g.axes, g.legend, text').forEach(function (a) { a.style.display = 'none'; });\n"
    "    p.querySelectorAll('g.series').forEach(function (g) {\n"
    "      var c = 'rgb(' + (30 + 22 * (k % 10)) + ',' + (30 + 22 * (Math.floor(k / 10) % 10)) + ',' + 8 * "
    "Math.floor(k / 100) + ')';\n"
    "      g.querySelectorAll('*').forEach(function (m) { m.setAttribute('stroke', c); "
    "m.setAttribute('shape-rendering',"
    " 'crispEdges'); });\n"
    "      ++k;\n    });\n  });\n});\n</script>\n";

}  // namespace

void writeReport(const fs::path& dir, const SweepConfig& config, const std::vector<CellResult>& results,
                 const ReportInfo& info) {
  std::error_code ec;
  fs::create_directories(dir / "figures", ec);
  if (ec) throw Error("cannot create '" + (dir / "figures").string() + "': " + ec.message(), ErrorKind::Usage);
  const ReportContent content = reportContent(config, results, info);
  for (const SubjectReport& s : content.subjects) {
    for (const NamedPlot& p : s.plots)
      writeFile(dir / ("figures/" + s.subject + "-" + p.name + ".svg"),
                "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + svgPlot(p.plot));
    if (!s.grids.empty())
      writePng(dir / ("figures/" + s.subject + "-grid.png"),
               gridImage(dir, s.grids.front(), s.subject + ": " + s.grids.front().caption));
  }

  std::ostringstream h, m;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>"
    << escapeHtml(content.title) << "</title>\n<style>\n"
    << kStyle << "</style>\n</head>\n<body>\n";
  h << "<h1>" << escapeHtml(content.title) << "</h1>\n";
  m << "## " << content.title << "\n\n";
  if (!info.complete) {
    h << "<p class=\"warn\">This sweep was interrupted: the report shows the cells finished so far. Rerun the same "
         "command to complete it.</p>\n";
    m << "**Interrupted**: the cells finished so far.\n\n";
  }
  std::string run = std::to_string(results.size()) + " renders at " + std::to_string(config.size) + " px, " +
                    std::to_string(config.samples) + " sample(s) per pixel.";
  if (!info.machine.empty()) run += " Machine: " + info.machine + ".";
  if (!info.glRenderer.empty()) run += " OpenGL renderer: " + info.glRenderer + ".";
  if (!info.date.empty()) run += " Written " + info.date + ".";
  h << "<p class=\"wide\">" << escapeHtml(run);
  if (!info.commandLine.empty()) h << " Command: <code>" << escapeHtml(info.commandLine) << "</code>.";
  h << "</p>\n<p id=\"selfcheck\">self-check pending (needs JavaScript)</p>\n";
  m << run << (info.commandLine.empty() ? "" : " Command: `" + info.commandLine + "`.") << "\n\n";

  h << "<h2>Findings</h2>\n<ul class=\"findings\" id=\"findings\">\n";
  m << "### Findings\n\n";
  for (const Finding& f : content.findings) {
    h << "<li class=\"finding\"" << attributes(f.data) << ">" << escapeHtml(f.text) << "</li>\n";
    m << "- " << f.text << "\n";
  }
  h << "</ul>\n";
  m << "\n";
  if (!content.claims.empty()) {
    h << "<h2>Claims, checked</h2>\n<table class=\"claims\" id=\"claims\">\n<tr><th>claim</th><th>verdict</th><th>the "
         "numbers</th></tr>\n";
    m << "### Claims, checked\n\n| claim | verdict | the numbers |\n|---|---|---|\n";
    for (const Claim& c : content.claims) {
      std::string cls = c.verdict;
      std::replace(cls.begin(), cls.end(), ' ', '-');
      h << "<tr class=\"claim\" data-verdict=\"" << escapeHtml(c.verdict) << "\"" << attributes(c.data) << "><td>"
        << escapeHtml(c.claim) << "</td><td class=\"verdict v-" << cls << "\">" << escapeHtml(c.verdict) << "</td><td>"
        << escapeHtml(c.evidence) << "</td></tr>\n";
      m << "| " << c.claim << " | " << c.verdict << " | " << c.evidence << " |\n";
    }
    h << "</table>\n";
    m << "\n";
  }
  h << "<h2>Method</h2>\n";
  for (const std::string& p : content.method) h << "<p>" << escapeHtml(p) << "</p>\n";

  for (const SubjectReport& s : content.subjects) {
    h << "<h2 id=\"subject-" << escapeHtml(s.subject) << "\">" << escapeHtml(s.subject) << "</h2>\n";
    m << "### " << s.subject << "\n\n";
    for (const std::string& n : s.notes) {
      h << "<p>" << escapeHtml(n) << "</p>\n";
      m << n << "\n\n";
    }
    for (const Table& t : s.tables) {
      htmlTable(h, t);
      markdownTable(m, t);
    }
    if (!s.plots.empty()) {
      h << "<div class=\"plots\">\n";
      for (const NamedPlot& p : s.plots) h << svgPlot(p.plot);
      h << "</div>\n";
    }
    for (const ImageGrid& g : s.grids) {
      const bool perColumn = !g.columnReferences.empty();
      const std::string scaleImage = "<img alt=\"heat map scale\" src=\"" + pngDataUri(heatScale(128, 12)) +
                                     "\"><div class=\"cap\">error 0 to " + fmt("%g", kHeatMapFullScale) + "+</div>";
      h << "<h3>" << escapeHtml(g.caption) << "</h3>\n<table class=\"grid\">\n<tr><th class=\"row\"></th>"
        << (perColumn ? "" : "<th>" + escapeHtml(g.referenceLabel) + "</th>");
      for (const std::string& c : g.columns) h << "<th>" << escapeHtml(c) << "</th>";
      h << "</tr>\n";
      if (perColumn) {
        h << "<tr><th class=\"row\">" << escapeHtml(g.referenceLabel) << "</th>";
        for (std::size_t c = 0; c < g.columnReferences.size(); ++c)
          h << "<td><img alt=\"reference\" src=\"" << fileDataUri(dir, g.columnReferences[c]) << "\">"
            << (c == 0 ? scaleImage : "") << "</td>";
        h << "</tr>\n";
      }
      for (std::size_t r = 0; r < g.rowLabels.size(); ++r) {
        h << "<tr><th class=\"row\">" << escapeHtml(g.rowLabels[r]) << "</th>";
        if (!perColumn) {
          h << "<td>";
          if (r == 0) h << "<img alt=\"reference\" src=\"" << fileDataUri(dir, g.reference) << "\">" << scaleImage;
          h << "</td>";
        }
        for (const CellResult* c : g.cells[r]) {
          h << "<td>";
          if (c)
            h << "<img alt=\"" << escapeHtml(c->cell.key()) << "\" src=\"" << fileDataUri(dir, c->image)
              << "\"><img alt=\"" << escapeHtml(c->cell.key()) << " error\" src=\"" << fileDataUri(dir, c->errorImage)
              << "\"><div class=\"cap\">" << dbText(c->metrics.all.psnr) << " dB</div>";
          h << "</td>";
        }
        h << "</tr>\n";
      }
      h << "</table>\n";
    }
    h << "<details><summary>All cells of " << escapeHtml(s.subject) << "</summary>\n";
    std::ostringstream cells;
    htmlTable(cells, allCellsTable(config, results, s.subject, info));
    std::string t = cells.str();
    t.replace(t.find("class=\"data\""), 12, "class=\"cells\"");
    h << t << "</details>\n";
  }
  h << "<p>Data: <a href=\"results.csv\">results.csv</a>, <a href=\"results.json\">results.json</a>.</p>\n"
    << kScript << "</body>\n</html>\n";
  writeFile(dir / "index.html", h.str());
  writeFile(dir / "report.md", m.str());
}

std::string summaryTable(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info) {
  const ReportContent content = reportContent(config, results, info);
  std::ostringstream o;
  o << "Findings:\n";
  for (const Finding& f : content.findings) o << "- " << f.text << "\n";
  for (const Claim& c : content.claims) o << "- [" << c.verdict << "] " << c.claim << ": " << c.evidence << "\n";
  for (const SubjectReport& s : content.subjects) {
    if (s.tables.empty()) continue;
    const Table& t = s.tables.front();
    o << "\n" << s.subject << ": " << t.caption << "\n";
    std::vector<std::size_t> width(t.header.size(), 0);
    for (std::size_t i = 0; i < t.header.size(); ++i) width[i] = t.header[i].size();
    for (const TableRow& r : t.rows)
      for (std::size_t i = 0; i < r.cells.size() && i < width.size(); ++i)
        width[i] = std::max(width[i], r.cells[i].size());
    const auto line = [&](const std::vector<std::string>& cells) {
      o << " ";
      for (std::size_t i = 0; i < cells.size() && i < width.size(); ++i) {
        const std::string pad(width[i] - cells[i].size(), ' ');
        o << " " << (i == 0 ? cells[i] + pad : pad + cells[i]);
      }
      o << "\n";
    };
    line(t.header);
    for (const TableRow& r : t.rows) line(r.cells);
  }
  return o.str();
}

}  // namespace shadelab::lab
