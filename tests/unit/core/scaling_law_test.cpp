#include "granjump/core/scaling_law.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "granjump/core/constants.h"
#include "granjump/core/flow.h"

using namespace granjump;

// (4.1) with u_s from (4.2) is (4.3) exactly, and (4.3) times d/h is (4.4): for any inputs.
TEST(ScalingLaw, IdentityOf41And42With43And44) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 10000; ++i) {
    const double alpha = 5 + 60 * U(rng), beta = 0.5 + U(rng);
    const double h = 0.01 + 3 * U(rng), d = h * (0.01 + 0.5 * U(rng)), phi = 0.05 + 0.8 * U(rng);
    const double z = degrees_to_radians(1 + 80 * U(rng));
    const double u = std::sqrt(gravity_m_s2 * h * phi * std::cos(z)) * (1.001 + 30 * U(rng));
    const double F = froude_mass_holdup(u, h, phi, z), Fm1 = froude_mass_holdup_minus_one(u, h, phi, z);
    const double us = slip_velocity(beta, u, d / h, phi);
    const double Fs = froude_basal(us, d, z);
    const double l41 = jump_length_over_d_basal(alpha, Fs, Fm1);
    const double l43 = jump_length_over_d(alpha * beta, phi, h / d, F, Fm1);
    const double l44 = jump_length_ratio(alpha * beta, phi, d / h, F, Fm1);
    ASSERT_NEAR(l41 / l43, 1.0, 1e-13) << i;
    ASSERT_NEAR(l44 * h / d / l43, 1.0, 1e-13) << i;
  }
}

TEST(ScalingLaw, HandComputed) {
  // gamma = 40, phi = 0.5, d/h = 0.1, F = 3: L/h = 40 * 0.05^0.6 * 1.5 = 60 * 0.165723... = 9.9434
  EXPECT_NEAR(jump_length_ratio(40, 0.5, 0.1, 3.0, 2.0), 60.0 * std::pow(0.05, 0.6), 1e-12);
  EXPECT_NEAR(60.0 * std::pow(0.05, 0.6), 9.94340, 1e-4);
  // u_s = beta u (d phi/h)^0.1 with beta = 1.2, u = 5, d/h = 0.2, phi = 0.5: 6 * 0.1^0.1 = 6 * 0.7943282 = 4.765969
  EXPECT_NEAR(slip_velocity(1.2, 5.0, 0.2, 0.5), 4.765969, 1e-6);
}

TEST(ScalingLaw, HighFroudePlateauAndDivergence) {
  // F -> infinity: L/d -> gamma phi^0.6 (h/d)^0.4 (the sec. 3.2 plateau); F -> 1: L/d ~ 1/(F-1).
  const double plateau = 40 * std::pow(0.5, 0.6) * std::pow(8.0, 0.4);
  EXPECT_NEAR(jump_length_over_d(40, 0.5, 8.0, 1e8, 1e8 - 1) / plateau, 1.0, 1e-7);
  const double a = jump_length_over_d(40, 0.5, 8.0, 1 + 1e-6, 1e-6);
  const double b = jump_length_over_d(40, 0.5, 8.0, 1 + 2e-6, 2e-6);
  EXPECT_NEAR(a / b, 2.0, 1e-5);
}

TEST(ScalingLaw, SharedPowerTermsMatchTheSeparateFunctions) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 10000; ++i) {
    const double beta = 0.5 + U(rng), gamma = 10 + 50 * U(rng), phi = 0.05 + 0.8 * U(rng);
    const double d_over_h = std::pow(10.0, -3 + 3 * U(rng)), Fm1 = std::pow(10.0, -8 + 10 * U(rng));
    const ScalingTerms t = scaling_terms(beta, gamma, phi * d_over_h, 1 + Fm1, Fm1);
    ASSERT_NEAR(t.slip_over_u / slip_velocity(beta, 1.0, d_over_h, phi), 1.0, 1e-14);
    ASSERT_NEAR(t.length_over_h / jump_length_ratio(gamma, phi, d_over_h, 1 + Fm1, Fm1), 1.0, 1e-14);
  }
}
