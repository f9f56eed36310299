// `granjump validate`: validation mode. Parses, calls the library (granjump/validation/validate.h),
// prints. Exit code 4 when a checked paper fact FAILs (documented in manuals/validation.md).
#include <fmt/core.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"
#include "granjump/platform/interrupt.h"
#include "granjump/design/dam.h"
#include "granjump/platform/input_path.h"
#include "granjump/validation/design_check.h"
#include "granjump/validation/validate.h"

namespace granjump::cli {

namespace {

struct ValidateCliOptions {
  std::vector<std::string> cases;
  bool all = false;
  std::string fidelity = "index", results = "validation-results", table, index, plot;
  std::vector<std::string> coefficients;
  int threads = 1;
  bool retry_failed = false;
  // --design
  std::string design, dim = "2d", format = "text";
  double lab_d = 0;
  int seeds = 1, tuning_runs = 3;
  double tolerance = 0.05;
  bool plan = false, prefill = false;
};

}  // namespace

void register_validate(CLI::App& app) {
  auto opt = std::make_shared<ValidateCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "validate", "Validation mode: simulate -> measure -> predict the case set, check the paper's facts");
  auto* c = sub->add_option("--case", opt->cases, "case name of data/validation/index.toml (repeatable)");
  auto* a = sub->add_flag("--all", opt->all, "every case of the index");
  auto* t = sub->add_option("--table", opt->table, "no simulation: check the facts and predictions on this results CSV");
  c->excludes(a), c->excludes(t), a->excludes(t);
  sub->add_option("--fidelity", opt->fidelity,
                  "DEM fidelity: paper, medium, quick, or index (default): each case at the level of the committed "
                  "results (index defaults fidelity_2d / fidelity_3d)")
      ->transform(one_of({"paper", "medium", "quick", "index"}));
  auto* threads = sub->add_option("--threads", opt->threads, "DEM threads per case (default 1; 1 to 256)")
                      ->transform(integer_in(1, 256));
  auto* retry =
      sub->add_flag("--retry-failed", opt->retry_failed, "re-run cases recorded without a result (status.json)");
  auto* results =
      sub->add_option("--results", opt->results, "results directory (default validation-results); resumable");
  sub->add_option("--coefficients", opt->coefficients,
                  "coefficient set name (both dimensions), or TOML files (repeatable), each used for the dimension "
                  "it declares; default: the DEM-calibrated set");
  auto* index = sub->add_option("--index", opt->index, "case index (default data/validation/index.toml)");
  sub->add_option("--plot", opt->plot, "write the figure-4/6/7 equivalents (PNG, gnuplot) into this directory");
  // --table runs no simulation: the simulation's options would be ignored, so they are refused with it.
  for (CLI::Option* o : {threads, retry, results, index}) t->excludes(o);
  auto* design = sub->add_option("--design", opt->design,
                                 "re-simulate this size case file (TOML) as a similarity scene at its F, h/d, phi, "
                                 "zeta, mu_b, mu; measured L and h2 against size's predictions");
  auto* dim = sub->add_option("--dim", opt->dim, "with --design: the simulated dimension, 2d (default) or 3d")
                  ->transform(one_of({"2d", "3d"}));
  auto* lab_d = sub->add_option("--d", opt->lab_d, "with --design: grain diameter of a lab-scale copy [m] (default: "
                                                   "the case's d)");
  auto* seeds = sub->add_option("--seeds", opt->seeds, "with --design: seeds (1 to 64, default 1)")
                    ->transform(integer_in(1, 64));
  auto* tuning = sub->add_option("--tuning-runs", opt->tuning_runs,
                                 "with --design: at most this many runs correct the inlet state (1 to 10, default 3)")
                     ->transform(integer_in(1, 10));
  auto* tol = sub->add_option("--tolerance", opt->tolerance,
                              "with --design: the achieved F and h/d within this fraction of the target (default 0.05)");
  auto* plan = sub->add_flag("--plan", opt->plan,
                             "with --design: write the first run's scene (run-1/scene.toml) and print its size, "
                             "contacts and steady-state test; simulate nothing");
  auto* prefill = sub->add_flag("--prefill", opt->prefill,
                                "with --design: start each run as the jump it should hold (the flow up to the held "
                                "position, a deposit of 2 x the predicted h2 beyond it), the outlet open at once");
  auto* format = sub->add_option("--format", opt->format, "with --design: text (default) or json")
                     ->transform(one_of({"text", "json"}));
  design->excludes(c), design->excludes(a), design->excludes(t), design->excludes(retry), design->excludes(index);
  for (CLI::Option* o : {dim, lab_d, seeds, tuning, tol, format, plan, prefill}) o->needs(design);
  sub->callback([opt]() {
    if (!opt->design.empty()) {
      if (!(opt->tolerance > 0 && opt->tolerance < 1))
        throw InputError(fmt::format("--tolerance {}: out of range, expected 0 < tolerance < 1", opt->tolerance));
      OutputClaims claims;
      claims.directory(opt->results, "--results");
      require_readable_file(opt->design, "--design");
      DesignCase dc = read_case_file(opt->design);
      DesignCheckOptions o;
      o.dim = opt->dim == "3d" ? Dimension::three_d : Dimension::two_d;
      if (opt->lab_d != 0) o.d_m = opt->lab_d;
      o.seeds = opt->seeds, o.threads = opt->threads, o.tuning_runs = opt->tuning_runs;
      o.state_tolerance = opt->tolerance;
      o.plan_only = opt->plan;
      o.prefill = opt->prefill;
      o.fidelity = opt->fidelity == "index" ? "paper" : opt->fidelity;
      o.work_dir = opt->results;
      o.cache_dir = cache_directory();
      o.log = [](const std::string& line) { fmt::print(stderr, "validate --design: {}\n", line); };
      if (::isatty(STDERR_FILENO) != 0) {  // a progress line (the run's end, time < 0, ends it)
        o.progress = [](const dem::Progress& p) {
          if (p.time_s < 0)
            fmt::print(stderr, "\n");
          else
            print_progress(p);
        };
      } else {  // a log: one line a minute
        auto last = std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
        o.progress = [last](const dem::Progress& p) {
          const auto now = std::chrono::steady_clock::now();
          if (p.time_s < 0 || now - *last < std::chrono::seconds(60)) return;
          *last = now;
          fmt::print(stderr, "validate --design: [{}] t = {:.2f} s simulated, step {}, {:.0f} steps/s\n", p.phase,
                     p.time_s, p.steps_done, p.steps_per_second);
        };
      }
      install_stop_signal_handlers();
      const DesignCheckResult r = check_design(dc, opt->design, o);
      write_file_atomically(std::filesystem::path(opt->results) / "design.json", r.to_json());
      fmt::print("{}", opt->format == "json" ? r.to_json() : r.report());
      if (opt->format != "json") fmt::print("runs in {}/ (run-K/, design.json)\n", opt->results);
      if (r.seeds() == 0 && !r.plan_only) throw NoJumpError(r.verdict);
      return;
    }
    ValidationRun run;
    OutputClaims claims;  // every output checked (and locked) before the work: a refusal prints no report
    if (opt->table.empty()) claims.directory(opt->results, "--results");
    claims.directory(opt->plot, "--plot");
    if (!opt->table.empty()) require_readable_file(opt->table, "--table");
    if (!opt->table.empty()) {
      run = check_results_table(read_results_csv(opt->table), opt->coefficients);
    } else {
      if (!opt->all && opt->cases.empty())
        throw InputError("validate: name the cases (--case NAME, repeatable), or --all, or --table FILE.csv");
      ValidateOptions o;
      o.index = opt->index;
      o.cases = opt->cases;
      o.fidelity = opt->fidelity;
      o.threads = opt->threads;
      o.retry_failed = opt->retry_failed;
      o.results_dir = opt->results;
      o.coefficients = opt->coefficients;
      o.log = [](const std::string& line) { fmt::print(stderr, "validate: {}\n", line); };
      install_stop_signal_handlers();  // SIGINT/SIGTERM: stop at a safe point (exit 128 + signal), resumable
      run = run_validation(o);
    }
    fmt::print("{}", run.report());
    if (!opt->plot.empty())
      for (const auto& f : write_validation_plots(run, opt->plot)) fmt::print("plot: {}\n", f);
    if (opt->table.empty()) fmt::print("results written to {}/ (results.csv, predictions.csv, validation.json)\n", opt->results);
    if (any_fact_failed(run.facts))
      throw CheckFailedError("validate: at least one checked paper fact FAILED (exit code 4)");
  });
}

}  // namespace granjump::cli
