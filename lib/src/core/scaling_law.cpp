#include "granjump/core/scaling_law.h"

#include <cmath>

namespace granjump {

// eq. (4.2)
double slip_velocity(double beta, double u, double d_over_h, double phi) {
  return beta * u * std::pow(d_over_h * phi, slip_exponent);
}

// eq. (4.1)
double jump_length_over_d_basal(double alpha, double froude_basal, double F_minus_one) {
  return alpha * froude_basal / F_minus_one;
}

// eq. (4.3)
double jump_length_over_d(double gamma, double phi, double h_over_d, double F, double F_minus_one) {
  return gamma * std::pow(phi, length_phi_exponent) * std::pow(h_over_d, length_height_exponent) *
         (F / F_minus_one);
}

// eq. (4.4)
double jump_length_ratio(double gamma, double phi, double d_over_h, double F, double F_minus_one) {
  return gamma * std::pow(phi * d_over_h, length_phi_exponent) * (F / F_minus_one);
}

// eqs. (4.2) and (4.4)
ScalingTerms scaling_terms(double beta, double gamma, double phi_d_over_h, double F, double F_minus_one) {
  static_assert(length_phi_exponent - 6 * slip_exponent < 1e-15 && 6 * slip_exponent - length_phi_exponent < 1e-15,
                "x^0.6 is formed as (x^0.1)^6");
  const double p1 = std::pow(phi_d_over_h, slip_exponent);
  const double p3 = p1 * p1 * p1;
  return {beta * p1, gamma * (p3 * p3) * (F / F_minus_one)};
}

}  // namespace granjump
