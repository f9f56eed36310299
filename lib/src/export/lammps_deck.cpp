// export/lammps_deck: granjump scenes as LAMMPS input decks (see granjump/export/lammps_deck.h).
#include "granjump/export/lammps_deck.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <sstream>

#include "granjump/platform/atomic_file.h"
#include "granjump/core/constants.h"
#include "granjump/core/errors.h"

namespace granjump::peer {

namespace fs = std::filesystem;

double damping_ratio_for_restitution(double e) {
  if (!(e > 0.0 && e <= 1.0)) throw InputError(fmt::format("restitution e = {}: expected 0 < e <= 1", e));
  const double l = std::log(e);
  return -l / std::sqrt(pi * pi + l * l);  // linear spring-dashpot, e = exp(-pi zeta / sqrt(1 - zeta^2))
}

double tsuji_alpha(double e) {
  // Tsuji, Tanaka & Ishida (1992) fit as coded in LAMMPS pair granular `damping tsuji`
  return 1.2728 + e * (-4.2783 + e * (11.087 + e * (-22.348 + e * (27.467 + e * (-18.022 + e * 4.8218)))));
}

double tsuji_input_for_damping_ratio(double beta) {
  const double target = 2.0 * beta;  // c_n / sqrt(m_eff k_n)
  if (!(target >= 0.0) || target > tsuji_alpha(0.0))
    throw InputError(fmt::format("damping ratio {:.6g}: LAMMPS damping tsuji reaches c_n/sqrt(m k_n) <= {:.4f} "
                                 "(damping ratio <= {:.4f}), this needs {:.4f}",
                                 beta, tsuji_alpha(0.0), tsuji_alpha(0.0) / 2, target));
  if (target <= tsuji_alpha(1.0)) return 1.0;
  double lo = 0.0, hi = 1.0;  // alpha decreases monotonically on [0, 1] (tested)
  for (int i = 0; i < 200 && hi - lo > 1e-16; ++i) {
    const double mid = 0.5 * (lo + hi);
    (tsuji_alpha(mid) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double tsuji_input_for_restitution(double e) {
  const double beta = damping_ratio_for_restitution(e);
  if (2.0 * beta > tsuji_alpha(0.0))
    throw InputError(fmt::format("restitution e = {}: LAMMPS damping tsuji cannot damp that much (c_n/sqrt(m k_n) "
                                 "<= {:.4f}, e = {} needs {:.4f}); expected e >= 0.075",
                                 e, tsuji_alpha(0.0), e, 2.0 * beta));
  return tsuji_input_for_damping_ratio(beta);
}

namespace {
std::string num(double v) { return fmt::format("{}", v); }  // shortest text that reads back exactly
}  // namespace

std::string LammpsGranularModel::text() const {
  return fmt::format("hooke {} {} tangential linear_history {} 0.0 {} damping tsuji limit_damping", num(kn_n_m),
                     num(e_in), num(kt_n_m), num(mu));
}

LammpsGranularModel lammps_pair_model(const dem::ContactLaw& law, double ri_m, double rj_m) {
  const double kn = law.pair_stiffness(ri_m, rj_m);
  return {kn, tsuji_input_for_damping_ratio(law.beta), law.tangential_stiffness(kn), law.mu};
}

LammpsGranularModel lammps_wall_model(const dem::ContactLaw& law, double ri_m, double mu_wall) {
  const double kw = law.wall_stiffness(ri_m);
  return {kw, tsuji_input_for_damping_ratio(law.beta), law.tangential_stiffness(kw), mu_wall};
}

namespace {

using dem::Dimension;
using dem::GrainState;
using dem::Scene;

// Atom types: one type when k_n is one number; otherwise `bins` equal-width bins of the radius, each pair
// of types getting the series k_n of the bins' mean radii (granjump: 2 E r_i r_j / (r_i + r_j)).
struct Typing {
  int types = 1;
  std::vector<int> type_of;           // per grain, 1-based
  std::vector<double> r_type;         // representative radius of each type (mean radius of its grains)
  std::vector<double> r_lower;        // lower radius edge of each type's bin (type 1: 0) [m]
  double lo_m = 0, bin_width_m = 0;
  double max_error = 0;
};

// lo_r, hi_r: the radius range binned (standing_jump: the whole spread, since grains inserted later have any
// radius in it); NaN: the range of `g`.
Typing assign_types(const Scene& s, const GrainState& g, int bins, double lo_r = std::numeric_limits<double>::quiet_NaN(),
                    double hi_r = std::numeric_limits<double>::quiet_NaN()) {
  Typing t;
  const std::size_t n = g.size();
  t.type_of.assign(n, 1);
  if (s.grains.kn_n_m > 0 || n == 0) {
    double rsum = 0;
    for (double r : g.r) rsum += r;
    t.r_type = {n ? rsum / static_cast<double>(n) : s.grains.d_m / 2};
    t.r_lower = {0.0};
    return t;
  }
  if (bins < 1) throw InputError(fmt::format("stiffness_types = {}: expected >= 1", bins));
  const auto [lo_it, hi_it] = std::minmax_element(g.r.begin(), g.r.end());
  const double lo = std::isnan(lo_r) ? *lo_it : std::min(lo_r, *lo_it);
  const double hi = std::isnan(hi_r) ? *hi_it : std::max(hi_r, *hi_it);
  const double w = (hi - lo) / bins;
  t.lo_m = lo, t.bin_width_m = w;
  std::vector<double> sum(bins, 0.0);
  std::vector<int> count(bins, 0);
  for (std::size_t i = 0; i < n; ++i) {
    int b = w > 0 ? static_cast<int>((g.r[i] - lo) / w) : 0;
    b = std::clamp(b, 0, bins - 1);
    t.type_of[i] = b;
    sum[b] += g.r[i], ++count[b];
  }
  // drop empty bins, renumber the rest 1..types
  std::vector<int> renum(bins, 0);
  t.r_type.clear();
  for (int b = 0; b < bins; ++b)
    if (count[b] > 0) {
      renum[b] = static_cast<int>(t.r_type.size());
      t.r_type.push_back(sum[b] / count[b]);
    }
  t.types = static_cast<int>(t.r_type.size());
  for (auto& ty : t.type_of) ty = renum[ty] + 1;
  t.r_lower.clear();
  for (int b = 0; b < bins; ++b)
    if (count[b] > 0) t.r_lower.push_back(t.r_lower.empty() ? 0.0 : lo + b * w);
  // worst stiffness error over the extremes of each bin pair (k_n is monotone in both radii)
  const dem::ContactLaw law = dem::ContactLaw::of(s.grains);
  auto kn = [&](double a, double b) { return law.pair_stiffness(a, b); };
  for (int b1 = 0; b1 < bins; ++b1)
    for (int b2 = 0; b2 < bins; ++b2) {
      if (!count[b1] || !count[b2]) continue;
      const double kl = kn(t.r_type[renum[b1]], t.r_type[renum[b2]]);
      for (double a : {lo + b1 * w, lo + (b1 + 1) * w})
        for (double b : {lo + b2 * w, lo + (b2 + 1) * w}) t.max_error = std::max(t.max_error, std::abs(kl / kn(a, b) - 1));
    }
  // walls: granjump k_w = E r_i (a grain of the same radius in series); LAMMPS: E r_type per type
  for (int b = 0; b < bins; ++b) {
    if (!count[b]) continue;
    for (double a : {lo + b * w, lo + (b + 1) * w})
      t.max_error = std::max(t.max_error, std::abs(t.r_type[renum[b]] / a - 1));
  }
  return t;
}

// Box along the chute [x_lo, x_hi] and the normal extent (periodic chute: the period and twice the top).
struct DataBox {
  double x_lo = 0, x_hi = 0, top = 0;
  int atom_types = 1;
};

std::string data_file_text(const Scene& s, const GrainState& g, const Typing& t, const DataBox& box) {
  const bool two_d = s.dim == Dimension::two_d;
  std::string out = fmt::format("granjump grains of {} ({}, SI units; LAMMPS {} = chute {})\n\n{} atoms\n{} atom types\n\n",
                                s.source.filename().string(), to_string(s.dim), two_d ? "x,y" : "x,y,z",
                                two_d ? "x,z" : "x,y,z", g.size(), box.atom_types);
  const double L = s.chute_length_m;
  out += fmt::format("{} {} xlo xhi\n", num(box.x_lo), num(box.x_hi));
  if (two_d)
    out += fmt::format("0 {} ylo yhi\n-0.5 0.5 zlo zhi\n", num(box.top));
  else
    out += fmt::format("0 {} ylo yhi\n0 {} zlo zhi\n", num(s.width_m), num(box.top));
  // atom-ID atom-type diameter density x y z; LAMMPS IDs start at 1: LAMMPS id = granjump id + 1
  out += "\nAtoms # sphere\n\n";
  const bool wrap = s.kind == dem::SceneKind::periodic_chute;
  for (std::size_t i = 0; i < g.size(); ++i) {
    double x = g.x[i];
    if (wrap) x -= L * std::floor(x / L);
    if (two_d)
      out += fmt::format("{} {} {} {} {} {} 0\n", g.id[i] + 1, t.type_of[i], num(2 * g.r[i]), num(s.grains.rho_p), num(x),
                         num(g.z[i]));
    else {
      double y = g.y[i] - s.width_m * std::floor(g.y[i] / s.width_m);
      out += fmt::format("{} {} {} {} {} {} {}\n", g.id[i] + 1, t.type_of[i], num(2 * g.r[i]), num(s.grains.rho_p), num(x),
                         num(y), num(g.z[i]));
    }
  }
  out += "\nVelocities\n\n";  // atom-ID vx vy vz wx wy wz
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (two_d)
      out += fmt::format("{} {} {} 0 0 0 {}\n", g.id[i] + 1, num(g.vx[i]), num(g.vz[i]), num(-g.wy[i]));
    else
      out += fmt::format("{} {} {} {} {} {} {}\n", g.id[i] + 1, num(g.vx[i]), num(g.vy[i]), num(g.vz[i]), num(g.wx[i]),
                         num(g.wy[i]), num(g.wz[i]));
  }
  return out;
}


// The standing-jump deck (manuals/scaling-out.md "Standing jump"): reservoir, gates, refill, outlet removal,
// the outlet gate fixed or replayed, snapshots. Every number it writes is the scene's. The plan (gate, types,
// geometry) first, then the text in the order LAMMPS reads it.
struct JumpDeckWriter {
  const Scene& s;
  const GrainState& g;
  const LammpsDeckOptions& o;
  LammpsDeck deck;
  std::string in;  // in.lammps
  bool two_d = true;
  std::string src;
  double d = 0, dt = 0, H = 0, x_gate = 0, x_out = 0, fill = 0, t_chunk = 0, t_open = 0;  // [m], [s]
  long every = 0;
  double fixed = -1;  // fixed outlet opening [m], < 0: schedule
  int n_snaps = 0;
  std::vector<double> opening;    // during chunk k (0-based) [m]
  std::vector<long> snap_chunks;  // 1-based chunk numbers whose end gets a snapshot dump
  long n_chunks = 0;
  double r_mean = 0, r_lo = 0, r_hi = 0, r_max = 0, slot = 0;  // [m]
  Typing t;
  int fresh = 1;
  dem::ContactLaw law;
  double zeta = 0, e_in = 1, skin = 0;
  int nsx = 1, nsz = 1, nsy = 1;
  long capacity = 0;
  double gate_t = 0, box_top = 0, region_top = 0, x_lo = 0, x_hi = 0;  // [m]
  std::string normal;
  JumpDeckWriter(const Scene& scene, const GrainState& grains, const LammpsDeckOptions& options)
      : s(scene), g(grains), o(options) {}
  long lmp_seed(int k) const {
    return static_cast<long>(1 + (s.init.seed * 7919 + static_cast<std::uint64_t>(k) * 104729) % 900000000);
  }

  std::string group_of(int a) const { return t.types > 1 ? fmt::format("type{}", a) : std::string("all"); }
  std::string wall_model(int a, double mu_wall) const {  // a wall touched by atom type a
    return "granular " + lammps_wall_model(law, t.r_type[a - 1], mu_wall).text();
  }
  static constexpr const char* dump_cols = "id radius x y z vx vy vz omegax omegay omegaz";

  LammpsDeck write() {
    two_d = s.dim == Dimension::two_d;
    src = s.source.string();
    if (!two_d && !(s.width_m > 0))
      throw InputError(fmt::format("{}: chute.width_m = {}: a 3-D deck needs a periodic width > 0 m", src, s.width_m));
    d = s.grains.d_m, dt = s.run.dt_s, H = s.reservoir.gate_opening_m;
    x_gate = s.reservoir.width_m, x_out = s.chute_length_m, fill = s.reservoir.fill_height_m;
    every = s.steady.flux_every_steps;
    t_chunk = static_cast<double>(every) * dt;              // one flux sample [s]
    t_open = static_cast<double>(s.run.settle_steps) * dt;  // reservoir gate opens [s]

    plan_gate();
    plan_types_and_slots();
    differences();
    header();
    setup();
    fill_and_open();
    sample_loop();
    deck.input = std::move(in);
    deck.data = data_file_text(s, g, t, {x_lo, x_hi, box_top, fresh});
    return deck;
  }
  void plan_gate() {
    // The outlet gate: a fixed opening or a recorded schedule (one opening per flux sample)
    fixed = o.gate_opening_m;
    if (fixed < 0 && o.gate_opening_over_H > 0) fixed = o.gate_opening_over_H * H;
    if ((fixed >= 0) == o.gate_schedule.has_value())
      throw InputError(fmt::format(
          "{}: a standing_jump deck needs its outlet gate, exactly one of: --gate-opening M (a fixed opening) or "
          "--gate-schedule FLUX_CSV (the opening recorded by `granjump simulate`, [output] flux_csv); granjump's "
          "feedback controller cannot run inside LAMMPS",
          src));
    n_snaps = o.snapshots >= 0 ? o.snapshots : (s.output.snapshots > 0 ? s.output.snapshots : 10);
    if (fixed >= 0) {
      if (!(fixed > 0 && fixed <= s.outlet.max_opening_m))
        throw InputError(fmt::format("--gate-opening {} m: expected 0 < opening <= outlet.max_opening_m = {} m of {}",
                                     fixed, s.outlet.max_opening_m, src));
      const double run_time = o.run_time_s > 0 ? o.run_time_s : s.steady.max_time_s;
      if (!(run_time > 0) || !std::isfinite(run_time))
        throw InputError(fmt::format("--run-time {} s: expected > 0", run_time));
      const long n = std::max<long>(1, static_cast<long>(std::ceil(run_time / t_chunk - 1e-9)));
      opening.assign(static_cast<std::size_t>(n), fixed);
      deck.gate = fmt::format("fixed opening {:.6g} m", fixed);
    } else {
      const GateSchedule& gs = *o.gate_schedule;
      if (gs.time_s.empty()) throw InputError(fmt::format("{}: the gate schedule has no rows", gs.source.string()));
      if (o.run_time_s > 0)
        throw InputError(
            fmt::format("--run-time: a replayed gate schedule ({}) sets the run's end", gs.source.string()));
      for (std::size_t k = 0; k < gs.time_s.size(); ++k) {
        const double expected = t_open + static_cast<double>(k + 1) * t_chunk;
        if (std::abs(gs.time_s[k] - expected) > 0.1 * t_chunk)
          throw InputError(fmt::format(
              "{}: row {} time_s = {} s: expected {:.6f} s (settle_steps {} x dt {} s + {} x flux_every_steps {} x dt) "
              "for scene {} at fidelity '{}': the schedule was recorded for another scene, fidelity or time step",
              gs.source.string(), k + 2, gs.time_s[k], expected, s.run.settle_steps, num(dt), k + 1, every, src,
              s.fidelity));
      }
      opening = gs.opening_m;
      for (double v : opening)
        if (v > s.outlet.max_opening_m + 1e-9)
          throw InputError(fmt::format("{}: outlet_opening_m = {} m above outlet.max_opening_m = {} m of {}",
                                       gs.source.string(), v, s.outlet.max_opening_m, src));
      // snapshots where granjump took them: from its first strict steady sample, every snapshot_interval_s
      // (at the first sample at or after each due time, half a sample early allowed), as dem/standing_jump.cpp
      std::size_t first = gs.strict_test.size();
      for (std::size_t k = 0; k < gs.strict_test.size(); ++k)
        if (gs.strict_test[k]) {
          first = k;
          break;
        }
      if (first < gs.time_s.size() && n_snaps > 0) {
        double next_t = gs.time_s[first];
        for (std::size_t k = first; k < gs.time_s.size(); ++k)
          if (gs.time_s[k] >= next_t - 0.5 * t_chunk) {
            snap_chunks.push_back(static_cast<long>(k) + 1);
            next_t += s.output.snapshot_interval_s;
            if (static_cast<int>(snap_chunks.size()) >= n_snaps) break;
          }
      }
      deck.gate = "schedule " + gs.source.string();
    }
    n_chunks = static_cast<long>(opening.size());
    if (snap_chunks.empty() && n_snaps > 0) {
      // no steady state recorded (fixed gate, or a run that never passed the strict test): the last
      // `snapshots` samples snapshot_interval_s apart, ending with the run
      for (int j = n_snaps - 1; j >= 0; --j) {
        const long k = n_chunks - std::lround(j * s.output.snapshot_interval_s / t_chunk);
        if (k >= 1 && (snap_chunks.empty() || k > snap_chunks.back())) snap_chunks.push_back(k);
      }
    }
    for (long k : snap_chunks) deck.snapshot_times_s.push_back(t_open + static_cast<double>(k) * t_chunk);
    deck.chunks = n_chunks;
  }
  void plan_types_and_slots() {
    // Atom types: the whole radius spread is binned (grains inserted later can have any radius in it), plus one
    // transient type for grains just created (retyped by radius before the next step)
    r_mean = 0.5 * d, r_lo = r_mean * (1 - s.grains.size_spread), r_hi = r_mean * (1 + s.grains.size_spread);
    t = assign_types(s, g, o.stiffness_types, r_lo, r_hi);
    fresh = t.types + 1;
    deck.data_file = o.data_file;
    deck.grains = g.size();
    deck.atom_types = fresh;
    deck.max_stiffness_error = t.max_error;
    law = dem::ContactLaw::of(s.grains);
    zeta = law.beta;
    e_in = tsuji_input_for_damping_ratio(zeta);
    skin = s.run.skin_over_d * d;
    deck.total_steps = s.run.settle_steps + n_chunks * every;
    deck.end_time_s = static_cast<double>(deck.total_steps) * dt;
    deck.depth_window_steps = 0;

    // Refill slots, as dem/standing_jump.cpp: 2.2 r_max apart, nsx across the reservoir (and nsy across the
    // width in 3-D), rows at z = r_max + j slot for j < nsz (up to the fill height)
    r_max = r_hi, slot = 2.2 * r_max;
    nsx = std::max(1, static_cast<int>((x_gate - 2.5 * r_max) / slot - 0.25));
    nsz = std::max(1, static_cast<int>((fill - r_max) / slot) + 1);
    nsy = two_d ? 1 : std::max(1, static_cast<int>(s.width_m / slot));
    capacity = static_cast<long>(nsx) * nsy;
    gate_t = 0.01 * d;  // gate plate thickness [m] (granjump's plates have none)
    double top = 0;
    for (std::size_t i = 0; i < g.size(); ++i) top = std::max(top, g.z[i] + g.r[i]);
    box_top = std::max(top, fill + r_max) + 4 * d;  // lower bound of the shrink-wrapped normal extent
    region_top = 10 * box_top + s.outlet.max_opening_m;
    x_lo = -2 * d, x_hi = x_out + 20 * d;
    normal = two_d ? "y" : "z";
  }
  void differences() {
    deck.differences = {
        "contact law: as in the periodic-chute decks (tangential history rotated, not projected; torque lever arm "
        "r_i - delta/2; neighbour-list criterion; round-off), so only averages compare",
        fmt::format(
            "gates: granjump's plates are vertical segments of no thickness (x = x_p, z >= z_low) with contacts "
            "on the face and the lower edge; here a fix wall/gran/region on a block {} m (0.01 d) thick "
            "centred on the plate, contacts on faces, edges and corners; same stiffness, dashpot, mu_w",
            num(gate_t)),
        "reservoir gate closed while filling: fix wall/gran xplane NULL x_gate (a full plane; the reservoir grains "
        "are all on its upstream side, as with granjump's closed plate); opened to H after settle_steps",
        fmt::format(
            "refill: granjump inserts, every flux sample, as many grains as left the reservoir (x < gate), at "
            "rest, at free slots of a grid over the reservoir (2.2 r_max apart, up to fill_height_m) above the "
            "local pile top, lowest first; here, when grains are pending (pending += grains that left, every "
            "sample), a grain is created at every slot of the same grid ({} per row), those within 2 r_max of "
            "any grain are deleted (delete_atoms overlap: a free slot as granjump's test, the pile top implied), "
            "and of the free slots the lowest rows are kept until they hold the pending count (the last row "
            "kept whole: up to one row more than pending, paid back by the next samples); no half-slot shift of "
            "odd rows; radii uniform in d (1 +- size_spread) as granjump's; the run after an insertion does "
            "LAMMPS's full set-up (delete_atoms re-initialises it)",
            capacity),
        "outlet removal: fix evaporate removes every grain beyond the outlet (x > chute length) every flux sample, as "
        "granjump does",
        "IDs: LAMMPS id = granjump id + 1 for the initial fill; inserted grains get LAMMPS's next free ids",
        "the feedback controller and the steady-state tests do not run in LAMMPS: the outlet opening is replayed or "
        "fixed, and the snapshots are taken at fixed times (see below)",
    };
    if (fixed < 0)
      deck.differences.push_back(
          "gate schedule: granjump holds each opening for one sample and steps between samples; here the opening is "
          "linear in time within each sample, through the midpoints between granjump's successive openings (time-"
          "centred; it differs from granjump's by at most half of one sample's change); granjump never lowers the gate "
          "onto grains passing under it, which the recorded openings already contain for granjump's grains but which "
          "is not re-applied to LAMMPS's");
    else
      deck.differences.push_back(
          "fixed gate: granjump keeps the outlet closed until the bore reaches open_at_fraction of the chute and then "
          "moves it by feedback; here it opens to the fixed opening together with the reservoir gate and stays there, "
          "so a standing jump forms only if that opening suits the flow (check the snapshots)");
    if (t.types > 1)
      deck.differences.push_back(fmt::format(
          "k_n = 2 E r_i r_j/(r_i + r_j) per pair is binned: {} atom types by radius over the whole spread (largest "
          "k_n error {:.2f} %), plus type {} for grains just inserted, retyped by mass before the next step",
          t.types, 100 * t.max_error, fresh));
  }
  void header() {
    in += fmt::format("# LAMMPS deck written by `granjump export` from {} ({} {}, fidelity '{}').\n",
                      s.source.filename().string(), to_string(s.kind), to_string(s.dim), s.fidelity);
    in +=
        "# Run: mpirun -np N lmp -in in.lammps   (GRANULAR package; `-in FILE`, not stdin: the sample loop uses jump "
        "SELF)\n";
    in += "# Units SI. ";
    in += two_d ? "Axes: LAMMPS 2-D is its x-y plane: LAMMPS x = chute x (down the slope), LAMMPS y = chute z\n"
                  "# (normal to the base), LAMMPS omega_z = -(chute omega_y). Spheres confined to the plane by fix "
                  "enforce2d.\n"
                : "Axes: the chute's (x down the slope, y across, periodic, z normal to the base).\n";
    in += fmt::format(
        "# The paper's set-up (sec. 2.1-2.2): back wall x = 0, reservoir gate x = {} m with opening H = {} m, base z = "
        "0\n"
        "# with mu_b = {}, outlet gate x = {} m; walls mu_w = {}. Contact law = granjump's (dem/engine.h): k_n, "
        "dashpot\n"
        "# damping ratio {:.10f} (e = {}; `damping tsuji` input {:.15f}), limit_damping, k_t = {} k_n, mu = {}.\n",
        num(x_gate), num(H), num(s.mu_b), num(x_out), num(s.mu_w), zeta, s.grains.e, e_in, law.kt_over_kn,
        num(s.grains.mu));
    in += fmt::format(
        "# Sequence: fill for {} steps (both gates closed), open the reservoir gate, then {} flux samples of {} steps\n"
        "# ({} s each; one `run` each): after every sample the grains that left the reservoir are counted and as many\n"
        "# inserted at its top; fix evaporate removes the grains beyond the outlet.\n",
        s.run.settle_steps, n_chunks, every, num(t_chunk));
    if (fixed >= 0)
      in += fmt::format("# OUTLET GATE: FIXED opening {} m from the reservoir gate's opening on (t = {} s).\n",
                        num(fixed), num(t_open));
    else
      in += fmt::format(
          "# OUTLET GATE: SCHEDULE replayed from {} (the opening granjump's controller set, one value per\n"
          "# flux sample), gate.txt: the opening at the end of each sample, linear within it.\n",
          o.gate_schedule->source.filename().string());
    in += "# Differences from granjump's engine and procedure:\n";
    for (const auto& diff : deck.differences) in += "#  - " + diff + "\n";
    in += fmt::format(
        "# Output: snap.<step>.txt (dump custom: id radius x y z vx vy vz omegax omegay omegaz) at t = {} s\n"
        "# ({}), read by: {}\n"
        "# flux.lammps.txt every sample: time, atoms, reservoir atoms, removed and inserted totals, outlet opening;\n"
        "# at the end one line `GRANJUMP_PEER engine=lammps kind=standing_jump ... removed=... inserted=...`.\n\n",
        [&] {
          std::string ts;
          for (double v : deck.snapshot_times_s) ts += (ts.empty() ? "" : ", ") + fmt::format("{:.4f}", v);
          return ts.empty() ? std::string("none") : ts;
        }(),
        fixed >= 0 ? "the last samples of the run" : "where granjump took its snapshots", measure_command(s));
  }
  void setup() {
    in += "units           si\n";
    in += fmt::format("dimension       {}\n", two_d ? 2 : 3);
    in += "atom_style      sphere\natom_modify     map array\n";
    in += two_d ? "boundary        f fm p\n" : "boundary        f p fm\n";
    in += "newton          off\ncomm_modify     vel yes\n";
    in += fmt::format("read_data       {}\n\n", o.data_file);

    in += "pair_style      granular\n";
    auto r_of_type = [&](int a) { return a <= t.types ? t.r_type[a - 1] : r_mean; };
    for (int a = 1; a <= fresh; ++a)
      for (int b = a; b <= fresh; ++b) {
        in +=
            fmt::format("pair_coeff      {} {} {}\n", a, b, lammps_pair_model(law, r_of_type(a), r_of_type(b)).text());
      }
    if (t.types > 1)
      for (int a = 1; a <= t.types; ++a) in += fmt::format("group           type{} type {}\n", a, a);
    const std::string out_gate_region =
        two_d ? fmt::format(
                    "region          outlet_gate block {} {} 0 {} INF INF side out move NULL v_gz NULL units box\n",
                    num(x_out - gate_t / 2), num(x_out + gate_t / 2), num(region_top))
              : fmt::format(
                    "region          outlet_gate block {} {} INF INF 0 {} side out move NULL NULL v_gz units box\n",
                    num(x_out - gate_t / 2), num(x_out + gate_t / 2), num(region_top));
    in += "variable        gz equal 0.0   # outlet gate closed (its lower edge at the base)\n";
    in += out_gate_region;
    for (int a = 1; a <= t.types; ++a) {
      in += fmt::format("fix             base{} {} wall/gran {} {}plane 0.0 NULL\n", a, group_of(a),
                        wall_model(a, s.mu_b), normal);
      in += fmt::format("fix             back{} {} wall/gran {} xplane 0.0 NULL\n", a, group_of(a),
                        wall_model(a, s.mu_w));
      in += fmt::format("fix             resclosed{} {} wall/gran {} xplane NULL {}\n", a, group_of(a),
                        wall_model(a, s.mu_w), num(x_gate));
      in += fmt::format("fix             outgate{} {} wall/gran/region {} region outlet_gate\n", a, group_of(a),
                        wall_model(a, s.mu_w));
    }
    in += fmt::format("\nneighbor        {} bin\nneigh_modify    delay 0 every 1 check yes\n\n", num(skin));
    in += "fix             integrate all nve/sphere\n";
    if (two_d) in += "fix             plane all enforce2d\n";
    const double zr = s.slope_deg * pi / 180.0;
    // gravity in the chute frame: (g sin zeta, 0, -g cos zeta), sec. 2.1
    in += two_d ? fmt::format("fix             gravity all gravity {} vector {} {} 0.0\n", num(gravity_m_s2),
                              num(std::sin(zr)), num(-std::cos(zr)))
                : fmt::format("fix             gravity all gravity {} vector {} 0.0 {}\n", num(gravity_m_s2),
                              num(std::sin(zr)), num(-std::cos(zr)));
    in += fmt::format("region          reservoir block INF {} INF INF INF INF units box\n", num(x_gate));
    in += fmt::format("region          beyond_outlet block {} INF INF INF INF INF units box\n", num(x_out));
    in += fmt::format("compute         vx all reduce ave vx\ncompute         height all reduce ave {}\n", normal);
    in += "thermo_style    custom step time atoms c_vx c_height   # computes current at every run's end\n";
    in += fmt::format("thermo          {}\nthermo_modify   lost error norm no\ntimestep        {}\n",
                      std::max<long>(1, o.thermo_every_steps), num(dt));
    if (o.dump_every_steps > 0)
      in += fmt::format("dump            movie all custom {} dump.*.txt {}\ndump_modify     movie sort id\n",
                        o.dump_every_steps, dump_cols);
  }
  void fill_and_open() {
    in += "\n# Fill: settle with both gates closed\n";
    in += fmt::format("run             {}\n", s.run.settle_steps);
    in += "\n# Open the reservoir gate to H; remove grains beyond the outlet every flux sample\n";
    for (int a = 1; a <= t.types; ++a) in += fmt::format("unfix           resclosed{}\n", a);
    in += two_d ? fmt::format("region          reservoir_gate block {} {} {} {} INF INF side out units box\n",
                              num(x_gate - gate_t / 2), num(x_gate + gate_t / 2), num(H), num(region_top))
                : fmt::format("region          reservoir_gate block {} {} INF INF {} {} side out units box\n",
                              num(x_gate - gate_t / 2), num(x_gate + gate_t / 2), num(H), num(region_top));
    for (int a = 1; a <= t.types; ++a)
      in += fmt::format("fix             resgate{} {} wall/gran/region {} region reservoir_gate\n", a, group_of(a),
                        wall_model(a, s.mu_w));
    in += fmt::format("fix             outlet all evaporate {} 1000000000 beyond_outlet {}\n", every, lmp_seed(1));
    if (fixed >= 0) in += fmt::format("variable        gz equal {}\n", num(fixed));

    in += "\n# Refill bookkeeping (granjump: insert as many grains as left the reservoir, at its top)\n";
    in += "variable        nres_prev equal $(count(all,reservoir))\n";
    in +=
        "variable        pending equal 0\nvariable        need equal 0\ngroup           fresh empty\n"
        "group           dropr empty\ngroup           drop empty\nvariable        pre string no\n"
        "variable        inserted equal 0\n";
    in += fmt::format("variable        dnew atom random({},{},{})\n", num(2 * r_lo), num(2 * r_hi), lmp_seed(2));
    {
      std::string tnew = "1";
      const double rho = s.grains.rho_p;
      for (int a = 2; a <= t.types; ++a) {
        const double r = t.r_lower[a - 1];
        tnew += fmt::format("+(mass>{})", num(rho * 4.0 / 3.0 * pi * r * r * r));
      }
      in += fmt::format("variable        tnew atom {}   # type by mass = by radius (bins of the data file)\n", tnew);
    }
    // lattice: slot centres at x = r_max + (i + 1/2) slot, y = (j + 1/2) slot (3-D), normal = r_max + k slot
    auto frac = [](double v) { return v - std::floor(v); };
    const double fx = frac((r_max + 0.5 * slot) / slot), fn = frac(r_max / slot);
    in += two_d ? fmt::format("lattice         sq {} origin {} {} 0.0\n", num(slot), num(fx), num(fn))
                : fmt::format("lattice         sc {} origin {} 0.5 {}\n", num(slot), num(fx), num(fn));
    // per slot row j (centre z_j = r_max + j slot, j < nsz): its lattice points ("slots<j>"); "slots": all rows
    for (int j = 0; j < nsz; ++j) {
      const double zj = r_max + j * slot;
      in += two_d ? fmt::format("region          slots{} block {} {} {} {} {} {} units box\n", j, num(r_max),
                                num(r_max + nsx * slot), num(zj - 0.5 * slot), num(zj + 0.5 * slot), num(-0.5 * slot),
                                num(0.5 * slot))
                  : fmt::format("region          slots{} block {} {} 0 {} {} {} units box\n", j, num(r_max),
                                num(r_max + nsx * slot), num(nsy * slot), num(zj - 0.5 * slot), num(zj + 0.5 * slot));
    }
    {
      const double z_lo = r_max - 0.5 * slot, z_top = r_max + (nsz - 1) * slot, z_hi = z_top + 0.5 * slot;
      in += two_d ? fmt::format("region          slots block {} {} {} {} {} {} units box\n", num(r_max),
                                num(r_max + nsx * slot), num(z_lo), num(z_hi), num(-0.5 * slot), num(0.5 * slot))
                  : fmt::format("region          slots block {} {} 0 {} {} {} units box\n", num(r_max),
                                num(r_max + nsx * slot), num(nsy * slot), num(z_lo), num(z_hi));
    }
    {
      std::string list;
      for (long k : snap_chunks) list += fmt::format("{} ", k);
      in += fmt::format("variable        snapk index {}{}   # samples ending with a snapshot (then a sentinel)\n", list,
                        n_chunks + 1000000);
    }
    in += fmt::format(
        "fix             flux all print {} \"$(time:%.6f) $(atoms) $(count(all,reservoir)) $(f_outlet) "
        "${{inserted}} $(v_gz:%.6f)\" file flux.lammps.txt screen no title \"# time_s atoms reservoir_atoms "
        "removed_total inserted_total outlet_opening_m\"\n",
        every);
    if (fixed < 0) {
      // gate.txt: the opening at the end of each sample = midpoint between granjump's openings of this sample and
      // the next; the sample starts at the previous midpoint (before the first sample the outlet was closed)
      std::string gt = fmt::format("# outlet gate opening [m] at the end of each flux sample ({} s), from {}\n",
                                   num(t_chunk), o.gate_schedule->source.filename().string());
      for (long k = 0; k < n_chunks; ++k) {
        const double next = k + 1 < n_chunks ? opening[k + 1] : opening[k];
        gt += fmt::format("{:.8g}\n", 0.5 * (opening[k] + next));
      }
      deck.extra_files.emplace_back("gate.txt", gt);
      in += "variable        gate file gate.txt\n";
      in += fmt::format("variable        gprev equal {:.8g}\n", 0.5 * opening[0]);
    }
  }
  void sample_loop() {
    // one full set-up for the fixes defined since the fill (a sample's run skips it unless grains were inserted)
    in += "run             0 post no\n";
    in += fmt::format("\n# {} flux samples\nvariable        k loop {}\nlabel           sample\n", n_chunks, n_chunks);
    if (fixed < 0) in += "variable        gz equal ramp(${gprev},${gate})\n";
    in += fmt::format("run             {} pre ${{pre}} post no\n", every);
    // delete_atoms (below) re-initialises LAMMPS: the run after an insertion does the full set-up
    in += "variable        pre string no\n";
    in += "variable        nres equal $(count(all,reservoir))\n";
    in += "variable        pending equal $(v_pending+(v_nres_prev-v_nres+abs(v_nres_prev-v_nres))/2)\n";
    // pending grains: one at every slot, those within 2 r_max of any grain deleted (granjump's free-slot test),
    // then the free slots of the lowest rows kept until they hold `pending` (the rows above dropped)
    in += "variable        before equal $(atoms)\n";
    in += fmt::format(
        "if              \"${{pending}} > 0\" then \"create_atoms {} region slots units box\" \"group fresh type "
        "{}\" \"set group fresh diameter v_dnew\" \"set group fresh density {}\" \"delete_atoms overlap {} "
        "fresh all compress no\" \"variable need equal ${{pending}}\" \"variable pre string yes\"\n",
        fresh, fresh, num(s.grains.rho_p), num(2 * r_max));
    for (int j = 0; j < nsz; ++j)
      in += fmt::format(
          "if              \"${{pending}} > 0 && ${{need}} <= 0\" then \"group dropr region slots{}\" elif "
          "\"${{pending}} > 0\" \"variable need equal $(v_need-count(fresh,slots{}))\"\n",
          j, j);
    in +=
        "if              \"${pending} > 0\" then \"group drop intersect dropr fresh\" \"delete_atoms group drop compress "
        "no\" \"group dropr clear\" \"group drop clear\"\n";
    {
      std::string cmds = fmt::format("\"group fresh type {}\" \"set group fresh type v_tnew\"", fresh);
      if (t.types > 1)
        for (int a = 1; a <= t.types; ++a) cmds += fmt::format(" \"group type{} type {}\"", a, a);
      cmds +=
          " \"group fresh clear\" \"variable inserted equal $(v_inserted+atoms-v_before)\" \"variable pending equal "
          "$(v_pending-(atoms-v_before))\"";
      in += "if              \"$(atoms) > ${before}\" then " + cmds + "\n";
    }
    in += "variable        nres_prev equal $(count(all,reservoir))\n";
    in += fmt::format(
        "if              \"${{k}} == ${{snapk}}\" then \"write_dump all custom snap.$(step).txt {} modify sort "
        "id\" \"next snapk\"\n",
        dump_cols);
    if (fixed < 0) in += "variable        gprev equal ${gate}\nnext            gate\n";
    in += "next            k\njump            SELF sample\n\n";
    if (fixed < 0)
      in += "variable        gz equal ${gprev}   # the opening at the end (ramp() is undefined between runs)\n";
    in += "run             0 post no   # the computes current again (a last insertion's delete_atoms reset them)\n";
    in +=
        "print           \"GRANJUMP_PEER engine=lammps kind=standing_jump atoms=$(atoms) steps=$(step) "
        "time_s=$(time:%.9g) mean_velocity_m_s=$(c_vx:%.9g) mean_height_m=$(c_height:%.9g) "
        "flow_depth_m=$(2*c_height:%.9g) reservoir_atoms=$(count(all,reservoir)) removed=$(f_outlet) "
        "inserted=${inserted} outlet_opening_m=$(v_gz:%.6g)\"\n";
  }
};

LammpsDeck standing_jump_deck(const Scene& s, const GrainState& g, const LammpsDeckOptions& o) {
  return JumpDeckWriter(s, g, o).write();
}

}  // namespace

namespace {

// The options that belong to standing-jump decks, refused (not ignored) for a periodic chute (issue 19, item 14).
void check_chute_options(const Scene& s, const LammpsDeckOptions& o) {
  if (o.gate_opening_m >= 0 || o.gate_opening_over_H > 0 || o.gate_schedule)
    throw InputError(fmt::format("{}: scene.kind '{}': the outlet gate (--gate-opening, --gate-schedule) belongs to "
                                 "standing_jump scenes", s.source.string(), to_string(s.kind)));
  if (o.snapshots >= 0 || o.run_time_s > 0)  // refused, not ignored (issue 19, item 14)
    throw InputError(
        fmt::format("{}: scene.kind '{}': {} belongs to standing_jump scenes (a periodic chute dumps "
                    "after settling, at the end and every --dump-every steps)",
                    s.source.string(), to_string(s.kind), o.snapshots >= 0 ? "--snapshots" : "--run-time"));
}

// The periodic-chute deck's header comment: provenance, axes, the contact law, the differences, the output.
std::string chute_header(const Scene& s, const LammpsDeck& deck, double zeta, double e_in) {
  const bool two_d = s.dim == Dimension::two_d;
  const dem::ContactLaw law = dem::ContactLaw::of(s.grains);
  std::string in;
  in += fmt::format("# LAMMPS deck written by `granjump export` from {} ({} {}, fidelity '{}').\n",
                    s.source.filename().string(), to_string(s.kind), to_string(s.dim), s.fidelity);
  in += fmt::format("# Run: lmp -in in.lammps    or    mpirun -np N lmp -in in.lammps    (LAMMPS GRANULAR package)\n");
  in += "# Units SI. ";
  in += two_d ? "Axes: LAMMPS 2-D is its x-y plane: LAMMPS x = chute x (down the slope), LAMMPS y = chute z\n"
                "# (normal to the base), LAMMPS omega_z = -(chute omega_y). Spheres (m = 4/3 pi r^3 rho, I = 0.4 m r^2)\n"
                "# confined to the plane by fix enforce2d.\n"
              : "Axes: the chute's (x down the slope, y across, periodic, z normal to the base).\n";
  in += fmt::format(
      "# Contact law = granjump's (dem/engine.h): linear normal spring k_n, dashpot c_n = 2 zeta sqrt(m_eff k_n)\n"
      "# with zeta = {:.10f} (e = {}, granjump damping '{}'; LAMMPS `damping tsuji` with input {:.15f}, whose Tsuji\n"
      "# coefficient equals 2 zeta), no attractive normal force (limit_damping); tangential spring k_t = {} k_n,\n"
      "# with history, Coulomb cap mu |F_n|, no tangential dashpot; base z = 0 with mu_b = {} and the grain's mass as m_eff.\n",
      zeta, s.grains.e, s.grains.damping == dem::GrainParameters::Damping::exact_e ? "exact_e" : "classic", e_in,
      law.kt_over_kn, s.mu_b);
  in += "# Differences from granjump's engine:\n";
  for (const auto& d : deck.differences) in += "#  - " + d + "\n";
  in += fmt::format(
      "# Atom IDs: LAMMPS id = granjump grain id + 1 (LAMMPS IDs start at 1).\n"
      "# Output: dump.<step>.txt (dump custom: id radius x y z vx vy vz omegax omegay omegaz) after settling\n"
      "# and at the end, and one line `GRANJUMP_PEER ... mean_velocity_m_s=... mean_height_m=... flow_depth_m=...`:\n"
      "# grain means at the end; flow depth = 2 x mean grain-centre height averaged over every step of the\n"
      "# last half of the timed run (one snapshot's mean height wanders by about 2 %% from chaos alone).\n\n");

  return in;
}

}  // namespace

LammpsDeck make_lammps_deck(const Scene& s, const GrainState& g, const LammpsDeckOptions& o) {
  if (s.inflow.enabled)
    throw InputError(fmt::format("{}: the scene has an [inflow] boundary, which the LAMMPS deck does not have (a "
                                 "deck feeds a standing jump from the reservoir only): export a scene with "
                                 "[reservoir]", s.source.string()));
  if (g.size() == 0) throw InputError(fmt::format("{}: the scene starts with no grains", s.source.string()));
  if (s.kind == dem::SceneKind::standing_jump) return standing_jump_deck(s, g, o);
  check_chute_options(s, o);
  const bool two_d = s.dim == Dimension::two_d;
  if (!two_d && !(s.width_m > 0))
    throw InputError(fmt::format("{}: chute.width_m = {}: a 3-D deck needs a periodic width > 0 m", s.source.string(),
                                 s.width_m));
  LammpsDeck deck;
  deck.data_file = o.data_file;
  const Typing t = assign_types(s, g, o.stiffness_types);
  deck.grains = g.size();
  deck.atom_types = t.types;
  deck.max_stiffness_error = t.max_error;
  const dem::ContactLaw law = dem::ContactLaw::of(s.grains);
  const double zeta = law.beta;  // granjump's dashpot ("classic" or "exact_e")
  const double e_in = tsuji_input_for_damping_ratio(zeta);
  const double skin = s.run.skin_over_d * s.grains.d_m;
  deck.total_steps = s.run.settle_steps + s.run.steps;
  deck.end_time_s = static_cast<double>(deck.total_steps) * s.run.dt_s;

  deck.differences = {
      "tangential spring: LAMMPS rotates the stored displacement into the new tangent plane keeping its length; "
      "granjump projects it (drops the normal part); same to first order in the rotation per step",
      "torque lever arm: LAMMPS pair granular takes r_i - delta/2 (to the middle of the overlap), granjump r_i; "
      "overlaps stay below a few % of d",
      "neighbour list: LAMMPS rebuilds when a grain moved half the skin (granjump: relative to the mean "
      "displacement); this changes no force",
      "the time integrator is velocity Verlet in both (nve/sphere); round-off differs, so individual grain paths "
      "diverge after a few collisions and only averages are comparable",
  };
  if (t.types > 1)
    deck.differences.push_back(fmt::format(
        "k_n = 2 E r_i r_j/(r_i + r_j) per pair is binned: {} atom types by radius, each pair of types with the k_n "
        "of the types' mean radii (largest k_n error {:.2f} %); the dashpot still gives e exactly for that k_n",
        t.types, 100 * t.max_error));

  std::string in = chute_header(s, deck, zeta, e_in);
  in += "units           si\n";
  in += fmt::format("dimension       {}\n", two_d ? 2 : 3);
  in += "atom_style      sphere\natom_modify     map array\n";
  in += two_d ? "boundary        p fm p\n" : "boundary        p p fm\n";
  in += "newton          off\ncomm_modify     vel yes\n";
  in += fmt::format("read_data       {}\n\n", o.data_file);

  in += "pair_style      granular\n";
  for (int a = 1; a <= t.types; ++a)
    for (int b = a; b <= t.types; ++b) {
      in += fmt::format("pair_coeff      {} {} {}\n", a, b,
                        lammps_pair_model(law, t.r_type[a - 1], t.r_type[b - 1]).text());
    }
  const std::string plane = two_d ? "yplane 0.0 NULL" : "zplane 0.0 NULL";
  for (int a = 1; a <= t.types; ++a) {
    std::string grp = "all";
    if (t.types > 1) {
      grp = fmt::format("type{}", a);
      in += fmt::format("group           {} type {}\n", grp, a);
    }
    in += fmt::format("fix             base{} {} wall/gran granular {} {}\n", a, grp,
                      lammps_wall_model(law, t.r_type[a - 1], s.mu_b).text(), plane);
  }
  in += fmt::format("\nneighbor        {} bin\nneigh_modify    delay 0 every 1 check yes\n\n", num(skin));
  in += "fix             integrate all nve/sphere\n";
  if (two_d) in += "fix             plane all enforce2d\n";
  const double zr = s.slope_deg * pi / 180.0;
  // gravity in the chute frame: (g sin zeta, 0, -g cos zeta), sec. 2.1
  if (two_d)
    in += fmt::format("fix             gravity all gravity {} vector {} {} 0.0\n", num(gravity_m_s2), num(std::sin(zr)),
                      num(-std::cos(zr)));
  else
    in += fmt::format("fix             gravity all gravity {} vector {} 0.0 {}\n", num(gravity_m_s2), num(std::sin(zr)),
                      num(-std::cos(zr)));
  const char* h = two_d ? "y" : "z";
  in += fmt::format("compute         vx all reduce ave vx\ncompute         height all reduce ave {}\n", h);
  in += "thermo_style    custom step time atoms c_vx c_height\n";
  in += fmt::format("thermo          {}\nthermo_modify   lost error norm no\ntimestep        {}\n\n",
                    std::max<long>(1, o.thermo_every_steps), num(s.run.dt_s));
  const std::string dump_cols = "id radius x y z vx vy vz omegax omegay omegaz";
  in += fmt::format("run             {}\n", s.run.settle_steps);
  in += fmt::format("write_dump      all custom dump.$(step).txt {} modify sort id\n", dump_cols);
  if (o.dump_every_steps > 0)
    in += fmt::format("dump            snap all custom {} dump.*.txt {}\ndump_modify     snap sort id\n",
                      o.dump_every_steps, dump_cols);
  // flow depth = 2 x mean grain-centre height, averaged over every step of the last half of the timed run
  const long window = std::max<long>(1, s.run.steps / 2);
  deck.depth_window_steps = window;
  in += fmt::format("fix             depth all ave/time 1 {} {} c_height\n", window, deck.total_steps);
  in += fmt::format("run             {}\n", s.run.steps);
  if (o.dump_every_steps > 0) in += "undump          snap\n";
  in += fmt::format("write_dump      all custom dump.$(step).txt {} modify sort id\n", dump_cols);
  in += "print           \"GRANJUMP_PEER engine=lammps atoms=$(atoms) steps=$(step) time_s=$(time:%.9g) "
        "mean_velocity_m_s=$(c_vx:%.9g) mean_height_m=$(c_height:%.9g) flow_depth_m=$(2*f_depth:%.9g)\"\n";
  deck.input = std::move(in);
  double top = 0;
  for (std::size_t i = 0; i < g.size(); ++i) top = std::max(top, g.z[i] + g.r[i]);
  deck.data = data_file_text(s, g, t, {0.0, s.chute_length_m, 2 * top, t.types});
  return deck;
}

std::vector<fs::path> write_lammps_deck(const LammpsDeck& deck, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("--out {}: cannot create the directory: {}", dir.string(), ec.message()));
  const fs::path in = dir / "in.lammps", data = dir / deck.data_file;
  write_file_atomically(data, deck.data);
  std::vector<fs::path> written{in, data};
  for (const auto& [name, text] : deck.extra_files) {
    write_file_atomically(dir / name, text);
    written.push_back(dir / name);
  }
  write_file_atomically(in, deck.input);
  return written;
}

std::string measure_command(const dem::Scene& s, const std::string& granjump) {
  // the deck's dumps are in LAMMPS axes; read_lammps_dumps maps them back (2-D: LAMMPS y = chute z)
  std::string c = fmt::format("{} measure --lammps-dump 'snap.*.txt' --lammps-dim {} --lammps-dt {} --slope-deg {} --d {} "
                              "--rho-p {} --ignore-x-below {} --x-max {}",
                              granjump, to_string(s.dim), num(s.run.dt_s), num(s.slope_deg), num(s.grains.d_m),
                              num(s.grains.rho_p), num(s.reservoir.width_m), num(s.chute_length_m));
  if (s.dim == Dimension::three_d) c += fmt::format(" --width {}", num(s.width_m));
  return c;
}

GateSchedule read_gate_schedule(const fs::path& file) {
  require_readable_file(file, "--gate-schedule");
  std::ifstream f(file);
  if (!f) throw InputError(fmt::format("--gate-schedule {}: cannot read the file", file.string()));
  GateSchedule gs;
  gs.source = file;
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream is(l);
    while (std::getline(is, cell, ',')) {
      while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
      out.push_back(cell);
    }
    return out;
  };
  if (!std::getline(f, line)) throw InputError(fmt::format("{}: empty file: expected a granjump flux CSV", file.string()));
  const auto header = split(line);
  auto col = [&](const char* name, bool required) -> long {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      if (required)
        throw InputError(fmt::format("{}: line 1: no column '{}': expected the flux CSV of `granjump simulate` "
                                     "(time_s, outlet_opening_m, ...)", file.string(), name));
      return -1;
    }
    return it - header.begin();
  };
  const long ct = col("time_s", true), co = col("outlet_opening_m", true), cs = col("strict_test", false);
  long lineno = 1;
  while (std::getline(f, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    const auto cells = split(line);
    auto value = [&](long c, const char* name) {
      if (c >= static_cast<long>(cells.size()))
        throw InputError(fmt::format("{}: line {}: no value in column '{}'", file.string(), lineno, name));
      const std::string& v = cells[c];
      try {
        std::size_t used = 0;
        const double x = std::stod(v, &used);
        if (used != v.size() || !std::isfinite(x)) throw std::invalid_argument("not a number");
        return x;
      } catch (const std::exception&) {
        throw InputError(fmt::format("{}: line {}: {} = '{}': expected a finite number", file.string(), lineno, name, v));
      }
    };
    const double t = value(ct, "time_s"), op = value(co, "outlet_opening_m");
    if (op < 0)
      throw InputError(fmt::format("{}: line {}: outlet_opening_m = {}: expected >= 0 m", file.string(), lineno, op));
    if (!gs.time_s.empty() && !(t > gs.time_s.back()))
      throw InputError(fmt::format("{}: line {}: time_s = {} s does not increase (previous {} s)", file.string(), lineno,
                                   t, gs.time_s.back()));
    gs.time_s.push_back(t);
    gs.opening_m.push_back(op);
    gs.strict_test.push_back(cs >= 0 && value(cs, "strict_test") != 0);
  }
  if (gs.time_s.empty()) throw InputError(fmt::format("{}: no rows after the header", file.string()));
  return gs;
}

PeerResult parse_peer_result(const std::string& text, const std::string& source) {
  std::istringstream is(text);
  std::string line, found;
  while (std::getline(is, line))
    if (line.rfind("GRANJUMP_PEER ", 0) == 0) found = line;  // the last one
  if (found.empty()) throw InputError(fmt::format("{}: no 'GRANJUMP_PEER' result line", source));
  std::map<std::string, std::string> kv;
  static const std::regex pair_re(R"(([a-z_]+)=(\S+))");
  for (auto it = std::sregex_iterator(found.begin(), found.end(), pair_re); it != std::sregex_iterator(); ++it)
    kv[(*it)[1]] = (*it)[2];
  auto get = [&](const char* key) {
    const auto it = kv.find(key);
    if (it == kv.end()) throw InputError(fmt::format("{}: the GRANJUMP_PEER line has no '{}'", source, key));
    try {
      std::size_t used = 0;
      const double v = std::stod(it->second, &used);
      if (used != it->second.size() || !std::isfinite(v)) throw std::invalid_argument("not a number");
      return v;
    } catch (const std::exception&) {
      throw InputError(fmt::format("{}: GRANJUMP_PEER {} = '{}': expected a finite number", source, key, it->second));
    }
  };
  PeerResult r;
  r.time_s = get("time_s");
  r.mean_velocity_m_s = get("mean_velocity_m_s");
  r.mean_height_m = get("mean_height_m");
  r.flow_depth_m = get("flow_depth_m");
  r.atoms = static_cast<long>(get("atoms"));
  return r;
}

}  // namespace granjump::peer
