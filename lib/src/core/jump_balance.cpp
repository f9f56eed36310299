#include "granjump/core/jump_balance.h"

#include <gsl/gsl_poly.h>

#include <cmath>
#include <limits>
#include <fmt/format.h>

namespace granjump {

double MeasuredClosure::factor(int i, double froude) const noexcept {
  const double x = std::log(std::fmin(std::fmax(froude, froude_lo), froude_hi));
  return intercept[i] + x * (slope_ln_froude[i] + x * curvature_ln_froude[i]);
}

ClosureFactors MeasuredClosure::at(double froude) const noexcept {
  if (!active) return {};
  return {factor(0, froude), factor(1, froude), factor(2, froude), factor(3, froude), factor(4, froude)};
}

double MeasuredClosure::factor_minimum(int i) const noexcept {
  double m = std::fmin(factor(i, froude_lo), factor(i, froude_hi));
  if (curvature_ln_froude[i] != 0) {
    const double vertex = -slope_ln_froude[i] / (2 * curvature_ln_froude[i]);
    if (vertex > std::log(froude_lo) && vertex < std::log(froude_hi)) m = std::fmin(m, factor(i, std::exp(vertex)));
  }
  return m;
}

double MeasuredClosure::mu_eff(double mu_b, double tan_zeta) const noexcept {
  return active ? mu_scale * std::fmin(mu_b, tan_zeta) + mu_offset : mu_b;
}

const char* closure_factor_name(int i) {
  static constexpr const char* names[MeasuredClosure::factor_count] = {"k_in", "k_out", "flux_in", "flux_out",
                                                                       "holdup"};
  return i >= 0 && i < MeasuredClosure::factor_count ? names[i] : "?";
}

std::array<double, 4> belanger_cubic_coefficients(const BalanceInput& in) {
  const double R = in.density_ratio;
  return {2.0 * in.flux_out * in.froude_sq,                                        // a0
          -(2.0 * in.flux_in * in.froude_sq + in.k * in.k_in_factor + in.lambda) * R,  // a1
          -in.lambda * R * R,                                                      // a2
          in.k * in.k_out_factor * R * R};                                         // a3
}

namespace {

struct Evaluation {
  double value, derivative, magnitude;
};

// Horner in double: the rounding error is a few ulps of sum |a_i H^i| (= magnitude), far below the
// 1e-12 relative residual the solver promises.
inline Evaluation evaluate(const std::array<double, 4>& a, double H) {
  double p = a[3], dp = 0, mag = std::fabs(a[3]);
  const double aH = std::fabs(H);
  for (int i = 2; i >= 0; --i) {
    dp = dp * H + p;
    p = p * H + a[i];
    mag = mag * aH + std::fabs(a[i]);
  }
  return {p, dp, mag};
}

// The residual the solver promises, |P(H)| / sum |a_i H^i|; a "root" above it is not accepted.
constexpr double residual_bound = 1e-12;

// Newton on P from the closed-form root; a step is kept only if it lowers |P| (double roots
// converge slowly and must not be made worse). Returns the final evaluation. Usually 1-2 steps; when
// the coefficients span many decades (lambda ~ -1e9, R ~ 1e3: tests/stress) the closed form can be
// off by O(1), so the iteration goes on (up to 60 steps) while the residual is above the bound.
inline Evaluation polish(const std::array<double, 4>& a, double& H) {
  Evaluation e = evaluate(a, H);
  for (int it = 0; it < 60 && e.value != 0 && e.derivative != 0; ++it) {
    if (it >= 4 && std::fabs(e.value) <= residual_bound * e.magnitude) break;
    const double next = H - e.value / e.derivative;
    if (!std::isfinite(next)) break;
    const Evaluation en = evaluate(a, next);
    if (!(std::fabs(en.value) < std::fabs(e.value))) break;
    H = next;
    e = en;
    if (std::fabs(e.value) <= 1e-15 * e.magnitude) break;
  }
  return e;
}

}  // namespace

BalanceSolution solve_augmented_belanger(const BalanceInput& in) noexcept {
  BalanceSolution sol;
  const auto a = belanger_cubic_coefficients(in);
  double r[3] = {0, 0, 0};
  sol.real_root_count = gsl_poly_solve_cubic(a[2] / a[3], a[1] / a[3], a[0] / a[3], &r[0], &r[1], &r[2]);
  for (int i = 0; i < sol.real_root_count; ++i) sol.real_roots[i] = r[i];
  const double R2 = in.density_ratio * in.density_ratio;
  bool any_above_one = false;
  for (int i = sol.real_root_count - 1; i >= 0; --i) {  // largest first; polish lazily
    double& H = sol.real_roots[i];
    const Evaluation e = polish(a, H);
    if (!(std::fabs(e.value) <= residual_bound * e.magnitude)) continue;  // not a root of P: lost by the closed form
    if (!(H > 1.0)) continue;
    any_above_one = true;
    const double fr2_down = in.froude_sq / (R2 * H * H * H);
    if (in.flux_out * fr2_down < in.k * in.k_out_factor) {
      sol.status = BalanceStatus::ok;
      sol.height_ratio = H;
      sol.chosen_index = i;
      sol.downstream_froude_sq = fr2_down;
      sol.residual_relative = std::fabs(e.value) / e.magnitude;
      sol.condition_number = e.magnitude / std::fabs(H * e.derivative);
      return sol;
    }
  }
  sol.status = any_above_one ? BalanceStatus::no_subcritical_root : BalanceStatus::no_root_above_one;
  return sol;
}

BalanceSolution solve_augmented_belanger_largest(const BalanceInput& in) noexcept {
  const auto a = belanger_cubic_coefficients(in);
  // Monic P/a3 = H^3 + b H^2 + c H + e; for H > 0, P/a3 >= H^3 - B H^2 - C H when e >= 0.
  if (!(a[3] > 0) || !(a[0] >= 0)) return solve_augmented_belanger(in);
  const double inv3 = 1.0 / a[3];
  const double B = std::fmax(-a[2] * inv3, 0.0), C = std::fmax(-a[1] * inv3, 0.0);
  double H = 0.5 * (B + std::sqrt(B * B + 4.0 * C));  // >= every positive root (dimensionless H)
  const double inflection = -a[2] * (inv3 / 3.0);
  if (!(H > 1.0) || !std::isfinite(H) || !(H > inflection)) return solve_augmented_belanger(in);
  Evaluation e = evaluate(a, H);
  // Halley steps (cubic convergence: 3 from a bound 6 % high), Newton where Halley's denominator is not
  // positive; a double root converges linearly. Whatever the path, the result is certified below.
  double previous_step = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 200 && e.value != 0; ++it) {
    if (!(e.derivative > 0)) return solve_augmented_belanger(in);
    const double second = 6.0 * a[3] * H + 2.0 * a[2];  // P''
    const double denom = 2.0 * e.derivative * e.derivative - e.value * second;
    const double step = denom > 0 ? 2.0 * e.value * e.derivative / denom : e.value / e.derivative;
    const double next = H - step;
    if (!(next > inflection)) return solve_augmented_belanger(in);
    const Evaluation en = evaluate(a, next);
    if (it > 0 && !(std::fabs(en.value) < std::fabs(e.value))) break;  // rounding floor reached
    H = next;
    e = en;
    const double size = std::fabs(step);
    // Converging cubically (the step fell by 1e3 or more): the error left is ~ step^3, below rounding.
    if (size <= 1e-7 * H && size <= 1e-3 * previous_step) break;
    if (size <= 4e-16 * H) break;
    previous_step = size;
  }
  // Certificate: right of the inflection P' increases, so a root there with P' > 0 is the largest.
  if (!(std::fabs(e.value) <= residual_bound * e.magnitude) || !(H > 1.0) || !(e.derivative > 0) ||
      !(H > inflection))
    return solve_augmented_belanger(in);
  const double fr2_down = in.froude_sq / (in.density_ratio * in.density_ratio * H * H * H);
  if (!(in.flux_out * fr2_down < in.k * in.k_out_factor)) return solve_augmented_belanger(in);
  BalanceSolution sol;
  sol.status = BalanceStatus::ok;
  sol.height_ratio = H;
  sol.downstream_froude_sq = fr2_down;
  sol.residual_relative = std::fabs(e.value) / e.magnitude;
  sol.condition_number = e.magnitude / std::fabs(H * e.derivative);
  return sol;
}

std::string explain_root_choice(const BalanceInput& in, const BalanceSolution& sol) {
  // The paper's closure keeps its plain names; a measured closure names b2 and k2.
  const char* fr2 = in.flux_out == 1.0 ? "Fr2^2" : "b2 Fr2^2";
  const char* k = in.k_in_factor == in.k_out_factor ? "k" : "k2";
  const double k2 = in.k * in.k_out_factor;
  std::string roots;
  for (int i = 0; i < sol.real_root_count; ++i)
    roots += fmt::format("{}{:.6g}", i ? ", " : "", sol.real_roots[i]);
  switch (sol.status) {
    case BalanceStatus::ok:
      return fmt::format(
          "cubic has {} real root(s) [{}]; took H = {:.6g}, the largest root with H > 1 whose "
          "downstream state is subcritical ({} = {:.4g} < {} = {:g})",
          sol.real_root_count, roots, sol.height_ratio, fr2, in.flux_out * sol.downstream_froude_sq, k, k2);
    case BalanceStatus::no_subcritical_root:
      return fmt::format(
          "cubic has {} real root(s) [{}]; every root with H > 1 leaves a supercritical downstream "
          "flow ({} >= {} = {:g}), so no standing jump balances",
          sol.real_root_count, roots, fr2, k, k2);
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
