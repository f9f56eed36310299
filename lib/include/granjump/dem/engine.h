// dem/engine: the time integrator and contact model of the embedded DEM.
// Contact law (manuals/dem.md "Contact law"): dem/contact_law.h, the one definition the grain-grain pass, the
// base and plate contacts, the elastic energy and the LAMMPS export use: linear normal spring k_n and dashpot
// c_n from e at the pair's effective mass, no attractive normal force; incremental tangential spring
// k_t = nu k_n with contact history, capped at mu |F_n| (no tangential dashpot);
// base = flat wall z = 0 with mu_b and the grain's own mass as effective mass; vertical plates (reservoir
// wall and gates) with mu_w. Velocity-Verlet integration (as LAMMPS nve/sphere); spheres: I = 0.4 m r^2.
// Gravity in the chute frame: (g sin zeta, 0, -g cos zeta).
// Speed: structure of arrays, half Verlet list with skin built from a cell list and rebuilt only when a
// grain has moved more than skin/2 relative to the mean displacement, and compile-time variants for 2-D/3-D,
// periodic x or not, frictional or frictionless grains. OpenMP: with 2+ threads the work is cut into blocks fixed
// by the grain count, each with its own force buffer, handed to whichever thread is free and combined in block
// order, so results are identical for a given seed with 2, 3, ... threads (and, with 1 thread, identical to
// the single-thread engine); see manuals/dem.md "Threads".
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "granjump/dem/grains.h"
#include "granjump/dem/scene.h"

namespace granjump::dem {

// A vertical plate x = x_m covering z >= z_low_m (infinite upwards and along y). Contacts with its lower
// edge are handled (closest point on the plate), so grains pass below it through the opening.
struct Plate {
  double x_m = 0.0;
  double z_low_m = 0.0;
};

struct EngineConfig {
  Dimension dim = Dimension::two_d;
  double dt_s = 3e-4;
  double slope_deg = 24.0;
  double gravity_m_s2 = granjump::gravity_m_s2;  // [m/s^2] (tests set 0)
  bool periodic_x = true;
  double length_x_m = 4.0;   // period along x when periodic_x
  double width_y_m = 0.4;    // period along y (3-D)
  GrainParameters grains;    // d_m, rho_p, mu, e, stiffness, kt_over_kn
  double mu_b = 0.24;        // base friction
  double mu_w = 0.0;         // plate friction
  bool base = true;          // flat base at z = 0
  int threads = 1;
  double skin_m = 0.012;
  // stop with NumericalError when an overlap exceeds this fraction of the mean d
  double max_overlap_over_d = 0.05;
  // grains whose z leaves [-d, z_lost_m] are reported lost (NumericalError)
  double z_lost_m = 1.0e3;

  static EngineConfig from_scene(const Scene& s);
};

// Energy and momentum budget (--check): every term in J or kg m/s.
struct Budget {
  double kinetic_j = 0, rotational_j = 0, potential_j = 0, elastic_j = 0;
  double dissipated_j = 0;       // cumulative: normal dashpot + Coulomb sliding (work done, positive)
  double external_work_j = 0;    // cumulative: base/plate impulses (not conservative) are counted here
  double momentum_x = 0, momentum_z = 0;
  double total_j() const { return kinetic_j + rotational_j + potential_j + elastic_j + dissipated_j; }
};

// One contact of the last force pass (recorded only while the budget is enabled, or in the last step of
// step_recording_contacts): grain ids (j = -1 the base, -2 - p plate p), normal and tangential force magnitudes
// [N] and the Coulomb mu of the contact; f the force on i from j (normal + tangential) [N] and b the branch vector
// r_i - r_j (minimum image across the periodic boundaries; a wall: r_i minus the contact point) [m], chute frame,
// (x, y, z) with y = 0 in 2-D. The contact side files of the snapshots (manuals/measure.md) are these.
struct ContactRecord {
  std::int64_t id_i = 0, id_j = 0;
  double fn_n = 0, ft_n = 0, mu = 0;
  double f[3] = {}, b[3] = {};
};

struct EngineStats {
  long steps = 0;
  long rebuilds = 0;
  double max_overlap_over_d = 0;  // largest overlap seen since the last reset_stats()
  std::size_t contacts = 0;       // grain-grain contacts at the last step
};

class Engine {
 public:
  Engine(const EngineConfig& config, GrainState grains);
  ~Engine();
  Engine(Engine&&) noexcept;
  Engine& operator=(Engine&&) noexcept;

  // Advance n steps. Throws NumericalError on runaway overlap, NaN or lost grains (naming step, grain id).
  void step(long n);

  const GrainState& grains() const;  // current state (positions wrapped into the period)
  double time_s() const;
  const EngineStats& stats() const;
  void reset_stats();

  // Plates (standing jump): replace them, or move one's lower edge (an opening change).
  void set_plates(std::vector<Plate> plates);
  void set_plate_low(std::size_t index, double z_low_m);
  const std::vector<Plate>& plates() const;

  // Remove the grains at these indices (any order) / append grains (velocity given, spin 0).
  // Both keep the contact history of surviving pairs.
  void remove_grains(std::vector<std::size_t> indices);
  void add_grain(std::int64_t id, double r, double x, double y, double z, double vx, double vy, double vz);

  // Kinematic grains (the inflow boundary, dem/standing_jump.h): a kinematic grain keeps its velocity and spin
  // whatever the forces on it (inverse mass and inertia 0) and drifts with them; its contacts act on the other
  // grains as those of a grain of its own mass and radius moving so. off: an ordinary grain again.
  void set_kinematic(std::size_t index, bool on);
  bool kinematic(std::size_t index) const;
  // Set grain `index`'s velocity [m/s] and angular velocity [rad/s] (the energy guard counts the change as energy
  // brought in or taken out, as for an inserted grain).
  void set_velocity(std::size_t index, double vx, double vy, double vz, double wx, double wy, double wz);

  // Advance n steps, the last one with its force pass recorded (contact_records(), until the next recorded
  // pass): the n - 1 steps before it run the unrecorded variant, and recording alters no force, so the
  // trajectory is that of step(n) bit for bit. n = 0: records the force evaluation a pending change (new
  // engine, grains or plates) asks for, or nothing when none is pending.
  void step_recording_contacts(long n);

  // Budget tracking (off by default: costs a little per contact).
  void enable_budget(bool on);
  Budget budget() const;
  std::vector<ContactRecord> contact_records() const;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace granjump::dem
