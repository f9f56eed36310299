// `granjump simulate`: run one DEM scene (periodic chute benchmark or the standing-jump procedure).
#include <fmt/core.h>
#include <unistd.h>

#include <cstdio>
#include <memory>

#include "commands.h"
#include "granjump/core/errors.h"
#include "granjump/dem/grains.h"
#include "granjump/dem/scene.h"
#include "granjump/dem/simulate.h"
#include "granjump/dem/standing_jump.h"

namespace granjump::cli {

namespace {

struct SimulateOptions {
  std::string scene, format = "text", write_initial, fidelity, snapshot_dir, flux_csv;
  long steps = -1;
  int threads = 0;
  bool check = false, progress = false, no_progress = false;
};

void print_progress(const dem::Progress& p) {
  if (p.steps_planned > 0)
    fmt::print(stderr, "\r[{}] t = {:.2f} s, step {}/{}, {:.0f} steps/s, ETA {:.0f} s   ", p.phase, p.time_s,
               p.steps_done, p.steps_planned, p.steps_per_second, p.eta_s < 0 ? 0.0 : p.eta_s);
  else
    fmt::print(stderr, "\r[{}] t = {:.2f} s, step {}, {:.0f} steps/s   ", p.phase, p.time_s, p.steps_done,
               p.steps_per_second);
  std::fflush(stderr);
}

}  // namespace

void register_simulate(CLI::App& app) {
  auto opt = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand("simulate", "Run one DEM scene: the periodic-chute benchmark or the "
                                                 "standing-jump procedure of the paper (sec. 2.2)");
  sub->add_option("--scene", opt->scene, "scene TOML file (examples/scenes/)")->required();
  sub->add_option("--steps", opt->steps, "timed steps (periodic_chute; overrides [run] steps; 0: only set up)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--threads", opt->threads, "OpenMP threads (overrides [run] threads)")->check(CLI::Range(1, 256));
  sub->add_option("--format", opt->format, "text (default) or json")->check(CLI::IsMember({"text", "json"}));
  sub->add_option("--write-initial", opt->write_initial,
                  "write the initial grains (CSV id,r,x,z,vx,vz,wy or the 3-D columns) to this file");
  sub->add_option("--fidelity", opt->fidelity, "fidelity level: paper, medium or quick (overrides the scene)");
  sub->add_option("--snapshots", opt->snapshot_dir, "standing_jump: snapshot directory (overrides [output])");
  sub->add_option("--flux-csv", opt->flux_csv, "standing_jump: flux and controller time series CSV");
  sub->add_flag("--check", opt->check, "track the energy and momentum budgets");
  sub->add_flag("--progress", opt->progress, "progress bar on stderr even when it is not a terminal");
  sub->add_flag("--no-progress", opt->no_progress, "no progress bar");
  sub->callback([opt]() {
    dem::Scene scene = opt->fidelity.empty() ? dem::load_scene(opt->scene) : dem::load_scene(opt->scene, opt->fidelity);
    if (!opt->snapshot_dir.empty()) scene.output.snapshot_dir = opt->snapshot_dir;
    if (!opt->flux_csv.empty()) scene.output.flux_csv = opt->flux_csv;
    if (!opt->write_initial.empty()) {
      const dem::GrainState g = dem::initial_grains(scene);
      dem::write_grains_csv(g, opt->write_initial);
      fmt::print(stderr, "wrote {} initial grains to {}\n", g.size(), opt->write_initial);
      if (opt->steps == 0) return;
    }
    dem::RunOptions run;
    if (opt->steps >= 0) run.steps = opt->steps;
    if (opt->threads > 0) run.threads = opt->threads;
    run.check = opt->check;
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    if ((tty || opt->progress) && !opt->no_progress) run.progress = print_progress;
    if (scene.kind == dem::SceneKind::periodic_chute) {
      const dem::ChuteRunResult r = dem::run_periodic_chute(scene, run);
      if (run.progress) fmt::print(stderr, "\n");
      fmt::print("{}", opt->format == "json" ? r.to_json() : r.report());
      return;
    }
    const dem::StandingJumpResult r = dem::run_standing_jump(scene, run);
    if (run.progress) fmt::print(stderr, "\n");
    fmt::print("{}", opt->format == "json" ? r.to_json() : r.report());
    if (!r.steady()) throw NoJumpError(r.verdict_message());
  });
}

}  // namespace granjump::cli
