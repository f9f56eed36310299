// `granjump size`: one design query.
#include <fmt/core.h>

#include <memory>

#include "cli_util.h"
#include "commands.h"
#include "granjump/core/errors.h"
#include "granjump/design/batch.h"
#include "granjump/design/calculation_report.h"
#include "granjump/design/dam.h"
#include "granjump/validation/calibration.h"

namespace granjump::cli {

namespace {

struct SizeOptions {
  std::string case_file, format = "text", report, batch, out;
  bool require_jump = false;
  DesignCase flags;
};

// --slope-deg for slope_deg, etc.
std::string flag_name(const char* key) {
  std::string s = key;
  for (auto& ch : s)
    if (ch == '_') ch = '-';
  return "--" + s;
}

}  // namespace

void register_size(CLI::App& app) {
  auto opt = std::make_shared<SizeOptions>();
  CLI::App* sub = app.add_subcommand("size", "Size a catching dam for one incoming flow (a design query)");
  sub->add_option("--case", opt->case_file, "TOML case file; flags override its values");
  std::vector<DesignField> fields = design_fields();
  fields.push_back(bulk_density_field());
  for (const auto& f : fields) {
    const std::string name = flag_name(f.key);
    sub->add_option_function<double>(
        name,
        [opt, f, name](double v) {
          opt->flags.*(f.member) = v;
          opt->flags.origin[f.key] = name;
        },
        fmt::format("{} [{}]", f.meaning, f.unit));
  }
  sub->add_option_function<std::string>(
         "--dim", [opt](const std::string& v) { opt->flags.dim = v, opt->flags.origin["dim"] = "--dim"; },
         "2d or 3d (default 3d): selects the coefficient set and the defaults")
      ->transform(lower_case());
  sub->add_option_function<std::string>(
      "--coefficients",
      [opt](const std::string& v) { opt->flags.coefficients = v, opt->flags.origin["coefficients"] = "--coefficients"; },
      "coefficient set name (data/coefficients/NAME-<dim>.toml) or a TOML file");
  sub->add_option_function<std::string>(
         "--closure", [opt](const std::string& v) { opt->flags.closure = v, opt->flags.origin["closure"] = "--closure"; },
         "closure of the jump balance: measured (default when the coefficient set has one: calibrated on the DEM's "
         "measured momentum budgets) or paper (mu_eff = mu_b, k = 1, trapezoid hold-up)")
      ->transform(lower_case());
  sub->add_option("--format", opt->format, "text (default), brief or json")
      ->transform(one_of({"text", "brief", "json"}));
  CLI::Option* report =
      sub->add_option("--report", opt->report,
                      "also write the calculation report: FILE.md (figure FILE-flow.svg beside it) or FILE.html");
  CLI::Option* batch = sub->add_option("--batch", opt->batch,
                                       "size every row of a CSV of cases (columns: case-file keys with units, "
                                       "e.g. h_m, u_m_s, phi; see manuals/user-guide.md); needs --out");
  CLI::Option* out = sub->add_option("--out", opt->out, "with --batch: the results CSV, one row per case");
  batch->excludes(report);
  out->needs(batch);
  sub->add_flag("--require-jump", opt->require_jump,
                "exit 3 (no physical solution) when no standing jump forms, instead of sizing the dam without it");
  sub->callback([opt]() {
    // Output paths first: a bad one is refused before any work.
    if (!opt->batch.empty() && opt->out.empty()) throw InputError("--batch needs --out FILE (the results CSV)");
    if (!opt->out.empty()) check_output_path(opt->out, "--out");
    if (!opt->report.empty()) {  // the format first: a .pdf is refused before its directory is looked at
      const ReportFormat format = report_format(opt->report);
      check_output_path(opt->report, "--report");
      if (format == ReportFormat::markdown)
        check_output_path(report_figure_path(opt->report), "--report (its figure)");
    }
    DesignCase c;
    if (!opt->case_file.empty()) c = read_case_file(opt->case_file);
    overlay(c, opt->flags);
    if (!opt->batch.empty()) {
      const BatchSummary s = run_batch(opt->batch, opt->out, c);
      fmt::print("batch {}: {} case(s): {} ok, {} no jump, {} input error(s); results in {}\n", opt->batch, s.rows,
                 s.ok, s.no_jump, s.input_error, opt->out);
      return;
    }
    const DesignInput input = resolve_design_input(c);
    const ScalingCoefficients coefficients = load_coefficients(input.coefficients, input.dim);
    const DesignResult result = size_dam(input, coefficients);
    if (opt->require_jump && !result.has_jump()) throw NoJumpError(result.jump_absent_reason);
    if (!opt->report.empty()) {
      const auto files = write_calculation_report(
          c, result, opt->report, {command_line(), utc_timestamp(), opt->case_file});
      if (opt->format != "json")
        fmt::print("calculation report: {}{}\n\n", files[0].string(),
                   files.size() > 1 ? fmt::format(" (figure {})", files[1].string()) : "");
    }
    if (opt->format == "json")
      fmt::print("{}", result.to_json());
    else if (opt->format == "brief")
      fmt::print("{}", result.brief_report());
    else
      fmt::print("{}", result.full_report());
  });
}

}  // namespace granjump::cli
