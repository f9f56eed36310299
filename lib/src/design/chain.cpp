#include "granjump/design/chain.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <utility>

#include "granjump/core/flow.h"
#include "granjump/core/scaling_law.h"

namespace granjump {

const char* to_string(DamCriterion c) {
  switch (c) {
    case DamCriterion::jump_augmented: return "jump_augmented_belanger";
    case DamCriterion::jump_classic: return "jump_classic_belanger";
    case DamCriterion::energy_runup: return "energy_runup";
    case DamCriterion::incoming_flow:
      return "incoming_flow_depth";
  }
  return "?";
}

const char* jump_absent_reason(ChainStatus s) {
  switch (s) {
    case ChainStatus::ok:
      return "";
    case ChainStatus::subcritical:
      return "the incoming flow is subcritical, F <= 1 (F = u/sqrt(g h phi cos zeta), eq. 2.2): no standing jump forms";
    case ChainStatus::no_balance_root:
      return "the augmented Belanger balance has no root H = h2/h > 1: friction over the jump (lambda < 0) takes "
             "more momentum than a jump can hold, so no standing jump balances";
    case ChainStatus::no_subcritical_root:
      return "every root H > 1 of the augmented Belanger balance leaves a supercritical downstream flow "
             "(Fr2^2 >= k), so no standing jump balances";
    case ChainStatus::not_representable:
      return "an intermediate value is not representable in double precision";
  }
  return "?";
}

namespace {

// cos and tan of the last slope seen by this thread: a sweep with a fixed slope calls the chain
// millions of times with the same angle. Exact (the same libm values), so results do not change.
struct SlopeTrig {
  bool set = false;
  std::uint64_t slope_bits = 0;
  double cos_z = 0, tan_z = 0;
};

inline const SlopeTrig& slope_trig(double slope_rad) noexcept {
  thread_local SlopeTrig t;
  const auto bits = std::bit_cast<std::uint64_t>(slope_rad);
  if (!t.set || bits != t.slope_bits) t = {true, bits, std::cos(slope_rad), std::tan(slope_rad)};
  return t;
}

// The cubic of the balance evaluated up to its largest root stays far from overflow: every root is
// below the Fujiwara bound U = 2 max(|a2/a3|, |a1/a3|^(1/2), |a0/(2 a3)|^(1/3)), and the solvers
// evaluate sum |a_i| H^i <= 4 max|a_i| max(1, U)^3 (jump_balance.cpp). Checked on U^3, no cube root.
inline bool balance_representable(const BalanceInput& bal) noexcept {
  const auto a = belanger_cubic_coefficients(bal);
  const double r2 = std::fabs(a[2] / a[3]), r1 = std::fabs(a[1] / a[3]), r0 = std::fabs(a[0] / a[3]);
  const double u3 = 8.0 * std::fmax(std::fmax(r2 * r2 * r2, r1 * std::sqrt(r1)), 0.5 * r0);
  const double amax =
      std::fmax(std::fmax(std::fabs(a[0]), std::fabs(a[1])), std::fmax(std::fabs(a[2]), std::fabs(a[3])));
  return 4.0 * amax * std::fmax(1.0, u3) <= representable_limit;  // false for inf and NaN too
}

// The first reported quantity that is not a finite double below representable_limit, or nullptr.
const char* first_unrepresentable(const ChainOutput& o) noexcept {
  const std::pair<const char*, double> q[] = {{"F", o.froude},
                                              {"F - 1", o.froude_minus_one},
                                              {"Fr", o.froude_classic},
                                              {"u_s [m/s]", o.slip_velocity_m_s},
                                              {"F_s", o.froude_basal},
                                              {"L/h", o.length_over_h},
                                              {"L/d", o.length_over_d},
                                              {"L [m]", o.length_m},
                                              {"lambda", o.lambda},
                                              {"R = phi2/phi", o.density_ratio},
                                              {"h2/h", o.height_ratio},
                                              {"classic h2/h", o.height_ratio_classic},
                                              {"h2 [m]", o.downstream_height_m},
                                              {"u2 [m/s]", o.downstream_velocity_m_s},
                                              {"Fr2", o.downstream_froude_classic},
                                              {"F2", o.downstream_froude},
                                              {"jump criterion height [m]", o.criterion_height_m[0]},
                                              {"classic criterion height [m]", o.criterion_height_m[1]},
                                              {"run-up height [m]", o.criterion_height_m[2]},
                                              {"incoming-flow criterion height [m]", o.criterion_height_m[3]},
                                              {"required dam height [m]", o.required_height_m},
                                              {"earth-pressure load [N/m]", o.load_pressure_n_m},
                                              {"momentum load [N/m]", o.load_momentum_n_m},
                                              {"load per width [N/m]", o.load_per_width_n_m},
                                              {"balance condition number", o.balance.condition_number}};
  for (const auto& [name, v] : q)
    if (!(std::fabs(v) <= representable_limit)) return name;
  return nullptr;
}

// The dam criteria, the governing one and the load, for a jump (status ok) or without one (the fields
// of the state behind the jump zeroed, the incoming flow reaching the dam); then the representability
// check of every output.
ChainStatus finish(const ChainInput& in, double cos_z, ChainStatus status, ChainOutput& out) noexcept {
  const bool jump = status == ChainStatus::ok;
  if (!jump) {  // F > 1 without a root keeps the law's L/h, L and lambda (what the balance was given)
    out.height_ratio = out.downstream_height_m = out.downstream_velocity_m_s = 0;
    out.downstream_froude_classic = out.downstream_froude = 0;
    out.balance.height_ratio = out.balance.condition_number = out.balance.residual_relative = 0;
    if (status == ChainStatus::subcritical) {
      out.length_over_h = out.length_over_d = out.length_m = out.lambda = out.height_ratio_classic = 0;
      out.closure = ClosureFactors{};
      out.mu_closure = 0;
      out.density_ratio = in.phi_down / in.phi;
      out.balance = BalanceSolution{};
    }
  }
  const double allowances = in.snow_depth_m + in.freeboard_m;
  out.criterion_height_m[0] = jump ? out.downstream_height_m + allowances : 0;
  out.criterion_height_m[1] = jump ? out.height_ratio_classic * in.h_m + allowances : 0;
  out.criterion_height_m[2] = in.u_m_s * in.u_m_s / (2.0 * gravity_m_s2 * in.runup_lambda) + allowances;
  out.criterion_height_m[3] = in.h_m + allowances;  // the dam holds at least the flow that reaches it
  out.governing = DamCriterion::energy_runup;
  out.required_height_m = -1;
  for (int i = 0; i < dam_criterion_count; ++i) {
    const auto crit = static_cast<DamCriterion>(i);
    out.criterion_available[i] = jump || !needs_jump(crit);
    if (out.criterion_available[i] && governs(crit) && out.criterion_height_m[i] > out.required_height_m) {
      out.required_height_m = out.criterion_height_m[i];
      out.governing = crit;
    }
  }
  // The state at the dam: behind the jump, or the incoming flow itself.
  const double phi_dam = jump ? in.phi_down : in.phi;
  const double h_dam = jump ? out.downstream_height_m : in.h_m, u_dam = jump ? out.downstream_velocity_m_s : in.u_m_s;
  const double rho = phi_dam * in.rho_p_kg_m3;
  out.load_pressure_n_m = 0.5 * in.k * rho * gravity_m_s2 * cos_z * h_dam * h_dam;
  out.load_momentum_n_m = rho * h_dam * u_dam * u_dam;
  out.load_per_width_n_m = out.load_pressure_n_m + out.load_momentum_n_m;
  // One sum for the common case; the names only when it is not finite.
  const double sum = out.froude + out.froude_classic + out.slip_velocity_m_s + out.froude_basal + out.length_m +
                     out.length_over_d + out.lambda + out.downstream_height_m + out.downstream_velocity_m_s +
                     out.criterion_height_m[1] + out.criterion_height_m[2] + out.criterion_height_m[3] +
                     out.load_per_width_n_m + out.balance.condition_number;
  if (!(std::fabs(sum) <= representable_limit) || !(std::fabs(out.lambda) <= representable_limit)) {
    out.unrepresentable = first_unrepresentable(out);
    if (out.unrepresentable) return out.status = ChainStatus::not_representable;
  }
  return out.status = status;
}

}  // namespace

BalanceInput balance_input(const ChainInput& in, const ChainOutput& out) noexcept {
  const double fr = out.near_critical ? near_critical_froude * std::sqrt(in.phi) : out.froude_classic;
  return {fr * fr, out.density_ratio, out.lambda, in.k, out.closure.k_in, out.closure.k_out, out.closure.flux_in,
          out.closure.flux_out};
}

bool inside_domain(const CoefficientDomain& d, const ChainInput& in, const ChainOutput& out, double mu_b) noexcept {
  return d.froude.contains(out.froude) && d.h_over_d.contains(in.h_m / in.d_m) && d.phi.contains(in.phi) &&
         d.zeta_deg.contains(in.slope_rad * (180.0 / pi)) && d.mu_b.contains(mu_b) &&
         (!out.jump_formed() || d.length_over_h.contains(out.length_over_h));
}

ChainStatus evaluate_chain(const ChainInput& in, const ChainCoefficients& c, ChainOutput& out,
                           BalanceRoots roots) noexcept {
  const SlopeTrig& trig = slope_trig(in.slope_rad);
  const double cos_z = trig.cos_z;
  const double g_cos = gravity_m_s2 * cos_z;
  // Wave speeds as products of square roots: g h phi underflows for denormal h and overflows for
  // h ~ 1e307 m, while sqrt(g cos) sqrt(h) sqrt(phi) does neither (tests/stress).
  const double sqrt_g_cos = std::sqrt(g_cos);
  const double sqrt_g_cos_h = sqrt_g_cos * std::sqrt(in.h_m);             // sqrt(g h cos zeta)
  const double wave_speed = sqrt_g_cos_h * std::sqrt(in.phi);              // sqrt(g h phi cos zeta)
  out.froude = in.u_m_s / wave_speed;                                      // (2.2)
  out.froude_minus_one = out.froude < 1.5 ? froude_mass_holdup_minus_one(in.u_m_s, in.h_m, in.phi, in.slope_rad)
                                          : (in.u_m_s - wave_speed) / wave_speed;  // exact enough away from 1
  out.froude_classic = in.u_m_s / sqrt_g_cos_h;                           // (2.1)
  const double d_over_h = in.d_m / in.h_m;
  // Near-critical band: (4.4) at F_c = near_critical_froude instead of its 1/(F - 1) divergence.
  out.near_critical = out.froude_minus_one > 0 && out.froude < near_critical_froude;
  out.near_critical_height_ratio = 0;
  const double law_F = out.near_critical ? near_critical_froude : out.froude;
  const double law_F_minus_one = out.near_critical ? near_critical_froude - 1.0 : out.froude_minus_one;
  const ScalingTerms law = scaling_terms(c.beta, c.gamma, in.phi * d_over_h, law_F, law_F_minus_one);
  out.slip_velocity_m_s = law.slip_over_u * in.u_m_s;                      // (4.2)
  out.froude_basal = out.slip_velocity_m_s / (sqrt_g_cos * std::sqrt(in.d_m));  // (2.3)
  out.unrepresentable = nullptr;
  if (!(out.froude_minus_one > 0)) return finish(in, cos_z, ChainStatus::subcritical, out);

  out.length_over_h = law.length_over_h;                                   // (4.4)
  out.length_over_d = out.length_over_h / d_over_h;
  out.length_m = out.length_over_h * in.h_m;

  out.density_ratio = in.phi_down / in.phi;
  // The closure: the paper's (factors 1, mu_eff as given) or a measured one at the balance's F.
  out.closure = c.closure.at(law_F);
  out.mu_closure = c.closure.mu_eff(in.mu_eff, trig.tan_z);
  out.lambda = out.closure.holdup * out.length_over_h * (trig.tan_z - out.mu_closure);
  // Near-critical: the balance at F_c (Fr_c = F_c sqrt(phi), eq. 2.1-2.2), then H interpolated below.
  const BalanceInput bal = balance_input(in, out);
  if (!balance_representable(bal)) {
    out.unrepresentable = std::isfinite(bal.froude_sq) ? "the balance cubic (Fr^2, lambda = (L/h)(tan zeta - mu_eff))"
                                                       : "Fr^2 = u^2/(g h cos zeta)";
    return out.status = ChainStatus::not_representable;
  }
  out.balance = roots == BalanceRoots::all ? solve_augmented_belanger(bal) : solve_augmented_belanger_largest(bal);
  out.height_ratio_classic = classic_belanger_height_ratio(out.froude_classic);
  if (out.balance.status == BalanceStatus::no_root_above_one)
    return finish(in, cos_z, ChainStatus::no_balance_root, out);
  if (out.balance.status == BalanceStatus::no_subcritical_root)
    return finish(in, cos_z, ChainStatus::no_subcritical_root, out);

  out.height_ratio = out.balance.height_ratio;
  if (out.near_critical) {  // H = 1 + (H_c - 1)(F - 1)/(F_c - 1): 1 at F = 1, H_c at F_c
    out.near_critical_height_ratio = out.balance.height_ratio;
    out.height_ratio = 1.0 + (out.balance.height_ratio - 1.0) * (out.froude_minus_one / (near_critical_froude - 1.0));
  }
  out.downstream_height_m = out.height_ratio * in.h_m;
  out.downstream_velocity_m_s = in.u_m_s / (out.density_ratio * out.height_ratio);  // mass balance
  out.downstream_froude_classic = out.downstream_velocity_m_s /
                                  (sqrt_g_cos * std::sqrt(out.downstream_height_m));
  out.downstream_froude = out.downstream_froude_classic / std::sqrt(in.phi_down);
  return finish(in, cos_z, ChainStatus::ok, out);
}

}  // namespace granjump
