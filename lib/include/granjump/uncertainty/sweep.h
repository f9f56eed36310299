// `granjump sweep`: the design chain of design/chain.h under uncertain inputs.
// A spec file (TOML) gives every input of `granjump size` (same keys) as a number or a distribution,
// optionally gamma's calibrated uncertainty and rank correlations; the sweep samples it
// (sampling.h), evaluates evaluate_chain() on every sample and summarises L, L/h, h2, the required
// dam height and the load: mean, sd, quantiles with intervals, the exceedance curve of the required
// height, the overflow probability of a given dam, and (optionally) Sobol indices (sensitivity.h).
// Samples without a jump still have a design value (the dam sized by the criteria that remain, as in
// `size`): the required height, the load and every probability count them (unconditional); L, L/h
// and h2 are summarised over the samples with a jump. Samples with a non-physical input have no
// design value; every cause is counted, never dropped silently.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "granjump/core/coefficients.h"
#include "granjump/design/chain.h"
#include "granjump/uncertainty/distribution.h"
#include "granjump/uncertainty/sampling.h"
#include "granjump/uncertainty/sensitivity.h"
#include "granjump/uncertainty/statistics.h"

namespace granjump {

// One input of the spec: key of `size`'s case file (or "gamma"), fixed or distributed.
struct SpecInput {
  std::string key, unit;
  Distribution dist;
  std::string text;  // how the spec wrote it, for reports
};

struct SpecCorrelation {
  std::string a, b;
  double rank = 0;  // Spearman rank correlation, -1 < rank < 1
};

struct SweepSpec {
  std::string source;        // the file it was read from ("" when built in code)
  std::string dim = "3d";
  std::string coefficients;  // empty: the default set
  std::string closure;       // "measured", "paper" or empty: the set's measured closure if it has one
  std::vector<SpecInput> inputs;  // in the order of design_fields(), then gamma
  bool gamma_calibrated = false;  // gamma = "calibrated": lognormal(median gamma, sigma gamma_log_sd)
  std::vector<SpecCorrelation> correlations;
  // Optional [sweep] table; command-line flags override.
  std::optional<std::string> method, sequence;
  std::optional<std::size_t> samples;
  std::optional<std::uint64_t> seed;
  std::optional<int> replicates;
  std::optional<std::vector<double>> quantiles;
  std::optional<double> confidence, dam_height_m;

  const SpecInput* find(const std::string& key) const;
};

// Reads and checks a spec. Unknown keys, malformed distributions, unknown correlation inputs are
// InputErrors naming the file and key.
SweepSpec read_sweep_spec(const std::filesystem::path& file);
// The keys a spec accepts, for messages and docs.
std::vector<std::string> sweep_spec_keys();

// Outputs of the chain sweep, in SampleTable column order.
enum class SweepOutput { length_m = 0, length_over_h, downstream_height_m, required_height_m, load_kn_m };
inline constexpr int sweep_output_count = 5;
const char* output_key(SweepOutput o);    // "L_m", ...
const char* output_label(SweepOutput o);  // "jump length L"
const char* output_unit(SweepOutput o);   // "m", "-", "kN/m"

// Sample status codes: 0 a jump forms; then the three ways no jump forms (the sample still has a
// required height and a load); then why a sample has no design value at all.
enum class SampleCause : std::uint8_t {
  valid = 0,
  subcritical,          // F <= 1: no standing jump (eq. 2.2)
  no_balance_root,      // augmented Belanger: no root H > 1
  no_subcritical_root,  // every root H > 1 leaves a supercritical downstream flow
  bad_h,
  bad_u,
  bad_phi,
  bad_slope,
  bad_d,
  bad_phi_down,
  bad_mu_eff,
  bad_k,
  bad_rho_p,
  bad_snow_depth,
  bad_freeboard,
  bad_runup_lambda,
  bad_gamma,
  not_representable,  // an intermediate value overflows double precision
  count
};
const char* describe(SampleCause c);
// A sample without a jump that still has a design value (subcritical, no_balance_root, no_subcritical_root).
inline constexpr bool is_no_jump(SampleCause c) {
  return c == SampleCause::subcritical || c == SampleCause::no_balance_root || c == SampleCause::no_subcritical_root;
}
// Whether output o has a value at cause c: every output with a jump; without one only the required
// height and the load.
bool has_output(SampleCause c, SweepOutput o);

// The chain as a SweepModel: each uncertain input of the spec is one column.
class ChainSweepModel : public SweepModel {
 public:
  ChainSweepModel(const SweepSpec& spec, const ScalingCoefficients& coefficients);
  std::size_t output_count() const override { return sweep_output_count; }
  void evaluate(std::size_t n, const double* const* inputs, double* const* outputs,
                std::uint8_t* status) const override;
  KeptStatus kept_status(std::size_t output) const override;
  // evaluate() that also gives each sample's governing dam criterion (meaningful where the sample has
  // a design value); `governing` may be null.
  void evaluate_detailed(std::size_t n, const double* const* inputs, double* const* outputs, std::uint8_t* status,
                         DamCriterion* governing) const;
  const std::vector<SpecInput>& uncertain() const { return uncertain_; }
  std::vector<Distribution> marginals() const;
  // Rank-correlation matrix over uncertain(); empty when no correlation is given.
  Eigen::MatrixXd rank_correlation() const { return rank_correlation_; }
  const ChainInput& base() const { return base_; }
  const MeasuredClosure& closure() const { return closure_; }
  // Samples evaluated since the last reset that have a design value, that lie outside the coefficient
  // set's calibrated domain (inside_domain, design/chain.h) and that are near critical (1 < F < F_c).
  // Integer counts summed per block: the same whatever the thread count.
  struct DomainCounts {
    std::size_t evaluated = 0, outside = 0, near_critical = 0;
  };
  void reset_domain_counts() const;
  DomainCounts domain_counts() const;

 private:
  enum class Slot : std::uint8_t { h, u, phi, slope_deg, d, phi_down, mu_b, mu_eff, k, rho_p, snow_depth, freeboard,
                                   runup_lambda, gamma };
  ChainInput base_;
  double base_gamma_ = 0, beta_ = 0;
  MeasuredClosure closure_;  // the set's measured closure, or inactive (the paper's)
  bool mu_eff_follows_mu_b_ = false;
  std::vector<SpecInput> uncertain_;
  std::vector<Slot> slots_;
  Eigen::MatrixXd rank_correlation_;
  CoefficientDomain domain_;
  mutable std::atomic<std::size_t> evaluated_{0}, outside_{0}, near_critical_{0};
};

struct SweepSettings {
  SamplingOptions sampling;
  std::vector<double> quantiles{0.05, 0.5, 0.95, 0.99};
  double confidence = 0.95;
  std::optional<double> dam_height_m;
  // qmc: give the first sequence coordinates to the inputs with the largest total Sobol index of the
  // required height, from a pilot Saltelli design of qmc_pilot_rows base rows (false: spec order).
  bool qmc_importance_order = true;
  std::size_t qmc_pilot_rows = 1024;
  bool sensitivity = false;
  std::size_t sensitivity_samples = 32768;  // base rows N of the Saltelli design, N (d + 2) evaluations
  int bootstrap = 200;
  bool keep_inputs = false;  // keep the per-sample inputs (for --out)
  int exceedance_points = 41;
};

// Applies the spec's [sweep] values to the settings where the command line did not set them.
// `set_on_command_line` lists the setting names given as flags ("method", "samples", ...).
// Replicates R of lhs and qmc when neither the command line nor the spec sets them: lhs 16, qmc 8
// (fewer, larger nets: at 10^5 samples of examples/sweep-catching-dam.toml the q95 error falls by a
// third from R = 16 to 8; manuals/benchmarks.md). A replicates value of 0 in the settings means this.
int default_replicates(SamplingMethod m);

void apply_spec_defaults(const SweepSpec& spec, SweepSettings& settings, const std::vector<std::string>& set_on_command_line);

struct QuantileEstimate {
  double p = 0, value = 0;
  Interval interval;
};

struct OutputSummary {
  SweepOutput output;
  double mean = 0, sd = 0, min = 0, max = 0;
  Interval mean_interval;
  std::vector<QuantileEstimate> quantiles;
};

struct ProbabilityEstimate {
  double level_m = 0;  // dam height H
  double probability = 0;  // P(required height > H), over every sample with a design value
  Interval interval;
};

struct SweepResult {
  // Samples with a design value outside the set's calibrated domain, and near critical (1 < F < F_c),
  // as fractions of those with a design value.
  ChainSweepModel::DomainCounts domain;
  SweepSpec spec;
  SweepSettings settings;
  ScalingCoefficients coefficients;
  std::string closure;  // the closure used and its measured h2 error (design/dam.h closure_summary)
  bool closure_measured = false;  // the set's measured closure (else the paper's)
  std::vector<SpecInput> uncertain;
  // valid: samples with a design value (a required height), with or without a jump; with_jump: those
  // where a standing jump forms.
  std::size_t samples = 0, valid = 0, with_jump = 0;
  std::vector<std::pair<SampleCause, std::size_t>> causes;  // nonzero counts of the causes other than a jump
  // P(no standing jump) among the samples with a design value (level_m unused), with its interval.
  ProbabilityEstimate no_jump;
  std::vector<OutputSummary> outputs;
  std::vector<ProbabilityEstimate> exceedance;  // of the required dam height
  std::optional<ProbabilityEstimate> overflow;
  std::optional<SensitivityResult> sensitivity;
  std::vector<std::string> warnings;
  // qmc: the keys of uncertain() in the order of the sequence coordinates they took (empty otherwise).
  std::vector<std::string> qmc_coordinate_keys;
  int threads = 1;
  double seconds_sampling = 0, seconds_statistics = 0, seconds_sensitivity = 0;
  SampleTable table;

  std::string interval_method() const;  // one sentence: which intervals these are
  std::string text_report() const;
  std::string to_json() const;
  std::string to_csv() const;  // summary table: output,statistic,p,value,lo,hi,unit
};

SweepResult run_sweep(const SweepSpec& spec, const SweepSettings& settings, const ProgressFn& progress = {});

// Per-sample table (inputs, outputs, status, governing criterion) as CSV, written atomically. Needs
// settings.keep_inputs; the governing criterion is re-evaluated from the kept inputs.
void write_sample_table(const SweepResult& result, const std::filesystem::path& file);

// Histogram of the required height, exceedance curve, Sobol bar chart (when computed) as PNG via
// gnuplot, into `dir` (created). Returns the files written. Throws InputError if gnuplot fails.
std::vector<std::filesystem::path> write_sweep_plots(const SweepResult& result, const std::filesystem::path& dir);

}  // namespace granjump
