// `granjump export`: write a DEM scene as an input deck for a peer engine (LAMMPS), issue 7.
#include <fmt/core.h>

#include <memory>

#include "commands.h"
#include "granjump/core/errors.h"
#include "granjump/dem/scene.h"
#include "granjump/dem/simulate.h"
#include "granjump/export/lammps_deck.h"

namespace granjump::cli {

namespace {
struct ExportOptions {
  std::string scene, engine = "lammps", out, fidelity;
  int stiffness_types = 8;
  long dump_every = 0;
};
}  // namespace

void register_export(CLI::App& app) {
  auto opt = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand("export", "Write a DEM scene as a LAMMPS input deck (in.lammps + data file) "
                                               "to run on a cluster under MPI");
  sub->add_option("--scene", opt->scene, "scene TOML file (examples/scenes/)")->required();
  sub->add_option("--engine", opt->engine, "peer engine: lammps")->check(CLI::IsMember({"lammps"}));
  sub->add_option("--out", opt->out, "output directory (created)")->required();
  sub->add_option("--fidelity", opt->fidelity, "fidelity level: paper, medium or quick (overrides the scene)");
  sub->add_option("--stiffness-types", opt->stiffness_types,
                  "E-mode scenes: atom types binning the radius for the per-pair k_n")
      ->check(CLI::Range(1, 64));
  sub->add_option("--dump-every", opt->dump_every, "also dump every this many timed steps (0: after settling and at the end)")
      ->check(CLI::NonNegativeNumber);
  sub->callback([opt]() {
    const dem::Scene scene =
        opt->fidelity.empty() ? dem::load_scene(opt->scene) : dem::load_scene(opt->scene, opt->fidelity);
    dem::check_time_step(scene);
    peer::LammpsDeckOptions o;
    o.stiffness_types = opt->stiffness_types;
    o.dump_every_steps = opt->dump_every;
    const peer::LammpsDeck deck = peer::make_lammps_deck(scene, dem::initial_grains(scene), o);
    const auto files = peer::write_lammps_deck(deck, opt->out);
    fmt::print("wrote LAMMPS deck for {} ({} {}): {} and {}\n", opt->scene, dem::to_string(scene.kind),
               to_string(scene.dim), files[0].string(), files[1].string());
    fmt::print("  grains {}, atom types {}, largest k_n binning error {:.2f} %\n", deck.grains, deck.atom_types, 100 * deck.max_stiffness_error);
    fmt::print("  steps {} (dt {} s), simulated time at the end {:.4g} s\n", deck.total_steps, scene.run.dt_s, deck.end_time_s);
    fmt::print("  run: cd {} && mpirun -np 2 lmp -in in.lammps\n", opt->out);
  });
}

}  // namespace granjump::cli
