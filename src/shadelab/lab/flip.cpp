#include <shadelab/lab/flip.h>

#include <shadelab/core/error.h>

#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace shadelab::lab {

namespace {

using glm::dvec3;

constexpr double kPi = std::numbers::pi;

// Linear sRGB to CIE XYZ (D65), IEC 61966-2-1's matrix; glm is column-major, so the rows
// of the matrix as printed in the standard are written as its columns here and transposed.
const glm::dmat3 kXyzFromRgb = glm::transpose(glm::dmat3(0.4124, 0.3576, 0.1805,  //
                                                         0.2126, 0.7152, 0.0722,  //
                                                         0.0193, 0.1192, 0.9505));
const glm::dmat3 kRgbFromXyz = glm::inverse(kXyzFromRgb);
const dvec3 kWhite = kXyzFromRgb * dvec3(1.0);

double srgbToLinear(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

dvec3 ycxczFromLinear(dvec3 rgb) {
  const dvec3 n = (kXyzFromRgb * rgb) / kWhite;
  return {116.0 * n.y - 16.0, 500.0 * (n.x - n.y), 200.0 * (n.y - n.z)};
}

dvec3 linearFromYcxcz(dvec3 v) {
  const double y = (v.x + 16.0) / 116.0;
  const dvec3 n(v.y / 500.0 + y, y, y - v.z / 200.0);
  return kRgbFromXyz * (n * kWhite);
}

// CIELAB of linear RGB with the white above, then the Hunt adjustment (a*, b* scaled by
// 0.01 L*).
dvec3 huntLabFromLinear(dvec3 rgb) {
  const dvec3 n = (kXyzFromRgb * rgb) / kWhite;
  constexpr double delta = 6.0 / 29.0;
  const auto f = [&](double t) {
    return t > delta * delta * delta ? std::cbrt(t) : t / (3.0 * delta * delta) + 4.0 / 29.0;
  };
  const double l = 116.0 * f(n.y) - 16.0;
  const double a = 500.0 * (f(n.x) - f(n.y));
  const double b = 200.0 * (f(n.y) - f(n.z));
  return {l, 0.01 * l * a, 0.01 * l * b};
}

double hyab(dvec3 p, dvec3 q) {
  return std::abs(p.x - q.x) + std::sqrt((p.y - q.y) * (p.y - q.y) + (p.z - q.z) * (p.z - q.z));
}

constexpr double kQc = 0.7, kPc = 0.4, kPt = 0.95, kQf = 0.5, kFeatureWidth = 0.082;

struct Csf {
  double a1, b1, a2, b2;
};
constexpr std::array<Csf, 3> kCsf{{{1.0, 0.0047, 0.0, 1e-5}, {1.0, 0.0053, 0.0, 1e-5}, {34.1, 0.04, 13.5, 0.025}}};

// One channel, row-major.
struct Plane {
  int w = 0, h = 0;
  std::vector<double> v;
  double& at(int x, int y) { return v[std::size_t(y) * std::size_t(w) + std::size_t(x)]; }
  double at(int x, int y) const { return v[std::size_t(y) * std::size_t(w) + std::size_t(x)]; }
};

// Correlation with kx (indices -r..r) along rows, then ky along columns; the image extended by
// its edge values.
Plane separable(const Plane& in, const std::vector<double>& kx, const std::vector<double>& ky) {
  const int rx = int(kx.size() / 2), ry = int(ky.size() / 2);
  Plane tmp{in.w, in.h, std::vector<double>(in.v.size())};
  for (int y = 0; y < in.h; ++y)
    for (int x = 0; x < in.w; ++x) {
      double s = 0.0;
      for (int k = -rx; k <= rx; ++k) s += kx[std::size_t(k + rx)] * in.at(std::clamp(x + k, 0, in.w - 1), y);
      tmp.at(x, y) = s;
    }
  Plane out{in.w, in.h, std::vector<double>(in.v.size())};
  for (int y = 0; y < in.h; ++y)
    for (int x = 0; x < in.w; ++x) {
      double s = 0.0;
      for (int k = -ry; k <= ry; ++k) s += ky[std::size_t(k + ry)] * tmp.at(x, std::clamp(y + k, 0, in.h - 1));
      out.at(x, y) = s;
    }
  return out;
}

// The CSF of `c` applied to a plane: each Gaussian term is separable, exp(-pi^2 (x^2+y^2)/b) =
// e(x) e(y); the 2D kernel's sum S normalizes the terms together.
Plane csfFilter(const Plane& in, const Csf& c, double ppd) {
  const double bMax = 0.04;  // the largest b of all channels: one radius for the three
  const int r = int(std::ceil(3.0 * std::sqrt(bMax / (2.0 * kPi * kPi)) * ppd));
  struct Term {
    double weight;
    std::vector<double> e;
  };
  std::vector<Term> terms;
  double total = 0.0;
  for (const auto& [a, b] : {std::pair{c.a1, c.b1}, std::pair{c.a2, c.b2}}) {
    if (a == 0.0) continue;
    Term t{a * std::sqrt(kPi / b), std::vector<double>(std::size_t(2 * r + 1))};
    double s = 0.0;
    for (int k = -r; k <= r; ++k) {
      const double x = double(k) / ppd;
      t.e[std::size_t(k + r)] = std::exp(-kPi * kPi * x * x / b);
      s += t.e[std::size_t(k + r)];
    }
    total += t.weight * s * s;
    terms.push_back(std::move(t));
  }
  Plane out{in.w, in.h, std::vector<double>(in.v.size(), 0.0)};
  for (const Term& t : terms) {
    const Plane f = separable(in, t.e, t.e);
    const double scale = t.weight / total;
    for (std::size_t i = 0; i < out.v.size(); ++i) out.v[i] += scale * f.v[i];
  }
  return out;
}

void checkInputs(const Image& reference, const Image& test, double ppd) {
  SHADELAB_ASSERT(reference.width() == test.width() && reference.height() == test.height() && !reference.empty(),
                  "lab::flip(): images must be non-empty and of the same size");
  SHADELAB_ASSERT(ppd > 0.0 && std::isfinite(ppd), "lab::flip(): pixels per degree must be positive");
}

// Linear RGB of the display-encoded pixels.
std::vector<dvec3> linearPixels(const Image& img) {
  std::vector<dvec3> out(img.pixelCount());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const glm::vec4& p = img.pixels()[i];
    out[i] = {srgbToLinear(p.x), srgbToLinear(p.y), srgbToLinear(p.z)};
  }
  return out;
}

// Steps 1-3: the Hunt-adjusted CIELAB of the CSF-filtered image.
std::vector<dvec3> filteredHuntLab(const Image& img, double ppd) {
  const std::vector<dvec3> lin = linearPixels(img);
  std::array<Plane, 3> planes;
  for (Plane& p : planes) p = Plane{img.width(), img.height(), std::vector<double>(lin.size())};
  for (std::size_t i = 0; i < lin.size(); ++i) {
    const dvec3 o = ycxczFromLinear(lin[i]);
    for (int c = 0; c < 3; ++c) planes[std::size_t(c)].v[i] = o[c];
  }
  for (int c = 0; c < 3; ++c) planes[std::size_t(c)] = csfFilter(planes[std::size_t(c)], kCsf[std::size_t(c)], ppd);
  std::vector<dvec3> out(lin.size());
  for (std::size_t i = 0; i < lin.size(); ++i) {
    const dvec3 rgb = glm::clamp(linearFromYcxcz({planes[0].v[i], planes[1].v[i], planes[2].v[i]}), 0.0, 1.0);
    out[i] = huntLabFromLinear(rgb);
  }
  return out;
}

// Step 5: the edge and point magnitudes of the normalized achromatic channel.
struct Features {
  Plane edges, points;
};

Features features(const Image& img, double ppd) {
  const std::vector<dvec3> lin = linearPixels(img);
  Plane y{img.width(), img.height(), std::vector<double>(lin.size())};
  for (std::size_t i = 0; i < lin.size(); ++i) y.v[i] = (kXyzFromRgb * lin[i]).y / kWhite.y;
  const double sigma = 0.5 * kFeatureWidth * ppd;
  const int r = int(std::ceil(3.0 * sigma));
  const std::size_t n = std::size_t(2 * r + 1);
  std::vector<double> gauss(n), edge(n), point(n);
  double gSum = 0.0, edgePos = 0.0, edgeNeg = 0.0, pointPos = 0.0, pointNeg = 0.0;
  for (int k = -r; k <= r; ++k) {
    const double x = double(k), g = std::exp(-x * x / (2.0 * sigma * sigma));
    const std::size_t i = std::size_t(k + r);
    gauss[i] = g;
    edge[i] = -x * g;
    point[i] = (x * x / (sigma * sigma) - 1.0) * g;
    gSum += g;
    (edge[i] > 0.0 ? edgePos : edgeNeg) += edge[i];
    (point[i] > 0.0 ? pointPos : pointNeg) += point[i];
  }
  // The 2D kernels are d(x) * gauss(y): normalizing the positive and the negative weights of
  // the 2D kernel is normalizing d's and dividing gauss by its sum.
  for (std::size_t i = 0; i < n; ++i) {
    gauss[i] /= gSum;
    edge[i] /= edge[i] > 0.0 ? edgePos : -edgeNeg;
    point[i] /= point[i] > 0.0 ? pointPos : -pointNeg;
  }
  const Plane ex = separable(y, edge, gauss), ey = separable(y, gauss, edge);
  const Plane px = separable(y, point, gauss), py = separable(y, gauss, point);
  Features f{Plane{y.w, y.h, std::vector<double>(y.v.size())}, Plane{y.w, y.h, std::vector<double>(y.v.size())}};
  for (std::size_t i = 0; i < y.v.size(); ++i) {
    f.edges.v[i] = std::hypot(ex.v[i], ey.v[i]);
    f.points.v[i] = std::hypot(px.v[i], py.v[i]);
  }
  return f;
}

}  // namespace

std::vector<float> flipColorDifference(const Image& reference, const Image& test, double ppd) {
  checkInputs(reference, test, ppd);
  const std::vector<dvec3> a = filteredHuntLab(reference, ppd), b = filteredHuntLab(test, ppd);
  const double cmax = std::pow(hyab(huntLabFromLinear({0.0, 1.0, 0.0}), huntLabFromLinear({0.0, 0.0, 1.0})), kQc);
  std::vector<float> out(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double e = std::pow(hyab(a[i], b[i]), kQc);
    const double d =
        e < kPc * cmax ? kPt / (kPc * cmax) * e : kPt + (e - kPc * cmax) / (cmax - kPc * cmax) * (1.0 - kPt);
    out[i] = float(std::min(d, 1.0));
  }
  return out;
}

std::vector<float> flipFeatureDifference(const Image& reference, const Image& test, double ppd) {
  checkInputs(reference, test, ppd);
  const Features a = features(reference, ppd), b = features(test, ppd);
  std::vector<float> out(a.edges.v.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double d = std::max(std::abs(a.edges.v[i] - b.edges.v[i]), std::abs(a.points.v[i] - b.points.v[i]));
    out[i] = float(std::pow(std::min(d / std::sqrt(2.0), 1.0), kQf));
  }
  return out;
}

std::vector<float> flipMap(const Image& reference, const Image& test, double ppd) {
  const std::vector<float> color = flipColorDifference(reference, test, ppd);
  const std::vector<float> feature = flipFeatureDifference(reference, test, ppd);
  std::vector<float> out(color.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::pow(color[i], 1.0f - feature[i]);
  return out;
}

}  // namespace shadelab::lab
