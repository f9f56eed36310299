#include "granjump/uncertainty/distribution.h"

#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "granjump/core/errors.h"

using namespace granjump;

namespace {
// Mean and variance by the midpoint rule on the quantile function: E[X] = int_0^1 F^-1(u) du.
std::pair<double, double> moments_by_quadrature(const Distribution& d, int k = 50000) {
  double s = 0, ss = 0;
  for (int i = 0; i < k; ++i) {
    const double x = d.quantile((i + 0.5) / k);
    s += x, ss += x * x;
  }
  const double m = s / k;
  return {m, ss / k - m * m};
}
}  // namespace

TEST(Distribution, NormalQuantilesAreMeanPlusZSd) {
  const auto d = Distribution::normal(14, 2);
  EXPECT_NEAR(d.quantile(0.5), 14, 1e-12);
  EXPECT_NEAR(d.quantile(0.8413447460685429), 16, 1e-9);  // Phi(1)
  EXPECT_NEAR(d.quantile(0.975), 14 + 2 * 1.959963984540054, 1e-9);
}

TEST(Distribution, LognormalMedianAndMeanCv) {
  const auto d = Distribution::lognormal_median(1.2, 0.2);
  EXPECT_NEAR(d.quantile(0.5), 1.2, 1e-12);
  EXPECT_NEAR(d.mean(), 1.2 * std::exp(0.02), 1e-12);
  const auto e = Distribution::lognormal_mean_cv(3.0, 0.5);
  EXPECT_NEAR(e.mean(), 3.0, 1e-12);
  EXPECT_NEAR(std::sqrt(e.variance()) / e.mean(), 0.5, 1e-12);
}

TEST(Distribution, TriangularInverseIsClosedForm) {
  const auto d = Distribution::triangular(0, 1, 4);  // F(mode) = 1/4
  EXPECT_NEAR(d.quantile(0.25), 1.0, 1e-12);
  EXPECT_NEAR(d.quantile(0.01), std::sqrt(0.01 * 4 * 1), 1e-12);        // F(x) = x^2/(w (c - a))
  EXPECT_NEAR(d.quantile(0.99), 4 - std::sqrt(0.01 * 4 * 3), 1e-12);    // 1 - F = (b - x)^2/(w (b - c))
  EXPECT_NEAR(d.mean(), 5.0 / 3.0, 1e-12);
}

TEST(Distribution, PertIsASymmetricBetaAroundAMidMode) {
  const auto d = Distribution::pert(0, 5, 10);  // alpha = beta = 3
  EXPECT_NEAR(d.quantile(0.5), 5, 1e-9);
  EXPECT_NEAR(d.mean(), 5, 1e-12);
  EXPECT_NEAR(d.variance(), 100 * 9.0 / (36 * 7), 1e-12);
  // The extreme clamped probabilities still converge.
  EXPECT_GE(d.quantile(1e-16), 0.0);
  EXPECT_LE(d.quantile(1 - 1e-16), 10.0);
}

TEST(Distribution, AnalyticMomentsMatchQuadrature) {
  const Distribution cases[] = {
      Distribution::normal(14, 2).truncate(12, 1.0 / 0.0),
      Distribution::normal(0, 1).truncate(-1, 2),
      Distribution::lognormal_median(1.2, 0.3).truncate(1.0, 2.0),
      Distribution::lognormal_median(1.2, 0.3),
      Distribution::uniform(0.3, 0.4),
      Distribution::triangular(0.35, 0.45, 0.55),
      Distribution::pert(0, 1, 5),
  };
  for (const auto& d : cases) {
    const auto [m, v] = moments_by_quadrature(d);
    EXPECT_NEAR(d.mean(), m, 1e-5 * (1 + std::fabs(m))) << d.describe();
    EXPECT_NEAR(d.variance(), v, 1e-3 * v) << d.describe();
  }
}

TEST(Distribution, TruncationKeepsSamplesInsideTheBounds) {
  const auto d = Distribution::normal(14, 2).truncate(4, 15);
  EXPECT_GE(d.quantile(0), 4.0);
  EXPECT_LE(d.quantile(1), 15.0);
  EXPECT_LT(d.quantile(0.5), 14.0);  // the upper tail was cut
}

TEST(Distribution, InvalidParametersAreInputErrors) {
  EXPECT_THROW(Distribution::normal(1, 0).validate("k"), InputError);
  EXPECT_THROW(Distribution::lognormal_median(-1, 0.2).validate("k"), InputError);
  EXPECT_THROW(Distribution::uniform(2, 1).validate("k"), InputError);
  EXPECT_THROW(Distribution::triangular(0, 2, 1).validate("k"), InputError);
  EXPECT_THROW(Distribution::pert(0, -1, 1).validate("k"), InputError);
  EXPECT_THROW(Distribution::normal(0, 1).truncate(50, 60).validate("k"), InputError);  // no mass
  try {
    Distribution::normal(1, -2).validate("spec.toml: key 'u'");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("spec.toml: key 'u'"), std::string::npos);
  }
}

TEST(Distribution, QuantilesOfNormalScoresAreTheQuantilesOfTheirProbabilities) {
  // x = F^-1(Phi(z)): the closed forms (normal, lognormal) against GSL's Phi and the inverse CDF.
  const Distribution cases[] = {Distribution::uniform(-1, 3),
                                Distribution::normal(14, 2),
                                Distribution::normal(14, 2).truncate(4, 1.0 / 0.0),
                                Distribution::lognormal_median(1.2, 0.2),
                                Distribution::lognormal_median(1.2, 0.2).truncate(0.5, 3),
                                Distribution::triangular(0.35, 0.45, 0.55)};
  std::vector<double> z;
  // |z| <= 4.5: further out Phi(z) rounds near 1 and the reference, not the closed form, loses digits.
  for (int i = -45; i <= 45; ++i) z.push_back(i / 10.0 + 1e-3);
  for (const auto& d : cases) {
    std::vector<double> x(z.size());
    d.quantiles_of_scores(z.data(), x.data(), z.size());
    for (std::size_t i = 0; i < z.size(); ++i) {
      const double expected = d.quantile(gsl_cdf_ugaussian_P(z[i]));
      EXPECT_NEAR(x[i], expected, 1e-9 * std::abs(expected) + 1e-12) << d.describe() << " z = " << z[i];
    }
  }
  // The untruncated closed forms exactly.
  const double zz[] = {-1.5, 0.0, 2.0};
  double x[3];
  Distribution::normal(14, 2).quantiles_of_scores(zz, x, 3);
  EXPECT_EQ(x[0], 11.0);
  EXPECT_EQ(x[1], 14.0);
  EXPECT_EQ(x[2], 18.0);
  Distribution::lognormal_median(1.2, 0.2).quantiles_of_scores(zz, x, 3);
  EXPECT_DOUBLE_EQ(x[1], 1.2);
  EXPECT_DOUBLE_EQ(x[2], 1.2 * std::exp(0.4));
}

TEST(Distribution, ColumnQuantilesEqualTheScalarOnesBitForBit) {
  const Distribution cases[] = {Distribution::constant(2.5),
                                Distribution::uniform(-1, 3),
                                Distribution::normal(14, 2),
                                Distribution::normal(14, 2).truncate(4, 1.0 / 0.0),
                                Distribution::lognormal_median(1.2, 0.2),
                                Distribution::lognormal_median(1.2, 0.2).truncate(0.5, 3),
                                Distribution::triangular(0.35, 0.45, 0.55),
                                Distribution::pert(0, 2, 10)};
  std::vector<double> u{0.0, 1e-300, 1e-17, 1e-9, 0.001, 0.25, 0.5, 0.75, 0.999, 1 - 1e-12, 1.0};
  for (int i = 1; i < 200; ++i) u.push_back(i / 200.0 + 1e-4);
  for (const auto& d : cases) {
    std::vector<double> x(u.size());
    d.quantiles(u.data(), x.data(), u.size());
    for (std::size_t i = 0; i < u.size(); ++i) EXPECT_EQ(x[i], d.quantile(u[i])) << d.describe() << " u = " << u[i];
  }
}
