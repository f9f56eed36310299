// The closure calibrated on measured budgets (closure_calibration.h). Fits are closed-form least squares;
// h2 comes from closure_check (the balance cubic of core/jump_balance).
#include "granjump/validation/closure_calibration.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <set>
#include <sstream>
#include <toml++/toml.h>
#include <tuple>

#include <Eigen/Dense>

#include "granjump/core/errors.h"
#include "granjump/core/flow.h"

namespace granjump {

namespace {

using Factors = std::array<double CaseResult::*, MeasuredClosure::factor_count>;
constexpr Factors factor_columns = {&CaseResult::budget_k_in, &CaseResult::budget_k_out, &CaseResult::budget_flux_in,
                                    &CaseResult::budget_flux_out, &CaseResult::budget_holdup};

double friction_predictor(const CaseResult& r) {
  return std::fmin(r.mu_b, std::tan(degrees_to_radians(r.zeta_deg)));
}

int degree(ClosureFamily f) {
  return f == ClosureFamily::budget_ln_froude_2 ? 2 : f == ClosureFamily::budget_ln_froude ? 1 : 0;
}

// The family's closure fitted on rows[idx] (least squares, Eigen's column-pivoting QR); inactive when the fit
// is not usable (a factor <= 0 inside the F range, or mu_eff's scale <= 0).
MeasuredClosure fit(const std::vector<CaseResult>& rows, const std::vector<std::size_t>& idx, ClosureFamily family) {
  MeasuredClosure c;
  const Eigen::Index n = static_cast<Eigen::Index>(idx.size());
  const int p = degree(family) + 1;
  Eigen::MatrixXd A(n, p);
  double lo = INFINITY, hi = -INFINITY;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double F = rows[idx[j]].froude(), x = std::log(F);
    lo = std::fmin(lo, F), hi = std::fmax(hi, F);
    for (int k = 0; k < p; ++k) A(j, k) = std::pow(x, k);
  }
  c.froude_lo = lo, c.froude_hi = hi;
  const auto qr = A.colPivHouseholderQr();
  if (qr.rank() < p) return c;
  for (int i = 0; i < MeasuredClosure::factor_count; ++i) {
    Eigen::VectorXd y(n);
    for (Eigen::Index j = 0; j < n; ++j) y(j) = rows[idx[j]].*factor_columns[i];
    const Eigen::VectorXd b = qr.solve(y);
    c.intercept[i] = b(0);
    c.slope_ln_froude[i] = p > 1 ? b(1) : 0.0;
    c.curvature_ln_froude[i] = p > 2 ? b(2) : 0.0;
  }
  Eigen::MatrixXd M(n, 2);
  Eigen::VectorXd y(n);
  for (Eigen::Index j = 0; j < n; ++j) M(j, 0) = friction_predictor(rows[idx[j]]), M(j, 1) = 1, y(j) = rows[idx[j]].budget_mu;
  const auto mq = M.colPivHouseholderQr();
  if (mq.rank() < 2) return c;
  const Eigen::VectorXd m = mq.solve(y);
  c.mu_scale = m(0), c.mu_offset = m(1);
  c.active = c.mu_scale > 0;
  for (int i = 0; i < MeasuredClosure::factor_count; ++i)
    if (!(c.factor_minimum(i) > 0)) c.active = false;
  return c;
}

bool measured_family(ClosureFamily f) {
  return f == ClosureFamily::budget_constant || f == ClosureFamily::budget_ln_froude ||
         f == ClosureFamily::budget_ln_froude_2;
}

Closure paper_closure(ClosureFamily f) {
  return f == ClosureFamily::classic ? Closure::classic
         : f == ClosureFamily::lambda0 ? Closure::lambda_zero_measured_R
                                       : Closure::augmented_measured_L;
}

ClosureVariantScore score(const std::vector<CaseResult>& rows, ClosureFamily family) {
  ClosureVariantScore s;
  s.family = family;
  std::size_t refused = 0;
  const std::size_t n = rows.size();
  for (std::size_t i = 0; i < n; ++i) {
    H2Prediction p;
    if (measured_family(family)) {
      std::vector<std::size_t> others;
      for (std::size_t j = 0; j < n; ++j)
        if (j != i) others.push_back(j);
      const MeasuredClosure c = fit(rows, others, family);
      if (c.active) p = predict_h2_with_closure(rows[i], c);
    } else {
      p = predict_h2(rows[i], paper_closure(family), ScalingCoefficients{});
    }
    if (p.status != H2Status::predicted) ++refused;
    s.errors.push_back(p.status == H2Status::predicted ? p.error : not_measured);
  }
  s.loo = summarize_h2_errors(s.errors, refused);
  return s;
}

std::string pct(double x, bool sign = false) {
  if (!std::isfinite(x)) return "-";
  return sign ? fmt::format("{:+.1f} %", 100 * x) : fmt::format("{:.1f} %", 100 * x);
}

}  // namespace

const char* to_string(ClosureFamily f) {
  switch (f) {
    case ClosureFamily::paper: return "paper";
    case ClosureFamily::classic: return "classic";
    case ClosureFamily::lambda0: return "lambda0";
    case ClosureFamily::budget_constant: return "budget-constant";
    case ClosureFamily::budget_ln_froude: return "budget-lnF";
    case ClosureFamily::budget_ln_froude_2: return "budget-lnF2";
  }
  return "?";
}

const char* describe(ClosureFamily f) {
  switch (f) {
    case ClosureFamily::paper: return "augmented Belanger as the paper closes it: k = 1, flux factors 1, trapezoid, mu_eff = mu_b";
    case ClosureFamily::classic: return "classic Belanger (R = 1, lambda = 0)";
    case ClosureFamily::lambda0: return "lambda = 0 with the measured R";
    case ClosureFamily::budget_constant:
      return "measured factors, each its mean over the cases; mu_eff = s min(mu_b, tan zeta) + c";
    case ClosureFamily::budget_ln_froude:
      return "measured factors, each a + b ln F (least squares); mu_eff = s min(mu_b, tan zeta) + c";
    case ClosureFamily::budget_ln_froude_2:
      return "measured factors, each a + b ln F + c2 (ln F)^2 (least squares); mu_eff = s min(mu_b, tan zeta) + c";
  }
  return "?";
}

ClosureCalibration calibrate_closure(const std::vector<CaseResult>& all, const ClosureCalibrationOptions& o) {
  if (const std::string why = o.validate(); !why.empty()) throw InputError(why);
  ClosureCalibration cal;
  cal.options = o;
  std::vector<CaseResult> rows;
  std::set<std::string> fid;
  for (const auto& r : all) {
    if (r.dim != o.dim) {
      ++cal.rows_other_dimension;
      continue;
    }
    if (!r.has_budget() || !std::isfinite(r.mu_b) || !std::isfinite(r.phi_star) || !std::isfinite(r.h_star_m)) {
      ++cal.rows_without_budget;
      continue;
    }
    if (!(r.froude() > 1))
      throw InputError(fmt::format("case '{}': F = {:.4g} <= 1: no standing jump, the closure does not apply",
                                   r.case_name, r.froude()));
    rows.push_back(r);
    cal.case_names.push_back(r.case_name);
    fid.insert(r.fidelity);
  }
  cal.fidelities.assign(fid.begin(), fid.end());
  if (rows.size() < o.minimum_rows)
    throw InputError(fmt::format("{} {} row(s) with a measured momentum budget (every budget_* column), mu_b, h* and "
                                 "phi*; the closure needs at least {} ({} row(s) lack the budget)",
                                 rows.size(), to_string(o.dim), o.minimum_rows, cal.rows_without_budget));
  const std::size_t n = rows.size();
  std::vector<double> res;
  for (const auto& r : rows) res.push_back(std::fabs(r.budget_residual));
  std::sort(res.begin(), res.end());
  cal.residual_median_abs = gsl_stats_median_from_sorted_data(res.data(), 1, n);
  cal.residual_max_abs = res.back();
  cal.residual_within_5_percent = static_cast<std::size_t>(std::count_if(res.begin(), res.end(), [](double v) { return v <= 0.05; }));

  for (ClosureFamily f : {ClosureFamily::paper, ClosureFamily::classic, ClosureFamily::lambda0,
                          ClosureFamily::budget_constant, ClosureFamily::budget_ln_froude,
                          ClosureFamily::budget_ln_froude_2})
    cal.variants.push_back(score(rows, f));
  const ClosureVariantScore* best = nullptr;
  for (const auto& v : cal.variants) {
    if (!measured_family(v.family)) continue;
    const auto key = [](const ClosureVariantScore& s) { return std::tuple(s.loo.refused, s.loo.p90_abs, s.loo.median_abs); };
    if (!best || key(v) < key(*best)) best = &v;
  }
  cal.chosen = best->family;

  std::vector<std::size_t> every(n);
  for (std::size_t i = 0; i < n; ++i) every[i] = i;
  cal.closure = fit(rows, every, cal.chosen);
  if (!cal.closure.active)
    throw NumericalError(fmt::format("the {} closure fitted on the {} cases has a factor <= 0 inside its F range",
                                     to_string(cal.chosen), n));
  ClosureRecord& rec = cal.record;
  rec.cases = n;
  rec.confidence = o.confidence;
  rec.h2_error_method = fmt::format("leave-one-out over the {} calibration cases, their measured L and phi*", n);
  rec.family = to_string(cal.chosen);
  rec.h2_cases = best->loo.cases, rec.h2_refused = best->loo.refused;
  rec.h2_median_abs = best->loo.median_abs, rec.h2_p90_abs = best->loo.p90_abs;
  rec.h2_max_abs = best->loo.max_abs, rec.h2_median_signed = best->loo.median_signed;
  // Percentile bootstrap over cases.
  constexpr int k = MeasuredClosure::factor_count;
  std::vector<std::vector<double>> icpt(k), slope(k), curv(k);
  std::vector<double> mu, mu0;
  if (o.bootstrap_resamples > 0) {
    std::unique_ptr<gsl_rng, void (*)(gsl_rng*)> rng(gsl_rng_alloc(gsl_rng_mt19937), gsl_rng_free);
    gsl_rng_set(rng.get(), static_cast<unsigned long>(o.seed));
    std::vector<std::size_t> idx(n);
    for (int s = 0; s < o.bootstrap_resamples; ++s) {
      for (auto& j : idx) j = static_cast<std::size_t>(gsl_rng_uniform_int(rng.get(), static_cast<unsigned long>(n)));
      const MeasuredClosure c = fit(rows, idx, cal.chosen);
      if (!c.active) continue;
      for (int i = 0; i < k; ++i)
        icpt[i].push_back(c.intercept[i]), slope[i].push_back(c.slope_ln_froude[i]),
            curv[i].push_back(c.curvature_ln_froude[i]);
      mu.push_back(c.mu_scale), mu0.push_back(c.mu_offset);
    }
  }
  const double tail = (1 - o.confidence) / 2;
  auto interval = [&](std::vector<double>& v, double value) -> std::array<double, 2> {
    if (v.size() < 10) return {value, value};
    std::sort(v.begin(), v.end());
    const double lo = gsl_stats_quantile_from_sorted_data(v.data(), 1, v.size(), tail);
    const double hi = gsl_stats_quantile_from_sorted_data(v.data(), 1, v.size(), 1 - tail);
    return {std::fmin(lo, value), std::fmax(hi, value)};
  };
  for (int i = 0; i < k; ++i) {
    rec.intercept_interval[i] = interval(icpt[i], cal.closure.intercept[i]);
    rec.slope_interval[i] = interval(slope[i], cal.closure.slope_ln_froude[i]);
    rec.curvature_interval[i] = interval(curv[i], cal.closure.curvature_ln_froude[i]);
  }
  rec.mu_scale_interval = interval(mu, cal.closure.mu_scale);
  rec.mu_offset_interval = interval(mu0, cal.closure.mu_offset);
  return cal;
}

void score_on_other_dimension(ClosureCalibration& c, const std::vector<CaseResult>& rows, Dimension dim,
                              const std::string& source) {
  std::vector<double> errors;
  std::size_t refused = 0, cases = 0;
  for (const auto& r : rows) {
    if (r.dim != dim || !std::isfinite(r.h_star_m) || !std::isfinite(r.phi_star) || !std::isfinite(r.mu_b)) continue;
    ++cases;
    const H2Prediction p = predict_h2_with_closure(r, c.closure);
    if (p.status != H2Status::predicted) {
      ++refused;
      continue;
    }
    errors.push_back(p.error);
  }
  if (cases == 0)
    throw InputError(fmt::format("{}: no {} row with h*, phi* and mu_b to measure the closure's h2 error on", source,
                                 to_string(dim)));
  const H2Summary s = summarize_h2_errors(errors, refused);
  ClosureRecord& rec = c.record;
  rec.h2_error_method = fmt::format("calibrated on {} {} cases, applied to the {} {} case(s) of {} (none of them in "
                                    "the calibration), their measured L and phi*",
                                    c.case_names.size(), to_string(c.options.dim), cases, to_string(dim), source);
  rec.h2_cases = s.cases, rec.h2_refused = s.refused;
  rec.h2_median_abs = s.median_abs, rec.h2_p90_abs = s.p90_abs, rec.h2_max_abs = s.max_abs;
  rec.h2_median_signed = s.median_signed;
}

std::string ClosureCalibration::report() const {
  std::string s = fmt::format(
      "closure of the jump balance from the measured momentum budgets: {} {} case(s) (fidelity {}); {} row(s) of the "
      "other dimension and {} without a budget skipped\n",
      case_names.size(), to_string(options.dim), fmt::format("{}", fmt::join(fidelities, ", ")),
      rows_other_dimension, rows_without_budget);
  s += fmt::format("budget residual |R|/(incoming momentum flux): median {}, max {}, {} of {} within 5 %\n\n",
                   pct(residual_median_abs), pct(residual_max_abs), residual_within_5_percent, case_names.size());
  s += "h2 error by closure (leave-one-out for the fitted ones; e = (h2_P - h2_M)/h2_M, measured L and phi*):\n";
  s += fmt::format("  {:<16} {:>6} {:>10} {:>8} {:>8} {:>14} {:>8}\n", "closure", "cases", "median|e|", "p90|e|",
                   "max|e|", "signed median", "refused");
  for (const auto& v : variants)
    s += fmt::format("  {:<16} {:>6} {:>10} {:>8} {:>8} {:>14} {:>8}{}\n", to_string(v.family), v.loo.cases,
                     pct(v.loo.median_abs), pct(v.loo.p90_abs), pct(v.loo.max_abs), pct(v.loo.median_signed, true),
                     v.loo.refused, v.family == chosen ? "  <- written" : "");
  for (const auto& v : variants) s += fmt::format("  {:<16} {}\n", to_string(v.family), describe(v.family));
  s += fmt::format("\n{} closure on all cases (F clamped to [{:.4g}, {:.4g}]; {:.0f} % bootstrap intervals):\n",
                   to_string(chosen), closure.froude_lo, closure.froude_hi, 100 * options.confidence);
  for (int i = 0; i < MeasuredClosure::factor_count; ++i)
    s += fmt::format("  {:<9} = {:.4f} [{:.4f}, {:.4f}] {:+.4f} [{:.4f}, {:.4f}] ln F {:+.4f} [{:.4f}, {:.4f}] (ln F)^2   "
                     "({:.3f} at F = {:.4g}, {:.3f} at F = {:.4g})\n",
                     closure_factor_name(i), closure.intercept[i], record.intercept_interval[i][0],
                     record.intercept_interval[i][1], closure.slope_ln_froude[i], record.slope_interval[i][0],
                     record.slope_interval[i][1], closure.curvature_ln_froude[i], record.curvature_interval[i][0],
                     record.curvature_interval[i][1], closure.factor(i, closure.froude_lo), closure.froude_lo,
                     closure.factor(i, closure.froude_hi), closure.froude_hi);
  s += fmt::format("  mu_eff    = {:.4f} [{:.4f}, {:.4f}] x min(mu_b, tan zeta) {:+.4f} [{:.4f}, {:.4f}]\n",
                   closure.mu_scale, record.mu_scale_interval[0], record.mu_scale_interval[1], closure.mu_offset,
                   record.mu_offset_interval[0], record.mu_offset_interval[1]);
  s += "\nper case (e of the leave-one-out prediction):\n";
  s += fmt::format("  {:<26}", "case");
  for (const auto& v : variants) s += fmt::format(" {:>16}", to_string(v.family));
  s += "\n";
  for (std::size_t i = 0; i < case_names.size(); ++i) {
    s += fmt::format("  {:<26}", case_names[i]);
    for (const auto& v : variants) s += fmt::format(" {:>16}", std::isfinite(v.errors[i]) ? pct(v.errors[i], true) : "refused");
    s += "\n";
  }
  return s;
}

std::string closure_toml(const ClosureCalibration& c, const std::string& name, const std::string& summary) {
  auto str = [](const std::string& v) {  // quoted and escaped by toml++
    std::ostringstream o;
    o << toml::value<std::string>(v);
    return o.str();
  };
  auto num = [](double v) { return fmt::format("{:.7g}", v); };
  auto iv = [&](const std::array<double, 2>& a) { return fmt::format("[{}, {}]", num(a[0]), num(a[1])); };
  const MeasuredClosure& m = c.closure;
  const ClosureRecord& r = c.record;
  std::string s = "\n# The closure of the jump balance (manuals/theory.md sec. 3), calibrated on measured momentum budgets:\n"
                  "# k_out R^2 H^3 - lambda R^2 H^2 - (2 flux_in Fr^2 + k_in + lambda) R H + 2 flux_out Fr^2 = 0,\n"
                  "# lambda = holdup (L/h)(tan zeta - mu_eff); each factor intercept + slope_ln_F ln F + curvature_ln_F2\n"
                  "# (ln F)^2, F clamped to froude_range; mu_eff = mu_scale min(mu_b, tan zeta) + mu_offset.\n"
                  "# Intervals: percentile bootstrap over cases.\n";
  s += "[closure]\n";
  s += fmt::format("name = {}\nsummary = {}\nfamily = {}\ncases = {}\nconfidence = {}\n", str(name), str(summary),
                   str(to_string(c.chosen)), r.cases, num(r.confidence));
  s += fmt::format("froude_range = [{}, {}]\nmu_scale = {}\nmu_scale_interval = {}\nmu_offset = {}\n"
                   "mu_offset_interval = {}\n",
                   num(m.froude_lo), num(m.froude_hi), num(m.mu_scale), iv(r.mu_scale_interval), num(m.mu_offset),
                   iv(r.mu_offset_interval));
  s += fmt::format("case_names = [{}]\n", [&] {
    std::string l;
    for (const auto& n : c.case_names) l += fmt::format("{}{}", l.empty() ? "" : ", ", str(n));
    return l;
  }());
  for (int i = 0; i < MeasuredClosure::factor_count; ++i)
    s += fmt::format("\n[closure.factors.{}]\nintercept = {}\nslope_ln_F = {}\ncurvature_ln_F2 = {}\n"
                     "intercept_interval = {}\nslope_ln_F_interval = {}\ncurvature_ln_F2_interval = {}\n",
                     closure_factor_name(i), num(m.intercept[i]), num(m.slope_ln_froude[i]),
                     num(m.curvature_ln_froude[i]), iv(r.intercept_interval[i]), iv(r.slope_interval[i]),
                     iv(r.curvature_interval[i]));
  s += fmt::format("\n[closure.h2_error]\nmethod = {}\ncases = {}\nrefused = {}\nmedian_abs = {}\np90_abs = {}\n"
                   "max_abs = {}\nmedian_signed = {}\n",
                   str(r.h2_error_method), r.h2_cases, r.h2_refused, num(r.h2_median_abs), num(r.h2_p90_abs),
                   num(r.h2_max_abs), num(r.h2_median_signed));
  return s;
}

}  // namespace granjump
