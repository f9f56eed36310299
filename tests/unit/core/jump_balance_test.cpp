#include "granjump/core/jump_balance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace granjump;

namespace {

double residual(const BalanceInput& in, double H) {
  const auto a = belanger_cubic_coefficients(in);
  const long double h = H;
  const long double p = ((a[3] * h + a[2]) * h + a[1]) * h + a[0];
  const long double m = std::fabs(a[3] * h * h * h) + std::fabs(a[2] * h * h) + std::fabs(a[1] * h) + std::fabs(a[0]);
  return static_cast<double>(std::fabs(p) / m);
}

// lambda that makes H0 a root: the cubic is linear in lambda.
double lambda_for_root(double fr2, double R, double k, double H0) {
  const double x = R * H0;
  return (k * x * x * H0 - (2 * fr2 + k) * x + 2 * fr2) / (x * (x + 1));
}

}  // namespace

TEST(Belanger, ClassicLimitRecoversBelanger) {
  for (double Fr : {1.01, 1.5, 2.0, 5.0, 30.0, 1e3}) {
    const BalanceSolution s = solve_augmented_belanger({Fr * Fr, 1.0, 0.0, 1.0});
    ASSERT_EQ(s.status, BalanceStatus::ok);
    EXPECT_NEAR(s.height_ratio / classic_belanger_height_ratio(Fr), 1.0, 1e-13) << Fr;
    EXPECT_EQ(s.real_root_count, 3);  // (H - 1)(H^2 + H - 2 Fr^2): 1, the conjugate, a negative root
  }
  // Fr = 2 by hand: (sqrt(33) - 1)/2 = 2.3722813232690143
  EXPECT_NEAR(classic_belanger_height_ratio(2.0), 2.3722813232690143, 1e-15);
}

TEST(Belanger, HandBuiltRoot) {
  // Fr^2 = 9, R = 1.5, k = 1, H = 4 gives lambda = (144 - 114 + 18)/42 = 8/7 (by hand).
  const double lambda = lambda_for_root(9, 1.5, 1, 4);
  EXPECT_NEAR(lambda, 8.0 / 7.0, 1e-15);
  const BalanceSolution s = solve_augmented_belanger({9, 1.5, lambda, 1});
  ASSERT_EQ(s.status, BalanceStatus::ok);
  EXPECT_NEAR(s.height_ratio, 4.0, 1e-13);
  EXPECT_NEAR(s.downstream_froude_sq, 9.0 / (2.25 * 64), 1e-14);
}

TEST(Belanger, HandBuiltRootsAcrossRange) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 20000; ++i) {
    const double R = 1 + 4 * U(rng), k = 0.5 + U(rng);
    const double H0 = 1.05 + 50 * U(rng);
    // subcritical downstream: Fr^2 < k R^2 H0^3
    const double fr2 = k * R * R * H0 * H0 * H0 * (0.01 + 0.98 * U(rng));
    const double lambda = lambda_for_root(fr2, R, k, H0);
    const BalanceSolution s = solve_augmented_belanger({fr2, R, lambda, k});
    ASSERT_EQ(s.status, BalanceStatus::ok) << i;
    // H0 is a qualifying root, so the chosen (largest qualifying) root is at least H0.
    ASSERT_GE(s.height_ratio, H0 * (1 - 1e-9)) << i;
    ASSERT_LE(residual({fr2, R, lambda, k}, s.height_ratio), 1e-12) << i;
  }
}

// The sweep: F from 1+1e-9 to 1e4, R from 1 to 5, lambda from -50 to 50.
TEST(Belanger, ResidualAtChosenRootOverBroadSweep) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  int solved = 0, refused = 0;
  for (int i = 0; i < 200000; ++i) {
    const double Fm1 = std::pow(10.0, -9 + 13 * U(rng));
    const double F = 1 + Fm1, phi = 0.05 + 0.9 * U(rng);
    const double fr2 = F * F * phi;
    const BalanceInput in{fr2, 1 + 4 * U(rng), -50 + 100 * U(rng), 1.0};
    const BalanceSolution s = solve_augmented_belanger(in);
    const int first_polished = s.status == BalanceStatus::ok ? s.chosen_index : 0;
    for (int r = first_polished; r < s.real_root_count; ++r) ASSERT_LE(residual(in, s.real_roots[r]), 1e-12) << i;
    if (s.status == BalanceStatus::ok) {
      ++solved;
      ASSERT_GT(s.height_ratio, 1.0);
      ASSERT_LT(s.downstream_froude_sq, in.k);
      ASSERT_LE(s.residual_relative, 1e-12);
      ASSERT_NEAR(s.residual_relative, residual(in, s.height_ratio), 1e-15);
      // No larger qualifying root was skipped.
      for (int r = s.chosen_index + 1; r < s.real_root_count; ++r)
        ASSERT_FALSE(s.real_roots[r] > 1 && fr2 / (in.density_ratio * in.density_ratio * std::pow(s.real_roots[r], 3)) < 1);
    } else {
      ++refused;
      for (int r = 0; r < s.real_root_count; ++r) {
        const double H = s.real_roots[r];
        ASSERT_TRUE(H <= 1 || fr2 / (in.density_ratio * in.density_ratio * H * H * H) >= in.k) << i;
      }
    }
  }
  EXPECT_GT(solved, 100000);  // most of the range has a physical root
  EXPECT_GT(refused, 0);      // and the refusal path is exercised
}

TEST(Belanger, ExplainsChoiceAndRefusal) {
  const BalanceInput ok{4, 1, 0, 1};
  EXPECT_NE(explain_root_choice(ok, solve_augmented_belanger(ok)).find("largest root with H > 1"), std::string::npos);
  // Strong friction over a long jump: lambda = -50 at Fr^2 = 1.2, R = 1 leaves no root above 1.
  const BalanceInput bad{1.2, 1, -50, 1};
  const BalanceSolution s = solve_augmented_belanger(bad);
  EXPECT_NE(s.status, BalanceStatus::ok);
  EXPECT_NE(explain_root_choice(bad, s).find("no"), std::string::npos);
}
