// `granjump validate --design`: see granjump/validation/design_check.h.
#include "granjump/validation/design_check.h"

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_statistics_double.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iterator>
#include <optional>
#include <nlohmann/json.hpp>

#include "granjump/core/coefficients.h"
#include "granjump/core/errors.h"
#include "granjump/dem/grains.h"
#include "granjump/dem/scene.h"
#include "granjump/dem/standing_jump.h"
#include "granjump/measure/measure.h"
#include "granjump/measure/snapshots.h"
#include "granjump/platform/atomic_file.h"

namespace granjump {

namespace fs = std::filesystem;

namespace {

constexpr double paper_d_m = 0.04;  // the paper's grains (sec. 2.1): the scene's stiffness and time step are scaled from it

// size's answer for the case in dimension `dim` (its coefficient set for that dimension), optionally at another
// incoming state (h [m], u [m/s], phi)
DesignResult size_in(DesignCase c, Dimension dim, std::optional<std::array<double, 3>> state = std::nullopt) {
  c.dim = granjump::to_string(dim);
  c.origin["dim"] = "validate --design";
  if (state) {
    c.h = (*state)[0], c.u = (*state)[1], c.phi = (*state)[2];
    for (const char* k : {"h", "u", "phi"}) c.origin[k] = "the achieved state";
  }
  const DesignInput in = resolve_design_input(c);
  return size_dam(in, load_coefficients(in.coefficients, in.dim));
}

struct SceneGeometry {
  double x_kinematic = 0, x_target = 0, x_out = 0;  // [m]
};

// The similarity scene: the paper's grains and contacts (sec. 2.1) at diameter d, the stiffness and the time step
// scaled so that E/(rho g d) and dt sqrt(g/d) are the paper's, the controller's time scales by sqrt(d/0.04 m).
dem::Scene similarity_scene(const DesignCheckResult& R, const DesignInput& in, const SceneGeometry& geo, double h_in,
                            double u_in, int seed, int threads, const std::string& fidelity, const fs::path& dir,
                            bool prefill) {
  const double d = R.d_sim_m, lam = d / paper_d_m, tscale = std::sqrt(lam);
  dem::Scene s;
  s.source = R.case_file + " (similarity scene)";
  s.kind = dem::SceneKind::standing_jump;
  s.dim = R.sim_dim;
  s.slope_deg = R.zeta_deg;
  s.chute_length_m = geo.x_out;
  s.width_m = 10.0 * d;
  s.grains.d_m = d;
  s.grains.rho_p = in.chain.rho_p_kg_m3;
  s.grains.mu = R.mu;
  // the paper's stiffness, unless a grain hitting the closed outlet at 1.2 x the inlet or target speed would
  // overlap more than 0.3 d (the run stops at 0.5 d): then stiffer (u sqrt(m / k) = 0.3 d, k = E d / 2), and dt
  // shorter as 1/sqrt(E)
  const double E_paper = (R.sim_dim == Dimension::three_d ? 1.0e7 : 1.0e6) * lam;
  const double u_hit = 1.2 * std::max(u_in, R.target_F * std::sqrt(gravity_m_s2 * std::cos(R.zeta_deg * pi / 180.0) *
                                                                      R.target_h_over_d * d * R.phi));
  const double m = in.chain.rho_p_kg_m3 * pi / 6.0 * d * d * d;
  const double E_hit = 2.0 / d * m * u_hit * u_hit / (0.09 * d * d);
  s.grains.E_pa = std::max(E_paper, E_hit);
  s.mu_b = R.mu_b;
  s.mu_w = 0.0;
  s.init.spacing_m = 1.175 * d, s.init.lowest_row_z_m = 0.75 * d, s.init.jitter_m = 0.0075 * d;
  s.init.velocity_sd_m_s = 0.05 * tscale;
  s.init.seed = static_cast<std::uint64_t>(seed);
  s.run.dt_s = (R.sim_dim == Dimension::three_d ? 3e-5 : 3e-4) * tscale * std::sqrt(E_paper / s.grains.E_pa);
  s.run.threads = threads;
  s.run.max_overlap_over_d = 0.5;
  s.inflow.enabled = true;
  s.inflow.thickness_m = h_in, s.inflow.speed_m_s = u_in, s.inflow.packing = R.phi;
  s.outlet.open_at_fraction = (geo.x_target - geo.x_kinematic) / (geo.x_out - geo.x_kinematic);
  s.outlet.max_opening_m = std::max(0.8 * lam, 3.0 * R.predicted_h2_m / R.scale);
  s.outlet.gain_position_per_s = 2.0 / tscale, s.outlet.gain_velocity = prefill ? 8.0 : 4.0;
  if (prefill) s.inflow.deposit_height_m = 2.0 * R.predicted_h2_m / R.scale;
  // the gate's first opening: the steady opening of the committed 2-D reservoir cases over the critical depth
  // h F^(2/3), 0.9405 - 0.2285 ln F (rms 0.058, 42 cases, F 1.39-7.58; data/validation/results/calibration/
  // gate_feedforward.py), within the range they span; its speed limit grows with the flow's thickness beyond 10 d
  const double r_open = std::clamp(0.9405 - 0.2285 * std::log(R.target_F), 0.363, 0.959);
  s.inflow.gate_feed_forward = r_open;
  s.outlet.controller_interval_s = 0.09 * tscale;
  s.outlet.max_gate_speed_m_s = 0.2 * tscale * std::max(1.0, R.target_h_over_d / 10.0);
  s.outlet.jump_smoothing_s = 0.3 * tscale;
  const double length_factor = std::max(1.0, geo.x_out / (150.0 * d));  // the reservoir cases' chute: 150 d
  // the strict test in the flow's own scale beyond the committed cases' toe h/d (median 9.2, up to 12.7): a
  // flow of h > 10 d wanders by a fixed fraction of h, not of d, over a time ~ sqrt(h / g) (Froude similarity)
  // and never tighter than L/7, the limit the case set gives its long near-critical jumps (8 d, about L/7)
  const double flow_scale = std::max(1.0, R.target_h_over_d / 10.0), flow_time = std::sqrt(flow_scale);
  s.steady.drift_max_over_d = std::max(s.steady.drift_max_over_d * flow_scale, R.predicted_L_m / R.scale / 7.0 / d);
  s.steady.drift_window_s *= tscale * flow_time, s.steady.long_window_s *= tscale * flow_time;
  s.steady.max_time_s = 40.0 * tscale * flow_time * length_factor;
  s.steady.bore_timeout_s = 20.0 * tscale * flow_time * length_factor;
  s.output.snapshot_dir = dir / "snapshots";
  s.output.snapshots = 10;
  s.output.snapshot_interval_s = 0.3 * tscale;
  s.output.flux_csv = dir / "flux.csv";
  dem::apply_fidelity(s, fidelity);
  return s;
}

// The scene as run-K/scene.toml: `granjump simulate --scene run-K/scene.toml` from inside run-K/ re-runs it.
std::string scene_file_text(dem::Scene scene) {
  scene.output.snapshot_dir = "snapshots", scene.output.flux_csv = "flux.csv";
  return dem::scene_toml(scene);
}

nlohmann::json run_json(const DesignRun& r) {
  return {{"run", r.index}, {"seed", r.seed}, {"tuning", r.tuning}, {"inlet_h_m", r.inlet_h_m},
          {"inlet_u_m_s", r.inlet_u_m_s}, {"inlet_phi", r.inlet_phi}, {"verdict", r.verdict}, {"measured", r.measured},
          {"F", r.F}, {"h_m", r.h_m}, {"u_m_s", r.u_m_s}, {"phi", r.phi}, {"L_m", r.L_m}, {"h2_m", r.h2_m},
          {"E_pa", r.E_pa}, {"dt_s", r.dt_s}, {"cpu_s", r.cpu_s}, {"wall_s", r.wall_s}, {"grains_max", r.grains_max},
          {"steps", r.steps}, {"simulated_s", r.simulated_s}};
}

// A scene file's text without its leading comment lines (scene_toml's header names the case file as invoked).
std::string scene_body(const std::string& text) {
  std::size_t at = 0;
  while (at < text.size() && text[at] == '#') {
    const std::size_t eol = text.find('\n', at);
    at = eol == std::string::npos ? text.size() : eol + 1;
  }
  return text.substr(at);
}

// A run of an earlier invocation: its scene.toml is this scene (byte for byte, the header comment aside) and its
// run.json (written last) exists.
std::optional<DesignRun> finished_run(const fs::path& dir, const std::string& scene_text) {
  std::ifstream sf(dir / "scene.toml", std::ios::binary), rf(dir / "run.json");
  if (!sf || !rf) return std::nullopt;
  const std::string old((std::istreambuf_iterator<char>(sf)), std::istreambuf_iterator<char>());
  if (scene_body(old) != scene_body(scene_text)) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(rf);
    DesignRun r;
    r.index = j.at("run"), r.seed = j.at("seed"), r.tuning = j.at("tuning");
    r.inlet_h_m = j.at("inlet_h_m"), r.inlet_u_m_s = j.at("inlet_u_m_s"), r.inlet_phi = j.at("inlet_phi");
    r.verdict = j.at("verdict"), r.measured = j.at("measured");
    r.F = j.at("F"), r.h_m = j.at("h_m"), r.u_m_s = j.at("u_m_s"), r.phi = j.at("phi");
    r.L_m = j.at("L_m"), r.h2_m = j.at("h2_m"), r.E_pa = j.at("E_pa"), r.dt_s = j.at("dt_s");
    r.cpu_s = j.at("cpu_s"), r.wall_s = j.at("wall_s"), r.grains_max = j.at("grains_max"), r.steps = j.at("steps");
    r.simulated_s = j.at("simulated_s");
    return r;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;  // (a damaged record: the run is simulated again)
  }
}

nlohmann::json interval_json(const MeanInterval& m) { return {{"mean", m.mean}, {"lo", m.lo}, {"hi", m.hi}, {"n", m.n}}; }

}  // namespace

MeanInterval mean_interval(const std::vector<double>& v) {
  MeanInterval m;
  m.n = static_cast<int>(v.size());
  if (v.empty()) return m;
  m.mean = m.lo = m.hi = gsl_stats_mean(v.data(), 1, v.size());
  if (m.n > 1) {
    const double half = gsl_cdf_tdist_Pinv(0.975, m.n - 1.0) * gsl_stats_sd_m(v.data(), 1, v.size(), m.mean) /
                        std::sqrt(static_cast<double>(m.n));
    m.lo = m.mean - half, m.hi = m.mean + half;
  }
  return m;
}

DesignCheckResult check_design(const DesignCase& design, const std::string& case_file, const DesignCheckOptions& o) {
  auto say = [&](const std::string& line) {
    if (o.log) o.log(line);
  };
  if (o.seeds < 1 || o.seeds > 64)
    throw InputError(fmt::format("--seeds {}: out of range, expected 1 <= seeds <= 64", o.seeds));
  if (o.tuning_runs < 1 || o.tuning_runs > 10)
    throw InputError(fmt::format("--tuning-runs {}: out of range, expected 1 <= runs <= 10", o.tuning_runs));
  const DesignInput case_in = resolve_design_input(design);
  if (!case_in.mu_b)
    throw InputError(fmt::format("{}: validate --design needs mu_b (the basal friction of the similarity scene's "
                                 "chute); the case does not give it", case_file));
  DesignCheckResult R;
  R.case_file = case_file;
  R.case_dim = case_in.dim, R.sim_dim = o.dim;
  R.state_tolerance = o.state_tolerance;
  R.d_case_m = case_in.chain.d_m;
  R.d_sim_m = o.d_m.value_or(R.d_case_m);
  if (!(R.d_sim_m > 0) || R.d_sim_m > 1.0)
    throw InputError(fmt::format("--d {} m: out of range, expected 0 < d <= 1 m", R.d_sim_m));
  R.scale = R.d_case_m / R.d_sim_m;
  R.phi = case_in.chain.phi, R.zeta_deg = case_in.slope_deg, R.mu_b = *case_in.mu_b;
  R.mu = case_in.mu.value_or(0.54);
  const DesignResult own = size_dam(case_in, load_coefficients(case_in.coefficients, case_in.dim));
  const DesignResult sim = size_in(design, o.dim);
  if (!sim.has_jump())
    throw InputError(fmt::format("{}: no standing jump to re-simulate ({}): the similarity scene holds a jump",
                                 case_file, sim.jump_absent_reason));
  R.target_F = sim.out.froude, R.target_h_over_d = case_in.chain.h_m / case_in.chain.d_m;
  R.case_predicted_L_m = own.has_jump() ? own.out.length_m : 0;
  R.case_predicted_h2_m = own.has_jump() ? own.out.downstream_height_m : 0;
  R.predicted_L_m = sim.out.length_m, R.predicted_h2_m = sim.out.downstream_height_m;
  const double z95 = 1.959963984540054;
  R.predicted_L_lo_m = R.predicted_L_m * std::exp(-z95 * sim.coefficients.gamma_log_sd);
  R.predicted_L_hi_m = R.predicted_L_m * std::exp(z95 * sim.coefficients.gamma_log_sd);
  R.coefficients = sim.coefficients.name + " (" + granjump::to_string(sim.coefficients.dim) + ", " +
                   sim.coefficients.source_file + ")";
  R.closure = sim.closure;
  R.closure_h2_p90 = sim.coefficients.closure_record ? sim.coefficients.closure_record->h2_p90_abs : 0.0;

  // the target at the simulated scale (Froude similarity: lengths x 1/scale, speeds x 1/sqrt(scale))
  const double g_cos = gravity_m_s2 * std::cos(R.zeta_deg * pi / 180.0);
  const double d = R.d_sim_m, h_t = R.target_h_over_d * d;
  const double u_t = R.target_F * std::sqrt(g_cos * h_t * R.phi);  // (2.2)
  const double L_p = R.predicted_L_m / R.scale, h2_p = R.predicted_h2_m / R.scale;
  SceneGeometry geo;
  geo.x_kinematic = 4.0 * d;
  // the controller holds the half-speed point, near the jump's end: a development length of 20 d (1.5 h for a
  // flow thicker than 13 d) and L upstream of it (5 h let an accelerating flow drift from the inlet state: at
  // F 1.6 the toe reached F 2.3, with 20 d 1.8), 1.5 L or 4 h2 (at least 30 d) of deposit downstream
  geo.x_target = geo.x_kinematic + std::max(20.0 * d, 1.5 * h_t) + L_p;
  geo.x_out = geo.x_target + std::max({1.5 * L_p, 4.0 * h2_p, 30.0 * d});
  R.chute_length_m = geo.x_out, R.jump_target_x_m = geo.x_target;
  say(fmt::format("target at the toe: F = {:.3f}, h/d = {:.2f} (h = {:.4g} m, u = {:.4g} m/s at d = {:.4g} m); "
                  "chute {:.3f} m, jump held at {:.3f} m", R.target_F, R.target_h_over_d, h_t, u_t, d, geo.x_out,
                  geo.x_target));

  fs::create_directories(o.work_dir);
  double h_in = h_t, u_in = u_t;
  // the plan: the first run's scene and the grains it will hold at the steady state
  const dem::Scene first =
      similarity_scene(R, case_in, geo, h_in, u_in, 1, o.threads, o.fidelity, o.work_dir / "run-1", o.prefill);
  {
    auto& P = R.plan;
    P.E_pa = first.grains.E_pa, P.dt_s = first.run.dt_s;
    P.drift_max_m = first.steady.drift_max_over_d * d, P.window_s = first.steady.drift_window_s;
    P.max_time_s = first.steady.max_time_s, P.max_steps = first.steady.max_time_s / first.run.dt_s;
    const bool three = R.sim_dim == Dimension::three_d;
    const double held = h_t * (geo.x_target - geo.x_kinematic) + h2_p * (geo.x_out - geo.x_target);
    P.grains_lower_bound = R.phi * held * (three ? first.width_m : 1.0) / dem::mean_grain_measure(first);
  }
  say(fmt::format("plan: at least {:.0f} grains, E = {:.4g} Pa, dt = {:.4g} s, strict steady test: drift < {:.3g} m over "
                  "{:.3g} s, at most {:.3g} s ({:.3g} steps) after the outlet opens", R.plan.grains_lower_bound,
                  R.plan.E_pa, R.plan.dt_s, R.plan.drift_max_m, R.plan.window_s, R.plan.max_time_s, R.plan.max_steps));
  if (o.plan_only) {
    R.plan_only = true;
    fs::create_directories(o.work_dir / "run-1");
    write_file_atomically(o.work_dir / "run-1" / "scene.toml", scene_file_text(first));
    R.verdict = "plan only: nothing simulated (the first run's scene is run-1/scene.toml)";
    return R;
  }
  auto run_once = [&](int seed, bool tuning) {
    DesignRun run;
    run.index = static_cast<int>(R.runs.size()) + 1, run.seed = seed, run.tuning = tuning;
    run.inlet_h_m = h_in, run.inlet_u_m_s = u_in, run.inlet_phi = R.phi;
    const fs::path dir = o.work_dir / fmt::format("run-{}", run.index);
    const dem::Scene scene = similarity_scene(R, case_in, geo, h_in, u_in, seed, o.threads, o.fidelity, dir, o.prefill);
    run.E_pa = scene.grains.E_pa, run.dt_s = scene.run.dt_s;
    const std::string scene_text = scene_file_text(scene);
    if (auto done = finished_run(dir, scene_text)) {  // resumed: the same scene ran to its end before
      done->index = run.index, done->tuning = tuning;
      R.cpu_s += done->cpu_s;
      say(fmt::format("run {} (seed {}): resumed from {} (the same scene, finished before)", run.index, seed,
                      (dir / "run.json").string()));
      R.runs.push_back(*done);
      return *done;
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::create_directories(dir);
    write_file_atomically(dir / "scene.toml", scene_text);
    dem::RunOptions ro;
    ro.threads = o.threads;
    ro.cache_dir = o.cache_dir;
    ro.progress = o.progress;
    say(fmt::format("run {} (seed {}{}): inlet h = {:.4g} m, u = {:.4g} m/s; E = {:.4g} Pa, dt = {:.4g} s", run.index,
                    seed, tuning ? ", inlet tuning" : "", h_in, u_in, run.E_pa, run.dt_s));
    const std::clock_t c0 = std::clock();
    const dem::StandingJumpResult sj = dem::run_standing_jump(scene, ro);
    if (o.progress) {  // (the run is over: a negative time ends the line)
      dem::Progress end;
      end.time_s = -1.0;
      o.progress(end);
    }
    run.cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    run.wall_s = sj.wall_s, run.grains_max = sj.grains_max, run.steps = sj.steps, run.simulated_s = sj.end_time_s;
    write_file_atomically(dir / "simulate.json", sj.to_json());
    run.verdict = dem::to_string(sj.verdict);
    if (sj.steady()) {
      try {
        const measure::MeasureResult m =
            measure::measure_jump(measure::read_snapshot_directory(dir / "snapshots"), measure::MeasureOptions{});
        write_file_atomically(dir / "measure.json", m.to_json(false));
        run.h_m = m.incoming.h_m, run.u_m_s = m.incoming.u_m_s, run.phi = m.incoming.phi, run.F = m.froude;
        run.L_m = m.length_m, run.h2_m = m.downstream.h_m;
        run.measured = run.L_m > 0 && run.h_m > 0 && run.u_m_s > 0 && run.phi > 0 && std::isfinite(run.F);
        if (!run.measured) run.verdict = "steady, but the measured jump is not usable";
      } catch (const NoJumpError& e) {
        run.verdict = fmt::format("steady, no jump measured: {}", e.what());
      }
    } else {
      run.verdict += ": " + sj.verdict_detail;
    }
    R.cpu_s += run.cpu_s;
    write_file_atomically(dir / "run.json", run_json(run).dump(2) + "\n");  // last: marks the run finished
    say(run.measured ? fmt::format("run {}: F = {:.3f}, h/d = {:.2f}, L = {:.4g} m, h2 = {:.4g} m ({:.0f} s CPU)",
                                   run.index, run.F, run.h_m / d, run.L_m, run.h2_m, run.cpu_s)
                     : fmt::format("run {}: {} ({:.0f} s CPU)", run.index, run.verdict, run.cpu_s));
    R.runs.push_back(run);
    return run;
  };
  auto within = [&](const DesignRun& r) {
    return r.measured && std::fabs(r.F / R.target_F - 1) <= o.state_tolerance &&
           std::fabs(r.h_m / h_t - 1) <= o.state_tolerance;
  };
  // inlet tuning on seed 1. The entered flux phi h u reaches the toe, so the flux is corrected by the measured
  // ratio of target to toe flux; the speed first by the shortfall of u^2 at the toe, halved (the flow gains about
  // the same u^2 over the development length whatever it enters with, and at a fixed flux F grows as u^1.5, so
  // the full step overshoots), then by the secant of F against the inlet speed through the last two runs
  DesignRun last;
  double u_prev = 0, F_prev = 0;
  for (int k = 0; k < o.tuning_runs; ++k) {
    last = run_once(1, true);
    if (!last.measured || within(last) || k + 1 == o.tuning_runs) break;
    double u_new = 0;
    if (k > 0 && std::fabs(last.F - F_prev) > 1e-3 * R.target_F)
      u_new = u_in + (R.target_F - last.F) * (u_in - u_prev) / (last.F - F_prev);
    else
      u_new = std::sqrt(std::max(u_in * u_in + 0.5 * (u_t * u_t - last.u_m_s * last.u_m_s), 0.09 * u_t * u_t));
    u_new = std::clamp(u_new, 0.7 * u_in, 1.3 * u_in);
    const double q_ratio = (R.phi * h_t * u_t) / (last.phi * last.h_m * last.u_m_s);
    u_prev = u_in, F_prev = last.F;
    h_in = std::clamp(h_in * u_in / u_new * q_ratio, 0.5 * h_t, 2.0 * h_t);
    u_in = u_new;
  }
  std::vector<DesignRun> seeds;
  if (last.measured) seeds.push_back(last);
  for (int seed = 2; seed <= o.seeds && last.measured; ++seed) seeds.push_back(run_once(seed, false));
  std::vector<double> F, hd, L, h2;
  for (const auto& r : seeds)
    if (r.measured) F.push_back(r.F), hd.push_back(r.h_m / d), L.push_back(r.L_m * R.scale), h2.push_back(r.h2_m * R.scale);
  R.achieved_F = mean_interval(F), R.achieved_h_over_d = mean_interval(hd);
  R.measured_L_m = mean_interval(L), R.measured_h2_m = mean_interval(h2);
  if (R.measured_L_m.n == 0) {
    R.verdict = fmt::format("no measured standing jump: {}", R.runs.empty() ? "no run" : R.runs.back().verdict);
    return R;
  }
  R.state_within_tolerance = std::fabs(R.achieved_F.mean / R.target_F - 1) <= o.state_tolerance &&
                             std::fabs(R.achieved_h_over_d.mean / R.target_h_over_d - 1) <= o.state_tolerance;
  // size at the achieved state (mean of the seeds' h, u, phi, at the case's scale)
  double hm = 0, um = 0, pm = 0;
  for (const auto& r : seeds)
    if (r.measured) hm += r.h_m, um += r.u_m_s, pm += r.phi;
  const double n = static_cast<double>(R.measured_L_m.n);
  const DesignResult at = size_in(design, o.dim, std::array<double, 3>{hm / n * R.scale, um / n * std::sqrt(R.scale), pm / n});
  R.predicted_at_achieved_L_m = at.has_jump() ? at.out.length_m : 0;
  R.predicted_at_achieved_h2_m = at.has_jump() ? at.out.downstream_height_m : 0;
  const double eL = R.measured_L_m.mean / R.predicted_L_m - 1, eh = R.measured_h2_m.mean / R.predicted_h2_m - 1;
  const bool L_in = R.measured_L_m.mean >= R.predicted_L_lo_m && R.measured_L_m.mean <= R.predicted_L_hi_m;
  const bool h2_in = R.closure_h2_p90 > 0 && std::fabs(eh) <= R.closure_h2_p90;
  const std::string state = fmt::format("incoming state F {:.3f} ({:+.1f} % of the target), h/d {:.2f} ({:+.1f} %)",
                                        R.achieved_F.mean, 100 * (R.achieved_F.mean / R.target_F - 1),
                                        R.achieved_h_over_d.mean, 100 * (R.achieved_h_over_d.mean / R.target_h_over_d - 1));
  const std::string lh = fmt::format(
      "L {:+.1f} % of size's ({} the law's 95 % interval), h2 {:+.1f} % ({} the closure's measured p90 {:.1f} %)",
      100 * eL, L_in ? "inside" : "outside", 100 * eh, h2_in ? "within" : "beyond", 100 * R.closure_h2_p90);
  if (!R.state_within_tolerance)
    R.verdict = fmt::format("MISSED the target state by more than {:.0f} %: {}; {}", 100 * o.state_tolerance, state, lh);
  else if (L_in && h2_in)
    R.verdict = fmt::format("AGREES: {}; {}", lh, state);
  else
    R.verdict = fmt::format("DISAGREES: {}; {}", lh, state);
  return R;
}

std::string DesignCheckResult::to_json() const {
  nlohmann::json j;
  j["case_file"] = case_file;
  j["dim"] = {{"case", granjump::to_string(case_dim)}, {"simulated", granjump::to_string(sim_dim)}};
  j["scale"] = {{"d_case_m", d_case_m}, {"d_simulated_m", d_sim_m}, {"length_factor", scale}};
  j["target"] = {{"F", target_F}, {"h_over_d", target_h_over_d}, {"phi", phi}, {"zeta_deg", zeta_deg},
                 {"mu_b", mu_b}, {"mu", mu}, {"tolerance", state_tolerance}};
  j["scene"] = {{"chute_length_m", chute_length_m}, {"jump_target_x_m", jump_target_x_m}};
  j["plan"] = {{"E_pa", plan.E_pa}, {"dt_s", plan.dt_s}, {"strict_drift_max_m", plan.drift_max_m},
               {"strict_window_s", plan.window_s}, {"max_time_s", plan.max_time_s},
               {"grains_lower_bound", plan.grains_lower_bound}, {"max_steps", plan.max_steps}, {"plan_only", plan_only}};
  if (plan_only) {
    j["verdict"] = verdict;
    return j.dump(2) + "\n";
  }
  j["achieved"] = {{"F", achieved_F.mean}, {"h_over_d", achieved_h_over_d.mean}, {"F_interval", interval_json(achieved_F)},
                   {"h_over_d_interval", interval_json(achieved_h_over_d)}, {"within_tolerance", state_within_tolerance}};
  j["measured"] = {{"L_m", measured_L_m.mean}, {"h2_m", measured_h2_m.mean}, {"L_interval", interval_json(measured_L_m)},
                   {"h2_interval", interval_json(measured_h2_m)}};
  j["predicted"] = {{"L_m", predicted_L_m}, {"L_lo_m", predicted_L_lo_m}, {"L_hi_m", predicted_L_hi_m},
                    {"h2_m", predicted_h2_m}, {"coefficients", coefficients}, {"closure", closure},
                    {"closure_h2_p90", closure_h2_p90},
                    {"at_achieved_state", {{"L_m", predicted_at_achieved_L_m}, {"h2_m", predicted_at_achieved_h2_m}}},
                    {"case_dim", {{"L_m", case_predicted_L_m}, {"h2_m", case_predicted_h2_m}}}};
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& r : this->runs) runs.push_back(run_json(r));
  j["runs"] = runs;
  j["verdict"] = verdict;
  j["seeds"] = seeds();
  j["cpu_s"] = cpu_s;
  return j.dump(2) + "\n";
}

std::string DesignCheckResult::report() const {
  std::string o;
  o += fmt::format("granjump validate --design: {} ({} case re-simulated in {}, d = {:.4g} m{})\n\n", case_file,
                   granjump::to_string(case_dim), granjump::to_string(sim_dim), d_sim_m,
                   scale != 1 ? fmt::format(", lengths x {:.4g} to the case's d = {:.4g} m", scale, d_case_m) : "");
  o += fmt::format("Target at the jump toe: F = {:.4f}, h/d = {:.3f}, phi = {:.3f}, zeta = {:.4g} deg, mu_b = {:.4g}, "
                   "mu = {:.4g}\n", target_F, target_h_over_d, phi, zeta_deg, mu_b, mu);
  o += fmt::format("Similarity scene: inflow boundary, chute {:.3f} m, jump held at x = {:.3f} m (simulated scale)\n",
                   chute_length_m, jump_target_x_m);
  o += fmt::format("  at least {:.0f} grains (the deposit behind the jump holds more); E = {:.4g} Pa, dt = {:.4g} s; strict steady test: drift < {:.3g} m over "
                   "{:.3g} s; at most {:.3g} s ({:.3g} steps) after the outlet opens\n\n", plan.grains_lower_bound,
                   plan.E_pa, plan.dt_s, plan.drift_max_m, plan.window_s, plan.max_time_s, plan.max_steps);
  if (plan_only) {
    o += fmt::format("Predicted by size ({}, case scale): L = {:.4g} m [{:.4g}, {:.4g}] (95 %), h2 = {:.4g} m\n",
                     granjump::to_string(sim_dim), predicted_L_m, predicted_L_lo_m, predicted_L_hi_m, predicted_h2_m);
    return o + fmt::format("\n{}\n", verdict);
  }
  o += "Runs (simulated scale)\n";
  o += "  run seed  inlet h [m]  inlet u [m/s]       F     h/d    L [m]   h2 [m]  CPU [s]  result\n";
  for (const auto& r : runs)
    o += fmt::format("  {:>3} {:>4}  {:>11.4g}  {:>13.4g}  {:>6}  {:>6}  {:>7}  {:>7}  {:>7.1f}  {}\n", r.index, r.seed,
                     r.inlet_h_m, r.inlet_u_m_s, r.measured ? fmt::format("{:.3f}", r.F) : "-",
                     r.measured ? fmt::format("{:.2f}", r.h_m / d_sim_m) : "-",
                     r.measured ? fmt::format("{:.4g}", r.L_m) : "-", r.measured ? fmt::format("{:.4g}", r.h2_m) : "-",
                     r.cpu_s, r.tuning ? "inlet tuning: " + r.verdict : r.verdict);
  o += "\n";
  if (measured_L_m.n > 0) {
    auto mi = [](const MeanInterval& m, const char* unit) {
      return m.n > 1 ? fmt::format("{:.4g} {} [{:.4g}, {:.4g}] (95 %, {} seeds)", m.mean, unit, m.lo, m.hi, m.n)
                     : fmt::format("{:.4g} {} (1 seed)", m.mean, unit);
    };
    o += fmt::format("Achieved at the toe: F = {}, h/d = {}\n", mi(achieved_F, "-"), mi(achieved_h_over_d, "-"));
    o += fmt::format("Measured (case scale): L = {}, h2 = {}\n", mi(measured_L_m, "m"), mi(measured_h2_m, "m"));
  }
  o += fmt::format("Predicted by size ({}, case scale): L = {:.4g} m [{:.4g}, {:.4g}] (95 %, the set's gamma "
                   "uncertainty), h2 = {:.4g} m\n", granjump::to_string(sim_dim), predicted_L_m, predicted_L_lo_m,
                   predicted_L_hi_m, predicted_h2_m);
  if (predicted_at_achieved_L_m > 0)
    o += fmt::format("  at the achieved state: L = {:.4g} m, h2 = {:.4g} m\n", predicted_at_achieved_L_m,
                     predicted_at_achieved_h2_m);
  if (case_predicted_L_m > 0 && case_dim != sim_dim)
    o += fmt::format("  the case's own prediction ({}): L = {:.4g} m, h2 = {:.4g} m\n", granjump::to_string(case_dim),
                     case_predicted_L_m, case_predicted_h2_m);
  o += fmt::format("  coefficients {}\n  {}\n", coefficients, closure);
  o += fmt::format("\nverdict: {}\nCPU {:.1f} s over {} run(s)\n", verdict, cpu_s, runs.size());
  return o;
}

}  // namespace granjump
