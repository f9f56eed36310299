// The jump-length scaling law of Escobar et al. (2023), sec. 4: eqs. (4.1)-(4.4).
// All functions are dimensionless; F_minus_one = F - 1 is passed separately so callers near
// F = 1 can supply it without cancellation (see froude_mass_holdup_minus_one).
#pragma once

namespace granjump {

// u_s = beta u (d phi / h)^0.1, eq. (4.2). Returns u_s in the units of u.
double slip_velocity(double beta, double u, double d_over_h, double phi);

// L/d = alpha F_s / (F - 1), eq. (4.1).
double jump_length_over_d_basal(double alpha, double froude_basal, double F_minus_one);

// L/d = gamma phi^0.6 (h/d)^0.4 F / (F - 1), eq. (4.3).
double jump_length_over_d(double gamma, double phi, double h_over_d, double F, double F_minus_one);

// L/h = gamma (phi d/h)^0.6 F / (F - 1), eq. (4.4).
double jump_length_ratio(double gamma, double phi, double d_over_h, double F, double F_minus_one);

// (4.2) and (4.4) share the power of x = phi d/h: u_s/u = beta x^0.1 and L/h = gamma x^0.6 F/(F-1).
// One pow instead of two (x^0.6 = (x^0.1)^6) for the sweep's hot loop; equal to the functions above
// to a few ulps (tested).
struct ScalingTerms {
  double slip_over_u;    // u_s/u, eq. (4.2)
  double length_over_h;  // L/h, eq. (4.4)
};
ScalingTerms scaling_terms(double beta, double gamma, double phi_d_over_h, double F, double F_minus_one);

// The paper's exponents (eqs. 4.2-4.4), named so a free-exponent fit can refer to them.
inline constexpr double slip_exponent = 0.1;          // (4.2)
inline constexpr double length_phi_exponent = 0.6;    // (4.3)
inline constexpr double length_height_exponent = 0.4; // (4.3)

}  // namespace granjump
