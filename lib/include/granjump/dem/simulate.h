// dem/simulate: running a scene. A periodic_chute scene is settled and then timed (the throughput
// benchmark); a standing_jump scene runs the paper's procedure (sec. 2.2), see standing_jump.h.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "granjump/dem/engine.h"
#include "granjump/dem/grains.h"
#include "granjump/dem/scene.h"

namespace granjump::dem {

// Progress for a progress bar: simulated time, steps done / planned (0: unknown), steps per second.
struct Progress {
  double time_s = 0;
  long steps_done = 0, steps_planned = 0;
  double steps_per_second = 0;
  double eta_s = -1;       // < 0: unknown
  std::string phase;
};
using ProgressCallback = std::function<void(const Progress&)>;

struct RunOptions {
  std::optional<long> steps;      // overrides [run] steps (timed steps)
  std::optional<int> threads;     // overrides [run] threads
  bool check = false;             // track the energy and momentum budget
  ProgressCallback progress;      // called about twice a second (may be empty)
  std::filesystem::path cache_dir;  // the inflow templates kept here (empty: built every run)
};

// Refuse time steps above run.max_dt_over_contact_time x the binary contact time (InputError naming both).
void check_time_step(const Scene& scene);

// The grains a scene starts from (periodic_chute: the jittered lattice; standing_jump: the reservoir fill
// on a lattice of init.lattice_spacing_m, before settling).
GrainState initial_grains(const Scene& scene);

struct ChuteRunResult {
  std::string scene_file, fidelity;
  Dimension dim = Dimension::two_d;
  std::size_t grains = 0;
  long settle_steps = 0, timed_steps = 0;
  int threads = 1;
  double wall_s = 0;                   // timed steps only
  double particle_steps_per_second = 0;  // grains x timed steps / wall_s
  double cpu_s = 0;                    // process CPU time of the timed steps, all threads (spin waits included)
  long rebuilds = 0;
  double time_s = 0;                   // simulated time at the end (settling included)
  double mean_velocity_m_s = 0;        // mean vx at the end
  double mean_velocity_z_m_s = 0;
  double kinetic_energy_j = 0;
  double max_overlap_over_d = 0;       // over the timed steps
  std::size_t contacts = 0;
  double dt_s = 0, contact_time_s = 0;
  std::optional<Budget> budget_start, budget_end;  // --check
  std::string to_json() const;
  std::string report() const;
};

ChuteRunResult run_periodic_chute(const Scene& scene, const RunOptions& options);

}  // namespace granjump::dem
