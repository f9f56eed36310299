// The jump balance's closure calibrated on the momentum budgets the DEM measured (issue 16 item 3;
// manuals/theory.md sec. 3): every factor by which the measured budget differs from the paper's closure
// (k in front of and behind the jump, the momentum-flux factors, the held mass over the trapezoid, the
// friction of the weight term; measure/budget.h ClosureTerms, the budget_* columns of the results table)
// fitted on its own budget column, not on h2. Each factor a polynomial in ln F (degree 0, 1 or 2 by family)
// by least squares; the friction mu_eff = s min(mu_b, tan zeta) + c by least squares. Intervals: percentile bootstrap over
// cases (GSL mt19937, fixed seed). Variants are compared by their leave-one-out h2 error: each case
// predicted by the closure fitted on the other cases, with its measured L/h and R = phi*/phi.
#pragma once

#include <string>
#include <vector>

#include "granjump/core/coefficients.h"
#include "granjump/core/jump_balance.h"
#include "granjump/validation/calibration.h"
#include "granjump/validation/closure_check.h"
#include "granjump/validation/results_table.h"

namespace granjump {

// The law's calibration options (dim, bootstrap resamples and seed, confidence, minimum rows; the objective is
// not used: each factor is a linear least-squares fit) with their ranges, checked by the same validate().
using ClosureCalibrationOptions = CalibrationOptions;

// The closure families compared: the paper's closures need no fit; the measured ones are fitted on the
// budget columns.
enum class ClosureFamily { paper, classic, lambda0, budget_constant, budget_ln_froude, budget_ln_froude_2 };
const char* to_string(ClosureFamily f);  // paper, classic, lambda0, budget-constant, budget-lnF, budget-lnF2
const char* describe(ClosureFamily f);

struct ClosureVariantScore {
  ClosureFamily family = ClosureFamily::paper;
  H2Summary loo;               // leave-one-out (no fit for the paper families: plain errors)
  std::vector<double> errors;  // per case, in case order; NaN where refused
};

struct ClosureCalibration {
  ClosureCalibrationOptions options;
  std::vector<std::string> case_names;
  std::vector<std::string> fidelities;
  std::size_t rows_other_dimension = 0, rows_without_budget = 0;
  ClosureFamily chosen = ClosureFamily::budget_ln_froude;  // the measured family with the lowest LOO p90 (fewest
                                                            // refused first, then p90, then median)
  MeasuredClosure closure;  // the chosen family fitted on every case
  ClosureRecord record;     // its intervals and LOO h2 error (name, summary set by the caller's provenance)
  std::vector<ClosureVariantScore> variants;
  // |budget residual| over the incoming momentum flux: median, max, cases within 5 % (issue 16 item 2's target)
  double residual_median_abs = 0, residual_max_abs = 0;
  std::size_t residual_within_5_percent = 0;

  std::string report() const;  // the text `granjump calibrate --closure` prints
};

// InputError: fewer than minimum_rows rows of the dimension with every budget_* column and mu_b, phi*, h*,
// or a row with F <= 1.
ClosureCalibration calibrate_closure(const std::vector<CaseResult>& rows, const ClosureCalibrationOptions& options);

// A closure calibrated on one dimension's cases, used by the other's set: its h2 error is then measured on the
// other dimension's rows (every row of `dim` with h*, phi*, mu_b; plain errors, none of them in the calibration),
// and the record says so. InputError without such rows.
void score_on_other_dimension(ClosureCalibration& c, const std::vector<CaseResult>& rows, Dimension dim,
                              const std::string& source);

// The [closure] table of a coefficient file (read by load_coefficients).
std::string closure_toml(const ClosureCalibration& c, const std::string& name, const std::string& summary);

}  // namespace granjump
