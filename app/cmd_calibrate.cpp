// `granjump calibrate`: fit alpha (4.1), beta (4.2), gamma (4.3) to a results table and write a
// coefficient file. Parses, calls the library (granjump/validation/calibration.h), prints.
#include <fmt/core.h>
#include <fmt/ranges.h>

#include <optional>

#include <limits>
#include <cmath>
#include <memory>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"
#include "granjump/validation/calibration.h"
#include "granjump/validation/closure_calibration.h"

namespace granjump::cli {

namespace {

struct CalibrateOptions {
  std::string data, dim, out, name = "dem", case_set, objective = "log", note;
  std::vector<double> bias;  // ratio, lo, hi
  std::string bias_reference = "paper", bias_source;
  int bootstrap = 2000;
  std::uint64_t seed = 20230757;
  double confidence = 0.95;
  bool closure = false;
  std::string closure_data, closure_dim;
};

}  // namespace

void register_calibrate(CLI::App& app) {
  auto opt = std::make_shared<CalibrateOptions>();
  CLI::App* sub = app.add_subcommand(
      "calibrate", "Fit alpha (4.1), beta (4.2), gamma (4.3) to a results table; optionally write a coefficient file");
  sub->add_option("--data", opt->data, "results table (CSV, columns of manuals/validation.md)")->required();
  sub->add_option("--dim", opt->dim, "2d or 3d: which rows to fit")->required()->transform(one_of({"2d", "3d"}));
  sub->add_option("--out", opt->out, "write the coefficient set to this TOML file (loadable by --coefficients)");
  sub->add_option("--name", opt->name, "name of the coefficient set written (default dem)");
  sub->add_option("--case-set", opt->case_set, "the case set the table comes from, for the provenance "
                                               "(e.g. data/validation/index.toml)");
  sub->add_option("--objective", opt->objective,
                  "log (least squares on log residuals, default) or figure6 "
                  "(least squares on 2(P-M)/(P+M))")
      ->transform(one_of({"log", "figure6"}));
  sub->add_option("--bootstrap", opt->bootstrap,
                  "bootstrap resamples over cases (default 2000; 0 = Jacobian only; 0 to 10^6)")
      ->transform(integer_in(0, 1000000));
  sub->add_option("--seed", opt->seed, "bootstrap seed (default 20230757; 0 to 2^64 - 1)")
      ->transform(integer_in(0, std::numeric_limits<std::uint64_t>::max()));
  sub->add_option("--confidence", opt->confidence, "level of the intervals (default 0.95)")
      ->transform(finite_number(true));
  sub->add_option("--note", opt->note, "appended to the set's provenance summary, which every output using it prints "
                                       "(e.g. the fidelity's known bias)");
  auto* bias = sub->add_option("--fidelity-bias", opt->bias,
                               "RATIO LO HI: the table's fidelity gives gamma = RATIO x the reference fidelity's "
                               "(interval [LO, HI] at --confidence), measured on the same case(s); written as "
                               "[provenance.bias], which sweep corrects for")
                   ->expected(3);
  sub->add_option("--fidelity-bias-reference", opt->bias_reference,
                  "the reference fidelity of --fidelity-bias (default paper)")
      ->needs(bias);
  sub->add_option("--fidelity-bias-source", opt->bias_source,
                  "where --fidelity-bias was measured (runs, files, commands); required with it")
      ->needs(bias);
  auto* closure = sub->add_flag("--closure", opt->closure,
                                "also calibrate the balance's closure on the measured momentum budgets (budget_* "
                                "columns) and write it as [closure]; the text report compares the closures by their "
                                "leave-one-out h2 error");
  sub->add_option("--closure-data", opt->closure_data, "with --closure: the results table of the budgets (default --data)")
      ->needs(closure);
  sub->add_option("--closure-dim", opt->closure_dim,
                  "with --closure: the dimension of the budget rows (default --dim); another dimension's closure is "
                  "scored on this set's rows of --data")
      ->needs(closure)
      ->transform(one_of({"2d", "3d"}));
  sub->callback([opt]() {
    if (!opt->bias.empty()) {
      const double r = opt->bias[0], lo = opt->bias[1], hi = opt->bias[2];
      if (!(std::isfinite(lo) && std::isfinite(hi) && lo > 0 && lo <= r && r <= hi))
        throw InputError(
            fmt::format("--fidelity-bias {} {} {}: expected finite RATIO LO HI with 0 < LO <= RATIO <= HI", r, lo, hi));
      if (opt->bias_source.empty())
        throw InputError("--fidelity-bias needs --fidelity-bias-source (where the bias was measured)");
    }
    CalibrationOptions o;
    o.dim = opt->dim == "2d" ? Dimension::two_d : Dimension::three_d;
    o.objective = opt->objective == "log" ? CalibrationObjective::log_least_squares
                                          : CalibrationObjective::figure6_error;
    o.bootstrap_resamples = opt->bootstrap;
    o.seed = opt->seed;
    o.confidence = opt->confidence;
    require_readable_file(opt->data, "--data");
    OutputClaims claims;  // checked (and locked) before the fit: a refusal prints no report
    claims.file(opt->out, "--out");
    const auto rows = read_results_csv(opt->data);
    const Calibration c = calibrate(rows, o);
    fmt::print("{}", c.report());
    std::optional<ClosureCalibration> cc;
    const std::string closure_data = opt->closure_data.empty() ? opt->data : opt->closure_data;
    const std::string closure_dim = opt->closure_dim.empty() ? opt->dim : opt->closure_dim;
    if (opt->closure) {
      if (!opt->closure_data.empty()) require_readable_file(closure_data, "--closure-data");
      ClosureCalibrationOptions co = o;  // the same bootstrap, seed and confidence
      co.dim = closure_dim == "2d" ? Dimension::two_d : Dimension::three_d;
      cc = calibrate_closure(opt->closure_data.empty() ? rows : read_results_csv(closure_data), co);
      if (co.dim != o.dim) score_on_other_dimension(*cc, rows, o.dim, opt->data);
      fmt::print("\n{}", cc->report());
      if (co.dim != o.dim)
        fmt::print("\non the {} rows of {}: h2 error median {:.1f} %, p90 {:.1f} %, max {:.1f} %, {} of {} refused\n",
                   opt->dim, opt->data, 100 * cc->record.h2_median_abs, 100 * cc->record.h2_p90_abs,
                   100 * cc->record.h2_max_abs, cc->record.h2_refused, cc->record.h2_cases);
    }
    if (opt->out.empty()) return;
    CalibrationProvenance p;
    p.name = opt->name;
    p.data_file = opt->data;
    p.case_set = opt->case_set;
    p.note = opt->note;
    if (!opt->bias.empty())
      p.bias = FidelityBias{opt->bias[0],    opt->bias[1],        opt->bias[2],
                            opt->confidence, opt->bias_reference, opt->bias_source};
    p.commit = current_git_commit();
    p.date = utc_timestamp();
    p.command = fmt::format(
        "granjump calibrate --data {} --dim {} --objective {} --bootstrap {} --seed {} "
        "--confidence {} --name {}{}{}{}{}{}",
        opt->data, opt->dim, opt->objective, opt->bootstrap, opt->seed, opt->confidence, opt->name,
        opt->case_set.empty() ? "" : " --case-set " + opt->case_set,
        opt->note.empty() ? "" : " --note " + shell_quote(opt->note),
        opt->bias.empty() ? std::string()
                          : fmt::format(" --fidelity-bias {} {} {} --fidelity-bias-reference {} "
                                        "--fidelity-bias-source {}",
                                        opt->bias[0], opt->bias[1], opt->bias[2], shell_quote(opt->bias_reference),
                                        shell_quote(opt->bias_source)),
        opt->closure ? fmt::format(" --closure{}{}", opt->closure_data.empty() ? "" : " --closure-data " + opt->closure_data,
                                   opt->closure_dim.empty() ? "" : " --closure-dim " + opt->closure_dim)
                     : std::string(),
        " --out " + opt->out);
    std::string text = coefficient_file_text(c, p);
    if (cc)
      text += closure_toml(
          *cc, fmt::format("budget-{}-{}", opt->name, closure_dim),
          fmt::format("calibrated on the momentum budgets granjump's own DEM measured in {} {} case(s) of {} (fidelity "
                      "{}), family {} ({}), F {:.4g}-{:.4g}; h2 error: {}",
                      cc->case_names.size(), closure_dim, closure_data, fmt::format("{}", fmt::join(cc->fidelities, ", ")),
                      to_string(cc->chosen), describe(cc->chosen), cc->closure.froude_lo, cc->closure.froude_hi, cc->record.h2_error_method));
    write_file_atomically(opt->out, text);
    fmt::print("wrote coefficient set '{}' ({}) to {}\n", opt->name, opt->dim, opt->out);
  });
}

}  // namespace granjump::cli
