// Known answers of the filter and the change point.
#include "granjump/measure/signal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "granjump/core/constants.h"
#include "granjump/core/errors.h"

namespace granjump::measure {
namespace {

TEST(Butterworth, HalfNyquistByHand) {
  // Wn = 0.5: K = tan(pi/4) = 1, b = [1 2 1]/(2 + sqrt 2), a = [1, 0, (2 - sqrt 2)/(2 + sqrt 2)].
  const Butterworth2 f = butterworth2_lowpass(0.5);
  const double n = 2 + std::sqrt(2.0);
  EXPECT_NEAR(f.b[0], 1 / n, 1e-15);
  EXPECT_NEAR(f.b[1], 2 / n, 1e-15);
  EXPECT_NEAR(f.b[2], 1 / n, 1e-15);
  EXPECT_EQ(f.a[0], 1.0);
  EXPECT_NEAR(f.a[1], 0.0, 1e-15);
  EXPECT_NEAR(f.a[2], (2 - std::sqrt(2.0)) / n, 1e-15);
}

std::complex<double> response(const Butterworth2& f, double w) {  // H(e^{jw}), w in rad/sample
  const std::complex<double> z1 = std::polar(1.0, -w), z2 = z1 * z1;
  return (f.b[0] + f.b[1] * z1 + f.b[2] * z2) / (f.a[0] + f.a[1] * z1 + f.a[2] * z2);
}

TEST(Butterworth, UnitDcGainAndHalfPowerAtTheCutoff) {
  for (double wn : {0.02, 0.06, 0.3, 0.9}) {
    const Butterworth2 f = butterworth2_lowpass(wn);
    EXPECT_NEAR(std::abs(response(f, 0)), 1.0, 1e-12);
    EXPECT_NEAR(std::norm(response(f, pi * wn)), 0.5, 1e-12) << wn;  // -3 dB at Wn * Nyquist
    EXPECT_LT(std::abs(response(f, pi * 0.999)), 1e-3);
  }
  EXPECT_THROW(butterworth2_lowpass(0), InputError);
  EXPECT_THROW(butterworth2_lowpass(1), InputError);
}

TEST(Filtfilt, ConstantStaysConstant) {
  const Butterworth2 f = butterworth2_lowpass(0.06);
  const std::vector<double> x(300, 2.75);
  for (double y : filtfilt(f, x)) EXPECT_NEAR(y, 2.75, 1e-12);
}

TEST(Filtfilt, ZeroPhaseOnASinusoidAndGainSquared) {
  const Butterworth2 f = butterworth2_lowpass(0.06);
  const double w = pi * 0.04;  // below the cut-off, rad/sample
  const std::size_t n = 2000;
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = std::sin(w * static_cast<double>(i) + 0.3);
  const std::vector<double> y = filtfilt(f, x);
  // Project the interior onto sin and cos of the input phase: no quadrature part means no lag.
  double ss = 0, sc = 0, norm = 0;
  for (std::size_t i = 300; i < n - 300; ++i) {
    const double ph = w * static_cast<double>(i) + 0.3;
    ss += y[i] * std::sin(ph), sc += y[i] * std::cos(ph), norm += std::sin(ph) * std::sin(ph);
  }
  const double gain = std::norm(response(f, w));  // forward and backward: |H|^2, no phase
  EXPECT_NEAR(ss / norm, gain, 2e-3);
  EXPECT_NEAR(sc / norm, 0.0, 2e-3);
  // The peak of a symmetric bump stays where it was.
  std::vector<double> bump(401);
  for (std::size_t i = 0; i < bump.size(); ++i) bump[i] = std::exp(-std::pow((static_cast<double>(i) - 173.0) / 30, 2));
  const auto yb = filtfilt(f, bump);
  EXPECT_EQ(std::max_element(yb.begin(), yb.end()) - yb.begin(), 173);
}

TEST(Filtfilt, OddReflectionKeepsALineAtTheEnds) {
  // A line is its own odd reflection and the initial state is matched, so the filter has nothing to smooth.
  const Butterworth2 f = butterworth2_lowpass(0.1);
  std::vector<double> x(200);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.5 + 0.01 * static_cast<double>(i);
  const auto y = filtfilt(f, x);
  EXPECT_NEAR(y.front(), x.front(), 0.02);
  EXPECT_NEAR(y.back(), x.back(), 0.02);
  EXPECT_NEAR(y[100], x[100], 1e-6);
  EXPECT_THROW(filtfilt(f, std::vector<double>(6, 1.0)), InputError);
}

TEST(Gradient, ExactForAQuadraticInside) {
  std::vector<double> y(50);
  for (std::size_t i = 0; i < y.size(); ++i) {
    const double x = 0.1 * static_cast<double>(i);
    y[i] = 3 * x * x - 2 * x + 1;
  }
  const auto d = gradient(y, 0.1);
  for (std::size_t i = 1; i + 1 < y.size(); ++i) EXPECT_NEAR(d[i], 6 * 0.1 * static_cast<double>(i) - 2, 1e-9);
}

TEST(ChangePoint, StepFoundExactly) {
  std::vector<double> x(100, 1.0);
  for (std::size_t i = 37; i < x.size(); ++i) x[i] = 5.0;
  EXPECT_EQ(change_point_in_mean(x), 37u);
  // With noise much smaller than the step, still exact.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0, 0.2);
  for (double& v : x) v += noise(rng);
  EXPECT_EQ(change_point_in_mean(x), 37u);
  EXPECT_THROW(change_point_in_mean(std::vector<double>(1, 0.0)), InputError);
}

TEST(ChangePoint, SameAsBruteForce) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> x(60 + trial);
    for (double& v : x) v = U(rng) + (trial % 3) * 0.1 * v;
    std::size_t best = 0;
    double best_cost = 1e300;
    for (std::size_t k = 1; k < x.size(); ++k) {
      double cost = 0;
      for (auto [a, b] : {std::pair{std::size_t{0}, k}, std::pair{k, x.size()}}) {
        double m = 0;
        for (std::size_t i = a; i < b; ++i) m += x[i];
        m /= static_cast<double>(b - a);
        for (std::size_t i = a; i < b; ++i) cost += (x[i] - m) * (x[i] - m);
      }
      if (cost < best_cost - 1e-12) best_cost = cost, best = k;
    }
    EXPECT_EQ(change_point_in_mean(x), best);
  }
}

}  // namespace
}  // namespace granjump::measure
