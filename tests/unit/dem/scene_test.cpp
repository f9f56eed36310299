// Scene loading, fidelity levels, the time-step check, the initial grains and the grain CSV.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "granjump/core/errors.h"
#include "granjump/dem/grains.h"
#include "granjump/dem/scene.h"
#include "granjump/dem/simulate.h"
#include "scene_files.h"

namespace granjump::dem {
namespace {

namespace fs = std::filesystem;

const fs::path scenes = fs::path(GRANJUMP_SOURCE_DIR) / "examples" / "scenes";

using testing::message_of;
using testing::write_temp;

TEST(DemScene, BenchmarkSceneHasTheIssuesValues) {
  const Scene s = load_scene(scenes / "uniform-chute-2d.toml");
  EXPECT_EQ(s.kind, SceneKind::periodic_chute);
  EXPECT_EQ(s.dim, Dimension::two_d);
  EXPECT_EQ(s.slope_deg, 24.0);
  EXPECT_EQ(s.chute_length_m, 4.0);
  EXPECT_EQ(s.grains.d_m, 0.04);
  EXPECT_EQ(s.grains.size_spread, 0.15);
  EXPECT_EQ(s.grains.kn_n_m, 2.0e4);
  EXPECT_EQ(s.grains.kt_over_kn, 0.3);
  EXPECT_EQ(s.mu_b, 0.24);
  EXPECT_EQ(s.init.columns * s.init.rows, 2000);
  EXPECT_EQ(s.run.dt_s, 3e-4);
  EXPECT_EQ(s.run.settle_steps + s.run.steps, 25000);  // t = 7.5 s at the end
}

TEST(DemScene, UnknownKeysAndTablesAreRejected) {
  EXPECT_NE(message_of(write_temp("a.toml", "[grains]\nd_mm = 4\n")).find("unknown key 'grains.d_mm'"),
            std::string::npos);
  EXPECT_NE(message_of(write_temp("b.toml", "[grain]\nd_m = 0.04\n")).find("unknown table or key 'grain'"),
            std::string::npos);
}

TEST(DemScene, OutOfRangeValuesNameKeyValueAndRange) {
  const std::string m = message_of(write_temp("c.toml", "[grains]\ne = 1.5\n"));
  EXPECT_NE(m.find("'grains.e' = 1.5"), std::string::npos) << m;
  EXPECT_NE(m.find("<= 1"), std::string::npos) << m;
  EXPECT_NE(message_of(write_temp("d.toml", "[scene]\ndim = \"4d\"\n")).find("'4d'"), std::string::npos);
  EXPECT_NE(message_of(write_temp("e.toml", "[grains]\nkn_n_m = 1e4\nE_pa = 1e6\n")).find("not both"),
            std::string::npos);
  EXPECT_NE(message_of(write_temp("f.toml", "[run]\nsteps = 1.5\n")).find("must be an integer"), std::string::npos);
}

TEST(DemScene, ThreeDDefaultsFollowThePaper) {
  const Scene s = load_scene(write_temp("g.toml", "[scene]\ndim = \"3d\"\n"));
  EXPECT_EQ(s.grains.E_pa, 1.0e7);
  EXPECT_EQ(s.run.dt_s, 3e-5);
  EXPECT_DOUBLE_EQ(s.width_m, 10 * s.grains.d_m);
}

TEST(DemScene, QuickFidelityIn2DKeepsThePapersContacts) {
  Scene paper = load_scene(scenes / "jump-2d-h10.toml");
  Scene quick = paper;
  apply_fidelity(quick, "quick");
  EXPECT_DOUBLE_EQ(binary_contact_time_s(quick), binary_contact_time_s(paper));
  EXPECT_DOUBLE_EQ(quick.run.dt_s, paper.run.dt_s);
  EXPECT_EQ(quick.run.settle_steps, paper.run.settle_steps);
  EXPECT_DOUBLE_EQ(quick.steady.drift_window_s, std::min(paper.steady.drift_window_s, 1.5));
  EXPECT_THROW(apply_fidelity(quick, "ultra"), InputError);
}

TEST(DemScene, QuickFidelityIn3DUsesThePapers2DStiffness) {
  Scene paper = load_scene(write_temp("q3.toml", "[scene]\nkind = \"standing_jump\"\ndim = \"3d\"\n[run]\nsettle_steps = 30000\n"));
  Scene quick = paper;
  apply_fidelity(quick, "quick");
  EXPECT_DOUBLE_EQ(quick.grains.E_pa, 1.0e6);  // sec. 2.1: the paper's 2-D E
  EXPECT_NEAR(binary_contact_time_s(quick) / binary_contact_time_s(paper), std::sqrt(10.0), 1e-12);
  EXPECT_NEAR(quick.run.dt_s / paper.run.dt_s, std::sqrt(10.0), 1e-12);
  EXPECT_NEAR(quick.run.settle_steps * quick.run.dt_s, paper.run.settle_steps * paper.run.dt_s, quick.run.dt_s);
  EXPECT_DOUBLE_EQ(quick.chute_length_m, paper.chute_length_m);
  EXPECT_DOUBLE_EQ(quick.width_m, 5 * quick.grains.d_m);
}

TEST(DemScene, ContactTimeAndTimeStepCheck) {
  Scene s = load_scene(scenes / "uniform-chute-2d.toml");
  // smallest pair: r = 0.017 m, m_eff = m/2; t_c = pi / (w0 sqrt(1 - beta^2))
  const double r = 0.02 * 0.85, m = 2500 * 4.0 / 3.0 * 3.14159265358979 * r * r * r;
  const double beta = damping_ratio(s.grains);
  const double tc = 3.14159265358979 / (std::sqrt(2e4 / (0.5 * m)) * std::sqrt(1 - beta * beta));
  EXPECT_NEAR(binary_contact_time_s(s), tc, 1e-9);
  EXPECT_NO_THROW(check_time_step(s));
  s.run.dt_s = 1e-3;
  try {
    check_time_step(s);
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("0.001 s"), std::string::npos) << m;
    EXPECT_NE(m.find("binary contact time"), std::string::npos) << m;
  }
}

TEST(DemGrains, LatticeIsJitteredWithinBoundsWithoutOverlap) {
  const Scene s = load_scene(scenes / "uniform-chute-2d.toml");
  const GrainState g = make_lattice_grains(s);
  ASSERT_EQ(g.size(), 2000u);
  for (std::size_t i = 0; i < g.size(); ++i) {
    EXPECT_GE(g.r[i], 0.02 * 0.85 - 1e-15);
    EXPECT_LE(g.r[i], 0.02 * 1.15 + 1e-15);
    const int col = static_cast<int>(i % 80), row = static_cast<int>(i / 80);
    EXPECT_LE(std::fabs(g.x[i] - (col + 0.5) * 0.05), 0.002 + 1e-15);
    EXPECT_LE(std::fabs(g.z[i] - (0.03 + row * 0.05)), 0.002 + 1e-15);
    EXPECT_EQ(g.y[i], 0.0);
  }
  // same seed, same grains; another seed, other grains
  EXPECT_EQ(make_lattice_grains(s).x, g.x);
  Scene s2 = s;
  s2.init.seed = 2;
  EXPECT_NE(make_lattice_grains(s2).x, g.x);
}

TEST(DemGrains, CsvRoundTripIsExact) {
  const Scene s = load_scene(scenes / "uniform-chute-2d.toml");
  const GrainState g = make_lattice_grains(s);
  const fs::path p = fs::temp_directory_path() / "granjump-dem-grains.csv";
  write_grains_csv(g, p);
  const GrainState h = read_grains_csv(p);
  EXPECT_EQ(h.x, g.x);
  EXPECT_EQ(h.vz, g.vz);
  EXPECT_EQ(h.r, g.r);
  EXPECT_EQ(h.id, g.id);
}

// A cell must be wholly a finite number: trailing text ("0.02m") is an error naming file, line and cell.
TEST(DemGrains, CsvCellWithTrailingTextIsAnError) {
  const fs::path p = fs::temp_directory_path() / "granjump-dem-grains-junk.csv";
  std::ofstream(p) << "id,r,x,z,vx,vz,wy\n0,0.02m,1,0.5,0,0,0\n";
  try {
    (void)read_grains_csv(p);
    FAIL() << "accepted '0.02m'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: '0.02m' is not a finite number"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace granjump::dem
