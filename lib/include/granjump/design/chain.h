// The full design chain on numbers only (no strings, no allocation, no exceptions), so that
// `size` and the sweep's hot loop share one implementation:
// Froude numbers (2.1)-(2.3) -> slip velocity (4.2) -> L/h (4.4) -> augmented Belanger ->
// downstream state -> dam criteria and load. SI units.
// No standing jump (F <= 1, or no physical root of the balance) is a result, not a failure: the jump
// criteria are then absent and the dam is sized by the criteria that remain (run-up, incoming flow
// depth, each with the snow/deposit depth and the freeboard), the load by the incoming flow.
#pragma once

#include "granjump/core/coefficients.h"
#include "granjump/core/constants.h"
#include "granjump/core/jump_balance.h"

namespace granjump {

struct ChainInput {
  double h_m = 0;            // incoming thickness h at the jump start
  double u_m_s = 0;          // depth-averaged speed u
  double phi = 0;            // depth-averaged volume fraction (areal in 2-D)
  double slope_rad = 0;      // zeta
  double d_m = 0;            // grain diameter
  double phi_down = 0;       // volume fraction behind the jump (phi2)
  double mu_eff = 0;         // basal friction over the jump
  double k = 1;              // earth-pressure coefficient
  double rho_p_kg_m3 = 2500; // grain density
  double snow_depth_m = 0;   // snow cover / deposit depth at the dam
  double freeboard_m = 0;
  double runup_lambda = 1;   // lambda of the run-up u^2/(2 g lambda), >= 1 (Johannesson et al. 2009, EUR 23339)
};

// Valid range of each chain input, defined once: `size` (resolve_design_input in design/dam.cpp) turns
// a violation into an InputError naming the key, the sweep (uncertainty/chain_model.cpp) into a
// per-sample cause. SI units; the slope in degrees as the case file gives it, or in radians.
namespace chain_input_range {
inline constexpr bool h(double v) { return v > 0; }                 // m
inline constexpr bool u(double v) { return v > 0; }                 // m/s, down the slope
inline constexpr bool phi(double v) { return v > 0 && v < 1; }
inline constexpr bool slope_deg(double v) { return v > 0 && v < 90; }
inline constexpr bool slope_rad(double v) { return v > 0 && v < 0.5 * pi; }
inline constexpr bool d(double v, double h_m) { return v > 0 && v < h_m; }  // m: at least one grain thick
inline constexpr bool phi_down(double v, double phi) { return v >= phi && v < 1; }  // the jump compacts
inline constexpr bool friction(double v) { return v >= 0; }          // mu_b, mu_eff
inline constexpr bool k(double v) { return v > 0; }
inline constexpr bool rho_p(double v) { return v > 0; }             // kg/m^3
inline constexpr bool allowance(double v) { return v >= 0; }        // snow_depth, freeboard [m]
inline constexpr bool runup_lambda(double v) { return v >= 1; }     // 1 = no energy loss
}  // namespace chain_input_range

// Largest magnitude of an intermediate value the chain accepts: beyond it products such as rho h u^2
// or the balance cubic at its root overflow double precision (about 1.8e308). Inputs that reach it are
// input errors (size: exit 2 naming the inputs), never "no jump".
inline constexpr double representable_limit = 1e300;

// The near-critical band 1 < F < near_critical_froude (manuals/theory.md, "Near F = 1"): the smallest F
// at which granjump's DEM holds a standing jump (2d-z20-mb036-mu072-H15, F = 1.3928, in
// data/validation/results/calibration/results.csv; the two slower 2-D cases, ζ 12° and 15°, never reached
// a steady jump). There the measured L/h (3.9-6.6 for F 1.39-1.65) shows no sign of the 1/(F - 1)
// divergence of (4.4), and the measured h*/h - 1 stays 1.0-1.35 times F - 1 (h*/h -> 1 as F -> 1). So
// below it the chain holds F/(F - 1) of (4.4) at its value at near_critical_froude and takes
// H = 1 + (H_c - 1)(F - 1)/(near_critical_froude - 1), H_c the balance's root at near_critical_froude
// (same h, phi, slope, friction): bounded, continuous at both ends, no jump (H = 1) at F = 1.
inline constexpr double near_critical_froude = 1.3928;

struct ChainCoefficients {
  double alpha = 0, beta = 0, gamma = 0;
  MeasuredClosure closure{};  // inactive: the paper's closure (k, mu_eff as the input gives them)
};

// ok: a standing jump forms. subcritical, no_balance_root, no_subcritical_root: no jump, but the dam
// is sized (required_height_m, load) by the criteria without a jump. not_representable: an
// intermediate value overflowed double precision (out.unrepresentable names it); nothing is valid.
enum class ChainStatus { ok, subcritical, no_balance_root, no_subcritical_root, not_representable };
// Whether the status carries a design answer (required height and load).
inline constexpr bool has_design_value(ChainStatus s) { return s != ChainStatus::not_representable; }
// Why the jump criterion is absent, one sentence ("" for ok).
const char* jump_absent_reason(ChainStatus s);

enum class DamCriterion { jump_augmented = 0, jump_classic = 1, energy_runup = 2, incoming_flow = 3 };
inline constexpr int dam_criterion_count = 4;
const char* to_string(DamCriterion c);
// Whether the criterion enters the governing maximum (the classic one is for comparison only).
inline constexpr bool governs(DamCriterion c) { return c != DamCriterion::jump_classic; }
// Whether the criterion needs a standing jump (absent when none forms).
inline constexpr bool needs_jump(DamCriterion c) {
  return c == DamCriterion::jump_augmented || c == DamCriterion::jump_classic;
}

struct ChainOutput {
  ChainStatus status = ChainStatus::subcritical;
  double froude = 0, froude_minus_one = 0;    // F (2.2), F - 1
  double froude_classic = 0;                  // Fr (2.1)
  double slip_velocity_m_s = 0;               // u_s (4.2)
  double froude_basal = 0;                    // F_s (2.3) of the predicted u_s
  // 1 < F < near_critical_froude: L/h held, H interpolated (see near_critical_froude);
  // near_critical_height_ratio = H_c, the balance's root at near_critical_froude.
  bool near_critical = false;
  double near_critical_height_ratio = 0;
  double length_over_h = 0, length_over_d = 0, length_m = 0;  // (4.4), (4.3), L
  double lambda = 0;                          // c (L/h)(tan zeta - mu_eff)
  ClosureFactors closure;                     // the closure's factors at this F (1 each for the paper's)
  double mu_closure = 0;                      // the friction of the balance's weight term
  double density_ratio = 1;                   // R = phi2/phi
  BalanceSolution balance;                    // augmented Belanger root
  double height_ratio = 0, height_ratio_classic = 0;  // H, H_Belanger
  double downstream_height_m = 0, downstream_velocity_m_s = 0;
  double downstream_froude_classic = 0;       // Fr2 = u2/sqrt(g h2 cos zeta)
  double downstream_froude = 0;               // F2 = u2/sqrt(g h2 phi2 cos zeta)
  // Dam height per criterion [m]; criterion_available[i] false: absent (a jump criterion without a
  // jump), its height 0.
  double criterion_height_m[dam_criterion_count] = {0, 0, 0, 0};
  bool criterion_available[dam_criterion_count] = {false, false, false, false};
  DamCriterion governing = DamCriterion::jump_augmented;
  double required_height_m = 0;
  // On the state that reaches the dam: behind the jump (h2, u2, phi2), or the incoming flow without one.
  double load_pressure_n_m = 0;  // (k/2) rho g cos(zeta) h^2
  double load_momentum_n_m = 0;  // rho h u^2
  double load_per_width_n_m = 0;
  // not_representable: the first intermediate that is not a finite double ("Fr^2", "L [m]", ...).
  const char* unrepresentable = nullptr;
  bool jump_formed() const { return status == ChainStatus::ok; }
};

// Which roots of the balance cubic the chain reports: `all` (GSL's closed form, every real root in
// out.balance.real_roots, for `size`'s report) or `physical` (the chosen root only, by
// solve_augmented_belanger_largest: the same status and H, no root list; the sweep's hot loop).
enum class BalanceRoots { all, physical };

// Whether a case lies inside a coefficient set's calibrated domain: F, h/d, phi, zeta, mu_b (the
// jump's mu_eff stands for it when mu_b is not given) and, with a jump, L/h. Ranges not recorded pass.
bool inside_domain(const CoefficientDomain& domain, const ChainInput& in, const ChainOutput& out, double mu_b) noexcept;

// The balance the chain solves for `out` (its froude, near_critical, density_ratio, lambda and closure set):
// Fr² at the balance's F (F_c √φ in the near-critical band, eq. 2.1-2.2), R, λ, the input's k and the closure's
// factors. For reports that show or explain that balance.
BalanceInput balance_input(const ChainInput& in, const ChainOutput& out) noexcept;

// Evaluates the chain; inputs are assumed validated: by resolve_design_input (design/dam.h) for `size`, by the
// per-sample check of lib/src/uncertainty/chain_model.cpp for the sweep.
ChainStatus evaluate_chain(const ChainInput& in, const ChainCoefficients& c, ChainOutput& out,
                           BalanceRoots roots = BalanceRoots::all) noexcept;

}  // namespace granjump
