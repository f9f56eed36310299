#include "granjump/dem/scene.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <vector>

#include "../core/toml_input.h"
#include "granjump/core/errors.h"
#include "granjump/dem/contact_law.h"

namespace granjump::dem {

namespace fs = std::filesystem;

const char* to_string(SceneKind kind) {
  return kind == SceneKind::periodic_chute ? "periodic_chute" : "standing_jump";
}

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// One scene key: where it lives, how it is read and its valid range.
struct Key {
  std::string table, name;
  std::function<void(const toml::node&, const std::string& where)> read;
};

std::string type_name(const toml::node& n) {
  return std::string(toml::impl::node_type_friendly_names[static_cast<int>(n.type())]);
}

Key number(std::string table, std::string name, double* out, double lo, double hi, bool lo_open = false,
           std::string unit = "") {
  return {table, name, [=](const toml::node& n, const std::string& where) {
            if (!n.is_number())
              throw InputError(fmt::format("{}: key '{}.{}' must be a number{}, got a {}", where, table, name,
                                           unit.empty() ? "" : " [" + unit + "]", type_name(n)));
            const double v = *n.value<double>();
            const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
            if (!ok)
              throw InputError(fmt::format("{}: key '{}.{}' = {}{}: out of range, expected {} {} {}{}", where,
                                           table, name, v, unit.empty() ? "" : " " + unit, lo_open ? ">" : ">=", lo,
                                           hi < inf ? fmt::format("and <= {}", hi) : "",
                                           unit.empty() ? "" : " " + unit));
            *out = v;
          }};
}

template <class Int>
Key integer(std::string table, std::string name, Int* out, long long lo, long long hi) {
  return {table, name, [=](const toml::node& n, const std::string& where) {
            if (!n.is_integer())
              throw InputError(fmt::format("{}: key '{}.{}' must be an integer, got a {}", where, table, name,
                                           type_name(n)));
            const long long v = *n.value<long long>();
            if (v < lo || v > hi)
              throw InputError(fmt::format("{}: key '{}.{}' = {}: out of range, expected {} <= value <= {}", where,
                                           table, name, v, lo, hi));
            *out = static_cast<Int>(v);
          }};
}

Key string(std::string table, std::string name, std::function<void(const std::string&, const std::string&)> set) {
  return {table, name, [=](const toml::node& n, const std::string& where) {
            if (!n.is_string())
              throw InputError(fmt::format("{}: key '{}.{}' must be a string, got a {}", where, table, name,
                                           type_name(n)));
            set(*n.value<std::string>(), where);
          }};
}

// An enum key: read case-insensitively ("3D" is "3d"), as the command-line flags are.
Key choice(std::string table, std::string name, std::function<void(const std::string&, const std::string&)> set) {
  return string(table, name, [set](const std::string& v, const std::string& where) {
    std::string lower = v;
    for (auto& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    set(lower, where);
  });
}

std::vector<Key> scene_keys(Scene& s) {
  std::vector<Key> k;
  k.push_back(choice("scene", "kind", [&s](const std::string& v, const std::string& where) {
    if (v == "periodic_chute")
      s.kind = SceneKind::periodic_chute;
    else if (v == "standing_jump")
      s.kind = SceneKind::standing_jump;
    else
      throw InputError(fmt::format("{}: key 'scene.kind' = '{}': expected 'periodic_chute' or 'standing_jump'",
                                   where, v));
  }));
  k.push_back(choice("scene", "dim", [&s](const std::string& v, const std::string& where) {
    if (v == "2d")
      s.dim = Dimension::two_d;
    else if (v == "3d")
      s.dim = Dimension::three_d;
    else
      throw InputError(fmt::format("{}: key 'scene.dim' = '{}': expected '2d' or '3d'", where, v));
  }));
  k.push_back(number("scene", "slope_deg", &s.slope_deg, 0.0, 89.0, false, "deg"));
  k.push_back(choice("scene", "fidelity", [&s](const std::string& v, const std::string&) { s.fidelity = v; }));
  k.push_back(number("chute", "length_m", &s.chute_length_m, 0.0, inf, true, "m"));
  k.push_back(number("chute", "width_m", &s.width_m, 0.0, inf, true, "m"));
  auto& g = s.grains;
  k.push_back(number("grains", "d_m", &g.d_m, 0.0, 10.0, true, "m"));
  k.push_back(number("grains", "size_spread", &g.size_spread, 0.0, 0.5));
  k.push_back(number("grains", "rho_p", &g.rho_p, 0.0, inf, true, "kg/m^3"));
  k.push_back(number("grains", "mu", &g.mu, 0.0, 10.0));
  k.push_back(number("grains", "e", &g.e, 0.0, 1.0, true));
  k.push_back(number("grains", "kn_n_m", &g.kn_n_m, 0.0, inf, true, "N/m"));
  k.push_back(number("grains", "E_pa", &g.E_pa, 0.0, inf, true, "Pa"));
  k.push_back(number("grains", "kt_over_kn", &g.kt_over_kn, 0.0, 10.0));
  k.push_back(choice("grains", "damping", [&g](const std::string& v, const std::string& where) {
    if (v == "classic")
      g.damping = GrainParameters::Damping::classic;
    else if (v == "exact_e")
      g.damping = GrainParameters::Damping::exact_e;
    else
      throw InputError(fmt::format("{}: key 'grains.damping' = '{}': expected 'classic' or 'exact_e'", where, v));
  }));
  k.push_back(number("base", "mu_b", &s.mu_b, 0.0, 10.0));
  k.push_back(number("walls", "mu_w", &s.mu_w, 0.0, 10.0));
  auto& i = s.init;
  k.push_back(integer("init", "lattice_columns", &i.columns, 1, 1000000));
  k.push_back(integer("init", "lattice_rows", &i.rows, 1, 1000000));
  k.push_back(integer("init", "lattice_columns_y", &i.columns_y, 1, 100000));
  k.push_back(number("init", "lattice_spacing_m", &i.spacing_m, 0.0, inf, true, "m"));
  k.push_back(number("init", "lowest_row_z_m", &i.lowest_row_z_m, 0.0, inf, true, "m"));
  k.push_back(number("init", "jitter_m", &i.jitter_m, 0.0, inf, false, "m"));
  k.push_back(number("init", "velocity_sd_m_s", &i.velocity_sd_m_s, 0.0, inf, false, "m/s"));
  k.push_back(integer("init", "seed", &i.seed, 0, std::numeric_limits<long long>::max()));
  auto& r = s.run;
  k.push_back(number("run", "dt_s", &r.dt_s, 0.0, 1.0, true, "s"));
  k.push_back(integer("run", "settle_steps", &r.settle_steps, 0, 1000000000));
  k.push_back(integer("run", "steps", &r.steps, 0, 1000000000));
  k.push_back(integer("run", "threads", &r.threads, 1, 256));
  k.push_back(number("run", "skin_over_d", &r.skin_over_d, 0.0, 5.0, true));
  k.push_back(number("run", "max_dt_over_contact_time", &r.max_dt_over_contact_time, 0.0, 1.0, true));
  k.push_back(number("run", "max_overlap_over_d", &r.max_overlap_over_d, 0.0, 1.0, true));
  auto& res = s.reservoir;
  k.push_back(number("reservoir", "width_m", &res.width_m, 0.0, inf, true, "m"));
  k.push_back(number("reservoir", "gate_opening_m", &res.gate_opening_m, 0.0, inf, true, "m"));
  k.push_back(number("reservoir", "fill_height_m", &res.fill_height_m, 0.0, inf, true, "m"));
  auto& in = s.inflow;
  k.push_back(number("inflow", "thickness_m", &in.thickness_m, 0.0, inf, true, "m"));
  k.push_back(number("inflow", "speed_m_s", &in.speed_m_s, 0.0, inf, true, "m/s"));
  k.push_back(number("inflow", "packing", &in.packing, 0.05, 0.9));
  k.push_back(number("inflow", "kinematic_length_over_d", &in.kinematic_length_over_d, 1.0, 1000.0));
  k.push_back(number("inflow", "template_length_over_d", &in.template_length_over_d, 4.0, 100000.0));
  k.push_back(number("inflow", "development_time_s", &in.development_time_s, 0.0, 1.0e4, false, "s"));
  k.push_back(number("inflow", "gate_feed_forward", &in.gate_feed_forward, 0.05, 2.0));
  k.push_back(number("inflow", "deposit_height_m", &in.deposit_height_m, 0.0, inf, false, "m"));
  auto& o = s.outlet;
  k.push_back(number("outlet", "open_at_fraction", &o.open_at_fraction, 0.0, 1.0, true));
  k.push_back(number("outlet", "initial_opening_m", &o.initial_opening_m, 0.0, inf, true, "m"));
  k.push_back(number("outlet", "max_opening_m", &o.max_opening_m, 0.0, inf, true, "m"));
  k.push_back(number("outlet", "gain_position_per_s", &o.gain_position_per_s, 0.0, inf, false, "1/s"));
  k.push_back(number("outlet", "gain_velocity", &o.gain_velocity, 0.0, inf, false));
  k.push_back(number("outlet", "controller_interval_s", &o.controller_interval_s, 0.0, inf, true, "s"));
  k.push_back(number("outlet", "max_gate_speed_m_s", &o.max_gate_speed_m_s, 0.0, inf, true, "m/s"));
  k.push_back(number("outlet", "jump_smoothing_s", &o.jump_smoothing_s, 0.0, inf, true, "s"));
  k.push_back(integer("outlet", "jump_velocity_samples", &o.jump_velocity_samples, 2, 1000000));
  k.push_back(number("outlet", "end_margin_over_d", &o.end_margin_over_d, 0.0, inf, false));
  k.push_back(choice("outlet", "lowering", [&o](const std::string& v, const std::string& where) {
    if (v == "clear")
      o.lowering = OutletControl::Lowering::clear;
    else if (v == "push")
      o.lowering = OutletControl::Lowering::push;
    else
      throw InputError(fmt::format("{}: key 'outlet.lowering' = '{}': expected 'clear' or 'push'", where, v));
  }));
  auto& st = s.steady;
  k.push_back(integer("steady", "flux_every_steps", &st.flux_every_steps, 1, 1000000));
  k.push_back(integer("steady", "flux_window", &st.flux_window, 1, 1000000));
  k.push_back(number("steady", "flux_tolerance", &st.flux_tolerance, 0.0, 10.0, true));
  k.push_back(number("steady", "drift_max_over_d", &st.drift_max_over_d, 0.0, inf, true));
  k.push_back(number("steady", "drift_window_s", &st.drift_window_s, 0.0, inf, true, "s"));
  k.push_back(number("steady", "long_window_s", &st.long_window_s, 0.0, inf, true, "s"));
  k.push_back(number("steady", "long_tolerance", &st.long_tolerance, 0.0, 10.0, true));
  k.push_back(number("steady", "max_time_s", &st.max_time_s, 0.0, inf, true, "s"));
  k.push_back(number("steady", "bore_timeout_s", &st.bore_timeout_s, 0.0, inf, true, "s"));
  auto& out = s.output;
  k.push_back(string("output", "snapshot_dir", [&out](const std::string& v, const std::string&) { out.snapshot_dir = v; }));
  k.push_back(integer("output", "snapshots", &out.snapshots, 0, 100000));
  k.push_back(number("output", "snapshot_interval_s", &out.snapshot_interval_s, 0.0, inf, true, "s"));
  k.push_back(string("output", "flux_csv", [&out](const std::string& v, const std::string&) { out.flux_csv = v; }));
  return k;
}

}  // namespace

Scene load_scene(const fs::path& file) { return load_scene(file, ""); }

Scene load_scene(const fs::path& file, const std::string& fidelity_override) {
  const toml::table t = granjump::detail::parse_toml_input(file, "--scene");
  Scene s;
  s.source = file;
  const std::string where = file.string();
  bool has_kn = false, has_E = false;
  std::vector<Key> keys = scene_keys(s);
  std::map<std::string, std::vector<const Key*>> by_table;
  for (const auto& k : keys) by_table[k.table].push_back(&k);
  // Read [scene] kind and dim first, so later defaults (E, dt) can depend on them.
  for (const auto& [tname, tnode] : t) {
    const std::string table(tname.str());
    auto it = by_table.find(table);
    if (it == by_table.end()) {
      std::string known;
      for (const auto& [name, list] : by_table) known += (known.empty() ? "" : ", ") + name;
      throw InputError(fmt::format("{}: unknown table or key '{}'; known tables: {}", where, table, known));
    }
    if (!tnode.is_table())
      throw InputError(fmt::format("{}: '{}' must be a table ([{}])", where, table, table));
    for (const auto& [kname, knode] : *tnode.as_table()) {
      const std::string key(kname.str());
      const Key* found = nullptr;
      for (const Key* k : it->second)
        if (k->name == key) found = k;
      if (!found) {
        std::string known;
        for (const Key* k : it->second) known += (known.empty() ? "" : ", ") + k->name;
        throw InputError(fmt::format("{}: unknown key '{}.{}'; known keys of [{}]: {}", where, table, key, table,
                                     known));
      }
      found->read(knode, where);
      if (table == "grains" && key == "kn_n_m") has_kn = true;
      if (table == "grains" && key == "E_pa") has_E = true;
    }
  }
  if (has_kn && has_E)
    throw InputError(fmt::format("{}: give either 'grains.kn_n_m' or 'grains.E_pa', not both", where));
  // Paper defaults that depend on the dimension (sec. 2.1): E = 1e6 Pa / dt = 3e-4 s in 2-D, 1e7 Pa /
  // 3e-5 s in 3-D, when the file does not set them.
  if (!has_kn && !has_E && s.dim == Dimension::three_d) s.grains.E_pa = 1.0e7;
  if (!has_kn) s.grains.kn_n_m = 0.0;
  if (!t["run"]["dt_s"] && s.dim == Dimension::three_d) s.run.dt_s = 3e-5;
  if (!t["chute"]["width_m"]) s.width_m = 10.0 * s.grains.d_m;
  if (!t["walls"]["mu_w"]) s.mu_w = s.mu_b;
  // Defaults that make the documented default scene run (issue 19, item 15): the lattice fills the 3-D width
  // (below), and the runaway-overlap stop sits above the overlap of physical impacts at
  // the default stiffness (v sqrt(m_eff/k_n): 0.16 d for the top rows of the default lattice falling at
  // 4.9 m/s; 0.5 d for the standing jump's front hitting the closed outlet at about 5 m/s), as in the example
  // scenes.
  if (!t["run"]["max_overlap_over_d"]) s.run.max_overlap_over_d = s.kind == SceneKind::standing_jump ? 0.5 : 0.3;
  s.inflow.enabled = static_cast<bool>(t["inflow"]);
  if (s.inflow.enabled && s.kind != SceneKind::standing_jump)
    throw InputError(fmt::format("{}: table [inflow] is for scene.kind = 'standing_jump', not '{}'", where,
                                 to_string(s.kind)));
  if (s.inflow.enabled && t["reservoir"])
    throw InputError(fmt::format("{}: give either [inflow] or [reservoir], not both (a standing jump is fed by one)",
                                 where));
  if (s.inflow.enabled) {
    const double x_k = s.inflow.kinematic_length_over_d * s.grains.d_m;
    if (x_k + 10.0 * s.grains.d_m >= s.chute_length_m)
      throw InputError(fmt::format("{}: key 'chute.length_m' = {} m leaves no chute beyond the inflow's kinematic "
                                   "zone of {} m (need > {} m)", where, s.chute_length_m, x_k,
                                   x_k + 10.0 * s.grains.d_m));
    if (s.inflow.thickness_m < s.grains.d_m)
      throw InputError(fmt::format("{}: key 'inflow.thickness_m' = {} m is thinner than one grain (d = {} m)", where,
                                   s.inflow.thickness_m, s.grains.d_m));
    if (s.inflow.deposit_height_m > 0 && s.inflow.deposit_height_m < s.grains.d_m)
      throw InputError(fmt::format("{}: key 'inflow.deposit_height_m' = {} m: expected 0 (no deposit) or at least one "
                                   "grain diameter (d = {} m)", where, s.inflow.deposit_height_m, s.grains.d_m));
  } else if (s.kind == SceneKind::standing_jump) {
    if (s.reservoir.width_m >= s.chute_length_m)
      throw InputError(fmt::format("{}: key 'reservoir.width_m' = {} m must be < 'chute.length_m' = {} m", where,
                                   s.reservoir.width_m, s.chute_length_m));
    if (s.reservoir.fill_height_m < s.reservoir.gate_opening_m)
      throw InputError(fmt::format("{}: key 'reservoir.fill_height_m' = {} m must be >= the gate opening H = {} m",
                                   where, s.reservoir.fill_height_m, s.reservoir.gate_opening_m));
  }
  if (s.output.snapshots > 0 && s.output.snapshot_dir.empty()) s.output.snapshots = 0;
  apply_fidelity(s, fidelity_override.empty() ? s.fidelity : fidelity_override);
  if (!t["init"]["lattice_columns_y"])  // as many as fit the (fidelity's) width
    s.init.columns_y = std::max(1, static_cast<int>(std::floor(s.width_m / s.init.spacing_m + 1e-9)));
  {
    const double r_min = 0.5 * s.grains.d_m * (1.0 - s.grains.size_spread);
    const double m_min = s.grains.rho_p * 4.0 / 3.0 * pi * r_min * r_min * r_min;
    const double tc = binary_contact_time_s(s);
    if (!(m_min > 0) || !std::isfinite(m_min) || !(tc > 0) || !std::isfinite(tc))
      throw InputError(fmt::format("{}: keys 'grains.d_m' = {} m, 'grains.rho_p' = {} kg/m^3 and the stiffness "
                                   "give a smallest-grain mass of {} kg and a binary contact time of {}; expected "
                                   "both finite and > 0", where, s.grains.d_m, s.grains.rho_p, m_min,
                                   std::isfinite(tc) ? fmt::format("{} s", tc) : std::string("no finite value")));
  }
  return s;
}

double chute_start_m(const Scene& s) {
  return s.inflow.enabled ? s.inflow.kinematic_length_over_d * s.grains.d_m : s.reservoir.width_m;
}

std::vector<std::string> scene_key_names() {
  Scene s;
  std::vector<std::string> names;
  for (const Key& k : scene_keys(s)) names.push_back(k.table + "." + k.name);
  return names;
}

std::string scene_toml(const Scene& s) {
  auto n = [](double v) { return fmt::format("{:.17g}", v); };
  auto q = [](const std::string& v) {
    std::string o = "\"";
    for (char c : v) o += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    return o + "\"";
  };
  const auto& g = s.grains;
  std::string o = fmt::format("# written by granjump (dem::scene_toml) from {}\n", s.source.string());
  o += fmt::format("[scene]\nkind = {}\ndim = {}\nslope_deg = {}\nfidelity = \"paper\"\n\n", q(to_string(s.kind)),
                   q(granjump::to_string(s.dim)), n(s.slope_deg));
  o += fmt::format("[chute]\nlength_m = {}\nwidth_m = {}\n\n", n(s.chute_length_m), n(s.width_m));
  o += fmt::format("[grains]\nd_m = {}\nsize_spread = {}\nrho_p = {}\nmu = {}\ne = {}\n{}kt_over_kn = {}\ndamping = {}\n\n",
                   n(g.d_m), n(g.size_spread), n(g.rho_p), n(g.mu), n(g.e),
                   g.kn_n_m > 0 ? fmt::format("kn_n_m = {}\n", n(g.kn_n_m)) : fmt::format("E_pa = {}\n", n(g.E_pa)),
                   n(g.kt_over_kn), g.damping == GrainParameters::Damping::exact_e ? "\"exact_e\"" : "\"classic\"");
  o += fmt::format("[base]\nmu_b = {}\n\n[walls]\nmu_w = {}\n\n", n(s.mu_b), n(s.mu_w));
  const auto& i = s.init;
  o += fmt::format("[init]\nlattice_columns = {}\nlattice_rows = {}\nlattice_columns_y = {}\nlattice_spacing_m = {}\n"
                   "lowest_row_z_m = {}\njitter_m = {}\nvelocity_sd_m_s = {}\nseed = {}\n\n",
                   i.columns, i.rows, i.columns_y, n(i.spacing_m), n(i.lowest_row_z_m), n(i.jitter_m),
                   n(i.velocity_sd_m_s), i.seed);
  const auto& r = s.run;
  o += fmt::format("[run]\ndt_s = {}\nsettle_steps = {}\nsteps = {}\nthreads = {}\nskin_over_d = {}\n"
                   "max_dt_over_contact_time = {}\nmax_overlap_over_d = {}\n\n",
                   n(r.dt_s), r.settle_steps, r.steps, r.threads, n(r.skin_over_d), n(r.max_dt_over_contact_time),
                   n(r.max_overlap_over_d));
  if (s.kind == SceneKind::standing_jump) {
    if (s.inflow.enabled) {
      const auto& f = s.inflow;
      o += fmt::format("[inflow]\nthickness_m = {}\nspeed_m_s = {}\npacking = {}\nkinematic_length_over_d = {}\n"
                       "template_length_over_d = {}\ndevelopment_time_s = {}\ngate_feed_forward = {}\n"
                       "deposit_height_m = {}\n\n",
                       n(f.thickness_m), n(f.speed_m_s), n(f.packing), n(f.kinematic_length_over_d),
                       n(f.template_length_over_d), n(f.development_time_s), n(f.gate_feed_forward),
                       n(f.deposit_height_m));
    } else {
      o += fmt::format("[reservoir]\nwidth_m = {}\ngate_opening_m = {}\nfill_height_m = {}\n\n", n(s.reservoir.width_m),
                       n(s.reservoir.gate_opening_m), n(s.reservoir.fill_height_m));
    }
    const auto& c = s.outlet;
    o += fmt::format("[outlet]\nopen_at_fraction = {}\ninitial_opening_m = {}\nmax_opening_m = {}\n"
                     "gain_position_per_s = {}\ngain_velocity = {}\ncontroller_interval_s = {}\nlowering = {}\n"
                     "max_gate_speed_m_s = {}\njump_smoothing_s = {}\njump_velocity_samples = {}\nend_margin_over_d = {}\n\n",
                     n(c.open_at_fraction), n(c.initial_opening_m), n(c.max_opening_m), n(c.gain_position_per_s),
                     n(c.gain_velocity), n(c.controller_interval_s),
                     c.lowering == OutletControl::Lowering::push ? "\"push\"" : "\"clear\"", n(c.max_gate_speed_m_s),
                     n(c.jump_smoothing_s), c.jump_velocity_samples, n(c.end_margin_over_d));
    const auto& t = s.steady;
    o += fmt::format("[steady]\nflux_every_steps = {}\nflux_window = {}\nflux_tolerance = {}\ndrift_max_over_d = {}\n"
                     "drift_window_s = {}\nlong_window_s = {}\nlong_tolerance = {}\nmax_time_s = {}\nbore_timeout_s = {}\n\n",
                     t.flux_every_steps, t.flux_window, n(t.flux_tolerance), n(t.drift_max_over_d), n(t.drift_window_s),
                     n(t.long_window_s), n(t.long_tolerance), n(t.max_time_s), n(t.bore_timeout_s));
  }
  const auto& u = s.output;
  o += fmt::format("[output]\nsnapshots = {}\nsnapshot_interval_s = {}\n", u.snapshots, n(u.snapshot_interval_s));
  if (!u.snapshot_dir.empty()) o += fmt::format("snapshot_dir = {}\n", q(u.snapshot_dir.string()));
  if (!u.flux_csv.empty()) o += fmt::format("flux_csv = {}\n", q(u.flux_csv.string()));
  return o;
}

bool is_fidelity_level(const std::string& level) {
  return level == "paper" || level == "medium" || level == "quick";
}

void apply_fidelity(Scene& s, const std::string& level) {
  s.fidelity = level;
  if (level == "paper") return;
  if (level == "medium") {
    // Averaging: the paper's 10 snapshots, shorter strict windows.
    s.steady.drift_window_s = std::min(s.steady.drift_window_s, 2.0);
    s.steady.long_window_s = std::min(s.steady.long_window_s, 2.0);
    return;
  }
  if (level == "quick") {
    // 3-D: softer contacts at the paper's dt / contact-time ratio, E/10 = the paper's 2-D stiffness (1e6 Pa),
    // dt x sqrt(10), width 5 d. 2-D keeps the paper's contacts (E/2 let the front hitting the closed outlet
    // of the 35 deg case overlap 0.5 d). Both: full chute (a 2/3 chute moved the jump and changed L by a
    // factor 2.4, manuals/validation.md), strict windows 1.5 s; shorter periodic runs.
    const double soften = s.dim == Dimension::three_d ? 10.0 : 1.0;
    if (s.grains.kn_n_m > 0) s.grains.kn_n_m /= soften;
    else s.grains.E_pa /= soften;
    s.run.dt_s *= std::sqrt(soften);
    if (s.kind == SceneKind::periodic_chute) {
      s.run.settle_steps = std::min(s.run.settle_steps, 500L);
      s.run.steps = std::min(s.run.steps, 2000L);
    } else {
      s.run.settle_steps = std::lround(static_cast<double>(s.run.settle_steps) / std::sqrt(soften));  // same settling time
      s.steady.drift_window_s = std::min(s.steady.drift_window_s, 1.5);
      s.steady.long_window_s = std::min(s.steady.long_window_s, 1.5);
    }
    if (s.dim == Dimension::three_d) s.width_m = std::min(s.width_m, 5.0 * s.grains.d_m);
    return;
  }
  throw InputError(fmt::format("{}: key 'scene.fidelity' = '{}': expected 'paper', 'medium' or 'quick'",
                               s.source.string(), level));
}

double clamped_restitution(double beta) {
  if (beta <= 0) return 1.0;
  if (beta >= 1) return 0.0;
  // delta(t) = v0 exp(-beta t) sin(wd t)/wd (w0 = 1); force k delta + c delta' vanishes at wd t* = theta with
  // cot(theta) = (beta - 1/(2 beta))/wd; the grains then separate at the speed delta'(t*).
  const double wd = std::sqrt(1.0 - beta * beta);
  const double theta = std::atan2(wd, beta - 0.5 / beta);
  const double t = theta / wd;
  return -std::exp(-beta * t) * (std::cos(theta) - beta / wd * std::sin(theta));
}

double damping_ratio(const GrainParameters& g) {
  const double le = std::log(g.e);
  const double classic = -le / std::sqrt(pi * pi + le * le);
  if (g.damping == GrainParameters::Damping::classic || g.e >= 1.0) return classic;
  double lo = 0.0, hi = 1.0;  // clamped_restitution decreases from 1 to 0 on (0, 1)
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    (clamped_restitution(mid) > g.e ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double binary_contact_time_s(const Scene& s) {
  const double r_min = 0.5 * s.grains.d_m * (1.0 - s.grains.size_spread);
  const double m = s.grains.rho_p * 4.0 / 3.0 * pi * r_min * r_min * r_min;
  const double m_eff = 0.5 * m;
  const ContactLaw law = ContactLaw::of(s.grains);
  const double k = law.pair_stiffness(r_min, r_min);
  const double c = law.damping(m_eff, k);
  const double w0sq = k / m_eff, gam = c / (2.0 * m_eff);
  return pi / std::sqrt(w0sq - gam * gam);
}

}  // namespace granjump::dem
