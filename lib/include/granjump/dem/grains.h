// dem/grains: the grain state (structure of arrays, SI units, chute frame: x downslope, z normal to the
// base, base at z = 0, y across) and the grain CSV format shared with `granjump measure` and the peer
// engines: header `id,r,x,z,vx,vz,wy` (2-D) or `id,r,x,y,z,vx,vy,vz,wx,wy,wz` (3-D).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "granjump/core/constants.h"
#include "granjump/dem/scene.h"

namespace granjump::dem {

struct GrainState {
  Dimension dim = Dimension::two_d;
  std::vector<std::int64_t> id;
  std::vector<double> r;             // radius [m]
  std::vector<double> x, y, z;       // position [m] (y stays exactly 0 in 2-D)
  std::vector<double> vx, vy, vz;    // velocity [m/s]
  std::vector<double> wx, wy, wz;    // angular velocity [rad/s] (wx, wz stay exactly 0 in 2-D)

  std::size_t size() const { return r.size(); }
  // Every per-grain column, once: f(id), then f(column) for each double column. resize, swap_remove and the
  // engine's re-ordering and removal go through it, so a new column is added here (and in push_back).
  template <class F> void for_each_column(F&& f) {
    f(id);
    for (auto* v : {&r, &x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz}) f(*v);
  }
  void resize(std::size_t n);
  void push_back(std::int64_t id, double r, double x, double y, double z, double vx, double vy, double vz);
  void swap_remove(std::size_t i);   // O(1): the last grain takes index i
};

// The initial grains of a periodic_chute scene: a jittered lattice (columns x rows [x columns_y]) with
// lowest row at lowest_row_z_m, radii uniform in r_mean (1 +- size_spread), random velocities, all from a
// std::mt19937_64 seeded with init.seed. Throws InputError if neighbouring grains could overlap.
GrainState make_lattice_grains(const Scene& scene);

// The mean area (2-D) [m^2] or volume (3-D) [m^3] of the scene's grains, radii r_mean (1 + size_spread U) with U
// uniform on [-1, 1]: pi r^2 (1 + s^2/3), (4/3) pi r^3 (1 + s^2).
double mean_grain_measure(const Scene& scene);
// Lattice columns across the periodic width (3-D: as many spacings as fit, at least 1; 2-D: 1).
int lattice_columns_y(const Scene& scene);

// The grain CSV text (full precision, "%.17g").
std::string grains_csv(const GrainState& g);
// Write it atomically to `file`.
void write_grains_csv(const GrainState& g, const std::filesystem::path& file);
// Read a grain CSV (either header). Throws InputError naming the file and line on bad input.
GrainState read_grains_csv(const std::filesystem::path& file);

// Mean of vx [m/s] and total kinetic energy (translation + rotation) [J] of sphere grains of density rho_p.
double mean_velocity_x(const GrainState& g);
double kinetic_energy(const GrainState& g, double rho_p);

}  // namespace granjump::dem
