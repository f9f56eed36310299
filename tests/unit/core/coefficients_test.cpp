#include "granjump/core/coefficients.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <toml++/toml.h>

#include "granjump/core/errors.h"

using namespace granjump;

// The provisional sets follow the written rule in their files: recompute it from [rule].
TEST(Coefficients, ProvisionalSetsFollowTheirRule) {
  for (Dimension dim : {Dimension::two_d, Dimension::three_d}) {
    const ScalingCoefficients c = load_coefficients("provisional", dim);
    EXPECT_TRUE(c.provisional);
    const auto t = toml::parse_file((data_directory() / "coefficients" /
                                     (std::string("provisional-") + to_string(dim) + ".toml")).string());
    const double plateau = *t["rule"]["plateau_length_over_d"].value<double>();
    const double lo = *t["rule"]["length_over_h_3d_min"].value<double>();
    const double hi = *t["rule"]["length_over_h_3d_max"].value<double>();
    const double frac = *t["rule"]["phi_ref_fraction_of_rcp"].value<double>();
    EXPECT_EQ(plateau, 50.0);  // sec. 3.2
    EXPECT_EQ(lo, 6.0);        // sec. 4.3
    EXPECT_EQ(hi, 15.0);
    EXPECT_EQ(*t["rule"]["random_close_packing"].value<double>(), random_close_packing(dim));
    const double h_ref = plateau / std::sqrt(lo * hi);
    const double phi_ref = frac * random_close_packing(dim);
    const double gamma = plateau / (std::pow(phi_ref, 0.6) * std::pow(h_ref, 0.4));
    const double beta = std::pow(h_ref / phi_ref, 0.1);
    EXPECT_NEAR(c.gamma, gamma, 1e-5);
    EXPECT_NEAR(c.beta, beta, 1e-5);
    EXPECT_NEAR(c.alpha, gamma / beta, 1e-5);
    EXPECT_NEAR(c.gamma_log_sd, std::hypot(0.2 * std::log(hi / lo), 0.3 * std::log(2.0)), 1e-5);
  }
}

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}
}  // namespace

TEST(Coefficients, RejectsInconsistentGamma) {
  const auto f = write_temp("gj_bad_gamma.toml",
                            "name='x'\ndim='2d'\nstatus='calibrated'\nalpha=10.0\nbeta=2.0\ngamma=25.0\n"
                            "[provenance]\nsummary='test'\n");
  try {
    load_coefficients(f, Dimension::two_d);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("alpha beta"), std::string::npos) << e.what();
  }
}

TEST(Coefficients, RejectsWrongDimensionMissingKeyAndUnknownSet) {
  const auto f = write_temp("gj_dim.toml", "name='x'\ndim='3d'\nstatus='calibrated'\nalpha=10.0\nbeta=2.0\n"
                                           "gamma=20.0\n[provenance]\nsummary='t'\n");
  EXPECT_THROW(load_coefficients(f, Dimension::two_d), InputError);
  const auto g = write_temp("gj_missing.toml", "name='x'\ndim='2d'\nstatus='calibrated'\nalpha=10.0\ngamma=20.0\n");
  try {
    load_coefficients(g, Dimension::two_d);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'beta'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_coefficients("no-such-set", Dimension::two_d), InputError);
}
