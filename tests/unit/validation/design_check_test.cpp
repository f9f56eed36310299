// validate --design's seed statistics (the runs themselves: cli.validate_design).
#include <gtest/gtest.h>

#include <vector>

#include "granjump/validation/design_check.h"

namespace granjump {
namespace {

TEST(DesignCheck, MeanIntervalIsTheStudentIntervalOfTheMean) {
  // 1, 2, 3, 4: mean 2.5, sd sqrt(5/3) = 1.29099, standard error 0.645497, t(0.975, 3) = 3.18245 (tables):
  // half-width 2.05426
  const MeanInterval m = mean_interval({1, 2, 3, 4});
  EXPECT_EQ(m.n, 4);
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.hi - m.mean, 2.05426, 1e-5);
  EXPECT_NEAR(m.mean - m.lo, 2.05426, 1e-5);
  const MeanInterval one = mean_interval({3.7});  // one seed: no interval
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.lo, 3.7);
  EXPECT_EQ(one.hi, 3.7);
  EXPECT_EQ(mean_interval({}).n, 0);
}

}  // namespace
}  // namespace granjump
