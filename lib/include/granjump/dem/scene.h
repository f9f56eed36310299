// dem/scene: the scene file of the embedded reduced DEM (a TOML file, examples in examples/scenes/).
// Owns: reading and validating a scene, the named fidelity levels applied to it, the binary-contact
// time used by the time-step check. It must not run anything: the engine is dem/engine.h.
//
// Scene keys (SI units; see manuals/dem.md for every key, its default and its range):
//   [scene]     kind = "periodic_chute" | "standing_jump", dim = "2d" | "3d", slope_deg, fidelity
//   [chute]     length_m (periodic period along x, or back wall -> outlet), width_m (3-D periodic y)
//   [grains]    d_m, size_spread, rho_p, mu, e, kn_n_m | E_pa, kt_over_kn, damping
//   [base]      mu_b
//   [walls]     mu_w (reservoir back wall, reservoir gate, outlet gate)
//   [init]      lattice_columns, lattice_rows, lattice_columns_y, lattice_spacing_m, lowest_row_z_m,
//               jitter_m, velocity_sd_m_s, seed
//   [run]       dt_s, settle_steps, steps, threads, skin_over_d, max_dt_over_contact_time,
//               max_overlap_over_d
//   [reservoir] width_m, gate_opening_m (H), fill_height_m           (standing_jump)
//   [inflow]    thickness_m, speed_m_s, packing, kinematic_length_over_d, template_length_over_d,
//               development_time_s, gate_feed_forward
//                                      (standing_jump without a reservoir: a developed flow enters at x = 0)
//   [outlet]    open_at_fraction, initial_opening_m, max_opening_m, gain_position_per_s,
//               gain_velocity, controller_interval_s, lowering, max_gate_speed_m_s, jump_smoothing_s,
//               jump_velocity_samples, end_margin_over_d                 (standing_jump)
//   [steady]    flux_every_steps, flux_window, flux_tolerance, drift_max_over_d, drift_window_s,
//               long_window_s, long_tolerance, max_time_s, bore_timeout_s (standing_jump)
//   [output]    snapshot_dir, snapshots, snapshot_interval_s, flux_csv
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "granjump/core/constants.h"

namespace granjump::dem {

using granjump::Dimension;  // so dem::Dimension::two_d reads naturally

enum class SceneKind { periodic_chute, standing_jump };
const char* to_string(SceneKind kind);

struct GrainParameters {
  double d_m = 0.04;           // mean diameter [m]
  double size_spread = 0.15;   // radii uniform in r_mean (1 +- size_spread)
  double rho_p = 2500.0;       // grain density [kg/m^3]
  double mu = 0.54;            // grain-grain Coulomb friction [-]
  double e = 0.5;              // normal restitution [-]
  double kn_n_m = 0.0;         // > 0: one normal stiffness for every pair [N/m]
  double E_pa = 1.0e6;         // used when kn_n_m == 0: k_n = E r_i r_j / (r_i + r_j) * 2 (= E d/2 equal grains)
  double kt_over_kn = 0.3;     // nu: k_t = nu k_n
  // Dashpot: "classic" c_n = 2 sqrt(m_eff k_n)(-ln e)/sqrt(pi^2 + ln^2 e), exact for a law that may pull;
  // with no attractive force the rebound is then higher than e (0.550 for e = 0.5, clamped_restitution).
  // "exact_e": the damping ratio solved so that the clamped collision rebounds with exactly e.
  enum class Damping { classic, exact_e } damping = Damping::classic;
};

struct InitialLattice {
  int columns = 80;            // along x
  int rows = 25;               // along z
  int columns_y = 10;          // along y (3-D only)
  double spacing_m = 0.05;
  double lowest_row_z_m = 0.03;
  double jitter_m = 0.002;     // uniform +-jitter on each coordinate [m]
  double velocity_sd_m_s = 0.05;  // normal random velocity components [m/s]
  std::uint64_t seed = 1;
};

struct RunParameters {
  double dt_s = 3e-4;
  long settle_steps = 5000;    // untimed steps before the timed ones (same dynamics)
  long steps = 20000;          // timed steps
  int threads = 1;
  double skin_over_d = 0.3;    // Verlet skin / mean d
  double max_dt_over_contact_time = 0.1;  // refuse dt above this fraction of the binary contact time
  double max_overlap_over_d = 0.05;       // stop (NumericalError) when an overlap exceeds this x mean d
};

struct Reservoir {
  double width_m = 0.64;         // back wall at x = 0, gate at x = width_m
  double gate_opening_m = 0.4;   // H: the gate plate spans z >= H
  double fill_height_m = 1.2;    // initial fill (>= 3H); kept full by inserting at the top
};

// The inflow boundary of a standing_jump scene (instead of the reservoir, dem/standing_jump.h): a developed flow
// of thickness h, depth-averaged speed u and packing phi enters at x = 0. Its grains come from a template, a
// periodic chute of template_length_over_d d at the scene's slope, friction and grains, run for
// development_time_s with its mass-weighted mean speed held at u; the template is carried into the chute at u
// (kinematic grains over 0 <= x < kinematic_length_over_d d) and each grain released there with its own
// velocity and spin.
struct Inflow {
  bool enabled = false;                  // the scene has an [inflow] table
  double thickness_m = 0.4;              // h [m]
  double speed_m_s = 3.0;                // u [m/s]
  double packing = 0.6;                  // phi: the template holds phi h L_t of grain area (2-D) / volume (3-D)
  double kinematic_length_over_d = 4.0;  // [d]
  double template_length_over_d = 40.0;  // [d]
  double development_time_s = 2.0;       // [s]
  double gate_feed_forward = 1.0;        // the outlet's first opening: this x the critical depth h F^(2/3)
  // > 0: the chute starts as the jump it should hold (the developed flow up to the held position, a deposit at
  // rest of this height beyond it) and the outlet opens at once, skipping the fill and the bore [m]
  double deposit_height_m = 0.0;
};

struct OutletControl {
  double open_at_fraction = 0.5;     // open when the bore reaches this fraction of gate->outlet
  double initial_opening_m = 0.2;    // outlet opening when first opened [m]
  double max_opening_m = 1.0;
  double gain_position_per_s = 0.5;  // d(opening)/dt = g_x (x_target - x_jump) - g_v v_jump ...
  double gain_velocity = 0.5;        // ... both scaled by the opening (see manuals/dem.md)
  double controller_interval_s = 0.09;
  double max_gate_speed_m_s = 0.2;   // the controller's rate clamp |d(opening)/dt| [m/s]
  double jump_smoothing_s = 0.3;     // exponential filter time of the jump position [s]
  int jump_velocity_samples = 10;    // v_jump: drift of the smoothed position over this many flux samples
  double end_margin_over_d = 4.0;    // the jump within this many d of the outlet (washed out) or of the gate
  // lowering the gate: clear = stop at the top of the grains passing under it; push = at the controller's
  // rate onto them (its edge contact pushes them down; a 10 d wide 3-D outlet always has a grain under it)
  enum class Lowering { clear, push } lowering = Lowering::clear;
};

struct SteadyCriteria {
  int flux_every_steps = 30;       // Q1, Q2 sampled every this many steps (paper: 30)
  int flux_window = 5;             // paper test: means of the last 5 Q1 and Q2 ...
  double flux_tolerance = 0.15;    // ... agree within 15 %
  double drift_max_over_d = 3.0;   // strict test: jump position moved < this many d ...
  double drift_window_s = 3.0;     // ... over this window
  double long_window_s = 3.0;      // strict test: Q1, Q2 means over this window ...
  double long_tolerance = 0.15;    // ... agree within this
  double max_time_s = 40.0;        // give up (timeout verdict)
  double bore_timeout_s = 20.0;    // no bore reached the open position by then: "no jump"
};

struct OutputOptions {
  std::filesystem::path snapshot_dir;  // empty: no snapshots
  int snapshots = 10;
  double snapshot_interval_s = 0.3;
  std::filesystem::path flux_csv;      // empty: none
};

struct Scene {
  std::filesystem::path source;        // the file it came from (for messages)
  SceneKind kind = SceneKind::periodic_chute;
  Dimension dim = Dimension::two_d;
  double slope_deg = 24.0;
  std::string fidelity = "paper";
  double chute_length_m = 4.0;
  double width_m = 0.4;                // 3-D periodic width along y
  GrainParameters grains;
  double mu_b = 0.24;
  double mu_w = 0.0;
  InitialLattice init;
  RunParameters run;
  Reservoir reservoir;
  Inflow inflow;
  OutletControl outlet;
  SteadyCriteria steady;
  OutputOptions output;
};

// The x where the chute's measured part begins: the reservoir gate, or the end of the inflow's kinematic zone [m].
double chute_start_m(const Scene& scene);

// Read a scene file. Throws InputError naming the file, key, value and valid range; unknown keys and
// tables are rejected. Relative output paths are taken relative to the current directory.
// The fidelity level named in [scene] fidelity is applied (apply_fidelity) after reading.
Scene load_scene(const std::filesystem::path& file);
// The same, with `fidelity` applied instead of the file's [scene] fidelity (--fidelity).
Scene load_scene(const std::filesystem::path& file, const std::string& fidelity);

// The scene as a scene file that load_scene reads back to the same Scene (every key written, numbers in full,
// "%.17g"; fidelity "paper", since the levels' reductions are already in the values). For runs built in code
// (validate --design), so each can be re-run with `granjump simulate --scene`.
std::string scene_toml(const Scene& scene);
// Every key a scene file may hold, as "table.name" (the registry load_scene reads by).
std::vector<std::string> scene_key_names();

// Named fidelity levels: "paper" (no change), "medium", "quick" (small enough for CI). Each is a set of
// reductions listed in manuals/dem.md. Throws InputError for an unknown name.
void apply_fidelity(Scene& scene, const std::string& level);
// Whether `level` names one of those levels.
bool is_fidelity_level(const std::string& level);

// Binary contact time [s] of the stiffest, lightest grain pair (two grains of the smallest radius),
// with damping: t_c = pi / sqrt(k_n/m_eff - (c_n/(2 m_eff))^2) (linear spring-dashpot).
double binary_contact_time_s(const Scene& scene);

// (The stiffnesses and the dashpot of a pair or a wall: dem/contact_law.h.)
// Damping ratio beta = c_n / (2 sqrt(m_eff k_n)) used for grains g (classic or exact_e).
double damping_ratio(const GrainParameters& g);
// Restitution of a linear spring-dashpot collision of damping ratio beta when the normal force is not
// allowed to pull (contact ends when k delta + c ddelta/dt = 0): analytic, from the damped oscillator.
double clamped_restitution(double beta);

}  // namespace granjump::dem
