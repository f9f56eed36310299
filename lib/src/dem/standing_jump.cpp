// The paper's standing-jump procedure (sec. 2.2): see granjump/dem/standing_jump.h.
#include <cmath>
#include <fmt/format.h>

#include "granjump/core/errors.h"
#include "granjump/dem/simulate.h"

namespace granjump::dem {

// The reservoir fill: a jittered lattice of init.lattice_spacing_m filling 0 < x < reservoir width,
// lowest_row_z_m <= z <= fill_height_m (and the periodic width in 3-D).
GrainState reservoir_grains(const Scene& scene) {
  Scene s = scene;
  const double sp = s.init.spacing_m;
  s.init.columns = static_cast<int>(std::floor(s.reservoir.width_m / sp));
  s.init.rows = static_cast<int>(std::floor((s.reservoir.fill_height_m - s.init.lowest_row_z_m) / sp)) + 1;
  if (s.dim == Dimension::three_d) s.init.columns_y = static_cast<int>(std::floor(s.width_m / sp));
  if (s.init.columns < 1 || s.init.rows < 1 || s.init.columns_y < 1)
    throw InputError(fmt::format("{}: the reservoir ({} m x {} m) holds no lattice site of spacing {} m",
                                 s.source.string(), s.reservoir.width_m, s.reservoir.fill_height_m, sp));
  return make_lattice_grains(s);
}

}  // namespace granjump::dem
