// The shading sweep's report: what the thesis compares (flat, Gouraud and Phong shading
// against the true surface), its findings computed from the run and its claims checked.
#include <shadelab/lab/report_content.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace shadelab::lab {

namespace {

constexpr double kThesisTriangles = 528.0;  // the thesis's sphere: 12 stacks x 24 slices

std::string shadingOf(const Line& l) { return std::string(scene::toString(l.first().cell.shading)); }

// The label without its shading word: the variant of the other axes ("blinn-phong screen").
std::string variantOf(const Line& l) {
  const std::size_t space = l.label.find(' ');
  return space == std::string::npos ? "" : l.label.substr(space + 1);
}

// The level of a line nearest `triangles` in ratio.
const CellResult* nearest(const Line& l, double triangles) {
  const CellResult* best = nullptr;
  for (const CellResult* c : l.cells)
    if (!best || std::abs(std::log(double(c->cell.triangles) / triangles)) <
                     std::abs(std::log(double(best->cell.triangles) / triangles)))
      best = c;
  return best;
}

// The first cell reaching `db` by `psnr`; null when none does.
const CellResult* firstReaching(const Line& l, double (*psnr)(const CellResult&), double db) {
  for (const CellResult* c : l.cells)
    if (psnr(*c) >= db) return c;
  return nullptr;
}

// The order p of error ~ h^p, h ~ triangles^-1/2: the slope of log RMSE against log h over
// the levels not yet at float rounding (interior PSNR below 90 dB); NaN unless there are
// three such levels and the error falls at each (an order means nothing otherwise).
double convergenceOrder(const Line& l) {
  std::vector<glm::dvec2> p;
  for (const CellResult* c : l.cells)
    if (c->metrics.interior.psnr < 90.0 && c->metrics.interior.rmse > 0.0)
      p.emplace_back(-0.5 * std::log10(double(c->cell.triangles)), std::log10(c->metrics.interior.rmse));
  for (std::size_t i = 1; i < p.size(); ++i)
    if (!(p[i].y < p[i - 1].y)) return kNaN;
  return p.size() >= 3 ? fitLine(p).first : kNaN;
}

// The same algorithm with the other shading word ("gouraud X" for "phong X").
const Line* partner(const std::vector<Line>& lines, const Line& l, const std::string& shading) {
  const std::string v = variantOf(l);
  for (const Line& o : lines)
    if (o.subject == l.subject && o.backend == l.backend && shadingOf(o) == shading && variantOf(o) == v) return &o;
  return nullptr;
}

// Phong / Gouraud wall time per level; the crossover where it falls to 1 for good
// (interpolated in log triangles), nullopt when it never does, 0 when it is below 1 throughout.
struct CostRatio {
  std::vector<glm::dvec2> ratios;  // triangles, phong / gouraud
  std::optional<double> crossover;
};

CostRatio costRatio(const Line& phong, const Line& gouraud) {
  CostRatio r;
  for (const CellResult* p : phong.cells)
    for (const CellResult* g : gouraud.cells)
      if (p->cell.triangles == g->cell.triangles && g->cpuMilliseconds > 0.0)
        r.ratios.emplace_back(double(p->cell.triangles), p->cpuMilliseconds / g->cpuMilliseconds);
  std::size_t from = r.ratios.size();
  while (from > 0 && r.ratios[from - 1].y <= 1.0) --from;
  if (from == r.ratios.size()) return r;  // dearer at the last level
  if (from == 0) {
    r.crossover = 0.0;
    return r;
  }
  const glm::dvec2 a = r.ratios[from - 1], b = r.ratios[from];
  const double f = (0.0 - std::log(a.y)) / (std::log(b.y) - std::log(a.y));
  r.crossover = std::exp(std::log(a.x) + f * (std::log(b.x) - std::log(a.x)));
  return r;
}

std::string ratioText(double r) { return fmt(r >= 10.0 ? "%.0fx" : "%.2gx", r); }

}  // namespace

ReportContent shadingReport(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info) {
  ReportContent out;
  out.title = "shadelab compare --sweep shading";
  out.method = {
      "Every render is measured against the exact image of the true surface: each pixel's samples ray cast to the "
      "analytic shape and shaded with the very formulas the rasterizers run, so a render differs from it only by "
      "its geometry and where it evaluates lighting (per triangle: flat, per vertex: Gouraud, per pixel: Phong).",
      "PSNR, RMSE and SSIM compare display-encoded values in [0, 1] (after the scene's tone mapping and sRGB "
      "encoding; PSNR peak 1). SSIM: Wang et al. 2004 on luma, 11x11 Gaussian window (sigma 1.5), K1 = 0.01, "
      "K2 = 0.03, shown with as many digits as it takes to tell values apart. FLIP: LDR-FLIP (Andersson et al. "
      "2020) at 67 pixels per degree, the mean of its per-pixel map, 0 for identical images. The silhouette band: "
      "pixels within 2 px of a coverage edge of the exact image or of a crease of its surface (its normal turning by "
      "over 30 degrees between neighbouring pixels: the cube's edges, where a pixel centre may go to either face); "
      "the interior: covered pixels outside it. "
      "Highlight: the peak linear luminance (before tone mapping) and the centroid of the pixels within 1% of it.",
      "Cost: wall clock and CPU time (all threads of the process) of a whole render call, medians of " +
          std::to_string(std::max(1, config.timingRepeats)) +
          " frames; GL renders include the read-back, so the frame is finished." +
          (gpuTimerIsMeaningful(info.glRenderer) || info.glRenderer.empty()
               ? std::string()
               : " The GL backend runs on " + info.glRenderer +
                     ", whose timer query measures command recording rather than its rasterizer threads' work, so "
                     "no GPU time is shown."),
      "Quality stated for the findings: 40 dB PSNR, inside the silhouette (the shading) and over the whole image "
      "(with the outline); a cheapest algorithm is the one whose first level reaching it costs the least CPU time "
      "per frame on that backend. The findings compare CPU time, the work a frame takes: on a shared machine it "
      "varies far less than the wall clock, which the tables show beside it."};
  const std::vector<Line> lines = linesOf(
      results, [&](const CellResult& r) { return algorithmLabel(r.cell, config); }, trianglesOf);

  struct Verdict {
    int yes = 0, no = 0;
    std::vector<std::string> evidence;
  };
  std::map<std::string, Verdict> claims;

  for (const std::string& subject : subjectsOf(results)) {
    SubjectReport s;
    s.subject = subject;
    const render::BackendKind eb = errorBackend(config, results, subject);
    std::vector<const Line*> err;
    std::set<std::uint64_t> levelSet;
    for (const Line& l : lines)
      if (l.subject == subject) {
        if (l.backend == eb) err.push_back(&l);
        for (const CellResult* c : l.cells) levelSet.insert(c->cell.triangles);
      }
    const std::vector<std::uint64_t> levels(levelSet.begin(), levelSet.end());
    double thesis = double(levels.front());
    for (std::uint64_t t : levels)
      if (std::abs(std::log(double(t) / kThesisTriangles)) < std::abs(std::log(thesis / kThesisTriangles)))
        thesis = double(t);
    s.notes.push_back("Error numbers are the " + std::string(render::toString(eb)) + " renders'; " +
                      std::to_string(levels.size()) + " tessellation levels from " +
                      humanCount(double(levels.front())) + " to " + humanCount(double(levels.back())) + " triangles.");

    // Summary.
    Table summary;
    summary.name = "summary";
    summary.caption = "per algorithm (" + std::string(render::toString(eb)) + " errors); highlight at " +
                      humanCount(thesis) + " triangles, the rest at the most";
    summary.header = {
        "algorithm", "tris for 40 dB", "tris for 40 dB inside", "PSNR at fewest",  "PSNR at most",      "interior PSNR",
        "band PSNR", "SSIM inside",    "FLIP inside",           "highlight error", "highlight shift px"};
    for (render::BackendKind b : config.backends) {
      summary.header.push_back(std::string(render::toString(b)) + " wall ms");
      summary.header.push_back(std::string(render::toString(b)) + " CPU ms");
    }
    for (const Line* l : err) {
      const std::optional<double> reach = trianglesToReach(curve(*l, trianglesOf, psnrAll), kPsnrTarget);
      const std::optional<double> inside = trianglesToReach(curve(*l, trianglesOf, psnrInterior), kPsnrTarget);
      const CellResult& most = *l->cells.back();
      const CellResult& at = *nearest(*l, thesis);
      TableRow row;
      row.cells = {l->label,
                   reach ? humanCount(*reach) : "never",
                   inside ? humanCount(*inside) : "never",
                   dbText(l->first().metrics.all.psnr),
                   dbText(most.metrics.all.psnr),
                   dbText(most.metrics.interior.psnr),
                   dbText(most.metrics.silhouette.psnr),
                   ssimText(most.metrics.interior.ssim),
                   fmt("%.4f", most.metrics.interior.flip),
                   fmt("%+.1f%%", 100.0 * at.metrics.interior.peakError),
                   fmt("%.1f", at.metrics.interior.peakShift)};
      for (render::BackendKind b : config.backends) {
        const Line* o = nullptr;
        for (const Line& x : lines)
          if (x.subject == subject && x.label == l->label && x.backend == b) o = &x;
        row.cells.push_back(o ? msText(o->cells.back()->wallMilliseconds) : "-");
        row.cells.push_back(o ? msText(o->cells.back()->cpuMilliseconds) : "-");
      }
      row.data = {{"algorithm", l->label},
                  {"reach", reach ? fmt("%.6g", *reach) : "never"},
                  {"reach-interior", inside ? fmt("%.6g", *inside) : "never"}};
      summary.rows.push_back(std::move(row));
    }
    s.tables.push_back(std::move(summary));

    // The cheapest to the stated quality, per backend.
    Table cheapest;
    cheapest.name = "cheapest";
    cheapest.caption = "the first level reaching 40 dB, per backend, and what a frame costs there";
    cheapest.header = {"algorithm", "backend", "quality", "triangles", "PSNR there", "wall ms", "CPU ms"};
    for (const auto& [quality, psnr, words] : {std::tuple<const char*, double (*)(const CellResult&), const char*>{
                                                   "interior", psnrInterior, "inside the silhouette"},
                                               std::tuple<const char*, double (*)(const CellResult&), const char*>{
                                                   "all", psnrAll, "over the whole image"}}) {
      for (render::BackendKind b : config.backends) {
        const CellResult* best = nullptr;
        const Line* bestLine = nullptr;
        std::vector<std::string> others;
        double bestDb = -1.0;
        const Line* bestDbLine = nullptr;
        for (const Line& l : lines) {
          if (l.subject != subject || l.backend != b) continue;
          for (const CellResult* c : l.cells)
            if (psnr(*c) > bestDb) bestDb = psnr(*c), bestDbLine = &l;
          const CellResult* c = firstReaching(l, psnr, kPsnrTarget);
          TableRow row;
          row.cells = {l.label,
                       std::string(render::toString(b)),
                       quality,
                       c ? humanCount(double(c->cell.triangles)) : "never",
                       c ? dbText(psnr(*c)) : "-",
                       c ? msText(c->wallMilliseconds) : "-",
                       c ? msText(c->cpuMilliseconds) : "-"};
          row.data = {{"algorithm", l.label},
                      {"backend", std::string(render::toString(b))},
                      {"quality", quality},
                      {"triangles", c ? std::to_string(c->cell.triangles) : "never"},
                      {"cpu-ms", c ? fmt("%.6g", c->cpuMilliseconds) : "never"}};
          cheapest.rows.push_back(std::move(row));
          if (!c) continue;
          if (!best || c->cpuMilliseconds < best->cpuMilliseconds) best = c, bestLine = &l;
        }
        if (!bestDbLine) continue;
        Finding f;
        f.data = {{"finding", "cheapest"},
                  {"subject", subject},
                  {"backend", std::string(render::toString(b))},
                  {"quality", quality}};
        if (!best) {
          f.text = subject + " on " + std::string(render::toString(b)) + ": nothing reaches 40 dB " + words +
                   " up to " + humanCount(double(levels.back())) + " triangles (best: " + bestDbLine->label + ", " +
                   dbText(bestDb) + " dB).";
          f.data.emplace_back("algorithm", "none");
        } else {
          for (const Line& l : lines) {
            if (l.subject != subject || l.backend != b || &l == bestLine) continue;
            const CellResult* c = firstReaching(l, psnr, kPsnrTarget);
            others.push_back(c ? l.label + " " + humanCount(double(c->cell.triangles)) + " triangles, " +
                                     msText(c->cpuMilliseconds) + " ms"
                               : l.label + " never");
          }
          std::string rest;
          for (const std::string& o : others) rest += (rest.empty() ? "" : "; ") + o;
          f.text = subject + " on " + std::string(render::toString(b)) + ": the cheapest way to 40 dB " + words +
                   " is " + bestLine->label + " at " + humanCount(double(best->cell.triangles)) + " triangles, " +
                   msText(best->cpuMilliseconds) + " ms of CPU time a frame (" + rest + ").";
          f.data.emplace_back("algorithm", bestLine->label);
          f.data.emplace_back("triangles", std::to_string(best->cell.triangles));
          f.data.emplace_back("cpu-ms", fmt("%.6g", best->cpuMilliseconds));
        }
        out.findings.push_back(std::move(f));
      }
    }
    s.tables.push_back(std::move(cheapest));

    // Where the error is.
    Table origin;
    origin.name = "error-origin";
    origin.caption = "share of the squared error over covered pixels that lies in the silhouette band";
    origin.header = {"algorithm"};
    for (std::uint64_t t : levels) origin.header.push_back(humanCount(double(t)) + " tris");
    for (const Line* l : err) {
      TableRow row;
      row.cells = {l->label};
      row.data = {{"algorithm", l->label}};
      for (std::uint64_t t : levels) {
        const auto it =
            std::find_if(l->cells.begin(), l->cells.end(), [&](const CellResult* c) { return c->cell.triangles == t; });
        const double share = it == l->cells.end() ? kNaN : silhouetteShare(**it);
        row.cells.push_back(percentText(share));
        row.data.emplace_back("share-" + std::to_string(t), fmt("%.6g", share));
      }
      origin.rows.push_back(std::move(row));
    }
    if (!err.empty()) {
      const double band = double(err.front()->cells.back()->metrics.silhouette.pixels);
      const double covered = band + double(err.front()->cells.back()->metrics.interior.pixels);
      for (double at : {thesis, double(levels.back())}) {
        if (at == thesis && levels.size() == 1) continue;
        std::string list, shares;
        for (const Line* l : err) {
          const CellResult& c = *nearest(*l, at);
          list += (list.empty() ? "" : ", ") + percentText(silhouetteShare(c)) + " of " + l->label + "'s";
          shares += (shares.empty() ? "" : ";") + l->label + "=" + fmt("%.6g", silhouetteShare(c));
        }
        out.findings.push_back(
            {subject + " at " + humanCount(at) + " triangles: the silhouette band (" +
                 percentText(band / std::max(1.0, covered)) + " of the covered pixels) holds " + list +
                 " squared error; the rest is inside.",
             {{"finding", "error-origin"}, {"subject", subject}, {"triangles", fmt("%.0f", at)}, {"shares", shares}}});
      }
    }
    s.tables.push_back(std::move(origin));

    // Per pixel against per vertex.
    Table cost;
    cost.name = "cost-ratio";
    cost.caption = "phong (per pixel) over gouraud (per vertex) shading, CPU time per frame";
    cost.header = {"algorithm", "backend", "triangles", "phong CPU ms", "gouraud CPU ms", "phong / gouraud"};
    for (render::BackendKind b : config.backends) {
      for (const Line& g : lines) {
        if (g.subject != subject || g.backend != b || shadingOf(g) != "gouraud") continue;
        const Line* p = partner(lines, g, "phong");
        if (!p) continue;
        const CostRatio r = costRatio(*p, g);
        for (const glm::dvec2& q : r.ratios) {
          const auto at = [&](const Line& l) {
            for (const CellResult* c : l.cells)
              if (double(c->cell.triangles) == q.x) return c->cpuMilliseconds;
            return kNaN;
          };
          cost.rows.push_back({{p->label + " / " + g.label, std::string(render::toString(b)), humanCount(q.x),
                                msText(at(*p)), msText(at(g)), fmt("%.2f", q.y)},
                               {{"backend", std::string(render::toString(b))},
                                {"triangles", fmt("%.0f", q.x)},
                                {"ratio", fmt("%.6g", q.y)}}});
        }
        if (r.ratios.empty()) continue;
        const std::string on = std::string(render::toString(b));
        std::string text = subject + " on " + on + ": " + p->label + " costs " + ratioText(r.ratios.front().y) + " " +
                           g.label + "'s CPU time at " + humanCount(r.ratios.front().x) + " triangles and " +
                           ratioText(r.ratios.back().y) + " at " + humanCount(r.ratios.back().x);
        std::string crossover = "none";
        if (!r.crossover) text += "; per-pixel lighting stays the dearer one throughout.";
        else if (*r.crossover == 0.0) text += "; per-pixel lighting is the cheaper one throughout.", crossover = "0";
        else {
          text += "; per-pixel lighting is the cheaper one from about " + humanCount(*r.crossover) + " triangles on.";
          crossover = fmt("%.6g", *r.crossover);
        }
        out.findings.push_back({text,
                                {{"finding", "crossover"},
                                 {"subject", subject},
                                 {"backend", on},
                                 {"crossover", crossover},
                                 {"ratio-first", fmt("%.6g", r.ratios.front().y)},
                                 {"ratio-last", fmt("%.6g", r.ratios.back().y)}}});
        Verdict& v = claims["cost"];
        const bool always =
            std::all_of(r.ratios.begin(), r.ratios.end(), [](const glm::dvec2& q) { return q.y > 1.0; });
        (always ? v.yes : v.no) += 1;
        v.evidence.push_back(subject + " " + on + ": " + ratioText(r.ratios.front().y) + " at " +
                             humanCount(r.ratios.front().x) + ", " + ratioText(r.ratios.back().y) + " at " +
                             humanCount(r.ratios.back().x) +
                             (r.crossover && *r.crossover > 0.0 ? ", cheaper from ~" + humanCount(*r.crossover) : ""));
        break;  // the first model's pair stands for the backend
      }
    }
    s.tables.push_back(std::move(cost));

    // Convergence orders.
    if (levels.size() >= 3) {
      std::string orders, text;
      for (const Line* l : err) {
        const double p = convergenceOrder(*l);
        if (!std::isfinite(p)) continue;
        orders += (orders.empty() ? "" : ";") + l->label + "=" + fmt("%.3g", p);
        text += (text.empty() ? "" : ", ") + l->label + " h^" + fmt("%.2f", p);
      }
      if (!text.empty())
        out.findings.push_back(
            {subject + ": the error inside falls as " + text +
                 " (h the triangles' size, ~ triangles^-1/2; least squares over the levels below 90 dB).",
             {{"finding", "convergence"}, {"subject", subject}, {"orders", orders}}});
    }

    // Claims of the thesis, from this subject's numbers.
    for (const Line* f : err) {
      if (shadingOf(*f) != "flat") continue;
      bool worse = true;
      std::string against;
      for (const char* smooth : {"gouraud", "phong"}) {
        for (const Line& o : lines) {
          if (o.subject != subject || o.backend != eb || shadingOf(o) != smooth) continue;
          if (!variantOf(o).empty() && !variantOf(*f).empty() && variantOf(o).rfind(variantOf(*f), 0) != 0) continue;
          for (const CellResult* c : f->cells)
            for (const CellResult* d : o.cells)
              if (c->cell.triangles == d->cell.triangles && !(c->metrics.interior.psnr < d->metrics.interior.psnr))
                worse = false;
        }
      }
      const double pf = convergenceOrder(*f);
      const std::optional<double> reach = trianglesToReach(curve(*f, trianglesOf, psnrInterior), kPsnrTarget);
      Verdict& v = claims["facets"];
      (worse ? v.yes : v.no) += 1;
      v.evidence.push_back(
          subject + ": " + f->label +
          (worse ? " has the lowest interior PSNR at every level" : " is not the worst at every level") +
          (std::isfinite(pf) ? ", error order " + fmt("%.2f", pf) : "") +
          (reach ? ", 40 dB inside at " + humanCount(*reach) : ", never 40 dB inside"));
      break;
    }
    for (const Line* g : err) {
      if (shadingOf(*g) != "gouraud") continue;
      const Line* p = partner(lines, *g, "phong");
      const CellResult* worst = nullptr;
      for (const CellResult* c : g->cells)
        if (double(c->cell.triangles) <= 2.0 * kThesisTriangles && c->metrics.interior.peakReference > 0.0 &&
            (!worst || std::abs(c->metrics.interior.peakError) > std::abs(worst->metrics.interior.peakError)))
          worst = c;
      if (worst) {
        const bool misses =
            std::abs(worst->metrics.interior.peakError) > 0.05 || worst->metrics.interior.peakShift > 2.0;
        Verdict& v = claims["gouraud-highlight"];
        (misses ? v.yes : v.no) += 1;
        v.evidence.push_back(subject + ": " + g->label + " at " + humanCount(double(worst->cell.triangles)) +
                             " triangles: peak " + fmt("%+.1f%%", 100.0 * worst->metrics.interior.peakError) + ", " +
                             fmt("%.1f", worst->metrics.interior.peakShift) + " px off");
      }
      if (p) {
        double maxErr = 0.0, maxShift = 0.0;
        std::uint64_t at = 0;
        for (const CellResult* c : p->cells) {
          if (!(c->metrics.interior.peakReference > 0.0)) continue;
          if (std::abs(c->metrics.interior.peakError) >= maxErr)
            maxErr = std::abs(c->metrics.interior.peakError), at = c->cell.triangles;
          maxShift = std::max(maxShift, c->metrics.interior.peakShift);
        }
        const bool right = maxErr <= 0.02 && maxShift <= 1.5;
        Verdict& v = claims["phong-highlight"];
        (right ? v.yes : v.no) += 1;
        v.evidence.push_back(subject + ": " + p->label + "'s peak within " + fmt("%.1f%%", 100.0 * maxErr) +
                             " (worst at " + humanCount(double(at)) + ") and " + fmt("%.1f", maxShift) +
                             " px at every level");
      }
      break;
    }
    const auto pairClaim = [&](const char* name, auto select, const char* what) {
      // Lines of one subject differing only in the axis `select` picks out: the largest
      // interior PSNR loss of the approximation against the better choice.
      for (const Line* a : err) {
        const Line* b = select(*a);
        if (!b) continue;
        double worst = 0.0;
        std::uint64_t at = 0;
        for (const CellResult* c : a->cells)
          for (const CellResult* d : b->cells)
            if (c->cell.triangles == d->cell.triangles && std::isfinite(d->metrics.interior.psnr) &&
                d->metrics.interior.psnr - c->metrics.interior.psnr > worst)
              worst = d->metrics.interior.psnr - c->metrics.interior.psnr, at = c->cell.triangles;
        Verdict& v = claims[name];
        (worst <= 1.0 ? v.yes : v.no) += 1;
        v.evidence.push_back(subject + ": " + a->label + " at most " + fmt("%.1f", worst) + " dB below " + b->label +
                             " inside" + (at ? " (at " + humanCount(double(at)) + " triangles)" : "") + what);
      }
    };
    pairClaim(
        "mean-normals",
        [&](const Line& a) -> const Line* {
          if (!a.first().cell.normals || *a.first().cell.normals != scene::NormalMode::Mean) return nullptr;
          for (const Line* o : err)
            if (o->first().cell.normals == scene::NormalMode::Analytic &&
                o->first().cell.shading == a.first().cell.shading && o->first().cell.model == a.first().cell.model &&
                o->first().cell.interpolation == a.first().cell.interpolation)
              return o;
          return nullptr;
        },
        "");
    pairClaim(
        "screen",
        [&](const Line& a) -> const Line* {
          if (a.first().cell.interpolation != scene::Interpolation::Screen) return nullptr;
          for (const Line* o : err)
            if (o->first().cell.interpolation == scene::Interpolation::Perspective &&
                o->first().cell.shading == a.first().cell.shading && o->first().cell.model == a.first().cell.model &&
                o->first().cell.normals == a.first().cell.normals)
              return o;
          return nullptr;
        },
        "");

    // Plots and images.
    if (levels.size() >= 2) {
      const std::string on = " (" + std::string(render::toString(eb)) + " renders)";
      const auto errorPlot = [&](const std::string& name, const std::string& title, const std::string& yLabel,
                                 double (*value)(const CellResult&), std::optional<double> guide) {
        Plot p;
        p.title = subject + ": " + title + on;
        p.xLabel = "triangles";
        p.yLabel = yLabel;
        for (const Line* l : err) p.series.push_back({l->label, curve(*l, trianglesOf, value)});
        p.guideY = guide;
        if (guide && *guide == kPsnrTarget) p.guideLabel = "40 dB";
        s.plots.push_back({name, p});
      };
      errorPlot("psnr", "PSNR, whole image", "PSNR (dB)", psnrAll, kPsnrTarget);
      errorPlot("psnr-interior", "PSNR, interior", "PSNR (dB)", psnrInterior, kPsnrTarget);
      errorPlot("psnr-silhouette", "PSNR, silhouette band", "PSNR (dB)", psnrSilhouette, std::nullopt);
      errorPlot(
          "highlight", "highlight peak error, interior", "peak luminance error (%)",
          [](const CellResult& c) { return 100.0 * c.metrics.interior.peakError; }, 0.0);
      errorPlot("flip-interior", "mean FLIP, interior", "FLIP", flipInterior, std::nullopt);
      s.plots.back().plot.logY = true;
      for (NamedPlot& p : timePlots(subject, lines, info, "triangles", true, trianglesOf))
        s.plots.push_back(std::move(p));
    }
    ImageGrid grid;
    grid.caption = "renders (" + std::string(render::toString(eb)) + ") above their error maps";
    std::vector<std::uint64_t> columns;
    const std::size_t shown = std::min<std::size_t>(levels.size(), 6);
    for (std::size_t k = 0; k < shown; ++k)
      columns.push_back(
          levels[shown == 1 ? 0 : std::size_t(std::lround(double(k) * double(levels.size() - 1) / double(shown - 1)))]);
    for (std::uint64_t t : columns) grid.columns.push_back(humanCount(double(t)) + " tris");
    for (const Line* l : err) {
      if (l->first().cell.model != err.front()->first().cell.model ||
          l->first().cell.material != err.front()->first().cell.material)
        continue;
      grid.rowLabels.push_back(l->label);
      std::vector<const CellResult*> row;
      for (std::uint64_t t : columns) {
        const auto it =
            std::find_if(l->cells.begin(), l->cells.end(), [&](const CellResult* c) { return c->cell.triangles == t; });
        row.push_back(it == l->cells.end() ? nullptr : *it);
      }
      grid.cells.push_back(row);
    }
    if (!err.empty()) {
      grid.reference = "images/" +
                       referenceStem(subject, err.front()->first().cell.model, err.front()->first().cell.material) +
                       ".png";
      s.grids.push_back(std::move(grid));
    }
    out.subjects.push_back(std::move(s));
  }

  const auto claim = [&](const std::string& key, const std::string& text, const std::string& notMeasured) {
    const auto it = claims.find(key);
    Claim c;
    c.claim = text;
    if (it == claims.end()) {
      c.verdict = "not measured";
      c.evidence = notMeasured;
    } else {
      c.verdict = it->second.no == 0 ? "confirmed" : it->second.yes == 0 ? "not confirmed" : "partly";
      for (const std::string& e : it->second.evidence) c.evidence += (c.evidence.empty() ? "" : "; ") + e;
    }
    c.data = {{"claim", key}};
    out.claims.push_back(std::move(c));
  };
  claim("facets",
        "Flat shading shows the facets; smooth shading hides them (flat has the largest error inside at every level)",
        "needs flat and a smooth shading");
  claim("gouraud-highlight",
        "Gouraud shading misses or smears highlights that fall inside a polygon (peak off by over 5% or 2 px at up to "
        "1k triangles)",
        "needs gouraud at coarse levels");
  claim("phong-highlight",
        "Phong shading renders the highlight right at any tessellation (peak within 2% and 1.5 px at every level)",
        "needs gouraud and phong");
  claim("cost",
        "Phong shading costs more than Gouraud shading (per-pixel over per-vertex CPU time above 1 at every level)",
        "needs gouraud and phong");
  claim("mean-normals",
        "The mean of the adjacent face normals (thesis eq. 4-12) approximates the surface normal (within 1 dB of the "
        "analytic normals inside)",
        "run with --normals analytic,mean, or --sweep normals");
  claim("screen",
        "Bilinear screen-space interpolation (thesis eqs. 4-17..4-23) is adequate (within 1 dB of perspective-correct "
        "inside)",
        "run with --interpolation perspective,screen");
  return out;
}

}  // namespace shadelab::lab
