#include "granjump/dem/simulate.h"

#include <fmt/format.h>

#include <chrono>
#include <ctime>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "granjump/core/errors.h"
#include "granjump/platform/interrupt.h"

namespace granjump::dem {

void check_time_step(const Scene& s) {
  const double tc = binary_contact_time_s(s);
  const double limit = s.run.max_dt_over_contact_time * tc;
  if (s.run.dt_s > limit)
    throw InputError(fmt::format("{}: time step 'run.dt_s' = {:.4g} s is above {:.3g} x the binary contact time "
                                 "{:.4g} s (= {:.4g} s) of the smallest grains (fidelity '{}'); lower dt_s or "
                                 "soften the contacts", s.source.string(), s.run.dt_s,
                                 s.run.max_dt_over_contact_time, tc, limit, s.fidelity));
}

GrainState reservoir_grains(const Scene& s);  // standing_jump.cpp

GrainState initial_grains(const Scene& s) {
  if (s.kind == SceneKind::periodic_chute) return make_lattice_grains(s);
  if (s.inflow.enabled) {  // the chute starts empty
    GrainState none;
    none.dim = s.dim;
    return none;
  }
  return reservoir_grains(s);
}

namespace {

using clock_type = std::chrono::steady_clock;

// Run `steps` steps in chunks, reporting progress about twice a second.
void run_with_progress(Engine& engine, long steps, const RunOptions& opt, const std::string& phase, long done0,
                       long planned) {
  const auto t0 = clock_type::now();
  auto last = t0;
  long done = 0;
  const long chunk = 200;
  while (done < steps) {
    // A safe point (the periodic chute writes no file while it runs): stop after SIGINT/SIGTERM when the
    // command installed the stop handlers (platform/interrupt.h).
    if (const int sig = stop_signal_received())
      throw Interrupted(sig, fmt::format("interrupted by {} at step {} of {} ({} phase, t = {:.3f} s); a periodic "
                                         "chute writes nothing while it runs, so no result was kept",
                                         signal_name(sig), done0 + done, planned, phase, engine.time_s()));
    const long n = std::min(chunk, steps - done);
    engine.step(n);
    done += n;
    if (opt.progress) {
      const auto now = clock_type::now();
      if (std::chrono::duration<double>(now - last).count() > 0.5 || done == steps) {
        last = now;
        const double el = std::chrono::duration<double>(now - t0).count();
        Progress p;
        p.time_s = engine.time_s();
        p.steps_done = done0 + done;
        p.steps_planned = planned;
        p.steps_per_second = el > 0 ? done / el : 0;
        p.eta_s = p.steps_per_second > 0 ? (planned - p.steps_done) / p.steps_per_second : -1;
        p.phase = phase;
        opt.progress(p);
      }
    }
  }
}

}  // namespace

ChuteRunResult run_periodic_chute(const Scene& scene, const RunOptions& opt) {
  if (scene.kind != SceneKind::periodic_chute)
    throw InputError(fmt::format("{}: scene.kind is '{}', not 'periodic_chute'", scene.source.string(),
                                 to_string(scene.kind)));
  Scene s = scene;
  if (opt.steps) s.run.steps = *opt.steps;
  if (opt.threads) s.run.threads = *opt.threads;
  if (s.run.threads < 1 || s.run.threads > 256)
    throw InputError(fmt::format("--threads {}: out of range, expected 1 <= threads <= 256", s.run.threads));
  check_time_step(s);
  EngineConfig cfg = EngineConfig::from_scene(s);
  cfg.z_lost_m = 1.0e3;
  Engine engine(cfg, initial_grains(s));
  ChuteRunResult r;
  r.scene_file = s.source.string();
  r.fidelity = s.fidelity;
  r.dim = s.dim;
  r.grains = engine.grains().size();
  r.settle_steps = s.run.settle_steps;
  r.timed_steps = s.run.steps;
  r.threads = s.run.threads;
  r.dt_s = s.run.dt_s;
  r.contact_time_s = binary_contact_time_s(s);
  if (opt.check) {
    engine.enable_budget(true);
    engine.step(0);
    r.budget_start = engine.budget();
  }
  const long planned = s.run.settle_steps + s.run.steps;
  run_with_progress(engine, s.run.settle_steps, opt, "settling", 0, planned);
  engine.reset_stats();
  const long rebuilds0 = engine.stats().rebuilds;
  const auto t0 = clock_type::now();
  const std::clock_t c0 = std::clock();
  run_with_progress(engine, s.run.steps, opt, "timed", s.run.settle_steps, planned);
  r.wall_s = std::chrono::duration<double>(clock_type::now() - t0).count();
  r.cpu_s = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  r.particle_steps_per_second = r.wall_s > 0 ? static_cast<double>(r.grains) * r.timed_steps / r.wall_s : 0;
  r.rebuilds = engine.stats().rebuilds - rebuilds0;
  r.time_s = engine.time_s();
  const GrainState& g = engine.grains();
  r.mean_velocity_m_s = mean_velocity_x(g);
  double vz = 0;
  for (double v : g.vz) vz += v;
  r.mean_velocity_z_m_s = g.size() ? vz / static_cast<double>(g.size()) : 0;
  r.kinetic_energy_j = kinetic_energy(g, s.grains.rho_p);
  r.max_overlap_over_d = engine.stats().max_overlap_over_d;
  r.contacts = engine.stats().contacts;
  if (opt.check) r.budget_end = engine.budget();
  return r;
}

namespace {
nlohmann::json budget_json(const Budget& b) {
  return {{"kinetic_j", b.kinetic_j},     {"rotational_j", b.rotational_j}, {"potential_j", b.potential_j},
          {"elastic_j", b.elastic_j},     {"dissipated_j", b.dissipated_j}, {"total_j", b.total_j()},
          {"momentum_x_kg_m_s", b.momentum_x}, {"momentum_z_kg_m_s", b.momentum_z}};
}
}  // namespace

std::string ChuteRunResult::to_json() const {
  nlohmann::json j;
  j["scene"] = {{"file", scene_file}, {"kind", "periodic_chute"}, {"dim", granjump::to_string(dim)},
                {"fidelity", fidelity}};
  j["grains"] = grains;
  j["performance"] = {{"particle_steps_per_second", particle_steps_per_second},
                      {"threads", threads},
                      {"wall_s", wall_s},
                      {"cpu_s", cpu_s},
                      {"timed_steps", timed_steps},
                      {"settle_steps", settle_steps},
                      {"neighbour_rebuilds", rebuilds}};
  j["flow"] = {{"time_s", time_s},
               {"mean_velocity_m_s", mean_velocity_m_s},
               {"mean_velocity_z_m_s", mean_velocity_z_m_s},
               {"kinetic_energy_j", kinetic_energy_j},
               {"max_overlap_over_d", max_overlap_over_d},
               {"contacts", contacts}};
  j["numerics"] = {{"dt_s", dt_s}, {"binary_contact_time_s", contact_time_s},
                   {"dt_over_contact_time", dt_s / contact_time_s}};
  if (budget_start && budget_end) {
    const double e0 = budget_start->total_j(), e1 = budget_end->total_j();
    j["check"] = {{"start", budget_json(*budget_start)},
                  {"end", budget_json(*budget_end)},
                  {"energy_drift_relative", (e1 - e0) / std::max(std::fabs(e0), 1e-300)}};
  }
  return j.dump(2) + "\n";
}

std::string ChuteRunResult::report() const {
  std::string o;
  o += fmt::format("scene {} (periodic_chute, {}, fidelity {})\n", scene_file, granjump::to_string(dim), fidelity);
  o += fmt::format("grains {}, {} settling + {} timed steps of {:.3g} s (contact time {:.3g} s), {} thread(s)\n",
                   grains, settle_steps, timed_steps, dt_s, contact_time_s, threads);
  o += fmt::format("throughput {:.4g} particle-steps/s (timed steps, wall {:.3f} s, CPU {:.3f} s, {} neighbour "
                   "rebuilds)\n",
                   particle_steps_per_second, wall_s, cpu_s, rebuilds);
  o += fmt::format("at t = {:.4f} s: mean velocity along the slope {:.5g} m/s, normal {:.3g} m/s, kinetic energy "
                   "{:.5g} J, max overlap {:.3g} d, {} contacts\n",
                   time_s, mean_velocity_m_s, mean_velocity_z_m_s, kinetic_energy_j, max_overlap_over_d, contacts);
  if (budget_start && budget_end) {
    const double e0 = budget_start->total_j(), e1 = budget_end->total_j();
    o += fmt::format("energy budget: start {:.6g} J, end {:.6g} J (kinetic {:.5g} J + rotational {:.5g} J + "
                     "potential {:.5g} J + elastic {:.4g} J + dissipated {:.5g} J), drift {:.3g} of start\n",
                     e0, e1, budget_end->kinetic_j, budget_end->rotational_j, budget_end->potential_j,
                     budget_end->elastic_j, budget_end->dissipated_j, (e1 - e0) / std::max(std::fabs(e0), 1e-300));
  }
  return o;
}

}  // namespace granjump::dem
