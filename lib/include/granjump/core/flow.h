// Froude numbers of the incoming flow (paper sec. 2.3). SI units throughout.
#pragma once

namespace granjump {

// Fr = u / sqrt(g h cos(zeta)), eq. (2.1). u [m/s], h [m], slope [rad].
double froude_classic(double u_m_s, double h_m, double slope_rad);

// F = u / sqrt(g h phi cos(zeta)), eq. (2.2): Froude number on the mass hold-up h*phi.
double froude_mass_holdup(double u_m_s, double h_m, double phi, double slope_rad);

// F - 1 computed without cancellation near F = 1 (the wave speed is formed in long double).
double froude_mass_holdup_minus_one(double u_m_s, double h_m, double phi, double slope_rad);

// F_s = u_s / sqrt(g d cos(zeta)), eq. (2.3): basal Froude number on the slip velocity.
double froude_basal(double slip_velocity_m_s, double d_m, double slope_rad);

double degrees_to_radians(double deg);

}  // namespace granjump
