// The jump measurement of the paper (sec. 2.2): snapshots -> coarse-grained fields -> free surface
// h(x), depth averages u(x), phi(x), slip velocity u_s(x) -> Butterworth filtfilt -> jump start
// (du/dx = 0 after the reservoir), jump end (change point in the mean of du/dx) -> length L,
// incoming and downstream states, Froude numbers F (2.2), Fr (2.1), F_s (2.3).
// Used by `granjump measure` and `granjump validate`. Reads snapshots; never runs a simulation.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "granjump/core/constants.h"
#include "granjump/measure/budget.h"
#include "granjump/measure/coarse_grain.h"
#include "granjump/measure/snapshots.h"

namespace granjump::measure {

// Which slip velocity enters F_s (both are always reported, manuals/design.md §5):
// coarse_grained: mean of the coarse-grained u(z) over 0 <= z <= d (the paper's definition);
// grain_based: mass-weighted mean vx of the grains whose bottom z - r is within d of the base
// (Lucy-weighted along x over the support), which does not read high in thin sheared layers.
enum class SlipVelocity { coarse_grained, grain_based };

// Jump start (paper: du/dx = 0 after the reservoir, the velocity maximum). Where u has a plateau
// the maximum is ill-conditioned; the plateau is the contiguous run of nodes around the maximum
// with u >= (1 - plateau_tolerance) u_max. maximum: the zero of du/dx at the maximum (the paper;
// default). plateau_end: the plateau's downstream end, where the flow begins to decelerate.
// plateau_start: its upstream end. The plateau is reported whatever the rule.
enum class JumpStartRule { maximum, plateau_end, plateau_start };

// Depth average of the velocity over [0, h]: plain (1/h) int u dz (the paper's wording, default)
// or mass-weighted int phi u dz / int phi dz (so that phi h u is the mass flux).
enum class DepthAverage { plain, mass_weighted };

struct MeasureOptions {
  // Scene parameters: override what the snapshot source states. d defaults to the grains' mean
  // diameter, ignore_x_below to the smallest grain x, x_max to the chute length (or the largest grain x).
  std::optional<double> slope_deg, d_m, width_m, rho_p_kg_m3, ignore_x_below_m, x_max_m;
  std::optional<double> phi_lim;         // default 0.15 (2-D) / 0.11 (3-D), sec. 2.2
  double support_over_d = 2.5;           // kernel support c / d
  double spacing_over_d = 0.25;          // node spacing / d
  double cutoff = 0.06;                  // Butterworth cut-off as a fraction of the grid's Nyquist frequency
  bool boundary_correction = false;      // divide phi by the kernel fraction above the base (off in the paper)
  VolumeFraction2d volume_fraction_2d = VolumeFraction2d::areal;
  SlipVelocity slip = SlipVelocity::coarse_grained;
  JumpStartRule start_rule = JumpStartRule::maximum;
  double plateau_tolerance = 0.01;       // relative, for the plateau (see JumpStartRule)
  DepthAverage depth_average = DepthAverage::plain;

  // InputError naming the option (and its --flag) if a value is out of range.
  void validate() const;
};

struct FlowState {
  double x_m = 0;
  double h_m = 0;                        // free-surface height
  double u_m_s = 0;                      // depth-averaged velocity along x
  double phi = 0;                        // depth-averaged volume fraction (areal in 2-D by default)
  double slip_coarse_grained_m_s = 0;    // u_s, coarse-grained definition
  double slip_grain_m_s = 0;             // u_s, grain-based definition
};

// The flow behind the jump end: the filtered profiles every `step_m` (the incoming thickness h) from the
// end (states[0], the downstream state h*) to the last node of the measured region (the outlet gate of a
// standing-jump scene; the last state is there even when off the step). The balance predicts the state at
// the end; how much the depth still rises behind it says how much h2 depends on where it is read.
struct BehindEnd {
  double step_m = 0;
  double dhdx_at_end = 0;  // d(filtered h)/dx at the end [-]: h* moves by this per m of end shift
  std::vector<FlowState> states;
};

// u(z) = u_s + A [1 - (1 - z/h)^{3/2}] (Bagnold with slip), least squares over the nodes z <= h.
struct BagnoldFit {
  bool valid = false;                    // needs at least 3 nodes
  double slip_m_s = 0, amplitude_m_s = 0;
  double r_squared = 0, rms_m_s = 0;
  std::size_t points = 0;
};

struct VelocityProfile {
  double x_m = 0, h_m = 0;
  std::vector<double> z_m, u_m_s, phi;   // coarse-grained column at x (linear in x between node columns)
  BagnoldFit fit;
};

struct MeasureResult {
  // What was measured and how.
  std::string source, source_kind;
  Dimension dim = Dimension::two_d;
  double slope_deg = 0, d_m = 0, phi_lim = 0, support_m = 0, spacing_m = 0, cutoff = 0;
  double cutoff_per_m = 0;               // cutoff * Nyquist = cutoff / (2 spacing) [1/m]
  double ignore_x_below_m = 0, x_max_m = 0, width_m = 0, rho_p_kg_m3 = 0;
  bool d_from_grains = false;
  MeasureOptions options;
  std::size_t snapshots = 0, grains_per_snapshot = 0;
  double time_first_s = 0, time_last_s = 0;
  double coarse_grain_seconds = 0;       // wall time of the coarse graining

  // Profiles along x at the node columns: raw (depth averages of the fields) and filtered.
  std::vector<double> x_m;
  std::vector<double> h_raw_m, u_raw_m_s, phi_raw, slip_cg_raw_m_s, slip_grain_raw_m_s;
  std::vector<double> h_m, u_m_s, phi, slip_cg_m_s, slip_grain_m_s;  // filtered
  std::vector<double> dudx_1_s;          // d(filtered u)/dx

  // Jump.
  double start_m = 0, end_m = 0, length_m = 0;
  std::size_t start_index = 0, end_index = 0;
  double plateau_from_m = 0, plateau_to_m = 0;
  FlowState incoming, downstream;
  double slip_m_s = 0;                   // the selected u_s
  double froude = 0, froude_classic = 0, froude_basal = 0;   // F (2.2), Fr (2.1), F_s (2.3) at the start
  double froude_basal_coarse_grained = 0, froude_basal_grain = 0;
  double downstream_froude = 0, downstream_froude_classic = 0;
  BehindEnd behind_end;
  VelocityProfile start_profile;
  std::vector<std::string> warnings;

  CoarseFields fields;                   // for velocity_profile_at and plots
  std::optional<MomentumBudget> budget;  // `measure --budget`: the jump's momentum budget (budget.h)

  std::string to_json(bool with_profiles = true) const;  // keys in manuals/measure.md
  std::string text_report() const;
};

// The whole pipeline. InputError for missing/invalid parameters or no grains in the region;
// NoJumpError when no deceleration follows the velocity maximum (no jump in the region).
MeasureResult measure_jump(const SnapshotSet& snapshots, const MeasureOptions& options);

// The budget's settings for the control volume [x1, x2] from the same scene parameters and defaults as
// measure_jump (slope, d, rho_p, width, phi_lim, kernel support and spacing). InputError if missing.
BudgetOptions budget_options(const SnapshotSet& snapshots, const MeasureOptions& options, double x1_m, double x2_m);
// The momentum budget of [x1, x2] with those settings, the contact terms from the snapshots' contact side files when
// they have them (read_contact_side_files; otherwise the budget says why they are missing).
MomentumBudget momentum_budget(const SnapshotSet& snapshots, const MeasureOptions& options, double x1_m, double x2_m);

// Coarse-grained u(z), phi(z) at x (between node columns: linear) up to the free surface h(x) of
// the filtered profile, with the Bagnold-with-slip fit.
VelocityProfile velocity_profile_at(const MeasureResult& result, double x_m);

// Fit of u(z) = u_s + A [1 - (1 - z/h)^{3/2}] to (z, u) pairs with z in [0, h] (GSL linear least squares).
BagnoldFit fit_bagnold_with_slip(const std::vector<double>& z_m, const std::vector<double>& u_m_s, double h_m);

// Writes DIR/jump_profiles.png (h, u, phi, u_s along x with the jump start and end marked) and
// DIR/start_velocity_profile.png (u(z) at the start with the Bagnold fit), plus the .dat and .gp
// files that produce them, by running gnuplot (pngcairo; no display needed). Returns the PNG paths.
std::vector<std::string> write_measure_plots(const MeasureResult& result, const std::string& dir);

}  // namespace granjump::measure
