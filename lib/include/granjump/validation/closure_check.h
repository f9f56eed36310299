// The dam height h2 predicted by each closure of the jump balance against the h2 the DEM measured (issue 16,
// item 1). The balance predicts the state at the end of its control volume, x_start + L: measured, that is
// h* of the results table (measure.h, the state at the change-point end). Error (h2_P - h2_M) / h2_M.
//
// The closures, all with the measured incoming state (h, u, phi, zeta) and its Fr (2.1):
//   augmented_measured_L  the augmented Belanger cubic (core/jump_balance.h) as `size` ships it: mu_eff = mu_b,
//                         k = 1, trapezoid hold-up, with the DEM's measured L/h and R = phi*/phi;
//   classic               classic Belanger H = (sqrt(1 + 8 Fr^2) - 1)/2 (R = 1, lambda = 0, k = 1);
//   lambda_zero_measured_R  the cubic with lambda = 0 and the measured R;
//   measured              the coefficient set's measured closure ([closure], core/jump_balance.h MeasuredClosure:
//                         k, flux factors and hold-up at the case's F, mu_eff from mu_b), measured L/h and R;
//   size                  the design chain as `size` runs it (design/chain.h): L/h from (4.4) with the
//                         coefficient set and its default closure (the measured one if it has one, else
//                         mu_eff = mu_b, k = 1), phi2 = the measured phi*.
// A closure whose balance has no physical root (or F <= 1 for `size`, Fr <= 1 for classic) "refuses" the case.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "granjump/core/coefficients.h"
#include "granjump/validation/results_table.h"

namespace granjump {

enum class Closure { augmented_measured_L = 0, classic = 1, lambda_zero_measured_R = 2, size = 3, measured = 4 };
inline constexpr int closure_count = 5;
inline constexpr std::array<Closure, closure_count> all_closures = {
    Closure::augmented_measured_L, Closure::classic, Closure::lambda_zero_measured_R, Closure::measured, Closure::size};
const char* to_string(Closure c);  // column / key name: augmented, classic, lambda0, measured, size
const char* describe(Closure c);   // one line for reports

enum class H2Status { predicted, refused, not_computable };
const char* to_string(H2Status s);

struct H2Prediction {
  H2Status status = H2Status::not_computable;
  double h2_m = not_measured;   // predicted height behind the jump [m]
  double error = not_measured;  // (h2_P - h2_M) / h2_M, NaN without a measured h*
  std::string reason;           // refused or not computable: why (one sentence)
};

// h2 of closure c for the measured case r. `coefficients` (the set of r's dimension) is used by Closure::size
// and Closure::measured only. not_computable when an input the closure needs is missing (mu_b, L, phi*; h* for the error alone).
H2Prediction predict_h2(const CaseResult& r, Closure c, const ScalingCoefficients& coefficients);

// h2 of case r by the given measured closure with the case's measured L/h and R (Closure::measured with a closure
// that is not a set's: leave-one-out calibration). The closure must be active.
H2Prediction predict_h2_with_closure(const CaseResult& r, const MeasuredClosure& closure);

struct CaseH2 {
  std::string case_name;
  Dimension dim = Dimension::two_d;
  double measured_m = not_measured;  // h* at the jump end
  std::array<H2Prediction, closure_count> closure;
};

// Every closure on every row, each row with the coefficient set of its dimension.
std::vector<CaseH2> check_h2(const std::vector<CaseResult>& rows, const ScalingCoefficients& coefficients_2d,
                             const ScalingCoefficients& coefficients_3d);

// Summary of one closure over cases: the errors of the predicted cases, plus the refused ones.
struct H2Summary {
  std::size_t cases = 0;  // predicted + refused (cases without a measured h* are not counted)
  std::size_t refused = 0;
  double median_abs = not_measured;     // median |error| (GSL: mean of the two middle values for even n)
  double p90_abs = not_measured;        // 90 % quantile of |error|, linear between order statistics (GSL)
  double max_abs = not_measured;        // largest |error|
  double median_signed = not_measured;  // median error
};
H2Summary summarize_h2_errors(const std::vector<double>& errors, std::size_t refused);

struct H2SummaryRow {
  Closure closure = Closure::classic;
  std::string scope;  // "all", "2d", "3d"
  H2Summary summary;
};
// Per closure: all cases, the 2-D cases, the 3-D cases (rows for a dimension without cases are left out).
std::vector<H2SummaryRow> summarize_h2(const std::vector<CaseH2>& cases);

// The summary as an aligned text table (percentages), with a legend line per closure.
std::string h2_summary_table(const std::vector<H2SummaryRow>& rows);

// The per-case table: h* measured, then h2 and error per closure ("refused" / "-" where none).
std::string h2_case_table(const std::vector<CaseH2>& cases);

}  // namespace granjump
