#include <shadelab/lab/report.h>

#include <shadelab/core/error.h>
#include <shadelab/core/image_io.h>
#include <shadelab/core/text.h>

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

namespace {

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// 20, 1.5k, 2M: triangle counts and tick labels.
std::string humanCount(double n) {
  if (n >= 1e6) return fmt(n >= 1e7 ? "%.0fM" : "%.3gM", n / 1e6);
  if (n >= 1e3) return fmt(n >= 1e4 ? "%.0fk" : "%.3gk", n / 1e3);
  return fmt("%.3g", n);
}

std::string dbText(double v) { return std::isfinite(v) ? fmt("%.1f", v) : "inf"; }

// Tableau 10 (Tableau Software's default categorical palette).
const char* seriesColor(std::size_t i) {
  static constexpr const char* kColors[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                            "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
  return kColors[i % 10];
}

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

}  // namespace

std::string svgPlot(const Plot& plot, int width, int height) {
  const double left = 62, right = 190, top = 34, bottom = 48;
  const double pw = double(width) - left - right, ph = double(height) - top - bottom;
  Axis ax, ay;
  ax.log = plot.logX;
  ay.log = plot.logY;
  bool any = false;
  double x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  for (const PlotSeries& s : plot.series)
    for (const glm::dvec2& p : s.points) {
      if (!usable(p, plot)) continue;
      const double x = ax.map(p.x), y = ay.map(p.y);
      if (!any) {
        x0 = x1 = x;
        y0 = y1 = y;
        any = true;
      }
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  if (plot.guideY && (!plot.logY || *plot.guideY > 0.0) && any) {
    y0 = std::min(y0, ay.map(*plot.guideY));
    y1 = std::max(y1, ay.map(*plot.guideY));
  }
  if (!any) x0 = y0 = 0.0, x1 = y1 = 1.0;
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  const double padX = 0.04 * (x1 - x0), padY = 0.06 * (y1 - y0);
  ax.lo = x0 - padX;
  ax.hi = x1 + padX;
  ay.lo = y0 - padY;
  ay.hi = y1 + padY;
  const auto px = [&](double v) { return left + (ax.map(v) - ax.lo) / (ax.hi - ax.lo) * pw; };
  const auto py = [&](double v) { return top + ph - (ay.map(v) - ay.lo) / (ay.hi - ay.lo) * ph; };

  std::ostringstream o;
  o << "<svg class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
    << "\" viewBox=\"0 0 " << width << " " << height << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  o << "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  o << "<text x=\"" << left + pw / 2 << "\" y=\"20\" text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\">"
    << escapeHtml(plot.title) << "</text>\n";
  // Grid and ticks.
  for (const auto& [v, label] : ax.ticks(true)) {
    const double x = px(v);
    o << "<line x1=\"" << x << "\" y1=\"" << top << "\" x2=\"" << x << "\" y2=\"" << top + ph
      << "\" stroke=\"#e4e4e4\"/>\n<text x=\"" << x << "\" y=\"" << top + ph + 16 << "\" text-anchor=\"middle\">"
      << escapeHtml(label) << "</text>\n";
  }
  for (const auto& [v, label] : ay.ticks(false)) {
    const double y = py(v);
    o << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << left + pw << "\" y2=\"" << y
      << "\" stroke=\"#e4e4e4\"/>\n<text x=\"" << left - 6 << "\" y=\"" << y + 4 << "\" text-anchor=\"end\">"
      << escapeHtml(label) << "</text>\n";
  }
  o << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << pw << "\" height=\"" << ph
    << "\" fill=\"none\" stroke=\"#444\"/>\n";
  o << "<text x=\"" << left + pw / 2 << "\" y=\"" << height - 10 << "\" text-anchor=\"middle\">" << escapeHtml(plot.xLabel)
    << "</text>\n";
  o << "<text transform=\"translate(16 " << top + ph / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << escapeHtml(plot.yLabel) << "</text>\n";
  if (plot.guideY && any) {
    const double y = py(*plot.guideY);
    o << "<line x1=\"" << left << "\" y1=\"" << y << "\" x2=\"" << left + pw << "\" y2=\"" << y
      << "\" stroke=\"#888\" stroke-dasharray=\"5 4\"/>\n<text x=\"" << left + 4 << "\" y=\"" << y - 4
      << "\" fill=\"#666\">" << escapeHtml(plot.guideLabel) << "</text>\n";
  }
  // Series and legend.
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const PlotSeries& s = plot.series[i];
    const char* color = seriesColor(i);
    const char* dash = i >= 10 ? " stroke-dasharray=\"6 3\"" : "";
    o << "<g class=\"series\" data-name=\"" << escapeHtml(s.name) << "\">\n<polyline fill=\"none\" stroke=\"" << color
      << "\" stroke-width=\"2\"" << dash << " points=\"";
    for (const glm::dvec2& p : s.points)
      if (usable(p, plot)) o << fmt("%.1f", px(p.x)) << "," << fmt("%.1f", py(p.y)) << " ";
    o << "\"/>\n";
    for (const glm::dvec2& p : s.points)
      if (usable(p, plot))
        o << "<circle cx=\"" << fmt("%.1f", px(p.x)) << "\" cy=\"" << fmt("%.1f", py(p.y)) << "\" r=\"3\" fill=\"" << color
          << "\"/>\n";
    const double ly = top + 8 + 18.0 * double(i);
    o << "<line x1=\"" << left + pw + 12 << "\" y1=\"" << ly << "\" x2=\"" << left + pw + 34 << "\" y2=\"" << ly
      << "\" stroke=\"" << color << "\" stroke-width=\"2\"" << dash << "/>\n<text x=\"" << left + pw + 40 << "\" y=\""
      << ly + 4 << "\">" << escapeHtml(s.name) << "</text>\n</g>\n";
  }
  o << "</svg>\n";
  return o.str();
}

std::optional<double> trianglesToReach(const std::vector<glm::dvec2>& psnrByTriangles, double targetDb) {
  for (std::size_t i = 0; i < psnrByTriangles.size(); ++i) {
    const glm::dvec2 b = psnrByTriangles[i];
    if (!(b.y >= targetDb)) continue;  // NaN never reaches
    if (i == 0 || !std::isfinite(b.y)) return b.x;  // an exact match: no slope to follow
    const glm::dvec2 a = psnrByTriangles[i - 1];
    const double f = (targetDb - a.y) / (b.y - a.y);
    return std::exp(std::log(a.x) + f * (std::log(b.x) - std::log(a.x)));
  }
  return std::nullopt;
}

// ---- the sweep's results, arranged ------------------------------------------------------

namespace {

// One algorithm's cells on one backend, by triangles ascending.
struct Line {
  std::string subject;
  std::string label;  // algorithmLabel
  render::BackendKind backend = render::BackendKind::Cpu;
  std::optional<int> model;
  std::string material;
  std::vector<const CellResult*> cells;
};

std::vector<Line> linesOf(const SweepConfig& config, const std::vector<CellResult>& results) {
  std::vector<Line> lines;
  std::map<std::string, std::size_t> index;
  for (const CellResult& r : results) {
    const std::string label = algorithmLabel(r.cell, config);
    const std::string key = r.cell.subject + "\n" + label + "\n" + std::string(render::toString(r.cell.backend));
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, lines.size()).first;
      Line l;
      l.subject = r.cell.subject;
      l.label = label;
      l.backend = r.cell.backend;
      l.model = r.cell.model;
      l.material = r.cell.material;
      lines.push_back(l);
    }
    lines[it->second].cells.push_back(&r);
  }
  for (Line& l : lines)
    std::stable_sort(l.cells.begin(), l.cells.end(),
                     [](const CellResult* a, const CellResult* b) { return a->cell.triangles < b->cell.triangles; });
  return lines;
}

std::vector<std::string> subjectsOf(const std::vector<CellResult>& results) {
  std::vector<std::string> s;
  for (const CellResult& r : results)
    if (std::find(s.begin(), s.end(), r.cell.subject) == s.end()) s.push_back(r.cell.subject);
  return s;
}

// The backend whose renders stand for the error metrics (both backends render the same
// pipeline): the first of the sweep's backends with results for the subject.
std::optional<render::BackendKind> errorBackend(const SweepConfig& config, const std::vector<Line>& lines,
                                                const std::string& subject) {
  for (render::BackendKind b : config.backends)
    for (const Line& l : lines)
      if (l.subject == subject && l.backend == b) return b;
  return std::nullopt;
}

std::vector<glm::dvec2> curve(const Line& l, double (*value)(const CellResult&)) {
  std::vector<glm::dvec2> p;
  for (const CellResult* c : l.cells) p.emplace_back(double(c->cell.triangles), value(*c));
  return p;
}

double psnrAll(const CellResult& c) { return c.metrics.all.psnr; }
double psnrInterior(const CellResult& c) { return c.metrics.interior.psnr; }
double psnrSilhouette(const CellResult& c) { return c.metrics.silhouette.psnr; }
double highlightError(const CellResult& c) { return 100.0 * c.metrics.interior.peakError; }
double frameTime(const CellResult& c) { return c.milliseconds; }
double wallTime(const CellResult& c) { return c.wallMilliseconds; }

struct NamedPlot {
  std::string name;  // file name part
  Plot plot;
};

std::vector<NamedPlot> plotsFor(const SweepConfig& config, const std::vector<Line>& lines, const std::string& subject) {
  const std::optional<render::BackendKind> eb = errorBackend(config, lines, subject);
  std::size_t levels = 0;
  for (const Line& l : lines)
    if (l.subject == subject) levels = std::max(levels, l.cells.size());
  if (!eb || levels < 2) return {};
  const std::string on = " (" + std::string(render::toString(*eb)) + " renders)";
  const auto errorPlot = [&](const std::string& title, const std::string& yLabel, double (*value)(const CellResult&)) {
    Plot p;
    p.title = subject + ": " + title;
    p.xLabel = "triangles";
    p.yLabel = yLabel;
    for (const Line& l : lines)
      if (l.subject == subject && l.backend == *eb) p.series.push_back({l.label, curve(l, value)});
    return p;
  };
  std::vector<NamedPlot> out;
  Plot psnr = errorPlot("PSNR, whole image" + on, "PSNR (dB)", psnrAll);
  psnr.guideY = kPsnrTarget;
  psnr.guideLabel = "40 dB";
  out.push_back({"psnr", psnr});
  Plot interior = errorPlot("PSNR, interior" + on, "PSNR (dB)", psnrInterior);
  interior.guideY = kPsnrTarget;
  interior.guideLabel = "40 dB";
  out.push_back({"psnr-interior", interior});
  out.push_back({"psnr-silhouette", errorPlot("PSNR, silhouette band" + on, "PSNR (dB)", psnrSilhouette)});
  Plot highlight = errorPlot("highlight peak error, interior" + on, "peak luminance error (%)", highlightError);
  highlight.guideY = 0.0;
  out.push_back({"highlight", highlight});
  const auto timePlot = [&](const std::string& title, double (*value)(const CellResult&)) {
    Plot p;
    p.title = subject + ": " + title;
    p.xLabel = "triangles";
    p.yLabel = "ms per frame";
    p.logY = true;
    for (const Line& l : lines)
      if (l.subject == subject) p.series.push_back({l.label + " " + std::string(render::toString(l.backend)), curve(l, value)});
    return p;
  };
  out.push_back({"time", timePlot("frame time (GL timer query, CPU wall clock)", frameTime)});
  out.push_back({"time-wall", timePlot("wall clock per render call", wallTime)});
  return out;
}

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

// Up to `count` indices spread evenly over [0, n), first and last included.
std::vector<std::size_t> spread(std::size_t n, std::size_t count) {
  std::vector<std::size_t> idx;
  if (n <= count) {
    for (std::size_t i = 0; i < n; ++i) idx.push_back(i);
    return idx;
  }
  for (std::size_t k = 0; k < count; ++k) idx.push_back(std::size_t(std::lround(double(k) * double(n - 1) / double(count - 1))));
  return idx;
}

// The heat map's colour bar with its scale.
Image heatScale(int width, int height) {
  Image bar(width, height);
  for (int x = 0; x < width; ++x)
    for (int y = 0; y < height; ++y) bar.at(x, y) = glm::vec4(heatColor(float(x) / float(width - 1)), 1.0f);
  return bar;
}

Image gridImage(const fs::path& dir, const SweepConfig& config, const std::vector<Line>& lines, const std::string& subject) {
  const std::optional<render::BackendKind> eb = errorBackend(config, lines, subject);
  std::vector<const Line*> rows;
  for (const Line& l : lines)
    if (l.subject == subject && l.backend == *eb && l.model == lines.front().model && l.material == lines.front().material)
      rows.push_back(&l);
  if (rows.empty())
    for (const Line& l : lines)
      if (l.subject == subject && l.backend == *eb) rows.push_back(&l);
  std::size_t levels = 0;
  const Line* longest = rows.front();
  for (const Line* l : rows)
    if (l->cells.size() > levels) levels = l->cells.size(), longest = l;
  const std::vector<std::size_t> columns = spread(levels, 5);
  const Image ref = loadImage(dir, "images/" + referenceStem(subject, rows.front()->model, rows.front()->material) + ".png");
  const int factor = std::max(1, (std::max(ref.width(), ref.height()) + 159) / 160);
  const int tw = ref.width() / factor, th = ref.height() / factor;
  const int scale = 2, labelW = 170, gap = 6, caption = textHeight(scale) + 6, header = 2 * caption + 10;
  const int cols = int(columns.size()) + 1;
  const int rowH = 2 * th + caption + 2 * gap;
  Image out(labelW + cols * (tw + gap) + gap, header + int(rows.size()) * rowH + gap, glm::vec4(0.12f, 0.12f, 0.12f, 1.0f));
  const glm::vec4 white(0.95f, 0.95f, 0.95f, 1.0f), grey(0.7f, 0.7f, 0.7f, 1.0f);
  drawText(out, gap, 6, subject + " (" + std::string(render::toString(*eb)) + "): renders above their error maps", scale, white);
  const int x0 = labelW;
  drawText(out, x0 + gap, 6 + caption, "exact", scale, grey);
  for (std::size_t c = 0; c < columns.size(); ++c)
    drawText(out, x0 + gap + int(c + 1) * (tw + gap), 6 + caption,
             humanCount(double(longest->cells[columns[c]]->cell.triangles)) + " tris", scale, grey);
  const Image refThumb = shrink(ref, factor);
  out.blit(refThumb, x0 + gap, header);
  const Image bar = heatScale(tw, 10);
  out.blit(bar, x0 + gap, header + th + gap);
  drawText(out, x0 + gap, header + th + gap + 14, "0", scale, grey);
  const std::string top = fmt(">=%g", double(kHeatMapFullScale));
  drawText(out, x0 + gap + tw - textWidth(top, scale), header + th + gap + 14, top, scale, grey);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int y = header + int(r) * rowH;
    drawText(out, gap, y + th / 2, rows[r]->label, scale, white);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (columns[c] >= rows[r]->cells.size()) continue;
      const CellResult& cell = *rows[r]->cells[columns[c]];
      const int x = x0 + gap + int(c + 1) * (tw + gap);
      out.blit(shrink(loadImage(dir, cell.image), factor), x, y);
      out.blit(shrink(loadImage(dir, cell.errorImage), factor), x, y + th + gap / 2);
      drawText(out, x, y + 2 * th + gap, dbText(cell.metrics.all.psnr) + " dB", scale, grey);
    }
  }
  return out;
}

const CellResult* highest(const Line& l) { return l.cells.empty() ? nullptr : l.cells.back(); }

// A row of the summaries (text and HTML): a line of the subject on the backend its errors are
// shown for, the triangles it needs to reach kPsnrTarget (all pixels, interior) and its cells
// at the fewest and the most triangles.
struct SummaryRow {
  const Line* line;
  std::optional<double> reach, reachInside;
  const CellResult* fewest;
  const CellResult* most;
};

std::vector<SummaryRow> summaryRows(const std::vector<Line>& lines, const std::string& subject,
                                    render::BackendKind errorBackend) {
  std::vector<SummaryRow> rows;
  for (const Line& l : lines) {
    if (l.subject != subject || l.backend != errorBackend) continue;
    rows.push_back({&l, trianglesToReach(curve(l, psnrAll), kPsnrTarget),
                    trianglesToReach(curve(l, psnrInterior), kPsnrTarget), l.cells.front(), highest(l)});
  }
  return rows;
}

// The line of the same algorithm on another backend.
const Line* onBackend(const std::vector<Line>& lines, const Line& l, render::BackendKind b) {
  for (const Line& o : lines)
    if (o.subject == l.subject && o.label == l.label && o.backend == b) return &o;
  return nullptr;
}

}  // namespace

std::vector<std::string> writeFigures(const fs::path& dir, const SweepConfig& config, const std::vector<CellResult>& results) {
  std::error_code ec;
  fs::create_directories(dir / "figures", ec);
  if (ec) throw Error("cannot create '" + (dir / "figures").string() + "': " + ec.message(), ErrorKind::Usage);
  const std::vector<Line> lines = linesOf(config, results);
  std::vector<std::string> written;
  for (const std::string& subject : subjectsOf(results)) {
    for (const NamedPlot& p : plotsFor(config, lines, subject)) {
      const std::string name = "figures/" + subject + "-" + p.name + ".svg";
      writeFile(dir / name, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + svgPlot(p.plot));
      written.push_back(name);
    }
    const std::string grid = "figures/" + subject + "-grid.png";
    writePng(dir / grid, gridImage(dir, config, lines, subject));
    written.push_back(grid);
  }
  return written;
}

std::string summaryTable(const SweepConfig& config, const std::vector<CellResult>& results) {
  const std::vector<Line> lines = linesOf(config, results);
  std::ostringstream o;
  for (const std::string& subject : subjectsOf(results)) {
    const std::optional<render::BackendKind> eb = errorBackend(config, lines, subject);
    o << subject << " (PSNR of the " << render::toString(*eb) << " renders against the exact image; time per frame at the highest level)\n";
    char buf[256];
    std::snprintf(buf, sizeof buf, "  %-34s %10s %10s %9s %9s %9s %8s", "algorithm", "tris@40dB", "interior", "PSNR min",
                  "PSNR max", "interior", "band");
    o << buf;
    for (render::BackendKind b : config.backends) {
      std::snprintf(buf, sizeof buf, "  %17s", (std::string(render::toString(b)) + " ms frame/wall").c_str());
      o << buf;
    }
    o << "\n";
    for (const SummaryRow& r : summaryRows(lines, subject, *eb)) {
      std::snprintf(buf, sizeof buf, "  %-34s %10s %10s %9s %9s %9s %8s", r.line->label.c_str(),
                    r.reach ? humanCount(*r.reach).c_str() : "never",
                    r.reachInside ? humanCount(*r.reachInside).c_str() : "never",
                    dbText(r.fewest->metrics.all.psnr).c_str(), dbText(r.most->metrics.all.psnr).c_str(),
                    dbText(r.most->metrics.interior.psnr).c_str(), dbText(r.most->metrics.silhouette.psnr).c_str());
      o << buf;
      for (render::BackendKind b : config.backends) {
        const Line* other = onBackend(lines, *r.line, b);
        const CellResult* c = other ? highest(*other) : nullptr;
        o << "  " << (c ? fmt("%8.2f", c->milliseconds) + "/" + fmt("%-8.2f", c->wallMilliseconds) : std::string(17, '-'));
      }
      o << "\n";
    }
    o << "\n";
  }
  return o.str();
}

void writeReport(const fs::path& dir, const SweepConfig& config, const std::vector<CellResult>& results,
                 const ReportInfo& info) {
  writeFigures(dir, config, results);
  const std::vector<Line> lines = linesOf(config, results);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>shadelab compare</title>\n<style>\n"
       "body{font-family:sans-serif;margin:24px;color:#222;max-width:1400px}\n"
       "table{border-collapse:collapse;margin:8px 0 20px}td,th{border:1px solid #ccc;padding:3px 7px;font-size:13px}\n"
       "th{background:#f0f0f0}td.n{text-align:right;font-variant-numeric:tabular-nums}\n"
       ".grid td{text-align:center;vertical-align:top}.grid img{display:block;width:128px;image-rendering:auto}\n"
       ".grid .cap{font-size:11px;color:#555}.plots svg{margin:4px;border:1px solid #ddd}\n"
       "#selfcheck{color:#666;font-size:12px}.warn{color:#b00}\n</style>\n</head>\n<body>\n";
  h << "<h1>shadelab compare</h1>\n";
  if (!info.complete) h << "<p class=\"warn\">This sweep was interrupted: the report shows the cells finished so far. Rerun the same command to complete it.</p>\n";
  h << "<p>" << results.size() << " renders, each against the exact ray-cast image of the true surface, at "
    << config.size << " px, " << config.samples << " sample(s) per pixel.";
  if (!info.commandLine.empty()) h << " Command: <code>" << escapeHtml(info.commandLine) << "</code>.";
  if (!info.glRenderer.empty()) h << " OpenGL renderer: " << escapeHtml(info.glRenderer) << ".";
  if (!info.date.empty()) h << " Written " << escapeHtml(info.date) << ".";
  h << "</p>\n<p>PSNR, RMSE, maximum error and SSIM compare display-encoded values in [0, 1] (after the scene's tone "
       "mapping and sRGB encoding; PSNR peak 1). SSIM: Wang et al. 2004 on luma, 11x11 Gaussian window (sigma 1.5), "
       "K1 = 0.01, K2 = 0.03. The silhouette band: pixels within 2 px of a coverage edge of the exact image; the interior: "
       "covered pixels outside it. Highlight: peak linear luminance (before tone mapping) and the centroid of the pixels "
       "within 1% of it. Error maps: the largest channel difference, inferno colour map, full scale "
    << kHeatMapFullScale << ". Time: the frame time the backend reports (GL timer queries on the GL backend, wall clock on the CPU backend) "
       "and the wall clock of the whole render call (on GL with the read-back), medians of "
    << std::max(1, config.timingRepeats) << " frames.</p>\n";
  h << "<p id=\"selfcheck\">self-check pending (needs JavaScript)</p>\n";

  for (const std::string& subject : subjectsOf(results)) {
    const std::optional<render::BackendKind> eb = errorBackend(config, lines, subject);
    h << "<h2>" << escapeHtml(subject) << "</h2>\n<h3>Summary</h3>\n<table>\n<tr><th>algorithm</th><th>triangles for 40 dB</th>"
         "<th>triangles for 40 dB inside</th><th>PSNR, fewest triangles</th><th>PSNR, most</th><th>interior PSNR</th><th>silhouette PSNR</th><th>SSIM</th>"
         "<th>highlight error</th><th>highlight shift (px)</th>";
    for (render::BackendKind b : config.backends)
      h << "<th>" << render::toString(b) << " ms (frame / wall)</th>";
    h << "</tr>\n";
    for (const SummaryRow& r : summaryRows(lines, subject, *eb)) {
      const Comparison& most = r.most->metrics;
      h << "<tr><td>" << escapeHtml(r.line->label) << "</td><td class=\"n\">" << (r.reach ? humanCount(*r.reach) : "never")
        << "</td><td class=\"n\">" << (r.reachInside ? humanCount(*r.reachInside) : "never") << "</td><td class=\"n\">"
        << dbText(r.fewest->metrics.all.psnr) << "</td><td class=\"n\">" << dbText(most.all.psnr)
        << "</td><td class=\"n\">" << dbText(most.interior.psnr) << "</td><td class=\"n\">"
        << dbText(most.silhouette.psnr) << "</td><td class=\"n\">" << fmt("%.4f", most.all.ssim)
        << "</td><td class=\"n\">" << fmt("%+.1f%%", 100.0 * most.interior.peakError) << "</td><td class=\"n\">"
        << fmt("%.1f", most.interior.peakShift) << "</td>";
      for (render::BackendKind b : config.backends) {
        const Line* other = onBackend(lines, *r.line, b);
        const CellResult* c = other ? highest(*other) : nullptr;
        h << "<td class=\"n\">" << (c ? fmt("%.2f", c->milliseconds) + " / " + fmt("%.2f", c->wallMilliseconds) : "-")
          << "</td>";
      }
      h << "</tr>\n";
    }
    h << "</table>\n<p>PSNR columns: at the fewest and at the most triangles of the sweep; the other columns at the most.</p>\n";

    const std::vector<NamedPlot> plots = plotsFor(config, lines, subject);
    if (!plots.empty()) {
      h << "<h3>Plots</h3>\n<div class=\"plots\">\n";
      for (const NamedPlot& p : plots) h << svgPlot(p.plot);
      h << "</div>\n";
    }

    // The image grid: per model and material, rows = algorithms, columns = levels.
    std::vector<std::pair<std::optional<int>, std::string>> variants;
    for (const Line& l : lines)
      if (l.subject == subject && std::find(variants.begin(), variants.end(), std::make_pair(l.model, l.material)) == variants.end())
        variants.emplace_back(l.model, l.material);
    h << "<h3>Images (" << render::toString(*eb) << ")</h3>\n";
    for (const auto& [model, material] : variants) {
      const std::string refStem = referenceStem(subject, model, material);
      std::vector<const Line*> rows;
      std::set<std::uint64_t> tris;
      for (const Line& l : lines)
        if (l.subject == subject && l.backend == *eb && l.model == model && l.material == material) {
          rows.push_back(&l);
          for (const CellResult* c : l.cells) tris.insert(c->cell.triangles);
        }
      h << "<table class=\"grid\">\n<tr><th>model " << escapeHtml(model ? std::string(shading::modelName(*model)) : "own")
        << ", material " << escapeHtml(material.empty() ? "own" : material) << "</th><th>exact</th>";
      for (std::uint64_t t : tris) h << "<th>" << humanCount(double(t)) << " tris</th>";
      h << "</tr>\n";
      for (std::size_t r = 0; r < rows.size(); ++r) {
        h << "<tr><th>" << escapeHtml(rows[r]->label) << "</th><td>";
        if (r == 0)
          h << "<img alt=\"" << escapeHtml(refStem) << "\" src=\"" << fileDataUri(dir, "images/" + refStem + ".png")
            << "\"><img alt=\"heat map scale\" src=\"" << pngDataUri(heatScale(128, 12)) << "\"><div class=\"cap\">0 to "
            << kHeatMapFullScale << "+</div>";
        h << "</td>";
        for (std::uint64_t t : tris) {
          const auto it = std::find_if(rows[r]->cells.begin(), rows[r]->cells.end(),
                                       [&](const CellResult* c) { return c->cell.triangles == t; });
          h << "<td>";
          if (it != rows[r]->cells.end()) {
            const CellResult& c = **it;
            h << "<img alt=\"" << escapeHtml(c.cell.key()) << "\" src=\"" << fileDataUri(dir, c.image) << "\"><img alt=\""
              << escapeHtml(c.cell.key()) << " error\" src=\"" << fileDataUri(dir, c.errorImage) << "\"><div class=\"cap\">"
              << dbText(c.metrics.all.psnr) << " dB</div>";
          }
          h << "</td>";
        }
        h << "</tr>\n";
      }
      h << "</table>\n";
    }

    h << "<h3>All cells</h3>\n<table>\n<tr><th>algorithm</th><th>backend</th><th>triangles</th><th>tessellation</th>"
         "<th>PSNR</th><th>RMSE</th><th>max error</th><th>SSIM</th><th>interior PSNR</th><th>band PSNR</th>"
         "<th>peak error</th><th>peak shift</th><th>ms</th><th>wall ms</th><th>vertex inv.</th><th>fragment inv.</th><th>mesh MB</th></tr>\n";
    for (const Line& l : lines) {
      if (l.subject != subject) continue;
      for (const CellResult* c : l.cells)
        h << "<tr><td>" << escapeHtml(l.label) << "</td><td>" << render::toString(l.backend) << "</td><td class=\"n\">"
          << c->cell.triangles << "</td><td>" << escapeHtml(c->cell.tessellation) << "</td><td class=\"n\">"
          << dbText(c->metrics.all.psnr) << "</td><td class=\"n\">" << fmt("%.5f", c->metrics.all.rmse)
          << "</td><td class=\"n\">" << fmt("%.3f", c->metrics.all.maxError) << "</td><td class=\"n\">"
          << fmt("%.4f", c->metrics.all.ssim) << "</td><td class=\"n\">" << dbText(c->metrics.interior.psnr)
          << "</td><td class=\"n\">" << dbText(c->metrics.silhouette.psnr) << "</td><td class=\"n\">"
          << fmt("%+.2f%%", 100.0 * c->metrics.interior.peakError) << "</td><td class=\"n\">"
          << fmt("%.2f", c->metrics.interior.peakShift) << "</td><td class=\"n\">" << fmt("%.3f", c->milliseconds)
          << "</td><td class=\"n\">" << fmt("%.3f", c->wallMilliseconds) << "</td><td class=\"n\">" << (c->hasPipelineStatistics ? std::to_string(c->vertexInvocations) : "n/a")
          << "</td><td class=\"n\">" << (c->hasPipelineStatistics ? std::to_string(c->fragmentInvocations) : "n/a")
          << "</td><td class=\"n\">" << fmt("%.2f", double(c->meshBytes) / 1e6) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  h << "<p>Data: <a href=\"results.csv\">results.csv</a>, <a href=\"results.json\">results.json</a>.</p>\n";
  // The page checks itself once loaded (the report test reads the result from the DOM).
  h << "<script>\nwindow.addEventListener('load', function () {\n"
       "  var images = document.images, loaded = 0;\n"
       "  for (var i = 0; i < images.length; ++i) if (images[i].complete && images[i].naturalWidth > 0) ++loaded;\n"
       "  var plots = document.querySelectorAll('svg.plot'), drawn = 0;\n"
       "  plots.forEach(function (p) {\n"
       "    var series = p.querySelectorAll('g.series'), ok = series.length > 0;\n"
       "    series.forEach(function (s) { var b = s.getBBox(); if (!(b.width > 0 && b.height > 0)) ok = false; });\n"
       "    if (ok) ++drawn;\n  });\n"
       "  var e = document.getElementById('selfcheck');\n"
       "  e.setAttribute('data-images', loaded + '/' + images.length);\n"
       "  e.setAttribute('data-plots', drawn + '/' + plots.length);\n"
       "  e.textContent = 'self-check: ' + loaded + ' of ' + images.length + ' images loaded, ' + drawn + ' of ' +\n"
       "      plots.length + ' plots drawn';\n});\n</script>\n</body>\n</html>\n";
  writeFile(dir / "index.html", h.str());
}

}  // namespace shadelab::lab
