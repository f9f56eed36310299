// Signal tools of the jump measurement (paper sec. 2.2): the 2nd-order Butterworth low-pass applied
// forward and backward (MATLAB's filtfilt), derivatives on a uniform grid and the single most
// significant change point in the mean (MATLAB's findchangepts default).
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <vector>

namespace granjump::measure {

// Transfer function b(z)/a(z), a[0] = 1.
struct Butterworth2 {
  std::array<double, 3> b{}, a{};
};

// Digital 2nd-order Butterworth low-pass by the bilinear transform with pre-warping (MATLAB
// butter(2, Wn), SciPy butter(2, Wn)). `normalised_cutoff` Wn is a fraction of the Nyquist
// frequency, 0 < Wn < 1: on a grid of spacing dx the cut-off is Wn / (2 dx) cycles per metre.
// InputError outside (0, 1).
Butterworth2 butterworth2_lowpass(double normalised_cutoff);

// Zero-phase filtering as MATLAB's filtfilt: the signal is extended at both ends by odd reflection
// (3 (order) = 6 samples: 2 x0 - x[6..1], 2 x[N-1] - x[N-2..N-7]), filtered forward with the
// initial state that makes a constant input a constant output (lfilter_zi, scaled by the first
// padded sample), reversed, filtered again the same way, reversed, and the padding removed.
// InputError if the signal has fewer than 7 samples.
std::vector<double> filtfilt(const Butterworth2& filter, std::span<const double> x);

// dy/dx on a uniform grid: central differences inside, one-sided at the ends [units of y per m].
std::vector<double> gradient(std::span<const double> y, double dx);

// The single change point in the mean: the index k (1 <= k <= N-1) that minimises the summed
// squared deviations of x[0..k) and x[k..N) from their own means, i.e. the first sample of the
// second segment (MATLAB findchangepts(x) with its defaults). O(N) with prefix sums; the first
// minimum wins on ties. InputError if N < 2.
std::size_t change_point_in_mean(std::span<const double> x);

}  // namespace granjump::measure
