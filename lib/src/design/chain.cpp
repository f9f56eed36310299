#include "granjump/design/chain.h"

#include <bit>
#include <cmath>
#include <cstdint>

#include "granjump/core/flow.h"
#include "granjump/core/scaling_law.h"

namespace granjump {

const char* to_string(DamCriterion c) {
  switch (c) {
    case DamCriterion::jump_augmented: return "jump_augmented_belanger";
    case DamCriterion::jump_classic: return "jump_classic_belanger";
    case DamCriterion::energy_runup: return "energy_runup";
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

}  // namespace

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
  const ScalingTerms law = scaling_terms(c.beta, c.gamma, in.phi * d_over_h, out.froude, out.froude_minus_one);
  out.slip_velocity_m_s = law.slip_over_u * in.u_m_s;                      // (4.2)
  out.froude_basal = out.slip_velocity_m_s / (sqrt_g_cos * std::sqrt(in.d_m));  // (2.3)
  if (!(out.froude_minus_one > 0)) return out.status = ChainStatus::subcritical;

  out.length_over_h = law.length_over_h;                                   // (4.4)
  out.length_over_d = out.length_over_h / d_over_h;
  out.length_m = out.length_over_h * in.h_m;

  out.density_ratio = in.phi_down / in.phi;
  out.lambda = out.length_over_h * (trig.tan_z - in.mu_eff);
  const BalanceInput bal{out.froude_classic * out.froude_classic, out.density_ratio, out.lambda, in.k};
  out.balance = roots == BalanceRoots::all ? solve_augmented_belanger(bal) : solve_augmented_belanger_largest(bal);
  out.height_ratio_classic = classic_belanger_height_ratio(out.froude_classic);
  if (out.balance.status == BalanceStatus::no_root_above_one) return out.status = ChainStatus::no_balance_root;
  if (out.balance.status == BalanceStatus::no_subcritical_root) return out.status = ChainStatus::no_subcritical_root;

  out.height_ratio = out.balance.height_ratio;
  out.downstream_height_m = out.height_ratio * in.h_m;
  out.downstream_velocity_m_s = in.u_m_s / (out.density_ratio * out.height_ratio);  // mass balance
  out.downstream_froude_classic = out.downstream_velocity_m_s /
                                  (sqrt_g_cos * std::sqrt(out.downstream_height_m));
  out.downstream_froude = out.downstream_froude_classic / std::sqrt(in.phi_down);

  const double allowances = in.snow_depth_m + in.freeboard_m;
  out.criterion_height_m[0] = out.downstream_height_m + allowances;
  out.criterion_height_m[1] = out.height_ratio_classic * in.h_m + allowances;
  out.criterion_height_m[2] = in.u_m_s * in.u_m_s / (2.0 * gravity_m_s2 * in.runup_lambda) + allowances;
  out.governing = DamCriterion::jump_augmented;
  out.required_height_m = out.criterion_height_m[0];
  for (int i = 1; i < dam_criterion_count; ++i) {
    const auto crit = static_cast<DamCriterion>(i);
    if (governs(crit) && out.criterion_height_m[i] > out.required_height_m) {
      out.required_height_m = out.criterion_height_m[i];
      out.governing = crit;
    }
  }
  const double rho_down = in.phi_down * in.rho_p_kg_m3;
  const double h2 = out.downstream_height_m, u2 = out.downstream_velocity_m_s;
  out.load_pressure_n_m = 0.5 * in.k * rho_down * gravity_m_s2 * cos_z * h2 * h2;
  out.load_momentum_n_m = rho_down * h2 * u2 * u2;
  out.load_per_width_n_m = out.load_pressure_n_m + out.load_momentum_n_m;
  return out.status = ChainStatus::ok;
}

}  // namespace granjump
