// peers_compare --tsuji-input E: print the LAMMPS `damping tsuji` input for granjump's dashpot at restitution E.
// peers_compare --collision LAMMPS_OUTPUT E TOLERANCE: compare binary_collision.lmp's rebound ratios with the
// restitution of granjump's clamped law, dem::clamped_restitution(dem::damping_ratio(e = E, classic)).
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
#include <sstream>
#include <string>

#include "granjump/core/errors.h"
#include "granjump/dem/engine.h"
#include "granjump/dem/grains.h"
#include "granjump/dem/scene.h"
#include "granjump/dem/simulate.h"
#include "granjump/export/lammps_deck.h"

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

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 3 && std::string(argv[1]) == "--tsuji-input") {
      fmt::print("{}\n", peer::tsuji_input_for_restitution(std::stod(argv[2])));
      return 0;
    }
    if (argc == 5 && std::string(argv[1]) == "--collision") return collision(argv[2], std::stod(argv[3]), std::stod(argv[4]));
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
