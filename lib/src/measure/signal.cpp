// Butterworth low-pass, filtfilt, gradient and change point (see signal.h for the definitions).
#include "granjump/measure/signal.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "granjump/core/constants.h"
#include "granjump/core/errors.h"

namespace granjump::measure {

Butterworth2 butterworth2_lowpass(double wn) {
  if (!(wn > 0 && wn < 1))
    throw InputError(fmt::format("Butterworth cut-off = {}: expected a fraction of the Nyquist frequency in (0, 1)", wn));
  // Analogue prototype s^2 + sqrt(2) s + 1 at the pre-warped frequency K = tan(pi Wn / 2), bilinear map.
  const double K = std::tan(pi * wn / 2), K2 = K * K, r2 = std::sqrt(2.0);
  const double norm = 1 / (1 + r2 * K + K2);
  Butterworth2 f;
  f.b = {K2 * norm, 2 * K2 * norm, K2 * norm};
  f.a = {1, 2 * (K2 - 1) * norm, (1 - r2 * K + K2) * norm};
  return f;
}

namespace {

// Transposed direct form II, in place, starting from state (z1, z2).
void lfilter(const Butterworth2& f, std::vector<double>& x, double z1, double z2) {
  for (double& v : x) {
    const double in = v, out = f.b[0] * in + z1;
    z1 = f.b[1] * in - f.a[1] * out + z2;
    z2 = f.b[2] * in - f.a[2] * out;
    v = out;
  }
}

}  // namespace

std::vector<double> filtfilt(const Butterworth2& f, std::span<const double> x) {
  constexpr std::size_t pad = 6;  // 3 * (max(len(a), len(b)) - 1), MATLAB and SciPy default
  const std::size_t n = x.size();
  if (n <= pad)
    throw InputError(fmt::format("filtfilt: signal of {} samples, expected more than {} (the padding)", n, pad));
  std::vector<double> ext;
  ext.reserve(n + 2 * pad);
  for (std::size_t j = pad; j >= 1; --j) ext.push_back(2 * x[0] - x[j]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (std::size_t j = 1; j <= pad; ++j) ext.push_back(2 * x[n - 1] - x[n - 1 - j]);
  // Steady state of a unit step: y = G = sum(b) / sum(a), z2 = b2 - a2 G, z1 = b1 - a1 G + z2.
  const double G = (f.b[0] + f.b[1] + f.b[2]) / (f.a[0] + f.a[1] + f.a[2]);
  const double zi2 = f.b[2] - f.a[2] * G, zi1 = f.b[1] - f.a[1] * G + zi2;
  lfilter(f, ext, zi1 * ext.front(), zi2 * ext.front());
  std::reverse(ext.begin(), ext.end());
  lfilter(f, ext, zi1 * ext.front(), zi2 * ext.front());
  std::reverse(ext.begin(), ext.end());
  return std::vector<double>(ext.begin() + pad, ext.begin() + static_cast<std::ptrdiff_t>(pad + n));
}

std::vector<double> gradient(std::span<const double> y, double dx) {
  const std::size_t n = y.size();
  std::vector<double> d(n, 0);
  if (n < 2) return d;
  d[0] = (y[1] - y[0]) / dx;
  d[n - 1] = (y[n - 1] - y[n - 2]) / dx;
  for (std::size_t i = 1; i + 1 < n; ++i) d[i] = (y[i + 1] - y[i - 1]) / (2 * dx);
  return d;
}

std::size_t change_point_in_mean(std::span<const double> x) {
  const std::size_t n = x.size();
  if (n < 2) throw InputError(fmt::format("change point: signal of {} samples, expected at least 2", n));
  // Prefix sums of x and x^2 (in long double: the cost is a difference of large sums).
  std::vector<long double> s(n + 1, 0), s2(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) s[i + 1] = s[i] + x[i], s2[i + 1] = s2[i] + static_cast<long double>(x[i]) * x[i];
  auto sse = [&](std::size_t a, std::size_t b) {  // sum over [a, b) of (x - mean)^2
    const long double m = static_cast<long double>(b - a), sum = s[b] - s[a];
    return (s2[b] - s2[a]) - sum * sum / m;
  };
  std::size_t best = 1;
  long double best_cost = std::numeric_limits<long double>::infinity();
  for (std::size_t k = 1; k < n; ++k) {
    const long double cost = sse(0, k) + sse(k, n);
    if (cost < best_cost) best_cost = cost, best = k;
  }
  return best;
}

}  // namespace granjump::measure
