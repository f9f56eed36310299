// peers_compare --tsuji-input E: print the LAMMPS `damping tsuji` input for granjump's dashpot at restitution E.
// peers_compare --collision LAMMPS_OUTPUT E TOLERANCE: compare binary_collision.lmp's rebound ratios with the
// restitution of granjump's clamped law, dem::clamped_restitution(dem::damping_ratio(e = E, classic)).
// peers_compare --standing-jump SCENE DECK_DIR FLUX_CSV: check a standing-jump deck that LAMMPS ran (exported from
// SCENE with --gate-schedule FLUX_CSV --snapshots 3): same simulated time, grain count balance (start + inserted
// - removed), grains flowed out of the reservoir and were refilled and removed at the outlet (totals within 35 %
// + 5 grains of granjump's own run, FLUX_CSV), the snapshot dumps read by the measurement's LAMMPS reader at
// the deck's times, every grain inside the chute.
// peers_compare SCENE LAMMPS_OUTPUT TOLERANCE: run SCENE in granjump's engine for the deck's steps and compare
// the mean velocity along the slope and the flow depth with the GRANJUMP_PEER line of LAMMPS's output.
// Flow depth h = 2 x mean grain-centre height above the base (the depth of a uniform layer with the same
// centroid), averaged over every step of the last half of the timed run, the same way in both engines. Exit 0 when both agree within TOLERANCE.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "granjump/core/errors.h"
#include "granjump/dem/engine.h"
#include "granjump/dem/grains.h"
#include "granjump/dem/scene.h"
#include "granjump/dem/simulate.h"
#include "granjump/export/lammps_deck.h"
#include "granjump/measure/snapshots.h"

using namespace granjump;

namespace {

int collision(const char* file, double e, double tol) {
  std::ifstream f(file);
  if (!f) throw InputError(fmt::format("{}: cannot read", file));
  std::string line, found;
  while (std::getline(f, line))
    if (line.rfind("GRANJUMP_COLLISION ", 0) == 0) found = line;
  double pair = 0, wall = 0;
  if (found.empty() || std::sscanf(found.c_str(), "GRANJUMP_COLLISION pair=%lf wall=%lf", &pair, &wall) != 2)
    throw InputError(fmt::format("{}: no 'GRANJUMP_COLLISION pair=... wall=...' line", file));
  dem::GrainParameters g;
  g.e = e;
  const double expected = dem::clamped_restitution(dem::damping_ratio(g));
  fmt::print("granjump's clamped law (e = {}, classic dashpot): rebound {:.5f}\n", e, expected);
  fmt::print("LAMMPS, unequal spheres (d 0.034 m / 0.046 m): {:.5f} ({:+.3f} %)\n", pair, 100 * (pair / expected - 1));
  fmt::print("LAMMPS, sphere on the base: {:.5f} ({:+.3f} %)\n", wall, 100 * (wall / expected - 1));
  const bool ok = std::abs(pair / expected - 1) <= tol && std::abs(wall / expected - 1) <= tol;
  fmt::print("{}\n", ok ? "PASS: within tolerance" : "FAIL: restitution differs");
  return ok ? 0 : 1;
}

std::string read_text(const std::string& file) {
  std::ifstream f(file);
  if (!f) throw InputError(fmt::format("{}: cannot read", file));
  std::stringstream text;
  text << f.rdbuf();
  return text.str();
}

// sum of a named integer column of a CSV with a header line
long column_sum(const std::string& file, const std::string& name) {
  std::istringstream is(read_text(file));
  std::string line;
  std::getline(is, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
  const auto it = std::find(head.begin(), head.end(), name);
  if (it == head.end()) throw InputError(fmt::format("{}: no column '{}'", file, name));
  const auto col = static_cast<std::size_t>(it - head.begin());
  long sum = 0;
  while (std::getline(is, line)) {
    std::stringstream ls(line);
    std::string c;
    for (std::size_t k = 0; k <= col && std::getline(ls, c, ','); ++k) {}
    sum += std::stol(c);
  }
  return sum;
}

int standing_jump(const std::string& scene_file, const std::string& deck_dir, const std::string& flux_csv) {
  const dem::Scene s = dem::load_scene(scene_file);
  peer::LammpsDeckOptions o;  // as lammps_standing_jump.sh exported it
  o.gate_schedule = peer::read_gate_schedule(flux_csv);
  o.snapshots = 3;
  const dem::GrainState g0 = dem::initial_grains(s);
  const peer::LammpsDeck deck = peer::make_lammps_deck(s, g0, o);
  const std::string log = read_text(deck_dir + "/lammps.log");
  const peer::PeerResult r = peer::parse_peer_result(log, deck_dir + "/lammps.log");
  std::map<std::string, long> kv;
  {
    std::string last;
    std::istringstream is(log);
    for (std::string line; std::getline(is, line);)
      if (line.rfind("GRANJUMP_PEER ", 0) == 0) last = line;
    static const std::regex re(R"(([a-z_]+)=(-?[0-9]+)(\s|$))");
    for (auto it = std::sregex_iterator(last.begin(), last.end(), re); it != std::sregex_iterator(); ++it)
      kv[(*it)[1]] = std::stol((*it)[2]);
    for (const char* k : {"removed", "inserted", "reservoir_atoms"})
      if (!kv.count(k)) throw InputError(fmt::format("{}/lammps.log: the GRANJUMP_PEER line has no '{}'", deck_dir, k));
  }
  const long n0 = static_cast<long>(g0.size()), ins = kv["inserted"], rem = kv["removed"], res = kv["reservoir_atoms"];
  const long gj_q1 = column_sum(flux_csv, "q1_grains"), gj_q2 = column_sum(flux_csv, "q2_grains");
  bool ok = true;
  auto check = [&](bool pass, const std::string& what) {
    fmt::print("{} {}\n", pass ? "ok:  " : "FAIL:", what);
    ok = ok && pass;
  };
  fmt::print("scene {}: {} grains at the start, {} flux samples, gate {}\n", scene_file, n0, deck.chunks, deck.gate);
  check(std::abs(r.time_s - deck.end_time_s) < 1e-9, fmt::format("LAMMPS ended at t = {:.6f} s, the deck's end {:.6f} s",
                                                                  r.time_s, deck.end_time_s));
  check(r.atoms == n0 + ins - rem, fmt::format("grain balance: {} at the end = {} + {} inserted - {} removed", r.atoms, n0,
                                               ins, rem));
  check(ins > 0, fmt::format("grains left the reservoir and were replaced: {} inserted (granjump: {} left)", ins, gj_q1));
  check(rem > 0, fmt::format("grains removed beyond the outlet: {} (granjump: {})", rem, gj_q2));
  check(res >= (8 * n0) / 10, fmt::format("reservoir kept full: {} grains in it at the end, {} at the start", res, n0));
  auto close = [](long a, long b) { return std::abs(a - b) <= 0.35 * static_cast<double>(b) + 5; };
  check(close(ins, gj_q1), fmt::format("refill total {} within 35 % + 5 of granjump's {}", ins, gj_q1));
  check(close(rem, gj_q2), fmt::format("outlet total {} within 35 % + 5 of granjump's {}", rem, gj_q2));
  measure::LammpsReadOptions ro;
  ro.dim = s.dim;
  ro.timestep_s = s.run.dt_s;
  const measure::SnapshotSet set = measure::read_lammps_dumps(deck_dir + "/snap.*.txt", ro);
  check(set.snapshots.size() == deck.snapshot_times_s.size(),
        fmt::format("{} snapshot dumps read by the measurement's reader ({} expected)", set.snapshots.size(),
                    deck.snapshot_times_s.size()));
  const double x_gate = s.reservoir.width_m, x_max = s.chute_length_m + 20 * s.grains.d_m;
  for (std::size_t k = 0; k < set.snapshots.size() && k < deck.snapshot_times_s.size(); ++k) {
    const auto& sn = set.snapshots[k];
    std::size_t downstream = 0, outside = 0;
    for (const auto& gr : sn.grains) {
      if (gr.x > x_gate) ++downstream;
      if (gr.x < -gr.r || gr.x > x_max || gr.z < 0.5 * gr.r) ++outside;
    }
    check(std::abs(sn.time_s - deck.snapshot_times_s[k]) < 1e-9 && downstream > 0 && outside == 0,
          fmt::format("snapshot t = {:.4f} s (deck {:.4f} s): {} grains, {} downstream of the gate, {} outside the chute",
                      sn.time_s, deck.snapshot_times_s[k], sn.grains.size(), downstream, outside));
  }
  fmt::print("{}\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 3 && std::string(argv[1]) == "--tsuji-input") {
      fmt::print("{}\n", peer::tsuji_input_for_restitution(std::stod(argv[2])));
      return 0;
    }
    if (argc == 5 && std::string(argv[1]) == "--collision") return collision(argv[2], std::stod(argv[3]), std::stod(argv[4]));
    if (argc == 5 && std::string(argv[1]) == "--standing-jump") return standing_jump(argv[2], argv[3], argv[4]);
  } catch (const std::exception& e) {
    fmt::print(stderr, "peers_compare: {}\n", e.what());
    return 1;
  }
  if (argc != 4) {
    fmt::print(stderr, "usage: peers_compare SCENE LAMMPS_OUTPUT TOLERANCE\n");
    return 2;
  }
  try {
    const dem::Scene s = dem::load_scene(argv[1]);
    std::ifstream f(argv[2]);
    if (!f) throw InputError(fmt::format("{}: cannot read", argv[2]));
    std::stringstream text;
    text << f.rdbuf();
    const peer::PeerResult lmp = peer::parse_peer_result(text.str(), argv[2]);
    const double tol = std::stod(argv[3]);

    dem::check_time_step(s);
    dem::EngineConfig cfg = dem::EngineConfig::from_scene(s);
    dem::Engine engine(cfg, dem::initial_grains(s));
    // the deck's measurement: velocity at the end, depth averaged over every step of the last half
    const long window = std::max<long>(1, s.run.steps / 2);
    engine.step(s.run.settle_steps + s.run.steps - window);
    double height_sum = 0;
    for (long k = 0; k < window; ++k) {
      engine.step(1);
      double zsum = 0;
      for (double z : engine.grains().z) zsum += z;
      height_sum += zsum / static_cast<double>(engine.grains().size());
    }
    const dem::GrainState& g = engine.grains();
    const double gj_v = dem::mean_velocity_x(g), gj_h = 2 * height_sum / static_cast<double>(window);
    const double lmp_h = lmp.flow_depth_m;

    const double dv = lmp.mean_velocity_m_s / gj_v - 1, dh = lmp_h / gj_h - 1;
    fmt::print("scene {}: {} grains, {} steps, t = {:.4f} s (granjump) / {:.4f} s (LAMMPS)\n", argv[1], g.size(),
               s.run.settle_steps + s.run.steps, engine.time_s(), lmp.time_s);
    fmt::print("mean velocity along the slope: granjump {:.5f} m/s, LAMMPS {:.5f} m/s, difference {:+.3f} %\n", gj_v,
               lmp.mean_velocity_m_s, 100 * dv);
    fmt::print("flow depth (2 x mean centre height, averaged): granjump {:.5f} m, LAMMPS {:.5f} m, difference {:+.3f} %\n", gj_h,
               lmp_h, 100 * dh);
    bool ok = true;
    if (static_cast<std::size_t>(lmp.atoms) != g.size()) {
      fmt::print("FAIL: LAMMPS ended with {} grains, granjump with {}\n", lmp.atoms, g.size());
      ok = false;
    }
    if (std::abs(lmp.time_s - engine.time_s()) > 1e-9 * std::max(1.0, engine.time_s())) {
      fmt::print("FAIL: not the same simulated time\n");
      ok = false;
    }
    if (!(std::abs(dv) <= tol)) fmt::print("FAIL: mean velocity differs by more than {:.1f} %\n", 100 * tol), ok = false;
    if (!(std::abs(dh) <= tol)) fmt::print("FAIL: flow depth differs by more than {:.1f} %\n", 100 * tol), ok = false;
    fmt::print("{}\n", ok ? "PASS: within tolerance" : "FAIL");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "peers_compare: {}\n", e.what());
    return 1;
  }
}
