#include "granjump/core/flow.h"

#include <gtest/gtest.h>

#include <cmath>

#include "granjump/core/constants.h"

using namespace granjump;

TEST(Froude, ClassicByHand) {
  // u = 3, h = 0.1, zeta = 0: Fr = 3/sqrt(0.981) = 3.028912...
  EXPECT_NEAR(froude_classic(3.0, 0.1, 0.0), 3.0 / std::sqrt(0.981), 1e-14);
}

TEST(Froude, MassHoldupIsClassicOverSqrtPhi) {
  const double z = degrees_to_radians(24.0);
  for (double phi : {0.1, 0.5, 0.83})
    EXPECT_NEAR(froude_mass_holdup(2.0, 0.2, phi, z), froude_classic(2.0, 0.2, z) / std::sqrt(phi), 1e-13);
}

TEST(Froude, BasalByHand) {
  // u_s = 1, d = 0.04, zeta = 60 deg: cos = 0.5 -> sqrt(9.81*0.04*0.5) = 0.442944...
  EXPECT_NEAR(froude_basal(1.0, 0.04, degrees_to_radians(60.0)), 1.0 / std::sqrt(9.81 * 0.02), 1e-12);
}

TEST(Froude, MinusOneHasNoCancellation) {
  // u set to c (1 + 1e-10): F - 1 must be 1e-10 to ~1e-6 relative, where F computed in double then
  // minus 1 carries ~1e-6 relative error only by luck.
  const double h = 0.3, phi = 0.6, z = 0.4;
  const long double c = std::sqrt(9.81L * h * phi * std::cos(static_cast<long double>(z)));
  const double u = static_cast<double>(c * (1 + 1e-10L));
  const long double exact = (static_cast<long double>(u) - c) / c;
  EXPECT_NEAR(froude_mass_holdup_minus_one(u, h, phi, z) / static_cast<double>(exact), 1.0, 1e-6);
}
