#include "granjump/validation/case_set.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <tuple>

#include "granjump/core/errors.h"
#include "granjump/dem/scene.h"
#include "granjump/dem/simulate.h"

using namespace granjump;

// The shipped case set meets issue 6, item 1, and follows the rules its header states.
TEST(CaseSet, ShippedIndexSpansThePapersSpace) {
  const auto cases = read_case_index(default_case_index());
  int n2 = 0, n3 = 0;
  std::set<double> H, d;
  double mu_b_min = 1, mu_b_max = 0;
  std::map<std::pair<Dimension, ExpectedRegime>, int> regimes;
  std::map<std::tuple<Dimension, double, double, double, double>, std::set<double>> mu_b_groups;
  for (const auto& c : cases) {
    (c.dim == Dimension::two_d ? n2 : n3)++;
    H.insert(c.H_over_d), d.insert(c.d_m);
    mu_b_min = std::min(mu_b_min, c.mu_b), mu_b_max = std::max(mu_b_max, c.mu_b);
    EXPECT_LE(c.mu_b / c.mu, 1.0) << c.name;
    // A decelerating flow (mu_b > tan zeta) must still reach the mid-chute jump: it leaves the gate at about
    // 4 m/s, and u^2 > 2 g cos(zeta) (mu_b - tan zeta) x with x = 75 d = 3 m gives mu_b - tan(zeta) < 0.3.
    EXPECT_GT(c.driving_excess(), -0.3) << c.name << ": mu_b - tan(zeta) >= 0.3, the flow would stop before the jump";
    EXPECT_EQ(c.expected_regime, regime_by_parameters(c.driving_excess())) << c.name;
    ++regimes[{c.dim, c.expected_regime}];
    mu_b_groups[{c.dim, c.slope_deg, c.mu, c.H_over_d, c.d_m}].insert(c.mu_b);
    EXPECT_FALSE(c.why.empty());
  }
  EXPECT_GE(n2, 12);
  EXPECT_GE(n3, 4);
  EXPECT_EQ(H, (std::set<double>{10, 15, 20}));
  EXPECT_GE(d.size(), 2u);
  EXPECT_LE(mu_b_min, 0.1);  // plug-like end
  EXPECT_GE(mu_b_max, 0.5);  // sheared end
  for (Dimension dim : {Dimension::two_d, Dimension::three_d}) {
    EXPECT_GE(regimes[std::make_pair(dim, ExpectedRegime::near_critical)], 1) << to_string(dim);
    EXPECT_GE(regimes[std::make_pair(dim, ExpectedRegime::steep)], 1) << to_string(dim);
    int long_groups = 0;
    for (const auto& [key, values] : mu_b_groups)
      if (std::get<0>(key) == dim && values.size() >= 3) ++long_groups;
    EXPECT_GE(long_groups, 1) << "no mu_b series of 3 or more in " << to_string(dim);
  }
  EXPECT_GE(regimes[std::make_pair(Dimension::two_d, ExpectedRegime::near_critical)], 2);
  EXPECT_GE(regimes[std::make_pair(Dimension::two_d, ExpectedRegime::steep)], 2);
}

TEST(CaseSet, RegimeRuleByHand) {
  // tan(24 deg) = 0.4452: mu_b 0.40 leaves 0.045 (near-critical), 0.05 leaves 0.395 (moderate).
  EXPECT_EQ(regime_by_parameters(std::tan(24 * M_PI / 180) - 0.40), ExpectedRegime::near_critical);
  EXPECT_EQ(regime_by_parameters(std::tan(24 * M_PI / 180) - 0.05), ExpectedRegime::moderate);
  EXPECT_EQ(regime_by_parameters(std::tan(35 * M_PI / 180) - 0.05), ExpectedRegime::steep);  // 0.650
}

TEST(CaseSet, RejectsCasesOutsideThePapersRanges) {
  const auto p = std::filesystem::temp_directory_path() / "gj_index.toml";
  const std::string head = "format = \"granjump-validation-index-1\"\n";
  const std::string good = "[[case]]\nname='a'\ndim='2d'\nslope_deg=24.0\nmu_b=0.24\nmu=0.54\nH_over_d=10\n"
                           "d_m=0.04\nexpected_regime='moderate'\nwhy='x'\n";
  auto error = [&](const std::string& text) {
    std::ofstream(p) << text;
    try {
      read_case_index(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error(head + good), "");
  EXPECT_NE(error(head + good + good).find("case name 'a' appears twice"), std::string::npos);
  std::string bad = good;
  bad.replace(bad.find("mu=0.54"), 7, "mu=0.20");
  EXPECT_NE(error(head + bad).find("key 'mu' = 0.2: out of range"), std::string::npos);
  bad = good;
  bad.replace(bad.find("mu_b=0.24"), 9, "mu_b=0.60");
  EXPECT_NE(error(head + bad).find("mu_b/mu = 1.11"), std::string::npos);
  bad = good;
  bad.replace(bad.find("H_over_d=10"), 11, "H_over_d=12");
  EXPECT_NE(error(head + bad).find("expected 10, 15 or 20"), std::string::npos);
  bad = good;
  bad.replace(bad.find("why='x'\n"), 8, "");
  EXPECT_NE(error(head + bad).find("key 'why' is missing"), std::string::npos);
  EXPECT_NE(error(good).find("key 'format'"), std::string::npos);
  EXPECT_EQ(error(head + good + "drift_max_over_d = 8.0\n"), "");
  EXPECT_NE(error(head + good + "drift_max_over_d = 0.5\n").find("'drift_max_over_d' = 0.5: expected a number 1 .. 20"),
            std::string::npos);
  EXPECT_NE(error(head + good + "drift_max_over_d = 'x'\n").find("(not a number)"), std::string::npos);
}

TEST(CaseSet, FidelityOfTheCommittedResultsFromDefaultsOrTheCase) {
  const auto p = std::filesystem::temp_directory_path() / "gj_index_fid.toml";
  const std::string head = "format = \"granjump-validation-index-1\"\n[defaults]\nfidelity_3d = 'medium'\n";
  const std::string c2 = "[[case]]\nname='a'\ndim='2d'\nslope_deg=24.0\nmu_b=0.24\nmu=0.54\nH_over_d=10\n"
                         "d_m=0.04\nexpected_regime='moderate'\nwhy='x'\n";
  std::string c3 = c2;
  c3.replace(c3.find("name='a'"), 8, "name='b'");
  c3.replace(c3.find("dim='2d'"), 8, "dim='3d'");
  std::string c4 = c3 + "fidelity='paper'\n";
  c4.replace(c4.find("name='b'"), 8, "name='c'");
  std::ofstream(p) << head + c2 + c3 + c4;
  const auto cases = read_case_index(p);
  ASSERT_EQ(cases.size(), 3u);
  EXPECT_EQ(cases[0].fidelity, "quick");   // no fidelity_2d: quick
  EXPECT_EQ(cases[1].fidelity, "medium");  // defaults.fidelity_3d
  EXPECT_EQ(cases[2].fidelity, "paper");   // the case's own key wins
  std::ofstream(p) << head + c2 + "fidelity='fast'\n";
  try {
    read_case_index(p);
    ADD_FAILURE() << "fidelity 'fast' accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fidelity 'fast'"), std::string::npos) << e.what();
  }
  // the shipped index: 2-D results at paper fidelity, 3-D at quick (manuals/validation.md)
  for (const auto& c : read_case_index(default_case_index()))
    EXPECT_EQ(c.fidelity, c.dim == Dimension::two_d ? "paper" : "quick") << c.name;
}

// Every case has its scene (data/validation/make_scenes.py), the scene loads, carries the index's
// parameters, and its time step passes the DEM's contact-time check at every fidelity.
TEST(CaseSet, EveryCaseHasAMatchingScene) {
  for (const auto& c : read_case_index(default_case_index())) {
    ASSERT_TRUE(std::filesystem::exists(c.scene)) << c.scene;
    const dem::Scene s = dem::load_scene(c.scene);
    EXPECT_EQ(s.kind, dem::SceneKind::standing_jump) << c.name;
    EXPECT_EQ(s.dim, c.dim) << c.name;
    EXPECT_EQ(s.fidelity, "paper") << c.name;
    EXPECT_DOUBLE_EQ(s.slope_deg, c.slope_deg) << c.name;
    EXPECT_DOUBLE_EQ(s.mu_b, c.mu_b) << c.name;
    EXPECT_DOUBLE_EQ(s.grains.mu, c.mu) << c.name;
    EXPECT_DOUBLE_EQ(s.grains.d_m, c.d_m) << c.name;
    EXPECT_NEAR(s.reservoir.gate_opening_m / c.d_m, c.H_over_d, 1e-9) << c.name;
    EXPECT_NEAR(s.chute_length_m / c.d_m, 150, 1e-9) << c.name;
    EXPECT_DOUBLE_EQ(s.steady.drift_max_over_d, c.drift_max_over_d) << c.name;
    if (c.dim == Dimension::three_d) {
      EXPECT_NEAR(s.width_m / c.d_m, 10, 1e-9) << c.name;
    }
    for (const char* level : {"paper", "medium", "quick"}) {
      const dem::Scene f = dem::load_scene(c.scene, level);
      EXPECT_NO_THROW(dem::check_time_step(f)) << c.name << " at " << level;
    }
  }
}
