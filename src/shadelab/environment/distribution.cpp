#include <shadelab/environment/distribution.h>

#include <shadelab/core/color.h>
#include <shadelab/shading/shading.h>

#include <algorithm>
#include <cmath>

namespace shadelab::environment {

EnvironmentDistribution::EnvironmentDistribution(const EquirectMap& map) : m_width(map.width), m_height(map.height) {
  const int w = m_width, h = m_height;
  std::vector<float> lum(std::size_t(w) * std::size_t(h));
  double mean = 0.0;
  for (int y = 0; y < h; ++y) {
    double row = 0.0;
    for (int x = 0; x < w; ++x) {
      const float l = luminance(map.at(x, y));
      lum[std::size_t(y) * std::size_t(w) + std::size_t(x)] = l;
      row += double(l);
    }
    mean += row * texelSolidAngle(map, y);
  }
  // A hair above the mean, so that a uniform map's rounding leaves no stray cells.
  const float subtract = float(mean / (4.0 * M_PI) * (1.0 + 1e-5));
  m_weights.resize(lum.size());
  m_columns.resize(std::size_t(h) * std::size_t(w + 1));
  m_rows.assign(std::size_t(h + 1), 0.0);
  for (int y = 0; y < h; ++y) {
    const float sinTheta = float(std::sin(M_PI * (double(y) + 0.5) / double(h)));
    float* cdf = &m_columns[std::size_t(y) * std::size_t(w + 1)];
    double sum = 0.0;
    for (int x = 0; x < w; ++x) {
      float m = 0.0f;
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = std::clamp(y + dy, 0, h - 1);
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = (x + dx + w) % w;
          m = std::max(m, lum[std::size_t(yy) * std::size_t(w) + std::size_t(xx)]);
        }
      }
      const float weight = std::max(m - subtract, 0.0f) * sinTheta;
      m_weights[std::size_t(y) * std::size_t(w) + std::size_t(x)] = weight;
      cdf[x] = float(sum);
      sum += double(weight);
    }
    cdf[w] = float(sum);
    m_rows[std::size_t(y + 1)] = m_rows[std::size_t(y)] + sum;
  }
  m_total = m_rows[std::size_t(h)];
}

float EnvironmentDistribution::cellPdf(int x, int y, float sinTheta) const {
  if (empty()) return 0.0f;
  // Density over (u, v) is weight / total * W * H; dw = 2 pi^2 sin(theta) du dv.
  const double puv = double(m_weights[std::size_t(y) * std::size_t(m_width) + std::size_t(x)]) / m_total *
                     double(m_width) * double(m_height);
  return float(puv / (2.0 * M_PI * M_PI * std::max(double(sinTheta), 1e-12)));
}

EnvironmentDistribution::Sample EnvironmentDistribution::sample(glm::vec2 u) const {
  // The row: the last y whose cumulative weight is <= u.x * total.
  const double target = double(u.x) * m_total;
  const int y = int(std::clamp<std::ptrdiff_t>(
      std::upper_bound(m_rows.begin(), m_rows.end(), target) - m_rows.begin() - 1, 0, m_height - 1));
  const double rowWeight = m_rows[std::size_t(y + 1)] - m_rows[std::size_t(y)];
  const double fy = rowWeight > 0.0 ? std::clamp((target - m_rows[std::size_t(y)]) / rowWeight, 0.0, 1.0) : 0.5;
  const float* cdf = &m_columns[std::size_t(y) * std::size_t(m_width + 1)];
  const float inRow = u.y * cdf[m_width];
  const int x =
      int(std::clamp<std::ptrdiff_t>(std::upper_bound(cdf, cdf + m_width + 1, inRow) - cdf - 1, 0, m_width - 1));
  const float cell = cdf[x + 1] - cdf[x];
  const float fx = cell > 0.0f ? std::clamp((inRow - cdf[x]) / cell, 0.0f, 1.0f) : 0.5f;
  const float mu = (float(x) + fx) / float(m_width);
  const float mv = 1.0f - (float(y) + float(fy)) / float(m_height);
  Sample s;
  s.direction = equirectDirection(mu, mv);
  const float sinTheta = float(std::sin(M_PI * (1.0 - double(mv))));
  s.pdf = cellPdf(x, y, sinTheta);
  return s;
}

float EnvironmentDistribution::pdf(glm::vec3 direction) const {
  const glm::vec2 uv = shading::equirectUv(direction);
  const int x = std::clamp(int(uv.x * float(m_width)), 0, m_width - 1);
  const int y = std::clamp(int((1.0f - uv.y) * float(m_height)), 0, m_height - 1);
  const float sinTheta = std::sqrt(std::max(1.0f - direction.y * direction.y, 0.0f));
  return cellPdf(x, y, sinTheta);
}

}  // namespace shadelab::environment
