// Synthetic particle fields with known answers, built by the tests themselves.
#pragma once

#include <cmath>
#include <functional>
#include <random>

#include "granjump/measure/snapshots.h"

namespace granjump::measure::testing {

// A random packing of known volume fraction: one grain per cubic cell of side s, its centre uniform
// in the part of the cell that keeps it inside (so grains never overlap). 2-D: cells in x-z,
// phi = pi r^2 / s^2 (areal). 3-D: cells in x-y-z over a periodic width ny s, phi = (4/3) pi r^3 / s^3.
// Only cells with (cell bottom + offset) below top(x) are filled: the expected hold-up per unit
// length is phi top(x), with a random phase per column. vx(x, z), vz = 0.
inline Snapshot stratified_packing(bool three_d, double r, double s, double x0, double x1, int ny,
                                   const std::function<double(double)>& top, const std::function<double(double)>& vx,
                                   std::mt19937_64& rng) {
  std::uniform_real_distribution<double> U(0, 1);
  Snapshot snap;
  const int nx = static_cast<int>(std::floor((x1 - x0) / s));
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < (three_d ? ny : 1); ++j) {
      const double xc = x0 + (i + 0.5) * s;
      const double h = top(xc), phase = U(rng);
      for (int k = 0;; ++k) {
        if ((k + phase) * s >= h) break;
        Grain g;
        g.r = r;
        g.x = x0 + i * s + r + (s - 2 * r) * U(rng);
        g.z = k * s + r + (s - 2 * r) * U(rng);
        if (three_d) g.y = j * s + r + (s - 2 * r) * U(rng);
        g.vx = vx(g.x);
        snap.grains.push_back(g);
      }
    }
  }
  return snap;
}

}  // namespace granjump::measure::testing
