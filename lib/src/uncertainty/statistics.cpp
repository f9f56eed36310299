#include "granjump/uncertainty/statistics.h"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace granjump {

namespace {

// Places the order statistics of sorted distinct ranks r[lo_r, hi_r) within v[first, last).
void select_nested(double* v, std::size_t first, std::size_t last, const std::vector<std::size_t>& r,
                   std::size_t lo_r, std::size_t hi_r) {
  if (lo_r >= hi_r || first >= last) return;
  const std::size_t mid = lo_r + (hi_r - lo_r) / 2, k = r[mid];
  std::nth_element(v + first, v + k, v + last);
  select_nested(v, first, k, r, lo_r, mid);
  select_nested(v, k + 1, last, r, mid + 1, hi_r);
}

}  // namespace

std::vector<double> select_order_statistics(double* values, std::size_t n, const std::vector<std::size_t>& ranks) {
  std::vector<std::size_t> sorted(ranks);
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  select_nested(values, 0, n, sorted, 0, sorted.size());
  std::vector<double> out;
  out.reserve(ranks.size());
  for (std::size_t k : ranks) out.push_back(values[k]);
  return out;
}

std::vector<double> select_order_statistics(std::vector<double>& values, const std::vector<std::size_t>& ranks) {
  return select_order_statistics(values.data(), values.size(), ranks);
}

std::size_t quantile_rank(std::size_t n, double p) {
  const double r = std::ceil(static_cast<double>(n) * p);
  return static_cast<std::size_t>(std::clamp(r, 1.0, static_cast<double>(n))) - 1;
}

std::pair<std::size_t, std::size_t> order_statistic_interval(std::size_t n, double p, double confidence) {
  // With B ~ Bin(n, p) the number of samples below q_p: P(X_(l) > q_p) = P(B < l) (1-based l),
  // P(X_(u) < q_p) = P(B >= u). Take the largest l with P(B <= l - 1) <= a/2 and the smallest u
  // with P(B >= u) <= a/2 (both by bisection on the monotone binomial CDF).
  const double half = 0.5 * (1.0 - confidence);
  const auto nu = static_cast<unsigned>(n);
  auto cdf = [&](std::size_t k) { return gsl_cdf_binomial_P(static_cast<unsigned>(k), p, nu); };
  // l: largest l in [1, n] with cdf(l - 1) <= half; if none, l = 1 (the interval reaches the minimum).
  std::size_t lo = 1, hi = n, l = 1;
  if (cdf(0) <= half) {
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo + 1) / 2;
      if (cdf(mid - 1) <= half) lo = mid;
      else hi = mid - 1;
    }
    l = lo;
  }
  // u: smallest u in [1, n] with 1 - cdf(u - 1) <= half; if none, u = n.
  lo = 1, hi = n;
  std::size_t u = n;
  if (1.0 - cdf(n - 1) <= half) {
    while (lo < hi) {
      const std::size_t mid = lo + (hi - lo) / 2;
      if (1.0 - cdf(mid - 1) <= half) hi = mid;
      else lo = mid + 1;
    }
    u = lo;
  }
  return {l - 1, u - 1};
}

namespace {

// x with I_x(a, b) = target, by bisection on GSL's regularised incomplete beta (gsl_cdf_beta_P, monotone
// in x); gsl_cdf_beta_Pinv fails to converge for the large parameters of n ~ 10^6 samples.
double beta_quantile(double target, double a, double b) {
  double lo = 0, hi = 1;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(hi, 1e-300); ++it) {
    const double mid = 0.5 * (lo + hi);
    (gsl_cdf_beta_P(mid, a, b) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

// Clopper & Pearson (1934): the beta quantiles Beta(a/2; k, n - k + 1) and Beta(1 - a/2; k + 1, n - k).
Interval clopper_pearson(std::size_t k, std::size_t n, double confidence) {
  const double a = 1.0 - confidence;
  Interval iv;
  const auto kd = static_cast<double>(k), nd = static_cast<double>(n);
  iv.lo = k == 0 ? 0.0 : beta_quantile(0.5 * a, kd, nd - kd + 1);
  iv.hi = k == n ? 1.0 : beta_quantile(1.0 - 0.5 * a, kd + 1, nd - kd);
  return iv;
}

Interval replicate_interval(const std::vector<double>& estimates, double centre, double confidence) {
  const std::size_t r = estimates.size();
  if (r < 2) return {centre, centre};
  const auto [m, sd] = mean_and_sd(estimates.data(), r);
  (void)m;
  const double half = gsl_cdf_tdist_Pinv(0.5 + 0.5 * confidence, static_cast<double>(r - 1)) * sd /
                      std::sqrt(static_cast<double>(r));
  return {centre - half, centre + half};
}

std::pair<double, double> mean_and_sd(const double* x, std::size_t n) {
  if (n == 0) return {0, 0};
  // Two passes, sums in long double (accurate for 10^8 values).
  long double s = 0;
  for (std::size_t i = 0; i < n; ++i) s += x[i];
  const double m = static_cast<double>(s / static_cast<long double>(n));
  long double ss = 0;
  for (std::size_t i = 0; i < n; ++i) ss += (x[i] - m) * (x[i] - m);
  return {m, n > 1 ? std::sqrt(static_cast<double>(ss / static_cast<long double>(n - 1))) : 0.0};
}

}  // namespace granjump
