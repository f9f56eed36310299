// Physics tests of the DEM engine, each against an analytic answer or an exact invariant.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "granjump/dem/engine.h"
#include "granjump/dem/grains.h"
#include "granjump/dem/scene.h"

namespace granjump::dem {
namespace {

constexpr double kPi = 3.14159265358979323846;

double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * kPi * r * r * r; }

EngineConfig free_space(Dimension dim, double e, double mu) {
  EngineConfig c;
  c.dim = dim;
  c.gravity_m_s2 = 0;
  c.base = false;
  c.periodic_x = false;
  c.grains.d_m = 0.04;
  c.grains.rho_p = 2500;
  c.grains.e = e;
  c.grains.mu = mu;
  c.grains.kn_n_m = 2.0e4;
  c.grains.kt_over_kn = 0.3;
  c.skin_m = 0.004;
  c.max_overlap_over_d = 0.9;
  return c;
}

// contact time pi/omega_d of two grains of radius r with stiffness k and damping ratio beta
double contact_time(double r, double rho, double k, double beta) {
  const double meff = 0.5 * sphere_mass(r, rho);
  return kPi / (std::sqrt(k / meff) * std::sqrt(1 - beta * beta));
}

// Head-on collision of two equal grains at relative speed v; returns the measured restitution.
double head_on(EngineConfig c, double v) {
  GrainState g;
  g.dim = c.dim;
  const double r = 0.02;
  g.push_back(0, r, 0.0, 0.0, 0.1, 0.5 * v, 0, 0);
  g.push_back(1, r, 2 * r + 1e-4, 0.0, 0.1, -0.5 * v, 0, 0);
  c.dt_s = contact_time(r, c.grains.rho_p, c.grains.kn_n_m, damping_ratio(c.grains)) / 400.0;
  Engine eng(c, g);
  // run until the grains have separated for a while
  const long steps = static_cast<long>((1e-4 / v + 3 * contact_time(r, 2500, 2e4, 0)) / c.dt_s) + 100;
  eng.step(steps);
  const auto& s = eng.grains();
  EXPECT_GT(s.x[1] - s.x[0], 2 * r);  // separated
  return (s.vx[1] - s.vx[0]) / v;
}

TEST(DemContact, ClassicDashpotIsExactWithoutTheClamp) {
  // the classic formula gives exp(-beta pi / sqrt(1 - beta^2)) = e for a law that may pull
  for (double e : {0.1, 0.3, 0.5, 0.8, 0.95}) {
    GrainParameters g;
    g.e = e;
    const double b = damping_ratio(g);
    EXPECT_NEAR(std::exp(-b * kPi / std::sqrt(1 - b * b)), e, 1e-12);
  }
}

TEST(DemContact, RestitutionClassicMatchesClampedAnalytic) {
  EngineConfig c = free_space(Dimension::two_d, 0.5, 0.0);
  const double expected = clamped_restitution(damping_ratio(c.grains));
  EXPECT_NEAR(expected, 0.5503, 2e-4);  // independent numerical integration of the clamped oscillator
  for (double v : {0.05, 0.3, 1.0, 3.0}) EXPECT_NEAR(head_on(c, v), expected, 0.01 * expected) << "v = " << v;
}

TEST(DemContact, RestitutionExactEOverImpactSpeeds) {
  for (double e : {0.3, 0.5, 0.8}) {
    EngineConfig c = free_space(Dimension::two_d, e, 0.54);
    c.grains.damping = GrainParameters::Damping::exact_e;
    EXPECT_NEAR(clamped_restitution(damping_ratio(c.grains)), e, 1e-9);
    for (double v : {0.05, 0.5, 2.0, 4.0}) EXPECT_NEAR(head_on(c, v), e, 0.01 * e) << "e = " << e << " v = " << v;
  }
  EngineConfig c3 = free_space(Dimension::three_d, 0.5, 0.54);
  c3.grains.damping = GrainParameters::Damping::exact_e;
  EXPECT_NEAR(head_on(c3, 1.0), 0.5, 0.005);
}

TEST(DemContact, ElasticEnergyConservedOverManyCollisions) {
  // e = 1, frictionless, g = 0: a periodic row of grains colliding head-on many times
  EngineConfig c = free_space(Dimension::two_d, 1.0, 0.0);
  c.periodic_x = true;
  c.length_x_m = 1.0;
  GrainState g;
  g.dim = c.dim;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 10;
  for (int i = 0; i < n; ++i) g.push_back(i, 0.02 * (1 + 0.15 * u(rng)), (i + 0.5) * 0.1, 0, 0.1, 2 * u(rng), 0, 0);
  c.dt_s = contact_time(0.017, 2500, 2e4, 0) / 1500.0;
  Engine eng(c, g);
  eng.enable_budget(true);
  eng.step(0);
  const Budget b0 = eng.budget();
  long collisions = 0;
  bool in_contact = false;
  for (int k = 0; k < 10000; ++k) {  // 1 s
    eng.step(48);
    const bool now = eng.stats().contacts > 0;
    if (now && !in_contact) ++collisions;
    in_contact = now;
  }
  const Budget b1 = eng.budget();
  const double e0 = b0.kinetic_j + b0.elastic_j, e1 = b1.kinetic_j + b1.elastic_j;
  EXPECT_GT(collisions, 20);
  EXPECT_NEAR(e1, e0, 1e-6 * e0);
  EXPECT_EQ(b1.rotational_j, 0.0);
}

// A close-packed 2-D block of equal grains (hexagonal, `rows` rows) resting on the base, periodic along x.
GrainState hex_block(int columns, int rows, double r, double overlap) {
  GrainState g;
  g.dim = Dimension::two_d;
  const double s = 2 * r - overlap;
  std::int64_t id = 0;
  for (int row = 0; row < rows; ++row)
    for (int c = 0; c < columns; ++c)
      g.push_back(id++, r, (c + 0.5 + 0.5 * (row % 2)) * s, 0, r - overlap / 2 + row * s * std::sqrt(3.0) / 2, 0, 0,
                  0);
  return g;
}

EngineConfig on_base(double slope_deg, double mu_b, double mu) {
  EngineConfig c = free_space(Dimension::two_d, 0.5, mu);
  c.gravity_m_s2 = 9.81;
  c.base = true;
  c.slope_deg = slope_deg;
  c.mu_b = mu_b;
  c.dt_s = 1e-4;
  return c;
}

TEST(DemBase, SlidingBlockAcceleratesAtCoulombRate) {
  // a block that cannot roll slides with a = g (sin zeta - mu_b cos zeta)
  const double zeta = 30, mu_b = 0.2;
  EngineConfig c = on_base(zeta, mu_b, 0.5);
  c.periodic_x = true;
  const double r = 0.02;
  c.length_x_m = 10 * (2 * r - 1e-4);
  // settle with the slope flat, then tilt: start from the settled state
  EngineConfig flat = c;
  flat.slope_deg = 0;
  Engine settle(flat, hex_block(10, 3, r, 1e-4));
  settle.step(5000);
  Engine eng(c, settle.grains());
  eng.step(2000);
  const double v0 = mean_velocity_x(eng.grains()), t0 = eng.time_s();
  eng.step(8000);
  const double a = (mean_velocity_x(eng.grains()) - v0) / (eng.time_s() - t0);
  const double z = zeta * kPi / 180;
  const double expected = 9.81 * (std::sin(z) - mu_b * std::cos(z));
  EXPECT_NEAR(a, expected, 0.01 * expected);
}

TEST(DemBase, SingleSphereSlidesOrRolls) {
  const double r = 0.02, m = sphere_mass(r, 2500);
  for (auto [zeta, mu_b] : {std::pair{30.0, 0.1}, std::pair{24.0, 0.24}}) {
    EngineConfig c = on_base(zeta, mu_b, 0.5);
    const double z = zeta * kPi / 180;
    GrainState g;
    g.dim = Dimension::two_d;
    g.push_back(0, r, 0.1, 0, r - m * 9.81 * std::cos(z) / c.grains.kn_n_m, 0, 0, 0);
    Engine eng(c, g);
    eng.step(1000);
    const double v0 = eng.grains().vx[0], t0 = eng.time_s();
    eng.step(5000);
    const double a = (eng.grains().vx[0] - v0) / (eng.time_s() - t0);
    // slides when tan(zeta) > 3.5 mu_b (sphere, I = 0.4 m r^2), else rolls without slipping at 5/7 g sin
    const bool slides = std::tan(z) > 3.5 * mu_b;
    const double expected = slides ? 9.81 * (std::sin(z) - mu_b * std::cos(z)) : 9.81 * std::sin(z) * 5.0 / 7.0;
    EXPECT_NEAR(a, expected, 0.01 * expected) << "zeta " << zeta << " mu_b " << mu_b;
  }
}

TEST(DemBase, BlockBelowFrictionAngleStaysAtRest) {
  const double r = 0.02;
  EngineConfig c = on_base(15.0, 0.5, 0.5);  // tan 15 deg = 0.268 < mu_b
  c.periodic_x = true;
  c.length_x_m = 10 * (2 * r - 1e-4);
  EngineConfig flat = c;
  flat.slope_deg = 0;
  Engine settle(flat, hex_block(10, 3, r, 1e-4));
  settle.step(5000);
  Engine eng(c, settle.grains());
  const std::vector<double> x0 = eng.grains().x;
  eng.step(20000);  // 2 s
  double vmax = 0;
  for (double v : eng.grains().vx) vmax = std::max(vmax, std::fabs(v));
  // at rest up to the undamped elastic vibration of the tangential springs excited by the tilt (a
  // frictionless base would have the block at 2 g sin(zeta) = 5 m/s and 5 m down the slope by now)
  EXPECT_LT(vmax, 1e-2);
  for (std::size_t i = 0; i < x0.size(); ++i) EXPECT_LT(std::fabs(eng.grains().x[i] - x0[i]), 0.01 * r) << i;
}

TEST(DemContact, CoulombCapHoldsAtEveryContact) {
  Scene s;
  s.init.columns = 40, s.init.rows = 10, s.chute_length_m = 2.0;
  s.run.dt_s = 3e-4;
  s.grains.kn_n_m = 2e4;
  EngineConfig c = EngineConfig::from_scene(s);
  c.max_overlap_over_d = 0.5;
  Engine eng(c, make_lattice_grains(s));
  eng.enable_budget(true);
  std::size_t checked = 0, sliding = 0;
  for (int k = 0; k < 60; ++k) {
    eng.step(50);
    for (const auto& rec : eng.contact_records()) {
      ASSERT_LE(rec.ft_n, rec.mu * rec.fn_n * (1 + 1e-12) + 1e-15) << rec.id_i << "-" << rec.id_j;
      ++checked;
      if (rec.ft_n > 0.999 * rec.mu * rec.fn_n && rec.fn_n > 0) ++sliding;
    }
  }
  EXPECT_GT(checked, 10000u);
  EXPECT_GT(sliding, 100u);  // the cap is active, not vacuous
}

GrainState random_gas(Dimension dim, int n, double L, double W, std::uint64_t seed) {
  GrainState g;
  g.dim = dim;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const int per_row = static_cast<int>(L / 0.05);
  const int per_y = dim == Dimension::three_d ? static_cast<int>(W / 0.05) : 1;
  for (int i = 0; i < n; ++i) {
    const int cx = i % per_row, cy = (i / per_row) % per_y, cz = i / (per_row * per_y);
    g.push_back(i, 0.02 * (1 + 0.15 * u(rng)), (cx + 0.5) * 0.05, (cy + 0.5) * 0.05, 0.5 + cz * 0.05, u(rng),
                u(rng), u(rng));
    g.wy.back() = 10 * u(rng);
  }
  return g;
}

TEST(DemInvariants, MomentumConservedInPeriodicBox) {
  for (Dimension dim : {Dimension::two_d, Dimension::three_d}) {
    EngineConfig c = free_space(dim, 0.5, 0.5);
    c.periodic_x = true;
    c.length_x_m = 0.5;
    c.width_y_m = 0.3;
    c.dt_s = 1e-4;
    // No base here, but the engine's lost-grain guard still stops a grain below z = -d: start the gas
    // 2 m up so no grain (|v| ~ 1 m/s for 0.5 s) can drift that far, whatever the compiler's rounding.
    GrainState gas = random_gas(dim, dim == Dimension::two_d ? 60 : 150, 0.5, 0.3, 3);
    for (auto& z : gas.z) z += 2.0;
    Engine eng(c, gas);
    auto momentum = [&](double& px, double& py, double& pz) {
      const auto& g = eng.grains();
      px = py = pz = 0;
      for (std::size_t i = 0; i < g.size(); ++i) {
        const double m = sphere_mass(g.r[i], 2500);
        px += m * g.vx[i], py += m * g.vy[i], pz += m * g.vz[i];
      }
    };
    double px0, py0, pz0, px1, py1, pz1;
    momentum(px0, py0, pz0);
    eng.enable_budget(true);
    eng.step(0);
    const double ke0 = eng.budget().kinetic_j;
    eng.step(5000);
    momentum(px1, py1, pz1);
    const double scale = 0.1;  // kg m/s: typical |m v| summed
    EXPECT_NEAR(px1, px0, 1e-12 * scale * 100);
    EXPECT_NEAR(py1, py0, 1e-12 * scale * 100);
    EXPECT_NEAR(pz1, pz0, 1e-12 * scale * 100);
    EXPECT_LT(eng.budget().kinetic_j, 0.9 * ke0);  // collisions happened (inelastic)
  }
}

TEST(DemInvariants, TwoDKeepsOffPlaneExactlyZero) {
  Scene s;
  s.init.columns = 40, s.init.rows = 10, s.chute_length_m = 2.0;
  s.grains.kn_n_m = 2e4;
  EngineConfig c = EngineConfig::from_scene(s);
  c.max_overlap_over_d = 0.5;
  Engine eng(c, make_lattice_grains(s));
  eng.step(3000);
  const auto& g = eng.grains();
  double wy = 0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    ASSERT_EQ(g.y[i], 0.0);
    ASSERT_EQ(g.vy[i], 0.0);
    ASSERT_EQ(g.wx[i], 0.0);
    ASSERT_EQ(g.wz[i], 0.0);
    wy += std::fabs(g.wy[i]);
  }
  EXPECT_GT(wy, 1.0);  // rad/s summed: grains do rotate about y
}

// 400 grains on a 2 m periodic chute: the scene of the determinism tests.
Scene small_periodic_chute(int threads) {
  Scene s;
  s.init.columns = 40, s.init.rows = 10, s.chute_length_m = 2.0;
  s.grains.kn_n_m = 2e4;
  s.run.threads = threads;
  return s;
}

TEST(DemInvariants, SameSeedAndThreadsGiveIdenticalRuns) {
  for (int threads : {1, 2}) {
    const Scene s = small_periodic_chute(threads);
    EngineConfig c = EngineConfig::from_scene(s);
    c.max_overlap_over_d = 0.5;
    Engine a(c, make_lattice_grains(s)), b(c, make_lattice_grains(s));
    a.step(1000);
    b.step(1000);
    ASSERT_EQ(a.grains().x, b.grains().x) << threads;
    ASSERT_EQ(a.grains().vz, b.grains().vz) << threads;
    ASSERT_EQ(a.grains().wy, b.grains().wy) << threads;
  }
}

// The step loop runs many steps in one parallel region and leaves it for serial work (a rebuild, the state
// check every 256 steps, the end of a step() call): how the steps are cut into step() calls must not change
// the run, for one thread and for splits of the grains and rows among 2 and 3 threads.
TEST(DemInvariants, StepChunkingDoesNotChangeTheRun) {
  for (int threads : {1, 2, 3}) {
    const Scene s = small_periodic_chute(threads);
    EngineConfig c = EngineConfig::from_scene(s);
    c.max_overlap_over_d = 0.5;
    Engine a(c, make_lattice_grains(s)), b(c, make_lattice_grains(s));
    a.step(900);
    for (long n : {1L, 37L, 255L, 1L, 256L, 350L}) b.step(n);  // 900 steps, chunk ends on and off 256
    ASSERT_GT(a.stats().rebuilds, 3) << threads;  // the run crosses several rebuilds
    EXPECT_EQ(a.stats().rebuilds, b.stats().rebuilds) << threads;
    EXPECT_EQ(a.stats().steps, b.stats().steps) << threads;
    EXPECT_EQ(a.time_s(), b.time_s()) << threads;
    EXPECT_EQ(a.stats().contacts, b.stats().contacts) << threads;
    ASSERT_EQ(a.grains().x, b.grains().x) << threads;
    ASSERT_EQ(a.grains().z, b.grains().z) << threads;
    ASSERT_EQ(a.grains().vx, b.grains().vx) << threads;
    ASSERT_EQ(a.grains().wy, b.grains().wy) << threads;
  }
}

TEST(DemInvariants, RunawayOverlapStopsWithStepAndGrain) {
  EngineConfig c = free_space(Dimension::two_d, 0.5, 0.0);
  c.max_overlap_over_d = 0.05;
  c.dt_s = 1e-4;
  GrainState g;
  g.dim = c.dim;
  g.push_back(0, 0.02, 0.0, 0, 0.1, 5.0, 0, 0);  // 10 m/s head-on: overlap ~ 0.5 d
  g.push_back(7, 0.02, 0.0401, 0, 0.1, -5.0, 0, 0);
  Engine eng(c, g);
  try {
    eng.step(1000);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("runaway overlap at grain id"), std::string::npos) << msg;
    EXPECT_NE(msg.find("step "), std::string::npos) << msg;
  }
}

// Kinematic grains (the inflow boundary): a kinematic grain drifts at its own velocity whatever the forces.
TEST(DemKinematic, GrainOnTheBaseKeepsItsVelocityUnderGravityAndFriction) {
  EngineConfig c = on_base(24.0, 0.5, 0.5);  // mu_b > tan(zeta): a free grain would stop
  const double r = 0.02, v = 1.3;
  GrainState g;
  g.dim = c.dim;
  g.push_back(0, r, 0.1, 0, r - 1e-4, v, 0, 0);  // overlapping the base: a base contact every step
  Engine eng(c, g);
  eng.set_kinematic(0, true);
  EXPECT_TRUE(eng.kinematic(0));
  const long n = 4000;
  eng.step(n);
  EXPECT_EQ(eng.grains().vx[0], v);
  EXPECT_EQ(eng.grains().vz[0], 0.0);
  EXPECT_EQ(eng.grains().wy[0], 0.0);
  EXPECT_NEAR(eng.grains().x[0], 0.1 + n * c.dt_s * v, 1e-9);
  EXPECT_EQ(eng.grains().z[0], r - 1e-4);
  eng.set_kinematic(0, false);  // an ordinary grain again: the base pushes it out and friction spins it up
  EXPECT_FALSE(eng.kinematic(0));
  eng.step(2000);
  EXPECT_GT(eng.grains().z[0], r - 1e-4);
  // friction spun it up until it rolls: contact point at rest, v_x = r w_y (w_y was held at 0)
  EXPECT_NEAR(eng.grains().vx[0], r * eng.grains().wy[0], 0.02 * v);
  EXPECT_GT(eng.grains().vx[0], v);  // rolling down the slope
}

TEST(DemKinematic, PushesAFreeGrainAsAMovingWallOfItsMass) {
  // A kinematic grain at U hits an equal free grain at rest, head on: in the kinematic grain's frame the free
  // grain hits a wall at -U with the pair's stiffness and effective mass m (1 / (0 + 1/m)), so with the exact_e
  // dashpot it leaves at U (1 + e) in the lab frame.
  for (double e : {0.3, 0.5, 0.8}) {
    EngineConfig c = free_space(Dimension::two_d, e, 0.0);
    c.grains.damping = GrainParameters::Damping::exact_e;
    const double r = 0.02, U = 0.4, m = sphere_mass(r, c.grains.rho_p);
    // contact time of a grain of mass m on a spring k (the wall's effective mass)
    c.dt_s = kPi / std::sqrt(c.grains.kn_n_m / m) / 400.0;
    GrainState g;
    g.dim = c.dim;
    g.push_back(0, r, 0.0, 0.0, 0.1, U, 0, 0);
    g.push_back(1, r, 2 * r + 1e-4, 0.0, 0.1, 0, 0, 0);
    Engine eng(c, g);
    eng.set_kinematic(0, true);
    eng.step(static_cast<long>((1e-4 / U + 3 * kPi / std::sqrt(c.grains.kn_n_m / m)) / c.dt_s) + 100);
    EXPECT_EQ(eng.grains().vx[0], U);
    EXPECT_GT(eng.grains().x[1] - eng.grains().x[0], 2 * r);  // separated
    EXPECT_NEAR(eng.grains().vx[1], U * (1 + e), 2e-3 * U) << "e = " << e;
  }
}

TEST(DemKinematic, SetVelocityCountsItsEnergyInTheGuard) {
  // a grain given 50 m/s in a box where gravity released almost nothing: without the guard's credit for the
  // change, its kinetic energy would exceed 10 x the available energy and the step would throw
  EngineConfig c = on_base(0.0, 0.3, 0.5);
  const double r = 0.02;
  GrainState g;
  g.dim = c.dim;
  g.push_back(0, r, 0.1, 0, r, 0, 0, 0);
  g.push_back(1, r, 0.5, 0, r, 0, 0, 0);
  Engine eng(c, g);
  eng.step(10);
  eng.set_velocity(1, 50.0, 0, 0, 0, 0, 0);
  EXPECT_NO_THROW(eng.step(100));
  EXPECT_GT(eng.grains().vx[1], 40.0);
  EXPECT_EQ(eng.grains().vx[0], 0.0);
}

}  // namespace
}  // namespace granjump::dem
