// `granjump measure`: the paper's jump measurement (sec. 2.2) on stored particle snapshots.
#include <fmt/core.h>

#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"
#include "granjump/measure/measure.h"

namespace granjump::cli {

namespace {

struct MeasureCliOptions {
  std::string snapshots, lammps_dump, format = "text", plot_dir;
  std::string volume_fraction_2d = "areal", slip = "coarse-grained", start_rule = "maximum", depth_average = "plain";
  std::string lammps_dim, lammps_normal_axis = "auto";
  double lammps_base_m = 0, lammps_dt_s = 0;
  bool json_profiles = false, budget = false;
  std::vector<double> budget_between;
  measure::MeasureOptions m;
};

template <class T>
void optional_double(CLI::App* sub, const char* flag, std::optional<T>& target, const char* help) {
  sub->add_option_function<double>(flag, [&target](double v) { target = v; }, help);
}

}  // namespace

void register_measure(CLI::App& app) {
  auto opt = std::make_shared<MeasureCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "measure", "Measure a standing jump on particle snapshots as the paper does (sec. 2.2): length, incoming and "
                 "downstream states, F, Fr, F_s");
  auto* snaps = sub->add_option("--snapshots", opt->snapshots,
                                "snapshot directory: snapshots.toml + CSVs, or a directory of *.csv files");
  auto* dumps = sub->add_option("--lammps-dump", opt->lammps_dump,
                                "LAMMPS dump custom files, a quoted glob such as 'DIR/dump.*' (gzipped files too)");
  snaps->excludes(dumps);
  sub->add_option("--format", opt->format, "text (default) or json")->transform(one_of({"text", "json"}));
  auto* profiles =
      sub->add_flag("--json-profiles", opt->json_profiles, "with --format json: include the profiles along x");
  sub->add_option("--plot", opt->plot_dir, "write PNG plots (gnuplot) of the profiles and the start velocity profile here");
  auto& m = opt->m;
  optional_double(sub, "--slope-deg", m.slope_deg, "chute slope zeta [deg] (default: snapshots.toml)");
  optional_double(sub, "--d", m.d_m, "grain diameter d [m] (default: snapshots.toml, else the grains' mean)");
  optional_double(sub, "--width", m.width_m, "3-D periodic width [m] (default: snapshots.toml / LAMMPS box)");
  optional_double(sub, "--rho-p", m.rho_p_kg_m3, "grain density [kg/m^3] (default 2500), for the reported density");
  optional_double(sub, "--phi-lim", m.phi_lim, "free-surface volume fraction (default 0.15 in 2-D, 0.11 in 3-D)");
  optional_double(sub, "--ignore-x-below", m.ignore_x_below_m,
                  "reservoir region to ignore: x below this [m] (default: snapshots.toml, else the first grain)");
  optional_double(sub, "--x-max", m.x_max_m, "end of the measured region [m] (default: chute length / last grain)");
  sub->add_option("--support", m.support_over_d, "Lucy kernel support c in grain diameters (default 2.5)");
  sub->add_option("--spacing", m.spacing_over_d, "grid node spacing in grain diameters (default 0.25)");
  sub->add_option("--cutoff", m.cutoff,
                  "Butterworth cut-off as a fraction of the grid's Nyquist frequency 1/(2 spacing) (default 0.06)");
  sub->add_flag("--boundary-correction", m.boundary_correction,
                "divide phi near the base by the kernel's fraction inside the flow (off by default, as in the paper)");
  sub->add_option("--volume-fraction-2d", opt->volume_fraction_2d,
                  "2-D volume fraction: areal (pi r^2, the paper's; default) or slab ((4/3) pi r^3 per thickness d)")
      ->transform(one_of({"areal", "slab"}));
  sub->add_option("--slip-velocity", opt->slip, "u_s entering F_s: coarse-grained (default) or grain")
      ->transform(one_of({"coarse-grained", "grain"}));
  sub->add_option("--start-rule", opt->start_rule,
                  "jump start: maximum (du/dx = 0, default), plateau-end or plateau-start of the u plateau")
      ->transform(one_of({"maximum", "plateau-end", "plateau-start"}));
  sub->add_option("--plateau-tolerance", m.plateau_tolerance,
                  "u within this fraction of its maximum counts as plateau (default 0.01)");
  sub->add_option("--depth-average", opt->depth_average, "velocity depth average: plain (default) or mass-weighted")
      ->transform(one_of({"plain", "mass-weighted"}));
  auto* ldim = sub->add_option("--lammps-dim", opt->lammps_dim, "2d or 3d (default: 2d if every atom has z = 0)")
                   ->transform(one_of({"2d", "3d"}));
  auto* laxis =
      sub->add_option("--lammps-normal-axis", opt->lammps_normal_axis,
                      "LAMMPS axis normal to the base: auto (y in 2-D runs, z in 3-D), y or z; x is along the chute")
          ->transform(one_of({"auto", "y", "z"}));
  auto* lbase =
      sub->add_option("--lammps-base", opt->lammps_base_m, "base position along the LAMMPS normal axis [m] (default 0)")
          ->transform(finite_number(false));
  auto* ldt = sub->add_option("--lammps-dt", opt->lammps_dt_s,
                              "LAMMPS timestep [s], to report times (default: times are steps)")
                  ->transform(finite_number(true));
  auto* budget = sub->add_flag("--budget", opt->budget,
                               "the jump's momentum budget between its start and end (contact terms from the "
                               "snapshots' contact side files DIR/contacts/*.csv when present)");
  sub->add_option("--budget-between", opt->budget_between,
                  "the momentum budget between x1 and x2 [m] (also when no jump is found: then the budget alone)")
      ->expected(2)
      ->excludes(budget)
      ->transform(finite_number(false));
  // The LAMMPS reader's options mean nothing for --snapshots: refused there rather than ignored.
  for (CLI::Option* o : {ldim, laxis, lbase, ldt}) o->needs(dumps);
  sub->callback([opt, profiles]() {
    if (profiles->count() && opt->format != "json")
      throw InputError("--json-profiles: applies with --format json only");
    if (opt->snapshots.empty() && opt->lammps_dump.empty())
      throw InputError("measure: give --snapshots DIR or --lammps-dump 'PATTERN'");
    auto& m = opt->m;
    m.volume_fraction_2d =
        opt->volume_fraction_2d == "slab" ? measure::VolumeFraction2d::slab : measure::VolumeFraction2d::areal;
    m.slip = opt->slip == "grain" ? measure::SlipVelocity::grain_based : measure::SlipVelocity::coarse_grained;
    m.start_rule = opt->start_rule == "plateau-end"     ? measure::JumpStartRule::plateau_end
                   : opt->start_rule == "plateau-start" ? measure::JumpStartRule::plateau_start
                                                        : measure::JumpStartRule::maximum;
    m.depth_average =
        opt->depth_average == "mass-weighted" ? measure::DepthAverage::mass_weighted : measure::DepthAverage::plain;
    m.validate();
    OutputClaims claims;  // checked (and locked) before reading the snapshots
    claims.directory(opt->plot_dir, "--plot");
    measure::SnapshotSet set;
    if (!opt->snapshots.empty()) {
      set = measure::read_snapshot_directory(opt->snapshots);
    } else {
      measure::LammpsReadOptions lo;
      if (!opt->lammps_dim.empty()) lo.dim = opt->lammps_dim == "2d" ? Dimension::two_d : Dimension::three_d;
      lo.normal_axis = opt->lammps_normal_axis == "y"   ? measure::LammpsNormalAxis::y
                       : opt->lammps_normal_axis == "z" ? measure::LammpsNormalAxis::z
                                                        : measure::LammpsNormalAxis::automatic;
      lo.base_m = opt->lammps_base_m;
      lo.timestep_s = opt->lammps_dt_s;
      set = measure::read_lammps_dumps(opt->lammps_dump, lo);
    }
    if (!set.skipped.empty()) {
      std::string list;
      for (const auto& k : set.skipped) list += (list.empty() ? "" : ", ") + k;
      fmt::print(stderr, "measure: skipped {} file(s) of {} that are not snapshots: {}\n", set.skipped.size(),
                 opt->snapshots, list);
    }
    const bool explicit_volume = !opt->budget_between.empty();
    std::optional<measure::MeasureResult> measured;
    std::string no_jump;
    try {
      measured = measure::measure_jump(set, m);
    } catch (const NoJumpError& e) {
      if (!explicit_volume) throw;
      no_jump = e.what();
    }
    if (opt->budget || explicit_volume) {
      const double x1 = explicit_volume ? opt->budget_between[0] : measured->start_m;
      const double x2 = explicit_volume ? opt->budget_between[1] : measured->end_m;
      measure::MomentumBudget b = measure::momentum_budget(set, m, x1, x2);
      if (!measured) {  // --budget-between on snapshots without a jump: the budget is the answer
        fmt::print(stderr, "measure: no jump ({}): the momentum budget alone\n", no_jump);
        if (opt->format == "json")
          fmt::print("{}", b.to_json_without_jump(set.source, no_jump));
        else
          fmt::print("granjump measure: {} ({}, {}), {} snapshots\n{}", set.source, set.source_kind,
                     granjump::to_string(set.dim), set.snapshots.size(), b.text_report());
        return;
      }
      measured->budget = std::move(b);
    }
    const measure::MeasureResult& r = *measured;
    std::vector<std::string> plots;
    if (!opt->plot_dir.empty()) plots = measure::write_measure_plots(r, opt->plot_dir);
    if (opt->format == "json") {
      fmt::print("{}", r.to_json(opt->json_profiles));
    } else {
      fmt::print("{}", r.text_report());
      for (const auto& p : plots) fmt::print("plot: {}\n", p);
    }
  });
}

}  // namespace granjump::cli
