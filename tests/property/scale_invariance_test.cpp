// Scale invariance (issue 8): the chain depends on lengths only through ratios and on speeds only
// through Froude numbers. Scaling every length by s and every speed by sqrt(s) (Froude similarity,
// e.g. a laboratory chute vs the full-scale slope) must leave F, L/h, H and the root choice unchanged,
// and scale the lengths by s and the loads (N/m = rho g length^2) by s^2, over 1e-30 <= s <= 1e30.
// The same dimensionless flow expressed in different length units (m, mm, km; s = 1e-3, 1e3) is the
// same case.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "granjump/core/constants.h"
#include "granjump/core/flow.h"
#include "granjump/design/chain.h"

using namespace granjump;

namespace {
constexpr ChainCoefficients kCoef{33.808164, 1.289377, 43.591483};

ChainInput scaled(ChainInput in, double s) {
  in.h_m *= s, in.d_m *= s, in.snow_depth_m *= s, in.freeboard_m *= s;
  in.u_m_s *= std::sqrt(s);
  return in;
}

void expect_rel(double a, double b, double tol, const char* what, double s) {
  EXPECT_LE(std::fabs(a - b), tol * std::fabs(b)) << what << " at scale " << s << ": " << a << " vs " << b;
}
}  // namespace

TEST(Property, FroudeSimilarityLeavesRatiosUnchanged) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(0, 1);
  int solved = 0;
  for (int i = 0; i < 300; ++i) {
    ChainInput base;
    base.h_m = 0.1 + 3 * U(rng), base.phi = 0.1 + 0.6 * U(rng);
    base.slope_rad = degrees_to_radians(5 + 45 * U(rng));
    base.d_m = base.h_m * (0.005 + 0.3 * U(rng)), base.phi_down = 0.83, base.mu_eff = 0.7 * U(rng);
    base.snow_depth_m = U(rng), base.freeboard_m = U(rng), base.runup_lambda = 1 + U(rng);
    base.u_m_s = std::sqrt(gravity_m_s2 * base.h_m * base.phi * std::cos(base.slope_rad)) * (1 + 20 * U(rng) * U(rng));
    ChainOutput ref;
    const ChainStatus st = evaluate_chain(base, kCoef, ref);
    if (st == ChainStatus::ok) ++solved;
    for (double s : {1e-30, 1e-3, 0.3048 /* feet */, 1e3, 1e30}) {
      ChainOutput out;
      ASSERT_EQ(evaluate_chain(scaled(base, s), kCoef, out), st) << "scale " << s;
      expect_rel(out.froude, ref.froude, 1e-14, "F", s);
      expect_rel(out.froude_minus_one, ref.froude_minus_one, 1e-12, "F - 1", s);
      expect_rel(out.length_over_h, ref.length_over_h, 1e-12, "L/h", s);
      expect_rel(out.length_m, ref.length_m * s, 1e-12, "L", s);
      if (st != ChainStatus::ok) continue;
      expect_rel(out.height_ratio, ref.height_ratio, 1e-12, "H", s);
      EXPECT_EQ(out.balance.chosen_index, ref.balance.chosen_index);
      expect_rel(out.downstream_height_m, ref.downstream_height_m * s, 1e-12, "h2", s);
      expect_rel(out.downstream_velocity_m_s, ref.downstream_velocity_m_s * std::sqrt(s), 1e-12, "u2", s);
      expect_rel(out.required_height_m, ref.required_height_m * s, 1e-12, "dam height", s);
      EXPECT_EQ(out.governing, ref.governing);
      expect_rel(out.load_per_width_n_m, ref.load_per_width_n_m * s * s, 1e-12, "load", s);
    }
  }
  EXPECT_GT(solved, 100);
}
