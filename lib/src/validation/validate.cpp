#include "granjump/validation/validate.h"

#include <chrono>
#include <fstream>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"
#include "granjump/core/flow.h"
#include "granjump/platform/interrupt.h"
#include "granjump/core/scaling_law.h"
#include "granjump/dem/scene.h"
#include "granjump/dem/standing_jump.h"
#include "granjump/measure/measure.h"
#include "granjump/measure/snapshots.h"
#include "granjump/validation/closure_check.h"

namespace granjump {

namespace fs = std::filesystem;

namespace {

bool finite(double x) { return std::isfinite(x); }
double error6(double P, double M) { return 2 * (P - M) / (P + M); }  // figure 6
nlohmann::json num(double x) { return finite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

void say(const ValidateOptions& o, const std::string& line) {
  if (o.log) o.log(line);
}

// h2 measured and per closure (closure_check.h) for one case of validation.json.
nlohmann::json h2_json(const CaseResult& r, const ScalingCoefficients& c) {
  nlohmann::json j = {{"measured_m", num(r.h_star_m)}};
  for (const Closure k : all_closures) {
    const H2Prediction p = predict_h2(r, k, c);
    nlohmann::json e = {{"status", to_string(p.status)}, {"h2_m", num(p.h2_m)}, {"error", num(p.error)}};
    if (!p.reason.empty()) e["reason"] = p.reason;
    j[to_string(k)] = e;
  }
  return j;
}

}  // namespace

CasePrediction predict_case(const CaseResult& r, const ScalingCoefficients& c) {
  CasePrediction p;
  const double slope = degrees_to_radians(r.zeta_deg);
  const double Fm1 = froude_mass_holdup_minus_one(r.u_m_s, r.h_m, r.phi, slope);
  if (!(Fm1 > 0)) return p;
  const double F = froude_mass_holdup(r.u_m_s, r.h_m, r.phi, slope);
  p.L_43_m = r.d_m * jump_length_over_d(c.gamma, r.phi, r.h_m / r.d_m, F, Fm1);  // (4.3)
  p.error_43 = error6(p.L_43_m, r.L_m);
  p.u_s_42_m_s = slip_velocity(c.beta, r.u_m_s, r.d_m / r.h_m, r.phi);  // (4.2)
  if (finite(r.u_s_m_s)) {
    p.error_u_s = error6(p.u_s_42_m_s, r.u_s_m_s);
    p.L_41_m = r.d_m * jump_length_over_d_basal(c.alpha, r.froude_basal(), Fm1);  // (4.1), measured F_s
    p.error_41 = error6(p.L_41_m, r.L_m);
  }
  return p;
}

std::vector<CaseResult> ValidationRun::table() const {
  std::vector<CaseResult> rows;
  for (const auto& c : cases)
    if (c.has_result) rows.push_back(c.result);
  return rows;
}

std::string ValidationRun::predictions_csv() const {
  std::string s =
      "case,dim,F,Fs,L_m,L_41_m,L_43_m,error_41,error_43,L_over_h,L_43_over_h,u_s_m_s,u_s_42_m_s,error_u_s,"
      "h_star_m,h2_size_m,error_h2_size,h2_measured_m,error_h2_measured\n";
  auto f = [](double x) { return finite(x) ? fmt::format("{}", x) : std::string(); };
  for (const auto& c : cases) {
    if (!c.has_result) continue;
    const auto& r = c.result;
    const auto& p = c.prediction;
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.case_name, to_string(r.dim), f(r.froude()),
                     f(r.froude_basal()), f(r.L_m), f(p.L_41_m), f(p.L_43_m), f(p.error_41), f(p.error_43),
                     f(r.length_over_h()), f(p.L_43_m / r.h_m), f(r.u_s_m_s), f(p.u_s_42_m_s), f(p.error_u_s));
    s.pop_back();  // the h2 of the size closure (closure_check.h), with this run's coefficient set
    const auto& coef = r.dim == Dimension::two_d ? coefficients_2d : coefficients_3d;
    const H2Prediction h2 = predict_h2(r, Closure::size, coef), h2m = predict_h2(r, Closure::measured, coef);
    s += fmt::format(",{},{},{},{},{}\n", f(r.h_star_m), f(h2.h2_m), f(h2.error), f(h2m.h2_m), f(h2m.error));
  }
  return s;
}

std::string ValidationRun::report() const {
  std::string s = fmt::format("coefficients: 2d {} ({}), 3d {} ({})\n\n", coefficients_2d.source_file,
                              coefficients_2d.provisional ? "PROVISIONAL" : "calibrated", coefficients_3d.source_file,
                              coefficients_3d.provisional ? "PROVISIONAL" : "calibrated");
  s += fmt::format("{:<26} {:>3} {:>6} {:>6} {:>8} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7}  {}\n", "case", "dim", "F", "Fs",
                   "L_M [m]", "L41 [m]", "L43 [m]", "e41", "e43", "L/h", "L43/h", "status");
  for (const auto& c : cases) {
    if (!c.has_result) {
      s += fmt::format("{:<26} {:>3} {:>6} {:>6} {:>8} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7}  {}\n", c.name,
                       to_string(c.dim), "-", "-", "-", "-", "-", "-", "-", "-", "-", c.status);
      continue;
    }
    const auto& r = c.result;
    const auto& p = c.prediction;
    auto g = [](double x, int prec) { return finite(x) ? fmt::format("{:.{}f}", x, prec) : std::string("n/a"); };
    s += fmt::format("{:<26} {:>3} {:>6} {:>6} {:>8} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7}  {}\n", c.name,
                     to_string(c.dim), g(r.froude(), 3), g(r.froude_basal(), 3), g(r.L_m, 3), g(p.L_41_m, 3),
                     g(p.L_43_m, 3), g(p.error_41, 3), g(p.error_43, 3), g(r.length_over_h(), 2),
                     g(p.L_43_m / r.h_m, 2), c.status);
  }
  s += "(e = 2(L_P - L_M)/(L_P + L_M), figure 6 of the paper)\n\n";
  const auto h2 = check_h2(table(), coefficients_2d, coefficients_3d);
  s += "h2, the height behind the jump (the dam height), per closure against h* measured at the jump end:\n";
  s += h2_case_table(h2) + "\n" + h2_summary_table(summarize_h2(h2)) + "\npaper facts:\n";
  s += facts_report(facts);
  return s;
}

std::string ValidationRun::to_json() const {
  nlohmann::json j;
  auto coef = [](const ScalingCoefficients& c) {
    return nlohmann::json{{"file", c.source_file}, {"status", c.provisional ? "provisional" : "calibrated"},
                          {"alpha", c.alpha}, {"beta", c.beta}, {"gamma", c.gamma}};
  };
  j["coefficients"] = {{"2d", coef(coefficients_2d)}, {"3d", coef(coefficients_3d)}};
  j["cases"] = nlohmann::json::array();
  for (const auto& c : cases) {
    nlohmann::json k = {{"case", c.name}, {"dim", to_string(c.dim)}, {"status", c.status}, {"has_result", c.has_result}};
    if (c.has_result) {
      const auto& r = c.result;
      const auto& p = c.prediction;
      k["measured"] = {{"zeta_deg", r.zeta_deg}, {"mu_b", num(r.mu_b)}, {"mu", num(r.mu)}, {"H_over_d", num(r.H_over_d)},
                       {"d_m", r.d_m}, {"h_m", r.h_m}, {"u_m_s", r.u_m_s}, {"phi", r.phi}, {"u_s_m_s", num(r.u_s_m_s)},
                       {"F", num(r.froude())}, {"Fr", num(r.froude_classic())}, {"Fs", num(r.froude_basal())},
                       {"L_m", r.L_m}, {"L_over_h", r.length_over_h()}, {"h_star_m", num(r.h_star_m)},
                       {"u_star_m_s", num(r.u_star_m_s)}, {"phi_star", num(r.phi_star)},
                       {"bagnold_r2", num(r.bagnold_r2)}, {"wall_time_s", num(r.wall_time_s)},
                       {"fidelity", r.fidelity}, {"engine", r.engine}};
      k["predicted"] = {{"L_41_m", num(p.L_41_m)}, {"L_43_m", num(p.L_43_m)}, {"u_s_42_m_s", num(p.u_s_42_m_s)},
                        {"error_41", num(p.error_41)}, {"error_43", num(p.error_43)}, {"error_u_s", num(p.error_u_s)}};
    }
    if (c.has_result) k["h2"] = h2_json(c.result, c.dim == Dimension::two_d ? coefficients_2d : coefficients_3d);
    j["cases"].push_back(k);
  }
  j["h2_summary"] = nlohmann::json::array();
  for (const auto& row : summarize_h2(check_h2(table(), coefficients_2d, coefficients_3d)))
    j["h2_summary"].push_back({{"closure", to_string(row.closure)},
                               {"description", describe(row.closure)},
                               {"dim", row.scope},
                               {"cases", row.summary.cases},
                               {"refused", row.summary.refused},
                               {"median_abs_error", num(row.summary.median_abs)},
                               {"p90_abs_error", num(row.summary.p90_abs)},
                               {"median_error", num(row.summary.median_signed)}});
  j["facts"] = nlohmann::json::parse(facts_json(facts));
  j["any_fact_failed"] = any_fact_failed(facts);
  return j.dump(2) + "\n";
}

std::pair<ScalingCoefficients, ScalingCoefficients> load_validation_coefficients(const std::vector<std::string>& specs) {
  std::string set_2d, set_3d;
  for (const auto& spec : specs) {
    if (!names_coefficient_file(spec)) {
      if (specs.size() > 1)
        throw InputError(fmt::format("--coefficients '{}': a set name applies to both dimensions and cannot be "
                                     "combined with another --coefficients", spec));
      set_2d = set_3d = spec;
      continue;
    }
    std::string& slot = coefficient_file_dimension(spec) == Dimension::two_d ? set_2d : set_3d;
    if (!slot.empty())
      throw InputError(fmt::format("--coefficients '{}' and '{}': two files for the same dimension", slot, spec));
    slot = spec;
  }
  if (set_2d.empty()) set_2d = default_coefficient_set();
  if (set_3d.empty()) set_3d = default_coefficient_set();
  return {load_coefficients(set_2d, Dimension::two_d), load_coefficients(set_3d, Dimension::three_d)};
}

ValidationRun check_results_table(const std::vector<CaseResult>& rows, const std::vector<std::string>& coefficients) {
  ValidationRun run;
  std::tie(run.coefficients_2d, run.coefficients_3d) = load_validation_coefficients(coefficients);
  for (const auto& r : rows) {
    CaseOutcome c;
    c.name = r.case_name, c.dim = r.dim, c.status = "from table", c.has_result = true, c.result = r;
    c.prediction = predict_case(r, r.dim == Dimension::two_d ? run.coefficients_2d : run.coefficients_3d);
    run.cases.push_back(c);
  }
  FactOptions fo;
  fo.gamma_2d = run.coefficients_2d.gamma, fo.gamma_3d = run.coefficients_3d.gamma;
  run.facts = check_paper_facts(run.table(), fo);
  return run;
}

void write_validation_outputs(const ValidationRun& run, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(fmt::format("--results '{}': cannot create the directory: {}", dir.string(), ec.message()));
  write_results_csv(dir / "results.csv", run.table());
  write_file_atomically(dir / "predictions.csv", run.predictions_csv());
  write_file_atomically(dir / "validation.json", run.to_json());
}

namespace {

// The cases --case names (all when none), in the order given; an unknown name is an InputError listing the cases.
std::vector<ValidationCase> chosen_cases(const ValidateOptions& o, const fs::path& index,
                                         const std::vector<ValidationCase>& all) {
  std::vector<ValidationCase> chosen;
  if (o.cases.empty()) {
    chosen = all;
  } else {
    for (const auto& name : o.cases) {
      auto it = std::find_if(all.begin(), all.end(), [&](const ValidationCase& c) { return c.name == name; });
      if (it == all.end()) {
        std::vector<std::string> names;
        for (const auto& c : all) names.push_back(c.name);
        throw InputError(
            fmt::format("--case '{}': no such case in {}; cases: {}", name, index.string(), fmt::join(names, ", ")));
      }
      chosen.push_back(*it);
    }
  }
  return chosen;
}

// A case whose result.csv exists: checked (one row, same fidelity, same thread class) and read into `out`.
// The jump's momentum budget between its measured start and end (measure/budget.h), when the snapshots carry
// contact side files: attached to m (measure.json) and, in the closure's terms, to the row. False without them.
bool add_budget(const measure::SnapshotSet& set, measure::MeasureResult& m, CaseResult& r) {
  measure::MomentumBudget b = measure::momentum_budget(set, measure::MeasureOptions{}, m.start_m, m.end_m);
  if (!b.contacts) return false;  // a snapshot without its contact file: no budget recorded
  m.budget = std::move(b);
  const auto t = measure::closure_terms(*m.budget);
  if (!t) return false;
  r.budget_residual = t->residual, r.budget_residual_se = t->residual_se;
  r.budget_k_in = t->k_in, r.budget_k_out = t->k_out, r.budget_flux_in = t->flux_in, r.budget_flux_out = t->flux_out;
  r.budget_holdup = t->holdup, r.budget_mu = t->mu;
  return true;
}

// A resumed result without the budget whose snapshots carry contact files (a run from before validate measured
// the budget): measured again, and only if the measurement reproduces the stored L and h* to rounding, the budget
// is added to result.csv and measure.json.
void add_budget_on_resume(const ValidateOptions& o, const fs::path& dir, CaseResult& r) {
  if (r.has_budget() || !fs::is_directory(dir / "snapshots" / "contacts")) return;
  const auto set = measure::read_snapshot_directory(dir / "snapshots");
  measure::MeasureResult m = measure::measure_jump(set, measure::MeasureOptions{});
  const auto same = [](double a, double b) { return std::fabs(a - b) <= 1e-12 * std::fabs(b); };
  if (!same(m.length_m, r.L_m) || !same(m.downstream.h_m, r.h_star_m)) {
    say(o, fmt::format("{}: snapshots give L = {} m, h* = {} m, not the stored {} m, {} m: budget not added", r.case_name,
                       m.length_m, m.downstream.h_m, r.L_m, r.h_star_m));
    return;
  }
  if (!add_budget(set, m, r)) return;
  write_file_atomically(dir / "measure.json", m.to_json(false));
  write_results_csv(dir / "result.csv", {r});
  say(o, fmt::format("{}: momentum budget added from the snapshots' contact files (residual {:+.1f} % of the "
                     "incoming momentum flux)", r.case_name, 100 * r.budget_residual));
}

void resume_result(const ValidateOptions& o, const ValidationCase& vc, const fs::path& dir, const std::string& fidelity,
                   const std::string& thread_class, const ScalingCoefficients& coef, CaseOutcome& out) {
  const fs::path result_file = dir / "result.csv";
  const auto rows = read_results_csv(result_file);
  if (rows.size() != 1 || rows[0].case_name != vc.name)
    throw InputError(fmt::format("{}: expected one row for case '{}'; remove the file to re-run the case",
                                 result_file.string(), vc.name));
  if (rows[0].fidelity != fidelity)
    throw InputError(
        fmt::format("{}: case '{}' was run at fidelity '{}', not '{}'; use another --results "
                    "directory or remove the file",
                    result_file.string(), vc.name, rows[0].fidelity, fidelity));
  std::string result_class = "1";
  if (const fs::path sim_file = dir / "simulate.json"; fs::exists(sim_file)) {
    int threads = 0;
    try {
      std::ifstream in(sim_file);
      threads = nlohmann::json::parse(in).at("performance").at("threads").get<int>();
    } catch (const std::exception& e) {
      throw InputError(
          fmt::format("{}: cannot read the thread count of case '{}' ({}); remove the case's "
                      "result.csv to re-run it",
                      sim_file.string(), vc.name, e.what()));
    }
    result_class = threads == 1 ? "1" : "2+";
  }
  if (result_class != thread_class)
    throw InputError(fmt::format(
        "{}: case '{}' was run with {} thread(s), not {} (--threads {}): 1 and 2+ "
        "threads differ in the last digits; use --threads {}, another --results "
        "directory, or remove the file",
        result_file.string(), vc.name, result_class, thread_class, o.threads, result_class == "1" ? "1" : "2"));
  out.has_result = true, out.status = "resumed", out.result = rows[0];
  add_budget_on_resume(o, dir, out.result);
  out.prediction = predict_case(out.result, coef);
  say(o, fmt::format("{}: result exists, not re-run ({})", vc.name, result_file.string()));
}

// A recorded failure (status.json) at this fidelity and thread class: the case's outcome (true), unless it is
// to be re-run.
bool recorded_failure(const ValidateOptions& o, const ValidationCase& vc, const fs::path& status_file,
                      const std::string& fidelity, const std::string& thread_class, CaseOutcome& out) {
  nlohmann::json st;
  try {
    std::ifstream in(status_file);
    st = nlohmann::json::parse(in);
  } catch (const std::exception&) {
    st = nlohmann::json::object();
  }
  const bool same_class =
      !st.contains("thread_class") ? thread_class == "1" : st["thread_class"] == nlohmann::json(thread_class);
  if (st.value("fidelity", std::string()) == fidelity && st.contains("status") && same_class) {
    out.status = st["status"].get<std::string>();
    say(o,
        fmt::format("{}: recorded without a result, not re-run (--retry-failed to run it): {}", vc.name, out.status));
    return true;
  }
  return false;
}

// The results-table row of a measured case.
CaseResult case_result(const ValidationCase& vc, const measure::MeasureResult& m, const dem::StandingJumpResult& sim,
                       const std::string& fidelity) {
  CaseResult r;
  r.case_name = vc.name, r.dim = vc.dim, r.zeta_deg = vc.slope_deg, r.mu_b = vc.mu_b, r.mu = vc.mu;
  r.H_over_d = vc.H_over_d, r.d_m = m.d_m;
  r.h_m = m.incoming.h_m, r.u_m_s = m.incoming.u_m_s, r.phi = m.incoming.phi, r.u_s_m_s = m.slip_m_s;
  r.L_m = m.length_m;
  r.h_star_m = m.downstream.h_m, r.u_star_m_s = m.downstream.u_m_s, r.phi_star = m.downstream.phi;
  r.bagnold_r2 = m.start_profile.fit.valid ? m.start_profile.fit.r_squared : not_measured;
  r.wall_time_s = sim.wall_s;
  r.fidelity = fidelity, r.engine = "granjump";
  r.warnings = fmt::format("{}", fmt::join(m.warnings, " | "));
  r.notes =
      fmt::format("u_s coarse-grained (grain-based {:.4g} m/s); paper steady test at {:.2f} s, strict at {:.2f} s",
                  m.incoming.slip_grain_m_s, sim.paper_steady_time_s, sim.strict_steady_time_s);
  return r;
}

}  // namespace

ValidationRun run_validation(const ValidateOptions& o) {
  if (o.threads < 1 || o.threads > 256)
    throw InputError(fmt::format("--threads = {}: out of range, expected 1 .. 256", o.threads));
  const fs::path index = o.index.empty() ? default_case_index() : o.index;
  const auto all = read_case_index(index);
  const std::vector<ValidationCase> chosen = chosen_cases(o, index, all);
  // Validate every scene before the first (long) run.
  // "index": each case at the level of the committed results (ValidationCase::fidelity).
  auto level_of = [&o](const ValidationCase& c) { return o.fidelity == "index" ? c.fidelity : o.fidelity; };
  for (const auto& c : chosen) (void)dem::load_scene(c.scene, level_of(c));

  ValidationRun run;
  std::tie(run.coefficients_2d, run.coefficients_3d) = load_validation_coefficients(o.coefficients);
  std::error_code ec;
  fs::create_directories(o.results_dir / "cases", ec);
  if (ec) throw InputError(fmt::format("--results '{}': cannot create the directory: {}", o.results_dir.string(), ec.message()));

  for (const auto& vc : chosen) {
    CaseOutcome out;
    out.name = vc.name, out.dim = vc.dim;
    const fs::path dir = o.results_dir / "cases" / vc.name;
    const fs::path result_file = dir / "result.csv";
    const std::string fidelity = level_of(vc);
    const auto& coef = vc.dim == Dimension::two_d ? run.coefficients_2d : run.coefficients_3d;
    // Thread class of a run: 1 thread and 2+ threads differ in the last digits (reduction order; 2, 3, ...
    // threads are the same run), so a case resumes only in its own class. A result's class is the thread count
    // its simulate.json records, a failure's the status.json key "thread_class"; files without it were written
    // before it was recorded, all with 1 thread, and read as "1".
    const std::string thread_class = o.threads == 1 ? "1" : "2+";
    if (fs::exists(result_file)) {
      resume_result(o, vc, dir, fidelity, thread_class, coef, out);
      run.cases.push_back(out);
      continue;
    }
    // A recorded failure (no steady jump, no jump measured) at this fidelity is a finished case too: the DEM is
    // deterministic, so re-running reproduces it; --retry-failed runs it again (e.g. after changing its scene).
    if (const fs::path status_file = dir / "status.json"; !o.retry_failed && fs::exists(status_file)) {
      if (recorded_failure(o, vc, status_file, fidelity, thread_class, out)) {
        run.cases.push_back(out);
        continue;
      }
    }
    // Safe point: every case finished so far has its result.csv (or status.json); the rest are re-run on resume.
    if (const int sig = stop_signal_received())
      throw Interrupted(sig, fmt::format("validate: interrupted by {} before case '{}'; finished cases are kept in {}; "
                                         "run the same command again to resume", signal_name(sig), vc.name,
                                         (o.results_dir / "cases").string()));
    fs::create_directories(dir, ec);
    fs::remove_all(dir / "snapshots", ec);  // never measure stale snapshots of an interrupted run
    for (const char* stale : {"status.json", "simulate.json", "measure.json", "flux.csv"}) fs::remove(dir / stale, ec);
    dem::Scene scene = dem::load_scene(vc.scene, fidelity);
    scene.run.threads = o.threads;
    scene.output.snapshot_dir = dir / "snapshots";
    scene.output.flux_csv = dir / "flux.csv";
    if (scene.output.snapshots < 10) scene.output.snapshots = 10;  // the paper: at least 10 (sec. 2.2)
    say(o, fmt::format("{}: simulating ({} fidelity, {} thread(s))", vc.name, fidelity, o.threads));
    dem::RunOptions ro;
    ro.threads = o.threads;
    dem::StandingJumpResult sim;
    try {
      sim = dem::run_standing_jump(scene, ro);
    } catch (const Interrupted& e) {
      // The case directory has no result.csv: incomplete by definition, re-run from the start on resume.
      throw Interrupted(e.signal_number(), fmt::format("validate: case '{}' {}; finished cases are kept in {}; run "
                                                       "the same command again to resume", vc.name, e.what(),
                                                       (o.results_dir / "cases").string()));
    }
    write_file_atomically(dir / "simulate.json", sim.to_json());
    auto record_failure = [&](const std::string& why) {
      out.status = why;
      nlohmann::json st = {{"case", vc.name}, {"fidelity", fidelity}, {"thread_class", thread_class}, {"status", why}};
      write_file_atomically(dir / "status.json", st.dump(2) + "\n");
      say(o, fmt::format("{}: no result: {}", vc.name, why));
      run.cases.push_back(out);
    };
    if (!sim.steady()) {
      record_failure(fmt::format("no steady jump: {}", sim.verdict_message()));
      continue;
    }
    say(o, fmt::format("{}: steady after {:.1f} s simulated ({:.0f} s wall); measuring", vc.name, sim.end_time_s, sim.wall_s));
    measure::MeasureResult m;
    const auto snapshots = measure::read_snapshot_directory(dir / "snapshots");
    try {
      m = measure::measure_jump(snapshots, measure::MeasureOptions{});
    } catch (const NoJumpError& e) {
      record_failure(fmt::format("no jump measured: {}", e.what()));
      continue;
    }
    CaseResult& r = out.result;
    r = case_result(vc, m, sim, fidelity);
    add_budget(snapshots, m, r);
    write_file_atomically(dir / "measure.json", m.to_json(false));
    if (!(r.L_m > 0) || !(r.h_m > 0) || !(r.u_m_s > 0) || !(r.phi > 0)) {
      record_failure(fmt::format("measurement not usable: L = {} m, h = {} m, u = {} m/s, phi = {}", r.L_m, r.h_m, r.u_m_s, r.phi));
      continue;
    }
    write_results_csv(result_file, {r});
    out.has_result = true, out.status = "measured";
    out.prediction = predict_case(r, coef);
    say(o, fmt::format("{}: F = {:.3f}, L = {:.3f} m, L/h = {:.2f}", vc.name, r.froude(), r.L_m, r.length_over_h()));
    run.cases.push_back(out);
  }
  FactOptions fo;
  fo.gamma_2d = run.coefficients_2d.gamma, fo.gamma_3d = run.coefficients_3d.gamma;
  run.facts = check_paper_facts(run.table(), fo);
  write_validation_outputs(run, o.results_dir);
  return run;
}

}  // namespace granjump
