// The reports of the shadows, lights, normals and environment sweeps: findings computed from the run,
// claims of the field checked against it.
#include <shadelab/lab/environment_sweep.h>
#include <shadelab/lab/report_content.h>
#include <shadelab/lab/sweep_plan.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

namespace shadelab::lab {

namespace {

struct Tally {
  int yes = 0, no = 0;
  std::vector<std::string> evidence;
  void add(bool ok, const std::string& e) {
    (ok ? yes : no) += 1;
    evidence.push_back(e);
  }
};

Claim verdict(const std::string& key, const std::string& claim, const std::map<std::string, Tally>& tallies,
              const std::string& notMeasured) {
  Claim c;
  c.claim = claim;
  c.data = {{"claim", key}};
  const auto it = tallies.find(key);
  if (it == tallies.end() || it->second.yes + it->second.no == 0) {
    c.verdict = "not measured";
    c.evidence = notMeasured;
    return c;
  }
  c.verdict = it->second.no == 0 ? "confirmed" : it->second.yes == 0 ? "not confirmed" : "partly";
  for (const std::string& e : it->second.evidence) c.evidence += (c.evidence.empty() ? "" : "; ") + e;
  return c;
}

std::string backendName(render::BackendKind b) { return std::string(render::toString(b)); }

// The lines of `subject` on backend `b`.
std::vector<const Line*> on(const std::vector<Line>& lines, const std::string& subject, render::BackendKind b) {
  std::vector<const Line*> out;
  for (const Line& l : lines)
    if (l.subject == subject && l.backend == b) out.push_back(&l);
  return out;
}

const CellResult* cellAt(const Line& l, double (*x)(const CellResult&), double value) {
  for (const CellResult* c : l.cells)
    if (x(*c) == value) return c;
  return nullptr;
}

Plot linePlot(const std::string& title, const std::string& xLabel, const std::string& yLabel,
              const std::vector<const Line*>& lines, double (*x)(const CellResult&), double (*y)(const CellResult&),
              bool logY, bool withBackend) {
  Plot p;
  p.title = title;
  p.xLabel = xLabel;
  p.yLabel = yLabel;
  p.logY = logY;
  for (const Line* l : lines)
    p.series.push_back({withBackend ? l->label + " " + backendName(l->backend) : l->label, curve(*l, x, y)});
  return p;
}

// ---- shadows ---------------------------------------------------------------------------

double mapOf(const CellResult& c) { return std::stod(c.cell.variantValue("map")); }
double iouOf(const CellResult& c) { return c.measure("iou"); }
double penumbraErrorOf(const CellResult& c) { return c.measure("penumbra_px") - c.measure("penumbra_reference_px"); }
double acneOf(const CellResult& c) { return 100.0 * c.measure("acne"); }
double peterPanningOf(const CellResult& c) { return 100.0 * c.measure("peter_panning"); }

// The stated quality: a shadow a viewer takes for the exact one.
bool goodShadow(const CellResult& c) {
  return c.measure("iou") >= 0.95 && std::abs(penumbraErrorOf(c)) <= 1.0 && c.measure("acne") <= 0.001 &&
         c.measure("peter_panning") <= 0.02;
}

std::string settingOf(const CellResult& c) {
  return c.cell.variantValue("filter") + " " + c.cell.variantValue("map") + " " + c.cell.variantValue("bias");
}

}  // namespace

ReportContent shadowReport(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info) {
  ReportContent out;
  out.title = "shadelab compare --sweep shadows";
  out.method = {
      "Each subject has one shadow-casting light; every cell sets its filter (hard, PCF of N x N texels, PCSS), its "
      "map "
      "size and its bias settings (none: constant bias, slope bias and normal offset all 0, leaving only the lookup's "
      "receiver-plane term of docs/shadows.md; constant: the default constant depth bias alone; default: constant and "
      "slope-scaled bias with normal offset, shadelab's defaults; large: ten times the constant bias, twice the slope "
      "bias and offset).",
      "The exact shadow: the light as the area light PCSS models (a sphere of radius light_size), its visibility ray "
      "cast from the point each pixel centre sees against the analytic shapes, " +
          std::to_string(config.shadowLightSamples * config.shadowLightSamples) +
          " stratified rays. A render's visibility is read from three renders of its backend: with the shadow (S), "
          "without it (U) and without the light (U0), v = (S - U0) / (U - U0), where the light reaches the surface "
          "(n . l > 0.1). The reference image is U0 + v_exact (U - U0): PSNR, SSIM and FLIP measure the shadow alone.",
      "Measures: shadow IoU (v < 0.5 in both); penumbra width, the pixels with 0.1 < v < 0.9 over the length of the "
      "shadow's outline, against the exact one's; acne, the reference-lit pixels (v >= 0.95) the render darkens by "
      "more than 0.25; peter-panning, the pixels in the exact umbra within a quarter of the occluder's size of it "
      "(near contact) that the render lightens by more than 0.25. Cost: wall clock and CPU time of a frame, shadow "
      "maps included, medians of " +
          std::to_string(std::max(1, config.timingRepeats)) +
          " frames; the findings "
          "compare CPU time, which a shared machine disturbs far less than the wall clock.",
      "Quality stated for the findings: IoU at least 0.95, penumbra within 1 px of the exact one's width, acne on at "
      "most 0.1% of the lit pixels and peter-panning on at most 2% of the contact pixels (about 2 pixels at 256 px)."};
  SweepConfig noMap = config;
  noMap.shadowMapSizes = {0};
  const std::vector<Line> lines = linesOf(
      results, [&](const CellResult& r) { return algorithmLabel(r.cell, noMap); }, mapOf);
  std::map<std::string, Tally> tallies;
  for (const std::string& subject : subjectsOf(results)) {
    SubjectReport s;
    s.subject = subject;
    const render::BackendKind eb = errorBackend(config, results, subject);
    const std::vector<const Line*> err = on(lines, subject, eb);
    double referenceWidth = kNaN;
    for (const CellResult& r : results)
      if (r.cell.subject == subject) referenceWidth = r.measure("penumbra_reference_px");
    s.notes.push_back("The exact penumbra here is " + fmt("%.2f", referenceWidth) + " px wide; measures are the " +
                      backendName(eb) + " renders'.");
    Table t;
    t.name = "summary";
    t.caption = "every setting (" + backendName(eb) + " measures)";
    t.header = {"filter", "map",           "bias",          "IoU",         "penumbra px", "penumbra error px",
                "acne",   "peter-panning", "interior PSNR", "FLIP inside", "good"};
    for (render::BackendKind b : config.backends) {
      t.header.push_back(backendName(b) + " wall ms");
      t.header.push_back(backendName(b) + " CPU ms");
    }
    for (const Line* l : err)
      for (const CellResult* c : l->cells) {
        TableRow row;
        row.cells = {c->cell.variantValue("filter"),         c->cell.variantValue("map"),
                     c->cell.variantValue("bias"),           fmt("%.3f", iouOf(*c)),
                     fmt("%.2f", c->measure("penumbra_px")), fmt("%+.2f", penumbraErrorOf(*c)),
                     percentText(c->measure("acne")),        percentText(c->measure("peter_panning")),
                     dbText(c->metrics.interior.psnr),       fmt("%.4f", c->metrics.interior.flip),
                     goodShadow(*c) ? "yes" : "no"};
        row.data = {{"filter", c->cell.variantValue("filter")},
                    {"map", c->cell.variantValue("map")},
                    {"bias", c->cell.variantValue("bias")},
                    {"iou", fmt("%.6g", iouOf(*c))},
                    {"penumbra-error", fmt("%.6g", penumbraErrorOf(*c))},
                    {"acne", fmt("%.6g", c->measure("acne"))},
                    {"peter-panning", fmt("%.6g", c->measure("peter_panning"))},
                    {"good", goodShadow(*c) ? "yes" : "no"}};
        for (render::BackendKind b : config.backends) {
          const CellResult* o = nullptr;
          for (const CellResult& r : results)
            if (r.cell.subject == subject && r.cell.backend == b && settingOf(r) == settingOf(*c) &&
                r.cell.shading == c->cell.shading && r.cell.model == c->cell.model &&
                r.cell.material == c->cell.material)
              o = &r;
          row.cells.push_back(o ? msText(o->wallMilliseconds) : "-");
          row.cells.push_back(o ? msText(o->cpuMilliseconds) : "-");
          row.data.emplace_back("cpu-ms-" + backendName(b), o ? fmt("%.6g", o->cpuMilliseconds) : "-");
        }
        t.rows.push_back(std::move(row));
      }
    s.tables.push_back(std::move(t));

    // Cheapest good setting per backend, each judged on its own renders.
    for (render::BackendKind b : config.backends) {
      const CellResult* best = nullptr;
      const CellResult* closest = nullptr;
      for (const Line* l : on(lines, subject, b))
        for (const CellResult* c : l->cells) {
          if (goodShadow(*c) && (!best || c->cpuMilliseconds < best->cpuMilliseconds)) best = c;
          if (!closest ||
              iouOf(*c) - std::abs(penumbraErrorOf(*c)) > iouOf(*closest) - std::abs(penumbraErrorOf(*closest)))
            closest = c;
        }
      if (!closest) continue;
      Finding f;
      f.data = {{"finding", "cheapest"}, {"subject", subject}, {"backend", backendName(b)}};
      if (best) {
        f.text = subject + " on " + backendName(b) + ": the cheapest shadow of the stated quality is " +
                 settingOf(*best) + " (" + msText(best->cpuMilliseconds) + " ms of CPU time a frame; IoU " +
                 fmt("%.3f", iouOf(*best)) + ", penumbra " + fmt("%+.2f", penumbraErrorOf(*best)) + " px off, acne " +
                 percentText(best->measure("acne")) + ", peter-panning " + percentText(best->measure("peter_panning")) +
                 ").";
        f.data.insert(f.data.end(), {{"setting", settingOf(*best)}, {"cpu-ms", fmt("%.6g", best->cpuMilliseconds)}});
      } else {
        f.text = subject + " on " + backendName(b) + ": no setting reaches the stated quality; the closest is " +
                 settingOf(*closest) + " (IoU " + fmt("%.3f", iouOf(*closest)) + ", penumbra " +
                 fmt("%+.2f", penumbraErrorOf(*closest)) + " px off, acne " + percentText(closest->measure("acne")) +
                 ", peter-panning " + percentText(closest->measure("peter_panning")) + ").";
        f.data.emplace_back("setting", "none");
      }
      out.findings.push_back(std::move(f));
    }

    // Bias: the mean and worst acne and peter-panning of each setting, over filters and maps.
    std::string acneText, leakText;
    std::map<std::string, std::pair<double, double>> meanOf;  // bias -> mean acne, mean peter-panning
    for (const std::string& bias : config.shadowBiases) {
      double acne = 0.0, leak = 0.0, acneSum = 0.0, leakSum = 0.0;
      int count = 0;
      for (const Line* l : err)
        for (const CellResult* c : l->cells)
          if (c->cell.variantValue("bias") == bias) {
            ++count;
            acne = std::max(acne, c->measure("acne"));
            leak = std::max(leak, c->measure("peter_panning"));
            acneSum += c->measure("acne");
            leakSum += c->measure("peter_panning");
          }
      if (count == 0) continue;
      meanOf[bias] = {acneSum / count, leakSum / count};
      acneText += (acneText.empty() ? "" : ", ") + bias + " " + percentText(acneSum / count) + " (worst " +
                  percentText(acne) + ")";
      leakText += (leakText.empty() ? "" : ", ") + bias + " " + percentText(leakSum / count) + " (worst " +
                  percentText(leak) + ")";
      if (bias == "none")
        tallies["acne"].add(acne > 0.001,
                            subject + ": without bias at most " + percentText(acne) + " of the lit pixels darkened");
    }
    if (meanOf.count("default") && meanOf.count("large")) {
      const auto [acneDefault, leakDefault] = meanOf.at("default");
      const auto [acneLarge, leakLarge] = meanOf.at("large");
      tallies["trade"].add(acneLarge <= acneDefault && leakLarge > leakDefault,
                           subject + ": large against default bias, acne " + percentText(acneLarge) + " vs " +
                               percentText(acneDefault) + ", peter-panning " + percentText(leakLarge) + " vs " +
                               percentText(leakDefault) + " (means)");
    }
    out.findings.push_back({subject + ": acne (of the lit pixels) per bias setting, mean over filters and maps: " +
                                acneText + "; peter-panning (of the contact pixels): " + leakText + ".",
                            {{"finding", "bias"}, {"subject", subject}}});

    // PCF's width in texels: its pixels shrink with the map.
    const int smallest = *std::min_element(config.shadowMapSizes.begin(), config.shadowMapSizes.end());
    for (const Line* l : err) {
      const std::string filter = l->first().cell.variantValue("filter");
      if (filter.rfind("pcf", 0) != 0 || filter == "pcf1") continue;
      const int big = *std::max_element(config.shadowMapSizes.begin(), config.shadowMapSizes.end());
      const CellResult* a = cellAt(*l, mapOf, double(smallest));
      const CellResult* b = cellAt(*l, mapOf, double(big));
      if (!a || !b || big < 4 * smallest || a->cell.variantValue("bias") != "default") continue;
      const double wa = a->measure("penumbra_px"), wb = b->measure("penumbra_px");
      tallies["pcf"].add(wb > 0.0 && wa / wb >= 2.0, subject + ": " + filter + " " + fmt("%.2f", wa) + " px at " +
                                                         std::to_string(smallest) + ", " + fmt("%.2f", wb) + " px at " +
                                                         std::to_string(big) + " texels");
    }

    // Penumbra width per filter at the largest map with the default (or first) bias.
    const int largest = *std::max_element(config.shadowMapSizes.begin(), config.shadowMapSizes.end());
    const std::string bias =
        std::find(config.shadowBiases.begin(), config.shadowBiases.end(), "default") != config.shadowBiases.end()
            ? "default"
            : config.shadowBiases.front();
    std::string widths;
    for (const Line* l : err) {
      const CellResult* c = cellAt(*l, mapOf, double(largest));
      if (!c || c->cell.variantValue("bias") != bias) continue;
      widths +=
          (widths.empty() ? "" : ", ") + c->cell.variantValue("filter") + " " + fmt("%.2f", c->measure("penumbra_px"));
      if (c->cell.variantValue("filter") == "pcss") {
        bool all = true;
        std::string per;
        for (const CellResult* d : l->cells)
          if (mapOf(*d) >= 1024.0) {
            all = all && std::abs(penumbraErrorOf(*d)) <= 1.0;
            per +=
                (per.empty() ? "" : ", ") + fmt("%+.2f", penumbraErrorOf(*d)) + " px at " + d->cell.variantValue("map");
          }
        if (!per.empty()) tallies["pcss"].add(all, subject + ": pcss " + per);
      }
    }
    if (!widths.empty())
      out.findings.push_back(
          {subject + ": penumbra widths at " + std::to_string(largest) + " texels with " + bias +
               " bias, in pixels: " + widths + " (exact: " + fmt("%.2f", referenceWidth) + ").",
           {{"finding", "penumbra"}, {"subject", subject}, {"reference", fmt("%.6g", referenceWidth)}}});

    if (config.shadowMapSizes.size() >= 2) {
      const std::string t = " (" + backendName(eb) + " renders)";
      s.plots.push_back({"iou", linePlot(subject + ": shadow IoU" + t, "shadow map texels per side", "IoU", err, mapOf,
                                         iouOf, false, false)});
      s.plots.push_back(
          {"penumbra", linePlot(subject + ": penumbra width error" + t, "shadow map texels per side",
                                "penumbra width - exact (px)", err, mapOf, penumbraErrorOf, false, false)});
      s.plots.back().plot.guideY = 0.0;
      s.plots.push_back({"acne", linePlot(subject + ": acne" + t, "shadow map texels per side",
                                          "lit pixels darkened (%)", err, mapOf, acneOf, false, false)});
      s.plots.push_back(
          {"peter-panning", linePlot(subject + ": peter-panning near contact" + t, "shadow map texels per side",
                                     "contact pixels lit (%)", err, mapOf, peterPanningOf, false, false)});
      for (NamedPlot& p : timePlots(subject, lines, info, "shadow map texels per side", true, mapOf))
        s.plots.push_back(std::move(p));
    }
    ImageGrid grid;
    grid.caption = "renders (" + backendName(eb) + ") above their error maps against the exact shadow";
    for (int m : config.shadowMapSizes) grid.columns.push_back(std::to_string(m) + " texels");
    for (const Line* l : err) {
      grid.rowLabels.push_back(l->label);
      std::vector<const CellResult*> row;
      for (int m : config.shadowMapSizes) row.push_back(cellAt(*l, mapOf, double(m)));
      grid.cells.push_back(row);
    }
    if (!err.empty()) {
      const Cell& c = err.front()->first().cell;
      grid.reference = "images/" +
                       stemOf("ref/" + subject + "/" + std::string(scene::toString(c.shading)) + "/" +
                              modelText(c.model) + "/" + materialText(c.material) + "/" + backendName(eb)) +
                       ".png";
      s.grids.push_back(std::move(grid));
    }
    out.subjects.push_back(std::move(s));
  }
  out.claims.push_back(verdict("acne", "Shadow maps without bias show acne (over 0.1% of the lit pixels darkened)",
                               tallies, "run with --biases none"));
  out.claims.push_back(
      verdict("trade", "A larger bias trades acne for peter-panning (less acne, more light leaking near contact)",
              tallies, "run with --biases default,large"));
  out.claims.push_back(verdict(
      "pcf", "PCF's penumbra is a fixed number of texels: it narrows as the map grows (2x or more over 4x the map)",
      tallies, "run with --filters pcf<N> and map sizes 4x apart"));
  out.claims.push_back(verdict("pcss",
                               "PCSS gives the area light's penumbra (within 1 px at maps of 1024 texels and more)",
                               tallies, "run with --filters pcss and a map of 1024 or more"));
  return out;
}

// ---- lights ----------------------------------------------------------------------------

namespace {

double lightsOf(const CellResult& c) { return std::stod(c.cell.variantValue("lights")); }

}  // namespace

ReportContent lightReport(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info) {
  ReportContent out;
  out.title = "shadelab compare --sweep lights";
  out.method = {
      "Each cell lights the subject with N point lights spread evenly over the cap within 60 degrees of the camera's "
      "direction, each with 1/N of the scene's key light intensity: the total light stays the same, its highlights "
      "multiply. References: the exact image with the same lights.",
      "Cost per light: the least-squares slope of the CPU time (the findings) and of the wall clock per frame over the "
      "light counts " +
          [&] {
            std::string s;
            for (int n : config.lightCounts) s += (s.empty() ? "" : ", ") + std::to_string(n);
            return s;
          }() +
          ", medians of " + std::to_string(std::max(1, config.timingRepeats)) + " frames."};
  std::set<std::uint64_t> levelSet;
  for (const CellResult& r : results) levelSet.insert(r.cell.triangles);
  const bool severalLevels = levelSet.size() > 1;
  const auto labelOf = [&](const CellResult& r) {
    return algorithmLabel(r.cell, config) + (severalLevels ? " " + humanCount(double(r.cell.triangles)) : "");
  };
  const std::vector<Line> lines = linesOf(results, labelOf, lightsOf);
  std::map<std::string, Tally> tallies;
  for (const std::string& subject : subjectsOf(results)) {
    SubjectReport s;
    s.subject = subject;
    const render::BackendKind eb = errorBackend(config, results, subject);
    Table cost;
    cost.name = "cost-per-light";
    cost.caption = "what a light costs per frame (least squares over the light counts)";
    cost.header = {"algorithm",    "backend",         "triangles", "wall ms, fewest lights", "wall ms, most lights",
                   "ms per light", "CPU ms per light"};
    std::map<std::string, std::map<std::string, double>> perLight;  // backend+triangles -> shading -> ms
    for (const Line& l : lines) {
      if (l.subject != subject) continue;
      const double slope = fitLine(curve(l, lightsOf, wallTime)).first,
                   cpuSlope = fitLine(curve(l, lightsOf, cpuTime)).first;
      cost.rows.push_back({{l.label, backendName(l.backend), std::to_string(l.first().cell.triangles),
                            msText(l.cells.front()->wallMilliseconds), msText(l.cells.back()->wallMilliseconds),
                            fmt("%.4f", slope), fmt("%.4f", cpuSlope)},
                           {{"algorithm", l.label},
                            {"backend", backendName(l.backend)},
                            {"triangles", std::to_string(l.first().cell.triangles)},
                            {"ms-per-light", fmt("%.6g", slope)},
                            {"cpu-ms-per-light", fmt("%.6g", cpuSlope)}}});
      perLight[backendName(l.backend) + " " + std::to_string(l.first().cell.triangles)]
              [std::string(scene::toString(l.first().cell.shading))] = cpuSlope;
    }
    s.tables.push_back(std::move(cost));
    for (const auto& [where, shadings] : perLight) {
      std::string list;
      for (const auto& [shading, ms] : shadings)
        list += (list.empty() ? "" : ", ") + shading + " " + fmt("%.3f", ms) + " ms";
      const std::size_t space = where.find(' ');
      out.findings.push_back({subject + " on " + where.substr(0, space) + " at " +
                                  humanCount(std::stod(where.substr(space + 1))) + " triangles: one more light costs " +
                                  list + " of CPU time per frame.",
                              {{"finding", "cost-per-light"},
                               {"subject", subject},
                               {"backend", where.substr(0, space)},
                               {"triangles", where.substr(space + 1)}}});
      if (shadings.count("gouraud") && shadings.count("phong"))
        tallies["vertex-scales"].add(shadings.at("gouraud") < shadings.at("phong"),
                                     subject + " " + where + " triangles: gouraud " +
                                         fmt("%.3f", shadings.at("gouraud")) + " vs phong " +
                                         fmt("%.3f", shadings.at("phong")) + " CPU ms per light");
    }

    Table err;
    err.name = "error-by-lights";
    err.caption = "interior PSNR (" + backendName(eb) + ") by the number of lights";
    err.header = {"algorithm", "triangles"};
    for (int n : config.lightCounts) err.header.push_back(std::to_string(n) + (n == 1 ? " light" : " lights"));
    for (const Line* l : on(lines, subject, eb)) {
      TableRow row;
      row.cells = {l->label, std::to_string(l->first().cell.triangles)};
      row.data = {{"algorithm", l->label}, {"triangles", std::to_string(l->first().cell.triangles)}};
      for (int n : config.lightCounts) {
        const CellResult* c = cellAt(*l, lightsOf, double(n));
        row.cells.push_back(c ? dbText(c->metrics.interior.psnr) : "-");
        row.data.emplace_back("psnr-" + std::to_string(n), c ? fmt("%.6g", c->metrics.interior.psnr) : "-");
      }
      err.rows.push_back(std::move(row));
      if (l->cells.size() < 2) continue;
      const CellResult& a = *l->cells.front();
      const CellResult& b = *l->cells.back();
      const double perDoubling = fitLine([&] {
                                   std::vector<glm::dvec2> p;
                                   for (const CellResult* c : l->cells)
                                     if (std::isfinite(c->metrics.interior.psnr))
                                       p.emplace_back(std::log2(lightsOf(*c)), c->metrics.interior.psnr);
                                   return p;
                                 }())
                                     .first;
      out.findings.push_back({subject + ": " + l->label +
                                  (severalLevels ? "" : " at " + humanCount(double(a.cell.triangles)) + " triangles") +
                                  ": interior PSNR " + dbText(a.metrics.interior.psnr) + " dB with " +
                                  fmt("%.0f", lightsOf(a)) + " light(s), " + dbText(b.metrics.interior.psnr) +
                                  " dB with " + fmt("%.0f", lightsOf(b)) + " (" + fmt("%+.2f", perDoubling) +
                                  " dB per doubling).",
                              {{"finding", "error-by-lights"},
                               {"subject", subject},
                               {"algorithm", l->label},
                               {"first", fmt("%.6g", a.metrics.interior.psnr)},
                               {"last", fmt("%.6g", b.metrics.interior.psnr)}}});
      if (a.cell.shading == scene::Shading::Gouraud)
        tallies["gouraud-grows"].add(b.metrics.interior.psnr < a.metrics.interior.psnr - 1.0,
                                     subject + " " + humanCount(double(a.cell.triangles)) +
                                         " triangles: " + dbText(a.metrics.interior.psnr) + " -> " +
                                         dbText(b.metrics.interior.psnr) + " dB inside");
    }
    s.tables.push_back(std::move(err));

    if (config.lightCounts.size() >= 2) {
      const std::vector<const Line*> e = on(lines, subject, eb);
      const std::string t = " (" + backendName(eb) + " renders)";
      s.plots.push_back({"psnr-interior", linePlot(subject + ": PSNR, interior" + t, "lights", "PSNR (dB)", e, lightsOf,
                                                   psnrInterior, false, false)});
      s.plots.push_back({"flip-interior", linePlot(subject + ": mean FLIP, interior" + t, "lights", "FLIP", e, lightsOf,
                                                   flipInterior, true, false)});
      for (NamedPlot& p : timePlots(subject, lines, info, "lights", true, lightsOf)) s.plots.push_back(std::move(p));
    }
    ImageGrid grid;
    grid.caption = "renders (" + backendName(eb) + ") above their error maps; the exact images in the first row";
    const std::uint64_t coarsest = *levelSet.begin();
    for (int n : config.lightCounts) grid.columns.push_back(std::to_string(n) + (n == 1 ? " light" : " lights"));
    for (const Line* l : on(lines, subject, eb)) {
      if (l->first().cell.triangles != coarsest) continue;
      grid.rowLabels.push_back(l->label);
      std::vector<const CellResult*> row;
      for (int n : config.lightCounts) row.push_back(cellAt(*l, lightsOf, double(n)));
      grid.cells.push_back(row);
      if (grid.columnReferences.empty())
        for (int n : config.lightCounts)
          grid.columnReferences.push_back("images/" +
                                          referenceStem(subject, l->first().cell.model, l->first().cell.material) +
                                          "_" + std::to_string(n) + "-lights.png");
    }
    if (!grid.rowLabels.empty()) s.grids.push_back(std::move(grid));
    out.subjects.push_back(std::move(s));
  }
  out.claims.push_back(verdict(
      "vertex-scales", "Per-vertex (Gouraud) lighting costs less per added light than per-pixel (Phong) lighting",
      tallies, "needs gouraud and phong"));
  out.claims.push_back(verdict(
      "gouraud-grows",
      "Gouraud shading's error grows with the number of lights (the total light held constant; over 1 dB lost inside "
      "from the fewest to the most)",
      tallies, "needs gouraud"));
  return out;
}

// ---- normals ---------------------------------------------------------------------------

namespace {

std::string weightingOf(const CellResult& c) {
  return c.cell.normals ? std::string(scene::toString(*c.cell.normals)) : "-";
}

}  // namespace

ReportContent normalReport(const SweepConfig& config, const std::vector<CellResult>& results, const ReportInfo& info) {
  ReportContent out;
  out.title = "shadelab compare --sweep normals";
  out.method = {
      "Vertex normals generated from each level's triangles (geometry/normals.h): mean (the plain mean of the adjacent "
      "face normals, thesis eq. 4-12), area-weighted, angle-weighted (Thurmer & Wuthrich 1998), each split where "
      "adjacent faces differ by more than the crease angle (180: never); analytic: the primitive's exact normals.",
      "Analytic shapes are measured against their exact ray-cast image. A mesh from a file has no analytic surface: "
      "its stand-in is the Loop subdivision limit surface of the file's welded triangles; level k is the mesh "
      "subdivided k times with its vertices moved onto that surface, and the reference is the next, finer level, "
      "shaded per pixel with the limit surface's exact normals at its vertices (CPU backend). Its subject's notes say "
      "which level that is."};
  const std::vector<Line> lines = linesOf(
      results, [&](const CellResult& r) { return algorithmLabel(r.cell, config); }, trianglesOf);
  std::map<std::string, Tally> tallies;
  const float widest = *std::max_element(config.creaseAngles.begin(), config.creaseAngles.end());
  char widestText[16];
  std::snprintf(widestText, sizeof widestText, "%g", double(widest));
  for (const std::string& subject : subjectsOf(results)) {
    SubjectReport s;
    s.subject = subject;
    const render::BackendKind eb = errorBackend(config, results, subject);
    const std::vector<const Line*> err = on(lines, subject, eb);
    std::set<std::uint64_t> levelSet;
    bool mesh = false;
    for (const Line* l : err)
      for (const CellResult* c : l->cells) {
        levelSet.insert(c->cell.triangles);
        mesh = mesh || c->cell.tessellation.rfind("loop ", 0) == 0;
      }
    const std::vector<std::uint64_t> levels(levelSet.begin(), levelSet.end());
    if (mesh)
      s.notes.push_back("No analytic surface: the reference is Loop level " + std::to_string(levels.size()) + " (" +
                        humanCount(double(levels.front()) * std::pow(4.0, double(levels.size()))) +
                        " triangles) on the limit surface with its exact normals, shaded per pixel.");
    Table t;
    t.name = "summary";
    t.caption = "interior PSNR (" + backendName(eb) + ") per level";
    t.header = {"algorithm", "tris for 40 dB inside"};
    for (std::uint64_t tri : levels) t.header.push_back(humanCount(double(tri)) + " tris");
    for (const Line* l : err) {
      const std::optional<double> reach = trianglesToReach(curve(*l, trianglesOf, psnrInterior), kPsnrTarget);
      TableRow row;
      row.cells = {l->label, reach ? humanCount(*reach) : "never"};
      row.data = {{"algorithm", l->label},
                  {"shading", std::string(scene::toString(l->first().cell.shading))},
                  {"normals", weightingOf(l->first())},
                  {"crease", l->first().cell.variantValue("crease")},
                  {"reach-interior", reach ? fmt("%.6g", *reach) : "never"}};
      for (std::uint64_t tri : levels) {
        const CellResult* c = cellAt(*l, trianglesOf, double(tri));
        row.cells.push_back(c ? dbText(c->metrics.interior.psnr) : "-");
        row.data.emplace_back("psnr-" + std::to_string(tri), c ? fmt("%.6g", c->metrics.interior.psnr) : "-");
      }
      t.rows.push_back(std::move(row));
    }
    s.tables.push_back(std::move(t));

    for (scene::Shading shading : config.shadings) {
      if (shading == scene::Shading::Flat) continue;
      const std::string sh(scene::toString(shading));
      // The weightings without splitting (the widest crease), and analytic where there is one.
      const auto find = [&](const std::string& weighting, const std::string& crease) -> const Line* {
        for (const Line* l : err)
          if (l->first().cell.shading == shading && weightingOf(l->first()) == weighting &&
              l->first().cell.variantValue("crease") == crease &&
              l->first().cell.model == err.front()->first().cell.model &&
              l->first().cell.material == err.front()->first().cell.material)
            return l;
        return nullptr;
      };
      std::vector<std::pair<std::string, const Line*>> weightings;
      for (const char* w : {"mean", "area", "angle"})
        if (const Line* l = find(w, widestText)) weightings.emplace_back(w, l);
      const Line* analytic = find("analytic", "-");
      if (!weightings.empty()) {
        std::string best, atFinest;
        std::map<std::string, int> wins;
        for (std::uint64_t tri : levels) {
          double top = -1e300;
          std::string who;
          for (const auto& [w, l] : weightings)
            if (const CellResult* c = cellAt(*l, trianglesOf, double(tri)); c && c->metrics.interior.psnr > top)
              top = c->metrics.interior.psnr, who = w;
          best += (best.empty() ? "" : ", ") + who;
          ++wins[who];
        }
        for (const auto& [w, l] : weightings)
          atFinest += (atFinest.empty() ? "" : ", ") + w + " " + dbText(l->cells.back()->metrics.interior.psnr);
        if (analytic) atFinest += ", analytic " + dbText(analytic->cells.back()->metrics.interior.psnr);
        out.findings.push_back(
            {subject + ", " + sh + " shading, crease " + widestText + ": the best weighting per level (" +
                 humanCount(double(levels.front())) + " to " + humanCount(double(levels.back())) + " triangles) is " +
                 best + "; at the finest level, interior PSNR " + atFinest + " dB.",
             {{"finding", "best-weighting"}, {"subject", subject}, {"shading", sh}, {"best", best}}});
        // Mean against the best available normals; angle against mean.
        const Line* mean = weightings.front().first == "mean" ? weightings.front().second : nullptr;
        const auto worstLoss = [&](const Line& a, const Line& b) {
          double loss = 0.0;
          for (const CellResult* c : a.cells)
            if (const CellResult* d = cellAt(b, trianglesOf, double(c->cell.triangles));
                d && std::isfinite(d->metrics.interior.psnr))
              loss = std::max(loss, d->metrics.interior.psnr - c->metrics.interior.psnr);
          return loss;
        };
        if (mean) {
          const Line* truth = analytic ? analytic : weightings.back().second;
          const double loss = worstLoss(*mean, *truth);
          tallies["mean"].add(loss <= 1.0, subject + " " + sh + ": mean at most " + fmt("%.1f", loss) + " dB below " +
                                               (analytic ? "analytic" : weightings.back().first));
          for (const auto& [w, l] : weightings)
            if (w == "angle") {
              const double angleLoss = worstLoss(*l, *mean);
              tallies["angle"].add(angleLoss <= 0.1,
                                   subject + " " + sh + ": angle at most " + fmt("%.2f", angleLoss) + " dB below mean");
            }
        }
      }
      // Crease angles against no splitting, for the angle weighting (or the last present).
      for (const char* w : {"angle", "area", "mean"}) {
        const Line* wide = find(w, widestText);
        if (!wide) continue;
        for (float crease : config.creaseAngles) {
          if (crease == widest) continue;
          char ct[16];
          std::snprintf(ct, sizeof ct, "%g", double(crease));
          const Line* l = find(w, ct);
          if (!l) continue;
          double lo = 1e300, hi = -1e300;
          for (const CellResult* c : l->cells)
            if (const CellResult* d = cellAt(*wide, trianglesOf, double(c->cell.triangles))) {
              const double delta = c->metrics.interior.psnr - d->metrics.interior.psnr;
              if (!std::isfinite(delta)) continue;
              lo = std::min(lo, delta);
              hi = std::max(hi, delta);
            }
          if (lo > hi) continue;
          out.findings.push_back({subject + ", " + sh + ", " + w + " weighting: crease " + ct + " instead of " +
                                      widestText + " changes the interior PSNR by " + fmt("%+.1f", lo) + " to " +
                                      fmt("%+.1f", hi) + " dB over the levels.",
                                  {{"finding", "crease"},
                                   {"subject", subject},
                                   {"shading", sh},
                                   {"crease", ct},
                                   {"delta-min", fmt("%.6g", lo)},
                                   {"delta-max", fmt("%.6g", hi)}}});
        }
        break;
      }
      if (levels.size() >= 2) {
        std::vector<const Line*> mine;
        for (const Line* l : err)
          if (l->first().cell.shading == shading) mine.push_back(l);
        s.plots.push_back(
            {"psnr-interior-" + sh, linePlot(subject + ": PSNR inside, " + sh + " shading (" + backendName(eb) + ")",
                                             "triangles", "PSNR (dB)", mine, trianglesOf, psnrInterior, false, false)});
        s.plots.back().plot.logX = true;
        s.plots.back().plot.guideY = kPsnrTarget;
        s.plots.back().plot.guideLabel = "40 dB";
      }
    }
    ImageGrid grid;
    grid.caption = "renders (" + backendName(eb) + ") above their error maps";
    for (std::uint64_t tri : levels) grid.columns.push_back(humanCount(double(tri)) + " tris");
    for (const Line* l : err) {
      if (l->first().cell.shading != config.shadings.front()) continue;
      grid.rowLabels.push_back(l->label);
      std::vector<const CellResult*> row;
      for (std::uint64_t tri : levels) row.push_back(cellAt(*l, trianglesOf, double(tri)));
      grid.cells.push_back(row);
    }
    if (!err.empty() && !grid.rowLabels.empty()) {
      grid.reference = "images/" +
                       referenceStem(subject, err.front()->first().cell.model, err.front()->first().cell.material) +
                       ".png";
      if (mesh) grid.referenceLabel = "reference";
      s.grids.push_back(std::move(grid));
    }
    out.subjects.push_back(std::move(s));
  }
  (void)info;
  out.claims.push_back(
      verdict("mean",
              "The mean of the adjacent face normals (thesis eq. 4-12) approximates the surface normal "
              "(within 1 dB inside of the analytic normals, or of the best weighting on a mesh)",
              tallies, "run with --normals mean"));
  out.claims.push_back(verdict(
      "angle", "Angle weighting (Thurmer & Wuthrich 1998) is at least as good as the plain mean (within 0.1 dB)",
      tallies, "run with --normals mean,angle"));
  return out;
}

// ---- environment -----------------------------------------------------------------------

namespace {

// "cook-torrance r 0.3 m 1", "lambert", "own materials": what a cell's material is.
std::string materialOf(const CellResult& c) {
  if (!c.cell.model) return "own materials";
  std::string s = modelText(c.cell.model);
  if (c.cell.variantValue("roughness") != "-") s += " r " + c.cell.variantValue("roughness");
  if (c.cell.variantValue("metallic") != "-") s += " m " + c.cell.variantValue("metallic");
  return s;
}

// "map gl": a row of the image grids.
std::string sourceOf(const CellResult& c) {
  return c.cell.variantValue("irradiance") + " " + backendName(c.cell.backend);
}

double meanOf(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? kNaN : s / double(v.size());
}

std::string e255(double v) { return fmt("%.2f", v); }

}  // namespace

ReportContent environmentReport(const SweepConfig& config, const std::vector<CellResult>& results,
                                const ReportInfo& info) {
  (void)info;
  ReportContent out;
  out.title = "shadelab compare --sweep environment";
  out.method = {
      "Each cell renders its subject lit by the environment alone (no background, compensation off) with the real-time "
      "approximation: split-sum prefiltered radiance and the DFG LUT for the specular lobes, irradiance from the map's "
      "irradiance level (map) or from order-2 spherical harmonics (sh). The reference is the exact renderer's Monte "
      "Carlo "
      "integral of the same environment (BRDF and environment sampling, multiple importance), " +
          (config.exactSamples > 0
               ? std::to_string(config.exactSamples) + " samples per pixel"
               : "until its standard error is below " + fmt("%.2g", double(config.exactNoise)) + "/255") +
          "; the irradiance source does not change it.",
      "Errors: both images through the output transform (sRGB), the largest channel's |difference| in 1/255 over the "
      "interior (2 px or more from a silhouette); centre: n.v >= 0.7, grazing rim: n.v < 0.3 (n the exact normal, v "
      "toward the eye); signed: real time minus exact, the channels' mean. Sun share: the part of the environment's "
      "power "
      "its brightest 1% of directions send.",
      "The chart subject is issue 18's accuracy chart: twelve spheres (grey, gold and blue at roughness 0.05, 0.3, "
      "0.6, "
      "1.0), orthographic; its goal is a mean of 1.0/255 and a 99th percentile of 15/255 over the interiors."};
  std::map<std::string, Tally> tallies;
  for (const std::string& subject : subjectsOf(results)) {
    const render::BackendKind eb = errorBackend(config, results, subject);
    std::vector<const CellResult*> cells;
    for (const CellResult& r : results)
      if (r.cell.subject == subject && r.cell.backend == eb) cells.push_back(&r);
    if (cells.empty()) continue;
    SubjectReport s;
    s.subject = subject;
    const bool chart = subject == kChartSubject;

    Table t;
    t.name = "summary";
    t.caption = "real time (" + backendName(eb) + ") against exact, sRGB 1/255 over the interior";
    t.header = {"material", "environment", "irradiance", "mean",   "p99",
                "max",      "centre",      "rim",        "signed", "exact noise"};
    for (const CellResult* c : cells) {
      const CellResult& r = *c;
      t.rows.push_back({{materialOf(r), r.cell.variantValue("environment"), r.cell.variantValue("irradiance"),
                         e255(r.measure("mean")), fmt("%.1f", r.measure("p99")), fmt("%.1f", r.measure("max")),
                         e255(r.measure("centre_mean")), e255(r.measure("grazing_mean")),
                         fmt("%+.2f", r.measure("signed_mean")), e255(r.measure("exact_noise"))},
                        {{"key", r.cell.key()},
                         {"material", materialOf(r)},
                         {"environment", r.cell.variantValue("environment")},
                         {"irradiance", r.cell.variantValue("irradiance")},
                         {"mean", fmt("%.6g", r.measure("mean"))},
                         {"p99", fmt("%.6g", r.measure("p99"))},
                         {"centre", fmt("%.6g", r.measure("centre_mean"))},
                         {"rim", fmt("%.6g", r.measure("grazing_mean"))}}});
    }
    s.tables.push_back(std::move(t));

    // Per environment and irradiance source: the mean and the worst cell.
    std::vector<std::string> environments, sources, materials;
    const auto addOnce = [](std::vector<std::string>& v, const std::string& x) {
      if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
    };
    for (const CellResult* c : cells) {
      addOnce(environments, c->cell.variantValue("environment"));
      addOnce(sources, c->cell.variantValue("irradiance"));
      addOnce(materials, materialOf(*c));
    }
    for (const std::string& env : environments)
      for (const std::string& src : sources) {
        std::vector<double> means, p99s;
        const CellResult* worst = nullptr;
        for (const CellResult* c : cells) {
          if (c->cell.variantValue("environment") != env || c->cell.variantValue("irradiance") != src) continue;
          means.push_back(c->measure("mean"));
          p99s.push_back(c->measure("p99"));
          if (!worst || c->measure("mean") > worst->measure("mean")) worst = c;
        }
        if (!worst) continue;
        const std::string where = subject + ", " + env + ", " + src + " irradiance";
        if (chart) {
          const double mean = worst->measure("mean"), p99 = worst->measure("p99");
          out.findings.push_back({"Accuracy chart, " + env + ", " + src + " irradiance (" + backendName(eb) +
                                      "): mean " + e255(mean) + "/255, p99 " + fmt("%.1f", p99) +
                                      "/255 over the twelve spheres' interiors (goal 1.0 and 15; exact noise " +
                                      e255(worst->measure("exact_noise")) + "/255).",
                                  {{"finding", "chart"},
                                   {"environment", env},
                                   {"irradiance", src},
                                   {"mean", fmt("%.6g", mean)},
                                   {"p99", fmt("%.6g", p99)}}});
          tallies["chart"].add(mean <= 1.0 && p99 <= 15.0,
                               env + " " + src + ": mean " + e255(mean) + ", p99 " + fmt("%.1f", p99));
        } else {
          out.findings.push_back(
              {where + ": mean error " + e255(meanOf(means)) + "/255 over " + std::to_string(means.size()) +
                   " cells (p99 up to " + fmt("%.1f", *std::max_element(p99s.begin(), p99s.end())) +
                   "); the largest: " + materialOf(*worst) + ", mean " + e255(worst->measure("mean")) + ", centre " +
                   e255(worst->measure("centre_mean")) + ", rim " + e255(worst->measure("grazing_mean")) + ".",
               {{"finding", "by-environment"},
                {"subject", subject},
                {"environment", env},
                {"irradiance", src},
                {"mean", fmt("%.6g", meanOf(means))}}});
        }
      }

    // Where split sum fails: the grazing rim against the centre.
    {
      std::vector<double> centre, rim;
      const CellResult* widest = nullptr;
      for (const CellResult* c : cells) {
        const double a = c->measure("centre_mean"), b = c->measure("grazing_mean");
        if (!std::isfinite(a) || !std::isfinite(b)) continue;
        centre.push_back(a);
        rim.push_back(b);
        if (!widest || b - a > widest->measure("grazing_mean") - widest->measure("centre_mean")) widest = c;
        // Differences under 0.5/255 are within the exact image's noise: nothing to say.
        if (b > 0.5 || a > 0.5)
          tallies["grazing"].add(b > 2.0 * a, materialOf(*c) + " " + c->cell.variantValue("environment") + " " +
                                                  c->cell.variantValue("irradiance") + ": rim " + e255(b) +
                                                  " vs centre " + e255(a));
      }
      if (widest)
        out.findings.push_back({subject + ": the grazing rim (n.v < 0.3) is off by " + e255(meanOf(rim)) +
                                    "/255 on average, the centre (n.v >= 0.7) by " + e255(meanOf(centre)) + "/255 (" +
                                    std::to_string(rim.size()) + " cells); the widest gap: " + materialOf(*widest) +
                                    ", " + widest->cell.variantValue("environment") + ", rim " +
                                    e255(widest->measure("grazing_mean")) + " vs centre " +
                                    e255(widest->measure("centre_mean")) + ".",
                                {{"finding", "grazing"},
                                 {"subject", subject},
                                 {"rim", fmt("%.6g", meanOf(rim))},
                                 {"centre", fmt("%.6g", meanOf(centre))}}});
    }

    // Rough against smooth, per model that has a roughness.
    if (!chart) {
      std::vector<std::string> models;
      for (const CellResult* c : cells)
        if (c->cell.variantValue("roughness") != "-") addOnce(models, modelText(c->cell.model));
      for (const std::string& model : models) {
        std::vector<double> smooth, rough;
        for (const CellResult* c : cells) {
          if (modelText(c->cell.model) != model || c->cell.variantValue("roughness") == "-") continue;
          const double r = std::stod(c->cell.variantValue("roughness"));
          if (r <= 0.3) smooth.push_back(c->measure("mean"));
          if (r >= 0.6) rough.push_back(c->measure("mean"));
        }
        if (smooth.empty() || rough.empty()) continue;
        out.findings.push_back({subject + ", " + model + ": smooth (roughness <= 0.3) " + e255(meanOf(smooth)) +
                                    "/255, rough (>= 0.6) " + e255(meanOf(rough)) + "/255, mean over " +
                                    std::to_string(smooth.size() + rough.size()) + " cells.",
                                {{"finding", "roughness"},
                                 {"subject", subject},
                                 {"model", model},
                                 {"smooth", fmt("%.6g", meanOf(smooth))},
                                 {"rough", fmt("%.6g", meanOf(rough))}}});
      }
    }

    // Bright suns: the environments by the share of their light from their brightest directions.
    if (environments.size() > 1 || !chart) {
      std::vector<std::tuple<double, std::string, double, double>> byEnv;  // sun share, name, mean, p99
      for (const std::string& env : environments) {
        std::vector<double> means;
        double share = kNaN, p99 = 0.0;
        for (const CellResult* c : cells)
          if (c->cell.variantValue("environment") == env && c->cell.variantValue("irradiance") == sources.front()) {
            means.push_back(c->measure("mean"));
            p99 = std::max(p99, c->measure("p99"));
            share = c->measure("sun_share");
          }
        byEnv.emplace_back(share, env, meanOf(means), p99);
      }
      std::sort(byEnv.begin(), byEnv.end());
      std::string list;
      for (const auto& [share, env, mean, p99] : byEnv)
        list += (list.empty() ? "" : "; ") + env + " (" + percentText(share) +
                " of its light from 1% of the sky): mean " + e255(mean) + ", p99 up to " + fmt("%.1f", p99);
      out.findings.push_back(
          {subject + ", " + sources.front() + " irradiance, by how much of the light comes from a sun: " + list + ".",
           {{"finding", "suns"}, {"subject", subject}}});
    }

    // What spherical harmonics lose against the map: the same cell with either source.
    {
      std::map<std::string, std::pair<const CellResult*, const CellResult*>> pairs;
      for (const CellResult* c : cells) {
        std::string key = materialOf(*c) + "|" + c->cell.variantValue("environment");
        (c->cell.variantValue("irradiance") == "sh" ? pairs[key].second : pairs[key].first) = c;
      }
      std::vector<double> map, sh;
      const CellResult* most = nullptr;
      double mostLoss = -1e300;
      for (const auto& [key, p] : pairs) {
        if (!p.first || !p.second) continue;
        const double a = p.first->measure("mean"), b = p.second->measure("mean");
        map.push_back(a);
        sh.push_back(b);
        if (b - a > mostLoss) mostLoss = b - a, most = p.second;
        tallies["sh"].add(b - a <= 0.5, materialOf(*p.second) + " " + p.second->cell.variantValue("environment") +
                                            ": sh " + e255(b) + " vs map " + e255(a));
      }
      if (most)
        out.findings.push_back({subject + ": spherical-harmonics irradiance against the map: mean error " +
                                    e255(meanOf(sh)) + " vs " + e255(meanOf(map)) + "/255 over " +
                                    std::to_string(sh.size()) + " pairs; it loses the most on " + materialOf(*most) +
                                    " in " + most->cell.variantValue("environment") + " (" + fmt("%+.2f", mostLoss) +
                                    "/255, signed " + fmt("%+.2f", most->measure("signed_mean")) + ").",
                                {{"finding", "sh"},
                                 {"subject", subject},
                                 {"sh", fmt("%.6g", meanOf(sh))},
                                 {"map", fmt("%.6g", meanOf(map))}}});
    }

    // Images: per environment, the materials as columns (their own exact images in the first
    // row); the chart, one material, has the environments as columns.
    const auto refOf = [&](const CellResult& c) {
      return "images/" +
             stemOf("ref/" + subject + "/" + modelText(c.cell.model) + "/" + c.cell.variantValue("roughness") + "/" +
                    c.cell.variantValue("metallic") + "/" + c.cell.variantValue("environment")) +
             ".png";
    };
    const auto gridOf = [&](const std::vector<std::string>& columns, auto columnOf, auto keep) {
      ImageGrid g;
      g.columns = columns;
      for (const std::string& col : columns)
        for (const CellResult* c : cells)
          if (keep(*c) && columnOf(*c) == col) {
            g.columnReferences.push_back(refOf(*c));
            break;
          }
      for (const CellResult& r : results) {
        if (r.cell.subject != subject || !keep(r)) continue;
        const std::string row = sourceOf(r);
        auto it = std::find(g.rowLabels.begin(), g.rowLabels.end(), row);
        if (it == g.rowLabels.end()) {
          g.rowLabels.push_back(row);
          g.cells.emplace_back(columns.size(), nullptr);
          it = g.rowLabels.end() - 1;
        }
        const auto col = std::find(columns.begin(), columns.end(), columnOf(r));
        g.cells[std::size_t(it - g.rowLabels.begin())][std::size_t(col - columns.begin())] = &r;
      }
      return g;
    };
    if (materials.size() == 1) {
      ImageGrid g = gridOf(
          environments, [](const CellResult& c) { return c.cell.variantValue("environment"); },
          [](const CellResult&) { return true; });
      g.caption = "renders above their error maps, per environment; the exact images in the first row";
      s.grids.push_back(std::move(g));
    } else {
      for (const std::string& env : environments) {
        ImageGrid g = gridOf(materials, materialOf,
                             [&](const CellResult& c) { return c.cell.variantValue("environment") == env; });
        g.caption = env + ": renders above their error maps; the exact images in the first row";
        s.grids.push_back(std::move(g));
      }
    }
    s.notes.push_back("Labelled figures (exact | real time | difference): images/<cell>-figure.png.");
    out.subjects.push_back(std::move(s));
  }
  out.claims.push_back(
      verdict("grazing",
              "Split sum fails at grazing view: the rim (n.v < 0.3) is off by more than twice the centre (n.v >= 0.7)",
              tallies, "needs cells with errors above the noise"));
  out.claims.push_back(verdict(
      "sh",
      "Order-2 spherical harmonics irradiance loses nothing visible against the irradiance map (within 0.5/255 mean)",
      tallies, "run with --irradiance map,sh"));
  out.claims.push_back(verdict(
      "chart",
      "The real-time image is within a mean of 1.0/255 and a p99 of 15/255 of the exact one on the accuracy chart",
      tallies, "run with the chart subject"));
  return out;
}

}  // namespace shadelab::lab
