#include "granjump/core/jump_balance.h"

#include <gsl/gsl_poly.h>

#include <cmath>
#include <fmt/format.h>

namespace granjump {

std::array<double, 4> belanger_cubic_coefficients(const BalanceInput& in) {
  const double R = in.density_ratio;
  return {2.0 * in.froude_sq,                              // a0
          -(2.0 * in.froude_sq + in.k + in.lambda) * R,    // a1
          -in.lambda * R * R,                              // a2
          in.k * R * R};                                   // a3
}

namespace {

struct Evaluation {
  long double value, derivative, magnitude;
};

Evaluation evaluate(const std::array<double, 4>& a, long double H) {
  long double p = a[3], dp = 0, mag = std::fabs(static_cast<long double>(a[3]));
  for (int i = 2; i >= 0; --i) {
    dp = dp * H + p;
    p = p * H + a[i];
    mag = mag * std::fabs(H) + std::fabs(static_cast<long double>(a[i]));
  }
  return {p, dp, mag};
}

double polish(const std::array<double, 4>& a, double root) {
  long double H = root;
  for (int it = 0; it < 4; ++it) {
    const Evaluation e = evaluate(a, H);
    if (e.derivative == 0 || e.value == 0) break;
    const long double next = H - e.value / e.derivative;
    if (!std::isfinite(static_cast<double>(next))) break;
    // Keep the Newton step only if it lowers the residual (double roots converge slowly).
    if (std::fabs(evaluate(a, next).value) >= std::fabs(e.value)) break;
    H = next;
  }
  return static_cast<double>(H);
}

}  // namespace

BalanceSolution solve_augmented_belanger(const BalanceInput& in) noexcept {
  BalanceSolution sol;
  const auto a = belanger_cubic_coefficients(in);
  double r[3] = {0, 0, 0};
  sol.real_root_count = gsl_poly_solve_cubic(a[2] / a[3], a[1] / a[3], a[0] / a[3], &r[0], &r[1], &r[2]);
  bool any_above_one = false;
  for (int i = 0; i < sol.real_root_count; ++i) sol.real_roots[i] = polish(a, r[i]);
  const double R2 = in.density_ratio * in.density_ratio;
  for (int i = sol.real_root_count - 1; i >= 0; --i) {  // largest first
    const double H = sol.real_roots[i];
    if (!(H > 1.0)) continue;
    any_above_one = true;
    const double fr2_down = in.froude_sq / (R2 * H * H * H);
    if (fr2_down < in.k) {
      const Evaluation e = evaluate(a, H);
      sol.status = BalanceStatus::ok;
      sol.height_ratio = H;
      sol.chosen_index = i;
      sol.downstream_froude_sq = fr2_down;
      sol.residual_relative = static_cast<double>(std::fabs(e.value) / e.magnitude);
      sol.condition_number = static_cast<double>(e.magnitude / std::fabs(H * e.derivative));
      return sol;
    }
  }
  sol.status = any_above_one ? BalanceStatus::no_subcritical_root : BalanceStatus::no_root_above_one;
  return sol;
}

std::string explain_root_choice(const BalanceInput& in, const BalanceSolution& sol) {
  std::string roots;
  for (int i = 0; i < sol.real_root_count; ++i)
    roots += fmt::format("{}{:.6g}", i ? ", " : "", sol.real_roots[i]);
  switch (sol.status) {
    case BalanceStatus::ok:
      return fmt::format(
          "cubic has {} real root(s) [{}]; took H = {:.6g}, the largest root with H > 1 whose "
          "downstream state is subcritical (Fr2^2 = {:.4g} < k = {:g})",
          sol.real_root_count, roots, sol.height_ratio, sol.downstream_froude_sq, in.k);
    case BalanceStatus::no_subcritical_root:
      return fmt::format(
          "cubic has {} real root(s) [{}]; every root with H > 1 leaves a supercritical downstream "
          "flow (Fr2^2 >= k = {:g}), so no standing jump balances",
          sol.real_root_count, roots, in.k);
    case BalanceStatus::no_root_above_one:
      break;
  }
  return fmt::format("cubic has {} real root(s) [{}]; none has H = h2/h1 > 1, so no jump balances",
                     sol.real_root_count, roots);
}

// Classic Belanger conjugate depth ratio (R = 1, lambda = 0, k = 1).
double classic_belanger_height_ratio(double froude_classic) {
  return 0.5 * (std::sqrt(1.0 + 8.0 * froude_classic * froude_classic) - 1.0);
}

}  // namespace granjump
