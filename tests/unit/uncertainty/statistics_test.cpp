#include "granjump/uncertainty/statistics.h"
#include "granjump/uncertainty/sampling.h"

#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

using namespace granjump;

TEST(Statistics, SelectionMatchesAFullSort) {
  std::mt19937_64 g(7);
  std::normal_distribution<double> nd;
  std::vector<double> v(10001);
  for (auto& x : v) x = nd(g);
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  const std::vector<std::size_t> ranks{9999, 0, 5000, 500, 5000, 10000, 1};
  const auto got = select_order_statistics(v, ranks);
  for (std::size_t i = 0; i < ranks.size(); ++i) EXPECT_EQ(got[i], sorted[ranks[i]]);
}

TEST(Statistics, QuantileRankIsTheInverseEmpiricalCdf) {
  EXPECT_EQ(quantile_rank(100, 0.95), 94u);  // X_(95), 1-based
  EXPECT_EQ(quantile_rank(100, 0.951), 95u);
  EXPECT_EQ(quantile_rank(10, 1e-9), 0u);
}

TEST(Statistics, OrderStatisticIntervalIsTheTightestBinomialOne) {
  // n = 100, median, 95 %: the textbook ranks are X_(40) and X_(61) (1-based).
  const auto [l, u] = order_statistic_interval(100, 0.5, 0.95);
  EXPECT_EQ(l, 39u);
  EXPECT_EQ(u, 60u);
  // Coverage P(l <= B < u) >= 0.95 with B ~ Bin(n, p), for 1-based l, u.
  for (double p : {0.05, 0.5, 0.95, 0.99}) {
    const unsigned n = 2000;
    const auto [lo, hi] = order_statistic_interval(n, p, 0.95);
    const double below = lo == 0 ? 0.0 : gsl_cdf_binomial_P(static_cast<unsigned>(lo), p, n);  // P(B <= l - 1)
    const double above = 1.0 - gsl_cdf_binomial_P(static_cast<unsigned>(hi), p, n);            // P(B >= u)
    EXPECT_LE(below, 0.025) << p;
    EXPECT_LE(above, 0.025) << p;
    EXPECT_GT(gsl_cdf_binomial_P(static_cast<unsigned>(lo + 1), p, n), 0.025) << p;  // one rank up would fail
  }
}

TEST(Statistics, ClopperPearsonLimits) {
  // k = 0: upper = 1 - (a/2)^(1/n); k = n: lower = (a/2)^(1/n).
  const Interval z = clopper_pearson(0, 10, 0.95);
  EXPECT_EQ(z.lo, 0.0);
  EXPECT_NEAR(z.hi, 1 - std::pow(0.025, 0.1), 1e-9);
  const Interval f = clopper_pearson(10, 10, 0.95);
  EXPECT_NEAR(f.lo, std::pow(0.025, 0.1), 1e-9);
  EXPECT_EQ(f.hi, 1.0);
  // Large n: close to the normal approximation.
  const Interval big = clopper_pearson(50000, 1000000, 0.95);
  const double se = std::sqrt(0.05 * 0.95 / 1e6);
  EXPECT_NEAR(big.lo, 0.05 - 1.96 * se, 0.02 * se);
  EXPECT_NEAR(big.hi, 0.05 + 1.96 * se, 0.02 * se);
}

TEST(Statistics, ReplicateIntervalIsStudentT) {
  const std::vector<double> e{1, 2, 3, 4};  // sd = 1.2910, t_{0.975,3} = 3.1824
  const Interval iv = replicate_interval(e, 2.5, 0.95);
  EXPECT_NEAR(iv.hi - 2.5, 3.182446305284263 * std::sqrt(5.0 / 3.0) / 2.0, 1e-9);
  EXPECT_NEAR(2.5 - iv.lo, iv.hi - 2.5, 1e-12);
}

TEST(Statistics, SegmentedOrderStatisticsMatchFullSorts) {
  // Segments of unequal size, some values masked by status, ties, a far outlier (most values in one
  // bucket), constant data, and an infinite value (the copy-and-select fallback): every wanted rank,
  // per segment and pooled, equals the full sort of the kept values.
  std::mt19937_64 g(11);
  std::lognormal_distribution<double> ln(0.0, 0.5);
  std::uniform_int_distribution<int> tie(0, 20);
  for (int kind = 0; kind < 4; ++kind) {
    const std::vector<std::size_t> off{0, 5000, 5001, 12000, 20000};
    std::vector<double> x(off.back());
    std::vector<std::uint8_t> st(x.size(), 0);
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i] = kind == 2 ? 3.25 : (i % 3 == 0 ? tie(g) * 0.5 : ln(g));
      if (i % 7 == 0) st[i] = 1;
    }
    if (kind == 1) x[17] = 1e12;
    if (kind == 3) x[17] = std::numeric_limits<double>::infinity();
    std::vector<std::vector<double>> kept(off.size() - 1);
    std::vector<double> all;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t s = 0; s + 1 < off.size(); ++s)
      for (std::size_t i = off[s]; i < off[s + 1]; ++i)
        if (!st[i]) kept[s].push_back(x[i]), all.push_back(x[i]), lo = std::min(lo, x[i]), hi = std::max(hi, x[i]);
    std::vector<std::vector<std::size_t>> seg_ranks(kept.size());
    for (std::size_t s = 0; s < kept.size(); ++s)
      for (double p : {0.001, 0.05, 0.5, 0.95, 0.999}) seg_ranks[s].push_back(quantile_rank(kept[s].size(), p));
    seg_ranks[1].clear();  // a segment that wants nothing (here: one value, masked or not)
    const std::vector<std::size_t> pooled{0, 1, quantile_rank(all.size(), 0.5), all.size() - 2, all.size() - 1, 7, 7};
    const auto got = segmented_order_statistics(x.data(), st.data(), off, seg_ranks, pooled, lo, hi);
    for (std::size_t s = 0; s < kept.size(); ++s) {
      std::sort(kept[s].begin(), kept[s].end());
      ASSERT_EQ(got.segment[s].size(), seg_ranks[s].size());
      for (std::size_t k = 0; k < seg_ranks[s].size(); ++k)
        EXPECT_EQ(got.segment[s][k], kept[s][seg_ranks[s][k]]) << "kind " << kind << " segment " << s << " rank " << k;
    }
    std::sort(all.begin(), all.end());
    ASSERT_EQ(got.pooled.size(), pooled.size());
    for (std::size_t k = 0; k < pooled.size(); ++k) EXPECT_EQ(got.pooled[k], all[pooled[k]]) << "kind " << kind;
  }
}

TEST(Statistics, MergedBlockMomentsEqualTheWholeSetsMoments) {
  // Values 1..1000 with every 7th marked invalid, cut into uneven blocks and merged (Chan et al. 1979):
  // the kept values' count, mean, sum of squared deviations, min and max, computed here directly.
  std::vector<double> x(1000);
  std::vector<std::uint8_t> st(1000, 0);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 1.0 + static_cast<double>(i), st[i] = i % 7 == 3 ? 2 : 0;
  double n = 0, sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!st[i]) n += 1, sum += x[i];
  const double mean = sum / n;
  double m2 = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!st[i]) m2 += (x[i] - mean) * (x[i] - mean);
  RunningMoments all;
  for (std::size_t b = 0, len = 1; b < x.size(); b += len, len = len * 3 % 97 + 1)
    all.merge(RunningMoments::of(x.data() + b, st.data() + b, std::min(len, x.size() - b)));
  EXPECT_EQ(static_cast<double>(all.n), n);
  EXPECT_NEAR(all.mean, mean, 1e-12 * mean);
  EXPECT_NEAR(all.m2, m2, 1e-12 * m2);
  EXPECT_EQ(all.min, 1.0);
  EXPECT_EQ(all.max, 1000.0);
  // Constant data: the mean exactly, no spread at all; a block with no kept value changes nothing.
  std::vector<double> c(300, 0.1);
  std::vector<std::uint8_t> ok(300, 0), none(300, 1);
  RunningMoments k = RunningMoments::of(c.data(), ok.data(), 100);
  k.merge(RunningMoments::of(c.data(), none.data(), 300));
  k.merge(RunningMoments::of(c.data(), ok.data(), 200));
  EXPECT_EQ(k.n, 300u);
  EXPECT_EQ(k.mean, 0.1);
  EXPECT_EQ(k.m2, 0.0);
}
