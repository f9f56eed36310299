// h2 per closure against the DEM's h* (closure_check.h). The cubic is core/jump_balance's, the design chain
// design/chain's: nothing here solves a balance.
#include "granjump/validation/closure_check.h"

#include <fmt/format.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>

#include "granjump/core/flow.h"
#include "granjump/core/jump_balance.h"
#include "granjump/design/chain.h"

namespace granjump {

namespace {

bool finite(double x) { return std::isfinite(x); }

H2Prediction refused(std::string why) {
  H2Prediction p;
  p.status = H2Status::refused;
  p.reason = std::move(why);
  return p;
}

H2Prediction not_computable(std::string why) {
  H2Prediction p;
  p.status = H2Status::not_computable;
  p.reason = std::move(why);
  return p;
}

// H = h2/h1 from the augmented Belanger cubic; refused with the solver's reason when no root is physical.
H2Prediction from_balance(const CaseResult& r, const BalanceInput& in) {
  const BalanceSolution sol = solve_augmented_belanger(in);
  if (sol.status != BalanceStatus::ok) return refused(explain_root_choice(in, sol));
  H2Prediction p;
  p.status = H2Status::predicted;
  p.h2_m = sol.height_ratio * r.h_m;
  return p;
}

H2Prediction predict_unscored(const CaseResult& r, Closure c, const ScalingCoefficients& coef) {
  if (!(finite(r.h_m) && finite(r.u_m_s) && finite(r.phi) && finite(r.zeta_deg)))
    return not_computable("incoming state (h, u, phi, zeta) not measured");
  const double slope = degrees_to_radians(r.zeta_deg);
  const double fr = r.froude_classic();  // (2.1)
  const double R = r.phi_star / r.phi;   // phi2 / phi1
  switch (c) {
    case Closure::classic: {
      if (!(fr > 1)) return refused(fmt::format("Fr = {:.4g} <= 1: classic Belanger has no jump", fr));
      H2Prediction p;
      p.status = H2Status::predicted;
      p.h2_m = classic_belanger_height_ratio(fr) * r.h_m;
      return p;
    }
    case Closure::lambda_zero_measured_R:
      if (!finite(r.phi_star)) return not_computable("phi* not measured");
      return from_balance(r, BalanceInput{fr * fr, R, 0.0, 1.0});
    case Closure::augmented_measured_L: {
      if (!finite(r.phi_star)) return not_computable("phi* not measured");
      if (!finite(r.mu_b)) return not_computable("mu_b not given");
      const double lambda = r.length_over_h() * (std::tan(slope) - r.mu_b);  // (L/h)(tan zeta - mu_eff), mu_eff = mu_b
      return from_balance(r, BalanceInput{fr * fr, R, lambda, 1.0});
    }
    case Closure::measured: {
      if (!coef.closure.active)
        return not_computable(fmt::format("coefficient set '{}' has no measured closure", coef.name));
      if (!finite(r.phi_star)) return not_computable("phi* not measured");
      if (!finite(r.mu_b)) return not_computable("mu_b not given");
      const ClosureFactors f = coef.closure.at(r.froude());
      const double mu = coef.closure.mu_eff(r.mu_b, std::tan(slope));
      const double lambda = f.holdup * r.length_over_h() * (std::tan(slope) - mu);  // c (L/h)(tan zeta - mu_eff)
      return from_balance(r, BalanceInput{fr * fr, R, lambda, 1.0, f.k_in, f.k_out, f.flux_in, f.flux_out});
    }
    case Closure::size: {
      if (!finite(r.phi_star)) return not_computable("phi* not measured");
      if (!finite(r.mu_b)) return not_computable("mu_b not given");
      if (!finite(r.d_m)) return not_computable("d not measured");
      ChainInput in;
      in.h_m = r.h_m, in.u_m_s = r.u_m_s, in.phi = r.phi, in.slope_rad = slope, in.d_m = r.d_m;
      in.phi_down = r.phi_star, in.mu_eff = r.mu_b, in.k = 1.0;
      ChainOutput out;
      const ChainStatus st = evaluate_chain(in, ChainCoefficients{coef.alpha, coef.beta, coef.gamma, coef.closure}, out);
      switch (st) {
        case ChainStatus::not_representable:
          return not_computable(fmt::format("the chain's {} is not representable", out.unrepresentable));
        case ChainStatus::ok: {
          H2Prediction p;
          p.status = H2Status::predicted;
          p.h2_m = out.downstream_height_m;
          return p;
        }
        case ChainStatus::subcritical:
          return refused(fmt::format("F = {:.4g} <= 1 (2.2): no standing jump", out.froude));
        case ChainStatus::no_balance_root:
        case ChainStatus::no_subcritical_root:
          return refused(fmt::format("L/h = {:.4g} from (4.4): {}", out.length_over_h,
                                     explain_root_choice(balance_input(in, out), out.balance)));
      }
      break;
    }
  }
  return not_computable("unknown closure");
}

std::string percent(double x, bool sign) {
  if (!finite(x)) return "-";
  return sign ? fmt::format("{:+.1f} %", 100 * x) : fmt::format("{:.1f} %", 100 * x);
}

}  // namespace

const char* to_string(Closure c) {
  switch (c) {
    case Closure::augmented_measured_L:
      return "augmented";
    case Closure::classic:
      return "classic";
    case Closure::lambda_zero_measured_R:
      return "lambda0";
    case Closure::size:
      return "size";
    case Closure::measured:
      return "measured";
  }
  return "?";
}

const char* describe(Closure c) {
  switch (c) {
    case Closure::augmented_measured_L:
      return "the paper's augmented Belanger closure (mu_eff = mu_b, k = 1, trapezoid hold-up; closure = paper), "
             "measured L and phi*/phi";
    case Closure::classic:
      return "classic Belanger (R = 1, lambda = 0)";
    case Closure::lambda_zero_measured_R:
      return "lambda = 0 with the measured R = phi*/phi";
    case Closure::size:
      return "granjump size: L/h from (4.4) with the coefficient set and its default closure, phi2 = phi*";
    case Closure::measured:
      return "the coefficient set's measured closure (budget-calibrated k, flux factors, hold-up, mu_eff), measured L "
             "and phi*/phi";
  }
  return "?";
}

const char* to_string(H2Status s) {
  switch (s) {
    case H2Status::predicted:
      return "predicted";
    case H2Status::refused:
      return "refused";
    case H2Status::not_computable:
      return "not_computable";
  }
  return "?";
}

H2Prediction predict_h2_with_closure(const CaseResult& r, const MeasuredClosure& closure) {
  ScalingCoefficients set;
  set.name = "calibration";
  set.closure = closure;
  return predict_h2(r, Closure::measured, set);
}

H2Prediction predict_h2(const CaseResult& r, Closure c, const ScalingCoefficients& coefficients) {
  H2Prediction p = predict_unscored(r, c, coefficients);
  if (p.status == H2Status::predicted && finite(r.h_star_m)) p.error = (p.h2_m - r.h_star_m) / r.h_star_m;
  return p;
}

std::vector<CaseH2> check_h2(const std::vector<CaseResult>& rows, const ScalingCoefficients& coefficients_2d,
                             const ScalingCoefficients& coefficients_3d) {
  std::vector<CaseH2> out;
  for (const auto& r : rows) {
    CaseH2 c;
    c.case_name = r.case_name, c.dim = r.dim, c.measured_m = r.h_star_m;
    const auto& coef = r.dim == Dimension::two_d ? coefficients_2d : coefficients_3d;
    for (const Closure k : all_closures) c.closure[static_cast<int>(k)] = predict_h2(r, k, coef);
    out.push_back(std::move(c));
  }
  return out;
}

H2Summary summarize_h2_errors(const std::vector<double>& errors, std::size_t refused) {
  H2Summary s;
  s.refused = refused;
  std::vector<double> e, a;
  for (double x : errors)
    if (finite(x)) e.push_back(x), a.push_back(std::fabs(x));
  s.cases = e.size() + refused;
  if (e.empty()) return s;
  std::sort(e.begin(), e.end());
  std::sort(a.begin(), a.end());
  s.median_signed = gsl_stats_median_from_sorted_data(e.data(), 1, e.size());
  s.median_abs = gsl_stats_median_from_sorted_data(a.data(), 1, a.size());
  s.p90_abs = gsl_stats_quantile_from_sorted_data(a.data(), 1, a.size(), 0.9);
  s.max_abs = a.back();
  return s;
}

std::vector<H2SummaryRow> summarize_h2(const std::vector<CaseH2>& cases) {
  std::vector<H2SummaryRow> rows;
  for (const Closure k : all_closures) {
    for (const char* scope : {"all", "2d", "3d"}) {
      std::vector<double> errors;
      std::size_t refused = 0, in_scope = 0;
      for (const auto& c : cases) {
        if (std::string(scope) != "all" && to_string(c.dim) != std::string(scope)) continue;
        if (!finite(c.measured_m)) continue;
        ++in_scope;
        const H2Prediction& p = c.closure[static_cast<int>(k)];
        if (p.status == H2Status::refused)
          ++refused;
        else if (p.status == H2Status::predicted)
          errors.push_back(p.error);
      }
      if (in_scope == 0) continue;
      rows.push_back({k, scope, summarize_h2_errors(errors, refused)});
    }
  }
  return rows;
}

std::string h2_summary_table(const std::vector<H2SummaryRow>& rows) {
  std::string s = fmt::format("{:<10} {:>5} {:>6} {:>10} {:>9} {:>14} {:>8}\n", "closure", "dim", "cases", "median|e|",
                              "p90|e|", "signed median", "refused");
  for (const auto& r : rows)
    s += fmt::format("{:<10} {:>5} {:>6} {:>10} {:>9} {:>14} {:>8}\n", to_string(r.closure), r.scope, r.summary.cases,
                     percent(r.summary.median_abs, false), percent(r.summary.p90_abs, false),
                     percent(r.summary.median_signed, true), r.summary.refused);
  s += "(e = (h2_P - h2_M)/h2_M against h* measured at the jump end x_start + L; refused: the closure has no root)\n";
  for (const Closure k : all_closures) s += fmt::format("  {:<10} {}\n", to_string(k), describe(k));
  return s;
}

std::string h2_case_table(const std::vector<CaseH2>& cases) {
  std::string s = fmt::format("{:<26} {:>3} {:>8}", "case", "dim", "h2_M [m]");
  for (const Closure k : all_closures) s += fmt::format(" {:>17}", fmt::format("{} [m] e", to_string(k)));
  s += "\n";
  for (const auto& c : cases) {
    s += fmt::format("{:<26} {:>3} {:>8}", c.case_name, to_string(c.dim),
                     finite(c.measured_m) ? fmt::format("{:.3f}", c.measured_m) : std::string("-"));
    for (const Closure k : all_closures) {
      const H2Prediction& p = c.closure[static_cast<int>(k)];
      std::string cell = p.status == H2Status::refused     ? std::string("refused")
                         : p.status == H2Status::predicted ? fmt::format("{:.3f} {:>7}", p.h2_m, percent(p.error, true))
                                                           : std::string("-");
      s += fmt::format(" {:>17}", cell);
    }
    s += "\n";
  }
  return s;
}

}  // namespace granjump
