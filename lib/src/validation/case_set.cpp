#include "granjump/validation/case_set.h"

#include <cmath>
#include <fmt/format.h>
#include <set>
#include <toml++/toml.h>

#include "granjump/core/coefficients.h"
#include "granjump/core/errors.h"
#include "granjump/core/flow.h"
#include "granjump/dem/scene.h"
#include "../core/toml_input.h"

namespace granjump {

namespace fs = std::filesystem;

const char* to_string(ExpectedRegime r) {
  switch (r) {
    case ExpectedRegime::near_critical: return "near_critical";
    case ExpectedRegime::moderate: return "moderate";
    case ExpectedRegime::steep: return "steep";
  }
  return "?";
}

double ValidationCase::driving_excess() const { return std::tan(degrees_to_radians(slope_deg)) - mu_b; }

ExpectedRegime regime_by_parameters(double excess) {
  if (excess <= 0.08) return ExpectedRegime::near_critical;
  if (excess >= 0.6) return ExpectedRegime::steep;
  return ExpectedRegime::moderate;
}

fs::path default_case_index() { return data_directory() / "validation" / "index.toml"; }

namespace {

double number(const toml::table& t, const char* key, const fs::path& file, const std::string& name, double lo,
              double hi) {
  const auto v = t[key].value<double>();
  if (!v) throw InputError(fmt::format("{}: case '{}': missing or non-numeric key '{}'", file.string(), name, key));
  if (!(*v >= lo && *v <= hi))
    throw InputError(fmt::format("{}: case '{}': key '{}' = {}: out of range, expected {} .. {} (the paper's studied "
                                 "range, sec. 2.1)", file.string(), name, key, *v, lo, hi));
  return *v;
}

}  // namespace

std::vector<ValidationCase> read_case_index(const fs::path& file) {
  if (!fs::exists(file)) throw InputError(fmt::format("case index '{}': no such file", file.string()));
  const toml::table t = detail::parse_toml_input(file, "--index");
  if (t["format"].value_or(std::string{}) != "granjump-validation-index-1")
    throw InputError(fmt::format("{}: key 'format' must be \"granjump-validation-index-1\"", file.string()));
  const toml::array* cases = t["case"].as_array();
  if (!cases || cases->empty()) throw InputError(fmt::format("{}: no [[case]] entries", file.string()));
  std::vector<ValidationCase> out;
  std::set<std::string> names;
  for (const auto& node : *cases) {
    const toml::table* c = node.as_table();
    if (!c) throw InputError(fmt::format("{}: every [[case]] must be a table", file.string()));
    ValidationCase v;
    v.name = (*c)["name"].value_or(std::string{});
    if (v.name.empty()) throw InputError(fmt::format("{}: a [[case]] has no 'name'", file.string()));
    if (!names.insert(v.name).second)
      throw InputError(fmt::format("{}: case name '{}' appears twice", file.string(), v.name));
    const std::string dim = (*c)["dim"].value_or(std::string{});
    if (dim != "2d" && dim != "3d")
      throw InputError(fmt::format("{}: case '{}': key 'dim' = '{}', expected 2d or 3d", file.string(), v.name, dim));
    v.dim = dim == "2d" ? Dimension::two_d : Dimension::three_d;
    v.slope_deg = number(*c, "slope_deg", file, v.name, 8.5, 48);
    v.mu_b = number(*c, "mu_b", file, v.name, 0.0315, 0.72);
    v.mu = number(*c, "mu", file, v.name, 0.25, 0.72);
    if (v.mu_b > v.mu * (1 + 1e-12))
      throw InputError(fmt::format("{}: case '{}': mu_b/mu = {:.3g}: out of range, expected <= 1 (sec. 2.1)",
                                   file.string(), v.name, v.mu_b / v.mu));
    v.H_over_d = number(*c, "H_over_d", file, v.name, 10, 20);
    if (v.H_over_d != 10 && v.H_over_d != 15 && v.H_over_d != 20)
      throw InputError(fmt::format("{}: case '{}': key 'H_over_d' = {}: expected 10, 15 or 20 (sec. 2.1)",
                                   file.string(), v.name, v.H_over_d));
    v.d_m = number(*c, "d_m", file, v.name, 0.02, 0.06);
    if (std::fabs(v.d_m - 0.02) > 1e-9 && std::fabs(v.d_m - 0.04) > 1e-9 && std::fabs(v.d_m - 0.06) > 1e-9)
      throw InputError(fmt::format("{}: case '{}': key 'd_m' = {}: expected 0.02, 0.04 or 0.06 m (sec. 2.1)",
                                   file.string(), v.name, v.d_m));
    const std::string regime = (*c)["expected_regime"].value_or(std::string{});
    if (regime == "near_critical") v.expected_regime = ExpectedRegime::near_critical;
    else if (regime == "moderate") v.expected_regime = ExpectedRegime::moderate;
    else if (regime == "steep") v.expected_regime = ExpectedRegime::steep;
    else
      throw InputError(fmt::format("{}: case '{}': key 'expected_regime' = '{}', expected near_critical, moderate or "
                                   "steep", file.string(), v.name, regime));
    if ((*c)["drift_max_over_d"]) {
      const auto drift = (*c)["drift_max_over_d"].value<double>();
      if (!drift || !(*drift >= 1 && *drift <= 20))
        throw InputError(fmt::format("{}: case '{}': key 'drift_max_over_d' = {}: expected a number 1 .. 20 (jump "
                                     "drift in d allowed by the strict steady state)", file.string(), v.name,
                                     drift ? fmt::format("{}", *drift) : std::string("(not a number)")));
      v.drift_max_over_d = *drift;
    }
    v.why = (*c)["why"].value_or(std::string{});
    if (v.why.empty()) throw InputError(fmt::format("{}: case '{}': key 'why' is missing (say why the case is there)",
                                                    file.string(), v.name));
    const std::string dflt = t["defaults"][dim == "2d" ? "fidelity_2d" : "fidelity_3d"].value_or(std::string("quick"));
    v.fidelity = (*c)["fidelity"].value_or(dflt);
    if (!dem::is_fidelity_level(v.fidelity))
      throw InputError(fmt::format("{}: case '{}': fidelity '{}' (key 'fidelity' or defaults.fidelity_{}): expected "
                                   "paper, medium or quick", file.string(), v.name, v.fidelity, dim));
    const auto scene = (*c)["scene"].value<std::string>();
    v.scene = file.parent_path() / (scene ? *scene : "scenes/" + v.name + ".toml");
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace granjump
