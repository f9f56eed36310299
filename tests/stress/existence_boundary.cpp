// Where the physical root of the augmented Belanger balance stops existing (manuals/theory.md):
// for each Fr^2, R (k = 1) the critical lambda_c below which no root qualifies (found by bisection on
// lambda, the status being monotone in lambda: dP/dlambda < 0 at the physical root, see
// tests/property), the status just below it, the root H at lambda_c + and its condition number.
// The last column is the closed form of manuals/theory.md: H* = max(1, (Fr^2/(k R^2))^(1/3)) and
// lambda_c = (k R^2 H*^3 - (2 Fr^2 + k) R H* + 2 Fr^2) / (R^2 H*^2 + R H*).
// Run: build*/tests/stress/stress_existence_boundary
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "granjump/core/jump_balance.h"

using namespace granjump;

int main() {
  std::printf("%8s %6s %14s %12s %12s %12s  %-28s %14s\n", "Fr^2", "R", "lambda_c", "H(lambda_c+)", "Fr2^2",
              "cond", "below lambda_c", "closed form");
  for (double fr2 : {0.25, 0.5, 1.0, 2.0, 5.0, 20.0, 100.0, 1000.0})
    for (double R : {1.0, 1.2, 1.42, 2.0}) {
      const double k = 1.0;
      double lo = -1e6, hi = 1e6;  // ok at hi, not ok at lo (checked)
      if (solve_augmented_belanger({fr2, R, hi, k}).status != BalanceStatus::ok ||
          solve_augmented_belanger({fr2, R, lo, k}).status == BalanceStatus::ok) {
        std::printf("%8g %6g  no sign change of the status over lambda in [-1e6, 1e6]\n", fr2, R);
        continue;
      }
      for (int i = 0; i < 200 && hi - lo > 1e-13 * (1 + std::fabs(hi)); ++i) {
        const double mid = 0.5 * (lo + hi);
        (solve_augmented_belanger({fr2, R, mid, k}).status == BalanceStatus::ok ? hi : lo) = mid;
      }
      const BalanceSolution at = solve_augmented_belanger({fr2, R, hi, k});
      const BalanceSolution below = solve_augmented_belanger({fr2, R, lo, k});
      const double Hs = std::max(1.0, std::cbrt(fr2 / (k * R * R)));
      const double closed = (k * R * R * Hs * Hs * Hs - (2 * fr2 + k) * R * Hs + 2 * fr2) / (R * R * Hs * Hs + R * Hs);
      std::printf("%8g %6g %14.8g %12.8g %12.6g %12.3g  %-28s %14.8g\n", fr2, R, hi, at.height_ratio,
                  at.downstream_froude_sq, at.condition_number,
                  below.status == BalanceStatus::no_root_above_one ? "no root H > 1" : "roots > 1 all supercritical",
                  closed);
    }
  return 0;
}
