// Irradiance from order-2 spherical harmonics (Ramamoorthi & Hanrahan 2001, "An Efficient
// Representation for Irradiance Environment Maps"): the map's radiance projected on the nine
// real harmonics of bands 0..2 and convolved with the clamped cosine, whose band factors are
// A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4 (their eq. 8).
#pragma once

#include <shadelab/environment/equirect.h>

#include <glm/vec3.hpp>

#include <array>

namespace shadelab::environment {

// L_lm = integral of L(w) Y_lm(w) dw over the sphere, summed over the map's texels (the
// centre direction times the texel's exact solid angle), in shading::shIrradiance's order.
std::array<glm::dvec3, 9> projectRadiance(const EquirectMap& map);

// The coefficients shading::shIrradiance reads: A_l / pi L_lm, so that their sum with the
// harmonics at n is E(n) / pi, the cosine-weighted mean radiance about n.
std::array<glm::vec3, 9> irradianceCoefficients(const std::array<glm::dvec3, 9>& radiance);

// The nine harmonics at a unit direction, in that order (the constants of shIrradiance).
std::array<double, 9> shBasis(glm::dvec3 d);

}  // namespace shadelab::environment
