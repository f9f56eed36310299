// DEM guards (issue 8, item 6): each failure stops the run with the step, the grain and the cause.
// Since the guards are folded into the integration loop, NaN, lost grains and runaway overlap are found at
// the step they happen (formerly the state was checked every 256 steps); the energy guard (engine.cpp,
// energy_blowup_factor) names the fastest grain.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "granjump/core/constants.h"
#include "granjump/core/errors.h"
#include "granjump/dem/engine.h"
#include "granjump/dem/scene.h"
#include "granjump/dem/simulate.h"

namespace granjump::dem {
namespace {

EngineConfig two_grains_config() {
  EngineConfig c;
  c.dim = Dimension::two_d;
  c.periodic_x = false;
  c.base = false;
  c.grains.d_m = 0.04, c.grains.rho_p = 2500, c.grains.e = 0.5, c.grains.mu = 0.5;
  c.grains.kn_n_m = 2.0e4, c.grains.kt_over_kn = 0.3;
  c.dt_s = 1e-4, c.skin_m = 0.004;
  return c;
}

std::string error_of(Engine& e, long steps) {
  try {
    e.step(steps);
  } catch (const NumericalError& err) {
    return err.what();
  }
  return "";
}

}  // namespace

// The step number in a guard's message ("step N (t = ...").
long step_in(const std::string& m) {
  const auto at = m.find("step ");
  return at == std::string::npos ? -1 : std::stol(m.substr(at + 5));
}

TEST(StressDemGuards, NonFiniteVelocityStopsAtTheFirstStep) {
  EngineConfig c = two_grains_config();
  c.gravity_m_s2 = 0;
  GrainState g;
  g.dim = c.dim;
  g.push_back(3, 0.02, 0.0, 0, 0.1, 0, 0, 0);
  g.push_back(7, 0.02, 0.5, 0, 0.1, std::numeric_limits<double>::quiet_NaN(), 0, 0);
  Engine e(c, g);
  const std::string m = error_of(e, 1000);
  EXPECT_NE(m.find("grain id 7"), std::string::npos) << m;
  EXPECT_NE(m.find("non-finite"), std::string::npos) << m;
  EXPECT_EQ(step_in(m), 1) << m;  // the drift of step 1 integrates the NaN velocity
}

TEST(StressDemGuards, NaNInjectedMidRunStopsAtTheNextStep) {
  EngineConfig c = two_grains_config();
  c.gravity_m_s2 = 0;
  GrainState g;
  g.dim = c.dim;
  g.push_back(3, 0.02, 0.0, 0, 0.1, 0.1, 0, 0);
  Engine e(c, g);
  e.step(300);  // past a 256-step state check
  e.add_grain(9, 0.02, 0.5, 0, 0.1, 0, 0, std::numeric_limits<double>::quiet_NaN());
  const std::string m = error_of(e, 1000);
  EXPECT_NE(m.find("grain id 9 has a non-finite"), std::string::npos) << m;
  EXPECT_EQ(step_in(m), 301) << m;  // formerly found at the next multiple of 256 (step 512)
}

TEST(StressDemGuards, GrainFallingThroughStopsAsLostAtTheStep) {
  EngineConfig c = two_grains_config();  // gravity on, no base: the grain falls below z = -d
  GrainState g;
  g.dim = c.dim;
  g.push_back(11, 0.02, 0.0, 0, 0.05, 0, 0, 0);
  Engine e(c, g);
  const std::string m = error_of(e, 5000);
  EXPECT_NE(m.find("grain id 11 lost at z"), std::string::npos) << m;
  // Velocity Verlet is exact under a constant force: z_k = z0 - a (k dt)^2 / 2 with a = g cos(24 deg), so the
  // first step below -d = -0.04 m is the first k with (k dt)^2 > 2 (0.05 + 0.04) / a: k = 1417 (k dt = 0.14166 s).
  const double a = gravity_m_s2 * std::cos(24 * pi / 180);
  const double k_exact = std::sqrt(2 * 0.09 / a) / c.dt_s;
  ASSERT_GT(k_exact - std::floor(k_exact), 0.05);  // not on a step boundary
  EXPECT_EQ(step_in(m), static_cast<long>(std::floor(k_exact)) + 1) << m;
}

TEST(StressDemGuards, GrainShotOutOfTheDomainStopsAtTheStep) {
  EngineConfig c = two_grains_config();
  c.gravity_m_s2 = 0;
  c.z_lost_m = 1.0;
  GrainState g;
  g.dim = c.dim;
  g.push_back(5, 0.02, 0.0, 0, 0.1, 0, 0, 0);
  Engine e(c, g);
  e.step(10);
  // Shot up at 10 m/s from z = 0.5055 m: z = 0.5055 + 1e-3 k m after k more steps, above 1 m from k = 495.
  e.add_grain(7, 0.02, 1.0, 0, 0.5055, 0, 0, 10.0);
  const std::string m = error_of(e, 2000);
  EXPECT_NE(m.find("grain id 7 lost at z"), std::string::npos) << m;
  EXPECT_EQ(step_in(m), 10 + 495) << m;
}

TEST(StressDemGuards, RunawayOverlapStopsAtTheStep) {
  EngineConfig c = two_grains_config();
  c.gravity_m_s2 = 0;
  c.grains.e = 1.0;  // no dashpot: the spring alone slows the approach (by < 1e-5 m over the steps below)
  c.dt_s = 1e-5;
  c.max_overlap_over_d = 0.05;
  GrainState g;
  g.dim = c.dim;
  // Head-on at 10 m/s relative, gap 0.01005 m: overlap 1e-4 k - 0.01005 m after k steps, above 0.05 d =
  // 0.002 m from k = 121 (0.00205 m; the spring takes off less than a tenth of a step's 1e-4 m).
  g.push_back(1, 0.02, 0.0, 0, 0.1, 5.0, 0, 0);
  g.push_back(2, 0.02, 0.05005, 0, 0.1, -5.0, 0, 0);
  Engine e(c, g);
  const std::string m = error_of(e, 1000);
  EXPECT_NE(m.find("runaway overlap at grain id"), std::string::npos) << m;
  EXPECT_EQ(step_in(m), 121) << m;
}

// A resting layer with a time step 1.5 x the base contact time pi/omega (velocity Verlet is unstable for
// omega dt > 2): the energy grows step by step until the guard stops the run, naming the fastest grain.
TEST(StressDemGuards, EnergyBlowUpStopsWithTheFastestGrain) {
  EngineConfig c = two_grains_config();
  c.base = true;
  c.max_overlap_over_d = 1.0;  // let the energy guard, not the overlap guard, see the blow-up
  const double m = c.grains.rho_p * 4.0 / 3.0 * pi * 0.02 * 0.02 * 0.02;
  c.dt_s = 1.5 * pi / std::sqrt(c.grains.kn_n_m / m);
  GrainState g;
  g.dim = c.dim;
  for (int i = 0; i < 8; ++i) g.push_back(100 + i, 0.02, 0.05 * i, 0, 0.0199 - 2e-5 * i, 0, 0, 0);  // overlaps differ
  Engine e(c, g);
  const std::string msg = error_of(e, 100000);
  ASSERT_NE(msg.find("energy blow-up"), std::string::npos) << msg;
  EXPECT_EQ(step_in(msg), e.stats().steps) << msg;
  const GrainState& s = e.grains();
  std::size_t fastest = 0;
  double v2 = -1;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double w = s.vx[i] * s.vx[i] + s.vz[i] * s.vz[i];
    if (w > v2) v2 = w, fastest = i;
  }
  EXPECT_NE(msg.find(fmt::format("fastest grain id {} at", s.id[fastest])), std::string::npos) << msg;
  // The same layer with a stable time step (pi/omega / 20) runs without a guard firing.
  c.dt_s = pi / std::sqrt(c.grains.kn_n_m / m) / 20;
  Engine ok(c, g);
  EXPECT_EQ(error_of(ok, 20000), "");
}

TEST(StressDemGuards, TimeStepAboveContactTimeIsRefusedBeforeRunning) {
  Scene s = load_scene(std::filesystem::path(GRANJUMP_SOURCE_DIR) / "examples/scenes/uniform-chute-2d.toml");
  EXPECT_NO_THROW(check_time_step(s));
  s.run.dt_s = 10 * binary_contact_time_s(s);
  try {
    check_time_step(s);
    FAIL() << "dt = 10 contact times accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run.dt_s"), std::string::npos) << e.what();
  }
}

}  // namespace granjump::dem
