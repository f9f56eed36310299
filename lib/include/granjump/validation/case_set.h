// The validation case set (data/validation/index.toml): the standing-jump cases `granjump validate`
// re-simulates, each with its parameters (Escobar et al. 2023, sec. 2.1) and why it is in the set.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "granjump/core/constants.h"

namespace granjump {

enum class ExpectedRegime { near_critical, moderate, steep };
const char* to_string(ExpectedRegime r);

struct ValidationCase {
  std::string name;
  Dimension dim = Dimension::two_d;
  double slope_deg = 0;   // zeta
  double mu_b = 0;        // basal friction
  double mu = 0;          // grain-grain friction
  double H_over_d = 0;    // reservoir gate opening / d
  double d_m = 0;         // mean grain diameter [m]
  ExpectedRegime expected_regime = ExpectedRegime::moderate;  // by parameters, see the index header
  std::string why;
  double drift_max_over_d = 3.0;  // strict steady state: jump drift < this many d over the window (scene default 3)
  std::filesystem::path scene;  // DEM scene: key 'scene', else scenes/<name>.toml, beside the index
  std::string fidelity;  // the level of the committed results: key 'fidelity', else defaults.fidelity_2d/_3d, else quick

  // tan(zeta) - mu_b: the driving excess of a sliding flow (acceleration / (g cos zeta)).
  double driving_excess() const;
};

// The rule the index states: near_critical iff excess <= 0.08, steep iff excess >= 0.6.
ExpectedRegime regime_by_parameters(double driving_excess);

// Reads the index. Throws InputError naming the file, case and key for a missing key, a wrong type,
// a duplicate name, or a value outside the paper's studied ranges (zeta 8.5-48 deg, mu_b 0.0315-0.72,
// mu 0.25-0.72, mu_b/mu <= 1, H/d in {10, 15, 20}, d in {0.02, 0.04, 0.06} m).
std::vector<ValidationCase> read_case_index(const std::filesystem::path& file);

// The shipped index: data_directory()/validation/index.toml.
std::filesystem::path default_case_index();

}  // namespace granjump
