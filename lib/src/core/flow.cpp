#include "granjump/core/flow.h"

#include <cmath>

#include "granjump/core/constants.h"

#if defined(GRANJUMP_HAVE_QUADMATH)
// libquadmath (GCC's runtime; also linkable from clang). Declared here rather than through
// <quadmath.h>, which clang does not find in GCC's private include directory.
__extension__ typedef __float128 granjump_quad;
extern "C" granjump_quad cosq(granjump_quad) noexcept;
extern "C" granjump_quad sqrtq(granjump_quad) noexcept;
#endif

namespace granjump {

double degrees_to_radians(double deg) { return deg * (pi / 180.0); }

// The wave speeds are formed as products of square roots, sqrt(g cos zeta) sqrt(h) [sqrt(phi)], so
// that huge h (g h overflowing) and denormal h (g h losing digits) still give F to full precision.

// eq. (2.1)
double froude_classic(double u_m_s, double h_m, double slope_rad) {
  return u_m_s / (std::sqrt(gravity_m_s2 * std::cos(slope_rad)) * std::sqrt(h_m));
}

// eq. (2.2)
double froude_mass_holdup(double u_m_s, double h_m, double phi, double slope_rad) {
  return u_m_s / (std::sqrt(gravity_m_s2 * std::cos(slope_rad)) * std::sqrt(h_m) * std::sqrt(phi));
}

// (u - c)/c with c = sqrt(g h phi cos zeta), eq. (2.2) minus one. In long double c carries ~5e-20
// relative error, which (u - c)/c amplifies by 1/(F - 1); near F = 1 the difference is re-formed in
// binary128 (cos and sqrt to ~1e-34), so F - 1 keeps double precision down to F - 1 ~ 1e-15.
double froude_mass_holdup_minus_one(double u_m_s, double h_m, double phi, double slope_rad) {
  using ld = long double;
  const ld c = std::sqrt(static_cast<ld>(gravity_m_s2) * std::cos(static_cast<ld>(slope_rad))) *
               std::sqrt(static_cast<ld>(h_m)) * std::sqrt(static_cast<ld>(phi));
  const ld f_minus_one = (static_cast<ld>(u_m_s) - c) / c;
#if defined(GRANJUMP_HAVE_QUADMATH)
  if (std::fabs(f_minus_one) < 1e-3L) {
    using q = granjump_quad;
    const q cq = sqrtq(static_cast<q>(gravity_m_s2) * cosq(static_cast<q>(slope_rad))) *
                 sqrtq(static_cast<q>(h_m)) * sqrtq(static_cast<q>(phi));
    return static_cast<double>((static_cast<q>(u_m_s) - cq) / cq);
  }
#endif
  return static_cast<double>(f_minus_one);
}

// eq. (2.3)
double froude_basal(double slip_velocity_m_s, double d_m, double slope_rad) {
  return slip_velocity_m_s / (std::sqrt(gravity_m_s2 * std::cos(slope_rad)) * std::sqrt(d_m));
}

}  // namespace granjump
