// libFuzzer target: a hand-written or foreign particle snapshot (CSV) through read_snapshot_csv, as
// `granjump measure` reads each instant.
// Contract: InputError with a one-line message, or grains with finite positions and velocities and
// positive finite radii (the coarse graining divides by them and sums them).
#include <cmath>
#include <cstdint>

#include "fuzz_support.h"
#include "granjump/core/errors.h"
#include "granjump/measure/snapshots.h"

using namespace granjump;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fuzz::write_scratch(data, size, "-snapshot.csv");
  try {
    Dimension dim = Dimension::two_d;
    const measure::Snapshot s = measure::read_snapshot_csv(path, dim);
    for (const measure::Grain& g : s.grains) {
      for (double v : {g.x, g.y, g.z, g.vx, g.vy, g.vz, g.wx, g.wy, g.wz}) fuzz::require_finite("grain field", v);
      if (!(g.r > 0 && std::isfinite(g.r))) fuzz::violation("grain radius not positive and finite", path.string());
    }
  } catch (const InputError& e) {
    fuzz::require_one_line("InputError", e.what());
  }
  return 0;
}
