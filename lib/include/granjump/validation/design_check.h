// validation/design_check: `granjump validate --design CASE.toml`, the engineer's own case re-simulated. The case's
// dimensionless numbers (F (2.2), h/d, phi, zeta, mu_b, mu) become a similarity scene fed by the DEM's inflow
// boundary (dem/scene.h [inflow]) at the case's grain size or a lab-scale d; the chute is sized from the predicted
// L and h2; the inlet state is corrected run by run until the state that reaches the jump toe has the target F and
// h/d (within the tolerance); then the jump is measured as the case set's are (measure/measure.h) and set against
// `size`'s predictions in the simulated dimension. Lengths are reported at the case's scale (x d_case/d_sim).
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "granjump/core/constants.h"
#include "granjump/design/dam.h"
#include "granjump/dem/simulate.h"

namespace granjump {

struct DesignCheckOptions {
  Dimension dim = Dimension::two_d;  // the simulated dimension (the predictions are made for it too)
  std::optional<double> d_m;         // lab-scale grain diameter [m] (default: the case's d)
  int seeds = 1;                     // runs at the final inlet state, seeds 1..N (seed 1 is the last tuning run)
  int threads = 1;                   // the DEM's threads per run
  int tuning_runs = 3;               // at most this many runs correct the inlet state
  double state_tolerance = 0.05;     // target F and h/d at the toe within this (relative)
  bool plan_only = false;            // build and write the first run's scene, estimate its size, run nothing
  // start each run as the jump it should hold: the flow up to the held position, a deposit of 2 x the predicted
  // h2 beyond it (dem/scene.h Inflow::deposit_height_m), the outlet open at once; the gate's velocity feedback 8
  // instead of 4 (it damps the oscillation of a chute that starts near its steady state)
  bool prefill = false;
  std::string fidelity = "paper";
  std::filesystem::path work_dir;    // runs: work_dir/run-K/{scene.toml,simulate.json,measure.json,flux.csv,snapshots}
  std::filesystem::path cache_dir;   // the inflow templates (dem::RunOptions::cache_dir)
  std::function<void(const std::string&)> log;  // progress lines (may be empty)
  dem::ProgressCallback progress;               // each DEM run's progress (may be empty)
};

// One simulated run of the similarity scene (sim scale).
struct DesignRun {
  int index = 0, seed = 1;
  bool tuning = false;           // a run of the inlet-state correction
  double inlet_h_m = 0, inlet_u_m_s = 0, inlet_phi = 0;
  double E_pa = 0, dt_s = 0;     // the scene's stiffness and time step
  std::string verdict;           // the standing jump's verdict ("steady", ...) or why nothing was measured
  bool measured = false;
  double h_m = 0, u_m_s = 0, phi = 0, F = 0;  // the incoming state at the jump start
  double L_m = 0, h2_m = 0;      // L and h at the jump end [m]
  double cpu_s = 0, wall_s = 0;
  std::size_t grains_max = 0;
  long steps = 0;
  double simulated_s = 0;
};

struct MeanInterval {
  double mean = 0, lo = 0, hi = 0;  // 95 % Student interval of the mean (lo = hi = mean for one value)
  int n = 0;
};
// The mean of the values and its 95 % Student interval (GSL).
MeanInterval mean_interval(const std::vector<double>& values);

struct DesignCheckResult {
  std::string case_file;
  Dimension case_dim = Dimension::three_d, sim_dim = Dimension::two_d;
  double d_case_m = 0, d_sim_m = 0, scale = 1;  // scale = d_case / d_sim
  // targets (the case's dimensionless numbers)
  double target_F = 0, target_h_over_d = 0, phi = 0, zeta_deg = 0, mu_b = 0, mu = 0;
  double chute_length_m = 0, jump_target_x_m = 0;  // the similarity scene (sim scale)
  // the first run's scene: contacts, the strict steady test in the flow's scale, the grains it will hold
  struct Plan {
    double E_pa = 0, dt_s = 0, drift_max_m = 0, window_s = 0, max_time_s = 0;
    // phi x (h upstream of the held jump, h2 downstream) / the mean grain's area or volume: a lower bound (the
    // deposit is denser than phi and rises towards the outlet gate; runs held 2-3.4 x this)
    double grains_lower_bound = 0;
    double max_steps = 0;        // max_time_s / dt_s after the outlet opens
  } plan;
  bool plan_only = false;
  // size's predictions in the simulated dimension, case scale; L's 95 % interval from the set's gamma uncertainty
  double predicted_L_m = 0, predicted_L_lo_m = 0, predicted_L_hi_m = 0, predicted_h2_m = 0;
  std::string coefficients, closure;             // the set and the closure (with its measured h2 error)
  double closure_h2_p90 = 0;                     // the closure's measured |h2 error| p90
  // the same at the achieved incoming state (mean over the seeds), case scale
  double predicted_at_achieved_L_m = 0, predicted_at_achieved_h2_m = 0;
  // the case's own prediction (its dimension, its coefficient set), case scale
  double case_predicted_L_m = 0, case_predicted_h2_m = 0;
  std::vector<DesignRun> runs;
  MeanInterval achieved_F, achieved_h_over_d, measured_L_m, measured_h2_m;  // seeds only; L, h2 at case scale
  bool state_within_tolerance = false;
  double state_tolerance = 0.05;
  std::string verdict;  // one line
  double cpu_s = 0;     // every run, the tuning ones included
  int seeds() const { return measured_L_m.n; }

  std::string to_json() const;  // keys: manuals/validation.md "validate --design"
  std::string report() const;
};

// Re-simulate a `size` case (the DesignCase as read and overlaid, not yet resolved). InputError for a case the
// similarity scene cannot be built for (no mu_b, no jump predicted: F <= 1), naming the field.
DesignCheckResult check_design(const DesignCase& design, const std::string& case_file, const DesignCheckOptions& o);

}  // namespace granjump
