#include "granjump/dem/grains.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <random>
#include <sstream>

#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"

namespace granjump::dem {

void GrainState::resize(std::size_t n) {
  for_each_column([n](auto& v) { v.resize(n, 0); });
}

void GrainState::push_back(std::int64_t gid, double ri, double xi, double yi, double zi, double vxi, double vyi,
                           double vzi) {
  id.push_back(gid);
  r.push_back(ri);
  x.push_back(xi);
  y.push_back(dim == Dimension::two_d ? 0.0 : yi);
  z.push_back(zi);
  vx.push_back(vxi);
  vy.push_back(dim == Dimension::two_d ? 0.0 : vyi);
  vz.push_back(vzi);
  wx.push_back(0.0);
  wy.push_back(0.0);
  wz.push_back(0.0);
}

void GrainState::swap_remove(std::size_t i) {
  for_each_column([i](auto& v) {
    v[i] = v.back();
    v.pop_back();
  });
}

GrainState make_lattice_grains(const Scene& s) {
  const auto& L = s.init;
  const double r_mean = 0.5 * s.grains.d_m;
  const double r_max = r_mean * (1.0 + s.grains.size_spread);
  if (2.0 * r_max + 2.0 * L.jitter_m > L.spacing_m)
    throw InputError(fmt::format("{}: 'init.lattice_spacing_m' = {} m is too small: grains of diameter up to {} m "
                                 "with jitter +-{} m could overlap (need spacing >= {} m)",
                                 s.source.string(), L.spacing_m, 2 * r_max, L.jitter_m,
                                 2.0 * r_max + 2.0 * L.jitter_m));
  if (L.lowest_row_z_m - L.jitter_m < r_max)
    throw InputError(fmt::format("{}: 'init.lowest_row_z_m' = {} m: the lowest grains (radius up to {} m, jitter "
                                 "{} m) would overlap the base", s.source.string(), L.lowest_row_z_m, r_max,
                                 L.jitter_m));
  const bool three = s.dim == Dimension::three_d;
  if (s.kind == SceneKind::periodic_chute && L.columns * L.spacing_m > s.chute_length_m + 1e-12)
    throw InputError(fmt::format("{}: {} lattice columns x {} m do not fit in the period 'chute.length_m' = {} m",
                                 s.source.string(), L.columns, L.spacing_m, s.chute_length_m));
  if (three && L.columns_y * L.spacing_m > s.width_m + 1e-12)
    throw InputError(fmt::format("{}: {} lattice columns along y x {} m do not fit in 'chute.width_m' = {} m",
                                 s.source.string(), L.columns_y, L.spacing_m, s.width_m));
  std::mt19937_64 rng(L.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  GrainState g;
  g.dim = s.dim;
  const int ny = three ? L.columns_y : 1;
  std::int64_t next = 0;
  // Order: row (z) outermost, then y column, then x column; per grain: radius, jitter x (y) z, velocity x (y) z.
  for (int row = 0; row < L.rows; ++row)
    for (int cy = 0; cy < ny; ++cy)
      for (int cx = 0; cx < L.columns; ++cx) {
        const double ri = r_mean * (1.0 + s.grains.size_spread * unit(rng));
        const double xi = (cx + 0.5) * L.spacing_m + L.jitter_m * unit(rng);
        const double yi = three ? (cy + 0.5) * L.spacing_m + L.jitter_m * unit(rng) : 0.0;
        const double zi = L.lowest_row_z_m + row * L.spacing_m + L.jitter_m * unit(rng);
        const double vxi = L.velocity_sd_m_s * normal(rng);
        const double vyi = three ? L.velocity_sd_m_s * normal(rng) : 0.0;
        const double vzi = L.velocity_sd_m_s * normal(rng);
        g.push_back(next++, ri, xi, yi, zi, vxi, vyi, vzi);
      }
  return g;
}

std::string grains_csv(const GrainState& g) {
  std::string out;
  out.reserve(g.size() * 120 + 64);
  if (g.dim == Dimension::two_d) {
    out += "id,r,x,z,vx,vz,wy\n";
    for (std::size_t i = 0; i < g.size(); ++i)
      out += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", g.id[i], g.r[i], g.x[i], g.z[i],
                         g.vx[i], g.vz[i], g.wy[i]);
  } else {
    out += "id,r,x,y,z,vx,vy,vz,wx,wy,wz\n";
    for (std::size_t i = 0; i < g.size(); ++i)
      out += fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
                         g.id[i], g.r[i], g.x[i], g.y[i], g.z[i], g.vx[i], g.vy[i], g.vz[i], g.wx[i], g.wy[i],
                         g.wz[i]);
  }
  return out;
}

void write_grains_csv(const GrainState& g, const std::filesystem::path& file) {
  write_file_atomically(file, grains_csv(g));
}

GrainState read_grains_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("cannot read grain file '{}'", file.string()));
  std::string line;
  std::getline(in, line);
  GrainState g;
  if (line == "id,r,x,z,vx,vz,wy") g.dim = Dimension::two_d;
  else if (line == "id,r,x,y,z,vx,vy,vz,wx,wy,wz") g.dim = Dimension::three_d;
  else
    throw InputError(fmt::format("{}:1: header '{}': expected 'id,r,x,z,vx,vz,wy' or "
                                 "'id,r,x,y,z,vx,vy,vz,wx,wy,wz'", file.string(), line));
  const std::size_t ncol = g.dim == Dimension::two_d ? 7 : 11;
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      char* end = nullptr;
      const double d = std::strtod(cell.c_str(), &end);
      if (end == cell.c_str() || *end != '\0' || !std::isfinite(d))  // the whole cell: no unit, no junk
        throw InputError(fmt::format("{}:{}: '{}' is not a finite number", file.string(), lineno, cell));
      v.push_back(d);
    }
    if (v.size() != ncol)
      throw InputError(fmt::format("{}:{}: {} columns, expected {}", file.string(), lineno, v.size(), ncol));
    if (!(v[1] > 0)) throw InputError(fmt::format("{}:{}: radius {} m must be > 0", file.string(), lineno, v[1]));
    if (g.dim == Dimension::two_d) {
      g.push_back(static_cast<std::int64_t>(v[0]), v[1], v[2], 0.0, v[3], v[4], 0.0, v[5]);
      g.wy.back() = v[6];
    } else {
      g.push_back(static_cast<std::int64_t>(v[0]), v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
      g.wx.back() = v[8], g.wy.back() = v[9], g.wz.back() = v[10];
    }
  }
  return g;
}

double mean_grain_measure(const Scene& s) {
  const double r = 0.5 * s.grains.d_m, s2 = s.grains.size_spread * s.grains.size_spread;
  return s.dim == Dimension::three_d ? 4.0 / 3.0 * pi * r * r * r * (1.0 + s2) : pi * r * r * (1.0 + s2 / 3.0);
}

int lattice_columns_y(const Scene& s) {
  return s.dim == Dimension::three_d ? std::max(1, static_cast<int>(std::floor(s.width_m / s.init.spacing_m + 1e-9)))
                                     : 1;
}

double mean_velocity_x(const GrainState& g) {
  if (g.size() == 0) return 0.0;
  double s = 0;
  for (double v : g.vx) s += v;
  return s / static_cast<double>(g.size());
}

double kinetic_energy(const GrainState& g, double rho_p) {
  double e = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double m = rho_p * 4.0 / 3.0 * pi * g.r[i] * g.r[i] * g.r[i];
    const double I = 0.4 * m * g.r[i] * g.r[i];
    e += 0.5 * m * (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] + g.vz[i] * g.vz[i]) +
         0.5 * I * (g.wx[i] * g.wx[i] + g.wy[i] * g.wy[i] + g.wz[i] * g.wz[i]);
  }
  return e;
}

}  // namespace granjump::dem
