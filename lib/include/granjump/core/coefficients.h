// Coefficient sets of the scaling law (alpha of 4.1, beta of 4.2, gamma = alpha beta of 4.3/4.4),
// loaded from TOML files in data/coefficients/ (one per set and dimension).
#pragma once

#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include "granjump/core/constants.h"
#include "granjump/core/jump_balance.h"

namespace granjump {

// The domain a coefficient set was calibrated on ([domain] table of its file): the range of each
// dimensionless group over the calibration cases. Outside it the set is extrapolated and every output
// of size/sweep says so. A range not recorded is [-inf, inf] with recorded = false.
struct ValueRange {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  bool recorded = false;
  bool contains(double v) const { return !recorded || (v >= lo && v <= hi); }
};
struct CoefficientDomain {
  ValueRange froude;         // F (2.2)
  ValueRange h_over_d;       // h/d
  ValueRange phi;            // depth-averaged volume fraction
  ValueRange zeta_deg;       // slope [deg]
  ValueRange mu_b;           // basal friction
  ValueRange length_over_h;  // L/h (4.4)
  std::string source;        // one line: where the ranges come from
  bool recorded() const;     // any range recorded
};

// A bias of the set's gamma measured against a reference fidelity ([provenance.bias] of the file):
// gamma of this set's fidelity = ratio x gamma of the reference fidelity, on the same case(s).
struct FidelityBias {
  double ratio = 1;       // measured gamma ratio (this set's fidelity / reference)
  double lo = 1, hi = 1;  // its interval at `confidence`
  double confidence = 0.95;
  std::string reference_fidelity;  // e.g. "paper"
  std::string source;              // where it was measured (runs, commands)

  // Standard deviation of ln(ratio) implied by the interval: ln(hi/lo) / (2 z), z the normal quantile.
  double log_sd() const;
};

// A measured closure of the jump balance ([closure] table of the file; core/jump_balance.h MeasuredClosure),
// calibrated by `granjump calibrate --closure` on the momentum budgets the DEM measured, with its intervals
// and its leave-one-out error on h2, the quantity the dam height follows.
struct ClosureRecord {
  std::string name;     // e.g. "budget-dem-2d"
  std::string summary;  // one line: what it was calibrated on
  std::size_t cases = 0;
  std::array<std::array<double, 2>, MeasuredClosure::factor_count> intercept_interval{}, slope_interval{},
      curvature_interval{};
  std::array<double, 2> mu_scale_interval{}, mu_offset_interval{};
  std::string family;  // e.g. budget-lnF2
  double confidence = 0.95;
  // h2 error (h2_P - h2_M)/h2_M, leave-one-out over the calibration cases with their measured L and phi*
  std::string h2_error_method;
  std::size_t h2_cases = 0, h2_refused = 0;
  double h2_median_abs = 0, h2_p90_abs = 0, h2_max_abs = 0, h2_median_signed = 0;
};

struct ScalingCoefficients {
  std::string name;          // e.g. "provisional", "dem"
  Dimension dim = Dimension::two_d;
  bool provisional = true;   // not fitted to any simulation: every output says so
  double alpha = 0;          // eq. (4.1)
  double beta = 0;           // eq. (4.2)
  double gamma = 0;          // eq. (4.3), = alpha beta
  double gamma_log_sd = 0;   // standard deviation of ln(gamma): the set's stated uncertainty
  std::string provenance;    // one line: where the numbers come from
  CoefficientDomain domain;  // [domain]: the calibrated ranges (optional in a file)
  std::string source_file;   // the file they were read from
  std::optional<FidelityBias> bias;  // recorded fidelity bias of gamma (not applied by the loader)
  std::string correction;            // non-empty once bias_corrected() applied the bias: what it did
  MeasuredClosure closure;            // [closure]: inactive when the file has none (the paper's closure)
  std::optional<ClosureRecord> closure_record;
};

// Directory holding the shipped data: $GRANJUMP_DATA_DIR, else the source tree's data/,
// else the installed share/granjump.
std::filesystem::path data_directory();

// `spec` is a set name ("provisional" -> data/coefficients/provisional-2d.toml) or a file path.
// Throws InputError naming the file and key on any problem (missing key, gamma != alpha beta, ...).
ScalingCoefficients load_coefficients(const std::string& spec, Dimension dim);

// The set with its recorded bias removed: gamma / ratio and alpha / ratio (beta unchanged, so gamma =
// alpha beta still holds), gamma_log_sd = sqrt(sd^2 + log_sd(bias)^2) (the bias's own uncertainty
// added), `correction` saying so. A set without a bias is returned unchanged.
ScalingCoefficients bias_corrected(const ScalingCoefficients& c);

// True if `spec` names a file (has a '/' or ends in .toml) rather than a set.
bool names_coefficient_file(const std::string& spec);

// The 'dim' a coefficient file declares; InputError if the file is missing, unreadable or has no valid 'dim'.
Dimension coefficient_file_dimension(const std::string& file);

// The set `size` and `sweep` use when none is named.
std::string default_coefficient_set();

}  // namespace granjump
