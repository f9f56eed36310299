// The inflow boundary of a standing_jump scene ([inflow], dem/standing_jump.h): the scene keys, the exact mass
// flux, mass conservation through the chute, the template's held mean speed and the template cache.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include "granjump/core/errors.h"
#include "granjump/dem/grains.h"
#include "granjump/dem/scene.h"
#include "granjump/dem/standing_jump.h"
#include "scene_files.h"

namespace granjump::dem {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

const fs::path example = fs::path(GRANJUMP_SOURCE_DIR) / "examples/scenes/inflow-2d.toml";

std::string message_of(const std::string& name, const std::string& text) {
  return testing::message_of(testing::write_temp("inflow-" + name, text));
}

TEST(DemInflow, SceneKeysAreCheckedAndNameTheirRange) {
  const std::string sj = "[scene]\nkind = \"standing_jump\"\n[chute]\nlength_m = 4.0\n";
  EXPECT_NE(message_of("a.toml", sj + "[inflow]\nthickness_m = 0.2\n[reservoir]\nwidth_m = 0.6\n").find("not both"),
            std::string::npos);
  EXPECT_NE(message_of("b.toml", "[scene]\nkind = \"periodic_chute\"\n[inflow]\nthickness_m = 0.2\n")
                .find("[inflow] is for scene.kind = 'standing_jump'"),
            std::string::npos);
  const std::string m = message_of("c.toml", sj + "[inflow]\npacking = 0.95\n");
  EXPECT_NE(m.find("'inflow.packing' = 0.95"), std::string::npos) << m;
  EXPECT_NE(m.find("<= 0.9"), std::string::npos) << m;
  EXPECT_NE(message_of("d.toml", sj + "[inflow]\nthickness_m = 0.01\n").find("thinner than one grain"),
            std::string::npos);
  EXPECT_NE(message_of("e.toml", "[scene]\nkind = \"standing_jump\"\n[chute]\nlength_m = 0.5\n[inflow]\n")
                .find("leaves no chute beyond the inflow's kinematic zone"),
            std::string::npos);
  EXPECT_NE(message_of("f.toml", sj + "[inflow]\nspeed = 3\n").find("unknown key 'inflow.speed'"), std::string::npos);
  EXPECT_NE(message_of("g.toml", sj + "[inflow]\ndeposit_height_m = 0.01\n").find("expected 0 (no deposit) or at least one grain diameter"),
            std::string::npos);
  const Scene s = load_scene(example);
  EXPECT_TRUE(s.inflow.enabled);
  EXPECT_DOUBLE_EQ(chute_start_m(s), 4 * 0.04);  // the kinematic zone's end
}

Scene short_run() {
  Scene s = load_scene(example);
  s.output.snapshot_dir.clear(), s.output.snapshots = 0, s.output.flux_csv.clear();
  s.steady.max_time_s = 3.0;  // the front has not reached the outlet yet: a timeout verdict, all the mass in the chute
  return s;
}

TEST(DemInflow, EnteringMassFluxIsExactAndConserved) {
  const fs::path cache = fs::temp_directory_path() / "granjump-inflow-cache";
  fs::remove_all(cache);
  RunOptions ro;
  ro.threads = 1;
  ro.cache_dir = cache;
  const Scene s = short_run();
  const StandingJumpResult r = run_standing_jump(s, ro);
  ASSERT_TRUE(r.inflow.enabled);
  EXPECT_FALSE(r.inflow.template_cached);
  // target from the inputs: phi h (area of disks per length) x the sphere mass per disk area, rho (4/3) r
  // <r^3>/<r^2> (radii r (1 + s U), U uniform on [-1, 1]), times u; the template matches it to one grain
  const double rm = 0.02, sp = 0.15, rho = 2500, phi = 0.58, h = 0.21, u = 3.2;
  const double mass_per_area = rho * 4.0 / 3.0 * rm * (1 + sp * sp) / (1 + sp * sp / 3);
  const double expected_kg_s = phi * h * mass_per_area * u;
  EXPECT_NEAR(r.inflow.target_kg_s, expected_kg_s, 0.03 * expected_kg_s)  // (the radii drawn, not their mean)
      << "template " << r.inflow.template_grains << " grains over " << r.inflow.template_length_m << " m";
  // the mass that entered is the template's mass per length times the tape's travel: within one template grain
  const double travel = u * r.inflow.injection_time_s;
  const double grain_kg = rho * 4.0 / 3.0 * kPi * std::pow(rm * (1 + sp), 3);
  EXPECT_NEAR(r.inflow.injected_kg, r.inflow.target_kg_s / u * travel, grain_kg);
  EXPECT_NEAR(r.inflow.injected_kg_s(), r.inflow.target_kg_s, 0.01 * r.inflow.target_kg_s);
  // conservation: what entered is in the chute or went through the outlet
  double out_kg = 0;
  for (const auto& f : r.history) out_kg += f.q2_kg_s * (s.steady.flux_every_steps * s.run.dt_s);
  EXPECT_EQ(r.verdict, JumpVerdict::timeout);
  EXPECT_GT(r.grains_end, 100u);
  EXPECT_GT(r.inflow.released_kg, 0.5 * r.inflow.injected_kg);  // most have left the kinematic zone
  EXPECT_LE(r.inflow.released_kg, r.inflow.injected_kg);
  EXPECT_EQ(static_cast<std::size_t>(r.inflow.injected_grains), r.grains_end) << "no grain left the chute by 3 s";
  EXPECT_EQ(out_kg, 0.0);

  // the cached template: its mass-weighted mean speed is u, and a second run from it is the same run
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(cache)) {
    ++files;
    const GrainState t = read_grains_csv(e.path());
    double m = 0, p = 0;
    for (std::size_t i = 0; i < t.size(); ++i) m += t.r[i] * t.r[i] * t.r[i], p += t.r[i] * t.r[i] * t.r[i] * t.vx[i];
    EXPECT_NEAR(p / m, u, 1e-12);
    EXPECT_EQ(t.size(), r.inflow.template_grains);
  }
  EXPECT_EQ(files, 1u);
  const StandingJumpResult again = run_standing_jump(s, ro);
  EXPECT_TRUE(again.inflow.template_cached);
  EXPECT_EQ(again.inflow.injected_kg, r.inflow.injected_kg);
  EXPECT_EQ(again.grains_end, r.grains_end);
  EXPECT_EQ(again.history.back().jump_x_m, r.history.back().jump_x_m);
  fs::remove_all(cache);
}

// deposit_height_m: the chute starts as the jump it should hold and the outlet opens at once. The example's numbers
// by hand: held position x_hold = 0.16 + 0.4 x 4.84 = 2.096 m; the deposit lattice from x_hold + d = 2.136 m to the
// outlet less r_max (5 - 0.023 m): floor(2.841 / 0.047) = 60 columns, rows up to 0.4 m from z = 0.03 m:
// floor(0.37 / 0.047) + 1 = 8, so 480 grains at rest; the flow from x_enter = r_max to x_hold holds
// phi h (x_hold - x_enter) / (pi r^2 (1 + s^2/3)) grains (the template matches phi h within 3 %).
TEST(DemInflow, PrefilledChuteStartsAsTheJumpWithTheOutletOpen) {
  RunOptions ro;
  ro.threads = 1;
  ro.cache_dir = fs::temp_directory_path() / "granjump-inflow-cache-prefill";
  Scene s = short_run();
  s.inflow.deposit_height_m = 0.4;
  s.steady.max_time_s = 1.0;
  const StandingJumpResult r = run_standing_jump(s, ro);
  EXPECT_EQ(r.outlet_open_time_s, 0.0);
  ASSERT_FALSE(r.history.empty());
  EXPECT_EQ(r.history.front().phase, "control");
  const double rm = 0.02, sp = 0.15, x_enter = rm * (1 + sp), x_hold = 0.16 + 0.4 * 4.84;
  const double flow = 0.58 * 0.21 * (x_hold - x_enter) / (kPi * rm * rm * (1 + sp * sp / 3));
  // the first sample: the prefill plus the images that entered in its 30 steps (u t = 0.029 m: about 3 grains)
  EXPECT_NEAR(static_cast<double>(r.history.front().grains), 480 + flow + 3, 0.03 * flow + 4) << "flow " << flow;
  // the prefill is not counted as entered: the entered mass is still the tape's travel times the template's mass
  const double grain_kg = 2500 * 4.0 / 3.0 * kPi * std::pow(rm * (1 + sp), 3);
  EXPECT_NEAR(r.inflow.injected_kg, r.inflow.target_kg_s * r.inflow.injection_time_s, grain_kg);
  fs::remove_all(ro.cache_dir);
}

// scene_toml is written beside the key registry: every registered key of a standing-jump scene is in its text
// (the other feed's table aside), so a key added to the registry and forgotten here fails this test.
TEST(DemScene, SceneTomlWritesEveryRegisteredKey) {
  const Scene inflow = load_scene(example);
  const Scene reservoir = load_scene(fs::path(GRANJUMP_SOURCE_DIR) / "examples/scenes/jump-2d-h10.toml");
  for (const Scene* sc : {&inflow, &reservoir}) {
    const std::string text = scene_toml(*sc);
    std::string table;
    std::set<std::string> written;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      if (line.size() > 2 && line.front() == '[') table = line.substr(1, line.find(']') - 1);
      else if (const auto eq = line.find(" = "); eq != std::string::npos && line.front() != '#')
        written.insert(table + "." + line.substr(0, eq));
    }
    const std::string other = sc->inflow.enabled ? "reservoir." : "inflow.";
    std::size_t checked = 0;
    for (const std::string& key : scene_key_names()) {
      if (key.rfind(other, 0) == 0) continue;
      ++checked;
      if (key == "grains.kn_n_m" || key == "grains.E_pa") {  // alternatives: the stiffness as k_n or as E
        EXPECT_TRUE(written.count("grains.kn_n_m") + written.count("grains.E_pa") == 1) << key;
        continue;
      }
      EXPECT_TRUE(written.count(key)) << key << " is registered but scene_toml does not write it";
    }
    EXPECT_GT(checked, 50u);
  }
}

TEST(DemScene, SceneTomlReadsBackToTheSameScene) {
  // scene_toml (the scenes validate --design builds, written to run-K/scene.toml): load -> write -> load -> write
  // gives the same text, for a periodic chute, a reservoir standing jump and an inflow one, 2-D and 3-D
  auto body = [](const std::string& t) { return t.substr(t.find('\n') + 1); };  // (line 1 names the source)
  for (const char* f : {"uniform-chute-2d.toml", "uniform-chute-3d.toml", "jump-2d-h10.toml", "inflow-2d.toml"}) {
    const Scene a = load_scene(fs::path(GRANJUMP_SOURCE_DIR) / "examples/scenes" / f);
    const std::string ta = scene_toml(a);
    const fs::path p = fs::temp_directory_path() / (std::string("granjump-roundtrip-") + f);
    std::ofstream(p) << ta;
    const Scene b = load_scene(p);
    EXPECT_EQ(body(scene_toml(b)), body(ta)) << f;
    EXPECT_EQ(b.grains.E_pa, a.grains.E_pa) << f;
    EXPECT_EQ(b.inflow.enabled, a.inflow.enabled) << f;
    EXPECT_EQ(b.run.dt_s, a.run.dt_s) << f;
  }
}

}  // namespace
}  // namespace granjump::dem
