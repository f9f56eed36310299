// The augmented Belanger momentum balance over a standing jump of length L (manuals/design.md §2, manuals/theory.md §3;
// Mejean et al. 2017, closed with L/h from eq. 4.4). Dimensionless: H = h2/h1.
//
//   k2 R^2 H^3 - lambda R^2 H^2 - (2 b1 Fr^2 + k1 + lambda) R H + 2 b2 Fr^2 = 0,
//   R = phi2/phi1, lambda = c (L/h)(tan zeta - mu_eff), Fr^2 = u^2/(g h cos zeta),
// with the measured-closure factors (manuals/theory.md sec. 3): k1, k2 the earth-pressure coefficients
// in front of and behind the jump, b1, b2 the momentum-flux factors int rho u^2 dz / (rho h u^2), c the
// held mass over the trapezoid (in lambda). The paper's closure: k1 = k2 = k, b1 = b2 = 1, c = 1.
//
// The physical root is the largest real H > 1 whose downstream state is subcritical in the
// model's own wave speed, b2 Fr2^2 = b2 Fr^2/(R^2 H^3) < k2. See manuals/theory.md.
#pragma once

#include <array>
#include <string>

namespace granjump {

struct BalanceInput {
  double froude_sq = 0;    // Fr^2 of the incoming flow, eq. (2.1) squared
  double density_ratio = 1;  // R = phi2/phi1 >= 1
  double lambda = 0;       // c (L/h)(tan zeta - mu_eff)
  double k = 1;            // earth-pressure coefficient > 0 (the paper's, both ends)
  double k_in_factor = 1;  // k1 = k k_in_factor in front of the jump
  double k_out_factor = 1; // k2 = k k_out_factor behind it
  double flux_in = 1;      // momentum-flux factor b1 > 0 in front of the jump
  double flux_out = 1;     // b2 > 0 behind it
};

// The measured-closure factors at one incoming state (1 each: the paper's closure).
struct ClosureFactors {
  double k_in = 1, k_out = 1;        // earth-pressure coefficients in front of and behind the jump
  double flux_in = 1, flux_out = 1;  // momentum-flux factors b1, b2
  double holdup = 1;                 // held mass over the trapezoid, c
};

// A closure calibrated on measured momentum budgets (granjump calibrate --closure; manuals/theory.md sec. 3):
// each factor c0 + c1 ln F + c2 (ln F)^2 with F clamped to [froude_lo, froude_hi], the calibrated range, and the
// friction of the weight term mu_eff = mu_scale min(mu_b, tan zeta) + mu_offset. Numbers only, so the sweep's hot
// loop can carry it.
struct MeasuredClosure {
  static constexpr int factor_count = 5;  // k_in, k_out, flux_in, flux_out, holdup
  bool active = false;                    // false: the paper's closure (factors 1, mu_eff as given)
  std::array<double, factor_count> intercept{1, 1, 1, 1, 1}, slope_ln_froude{0, 0, 0, 0, 0},
      curvature_ln_froude{0, 0, 0, 0, 0};
  double mu_scale = 1, mu_offset = 0;
  double froude_lo = 1, froude_hi = 1;
  double factor(int i, double froude) const noexcept;  // factor i at F (clamped)
  ClosureFactors at(double froude) const noexcept;
  double mu_eff(double mu_b, double tan_zeta) const noexcept;
  // The smallest value of factor i over [froude_lo, froude_hi] (ends and the parabola's vertex).
  double factor_minimum(int i) const noexcept;
};
const char* closure_factor_name(int i);  // k_in, k_out, flux_in, flux_out, holdup

enum class BalanceStatus { ok, no_root_above_one, no_subcritical_root };

struct BalanceSolution {
  BalanceStatus status = BalanceStatus::no_root_above_one;
  double height_ratio = 0;             // H = h2/h1 of the chosen root
  double residual_relative = 0;        // |P(H)| / sum |a_i H^i|
  double condition_number = 0;         // sum |a_i H^i| / |H P'(H)|: relative sensitivity of H
  double downstream_froude_sq = 0;     // Fr2^2 = Fr^2/(R^2 H^3) (without b2)
  int real_root_count = 0;             // real roots of the cubic (1 or 3)
  // Ascending; only real_root_count are set. Roots are Newton-polished from the largest down to the
  // chosen one (all of them when none qualifies); those below the chosen one are GSL's closed form.
  std::array<double, 3> real_roots{};
  int chosen_index = -1;
};

// Cubic coefficients a3..a0 of P(H) (ascending index: a[0] = a0).
std::array<double, 4> belanger_cubic_coefficients(const BalanceInput& in);

// Solve with GSL's closed-form cubic, polish candidate roots by Newton, choose the physical one.
// noexcept and allocation-free: safe in the sweep's hot loop.
BalanceSolution solve_augmented_belanger(const BalanceInput& in) noexcept;

// The same choice without the closed form, for the sweep's hot loop: the physical root is decided by
// the LARGEST real root alone (Fr2^2 = Fr^2/(R^2 H^3) falls with H, so if the largest root H > 1 is
// supercritical every smaller one is too). Newton from an upper bound of the positive roots,
// U = (B + sqrt(B^2 + 4C))/2 with -B, -C the negative parts of the monic a2, a1 (a0 > 0 only raises
// P for H > 0), by Halley steps while every iterate stays right of the inflection point -a2/(3 a3),
// where P is convex and P' increasing: a root there with P' > 0 is certainly the largest. Returns
// status ok with height_ratio, residual_relative (same 1e-12 bound), condition_number and
// downstream_froude_sq, but real_root_count = 0 and no real_roots. Whenever that path cannot conclude ok (no bound, an iterate left of the inflection,
// P' <= 0, residual above the bound, H <= 1, supercritical) it returns solve_augmented_belanger(in),
// so the status and the root are those of the general solver.
BalanceSolution solve_augmented_belanger_largest(const BalanceInput& in) noexcept;

// Why the root was chosen (or why none was), one sentence for reports.
std::string explain_root_choice(const BalanceInput& in, const BalanceSolution& sol);

// Classic Belanger, H = (sqrt(1 + 8 Fr^2) - 1)/2 (R = 1, lambda = 0, k = 1).
double classic_belanger_height_ratio(double froude_classic);

}  // namespace granjump
