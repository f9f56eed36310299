#include "granjump/uncertainty/distribution.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_randist.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <fmt/format.h>

#include "granjump/core/errors.h"

namespace granjump {

const char* to_string(DistributionKind kind) {
  switch (kind) {
    case DistributionKind::fixed: return "fixed";
    case DistributionKind::normal: return "normal";
    case DistributionKind::lognormal: return "lognormal";
    case DistributionKind::uniform: return "uniform";
    case DistributionKind::triangular: return "triangular";
    case DistributionKind::pert: return "pert";
  }
  return "?";
}

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double u_floor = 1e-16;

// Standard-normal CDF of the law's own variable: (x - mean)/sd for normal, (ln x - mu)/sigma for lognormal.
double standardised(const Distribution& d, double x) {
  if (d.kind == DistributionKind::normal) return (x - d.a) / d.b;
  if (x <= 0) return -inf;
  return (std::log(x) - d.a) / d.b;
}
}  // namespace

Distribution Distribution::constant(double value) {
  Distribution d;
  d.kind = DistributionKind::fixed, d.a = value, d.lo = value, d.hi = value;
  return d;
}

Distribution Distribution::normal(double mean, double sd) {
  Distribution d;
  d.kind = DistributionKind::normal, d.a = mean, d.b = sd;
  d.finalize();
  return d;
}

Distribution Distribution::lognormal_median(double median, double sigma_log) {
  Distribution d;
  d.kind = DistributionKind::lognormal, d.a = median > 0 ? std::log(median) : -inf, d.b = sigma_log, d.lo = 0;
  d.finalize();
  return d;
}

// mean = exp(mu + sigma^2/2), cv^2 = exp(sigma^2) - 1.
Distribution Distribution::lognormal_mean_cv(double mean, double cv) {
  const double s2 = std::log1p(cv * cv);
  return lognormal_median(mean > 0 ? mean * std::exp(-0.5 * s2) : mean, std::sqrt(s2));
}

Distribution Distribution::uniform(double min, double max) {
  Distribution d;
  d.kind = DistributionKind::uniform, d.lo = min, d.hi = max;
  return d;
}

Distribution Distribution::triangular(double min, double mode, double max) {
  Distribution d;
  d.kind = DistributionKind::triangular, d.lo = min, d.a = mode, d.hi = max;
  return d;
}

// PERT: min + (max - min) Beta(alpha, beta), alpha = 1 + 4 (mode - min)/(max - min), beta = 1 + 4 (max - mode)/(max - min).
Distribution Distribution::pert(double min, double mode, double max) {
  Distribution d;
  d.kind = DistributionKind::pert, d.lo = min, d.a = mode, d.hi = max;
  d.finalize();
  return d;
}

Distribution Distribution::truncate(double min, double max) const {
  Distribution d = *this;
  d.lo = std::max(d.lo, min), d.hi = std::min(d.hi, max);
  d.truncated = true;
  d.finalize();
  return d;
}

void Distribution::finalize() {
  if (kind == DistributionKind::normal || kind == DistributionKind::lognormal) {
    if (!(b > 0) || !std::isfinite(a)) return;  // validate() reports it
    cdf_lo = std::isfinite(lo) || (kind == DistributionKind::lognormal && lo > 0)
                 ? gsl_cdf_ugaussian_P(standardised(*this, lo)) : 0.0;
    cdf_hi = std::isfinite(hi) ? gsl_cdf_ugaussian_P(standardised(*this, hi)) : 1.0;
  }
  if (kind == DistributionKind::pert && hi > lo) {
    shape_alpha = 1 + 4 * (a - lo) / (hi - lo);
    shape_beta = 1 + 4 * (hi - a) / (hi - lo);
  }
}

void Distribution::validate(const std::string& what) const {
  auto fail = [&](const std::string& why) { throw InputError(fmt::format("{}: {} ({})", what, why, describe())); };
  auto finite = [](double v) { return std::isfinite(v); };
  switch (kind) {
    case DistributionKind::fixed:
      if (!finite(a)) fail("value must be finite");
      return;
    case DistributionKind::normal:
      if (!finite(a) || !finite(b) || !(b > 0)) fail("expected a finite mean and sd > 0");
      break;
    case DistributionKind::lognormal:
      if (!finite(a) || !finite(b) || !(b > 0)) fail("expected median > 0 (or mean > 0) and sigma > 0 (or cv > 0)");
      break;
    case DistributionKind::uniform:
      if (!finite(lo) || !finite(hi) || !(lo < hi)) fail("expected finite min < max");
      return;
    case DistributionKind::triangular:
    case DistributionKind::pert:
      if (!finite(lo) || !finite(hi) || !finite(a) || !(lo < hi) || !(lo <= a && a <= hi))
        fail("expected finite min <= mode <= max with min < max");
      return;
  }
  if (truncated) {
    if (std::isnan(lo) || std::isnan(hi) || !(lo < hi)) fail("truncation bounds need min < max");
    if (!(cdf_hi - cdf_lo > 1e-12)) fail("the truncation interval [min, max] holds no probability");
  }
}

double Distribution::quantile(double u) const noexcept {
  u = std::clamp(u, u_floor, 1.0 - u_floor);
  switch (kind) {
    case DistributionKind::fixed: return a;
    case DistributionKind::normal: {
      const double v = cdf_lo + u * (cdf_hi - cdf_lo);
      return std::clamp(a + b * gsl_cdf_ugaussian_Pinv(v), lo, hi);
    }
    case DistributionKind::lognormal: {
      const double v = cdf_lo + u * (cdf_hi - cdf_lo);
      return std::clamp(std::exp(a + b * gsl_cdf_ugaussian_Pinv(v)), lo, hi);
    }
    case DistributionKind::uniform: return lo + u * (hi - lo);
    case DistributionKind::triangular: {
      // F(mode) = (mode - min)/(max - min); invert each quadratic branch.
      const double w = hi - lo, fc = (a - lo) / w;
      return u < fc ? lo + std::sqrt(u * w * (a - lo)) : hi - std::sqrt((1 - u) * w * (hi - a));
    }
    case DistributionKind::pert: return lo + (hi - lo) * gsl_cdf_beta_Pinv(u, shape_alpha, shape_beta);
  }
  return a;
}

void Distribution::quantiles(const double* u, double* x, std::size_t n) const noexcept {
  auto unit = [](double v) { return std::clamp(v, u_floor, 1.0 - u_floor); };
  switch (kind) {
    case DistributionKind::fixed:
      for (std::size_t i = 0; i < n; ++i) x[i] = a;
      return;
    case DistributionKind::uniform:
      for (std::size_t i = 0; i < n; ++i) x[i] = lo + unit(u[i]) * (hi - lo);
      return;
    case DistributionKind::normal:
      for (std::size_t i = 0; i < n; ++i)
        x[i] = std::clamp(a + b * gsl_cdf_ugaussian_Pinv(cdf_lo + unit(u[i]) * (cdf_hi - cdf_lo)), lo, hi);
      return;
    case DistributionKind::lognormal:
      for (std::size_t i = 0; i < n; ++i)
        x[i] = std::clamp(std::exp(a + b * gsl_cdf_ugaussian_Pinv(cdf_lo + unit(u[i]) * (cdf_hi - cdf_lo))), lo, hi);
      return;
    case DistributionKind::triangular: {
      // quantile()'s expressions, with the constants of the law hoisted.
      const double w = hi - lo, fc = (a - lo) / w, left = a - lo, right = hi - a;
      for (std::size_t i = 0; i < n; ++i) {
        const double v = unit(u[i]);
        x[i] = v < fc ? lo + std::sqrt(v * w * left) : hi - std::sqrt((1 - v) * w * right);
      }
      return;
    }
    case DistributionKind::pert:
      for (std::size_t i = 0; i < n; ++i) x[i] = quantile(u[i]);
      return;
  }
}

void Distribution::quantiles_of_scores(const double* z, double* x, std::size_t n) const noexcept {
  if (kind == DistributionKind::normal && !truncated) {
    for (std::size_t i = 0; i < n; ++i) x[i] = a + b * z[i];
  } else if (kind == DistributionKind::lognormal && !truncated) {
    for (std::size_t i = 0; i < n; ++i) x[i] = std::exp(a + b * z[i]);
  } else {
    for (std::size_t i = 0; i < n; ++i) x[i] = quantile(gsl_cdf_ugaussian_P(z[i]));
  }
}

double Distribution::mean() const {
  switch (kind) {
    case DistributionKind::fixed: return a;
    case DistributionKind::normal: {
      if (!truncated) return a;
      const double al = standardised(*this, lo), be = standardised(*this, hi);
      return a + b * (gsl_ran_ugaussian_pdf(al) - gsl_ran_ugaussian_pdf(be)) / (cdf_hi - cdf_lo);
    }
    case DistributionKind::lognormal: {
      // E[X] = e^(mu + s^2/2) [Phi(beta - s) - Phi(alpha - s)] / Z
      const double al = standardised(*this, lo), be = standardised(*this, hi);
      const double z = truncated ? (gsl_cdf_ugaussian_P(be - b) - gsl_cdf_ugaussian_P(al - b)) / (cdf_hi - cdf_lo) : 1.0;
      return std::exp(a + 0.5 * b * b) * z;
    }
    case DistributionKind::uniform: return 0.5 * (lo + hi);
    case DistributionKind::triangular: return (lo + a + hi) / 3.0;
    case DistributionKind::pert: return lo + (hi - lo) * shape_alpha / (shape_alpha + shape_beta);
  }
  return a;
}

double Distribution::variance() const {
  switch (kind) {
    case DistributionKind::fixed: return 0;
    case DistributionKind::normal: {
      if (!truncated) return b * b;
      const double al = standardised(*this, lo), be = standardised(*this, hi), z = cdf_hi - cdf_lo;
      const double pa = gsl_ran_ugaussian_pdf(al), pb = gsl_ran_ugaussian_pdf(be);
      const double ta = std::isfinite(al) ? al * pa : 0.0, tb = std::isfinite(be) ? be * pb : 0.0;
      const double m = (pa - pb) / z;
      return b * b * (1 + (ta - tb) / z - m * m);
    }
    case DistributionKind::lognormal: {
      const double al = standardised(*this, lo), be = standardised(*this, hi);
      auto moment = [&](double k) {
        const double z = truncated ? (gsl_cdf_ugaussian_P(be - k * b) - gsl_cdf_ugaussian_P(al - k * b)) /
                                         (cdf_hi - cdf_lo)
                                   : 1.0;
        return std::exp(k * a + 0.5 * k * k * b * b) * z;
      };
      const double m1 = moment(1);
      return moment(2) - m1 * m1;
    }
    case DistributionKind::uniform: return (hi - lo) * (hi - lo) / 12.0;
    case DistributionKind::triangular:
      return (lo * lo + a * a + hi * hi - lo * a - lo * hi - a * hi) / 18.0;
    case DistributionKind::pert: {
      const double s = shape_alpha + shape_beta;
      return (hi - lo) * (hi - lo) * shape_alpha * shape_beta / (s * s * (s + 1));
    }
  }
  return 0;
}

std::string Distribution::describe() const {
  std::string bounds;
  if (truncated) bounds = fmt::format(", truncated to [{:g}, {:g}]", lo, hi);
  switch (kind) {
    case DistributionKind::fixed: return fmt::format("fixed {:g}", a);
    case DistributionKind::normal: return fmt::format("normal(mean {:g}, sd {:g}{})", a, b, bounds);
    case DistributionKind::lognormal: return fmt::format("lognormal(median {:g}, sigma {:g}{})", std::exp(a), b, bounds);
    case DistributionKind::uniform: return fmt::format("uniform(min {:g}, max {:g})", lo, hi);
    case DistributionKind::triangular: return fmt::format("triangular(min {:g}, mode {:g}, max {:g})", lo, a, hi);
    case DistributionKind::pert: return fmt::format("pert(min {:g}, mode {:g}, max {:g})", lo, a, hi);
  }
  return "?";
}

}  // namespace granjump
