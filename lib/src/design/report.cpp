// Text and JSON reports of a design result. Units in every line.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "granjump/design/dam.h"

namespace granjump {

namespace {

const char* criterion_label(DamCriterion c) {
  switch (c) {
    case DamCriterion::jump_augmented: return "jump, augmented Belanger (shock)";
    case DamCriterion::jump_classic: return "jump, classic Belanger (comparison)";
    case DamCriterion::energy_runup: return "energy run-up u^2/(2 g lambda)";
    case DamCriterion::incoming_flow:
      return "incoming flow depth h";
  }
  return "?";
}

std::string coefficient_line(const ScalingCoefficients& c) {
  return fmt::format("{} ({}, {}): alpha = {:.4g}, beta = {:.4g}, gamma = {:.4g} (ln-sd {:.3g})", c.name,
                     to_string(c.dim), c.provisional ? "PROVISIONAL" : "calibrated on granjump's DEM runs", c.alpha, c.beta, c.gamma,
                     c.gamma_log_sd);
}

}  // namespace

std::string DesignResult::brief_report() const {
  const ChainOutput& o = out;
  const std::string set = coefficients.provisional
                              ? "PROVISIONAL"
                              : fmt::format("{} (calibrated on granjump's DEM runs)", coefficients.name);
  std::string s =
      fmt::format("required dam height {:.3f} m (governed by {})\n", o.required_height_m, criterion_label(o.governing));
  if (has_jump())
    s += fmt::format(
        "jump length L = {:.3f} m (L/h = {:.3f}), height behind the jump h2 = {:.3f} m (h2/h = {:.4f})\n"
        "load on the dam {:.4g} kN/m; F = {:.4g}, coefficients {}\n",
        o.length_m, o.length_over_h, o.downstream_height_m, o.height_ratio, o.load_per_width_n_m / 1e3, o.froude, set);
  else
    s += fmt::format(
        "jump criterion absent: {}\n"
        "load on the dam {:.4g} kN/m (the incoming flow); F = {:.4g}, coefficients {}\n",
        jump_absent_reason, o.load_per_width_n_m / 1e3, o.froude, set);
  s += closure + "\n";
  for (const auto& w : warnings) s += fmt::format("warning: {}\n", w);
  return s;
}

std::string DesignResult::full_report() const {
  const ChainInput& x = input.chain;
  const ChainOutput& o = out;
  std::string s;
  s += fmt::format("granjump size: catching dam {} ({})\n\n",
                   has_jump() ? "fed by a standing granular jump" : "without a standing jump", to_string(input.dim));
  s += "Incoming flow\n";
  s += fmt::format("  thickness h            {:10.4g} m\n", x.h_m);
  s += fmt::format("  speed u                {:10.4g} m/s\n", x.u_m_s);
  s += fmt::format("  volume fraction phi    {:10.4g} -{}\n", x.phi, input.dim == Dimension::two_d ? " (areal)" : "");
  s += fmt::format("  slope zeta             {:10.4g} deg\n", input.slope_deg);
  s += fmt::format("  grain diameter d       {:10.4g} m (h/d = {:.4g})\n", x.d_m, x.h_m / x.d_m);
  s += fmt::format("  phi behind the jump    {:10.4g} -{}\n", x.phi_down,
                   input.phi_down_defaulted ? " (default: random close packing, sec. 2.2)" : "");
  if (chain.closure.active) {
    s += fmt::format("  mu_b                   {:10.4g} -\n", x.mu_eff);
  } else {
    s += fmt::format("  mu_eff over the jump   {:10.4g} -{}\n", x.mu_eff,
                     input.mu_eff_defaulted ? " (default: = mu_b, grains slide on a smooth base)" : "");
    s += fmt::format("  earth pressure k       {:10.4g} -\n", x.k);
  }
  s += fmt::format("  grain density rho_p    {:10.4g} kg/m^3\n", x.rho_p_kg_m3);
  s += fmt::format("  bulk density phi rho_p {:10.4g} kg/m^3{}\n\n", x.phi * x.rho_p_kg_m3,
                   input.density_relation.empty() ? "" : fmt::format(" ({})", input.density_relation));
  s += "Froude numbers\n";
  s += fmt::format("  F  = u/sqrt(g h phi cos zeta)  (2.2)  {:10.5g}\n", o.froude);
  s += fmt::format("  Fr = u/sqrt(g h cos zeta)      (2.1)  {:10.5g}\n", o.froude_classic);
  s += fmt::format("  Fs = u_s/sqrt(g d cos zeta)    (2.3)  {:10.5g}  (u_s = {:.4g} m/s from (4.2))\n\n",
                   o.froude_basal, o.slip_velocity_m_s);
  if (has_jump()) {
    s += "Jump\n";
    s += fmt::format("  length L                     (4.4)  {:10.4g} m  (L/h = {:.4g}, L/d = {:.4g})\n", o.length_m,
                     o.length_over_h, o.length_over_d);
    s += fmt::format("  height ratio h2/h, augmented        {:10.5g}   lambda = {:.4g}, R = {:.4g}\n", o.height_ratio,
                     o.lambda, o.density_ratio);
    if (chain.closure.active)
      s += fmt::format("  measured closure at F = {:.4g}: k_in {:.4g}, k_out {:.4g}, flux factors {:.4g} / {:.4g}, "
                       "hold-up {:.4g}, mu_eff {:.4g}\n",
                       std::fmin(std::fmax(o.froude, chain.closure.froude_lo), chain.closure.froude_hi),
                       o.closure.k_in, o.closure.k_out, o.closure.flux_in, o.closure.flux_out, o.closure.holdup,
                       o.mu_closure);
    s += fmt::format("  height ratio h2/h, classic          {:10.5g}\n", o.height_ratio_classic);
    s += fmt::format("  height behind the jump h2           {:10.4g} m\n", o.downstream_height_m);
    s += fmt::format("  speed behind the jump u2            {:10.4g} m/s\n", o.downstream_velocity_m_s);
    s += fmt::format("  downstream Fr2 / F2                 {:10.4g} / {:.4g}\n", o.downstream_froude_classic,
                     o.downstream_froude);
    s += fmt::format("  root: {}\n", root_choice);
    s += fmt::format("  residual {:.2g} (relative), condition number {:.3g}\n\n", o.balance.residual_relative,
                     o.balance.condition_number);
  } else {
    s += fmt::format(
        "Jump: none\n  {}\n  the jump criteria are absent; the dam is sized by the criteria that "
        "remain, the load by the incoming flow\n\n",
        jump_absent_reason);
  }
  s += fmt::format("Dam criteria (each + snow depth {:.3g} m + freeboard {:.3g} m)\n", x.snow_depth_m, x.freeboard_m);
  for (int i = 0; i < dam_criterion_count; ++i) {
    const auto c = static_cast<DamCriterion>(i);
    if (!o.criterion_available[i]) {
      s += fmt::format("  {:<38} {:>10}    (no standing jump)\n", criterion_label(c), "absent");
      continue;
    }
    s += fmt::format("  {:<38} {:10.4g} m{}\n", criterion_label(c), o.criterion_height_m[i],
                     c == o.governing ? "  <- governs" : governs(c) ? "" : "  (not in the governing set)");
  }
  s += fmt::format("  energy-loss factor lambda_runup = {:g}\n", x.runup_lambda);
  s += fmt::format("  required dam height                    {:10.4g} m\n", o.required_height_m);
  if (has_jump()) s += fmt::format("  space the jump needs upstream           {:10.4g} m\n", o.length_m);
  s += fmt::format(
      "  load per unit width                     {:10.4g} kN/m  (earth pressure {:.4g} + momentum {:.4g}{})\n\n",
      o.load_per_width_n_m / 1e3, o.load_pressure_n_m / 1e3, o.load_momentum_n_m / 1e3,
      has_jump() ? "" : "; of the incoming flow");
  s += fmt::format("Coefficients: {}\n  {}\n  from {}\n", coefficient_line(coefficients), coefficients.provenance,
                   coefficients.source_file);
  s += fmt::format("Closure of the balance (h2, the dam height): {}\n", closure_description(chain, coefficients));
  if (!warnings.empty()) s += "\nWarnings\n";
  for (const auto& w : warnings) s += fmt::format("  - {}\n", w);
  return s;
}

std::string DesignResult::to_json() const {
  using nlohmann::json;
  const ChainInput& x = input.chain;
  const ChainOutput& o = out;
  json j;
  j["input"] = {{"dim", to_string(input.dim)},  {"h_m", x.h_m},           {"u_m_s", x.u_m_s},
                {"phi", x.phi},                 {"slope_deg", input.slope_deg}, {"d_m", x.d_m},
                {"phi_down", x.phi_down},       {"mu_eff", x.mu_eff},     {"k", x.k},
                {"rho_p_kg_m3", x.rho_p_kg_m3}, {"snow_depth_m", x.snow_depth_m}, {"freeboard_m", x.freeboard_m},
                {"runup_lambda", x.runup_lambda}, {"rho_bulk_kg_m3", x.phi * x.rho_p_kg_m3}};
  if (input.mu_b) j["input"]["mu_b"] = *input.mu_b;
  if (input.mu) j["input"]["mu"] = *input.mu;
  j["froude"] = {{"F", o.froude}, {"F_minus_1", o.froude_minus_one}, {"Fr", o.froude_classic}, {"Fs", o.froude_basal}};
  j["slip_velocity_m_s"] = o.slip_velocity_m_s;
  json roots = json::array();
  for (int i = 0; i < o.balance.real_root_count; ++i) roots.push_back(o.balance.real_roots[i]);
  if (has_jump()) {
    j["jump"] = {{"length_m", o.length_m},
                 {"length_over_h", o.length_over_h},
                 {"length_over_d", o.length_over_d},
                 {"height_ratio", o.height_ratio},
                 {"height_ratio_belanger", o.height_ratio_classic},
                 {"downstream_height_m", o.downstream_height_m},
                 {"downstream_velocity_m_s", o.downstream_velocity_m_s},
                 {"downstream_froude", o.downstream_froude_classic},
                 {"downstream_froude_mass_holdup", o.downstream_froude},
                 {"lambda", o.lambda},
                 {"density_ratio", o.density_ratio},
                 {"closure_factors", {{"k_in", o.closure.k_in}, {"k_out", o.closure.k_out},
                                      {"flux_in", o.closure.flux_in}, {"flux_out", o.closure.flux_out},
                                      {"holdup", o.closure.holdup}, {"mu_eff", o.mu_closure}}},
                 {"balance_roots", roots},
                 {"balance_residual_relative", o.balance.residual_relative},
                 {"balance_condition_number", o.balance.condition_number},
                 {"root_choice", root_choice}};
    j["jump_absent_reason"] = nullptr;
  } else {
    j["jump"] = nullptr;
    j["jump_absent_reason"] = jump_absent_reason;
  }
  json criteria = json::object();
  for (int i = 0; i < dam_criterion_count; ++i) {
    const auto c = static_cast<DamCriterion>(i);
    criteria[to_string(c)] = {{"height_m", o.criterion_available[i] ? json(o.criterion_height_m[i]) : json(nullptr)},
                              {"available", o.criterion_available[i]},
                              {"in_governing_set", governs(c)}};
  }
  j["dam"] = {{"required_height_m", o.required_height_m},
              {"governing_criterion", to_string(o.governing)},
              {"criteria", criteria},
              {"load_per_width_n_m", o.load_per_width_n_m},
              {"load_earth_pressure_n_m", o.load_pressure_n_m},
              {"load_momentum_flux_n_m", o.load_momentum_n_m},
              {"load_state", has_jump() ? "behind the jump" : "incoming flow (no jump)"},
              {"upstream_space_m", has_jump() ? json(o.length_m) : json(nullptr)}};
  j["coefficients"] = {{"name", coefficients.name},       {"dim", to_string(coefficients.dim)},
                       {"status", coefficients.provisional ? "provisional" : "calibrated"},
                       {"alpha", coefficients.alpha},      {"beta", coefficients.beta},
                       {"gamma", coefficients.gamma},      {"gamma_log_sd", coefficients.gamma_log_sd},
                       {"provenance", coefficients.provenance}, {"file", coefficients.source_file}};
  j["closure"] = {{"name", chain.closure.active && coefficients.closure_record ? coefficients.closure_record->name
                                                                                : std::string("paper")},
                  {"measured", chain.closure.active},
                  {"summary", closure}};
  if (chain.closure.active && coefficients.closure_record) {
    const ClosureRecord& c = *coefficients.closure_record;
    j["closure"]["h2_error"] = {{"method", c.h2_error_method}, {"cases", c.h2_cases},       {"refused", c.h2_refused},
                                {"median_abs", c.h2_median_abs}, {"p90_abs", c.h2_p90_abs}, {"max_abs", c.h2_max_abs},
                                {"median_signed", c.h2_median_signed}};
    j["closure"]["froude_range"] = {chain.closure.froude_lo, chain.closure.froude_hi};
  }
  j["warnings"] = warnings;
  return j.dump(2) + "\n";
}

}  // namespace granjump
