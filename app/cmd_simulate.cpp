// `granjump simulate`: run one DEM scene (periodic chute benchmark or the standing-jump procedure).
#include <fmt/core.h>
#include <unistd.h>

#include <cstdio>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"
#include "granjump/platform/input_path.h"
#include "granjump/platform/interrupt.h"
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

}  // namespace

void register_simulate(CLI::App& app) {
  auto opt = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand("simulate", "Run one DEM scene: the periodic-chute benchmark or the "
                                                 "standing-jump procedure of the paper (sec. 2.2)");
  sub->add_option("--scene", opt->scene, "scene TOML file (examples/scenes/)")->required();
  sub->add_option("--steps", opt->steps,
                  "timed steps (periodic_chute; overrides [run] steps; 0: only set up; 0 to 10^9)")
      ->transform(integer_in(0, 1000000000));
  sub->add_option("--threads", opt->threads, "OpenMP threads (overrides [run] threads; 1 to 256)")
      ->transform(integer_in(1, 256));
  sub->add_option("--format", opt->format, "text (default) or json")->transform(one_of({"text", "json"}));
  sub->add_option("--write-initial", opt->write_initial,
                  "write the initial grains (CSV id,r,x,z,vx,vz,wy or the 3-D columns) to this file");
  sub->add_option("--fidelity", opt->fidelity, "fidelity level: paper, medium or quick (overrides the scene)")
      ->transform(lower_case());
  sub->add_option("--snapshots", opt->snapshot_dir, "standing_jump: snapshot directory (overrides [output])");
  sub->add_option("--flux-csv", opt->flux_csv, "standing_jump: flux and controller time series CSV");
  sub->add_flag("--check", opt->check, "track the energy and momentum budgets");
  sub->add_flag("--progress", opt->progress, "progress bar on stderr even when it is not a terminal");
  sub->add_flag("--no-progress", opt->no_progress, "no progress bar");
  sub->callback([opt]() {
    dem::Scene scene = opt->fidelity.empty() ? dem::load_scene(opt->scene) : dem::load_scene(opt->scene, opt->fidelity);
    const bool jump = scene.kind == dem::SceneKind::standing_jump;
    // Options the scene's kind would ignore are refused (issue 19, item 14).
    const std::string kind = fmt::format("{} is a {} scene", opt->scene, dem::to_string(scene.kind));
    if (!jump && !opt->snapshot_dir.empty())
      throw InputError(fmt::format("--snapshots: {}, which writes no snapshots (standing_jump scenes do)", kind));
    if (!jump && !opt->flux_csv.empty())
      throw InputError(fmt::format("--flux-csv: {}, which records no flux (standing_jump scenes do)", kind));
    if (jump && opt->steps > 0)
      throw InputError(
          fmt::format("--steps {}: {}, which runs until its steady-state test (the [steady] table); "
                      "--steps applies to periodic_chute scenes (0 with --write-initial: only set up)",
                      opt->steps, kind));
    if (jump && opt->check)
      throw InputError(fmt::format("--check: {}; the energy budget is tracked on periodic_chute scenes", kind));
    if (opt->steps == 0 && jump && opt->write_initial.empty())
      throw InputError(
          fmt::format("--steps 0: {}; 0 steps means only writing the initial grains (--write-initial)", kind));
    if (!opt->snapshot_dir.empty()) {
      scene.output.snapshot_dir = opt->snapshot_dir;
      // A scene without [output] snapshot_dir reads with no snapshot count: --snapshots then writes the default.
      if (scene.output.snapshots == 0) scene.output.snapshots = dem::OutputOptions{}.snapshots;
    }
    if (!opt->flux_csv.empty()) scene.output.flux_csv = opt->flux_csv;
    // Every output path is checked (and locked against a second process) before the work starts.
    OutputClaims claims;
    claims.file(opt->write_initial, "--write-initial");
    if (jump && !(opt->steps == 0 && !opt->write_initial.empty())) {
      claims.directory(scene.output.snapshot_dir, opt->snapshot_dir.empty() ? "[output] snapshot_dir" : "--snapshots");
      claims.file(scene.output.flux_csv, opt->flux_csv.empty() ? "[output] flux_csv" : "--flux-csv");
    }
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
    run.cache_dir = cache_directory();
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    if ((tty || opt->progress) && !opt->no_progress) run.progress = print_progress;
    install_stop_signal_handlers();  // SIGINT/SIGTERM: stop at a safe point, say what was kept (exit 128 + signal)
    try {
      if (!jump) {
        const dem::ChuteRunResult r = dem::run_periodic_chute(scene, run);
        if (run.progress) fmt::print(stderr, "\n");
        fmt::print("{}", opt->format == "json" ? r.to_json() : r.report());
        return;
      }
      const dem::StandingJumpResult r = dem::run_standing_jump(scene, run);
      if (run.progress) fmt::print(stderr, "\n");
      fmt::print("{}", opt->format == "json" ? r.to_json() : r.report());
      if (!r.steady()) throw NoJumpError(r.verdict_message());
    } catch (const Interrupted& e) {
      if (run.progress) fmt::print(stderr, "\n");
      std::string kept;
      if (!opt->write_initial.empty()) kept += fmt::format("; kept the initial grains {}", opt->write_initial);
      if (jump && !scene.output.flux_csv.empty())
        kept += fmt::format("; the flux CSV {} is written at the end, so none was", scene.output.flux_csv.string());
      throw Interrupted(e.signal_number(), fmt::format("simulate: {}{}; a DEM run does not resume: re-run it with: {}",
                                                       e.what(), kept, command_line()));
    }
  });
}

}  // namespace granjump::cli
