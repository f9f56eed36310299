// The sweep's root solver (core/jump_balance.h, solve_augmented_belanger_largest: Newton from an upper
// bound onto the largest root) against the general one (GSL's closed form + Newton polish) and
// against closed forms. The MPFR comparison of both is in tests/stress/balance_stress_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "granjump/core/jump_balance.h"

using namespace granjump;

namespace {

// Same status as the general solver; the same root to (condition number) x 1e-14 (1e-7 at a double
// root, where the pair is resolved only to sqrt(eps)); the promised residual.
void expect_same_choice(const BalanceInput& in) {
  const BalanceSolution g = solve_augmented_belanger(in), f = solve_augmented_belanger_largest(in);
  ASSERT_EQ(static_cast<int>(f.status), static_cast<int>(g.status))
      << "Fr^2=" << in.froude_sq << " R=" << in.density_ratio << " lambda=" << in.lambda << " k=" << in.k;
  if (g.status != BalanceStatus::ok) return;
  const double cond = std::max(1.0, g.condition_number);
  EXPECT_LE(std::fabs(f.height_ratio / g.height_ratio - 1), std::min(1e-14 * cond, 1e-7))
      << "H " << f.height_ratio << " vs " << g.height_ratio << " cond " << cond << " at Fr^2=" << in.froude_sq
      << " R=" << in.density_ratio << " lambda=" << in.lambda << " k=" << in.k;
  EXPECT_LE(f.residual_relative, 1e-12);
  EXPECT_LT(f.downstream_froude_sq, in.k);
}

}  // namespace

TEST(BalanceLargestRoot, ClassicBelangerClosedForm) {
  // R = 1, lambda = 0, k = 1: (H - 1)(H^2 + H - 2 Fr^2) = 0, H = (sqrt(1 + 8 Fr^2) - 1)/2.
  for (double fr : {1.01, 1.5, 2.0, 3.7, 10.0, 100.0, 1e4}) {
    const BalanceSolution s = solve_augmented_belanger_largest({fr * fr, 1.0, 0.0, 1.0});
    ASSERT_EQ(s.status, BalanceStatus::ok) << fr;
    EXPECT_NEAR(s.height_ratio, 0.5 * (std::sqrt(1 + 8 * fr * fr) - 1), 1e-14 * s.height_ratio) << fr;
  }
}

TEST(BalanceLargestRoot, TakesTheFastPathOnTheSweepExample) {
  // Mean case of examples/sweep-catching-dam.toml: three real roots, the largest chosen. The fast path
  // lists no roots (real_root_count = 0): it did not fall back to the closed form.
  const BalanceInput in{19.2, 0.64 / 0.45, 1.1, 1.0};  // roots about -5.15, 0.66, 5.59
  const BalanceSolution f = solve_augmented_belanger_largest(in), g = solve_augmented_belanger(in);
  ASSERT_EQ(g.status, BalanceStatus::ok);
  ASSERT_EQ(g.real_root_count, 3);
  EXPECT_EQ(g.chosen_index, 2);
  ASSERT_EQ(f.status, BalanceStatus::ok);
  EXPECT_EQ(f.real_root_count, 0);
  EXPECT_NEAR(f.height_ratio, g.height_ratio, 1e-14 * g.height_ratio);
}

TEST(BalanceLargestRoot, RefusalsAreThoseOfTheGeneralSolver) {
  // No root above 1 (strong friction over the jump: lambda very negative) and supercritical roots.
  expect_same_choice({1.2, 1.0, -50.0, 1.0});
  EXPECT_NE(solve_augmented_belanger_largest({1.2, 1.0, -50.0, 1.0}).status, BalanceStatus::ok);
  expect_same_choice({400.0, 1.0, -1e4, 1.0});
}

TEST(BalanceLargestRoot, AgreesWithTheGeneralSolverAcrossTheRange) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> U(0, 1);
  for (int i = 0; i < 20000; ++i) {
    const double fr2 = std::pow(10.0, -3 + 11 * U(rng)), R = 1 + 9 * U(rng), k = 0.3 + 2 * U(rng);
    const double lambda = std::copysign(std::pow(10.0, -6 + 10 * U(rng)), U(rng) - 0.5);
    expect_same_choice({fr2, R, lambda, k});
    if (HasFatalFailure()) return;
  }
}

TEST(BalanceLargestRoot, NearADoubleLargestRoot) {
  // P(H0) = P'(H0) = 0 is linear in (lambda, Fr^2): a double root at H0, perturbed in lambda.
  for (double R : {1.0, 1.5, 3.0})
    for (double k : {0.5, 1.0, 2.0})
      for (double H0 : {1.5, 3.0, 10.0}) {
        const double x = R * H0;
        // P  = k R^2 H^3 - lambda (R^2 H^2 + R H) - 2 Fr^2 (R H - 1) - k R H
        // P' = 3 k R^2 H^2 - lambda (2 R^2 H + R) - 2 Fr^2 R - k R
        const double a11 = x * x + x, a12 = 2 * (x - 1), b1 = k * x * x * H0 - k * x;
        const double a21 = 2 * R * x + R, a22 = 2 * R, b2 = 3 * k * x * x - k * R;
        const double det = a11 * a22 - a12 * a21;
        const double lambda = (b1 * a22 - a12 * b2) / det, fr2 = (a11 * b2 - a21 * b1) / det;
        if (!(fr2 > 0)) continue;
        for (double rel : {0.0, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, -1e-3}) {
          expect_same_choice({fr2, R, lambda * (1 + rel), k});
          if (HasFatalFailure()) return;
        }
      }
}
