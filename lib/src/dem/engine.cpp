// The embedded DEM engine's public interface, energy guard and state check: see granjump/dem/engine.h; the
// units are listed in engine_impl.h.
#include "granjump/dem/engine.h"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine_impl.h"
#include "granjump/core/errors.h"

namespace granjump::dem {

EngineConfig EngineConfig::from_scene(const Scene& s) {
  EngineConfig c;
  c.dim = s.dim;
  c.dt_s = s.run.dt_s;
  c.slope_deg = s.slope_deg;
  c.periodic_x = s.kind == SceneKind::periodic_chute;
  c.length_x_m = s.chute_length_m;
  c.width_y_m = s.width_m;
  c.grains = s.grains;
  c.mu_b = s.mu_b;
  c.mu_w = s.mu_w;
  c.threads = s.run.threads;
  c.skin_m = s.run.skin_over_d * s.grains.d_m;
  c.max_overlap_over_d = s.run.max_overlap_over_d;
  return c;
}

double Engine::Impl::grain_energy(std::size_t i) const {
  const double m = mass[i];
  const double ke = 0.5 * m * (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] + g.vz[i] * g.vz[i]);
  const double kr = 0.5 * inertia(i) * (g.wx[i] * g.wx[i] + g.wy[i] * g.wy[i] + g.wz[i] * g.wz[i]);
  return ke + kr + potential_energy(i);
}

double Engine::Impl::elastic_energy() const {
  // elastic energy of the normal and tangential springs at the current positions (the last neighbour list)
  double e = 0;
  const std::size_t n = g.size();
  for (std::size_t i = 0; i + 1 < row_start.size(); ++i)
    for (std::size_t k = row_start[i]; k < row_start[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(nbr[k]);
      double dx = g.x[i] - g.x[j], dy = g.y[i] - g.y[j];
      if (cfg.periodic_x) dx -= cfg.length_x_m * std::round(dx / cfg.length_x_m);
      if (cfg.dim == Dimension::three_d) dy -= cfg.width_y_m * std::round(dy / cfg.width_y_m);
      const double dz = g.z[i] - g.z[j];
      const double dist = std::sqrt(dx * dx + dy * dy + dz * dz), rs = g.r[i] + g.r[j];
      if (dist >= rs) continue;
      const double kn = law.pair_stiffness(g.r[i], g.r[j]);
      e += ContactLaw::normal_energy(kn, rs - dist);
      if (!hx.empty()) {
        const double h2 = hx[k] * hx[k] + (hy.empty() ? 0 : hy[k] * hy[k]) + hz[k] * hz[k];
        e += law.tangential_energy(kn, h2);
      }
    }
  for (std::size_t i = 0; i < n; ++i) {
    if (cfg.base && g.z[i] < g.r[i]) {
      const double kw = law.wall_stiffness(g.r[i]);
      const double dl = g.r[i] - g.z[i];
      e += ContactLaw::normal_energy(kw, dl) +
           law.tangential_energy(kw, bhx[i] * bhx[i] + bhy[i] * bhy[i] + bhz[i] * bhz[i]);
    }
  }
  return e;
}

void Engine::Impl::init_energy() {
  energy_cap = 0, mass_total = 0, mass_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < g.size(); ++i)
    energy_cap += grain_energy(i), mass_total += mass[i], mass_min = std::min(mass_min, mass[i]);
  double pe = 0;
  for (std::size_t i = 0; i < g.size(); ++i) pe += potential_energy(i);
  energy_cap += elastic_energy();  // grains may start overlapping
  energy_avail_last = std::max(energy_cap - pe, 0.0) + energy_floor();
  energy_ready = true;
}

void Engine::Impl::throw_energy(long step_index, double ke_j, double bound_j, std::size_t fastest, const char* what) {
  const double v = std::sqrt(g.vx[fastest] * g.vx[fastest] + g.vy[fastest] * g.vy[fastest] +
                             g.vz[fastest] * g.vz[fastest]);
  throw NumericalError(fmt::format("step {} (t = {:.6g} s): energy blow-up: {} {:.4g} J > {} x (released potential + "
                                   "initial and inserted kinetic energy + M g d) = {:.4g} J; fastest grain id {} at "
                                   "{:.4g} m/s (time step too large or contacts too stiff for it)",
                                   step_index, time, what, ke_j, energy_blowup_factor, bound_j, g.id[fastest], v));
}

void Engine::Impl::check_state(long step_index) {
  const std::size_t n = g.size();
  const double dmean = cfg.grains.d_m;
  double ke = 0, pe = 0, v2max = -1;
  std::size_t fastest = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v2 = g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] + g.vz[i] * g.vz[i];
    ke += 0.5 * mass[i] * v2 + 0.5 * inertia(i) * (g.wx[i] * g.wx[i] + g.wy[i] * g.wy[i] + g.wz[i] * g.wz[i]);
    pe += potential_energy(i);
    if (v2 > v2max) v2max = v2, fastest = i;
    bool finite = true;  // every component on its own (a sum of large finite values could overflow)
    for (const double c : {g.x[i], g.y[i], g.z[i], g.vx[i], g.vy[i], g.vz[i], g.wx[i], g.wy[i], g.wz[i]})
      finite &= std::isfinite(c);
    if (!finite)
      throw NumericalError(
          fmt::format("step {} (t = {:.6g} s): grain id {} has a non-finite position, velocity or "
                      "angular velocity",
                      step_index, time, g.id[i]));
    if (g.z[i] < -dmean || g.z[i] > cfg.z_lost_m)
      throw NumericalError(fmt::format("step {} (t = {:.6g} s): grain id {} lost at z = {:.4g} m (outside [{:.3g}, "
                                       "{:.3g}] m)", step_index, time, g.id[i], g.z[i], -dmean, cfg.z_lost_m));
  }
  // energy blow-up (all finite here): KE + rotational > factor x (energy_cap - PE + M g d)
  energy_avail_last = std::max(energy_cap - pe, 0.0) + energy_floor();
  if (n > 0 && ke > energy_blowup_factor * energy_avail_last)
    throw_energy(step_index, ke, energy_blowup_factor * energy_avail_last, fastest, "kinetic energy");
}

// ---- public interface ---------------------------------------------------------------------------------
Engine::Engine(const EngineConfig& config, GrainState grains) : impl_(std::make_unique<Impl>()) {
  auto& I = *impl_;
  I.cfg = config;
  I.g = std::move(grains);
  I.g.dim = config.dim;
  if (config.threads < 1 || config.threads > max_threads)
    throw InputError(fmt::format("--threads {}: out of range, expected 1 <= threads <= {}", config.threads,
                                 max_threads));
  I.threads = config.threads;
  const std::size_t n = I.g.size();
  for (const auto* c : {&I.g.x, &I.g.y, &I.g.z, &I.g.vx, &I.g.vy, &I.g.vz, &I.g.wx, &I.g.wy, &I.g.wz})
    if (c->size() != n || I.g.id.size() != n)
      throw InputError(
          fmt::format("DEM grains: every column must have one entry per grain ({} radii), got "
                      "columns of {} ids and {} values",
                      n, I.g.id.size(), c->size()));
  I.law = ContactLaw::of(config.grains);
  const double zeta = config.slope_deg * pi / 180.0;
  I.gx = config.gravity_m_s2 * std::sin(zeta);   // g sin(zeta) along the slope
  I.gz = -config.gravity_m_s2 * std::cos(zeta);  // -g cos(zeta) normal to the base
  if (config.dim == Dimension::two_d)
    for (std::size_t i = 0; i < I.g.size(); ++i) I.g.y[i] = I.g.vy[i] = I.g.wx[i] = I.g.wz[i] = 0.0;
  I.derive();
}

Engine::~Engine() = default;
Engine::Engine(Engine&&) noexcept = default;
Engine& Engine::operator=(Engine&&) noexcept = default;

void Engine::step(long n) {
  auto& I = *impl_;
  const bool three = I.cfg.dim == Dimension::three_d;
  const bool px = I.cfg.periodic_x;
  const bool fr = I.cfg.grains.mu > 0;
  const bool bud = I.budget_on || I.record_on;
  // the compile-time variant: dimension x periodic x x friction x budget (or contact recording)
  with_flags([&](auto three_d, auto periodic, auto friction, auto budget) {
    I.run<three_d ? 3 : 2, periodic, friction, budget>(n);
  }, three, px, fr, bud);
}

const GrainState& Engine::grains() const { return impl_->g; }
double Engine::time_s() const { return impl_->time; }
const EngineStats& Engine::stats() const { return impl_->stats; }
void Engine::reset_stats() { impl_->stats.max_overlap_over_d = 0; }

void Engine::set_plates(std::vector<Plate> plates) {
  auto& I = *impl_;
  I.plates = std::move(plates);
  const std::size_t n = I.g.size();
  I.phx.assign(I.plates.size(), std::vector<double>(n, 0.0));
  I.phy.assign(I.plates.size(), std::vector<double>(n, 0.0));
  I.phz.assign(I.plates.size(), std::vector<double>(n, 0.0));
  I.need_forces = true;
}

void Engine::set_plate_low(std::size_t index, double z_low_m) {
  impl_->plates.at(index).z_low_m = z_low_m;
  impl_->need_forces = true;
}

const std::vector<Plate>& Engine::plates() const { return impl_->plates; }

void Engine::remove_grains(std::vector<std::size_t> indices) {
  auto& I = *impl_;
  if (indices.empty()) return;
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  std::vector<long> old_of(I.g.size());
  if (!I.old_of.empty()) old_of = I.old_of;
  else
    for (std::size_t i = 0; i < old_of.size(); ++i) old_of[i] = static_cast<long>(i);
  auto per_grain = [&](std::size_t i) {
    auto swap_remove = [i](auto& v) {
      v[i] = v.back();
      v.pop_back();
    };
    I.grains_for_each(swap_remove);  // every per-grain array
    swap_remove(old_of);
  };
  if (I.energy_ready)  // energy guard: the removed grains take their energy with them
    for (std::size_t i : indices) {
      const double e = I.grain_energy(i), pe = I.potential_energy(i);
      I.energy_cap -= e, I.energy_avail_last = std::max(I.energy_avail_last - (e - pe), 0.0), I.mass_total -= I.mass[i];
    }
  for (std::size_t k = indices.size(); k-- > 0;) per_grain(indices[k]);  // highest first keeps indices valid
  I.old_of = std::move(old_of);
  for (int b = 0; b < I.nblk; ++b)
    for (auto& v : I.buf[b]) v.resize(I.g.size());
  I.need_rebuild = true;
  I.need_forces = true;
}

void Engine::add_grain(std::int64_t id, double r, double x, double y, double z, double vx, double vy, double vz) {
  auto& I = *impl_;
  if (I.old_of.empty()) {
    I.old_of.resize(I.g.size());
    for (std::size_t i = 0; i < I.old_of.size(); ++i) I.old_of[i] = static_cast<long>(i);
  }
  I.g.push_back(id, r, x, y, z, vx, vy, vz);
  I.old_of.push_back(-1);
  I.for_each([](std::vector<double>& v) { v.push_back(0.0); });  // every engine column: zero
  I.set_inertia(I.g.size() - 1);
  for (int b = 0; b < I.nblk; ++b)
    for (auto& v : I.buf[b]) v.resize(I.g.size());
  if (I.energy_ready) {  // energy guard: an inserted grain brings its energy (its kinetic part is available)
    const std::size_t i = I.g.size() - 1;
    const double e = I.grain_energy(i), pe = I.potential_energy(i);
    const double m = I.mass[i];
    I.energy_cap += e, I.energy_avail_last += e - pe, I.mass_total += m, I.mass_min = std::min(I.mass_min, m);
  }
  I.need_rebuild = true;
  I.need_forces = true;
}

void Engine::set_kinematic(std::size_t index, bool on) {
  auto& I = *impl_;
  if (index >= I.g.size())
    throw std::out_of_range(fmt::format("set_kinematic: grain index {} of {}", index, I.g.size()));
  if (on)
    I.inv_m[index] = 0.0, I.inv_I[index] = 0.0;
  else
    I.set_inertia(index);
}

bool Engine::kinematic(std::size_t index) const { return impl_->inv_m.at(index) == 0.0; }

void Engine::set_velocity(std::size_t index, double vx, double vy, double vz, double wx, double wy, double wz) {
  auto& I = *impl_;
  if (index >= I.g.size())
    throw std::out_of_range(fmt::format("set_velocity: grain index {} of {}", index, I.g.size()));
  const double e0 = I.grain_energy(index);
  auto& g = I.g;
  const bool two = I.cfg.dim == Dimension::two_d;
  g.vx[index] = vx, g.vz[index] = vz, g.wy[index] = wy;
  g.vy[index] = two ? 0.0 : vy, g.wx[index] = two ? 0.0 : wx, g.wz[index] = two ? 0.0 : wz;
  if (I.energy_ready) {  // energy guard: the kinetic energy change is brought in (or taken out)
    const double de = I.grain_energy(index) - e0;
    I.energy_cap += de, I.energy_avail_last = std::max(I.energy_avail_last + de, 0.0);
  }
}

void Engine::step_recording_contacts(long n) {
  auto& I = *impl_;
  if (n > 1) step(n - 1);
  for (auto& r : I.records) r.clear();  // (step(0) without a pending evaluation records nothing)
  I.record_on = true;  // (no new force evaluation: that would advance the tangential springs once more)
  try {
    step(n > 0 ? 1 : 0);
  } catch (...) {
    I.record_on = false;
    throw;
  }
  I.record_on = false;
}

void Engine::enable_budget(bool on) {
  impl_->budget_on = on;
  impl_->need_forces = true;
}

std::vector<ContactRecord> Engine::contact_records() const {
  std::vector<ContactRecord> all;
  for (int b = 0; b < impl_->nblk; ++b) all.insert(all.end(), impl_->records[b].begin(), impl_->records[b].end());
  return all;
}

Budget Engine::budget() const {
  const auto& I = *impl_;
  Budget b = I.bud;
  b.kinetic_j = b.rotational_j = b.potential_j = b.elastic_j = b.momentum_x = b.momentum_z = 0;
  const std::size_t n = I.g.size();
  const auto& g = I.g;
  for (std::size_t i = 0; i < n; ++i) {
    const double m = I.mass[i];
    b.kinetic_j += 0.5 * m * (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] + g.vz[i] * g.vz[i]);
    b.rotational_j += 0.5 * I.inertia(i) * (g.wx[i] * g.wx[i] + g.wy[i] * g.wy[i] + g.wz[i] * g.wz[i]);
    b.potential_j -= m * (I.gx * (g.x[i] + I.imgx[i] * I.cfg.length_x_m) + I.gz * g.z[i]);
    b.momentum_x += m * g.vx[i];
    b.momentum_z += m * g.vz[i];
  }
  b.elastic_j = I.elastic_energy();
  return b;
}

}  // namespace granjump::dem

