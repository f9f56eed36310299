// dem/standing_jump: the paper's procedure for a standing granular jump (sec. 2.2), on a standing_jump scene.
// Fill the reservoir (settle with its gate and the outlet closed), open the gate to H and keep the reservoir
// full by inserting at the top as many grains as left it; when the bore (travelling upstream from the
// closed outlet) reaches open_at_fraction of the chute, open the outlet and move its opening with a
// feedback controller on the jump position; Q1 (net grains leaving the reservoir) and Q2 (grains through
// the outlet, removed) every flux_every_steps steps. Two steady-state tests: the paper's (means of the last
// flux_window Q1 and Q2 within flux_tolerance) and a strict one (jump drift below drift_max_over_d d over
// drift_window_s AND Q1, Q2 means over long_window_s within long_tolerance). At the strict steady state,
// `snapshots` snapshots snapshot_interval_s apart are written in the shared snapshot format.
// With [inflow] instead of [reservoir] (scene.h), a developed flow enters at x = 0 (InflowSummary); the rest
// is the same procedure. Jump position (on the fly, for the controller): the chute is binned in 2 d columns; the jump is the first
// column downstream of the fastest one whose mean grain speed is below half the fastest column's speed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "granjump/dem/scene.h"
#include "granjump/dem/simulate.h"

namespace granjump::dem {

enum class JumpVerdict { steady, subcritical, runaway, no_jump, timeout };
const char* to_string(JumpVerdict v);

// One flux sample (every flux_every_steps steps).
struct FluxSample {
  double time_s = 0;
  std::string phase;                 // "bore" (outlet closed), "control", "snapshots"
  long q1_grains = 0, q2_grains = 0;  // in this sample window
  double q1_kg_s = 0, q2_kg_s = 0;
  double jump_x_m = 0, jump_x_smooth_m = 0;
  double outlet_opening_m = 0;
  double upstream_speed_m_s = 0;     // fastest column
  double upstream_froude = 0;        // ubar / sqrt(g h cos zeta) of the incoming flow (rough, for verdicts)
  std::size_t grains = 0;
  bool paper_test = false, strict_test = false;
};

// The inflow boundary's account (scenes with [inflow]): the template, the mass that entered against the target
// (the template's mass per length x u), and the gate's feed-forward opening.
struct InflowSummary {
  bool enabled = false;
  std::size_t template_grains = 0;
  double template_length_m = 0, template_wall_s = 0;
  bool template_cached = false;
  double target_kg_s = 0;          // [kg/s]
  double injected_kg = 0, released_kg = 0;  // entered the chute / released at the kinematic zone's end [kg]
  long injected_grains = 0;
  double injection_time_s = 0;     // simulated time of the inflow [s]
  double gate_feed_forward_m = 0;  // the outlet's opening when it first opens [m]
  double injected_kg_s() const { return injection_time_s > 0 ? injected_kg / injection_time_s : 0; }
};

struct StandingJumpResult {
  std::string scene_file, fidelity;
  Dimension dim = Dimension::two_d;
  JumpVerdict verdict = JumpVerdict::timeout;
  std::string verdict_detail;
  double gate_open_time_s = 0;       // simulated time when the reservoir gate opened (after settling)
  double outlet_open_time_s = -1;    // < 0: never
  double paper_steady_time_s = -1;   // first pass of the paper's test after the outlet opened
  double strict_steady_time_s = -1;  // first pass of the strict test
  double end_time_s = 0;
  double jump_x_m = 0;               // smoothed jump position at the end
  double outlet_opening_m = 0;
  std::size_t grains_end = 0, grains_max = 0;
  long steps = 0;
  double wall_s = 0, particle_steps_per_second = 0;
  double wall_at_steady_s = -1;      // wall time when the strict steady state began (< 0: never)
  int threads = 1;
  InflowSummary inflow;
  std::filesystem::path snapshot_dir, flux_csv;
  int snapshots_written = 0;
  std::vector<FluxSample> history;

  bool steady() const { return verdict == JumpVerdict::steady; }
  std::string verdict_message() const;
  std::string to_json() const;   // summary (the history goes to the flux CSV)
  std::string report() const;
};

StandingJumpResult run_standing_jump(const Scene& scene, const RunOptions& options);

// The flux and controller time series as CSV (header + one line per sample).
std::string flux_csv_text(const std::vector<FluxSample>& history);

}  // namespace granjump::dem
