#include "granjump/core/flow.h"

#include <cmath>

#include "granjump/core/constants.h"

namespace granjump {

double degrees_to_radians(double deg) { return deg * (pi / 180.0); }

// eq. (2.1)
double froude_classic(double u_m_s, double h_m, double slope_rad) {
  return u_m_s / std::sqrt(gravity_m_s2 * h_m * std::cos(slope_rad));
}

// eq. (2.2)
double froude_mass_holdup(double u_m_s, double h_m, double phi, double slope_rad) {
  return u_m_s / std::sqrt(gravity_m_s2 * h_m * phi * std::cos(slope_rad));
}

// (u - c)/c with c = sqrt(g h phi cos zeta) in extended precision, eq. (2.2) minus one.
double froude_mass_holdup_minus_one(double u_m_s, double h_m, double phi, double slope_rad) {
  const long double c = std::sqrt(static_cast<long double>(gravity_m_s2) * h_m * phi *
                                  std::cos(static_cast<long double>(slope_rad)));
  return static_cast<double>((static_cast<long double>(u_m_s) - c) / c);
}

// eq. (2.3)
double froude_basal(double slip_velocity_m_s, double d_m, double slope_rad) {
  return slip_velocity_m_s / std::sqrt(gravity_m_s2 * d_m * std::cos(slope_rad));
}

}  // namespace granjump
