#include <shadelab/lab/metrics.h>

#include <shadelab/core/color.h>
#include <shadelab/core/error.h>
#include <shadelab/lab/flip.h>

#include <glm/common.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace shadelab::lab {

namespace {

void checkSameSize(const Image& a, const Image& b, const Mask& mask, const char* function) {
  SHADELAB_ASSERT(a.width() == b.width() && a.height() == b.height(), function);
  SHADELAB_ASSERT(mask.empty() || mask.size() == a.pixelCount(), function);
}

bool selected(const Mask& mask, std::size_t i) { return mask.empty() || mask[i] != 0; }

}  // namespace

Coverage coverageFromAlpha(const Image& image) {
  Coverage c;
  c.width = image.width();
  c.height = image.height();
  c.label.resize(image.pixelCount());
  c.mixed.resize(image.pixelCount());
  for (std::size_t i = 0; i < image.pixelCount(); ++i) {
    const float a = image.pixels()[i].w;
    c.label[i] = a >= 0.5f ? 0 : -1;
    c.mixed[i] = a > 0.0f && a < 1.0f ? 1 : 0;
  }
  return c;
}

Regions makeRegions(const Coverage& coverage, float bandRadius) {
  const int w = coverage.width, h = coverage.height;
  const std::size_t n = std::size_t(w) * std::size_t(h);
  SHADELAB_ASSERT(coverage.label.size() == n && coverage.mixed.size() == n,
                  "lab::makeRegions(): label and mixed must have width * height entries");
  const auto at = [w](int x, int y) { return std::size_t(y) * std::size_t(w) + std::size_t(x); };
  Mask edge(n, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int l = coverage.label[at(x, y)];
      bool e = coverage.mixed[at(x, y)] != 0;
      if (x > 0 && coverage.label[at(x - 1, y)] != l) e = true;
      if (x + 1 < w && coverage.label[at(x + 1, y)] != l) e = true;
      if (y > 0 && coverage.label[at(x, y - 1)] != l) e = true;
      if (y + 1 < h && coverage.label[at(x, y + 1)] != l) e = true;
      edge[at(x, y)] = e ? 1 : 0;
    }
  Regions r;
  r.silhouette.assign(n, 0);
  const int reach = int(std::floor(bandRadius));
  const float r2 = bandRadius * bandRadius;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!edge[at(x, y)]) continue;
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h || float(dx * dx + dy * dy) > r2) continue;
          r.silhouette[at(xx, yy)] = 1;
        }
    }
  r.interior.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) r.interior[i] = coverage.label[i] >= 0 && !r.silhouette[i] ? 1 : 0;
  return r;
}

Image displayEncoded(const Image& linear, const scene::RenderSettings& settings) {
  Image out = linear;
  applyOutputTransform(out, settings.toneMap, settings.exposure, settings.encoding);
  return out;
}

double meanSquaredError(const Image& a, const Image& b, const Mask& mask) {
  checkSameSize(a, b, mask, "lab::meanSquaredError(): images and mask must have the same size");
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < a.pixelCount(); ++i) {
    if (!selected(mask, i)) continue;
    const glm::vec4& p = a.pixels()[i];
    const glm::vec4& q = b.pixels()[i];
    for (int c = 0; c < 3; ++c) {
      const double d = double(p[c]) - double(q[c]);
      sum += d * d;
    }
    ++count;
  }
  return count == 0 ? 0.0 : sum / double(3 * count);
}

double rootMeanSquaredError(const Image& a, const Image& b, const Mask& mask) {
  return std::sqrt(meanSquaredError(a, b, mask));
}

double peakSignalToNoise(const Image& a, const Image& b, const Mask& mask) {
  const double mse = meanSquaredError(a, b, mask);
  return mse == 0.0 ? std::numeric_limits<double>::infinity() : 10.0 * std::log10(1.0 / mse);
}

double maxAbsError(const Image& a, const Image& b, const Mask& mask) {
  checkSameSize(a, b, mask, "lab::maxAbsError(): images and mask must have the same size");
  double m = 0.0;
  for (std::size_t i = 0; i < a.pixelCount(); ++i) {
    if (!selected(mask, i)) continue;
    for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(double(a.pixels()[i][c]) - double(b.pixels()[i][c])));
  }
  return m;
}

std::vector<float> ssimMap(const Image& a, const Image& b) {
  SHADELAB_ASSERT(a.width() == b.width() && a.height() == b.height(), "lab::ssimMap(): images must have the same size");
  const int w = a.width(), h = a.height();
  const std::size_t n = a.pixelCount();
  // The five moments E[x], E[y], E[x^2], E[y^2], E[xy] under the Gaussian window, by two
  // separable passes; the weights are renormalized where the window leaves the image.
  std::array<float, 2 * kSsimRadius + 1> g{};
  for (int k = -kSsimRadius; k <= kSsimRadius; ++k)
    g[std::size_t(k + kSsimRadius)] = std::exp(-float(k * k) / (2.0f * kSsimSigma * kSsimSigma));
  std::array<std::vector<double>, 5> m;
  for (auto& v : m) v.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = double(luminance(glm::vec3(a.pixels()[i])));
    const double y = double(luminance(glm::vec3(b.pixels()[i])));
    m[0][i] = x;
    m[1][i] = y;
    m[2][i] = x * x;
    m[3][i] = y * y;
    m[4][i] = x * y;
  }
  std::vector<double> tmp(n);
  for (auto& v : m) {
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double s = 0.0, ws = 0.0;
        for (int k = -kSsimRadius; k <= kSsimRadius; ++k) {
          const int xx = x + k;
          if (xx < 0 || xx >= w) continue;
          const double wk = g[std::size_t(k + kSsimRadius)];
          s += wk * v[std::size_t(y) * std::size_t(w) + std::size_t(xx)];
          ws += wk;
        }
        tmp[std::size_t(y) * std::size_t(w) + std::size_t(x)] = s / ws;
      }
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double s = 0.0, ws = 0.0;
        for (int k = -kSsimRadius; k <= kSsimRadius; ++k) {
          const int yy = y + k;
          if (yy < 0 || yy >= h) continue;
          const double wk = g[std::size_t(k + kSsimRadius)];
          s += wk * tmp[std::size_t(yy) * std::size_t(w) + std::size_t(x)];
          ws += wk;
        }
        v[std::size_t(y) * std::size_t(w) + std::size_t(x)] = s / ws;
      }
  }
  const double c1 = double(kSsimK1) * double(kSsimK1), c2 = double(kSsimK2) * double(kSsimK2);  // L = 1
  std::vector<float> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double mx = m[0][i], my = m[1][i];
    const double vx = m[2][i] - mx * mx, vy = m[3][i] - my * my, cov = m[4][i] - mx * my;
    out[i] = float(((2.0 * mx * my + c1) * (2.0 * cov + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2)));
  }
  return out;
}

namespace {

double meanOver(const std::vector<float>& map, const Mask& mask, double empty = 1.0) {
  double s = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < map.size(); ++i)
    if (selected(mask, i)) {
      s += double(map[i]);
      ++count;
    }
  return count == 0 ? empty : s / double(count);
}

}  // namespace

double structuralSimilarity(const Image& a, const Image& b, const Mask& mask) {
  checkSameSize(a, b, mask, "lab::structuralSimilarity(): images and mask must have the same size");
  return meanOver(ssimMap(a, b), mask);
}

Highlight findHighlight(const Image& linear, const Mask& mask) {
  SHADELAB_ASSERT(mask.empty() || mask.size() == linear.pixelCount(),
                  "lab::findHighlight(): the mask must have one entry per pixel");
  Highlight h;
  const std::size_t n = linear.pixelCount();
  std::vector<double> lum(n, -1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec4& p = linear.pixels()[i];
    if (!selected(mask, i) || p.w <= 0.0f) continue;
    lum[i] = double(luminance(glm::vec3(p)));
    if (!h.found || lum[i] > h.peak) h.peak = lum[i];
    h.found = true;
  }
  if (!h.found) return h;
  glm::dvec2 sum(0.0);
  double count = 0.0;
  const double threshold = h.peak * kHighlightPlateau;
  for (std::size_t i = 0; i < n; ++i) {
    if (lum[i] < 0.0 || lum[i] < threshold) continue;
    const int x = int(i % std::size_t(linear.width())), y = int(i / std::size_t(linear.width()));
    sum += glm::dvec2(double(x) + 0.5, double(y) + 0.5);
    count += 1.0;
  }
  h.position = sum / count;
  return h;
}

namespace {

RegionMetrics regionMetrics(const Image& refLinear, const Image& testLinear, const Image& refDisplay,
                            const Image& testDisplay, const std::vector<float>& ssim, const std::vector<float>& flip,
                            const Mask& mask) {
  RegionMetrics r;
  for (std::size_t i = 0; i < refLinear.pixelCount(); ++i) r.pixels += selected(mask, i) ? 1 : 0;
  r.rmse = rootMeanSquaredError(refDisplay, testDisplay, mask);
  r.psnr = peakSignalToNoise(refDisplay, testDisplay, mask);
  r.maxError = maxAbsError(refDisplay, testDisplay, mask);
  r.ssim = meanOver(ssim, mask);
  r.flip = meanOver(flip, mask, 0.0);
  const Highlight a = findHighlight(refLinear, mask);
  const Highlight b = findHighlight(testLinear, mask);
  r.peakReference = a.peak;
  r.peakTest = b.peak;
  if (a.found && b.found) {
    r.peakError = a.peak > 0.0 ? (b.peak - a.peak) / a.peak : 0.0;
    r.peakShift = glm::length(b.position - a.position);
  }
  return r;
}

}  // namespace

Comparison compareImages(const Image& referenceLinear, const Image& testLinear, const Regions& regions,
                         const scene::RenderSettings& settings) {
  SHADELAB_ASSERT(referenceLinear.width() == testLinear.width() && referenceLinear.height() == testLinear.height(),
                  "lab::compareImages(): reference and test must have the same size");
  const Image refDisplay = displayEncoded(referenceLinear, settings);
  const Image testDisplay = displayEncoded(testLinear, settings);
  const std::vector<float> ssim = ssimMap(refDisplay, testDisplay);
  const std::vector<float> flip = flipMap(refDisplay, testDisplay);
  Comparison c;
  c.all = regionMetrics(referenceLinear, testLinear, refDisplay, testDisplay, ssim, flip, {});
  c.interior = regionMetrics(referenceLinear, testLinear, refDisplay, testDisplay, ssim, flip, regions.interior);
  c.silhouette = regionMetrics(referenceLinear, testLinear, refDisplay, testDisplay, ssim, flip, regions.silhouette);
  return c;
}

glm::vec3 heatColor(float t) {
  // matplotlib's "inferno" (van der Walt & Smith 2015, _cm_listed.py) at t = 0, 1/8, ..., 1.
  static constexpr std::array<glm::vec3, 9> kStops{{{0.001462f, 0.000466f, 0.013866f},
                                                    {0.087411f, 0.044556f, 0.224813f},
                                                    {0.258234f, 0.038571f, 0.406485f},
                                                    {0.416331f, 0.090203f, 0.432943f},
                                                    {0.578304f, 0.148039f, 0.404411f},
                                                    {0.735683f, 0.215906f, 0.330245f},
                                                    {0.865006f, 0.316822f, 0.226055f},
                                                    {0.954506f, 0.468744f, 0.099874f},
                                                    {0.988362f, 0.998364f, 0.644924f}}};
  const float s = std::clamp(std::isfinite(t) ? t : 1.0f, 0.0f, 1.0f) * 8.0f;
  const int i = std::min(int(s), 7);
  return glm::mix(kStops[std::size_t(i)], kStops[std::size_t(i + 1)], s - float(i));
}

Image errorHeatMap(const Image& referenceDisplay, const Image& testDisplay, float fullScale) {
  SHADELAB_ASSERT(referenceDisplay.width() == testDisplay.width() && referenceDisplay.height() == testDisplay.height(),
                  "lab::errorHeatMap(): images must have the same size");
  SHADELAB_ASSERT(fullScale > 0.0f, "lab::errorHeatMap(): fullScale must be positive");
  Image out(referenceDisplay.width(), referenceDisplay.height());
  for (std::size_t i = 0; i < out.pixelCount(); ++i) {
    const glm::vec3 d = glm::abs(glm::vec3(testDisplay.pixels()[i]) - glm::vec3(referenceDisplay.pixels()[i]));
    out.pixels()[i] = glm::vec4(heatColor(std::max(d.x, std::max(d.y, d.z)) / fullScale), 1.0f);
  }
  return out;
}

}  // namespace shadelab::lab
