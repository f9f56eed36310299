// export/lammps_deck: granjump scenes as LAMMPS input decks (see granjump/export/lammps_deck.h).
#include "granjump/export/lammps_deck.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <regex>
#include <sstream>

#include "granjump/core/atomic_file.h"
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

using dem::Dimension;
using dem::GrainState;
using dem::Scene;

std::string num(double v) { return fmt::format("{}", v); }  // shortest text that reads back exactly

// Atom types: one type when k_n is one number; otherwise `bins` equal-width bins of the radius, each pair
// of types getting the series k_n of the bins' mean radii (granjump: 2 E r_i r_j / (r_i + r_j)).
struct Typing {
  int types = 1;
  std::vector<int> type_of;           // per grain, 1-based
  std::vector<double> r_type;         // representative radius of each type (mean radius of its grains)
  double max_error = 0;
};

Typing assign_types(const Scene& s, const GrainState& g, int bins) {
  Typing t;
  const std::size_t n = g.size();
  t.type_of.assign(n, 1);
  if (s.grains.kn_n_m > 0 || n == 0) {
    double rsum = 0;
    for (double r : g.r) rsum += r;
    t.r_type = {n ? rsum / static_cast<double>(n) : s.grains.d_m / 2};
    return t;
  }
  if (bins < 1) throw InputError(fmt::format("stiffness_types = {}: expected >= 1", bins));
  const auto [lo_it, hi_it] = std::minmax_element(g.r.begin(), g.r.end());
  const double lo = *lo_it, hi = *hi_it, w = (hi - lo) / bins;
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
  // worst stiffness error over the extremes of each bin pair (k_n is monotone in both radii)
  auto kn = [&](double a, double b) { return dem::pair_normal_stiffness(s.grains, a, b); };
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

double wall_stiffness(const Scene& s, double r) {
  return s.grains.kn_n_m > 0 ? s.grains.kn_n_m : s.grains.E_pa * r;  // as dem/engine.cpp: E d_i/2
}

std::string data_file_text(const Scene& s, const GrainState& g, const Typing& t) {
  const bool two_d = s.dim == Dimension::two_d;
  double top = 0;
  for (std::size_t i = 0; i < g.size(); ++i) top = std::max(top, g.z[i] + g.r[i]);
  std::string out = fmt::format("granjump grains of {} ({}, SI units; LAMMPS {} = chute {})\n\n{} atoms\n{} atom types\n\n",
                                s.source.filename().string(), to_string(s.dim), two_d ? "x,y" : "x,y,z",
                                two_d ? "x,z" : "x,y,z", g.size(), t.types);
  const double L = s.chute_length_m;
  out += fmt::format("0 {} xlo xhi\n", num(L));
  if (two_d)
    out += fmt::format("0 {} ylo yhi\n-0.5 0.5 zlo zhi\n", num(2 * top));
  else
    out += fmt::format("0 {} ylo yhi\n0 {} zlo zhi\n", num(s.width_m), num(2 * top));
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

}  // namespace

LammpsDeck make_lammps_deck(const Scene& s, const GrainState& g, const LammpsDeckOptions& o) {
  if (g.size() == 0) throw InputError(fmt::format("{}: the scene starts with no grains", s.source.string()));
  if (s.kind != dem::SceneKind::periodic_chute)
    throw InputError(fmt::format("{}: scene.kind '{}': the LAMMPS export supports 'periodic_chute' scenes only "
                                 "(standing_jump: see manuals/scaling-out.md)",
                                 s.source.string(), to_string(s.kind)));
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
  const double zeta = dem::damping_ratio(s.grains);  // granjump's dashpot ("classic" or "exact_e")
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
      s.grains.kt_over_kn, s.mu_b);
  in += "# Differences from granjump's engine:\n";
  for (const auto& d : deck.differences) in += "#  - " + d + "\n";
  in += fmt::format(
      "# Atom IDs: LAMMPS id = granjump grain id + 1 (LAMMPS IDs start at 1).\n"
      "# Output: dump.<step>.txt (dump custom: id radius x y z vx vy vz omegax omegay omegaz) after settling\n"
      "# and at the end, and one line `GRANJUMP_PEER ... mean_velocity_m_s=... mean_height_m=... flow_depth_m=...`:\n"
      "# grain means at the end; flow depth = 2 x mean grain-centre height averaged over every step of the\n"
      "# last half of the timed run (one snapshot's mean height wanders by about 2 %% from chaos alone).\n\n");

  in += "units           si\n";
  in += fmt::format("dimension       {}\n", two_d ? 2 : 3);
  in += "atom_style      sphere\natom_modify     map array\n";
  in += two_d ? "boundary        p fm p\n" : "boundary        p p fm\n";
  in += "newton          off\ncomm_modify     vel yes\n";
  in += fmt::format("read_data       {}\n\n", o.data_file);

  in += "pair_style      granular\n";
  for (int a = 1; a <= t.types; ++a)
    for (int b = a; b <= t.types; ++b) {
      const double kn = dem::pair_normal_stiffness(s.grains, t.r_type[a - 1], t.r_type[b - 1]);
      in += fmt::format("pair_coeff      {} {} hooke {} {} tangential linear_history {} 0.0 {} damping tsuji "
                        "limit_damping\n",
                        a, b, num(kn), num(e_in), num(s.grains.kt_over_kn * kn), num(s.grains.mu));
    }
  const std::string plane = two_d ? "yplane 0.0 NULL" : "zplane 0.0 NULL";
  for (int a = 1; a <= t.types; ++a) {
    const double kw = wall_stiffness(s, t.r_type[a - 1]);
    std::string grp = "all";
    if (t.types > 1) {
      grp = fmt::format("type{}", a);
      in += fmt::format("group           {} type {}\n", grp, a);
    }
    in += fmt::format("fix             base{} {} wall/gran granular hooke {} {} tangential linear_history {} 0.0 {} "
                      "damping tsuji limit_damping {}\n",
                      a, grp, num(kw), num(e_in), num(s.grains.kt_over_kn * kw), num(s.mu_b), plane);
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
  deck.data = data_file_text(s, g, t);
  return deck;
}

std::vector<fs::path> write_lammps_deck(const LammpsDeck& deck, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("--out {}: cannot create the directory: {}", dir.string(), ec.message()));
  const fs::path in = dir / "in.lammps", data = dir / deck.data_file;
  write_file_atomically(data, deck.data);
  write_file_atomically(in, deck.input);
  return {in, data};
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
