// Marginal distributions of the uncertain inputs of a sweep, all sampled by inversion:
// x = F^-1(u) for u in (0, 1), so that Monte Carlo, Latin hypercube and quasi-Monte Carlo share
// one transform and truncation is exact (u is mapped into [F(min), F(max)] first).
// Inverse CDFs are GSL's (gsl_cdf_*_Pinv); the triangular one, which GSL lacks, is closed-form.
#pragma once

#include <cstddef>
#include <limits>
#include <string>

namespace granjump {

enum class DistributionKind { fixed, normal, lognormal, uniform, triangular, pert };
const char* to_string(DistributionKind kind);

struct Distribution {
  DistributionKind kind = DistributionKind::fixed;
  // Parameters (in the input's own unit):
  //   fixed: a;  normal: a = mean, b = sd;  lognormal: a = mu, b = sigma of ln x (median = e^mu);
  //   uniform: [lo, hi];  triangular, pert: lo, mode = a, hi.
  double a = 0, b = 0;
  // Support / truncation bounds; +-infinity when untruncated.
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  bool truncated = false;  // normal / lognormal with min or max bounds
  // Derived on finalize(): F(lo), F(hi) of the untruncated law (truncation), PERT shape alpha, beta.
  double cdf_lo = 0, cdf_hi = 1, shape_alpha = 0, shape_beta = 0;

  static Distribution constant(double value);
  static Distribution normal(double mean, double sd);
  static Distribution lognormal_median(double median, double sigma_log);
  static Distribution lognormal_mean_cv(double mean, double cv);
  static Distribution uniform(double min, double max);
  static Distribution triangular(double min, double mode, double max);
  static Distribution pert(double min, double mode, double max);
  // Truncate a normal or lognormal to [min, max] (either may be infinite).
  Distribution truncate(double min, double max) const;

  // Checks the parameters; throws InputError starting with `what` (e.g. "spec.toml: key 'h'").
  void validate(const std::string& what) const;

  // Inverse CDF at u in (0, 1) (u is clamped into [1e-16, 1 - 1e-16]).
  double quantile(double u) const noexcept;
  // x[i] = quantile(u[i]) for i < n, bit for bit, with the law's dispatch hoisted out of the loop.
  void quantiles(const double* u, double* x, std::size_t n) const noexcept;
  // x[i] = F^-1(Phi(z[i])) for standard normal scores z[i]: mean + sd z (normal) and e^(mu + sigma z)
  // (lognormal) when untruncated, with neither Phi nor Phi^-1; quantile(Phi(z)) otherwise.
  void quantiles_of_scores(const double* z, double* x, std::size_t n) const noexcept;
  // Mean and variance of the (truncated) law, analytic where closed-form; used by reports and tests.
  double mean() const;
  double variance() const;
  // One line, e.g. "lognormal(median 1.2, sigma 0.15)".
  std::string describe() const;
  bool is_fixed() const { return kind == DistributionKind::fixed; }

 private:
  void finalize();
};

}  // namespace granjump
