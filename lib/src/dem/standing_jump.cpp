// The paper's standing-jump procedure (sec. 2.2): see granjump/dem/standing_jump.h.
#include "granjump/dem/standing_jump.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <fmt/format.h>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <unordered_map>

#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"
#include "granjump/platform/interrupt.h"
#include "granjump/dem/engine.h"
#include "granjump/dem/snapshot.h"

namespace granjump::dem {

// The reservoir fill: a jittered hexagonal lattice (rows init.lattice_spacing_m * sqrt(3)/2 apart, odd rows
// shifted by half a spacing) filling 0 < x < reservoir width, lowest_row_z_m <= z <= fill_height_m (square
// along y in 3-D), radii and velocities drawn as for make_lattice_grains.
GrainState reservoir_grains(const Scene& s) {
  const double sp = s.init.spacing_m, r_mean = 0.5 * s.grains.d_m;
  const double r_max = r_mean * (1 + s.grains.size_spread);
  const double jit = s.init.jitter_m;
  if (2 * r_max + 2 * jit > sp)
    throw InputError(fmt::format("{}: 'init.lattice_spacing_m' = {} m is too small for grains up to {} m with "
                                 "jitter +-{} m (need >= {} m)", s.source.string(), sp, 2 * r_max, jit,
                                 2 * r_max + 2 * jit));
  if (s.init.lowest_row_z_m - jit < r_max)
    throw InputError(fmt::format("{}: 'init.lowest_row_z_m' = {} m: the lowest grains would overlap the base",
                                 s.source.string(), s.init.lowest_row_z_m));
  const double dz = sp * std::sqrt(3.0) / 2.0;
  const int rows = static_cast<int>(std::floor((s.reservoir.fill_height_m - s.init.lowest_row_z_m) / dz)) + 1;
  const bool three = s.dim == Dimension::three_d;
  const int ny = three ? static_cast<int>(std::floor(s.width_m / sp)) : 1;
  std::mt19937_64 rng(s.init.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  GrainState g;
  g.dim = s.dim;
  std::int64_t id = 0;
  for (int row = 0; row < rows; ++row) {
    const double shift = (row % 2) ? 0.5 * sp : 0.0;
    const int nx = static_cast<int>(std::floor((s.reservoir.width_m - shift - 2 * r_max) / sp)) + 1;
    for (int cy = 0; cy < ny; ++cy)
      for (int cx = 0; cx < nx; ++cx) {
        const double ri = r_mean * (1.0 + s.grains.size_spread * unit(rng));
        const double xi = r_max + shift + cx * sp + jit * unit(rng);
        const double yi = three ? (cy + 0.5) * sp + jit * unit(rng) : 0.0;
        const double zi = s.init.lowest_row_z_m + row * dz + jit * unit(rng);
        const double vx = s.init.velocity_sd_m_s * normal(rng);
        const double vy = three ? s.init.velocity_sd_m_s * normal(rng) : 0.0;
        const double vz = s.init.velocity_sd_m_s * normal(rng);
        g.push_back(id++, ri, xi, yi, zi, vx, vy, vz);
      }
  }
  if (g.size() == 0)
    throw InputError(fmt::format("{}: the reservoir ({} m x {} m) holds no lattice site of spacing {} m",
                                 s.source.string(), s.reservoir.width_m, s.reservoir.fill_height_m, sp));
  return g;
}

const char* to_string(JumpVerdict v) {
  switch (v) {
    case JumpVerdict::steady: return "steady";
    case JumpVerdict::subcritical: return "subcritical";
    case JumpVerdict::runaway: return "runaway";
    case JumpVerdict::no_jump: return "no_jump";
    case JumpVerdict::timeout: return "timeout";
  }
  return "?";
}

namespace {

// A safe point of the run (every file written so far is complete): stop here after SIGINT/SIGTERM when the
// command installed the stop handlers (platform/interrupt.h). Snapshots written so far stay, without a manifest.
void throw_if_stop_signal(double t_s, const std::string& phase, int snapshots) {
  if (const int sig = stop_signal_received())
    throw Interrupted(sig, fmt::format("interrupted by {} at t = {:.3f} s ({} phase, {} snapshot(s) written, no "
                                       "snapshots.toml: the snapshot directory is incomplete)",
                                       signal_name(sig), t_s, phase, snapshots));
}

using clock_type = std::chrono::steady_clock;

double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * pi * r * r * r; }

struct JumpEstimate {
  double x_m;            // jump position (chute length if none)
  bool found;
  double upstream_speed; // fastest column's mean speed [m/s]
  double froude;         // classic Froude number of the fastest column (h = top of the column's grains)
};

// Column-averaged speed along x in 2 d columns from the gate to the outlet; the jump is the first column
// downstream of the fastest one whose mean speed drops below half of it (columns with < 3 grains skipped).
JumpEstimate estimate_jump(const GrainState& g, double x_gate, double x_out, double d, double cos_z) {
  const double w = 2.0 * d;
  const int nb = std::max(1, static_cast<int>((x_out - x_gate) / w));
  std::vector<double> sum(nb, 0.0), top(nb, 0.0);
  std::vector<int> cnt(nb, 0);
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.x[i] < x_gate || g.x[i] >= x_out) continue;
    const int b = std::min(nb - 1, static_cast<int>((g.x[i] - x_gate) / w));
    sum[b] += g.vx[i], ++cnt[b];
    top[b] = std::max(top[b], g.z[i] + g.r[i]);
  }
  int best = -1;
  double umax = 0;
  for (int b = 0; b < nb; ++b)
    if (cnt[b] >= 3 && sum[b] / cnt[b] > umax) umax = sum[b] / cnt[b], best = b;
  JumpEstimate e{x_out, false, umax, 0.0};
  if (best < 0) return e;
  e.froude = umax / std::sqrt(gravity_m_s2 * std::max(top[best], d) * cos_z);
  for (int b = best + 1; b < nb; ++b)
    if (cnt[b] >= 3 && sum[b] / cnt[b] < 0.5 * umax) {
      e.x_m = x_gate + (b + 0.5) * w;
      e.found = true;
      break;
    }
  return e;
}

// Top insertion slots across the reservoir (x; and y in 3-D), at the initial fill height: 2.2 r_max apart.
struct RefillSlots {
  double r_max = 0, slot = 0, x_gate = 0;
  int nsx = 1, nsz = 1, nsy = 1;
};
RefillSlots refill_slots(const Scene& s) {
  const double d = s.grains.d_m, x_gate = s.reservoir.width_m;
  const double r_max = 0.5 * d * (1 + s.grains.size_spread);
  const double slot = 2.2 * r_max;
  const int nsx = std::max(1, static_cast<int>((x_gate - 2.5 * r_max) / slot - 0.25));
  const int nsz = std::max(1, static_cast<int>((s.reservoir.fill_height_m - r_max) / slot) + 1);
  const int nsy = s.dim == Dimension::three_d ? std::max(1, static_cast<int>(s.width_m / slot)) : 1;
  return {r_max, slot, x_gate, nsx, nsz, nsy};
}

// Keep the reservoir full: insert up to pending_insert grains at rest at free slots, only above the local top of
// the pile, lowest first (radii uniform in d (1 +- size_spread) from rng).
void refill_reservoir(Engine& eng, const Scene& s, const RefillSlots& slots, std::mt19937_64& rng,
                      long& pending_insert, std::int64_t& next_id) {
  const double d = s.grains.d_m, r_max = slots.r_max, slot = slots.slot, x_gate = slots.x_gate;
  const int nsx = slots.nsx, nsz = slots.nsz, nsy = slots.nsy;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
    // slots of a grid over the reservoir, only above the local top of the pile (grains not falling faster
    // than 0.5 m/s), lowest first
    const GrainState& gg = eng.grains();
    std::vector<std::size_t> in_res;
    std::vector<double> col_top(nsx, 0.0);
    auto slot_x = [&](int sx, int sz) { return r_max + (sx + 0.5) * slot + (sz % 2) * 0.25 * slot; };
    for (std::size_t i = 0; i < gg.size(); ++i)
      if (gg.x[i] < x_gate + r_max) {
        in_res.push_back(i);
        if (gg.vz[i] < -0.5) continue;  // m/s: grains still falling onto the pile do not count for its top
        for (int sx = 0; sx < nsx; ++sx)
          if (std::fabs(gg.x[i] - slot_x(sx, 0)) < slot) col_top[sx] = std::max(col_top[sx], gg.z[i] + gg.r[i]);
      }
    for (int sz = 0; sz < nsz && pending_insert > 0; ++sz)
      for (int sy = 0; sy < nsy && pending_insert > 0; ++sy)
        for (int sx = 0; sx < nsx && pending_insert > 0; ++sx) {
          const double xs = slot_x(sx, sz), ys = (sy + 0.5) * slot;
          const double zs = r_max + sz * slot;
          if (zs < col_top[sx] + r_max) continue;
          bool free = true;
          for (std::size_t i : in_res) {
            double dy = 0;
            if (s.dim == Dimension::three_d) {
              dy = gg.y[i] - ys;
              dy -= s.width_m * std::round(dy / s.width_m);
            }
            const double dx = gg.x[i] - xs, dz = gg.z[i] - zs;
            if (dx * dx + dy * dy + dz * dz < (gg.r[i] + r_max) * (gg.r[i] + r_max) * 1.0001) {
              free = false;
              break;
            }
          }
          if (!free) continue;
          const double r = 0.5 * d * (1 + s.grains.size_spread * unit(rng));
          eng.add_grain(next_id++, r, xs, ys, zs, 0.0, 0.0, 0.0);
          in_res.push_back(eng.grains().size() - 1);
          --pending_insert;
        }
}

// ---- inflow boundary (scenes with [inflow]) -------------------------------------------------------------
// The developed-flow template: a periodic chute of template_length_over_d d at the scene's slope, base, walls and
// grains, holding phi h L_t of grain area (2-D) or volume (3-D, over the scene's width), started at u and run for
// development_time_s with the mass-weighted mean speed shifted back to u after every flux sample (the profile's
// shape develops, its mean stays). Kept in cache_dir (grain CSV) under a hash of everything it depends on.
struct FlowTemplate {
  GrainState g;               // positions x in [0, length_m)
  double length_m = 0;        // L_t [m]
  double mass_per_length = 0; // [kg/m]
  double wall_s = 0;          // building it (0 when read from the cache)
  bool cached = false;
};

std::uint64_t fnv1a(const std::string& text) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
  return h;
}

FlowTemplate developed_flow(const Scene& s, const std::filesystem::path& cache_dir) {
  const Inflow& in = s.inflow;
  const double d = s.grains.d_m, sp = s.init.spacing_m;
  const bool three = s.dim == Dimension::three_d;
  FlowTemplate T;
  const int nx = std::max(4, static_cast<int>(std::floor(in.template_length_over_d * d / sp)));
  T.length_m = nx * sp;
  const std::string key = fmt::format(
      "inflow-template v1 dim={} zeta={:.17g} d={:.17g} spread={:.17g} rho={:.17g} mu={:.17g} e={:.17g} kn={:.17g} "
      "E={:.17g} nu={:.17g} damping={} mu_b={:.17g} mu_w={:.17g} width={:.17g} h={:.17g} u={:.17g} phi={:.17g} "
      "L={:.17g} t={:.17g} dt={:.17g} skin={:.17g} sp={:.17g} z0={:.17g} jitter={:.17g} vsd={:.17g} seed={} every={}",
      granjump::to_string(s.dim), s.slope_deg, d, s.grains.size_spread, s.grains.rho_p, s.grains.mu, s.grains.e,
      s.grains.kn_n_m, s.grains.E_pa, s.grains.kt_over_kn, static_cast<int>(s.grains.damping), s.mu_b, s.mu_w,
      three ? s.width_m : 0.0, in.thickness_m, in.speed_m_s, in.packing, T.length_m, in.development_time_s,
      s.run.dt_s, s.run.skin_over_d, sp, s.init.lowest_row_z_m, s.init.jitter_m, s.init.velocity_sd_m_s, s.init.seed,
      s.steady.flux_every_steps);
  const std::filesystem::path file =
      cache_dir.empty() ? std::filesystem::path() : cache_dir / fmt::format("inflow-{:016x}.csv", fnv1a(key));
  auto mass_per_length = [&](const GrainState& g) {
    double m = 0;
    for (std::size_t i = 0; i < g.size(); ++i) m += sphere_mass(g.r[i], s.grains.rho_p);
    return m / T.length_m;
  };
  if (!file.empty() && std::filesystem::exists(file)) {
    T.g = read_grains_csv(file);
    T.mass_per_length = mass_per_length(T.g);
    T.cached = true;
    return T;
  }
  const auto wall0 = clock_type::now();
  Scene ts = s;
  ts.kind = SceneKind::periodic_chute;
  ts.chute_length_m = T.length_m;
  ts.init.columns = nx;
  ts.init.columns_y = lattice_columns_y(s);
  auto grain_measure = [three](double r) { return three ? 4.0 / 3.0 * pi * r * r * r : pi * r * r; };  // [m^3], [m^2]
  // grains needed: phi h L_t [x width] over the mean grain area (2-D) or volume (3-D)
  const double per_grain = mean_grain_measure(s);
  const double target = in.packing * in.thickness_m * T.length_m * (three ? s.width_m : 1.0);
  const double per_row = static_cast<double>(ts.init.columns) * ts.init.columns_y;
  ts.init.rows = static_cast<int>(std::ceil(1.25 * target / per_grain / per_row)) + 1;
  GrainState lattice = make_lattice_grains(ts);
  GrainState g;
  g.dim = s.dim;
  double filled = 0;
  for (std::size_t i = 0; i < lattice.size() && filled < target; ++i) {  // lowest rows first
    const double r = lattice.r[i];
    filled += grain_measure(r);
    g.push_back(lattice.id[i], r, lattice.x[i], lattice.y[i], lattice.z[i], lattice.vx[i] + in.speed_m_s,
                lattice.vy[i], lattice.vz[i]);
  }
  EngineConfig cfg = EngineConfig::from_scene(ts);
  cfg.z_lost_m = lattice.z.empty() ? 1.0 : *std::max_element(lattice.z.begin(), lattice.z.end()) + 100.0 * d;
  Engine eng(cfg, std::move(g));
  const long every = s.steady.flux_every_steps;
  const long steps = static_cast<long>(std::ceil(in.development_time_s / s.run.dt_s));
  auto hold_mean_speed = [&]() {
    const GrainState& gg = eng.grains();
    double m = 0, p = 0;
    for (std::size_t i = 0; i < gg.size(); ++i) {
      const double mi = sphere_mass(gg.r[i], s.grains.rho_p);
      m += mi, p += mi * gg.vx[i];
    }
    const double shift = in.speed_m_s - p / m;
    for (std::size_t i = 0; i < gg.size(); ++i)
      eng.set_velocity(i, gg.vx[i] + shift, gg.vy[i], gg.vz[i], gg.wx[i], gg.wy[i], gg.wz[i]);
  };
  for (long done = 0; done < steps; done += every) {
    throw_if_stop_signal(eng.time_s(), "inflow template", 0);
    eng.step(std::min(every, steps - done));
    hold_mean_speed();
  }
  T.g = eng.grains();
  T.mass_per_length = mass_per_length(T.g);
  T.wall_s = std::chrono::duration<double>(clock_type::now() - wall0).count();
  if (!file.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(cache_dir, ec);
    if (!ec) write_grains_csv(T.g, file);  // (a cache that cannot be written is only slower)
  }
  return T;
}

// The template carried into the chute at u: the images of its grains enter at x_enter (r_max, so none touches the
// back wall) as they cross it, kinematic at (u, 0, 0), and are released at x_release with the template
// grain's velocity and spin. The mass that enters is exactly the template's mass per length times u.
struct InflowFeed {
  FlowTemplate tpl;
  double u = 0, x_enter = 0, x_release = 0;
  double tape_m = 0;                                   // the template's offset [m]
  std::unordered_map<std::int64_t, std::size_t> of_id; // kinematic grain id -> its template grain
  double injected_kg = 0, released_kg = 0;
  long injected = 0, released = 0;

  // Advance the tape by u t [m] and insert the images that crossed x_enter.
  void inject(Engine& eng, double t_s, std::int64_t& next_id, double rho_p) {
    const double L = tpl.length_m, before = tape_m;
    tape_m += u * t_s;
    const GrainState& T = tpl.g;
    for (std::size_t i = 0; i < T.size(); ++i) {
      const double c0 = std::floor((T.x[i] + before) / L), c1 = std::floor((T.x[i] + tape_m) / L);
      for (double c = c0 + 1; c <= c1; ++c) {  // (one image per sample unless u t > L)
        const double x = x_enter + T.x[i] + tape_m - c * L;
        eng.add_grain(next_id, T.r[i], x, T.y[i], T.z[i], u, 0.0, 0.0);
        eng.set_kinematic(eng.grains().size() - 1, true);
        of_id.emplace(next_id++, i);
        injected_kg += sphere_mass(T.r[i], rho_p), ++injected;
      }
    }
  }
  // Release the kinematic grains beyond x_release with their template velocity and spin; their mass [kg].
  double release(Engine& eng, double rho_p) {
    const GrainState& g = eng.grains();
    const GrainState& T = tpl.g;
    double kg = 0;
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (g.x[i] < x_release || !eng.kinematic(i)) continue;
      const auto it = of_id.find(g.id[i]);
      const std::size_t k = it->second;
      of_id.erase(it);
      eng.set_kinematic(i, false);
      eng.set_velocity(i, T.vx[k], T.vy[k], T.vz[k], T.wx[k], T.wy[k], T.wz[k]);
      kg += sphere_mass(g.r[i], rho_p), ++released;
    }
    released_kg += kg;
    return kg;
  }
};

// The steady-state tests of one flux sample fs (after the outlet opened): the paper's (means of the last
// flux_window Q1 and Q2) and the strict one (jump drift and Q1, Q2 over their windows); first-pass times into R.
void steady_tests(FluxSample& fs, StandingJumpResult& R, std::deque<std::pair<double, double>>& xs_hist,
                  const SteadyCriteria& st, double t, double x_smooth, double t_sample, double d) {
    const std::size_t nh = R.history.size();
    // paper: means of the last flux_window Q1 and Q2 (this one included) within flux_tolerance
    if (static_cast<int>(nh) + 1 >= st.flux_window) {
      double m1 = fs.q1_kg_s, m2 = fs.q2_kg_s;
      for (int k = 1; k < st.flux_window; ++k) m1 += R.history[nh - k].q1_kg_s, m2 += R.history[nh - k].q2_kg_s;
      fs.paper_test = m1 > 0 && std::fabs(m1 - m2) <= st.flux_tolerance * m1;
    }
    // strict: drift over drift_window_s and Q1, Q2 over long_window_s
    xs_hist.emplace_back(t, x_smooth);
    while (!xs_hist.empty() && xs_hist.front().first < t - st.drift_window_s) xs_hist.pop_front();
    const bool window_full = t - R.outlet_open_time_s >= std::max(st.drift_window_s, st.long_window_s);
    if (window_full) {
      double lo = 1e300, hi = -1e300;
      for (const auto& p : xs_hist) lo = std::min(lo, p.second), hi = std::max(hi, p.second);
      const long nl = static_cast<long>(std::ceil(st.long_window_s / t_sample));
      double s1 = fs.q1_kg_s, s2 = fs.q2_kg_s;
      for (long k = 1; k < nl && k <= static_cast<long>(nh); ++k)
        s1 += R.history[nh - k].q1_kg_s, s2 += R.history[nh - k].q2_kg_s;
      fs.strict_test = (hi - lo) < st.drift_max_over_d * d && s1 > 0 && std::fabs(s1 - s2) <= st.long_tolerance * s1;
    }
    if (fs.paper_test && R.paper_steady_time_s < 0) R.paper_steady_time_s = t;
    if (fs.strict_test && R.strict_steady_time_s < 0) R.strict_steady_time_s = t;
}

// The outlet gate of a control sample: the feedback law at every controller interval, the gate moved by the
// rate over one sample (lowering = clear: never onto grains passing under it).
struct GateGeometry {
  double H = 0, L_c = 0, x_out = 0, t_sample = 0, rate_limit_m_s = 0;
  std::size_t velocity_samples = 10;
  std::size_t plate = 2;  // the outlet gate's plate
};
void move_outlet(Engine& eng, const OutletControl& oc, const GateGeometry& gate, double t, double x_target,
                 double x_smooth, const std::deque<std::pair<double, double>>& xs_hist, double& rate,
                 double& last_control_t, double& opening) {
  const double H = gate.H, L_c = gate.L_c, x_out = gate.x_out, t_sample = gate.t_sample;
  const double outlet_rate_m_s = gate.rate_limit_m_s;
  const std::size_t nv = gate.velocity_samples;
  if (t - last_control_t >= oc.controller_interval_s - 0.5 * t_sample) {
    // feedback law: d(opening)/dt = (H / L_c) [g_x (x_target - x_jump) - g_v v_jump], clamped to
    // +-outlet_rate_m_s; applied in small steps at every sample so the gate moves smoothly
    double v_jump = 0;
    if (xs_hist.size() >= 2) {
      const auto& p0 = xs_hist[xs_hist.size() > nv ? xs_hist.size() - nv : 0];
      const auto& p1 = xs_hist.back();
      if (p1.first > p0.first) v_jump = (p1.second - p0.second) / (p1.first - p0.first);
    }
    rate = H / L_c * (oc.gain_position_per_s * (x_target - x_smooth) - oc.gain_velocity * v_jump);
    rate = std::clamp(rate, -outlet_rate_m_s, outlet_rate_m_s);
    last_control_t = t;
  }
  {
    double next = std::clamp(opening + rate * t_sample, 0.0, oc.max_opening_m);
    if (next < opening && oc.lowering == OutletControl::Lowering::clear) {
      // lowering = clear: never onto grains passing under it, stop at their top
      const GrainState& gg = eng.grains();
      double top = 0;
      for (std::size_t i = 0; i < gg.size(); ++i)
        if (std::fabs(gg.x[i] - x_out) < gg.r[i] && gg.z[i] < opening) top = std::max(top, gg.z[i] + gg.r[i]);
      next = std::max(next, std::min(opening, top));
    }
    if (next != opening) {
      opening = next;
      eng.set_plate_low(gate.plate, opening);
    }
  }
}

// The grains beyond the outlet (their total mass into q2_mass [kg]); a grain behind the back wall is an error.
std::vector<std::size_t> outlet_grains(const GrainState& g, double x_out, double d, double rho_p, double t,
                                       double& q2_mass) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.x[i] > x_out) out.push_back(i), q2_mass += sphere_mass(g.r[i], rho_p);
    else if (g.x[i] < -d)
      throw NumericalError(fmt::format("t = {:.4g} s: grain id {} lost behind the back wall (x = {:.4g} m)", t,
                                       g.id[i], g.x[i]));
  return out;
}

// Verdict when no bore reached the opening position within bore_timeout_s.
void bore_timeout(StandingJumpResult& R, const JumpEstimate& je, const SteadyCriteria& st, double x_target,
                  double x_smooth) {
  if (je.upstream_speed > 0 && je.froude < 1.0) {
    R.verdict = JumpVerdict::subcritical;
    R.verdict_detail = fmt::format("the incoming flow is subcritical (Fr = {:.2f} < 1 at {:.2f} m/s): no bore "
                                   "reached x = {:.2f} m within {:.1f} s", je.froude, je.upstream_speed, x_target,
                                   st.bore_timeout_s);
  } else {
    R.verdict = JumpVerdict::no_jump;
    R.verdict_detail = fmt::format("no bore reached x = {:.2f} m within {:.1f} s after the gate opened (jump "
                                   "estimate {:.2f} m)", x_target, st.bore_timeout_s, x_smooth);
  }
}

// Under control: the jump washed out through the outlet (beyond x_hi) or up to the reservoir gate (below x_lo)
// ends the run with its verdict (true).
bool left_the_chute(StandingJumpResult& R, const JumpEstimate& je, const OutletControl& oc, double t,
                    double x_smooth, double opening, double x_lo, double x_hi) {
  if (x_smooth > x_hi && je.upstream_speed > 0) {
    R.verdict = JumpVerdict::runaway;
    R.verdict_detail =
        fmt::format("the jump was washed out through the outlet at t = {:.2f} s (opening {:.3f} m)", t, opening);
    return true;
  }
  if (x_smooth < x_lo) {
    if (je.froude < 1.0) {
      R.verdict = JumpVerdict::subcritical;
      R.verdict_detail = fmt::format("the jump reached the chute's upstream end at t = {:.2f} s; the incoming flow is "
                                     "subcritical (Fr = {:.2f})", t, je.froude);
    } else {
      R.verdict = JumpVerdict::no_jump;
      R.verdict_detail = fmt::format("the jump reached the chute's upstream end at t = {:.2f} s with the outlet at "
                                     "{:.3f} m (of max {:.3f} m)", t, opening, oc.max_opening_m);
    }
    return true;
  }
  return false;
}

// The result's identification: scene, fidelity, dimension, threads, output paths.
StandingJumpResult result_header(const Scene& s) {
  StandingJumpResult R;
  R.scene_file = s.source.string();
  R.fidelity = s.fidelity;
  R.dim = s.dim;
  R.threads = s.run.threads;
  R.flux_csv = s.output.flux_csv;
  R.snapshot_dir = s.output.snapshot_dir;
  return R;
}

// The result's end state: timing, steps, the last jump position and outlet opening, the grains left.
void finish_result(StandingJumpResult& R, const Engine& eng, double wall_s, long particle_steps, double x_smooth,
                   double opening) {
  R.wall_s = wall_s;
  R.steps = eng.stats().steps;
  R.particle_steps_per_second = R.wall_s > 0 ? particle_steps / R.wall_s : 0;
  R.end_time_s = eng.time_s();
  R.jump_x_m = x_smooth;
  R.outlet_opening_m = opening;
  R.grains_end = eng.grains().size();
}

// Grains in the reservoir (x < x_gate) and their mass [kg].
long reservoir_count(const GrainState& g, double x_gate, double rho_p, double& mass) {
  long n = 0;
  mass = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.x[i] < x_gate) ++n, mass += sphere_mass(g.r[i], rho_p);
  return n;
}

SnapshotManifest snapshot_manifest(const Scene& s) {
  SnapshotManifest man;
  man.dim = s.dim, man.slope_deg = s.slope_deg, man.d_m = s.grains.d_m, man.rho_p = s.grains.rho_p;
  man.width_m = s.width_m, man.chute_length_m = s.chute_length_m, man.ignore_x_below_m = chute_start_m(s);
  return man;
}

// One row of the flux and controller time series: fluxes [grains], [kg/s], the jump estimate and its smoothed
// position [m], the outlet opening [m].
FluxSample flux_sample(double t, const std::string& phase, long q1, long q2, double q1_kg_s, double q2_kg_s,
                       const JumpEstimate& je, double x_smooth, double opening, std::size_t grains) {
  FluxSample fs;
  fs.time_s = t, fs.phase = phase, fs.q1_grains = q1, fs.q2_grains = q2;
  fs.q1_kg_s = q1_kg_s, fs.q2_kg_s = q2_kg_s;
  fs.jump_x_m = je.x_m, fs.jump_x_smooth_m = x_smooth, fs.outlet_opening_m = opening;
  fs.upstream_speed_m_s = je.upstream_speed, fs.upstream_froude = je.froude, fs.grains = grains;
  return fs;
}

void report_progress(const RunOptions& opt, const Engine& eng, clock_type::time_point wall0,
                     clock_type::time_point& last_progress, std::string phase) {
  const auto now = clock_type::now();
  if (std::chrono::duration<double>(now - last_progress).count() <= 0.5) return;
  last_progress = now;
  Progress p;
  p.time_s = eng.time_s();
  p.steps_done = eng.stats().steps;
  const double el = std::chrono::duration<double>(now - wall0).count();
  p.steps_per_second = el > 0 ? p.steps_done / el : 0;
  p.phase = std::move(phase);
  opt.progress(p);
}

}  // namespace

// One standing-jump run: the engine and the procedure's state. run(): fill, open the reservoir gate, then one
// sample() per flux sample until it returns a verdict (true).
struct JumpRun {
  static Scene prepared(const Scene& scene, const RunOptions& opt) {
    if (scene.kind != SceneKind::standing_jump)
      throw InputError(
          fmt::format("{}: scene.kind is '{}', not 'standing_jump'", scene.source.string(), to_string(scene.kind)));
    Scene s = scene;
    if (opt.threads) s.run.threads = *opt.threads;
    check_time_step(s);
    return s;
  }
  static Engine make_engine(const Scene& s, std::int64_t& next_id) {
    EngineConfig cfg = EngineConfig::from_scene(s);
    cfg.z_lost_m = (s.inflow.enabled ? 20.0 * s.inflow.thickness_m : s.reservoir.fill_height_m) + 100.0 * s.grains.d_m;
    GrainState g0 = initial_grains(s);  // the reservoir fill; an inflow's chute starts empty
    next_id = static_cast<std::int64_t>(g0.size());
    Engine eng(cfg, std::move(g0));
    // plates: 0 back wall, 1 reservoir gate (closed), 2 outlet gate (closed); an inflow: back wall, outlet gate
    if (s.inflow.enabled)
      eng.set_plates({{0.0, 0.0}, {s.chute_length_m, 0.0}});
    else
      eng.set_plates({{0.0, 0.0}, {s.reservoir.width_m, 0.0}, {s.chute_length_m, 0.0}});
    return eng;
  }

  JumpRun(const Scene& scene, const RunOptions& options) : s(prepared(scene, options)), opt(options) {
    if (s.inflow.enabled) {
      feed = std::make_unique<InflowFeed>();
      feed->tpl = developed_flow(s, opt.cache_dir);
      feed->u = s.inflow.speed_m_s;
      feed->x_enter = 0.5 * d * (1 + s.grains.size_spread);
      feed->x_release = x_gate;
      R.inflow.enabled = true;
      R.inflow.template_grains = feed->tpl.g.size();
      R.inflow.template_length_m = feed->tpl.length_m;
      R.inflow.template_wall_s = feed->tpl.wall_s;
      R.inflow.template_cached = feed->tpl.cached;
      R.inflow.target_kg_s = feed->tpl.mass_per_length * feed->u;
      // feed-forward: gate_feed_forward x the opening that passes the inflow at critical speed, h F^(2/3) (the
      // free overfall's critical depth (q^2/g cos zeta)^(1/3) of the flux h u)
      const double F = feed->u / std::sqrt(gravity_m_s2 * s.inflow.thickness_m * cos_z);
      R.inflow.gate_feed_forward_m =
          std::min(oc.max_opening_m, s.inflow.gate_feed_forward * s.inflow.thickness_m * std::cbrt(F * F));
      if (s.inflow.deposit_height_m > 0) prefill();
    }
  }

  // The chute as the jump it should hold: the kinematic zone and the developed flow up to the held position (the
  // template's images continued downstream, free, with their own velocities and spins), a lattice deposit at rest
  // of deposit_height_m from one grain diameter beyond it to the outlet. The prefill is not counted as injected.
  void prefill() {
    const double D = feed->x_release - feed->x_enter;
    feed->inject(eng, D / feed->u, next_id, s.grains.rho_p);
    feed->injected_kg = 0, feed->injected = 0;
    const GrainState& T = feed->tpl.g;
    const double L = feed->tpl.length_m, x_hold = x_gate + oc.open_at_fraction * L_c;
    for (std::size_t i = 0; i < T.size(); ++i) {
      const double x0 = feed->x_enter + T.x[i] + feed->tape_m;  // the tape's phase, continued: x0 - c L
      for (double c = std::ceil((x0 - x_hold) / L); x0 - c * L > feed->x_release; ++c) {
        eng.add_grain(next_id++, T.r[i], x0 - c * L, T.y[i], T.z[i], T.vx[i], T.vy[i], T.vz[i]);
        const std::size_t k = eng.grains().size() - 1;
        eng.set_velocity(k, T.vx[i], T.vy[i], T.vz[i], T.wx[i], T.wy[i], T.wz[i]);
      }
    }
    const double sp = s.init.spacing_m, x_dep = x_hold + d, r_max = 0.5 * d * (1 + s.grains.size_spread);
    Scene ds = s;
    ds.kind = SceneKind::periodic_chute;
    ds.chute_length_m = x_out - r_max - x_dep;
    ds.init.columns = static_cast<int>(std::floor(ds.chute_length_m / sp));
    ds.init.columns_y = lattice_columns_y(s);
    ds.init.rows = static_cast<int>(std::floor((s.inflow.deposit_height_m - s.init.lowest_row_z_m) / sp)) + 1;
    if (ds.init.columns < 1 || ds.init.rows < 1) return;
    const GrainState dep = make_lattice_grains(ds);
    for (std::size_t i = 0; i < dep.size(); ++i)
      eng.add_grain(next_id++, dep.r[i], x_dep + dep.x[i], dep.y[i], dep.z[i], dep.vx[i], dep.vy[i], dep.vz[i]);
  }

  const Scene s;
  const RunOptions& opt;
  // H: the reservoir gate's opening, or the inflow's thickness (the controller's scale) [m]
  const double d = s.grains.d_m, H = s.inflow.enabled ? s.inflow.thickness_m : s.reservoir.gate_opening_m;
  const double dt = s.run.dt_s;                                                     // [s]
  const double x_gate = chute_start_m(s), x_out = s.chute_length_m;                 // [m]
  const double cos_z = std::cos(s.slope_deg * pi / 180.0);
  const double L_c = x_out - x_gate;  // gate -> outlet [m]
  const SteadyCriteria& st = s.steady;
  const OutletControl& oc = s.outlet;
  std::int64_t next_id = 0;
  Engine eng = make_engine(s, next_id);
  StandingJumpResult R = result_header(s);
  const clock_type::time_point wall0 = clock_type::now();
  long particle_steps = 0;
  // top insertion slots across the reservoir (x; and y in 3-D), at the initial fill height
  const RefillSlots slots = s.inflow.enabled ? RefillSlots{} : refill_slots(s);
  std::mt19937_64 rng{s.init.seed + 0x9e3779b97f4a7c15ULL};
  long pending_insert = 0;
  double m_res_prev = 0, m_res = 0;
  long n_res_prev = 0;
  const SnapshotManifest man = snapshot_manifest(s);
  std::unique_ptr<SnapshotWriter> snaps;
  std::string phase = "bore";
  double opening = 0.0, x_target = x_gate + oc.open_at_fraction * L_c;
  double x_smooth = x_out, last_control_t = -1, rate = 0;
  std::deque<std::pair<double, double>> xs_hist;  // (t, x_smooth) over the last drift window
  double next_snapshot_t = -1;
  const long every = st.flux_every_steps;
  const double t_sample = every * dt;
  const double tau = oc.jump_smoothing_s;  // s: smoothing time of the jump position
  const std::size_t nv = static_cast<std::size_t>(oc.jump_velocity_samples);
  const double margin = oc.end_margin_over_d * d;  // [m]
  const std::size_t outlet_plate = s.inflow.enabled ? 1 : 2;
  const GateGeometry gate{H, L_c, x_out, t_sample, oc.max_gate_speed_m_s, nv, outlet_plate};
  std::unique_ptr<InflowFeed> feed;  // inflow scenes
  long samples = 0;
  clock_type::time_point last_progress;

  void advance(long n, bool record_contacts = false) {  // (recording: the last step's contacts, snapshots)
    if (record_contacts)
      eng.step_recording_contacts(n);
    else
      eng.step(n);
    particle_steps += n * static_cast<long>(eng.grains().size());
  }
  long count_reservoir(double& mass) const { return reservoir_count(eng.grains(), x_gate, s.grains.rho_p, mass); }
  void finish(JumpVerdict v, std::string detail) {
    R.verdict = v;
    R.verdict_detail = std::move(detail);
  }

  // The outlet opens at time t to its first opening (an inflow's feed-forward, else initial_opening_m) and the
  // controller takes over from there.
  void open_outlet(double t) {
    phase = "control";
    opening = feed ? R.inflow.gate_feed_forward_m : oc.initial_opening_m;
    eng.set_plate_low(outlet_plate, opening);
    R.outlet_open_time_s = t;
    last_control_t = t;
  }

  StandingJumpResult run() {
    // Phase 0: fill (settle with both gates closed), in chunks so that a stop signal is seen within 1000 steps
    // (an inflow starts at once into the empty chute)
    for (long done = 0; !feed && done < s.run.settle_steps; done += 1000) {
      throw_if_stop_signal(eng.time_s(), "settling", 0);
      advance(std::min(1000L, s.run.settle_steps - done));
    }
    R.gate_open_time_s = eng.time_s();
    if (feed && s.inflow.deposit_height_m > 0) {  // prefilled: the jump stands at its held position, the outlet opens
      x_smooth = x_target;
      open_outlet(eng.time_s());
    }
    if (!feed) {
      eng.set_plate_low(1, H);
      n_res_prev = count_reservoir(m_res_prev);
    }
    last_progress = clock_type::now();
    while (!sample()) {
    }
    if (snaps) {
      if (R.verdict != JumpVerdict::steady) R.snapshots_written = snaps->count();
      snaps->write_manifest();
    }
    if (s.output.snapshot_dir.empty()) R.snapshots_written = 0;
    finish_result(R, eng, std::chrono::duration<double>(clock_type::now() - wall0).count(), particle_steps, x_smooth,
                  opening);
    if (feed) {
      R.inflow.injected_kg = feed->injected_kg, R.inflow.released_kg = feed->released_kg;
      R.inflow.injected_grains = feed->injected;
      R.inflow.injection_time_s = eng.time_s() - R.gate_open_time_s;
    }
    if (!s.output.flux_csv.empty()) write_file_atomically(s.output.flux_csv, flux_csv_text(R.history));
    return R;
  }

  // One flux sample: advance, exchange grains (outlet removal, reservoir refill), the jump estimate, the steady
  // tests, the phase logic and the outlet gate. True when the run has its verdict.
  bool sample() {
    throw_if_stop_signal(eng.time_s(), phase, snaps ? snaps->count() : 0);
    advance(every, phase != "bore" && !s.output.snapshot_dir.empty() && s.output.snapshots > 0);
    ++samples;
    const double t = eng.time_s();
    // Q2: grains through the outlet (x beyond the outlet plate), removed
    double q2_mass = 0;
    const std::vector<std::size_t> out = outlet_grains(eng.grains(), x_out, d, s.grains.rho_p, t, q2_mass);
    long q1 = 0;
    double q1_mass = 0;
    if (feed) {
      // Q1: grains released at the end of the inflow's kinematic zone; then the template's next images enter
      const long before = feed->released;
      q1_mass = feed->release(eng, s.grains.rho_p);
      q1 = feed->released - before;
      if (!out.empty()) eng.remove_grains(out);
      feed->inject(eng, t_sample, next_id, s.grains.rho_p);
    } else {
      // Q1: net grains that left the reservoir since the last sample
      const long n_res = count_reservoir(m_res);
      q1 = n_res_prev - n_res;
      q1_mass = m_res_prev - m_res;
      if (!out.empty()) eng.remove_grains(out);
      // keep the reservoir full: insert as many as left, at free top slots
      pending_insert += std::max(0L, q1);
      if (pending_insert > 0) refill_reservoir(eng, s, slots, rng, pending_insert, next_id);
      n_res_prev = count_reservoir(m_res_prev);
    }
    R.grains_max = std::max(R.grains_max, eng.grains().size());

    // jump position and its smoothed value
    const JumpEstimate je = estimate_jump(eng.grains(), x_gate, x_out, d, cos_z);
    const double a = std::min(1.0, t_sample / tau);
    x_smooth += a * (je.x_m - x_smooth);
    FluxSample fs = flux_sample(t, phase, q1, static_cast<long>(out.size()), q1_mass / t_sample, q2_mass / t_sample, je,
                                x_smooth, opening, eng.grains().size());

    // steady-state tests (after the outlet opened)
    if (phase != "bore") steady_tests(fs, R, xs_hist, st, t, x_smooth, t_sample, d);
    R.history.push_back(fs);

    // phase logic and verdicts
    if (phase == "bore") {
      if (x_smooth <= x_target && je.found) {
        x_target = x_smooth;
        open_outlet(t);
      } else if (t - R.gate_open_time_s > st.bore_timeout_s) {
        bore_timeout(R, je, st, x_target, x_smooth);
        return true;
      }
    } else {
      move_outlet(eng, oc, gate, t, x_target, x_smooth, xs_hist, rate, last_control_t, opening);
      if (left_the_chute(R, je, oc, t, x_smooth, opening, x_gate + margin, x_out - margin)) return true;
      if (phase == "control" && R.strict_steady_time_s >= 0) {
        phase = "snapshots";
        R.wall_at_steady_s = std::chrono::duration<double>(clock_type::now() - wall0).count();
        next_snapshot_t = t;
        if (!s.output.snapshot_dir.empty() && s.output.snapshots > 0)
          snaps = std::make_unique<SnapshotWriter>(s.output.snapshot_dir, man);
      }
      if (phase == "snapshots" && t >= next_snapshot_t - 0.5 * t_sample) {
        if (snaps) snaps->write(eng.grains(), t, eng.contact_records());
        ++R.snapshots_written;
        next_snapshot_t += s.output.snapshot_interval_s;
        if (R.snapshots_written >= std::max(1, s.output.snapshots)) {
          finish(JumpVerdict::steady, fmt::format("standing jump at x = {:.2f} m", x_smooth));
          return true;
        }
      }
    }
    if (t - R.gate_open_time_s > st.max_time_s) {
      finish(JumpVerdict::timeout,
             fmt::format("no strict steady state within {:.1f} s after the gate opened "
                         "(jump at {:.2f} m, paper's test {})",
                         st.max_time_s, x_smooth, R.paper_steady_time_s >= 0 ? "passed" : "never passed"));
      return true;
    }
    if (opt.progress)
      report_progress(
          opt, eng, wall0, last_progress,
          fmt::format("{}: jump {:.2f} m, outlet {:.3f} m, {} grains", phase, x_smooth, opening, eng.grains().size()));
    return false;
  }
};

StandingJumpResult run_standing_jump(const Scene& scene, const RunOptions& opt) { return JumpRun(scene, opt).run(); }

std::string flux_csv_text(const std::vector<FluxSample>& h) {
  std::string o = "time_s,phase,q1_grains,q2_grains,q1_kg_s,q2_kg_s,jump_x_m,jump_x_smooth_m,outlet_opening_m,"
                  "upstream_speed_m_s,upstream_froude,grains,paper_test,strict_test\n";
  for (const auto& f : h)
    o += fmt::format("{:.6f},{},{},{},{:.6g},{:.6g},{:.4f},{:.4f},{:.5f},{:.4f},{:.4f},{},{},{}\n", f.time_s, f.phase,
                     f.q1_grains, f.q2_grains, f.q1_kg_s, f.q2_kg_s, f.jump_x_m, f.jump_x_smooth_m,
                     f.outlet_opening_m, f.upstream_speed_m_s, f.upstream_froude, f.grains, f.paper_test ? 1 : 0,
                     f.strict_test ? 1 : 0);
  return o;
}

std::string StandingJumpResult::verdict_message() const {
  return fmt::format("standing jump: verdict {}: {}", to_string(verdict), verdict_detail);
}

std::string StandingJumpResult::to_json() const {
  nlohmann::json j;
  j["scene"] = {{"file", scene_file}, {"kind", "standing_jump"}, {"dim", granjump::to_string(dim)},
                {"fidelity", fidelity}};
  j["verdict"] = to_string(verdict);
  j["verdict_detail"] = verdict_detail;
  auto opt_time = [](double t) { return t < 0 ? nlohmann::json(nullptr) : nlohmann::json(t); };
  j["times"] = {{"gate_open_s", gate_open_time_s},
                {"outlet_open_s", opt_time(outlet_open_time_s)},
                {"paper_steady_s", opt_time(paper_steady_time_s)},
                {"strict_steady_s", opt_time(strict_steady_time_s)},
                {"end_s", end_time_s}};
  j["jump"] = {{"x_m", jump_x_m}, {"outlet_opening_m", outlet_opening_m}};
  j["grains"] = {{"end", grains_end}, {"max", grains_max}};
  j["performance"] = {{"wall_s", wall_s}, {"steps", steps}, {"threads", threads},
                      {"particle_steps_per_second", particle_steps_per_second}};
  j["performance"]["wall_at_steady_s"] = wall_at_steady_s < 0 ? nlohmann::json(nullptr) : nlohmann::json(wall_at_steady_s);
  if (inflow.enabled)
    j["inflow"] = {{"template", {{"grains", inflow.template_grains}, {"length_m", inflow.template_length_m},
                                 {"wall_s", inflow.template_wall_s}, {"cached", inflow.template_cached}}},
                   {"target_mass_flux_kg_s", inflow.target_kg_s},
                   {"injected_mass_kg", inflow.injected_kg},
                   {"injected_mass_flux_kg_s", inflow.injected_kg_s()},
                   {"released_mass_kg", inflow.released_kg},
                   {"injected_grains", inflow.injected_grains},
                   {"inflow_time_s", inflow.injection_time_s},
                   {"gate_feed_forward_m", inflow.gate_feed_forward_m}};
  j["output"] = {{"snapshot_dir", snapshot_dir.string()}, {"snapshots", snapshots_written},
                 {"flux_csv", flux_csv.string()}, {"flux_samples", history.size()}};
  return j.dump(2) + "\n";
}

std::string StandingJumpResult::report() const {
  std::string o;
  o += fmt::format("scene {} (standing_jump, {}, fidelity {})\n", scene_file, granjump::to_string(dim), fidelity);
  o += fmt::format("verdict: {} ({})\n", to_string(verdict), verdict_detail);
  auto t = [](double v) { return v < 0 ? std::string("never") : fmt::format("t = {:.2f} s", v); };
  o += fmt::format("reservoir gate opened at t = {:.2f} s; outlet opened {}; paper's steady test first passed {}; "
                   "strict test first passed {}\n", gate_open_time_s, t(outlet_open_time_s), t(paper_steady_time_s),
                   t(strict_steady_time_s));
  o += fmt::format("end t = {:.2f} s: jump at x = {:.3f} m, outlet opening {:.4f} m, {} grains (max {})\n",
                   end_time_s, jump_x_m, outlet_opening_m, grains_end, grains_max);
  o += fmt::format("{} snapshots{}; {} flux samples{}\n", snapshots_written,
                   snapshot_dir.empty() ? "" : " in " + snapshot_dir.string(), history.size(),
                   flux_csv.empty() ? "" : " in " + flux_csv.string());
  if (inflow.enabled)
    o += fmt::format("inflow: {:.4g} kg/s entered over {:.2f} s against the target {:.4g} kg/s ({:+.3f} %); template "
                     "{} grains over {:.3f} m ({}); the outlet opened at {:.3f} m (feed-forward)\n",
                     inflow.injected_kg_s(), inflow.injection_time_s, inflow.target_kg_s,
                     inflow.target_kg_s > 0 ? 100 * (inflow.injected_kg_s() / inflow.target_kg_s - 1) : 0.0,
                     inflow.template_grains, inflow.template_length_m,
                     inflow.template_cached ? std::string("from the cache")
                                            : fmt::format("built in {:.2f} s", inflow.template_wall_s),
                     inflow.gate_feed_forward_m);
  o += fmt::format("wall {:.2f} s, {} steps, {:.4g} particle-steps/s, {} thread(s)\n", wall_s, steps,
                   particle_steps_per_second, threads);
  return o;
}

}  // namespace granjump::dem
