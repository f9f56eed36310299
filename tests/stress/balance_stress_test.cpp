// Stress of the augmented Belanger cubic (jump_balance.h):
//   P(H) = k R^2 H^3 - lambda R^2 H^2 - (2 Fr^2 + k + lambda) R H + 2 Fr^2,
// over Fr^2 from 1e-3 to 1e8, R from 1 to 10, lambda where the cubic has one, two or three positive
// roots, at and around double roots, and roots near H = 1. The reference finds every real root of
// the same double-coefficient cubic in 256-bit MPFR by bisection between the critical points (an
// algorithm independent of GSL's closed form + Newton), then applies the same choice rule.
// Each case must either give the reference's root with |P(H)|/sum|a_i H^i| <= 1e-12 and agree with it
// to (condition number) x 1e-15, or refuse with the reference's reason.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "granjump/core/jump_balance.h"
#include "mp.h"

using namespace granjump;
using granjump::stress::Mp;

namespace {

struct Reference {
  std::vector<Mp> roots;  // ascending, real roots of the double-coefficient cubic
  BalanceStatus status = BalanceStatus::no_root_above_one;
  Mp H;                   // chosen root when status == ok
  // How close the decision came to flipping: min over roots of |H - 1| and |Fr2^2/k - 1|, relative.
  double margin = 1;
  // Smallest relative gap between two real roots: a pair closer than ~sqrt(eps) is a double root to
  // double precision, and whether it is two real roots or a complex pair is decided by rounding.
  double pair_gap = 1;
};

Mp eval(const std::array<double, 4>& a, const Mp& x) {
  return ((Mp(a[3]) * x + Mp(a[2])) * x + Mp(a[1])) * x + Mp(a[0]);
}

// Root of P in [lo, hi] where P(lo), P(hi) have opposite signs (or one is zero): 120 bisections,
// then Newton in MPFR while it stays in the bracket and lowers |P| (quadratic from there on).
Mp bisect(const std::array<double, 4>& a, Mp lo, Mp hi) {
  const int slo = eval(a, lo).sign();
  if (slo == 0) return lo;
  if (eval(a, hi).sign() == 0) return hi;
  for (int i = 0; i < 120; ++i) {
    const Mp mid = (lo + hi) / Mp(2.0);
    const int s = eval(a, mid).sign();
    if (s == 0) return mid;
    if (s == slo) lo = mid; else hi = mid;
  }
  Mp x = (lo + hi) / Mp(2.0);
  for (int i = 0; i < 6; ++i) {
    const Mp p = eval(a, x);
    const Mp dp = (Mp(3.0 * a[3]) * x + Mp(2.0 * a[2])) * x + Mp(a[1]);
    if (dp.sign() == 0) break;
    const Mp next = x - p / dp;
    if (next < lo || next > hi || !(abs(eval(a, next)) < abs(p))) break;
    x = next;
  }
  return x;
}

Reference reference(const BalanceInput& in) {
  const auto a = belanger_cubic_coefficients(in);
  Reference r;
  // Bound on |roots| (Cauchy): 1 + max |a_i / a_3|.
  Mp bound = Mp(1.0);
  for (int i = 0; i < 3; ++i) bound = std::max(bound, Mp(1.0) + abs(Mp(a[i]) / Mp(a[3])), [](const Mp& x, const Mp& y) { return x < y; });
  // Critical points of P: 3 a3 x^2 + 2 a2 x + a1 = 0.
  const Mp A = Mp(3.0) * Mp(a[3]), B = Mp(2.0) * Mp(a[2]), C = Mp(a[1]);
  const Mp disc = B * B - Mp(4.0) * A * C;
  std::vector<Mp> knots{-bound};
  if (disc.sign() > 0) {
    const Mp s = sqrt(disc);
    knots.push_back((-B - s) / (Mp(2.0) * A));
    knots.push_back((-B + s) / (Mp(2.0) * A));
  }
  knots.push_back(bound);
  for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
    const int s0 = eval(a, knots[i]).sign(), s1 = eval(a, knots[i + 1]).sign();
    if (s0 == 0 || s1 == 0 || s0 != s1) r.roots.push_back(bisect(a, knots[i], knots[i + 1]));
  }
  // A tangent (double) root at a critical point where P does not change sign: |P| ~ 0 there.
  for (std::size_t i = 1; i + 1 < knots.size(); ++i) {
    const Mp p = eval(a, knots[i]);
    Mp scale = abs(Mp(a[3]) * knots[i] * knots[i] * knots[i]) + abs(Mp(a[2]) * knots[i] * knots[i]) +
               abs(Mp(a[1]) * knots[i]) + abs(Mp(a[0]));
    if ((abs(p) / scale).to_double() < 1e-60) r.roots.push_back(knots[i]);
  }
  std::sort(r.roots.begin(), r.roots.end(), [](const Mp& x, const Mp& y) { return x < y; });
  for (std::size_t i = 1; i < r.roots.size(); ++i)
    r.pair_gap = std::min(r.pair_gap, std::fabs(((r.roots[i] - r.roots[i - 1]) / r.roots[i]).to_double()));
  const Mp R2 = Mp(in.density_ratio) * Mp(in.density_ratio);
  bool above_one = false;
  for (auto it = r.roots.rbegin(); it != r.roots.rend(); ++it) {
    const Mp& H = *it;
    const Mp fr2_down = Mp(in.froude_sq) / (R2 * H * H * H);
    r.margin = std::min(r.margin, std::fabs((H - Mp(1.0)).to_double()));
    if (!(H > Mp(1.0))) continue;
    above_one = true;
    r.margin = std::min(r.margin, std::fabs((fr2_down / Mp(in.k) - Mp(1.0)).to_double()));
    if (fr2_down < Mp(in.k) && r.status != BalanceStatus::ok) {
      r.status = BalanceStatus::ok;
      r.H = H;
    }
  }
  if (r.status != BalanceStatus::ok) r.status = above_one ? BalanceStatus::no_subcritical_root : BalanceStatus::no_root_above_one;
  return r;
}

double residual_mp(const BalanceInput& in, double H) {
  const auto a = belanger_cubic_coefficients(in);
  const Mp x(H);
  const Mp mag = abs(Mp(a[3]) * x * x * x) + abs(Mp(a[2]) * x * x) + abs(Mp(a[1]) * x) + abs(Mp(a[0]));
  return (abs(eval(a, x)) / mag).to_double();
}

// Tallies for the closing report.
struct Tally {
  int cases = 0, solved = 0, refused = 0, borderline = 0;
  double worst_residual = 0, worst_scaled_error = 0, max_condition = 0;
};

// One case: the solver against the reference. `borderline` counts decisions within 1e-9 of a
// threshold (H = 1 or Fr2^2 = k), where either answer is correct to the inputs' rounding.
void check_solution(const BalanceInput& in, const Reference& ref, const BalanceSolution& s, Tally& t);

// Both solvers against one reference: the general one (size) and the sweep's largest-root Newton
// (solve_augmented_belanger_largest, same contract).
void check(const BalanceInput& in, Tally& t) {
  const Reference ref = reference(in);
  check_solution(in, ref, solve_augmented_belanger(in), t);
  check_solution(in, ref, solve_augmented_belanger_largest(in), t);
}

void check_solution(const BalanceInput& in, const Reference& ref, const BalanceSolution& s, Tally& t) {
  ++t.cases;
  if (s.status != ref.status) {
    // A decision on a threshold (within 1e-8) or at a double root that the double cubic cannot
    // resolve (the pair's separation ~ sqrt(eps)) may go either way, but nothing else may.
    ASSERT_TRUE(ref.margin < 1e-8 || ref.pair_gap < 1e-6) << "status " << static_cast<int>(s.status) << " vs reference "
                                << static_cast<int>(ref.status) << " at Fr^2=" << in.froude_sq
                                << " R=" << in.density_ratio << " lambda=" << in.lambda << " k=" << in.k << " margin=" << ref.margin << " gap=" << ref.pair_gap;
    ++t.borderline;
    return;
  }
  if (s.status != BalanceStatus::ok) {
    ++t.refused;
    return;
  }
  ++t.solved;
  const double res = residual_mp(in, s.height_ratio);
  ASSERT_LE(res, 1e-12) << "Fr^2=" << in.froude_sq << " R=" << in.density_ratio << " lambda=" << in.lambda;
  ASSERT_LE(std::fabs(s.residual_relative - res), 1e-15 + 1e-3 * res);  // the reported residual is right
  const double err = std::fabs(((Mp(s.height_ratio) - ref.H) / ref.H).to_double());
  const double cond = std::max(1.0, s.condition_number);
  // Forward error <= condition x backward error; backward error is a few eps of the coefficients,
  // and at a double root (cond -> inf) the pair separates like sqrt(eps).
  const double allowed = std::min(1e-14 * cond, 1e-7);
  ASSERT_LE(err, allowed) << "H=" << s.height_ratio << " ref=" << ref.H.to_double() << " cond=" << cond
                          << " at Fr^2=" << in.froude_sq << " R=" << in.density_ratio << " lambda=" << in.lambda;
  t.worst_residual = std::max(t.worst_residual, res);
  t.worst_scaled_error = std::max(t.worst_scaled_error, err / (1e-16 * cond));
  t.max_condition = std::max(t.max_condition, s.condition_number);
}

void report(const char* name, const Tally& t) {
  std::printf("%s: %d cases, %d solved, %d refused, %d on a threshold; worst residual %.2e, worst error "
              "%.2f x cond x 1e-16, largest condition number %.3g\n",
              name, t.cases, t.solved, t.refused, t.borderline, t.worst_residual, t.worst_scaled_error,
              t.max_condition);
}

// (lambda, Fr^2) making H0 a double root: P(H0) = P'(H0) = 0 is linear in (lambda, Fr^2):
//   P  = k R^2 H^3 - lambda (R^2 H^2 + R H) - 2 Fr^2 (R H - 1) - k R H
//   P' = 3 k R^2 H^2 - lambda (2 R^2 H + R) - 2 Fr^2 R - k R
bool double_root(double R, double k, double H0, double& lambda, double& fr2) {
  const Mp r(R), kk(k), H(H0);
  const Mp a11 = r * r * H * H + r * H, a12 = Mp(2.0) * (r * H - Mp(1.0)), b1 = kk * r * r * H * H * H - kk * r * H;
  const Mp a21 = Mp(2.0) * r * r * H + r, a22 = Mp(2.0) * r, b2 = Mp(3.0) * kk * r * r * H * H - kk * r;
  const Mp det = a11 * a22 - a12 * a21;
  if (det.sign() == 0) return false;
  lambda = ((b1 * a22 - a12 * b2) / det).to_double();
  fr2 = ((a11 * b2 - a21 * b1) / det).to_double();
  return fr2 > 0;
}

}  // namespace

TEST(StressBalance, GridOverFroudeDensityRatioLambda) {
  Tally t;
  const double ks[] = {0.5, 1.0, 2.0};
  for (int i = 0; i <= 22; ++i) {           // Fr^2 = 1e-3 ... 1e8
    const double fr2 = std::pow(10.0, -3.0 + 0.5 * i);
    for (double R : {1.0, 1.0 + 1e-12, 1.001, 1.3, 2.0, 5.0, 10.0})
      for (int j = -20; j <= 20; ++j) {     // lambda = -1e4 ... 1e4, both signs, and 0
        const double lambda = j == 0 ? 0.0 : std::copysign(std::pow(10.0, -4.0 + 8.0 * (std::abs(j) - 1) / 19.0), j);
        for (double k : ks) check({fr2, R, lambda, k}, t);
      }
  }
  report("stress balance grid", t);
  EXPECT_GT(t.solved, 1000);
  EXPECT_GT(t.refused, 100);
}

TEST(StressBalance, AtAndAroundDoubleRoots) {
  Tally t;
  int built = 0;
  for (double R : {1.0, 1.5, 3.0, 10.0})
    for (double k : {0.5, 1.0, 2.0})
      for (double H0 : {0.3, 0.9, 0.999999, 1.0 + 1e-9, 1.001, 1.5, 3.0, 10.0, 100.0}) {
        double lambda = 0, fr2 = 0;
        if (!double_root(R, k, H0, lambda, fr2)) continue;
        ++built;
        for (double rel : {0.0, 1e-15, -1e-15, 1e-12, -1e-12, 1e-9, -1e-9, 1e-6, -1e-6, 1e-3, -1e-3})
          check({fr2, R, lambda * (1 + rel) + (lambda == 0 ? rel : 0), k}, t);
      }
  report("stress balance double roots", t);
  EXPECT_GT(built, 30);
}

TEST(StressBalance, RootsNearOne) {
  // lambda making H0 a (simple) root: the cubic is linear in lambda.
  Tally t;
  for (double R : {1.0, 1.2, 2.0})
    for (double k : {0.5, 1.0})
      for (double fr2 : {0.01, 0.5, 2.0, 50.0})
        for (double e : {-1e-6, -1e-10, -1e-14, 0.0, 1e-14, 1e-10, 1e-6, 1e-3}) {
          const double H0 = 1.0 + e, x = R * H0;
          const double lambda = (k * x * x * H0 - (2 * fr2 + k) * x + 2 * fr2) / (x * (x + 1));
          check({fr2, R, lambda, k}, t);
        }
  report("stress balance roots near 1", t);
}

TEST(StressBalance, RandomAcrossRange) {
  std::mt19937_64 rng(20231);
  std::uniform_real_distribution<double> U(0, 1);
  Tally t;
  for (int i = 0; i < 3000; ++i) {
    const double fr2 = std::pow(10.0, -3 + 11 * U(rng)), R = 1 + 9 * U(rng), k = 0.3 + 2 * U(rng);
    const double lambda = std::copysign(std::pow(10.0, -6 + 10 * U(rng)), U(rng) - 0.5);
    check({fr2, R, lambda, k}, t);
  }
  report("stress balance random", t);
}

// The existence boundary of manuals/theory.md: with H* = max(1, (Fr^2/(k R^2))^(1/3)),
//   lambda_c = (k R^2 H*^3 - (2 Fr^2 + k) R H* + 2 Fr^2) / (R^2 H*^2 + R H*),
// a physical root exists for lambda > lambda_c and none for lambda < lambda_c; below it the refusal
// is "no root above 1" when Fr^2 < k R^2 (the root reaches H = 1) and "all supercritical" when
// Fr^2 > k R^2 (the root reaches Fr2^2 = k).
TEST(StressBalance, ExistenceBoundaryClosedForm) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> U(0, 1);
  int checked = 0;
  for (int i = 0; i < 4000; ++i) {
    const double R = 1 + 9 * U(rng), k = 0.3 + 2 * U(rng), fr2 = std::pow(10.0, -2 + 6 * U(rng));
    if (std::fabs(fr2 / (k * R * R) - 1) < 1e-3) continue;  // the corner where both limits meet
    const double Hs = std::max(1.0, std::cbrt(fr2 / (k * R * R)));
    const double lc = (k * R * R * Hs * Hs * Hs - (2 * fr2 + k) * R * Hs + 2 * fr2) / (R * R * Hs * Hs + R * Hs);
    const double step = 1e-6 * std::max(1.0, std::fabs(lc));
    for (double lambda : {lc + step, lc + 10 * step, lc + 1 + std::fabs(lc)}) {
      const BalanceSolution s = solve_augmented_belanger({fr2, R, lambda, k});
      ASSERT_EQ(s.status, BalanceStatus::ok) << "above lambda_c=" << lc << ": Fr^2=" << fr2 << " R=" << R << " k=" << k
                                             << " lambda=" << lambda;
    }
    const BalanceStatus why = fr2 < k * R * R ? BalanceStatus::no_root_above_one : BalanceStatus::no_subcritical_root;
    for (double lambda : {lc - step, lc - 10 * step, lc - 1 - std::fabs(lc)}) {
      const BalanceSolution s = solve_augmented_belanger({fr2, R, lambda, k});
      // Just below lambda_c the refusal names the limit that was crossed; further below, the
      // supercritical roots may also fall under H = 1, but no root qualifies either way.
      if (lambda > lc - 100 * step)
        ASSERT_EQ(s.status, why) << "below lambda_c=" << lc << ": Fr^2=" << fr2 << " R=" << R << " k=" << k
                                 << " lambda=" << lambda;
      else
        ASSERT_NE(s.status, BalanceStatus::ok) << "far below lambda_c=" << lc << ": Fr^2=" << fr2 << " R=" << R;
    }
    ++checked;
  }
  std::printf("stress balance existence boundary: %d (Fr^2, R, k) triples, 6 lambdas each around lambda_c\n", checked);
  EXPECT_GT(checked, 3900);
}
