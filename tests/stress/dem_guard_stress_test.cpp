// DEM guards (issue 8, item 6): each failure stops the run with the step, the grain and the cause.
// Runaway overlap has its own test in tests/unit/dem; here: NaN, a lost grain and a time step too
// large for the contacts.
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

TEST(StressDemGuards, NonFiniteVelocityStopsWithStepAndGrain) {
  EngineConfig c = two_grains_config();
  c.gravity_m_s2 = 0;
  GrainState g;
  g.dim = c.dim;
  g.push_back(3, 0.02, 0.0, 0, 0.1, 0, 0, 0);
  g.push_back(7, 0.02, 0.5, 0, 0.1, std::numeric_limits<double>::quiet_NaN(), 0, 0);
  Engine e(c, g);
  const std::string m = error_of(e, 1000);  // the state is checked every 256 steps
  EXPECT_NE(m.find("grain id 7"), std::string::npos) << m;
  EXPECT_NE(m.find("non-finite"), std::string::npos) << m;
  EXPECT_NE(m.find("step "), std::string::npos) << m;
}

TEST(StressDemGuards, GrainFallingThroughStopsAsLost) {
  EngineConfig c = two_grains_config();  // gravity on, no base: the grain falls below z = -d
  GrainState g;
  g.dim = c.dim;
  g.push_back(11, 0.02, 0.0, 0, 0.05, 0, 0, 0);
  Engine e(c, g);
  // free fall from 0.05 m to -0.04 m takes sqrt(2 * 0.09 / (9.81 cos 24 deg)) = 0.1417 s = 1417 steps
  const std::string m = error_of(e, 5000);
  EXPECT_NE(m.find("grain id 11 lost at z"), std::string::npos) << m;
  const auto at = m.find("step ");
  ASSERT_NE(at, std::string::npos) << m;
  const long step = std::stol(m.substr(at + 5));
  const double t_fall = std::sqrt(2 * 0.09 / (gravity_m_s2 * std::cos(24 * pi / 180)));
  // Stops when it happens (the state is checked every 256 steps), not at the end of the run.
  EXPECT_GE(step * c.dt_s, t_fall - c.dt_s) << m;
  EXPECT_LE(step * c.dt_s, t_fall + 256 * c.dt_s) << m;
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
