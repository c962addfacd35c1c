// Importance sampling of an equirectangular map for the exact renderer (pbrt-v3, section
// 14.2.4, "Infinite Area Lights"): a piecewise-constant density over the texel grid, each
// cell weighted by its luminance times sin(theta) (the row's solid angle per unit v), drawn
// as a marginal over rows and a conditional within the row. The luminance is "MIS-
// compensated" (Karlik et al. 2019, "MIS Compensation: Optimizing Sampling Techniques in
// Multiple Importance Sampling"): the map's mean is subtracted, so the map is sampled where
// it is brighter than its mean and the BRDF's sampling, which the exact renderer combines
// with it, does the rest; a map with nothing above its mean (a uniform one) is not sampled
// at all (empty()).
#pragma once

#include <shadelab/environment/equirect.h>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <vector>

namespace shadelab::environment {

class EnvironmentDistribution {
 public:
  // A cell's weight is the largest Rec. 709 luminance of the texels whose bilinear footprint
  // covers it (its 3 x 3 neighbourhood, wrapping in u), less the map's mean luminance (over
  // the sphere), clamped at 0; times sin(theta) at the cell's centre.
  explicit EnvironmentDistribution(const EquirectMap& map);

  // True when no cell has weight: then sample() must not be called and pdf() is 0.
  bool empty() const { return !(m_total > 0.0); }

  struct Sample {
    glm::vec3 direction;  // unit, in the map's frame
    float pdf;            // per unit solid angle
  };
  // u in [0, 1)^2 to a direction: the inverse of the two cumulative distributions, then
  // uniform within the cell.
  Sample sample(glm::vec2 u) const;
  // The density sample() draws `direction` (unit, map frame) with, per unit solid angle.
  float pdf(glm::vec3 direction) const;

 private:
  float cellPdf(int x, int y, float sinTheta) const;

  int m_width = 0, m_height = 0;
  std::vector<double> m_rows;    // m_height + 1: the marginal cumulative distribution
  std::vector<float> m_columns;  // per row m_width + 1: the conditional ones
  std::vector<float> m_weights;  // per cell
  double m_total = 0.0;
};

}  // namespace shadelab::environment
