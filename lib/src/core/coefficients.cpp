#include "granjump/core/coefficients.h"

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <utility>

#include "granjump/core/errors.h"
#include "toml_input.h"

namespace granjump {

namespace fs = std::filesystem;

fs::path data_directory() {
  if (const char* env = std::getenv("GRANJUMP_DATA_DIR"); env && *env) return fs::path(env);
  const fs::path source(GRANJUMP_SOURCE_DATA_DIR);
  if (fs::exists(source / "coefficients")) return source;
  return fs::path(GRANJUMP_INSTALL_DATA_DIR);
}

std::string default_coefficient_set() { return "dem"; }  // DEM-calibrated (manuals/validation.md)

namespace {

double positive_number(const toml::table& t, const std::string& key, const fs::path& file) {
  const double v = detail::toml_number(t, key, file, "a positive number");
  if (!(v > 0))
    throw InputError(fmt::format("{}: key '{}' must be a positive finite number, got {}", file.string(), key, v));
  return v;
}

std::string required_string(const toml::table& t, const std::string& key, const fs::path& file,
                            const std::string& where = {}) {
  const auto v = detail::optional_toml_string(t, key, file, where);
  if (!v || v->empty())
    throw InputError(fmt::format("{}: missing key '{}' (a string)", file.string(), where.empty() ? key : where));
  return *v;
}

// The two numbers of an array [lo, hi] (integers read as numbers), or nothing when the node is not one.
std::optional<std::array<double, 2>> number_pair(const toml::node* node) {
  const toml::array* a = node ? node->as_array() : nullptr;
  if (!a || a->size() != 2) return std::nullopt;
  const auto lo = (*a)[0].value<double>(), hi = (*a)[1].value<double>();
  if (!lo || !hi) return std::nullopt;
  return std::array<double, 2>{*lo, *hi};
}

// [domain]: each key an array [lo, hi] of finite numbers (hi may be inf), lo <= hi.
CoefficientDomain read_domain(const toml::table& t, const fs::path& file) {
  CoefficientDomain d;
  const toml::table* dom = t["domain"].as_table();
  if (!dom) return d;
  const std::pair<const char*, ValueRange CoefficientDomain::*> keys[] = {
      {"froude", &CoefficientDomain::froude}, {"h_over_d", &CoefficientDomain::h_over_d},
      {"phi", &CoefficientDomain::phi},       {"zeta_deg", &CoefficientDomain::zeta_deg},
      {"mu_b", &CoefficientDomain::mu_b},     {"length_over_h", &CoefficientDomain::length_over_h}};
  for (const auto& [key, node] : *dom) {
    const std::string k(key.str());
    if (k == "source") {
      const auto v = node.value<std::string>();
      if (!v || !node.is_string())
        throw InputError(fmt::format("{}: key 'domain.source' must be a string", file.string()));
      d.source = *v;
      continue;
    }
    ValueRange CoefficientDomain::*member = nullptr;
    for (const auto& [name, m] : keys)
      if (k == name) member = m;
    if (!member)
      throw InputError(
          fmt::format("{}: unknown key 'domain.{}'; known: froude, h_over_d, phi, zeta_deg, mu_b, "
                      "length_over_h, source",
                      file.string(), k));
    const auto p = number_pair(&node);
    if (!p || !std::isfinite((*p)[0]) || std::isnan((*p)[1]) || !((*p)[0] <= (*p)[1]))
      throw InputError(
          fmt::format("{}: key 'domain.{}' must be [lo, hi] with finite lo <= hi (hi may be inf)", file.string(), k));
    d.*member = ValueRange{(*p)[0], (*p)[1], true};
  }
  return d;
}

// [provenance.bias]: gamma of the set's fidelity = ratio x gamma of the reference fidelity.
FidelityBias read_bias(const toml::table& b, const fs::path& file) {
  const std::string w = "provenance.bias.";
  FidelityBias f;
  if (const std::string q = required_string(b, "quantity", file, w + "quantity"); q != "gamma")
    throw InputError(fmt::format("{}: key '{}quantity' = '{}'; expected 'gamma' (the bias of the fitted gamma)",
                                 file.string(), w, q));
  f.ratio = positive_number(b, "ratio", file);
  const auto iv = number_pair(b.get("interval"));
  if (!iv)
    throw InputError(fmt::format("{}: key '{}interval' must be an array of two numbers [lo, hi]", file.string(), w));
  f.lo = (*iv)[0], f.hi = (*iv)[1];
  if (!(std::isfinite(f.lo) && std::isfinite(f.hi) && f.lo > 0 && f.lo <= f.ratio && f.ratio <= f.hi))
    throw InputError(fmt::format("{}: key '{}interval' = [{}, {}]: expected finite 0 < lo <= ratio ({}) <= hi",
                                 file.string(), w, f.lo, f.hi, f.ratio));
  f.confidence = detail::toml_number(b, "confidence", file, "the interval's level", w + "confidence");
  if (!(f.confidence > 0.5 && f.confidence < 1))
    throw InputError(fmt::format("{}: key '{}confidence' = {}: out of range, expected 0.5 < level < 1", file.string(),
                                 w, f.confidence));
  f.reference_fidelity = required_string(b, "reference_fidelity", file, w + "reference_fidelity");
  f.source = required_string(b, "source", file, w + "source");
  return f;
}

// [lo, hi] of finite numbers, lo <= value <= hi.
std::array<double, 2> interval(const toml::table& t, const std::string& key, double value, const fs::path& file,
                               const std::string& where) {
  const auto p = number_pair(t.get(key));
  if (!p || !std::isfinite((*p)[0]) || !std::isfinite((*p)[1]) || !((*p)[0] <= value && value <= (*p)[1]))
    throw InputError(fmt::format("{}: key '{}{}' must be [lo, hi] of finite numbers with lo <= {} <= hi", file.string(),
                                 where, key, value));
  return *p;
}

const toml::table& subtable(const toml::table& t, const std::string& key, const fs::path& file,
                            const std::string& where) {
  const toml::table* s = t[key].as_table();
  if (!s) throw InputError(fmt::format("{}: missing table [{}{}]", file.string(), where, key));
  return *s;
}

// [closure]: the measured closure (manuals/theory.md sec. 3), as `granjump calibrate --closure` writes it.
void read_closure(const toml::table& t, const fs::path& file, MeasuredClosure& c, ClosureRecord& r) {
  const std::string w = "closure.";
  static const char* const known[] = {"name",      "summary",           "family",    "cases",
                                      "confidence", "froude_range",     "mu_scale",  "mu_scale_interval",
                                      "mu_offset", "mu_offset_interval", "case_names", "factors",
                                      "h2_error"};
  for (const auto& [key, node] : t)
    if (std::find(std::begin(known), std::end(known), key.str()) == std::end(known))
      throw InputError(fmt::format("{}: unknown key '{}{}'; known: name, summary, family, cases, confidence, "
                                   "froude_range, mu_scale(_interval), mu_offset(_interval), case_names, factors, "
                                   "h2_error", file.string(), w, key.str()));
  r.name = required_string(t, "name", file, w + "name");
  r.summary = required_string(t, "summary", file, w + "summary");
  const double cases = detail::toml_number(t, "cases", file, "the number of calibration cases", w + "cases");
  if (!(cases >= 2 && cases == std::floor(cases)))
    throw InputError(fmt::format("{}: key '{}cases' = {}: expected a whole number >= 2", file.string(), w, cases));
  r.cases = static_cast<std::size_t>(cases);
  r.confidence = detail::toml_number(t, "confidence", file, "the intervals' level", w + "confidence");
  if (!(r.confidence > 0.5 && r.confidence < 1))
    throw InputError(fmt::format("{}: key '{}confidence' = {}: out of range, expected 0.5 < level < 1", file.string(), w,
                                 r.confidence));
  const toml::array* fr = t["froude_range"].as_array();
  const auto lo = fr && fr->size() == 2 ? (*fr)[0].value<double>() : std::nullopt;
  const auto hi = fr && fr->size() == 2 ? (*fr)[1].value<double>() : std::nullopt;
  if (!lo || !hi || !(*lo > 1) || !std::isfinite(*hi) || !(*lo < *hi))
    throw InputError(fmt::format("{}: key '{}froude_range' must be [lo, hi] with 1 < lo < hi finite", file.string(), w));
  c.froude_lo = *lo, c.froude_hi = *hi;
  r.family = detail::optional_toml_string(t, "family", file, w + "family").value_or("");
  c.mu_scale = detail::toml_number(t, "mu_scale", file, "a number", w + "mu_scale");
  if (!(c.mu_scale > 0))
    throw InputError(fmt::format("{}: key '{}mu_scale' = {}: out of range, expected > 0", file.string(), w, c.mu_scale));
  r.mu_scale_interval = interval(t, "mu_scale_interval", c.mu_scale, file, w);
  c.mu_offset = detail::optional_toml_number(t, "mu_offset", file, w + "mu_offset").value_or(0.0);
  r.mu_offset_interval = t.contains("mu_offset") ? interval(t, "mu_offset_interval", c.mu_offset, file, w)
                                                 : std::array<double, 2>{0, 0};
  const toml::table& factors = subtable(t, "factors", file, w);
  for (int i = 0; i < MeasuredClosure::factor_count; ++i) {
    const std::string name = closure_factor_name(i), wf = w + "factors." + name + ".";
    const toml::table& f = subtable(factors, name, file, w + "factors.");
    c.intercept[i] = detail::toml_number(f, "intercept", file, "a number", wf + "intercept");
    c.slope_ln_froude[i] = detail::toml_number(f, "slope_ln_F", file, "a number", wf + "slope_ln_F");
    r.intercept_interval[i] = interval(f, "intercept_interval", c.intercept[i], file, wf);
    r.slope_interval[i] = interval(f, "slope_ln_F_interval", c.slope_ln_froude[i], file, wf);
    c.curvature_ln_froude[i] = detail::optional_toml_number(f, "curvature_ln_F2", file, wf + "curvature_ln_F2").value_or(0.0);
    r.curvature_interval[i] = f.contains("curvature_ln_F2")
                                  ? interval(f, "curvature_ln_F2_interval", c.curvature_ln_froude[i], file, wf)
                                  : std::array<double, 2>{0, 0};
    if (const double v = c.factor_minimum(i); !(v > 0))
      throw InputError(fmt::format("{}: [{}factors.{}] falls to {} = {} inside froude_range: every factor must be > 0 "
                                   "there", file.string(), w, name, name, v));
  }
  const toml::table& e = subtable(t, "h2_error", file, w);
  const std::string we = w + "h2_error.";
  r.h2_error_method = required_string(e, "method", file, we + "method");
  auto count = [&](const char* key) {
    const double v = detail::toml_number(e, key, file, "a whole number", we + key);
    if (!(v >= 0 && v == std::floor(v)))
      throw InputError(fmt::format("{}: key '{}{}' = {}: expected a whole number >= 0", file.string(), we, key, v));
    return static_cast<std::size_t>(v);
  };
  r.h2_cases = count("cases"), r.h2_refused = count("refused");
  auto fraction = [&](const char* key, bool sign) {
    const double v = detail::toml_number(e, key, file, "a fraction", we + key);
    if (!std::isfinite(v) || (!sign && v < 0))
      throw InputError(fmt::format("{}: key '{}{}' = {}: expected a finite fraction{}", file.string(), we, key, v,
                                   sign ? "" : " >= 0"));
    return v;
  };
  r.h2_median_abs = fraction("median_abs", false), r.h2_p90_abs = fraction("p90_abs", false);
  r.h2_max_abs = fraction("max_abs", false), r.h2_median_signed = fraction("median_signed", true);
  c.active = true;
}

}  // namespace

bool CoefficientDomain::recorded() const {
  return froude.recorded || h_over_d.recorded || phi.recorded || zeta_deg.recorded || mu_b.recorded ||
         length_over_h.recorded;
}

double FidelityBias::log_sd() const { return std::log(hi / lo) / (2 * gsl_cdf_ugaussian_Pinv(0.5 + confidence / 2)); }

ScalingCoefficients bias_corrected(const ScalingCoefficients& c) {
  if (!c.bias) return c;
  const FidelityBias& b = *c.bias;
  ScalingCoefficients r = c;
  r.gamma = c.gamma / b.ratio;
  r.alpha = c.alpha / b.ratio;
  r.gamma_log_sd = std::hypot(c.gamma_log_sd, b.log_sd());
  r.bias.reset();
  r.correction = fmt::format(
      "gamma corrected for the set's recorded fidelity bias (its gamma is {:.4g} [{:.4g}, {:.4g}] x that of {} "
      "fidelity): gamma {:.4g} -> {:.4g}, gamma_log_sd {:.4f} -> {:.4f} (the bias's own ln-sd {:.4f} added)",
      b.ratio, b.lo, b.hi, b.reference_fidelity, c.gamma, r.gamma, c.gamma_log_sd, r.gamma_log_sd, b.log_sd());
  return r;
}

bool names_coefficient_file(const std::string& spec) {
  return spec.find('/') != std::string::npos || fs::path(spec).extension() == ".toml";
}

Dimension coefficient_file_dimension(const std::string& file) {
  if (!fs::exists(file)) throw InputError(fmt::format("--coefficients '{}': no such coefficient file", file));
  const toml::table t = detail::parse_toml_input(file, "--coefficients");
  const std::string d = detail::optional_toml_string(t, "dim", file).value_or("");
  if (d == "2d") return Dimension::two_d;
  if (d == "3d") return Dimension::three_d;
  throw InputError(fmt::format("{}: key 'dim' is '{}'; expected '2d' or '3d'", file, d));
}

ScalingCoefficients load_coefficients(const std::string& spec, Dimension dim) {
  if (spec.empty()) throw InputError("--coefficients: empty name; expected a set name or a TOML file");
  fs::path file(spec);
  const bool looks_like_file = names_coefficient_file(spec);
  if (!looks_like_file) file = data_directory() / "coefficients" / fmt::format("{}-{}.toml", spec, to_string(dim));
  if (!fs::exists(file))
    throw InputError(fmt::format("--coefficients '{}': no such coefficient {} '{}'", spec,
                                 looks_like_file ? "file" : "set, looked for", file.string()));
  const toml::table t = detail::parse_toml_input(file, "--coefficients");
  ScalingCoefficients c;
  c.source_file = looks_like_file ? spec : fmt::format("data/coefficients/{}-{}.toml", spec, to_string(dim));
  c.name = required_string(t, "name", file);
  const std::string file_dim = detail::optional_toml_string(t, "dim", file).value_or("");
  if (file_dim != to_string(dim))
    throw InputError(fmt::format("{}: key 'dim' is '{}', but a {} set was asked for", file.string(), file_dim,
                                 to_string(dim)));
  c.dim = dim;
  const std::string status = detail::optional_toml_string(t, "status", file).value_or("");
  if (status != "provisional" && status != "calibrated")
    throw InputError(fmt::format("{}: key 'status' is '{}'; expected 'provisional' or 'calibrated'",
                                 file.string(), status));
  c.provisional = status == "provisional";
  c.alpha = positive_number(t, "alpha", file);
  c.beta = positive_number(t, "beta", file);
  c.gamma = positive_number(t, "gamma", file);
  c.gamma_log_sd = detail::optional_toml_number(t, "gamma_log_sd", file).value_or(0.0);  // absent: none stated
  if (!(c.gamma_log_sd >= 0))
    throw InputError(
        fmt::format("{}: key 'gamma_log_sd' = {}: out of range, expected >= 0", file.string(), c.gamma_log_sd));
  if (std::fabs(c.gamma - c.alpha * c.beta) > 1e-3 * c.gamma)
    throw InputError(fmt::format("{}: gamma = {} but alpha*beta = {}; gamma = alpha beta (sec. 4.2) must hold",
                                 file.string(), c.gamma, c.alpha * c.beta));
  c.domain = read_domain(t, file);
  const toml::table* prov = t["provenance"].as_table();
  const auto summary = prov ? detail::optional_toml_string(*prov, "summary", file, "provenance.summary") : std::nullopt;
  if (!summary || summary->empty())
    throw InputError(fmt::format("{}: missing key 'provenance.summary' (every coefficient needs its source)",
                                 file.string()));
  c.provenance = *summary;
  if (const toml::node* b = prov->get("bias")) {
    if (!b->is_table())
      throw InputError(fmt::format("{}: 'provenance.bias' must be a table ([provenance.bias])", file.string()));
    c.bias = read_bias(*b->as_table(), file);
  }
  if (const toml::node* cl = t.get("closure")) {
    if (!cl->is_table()) throw InputError(fmt::format("{}: 'closure' must be a table ([closure])", file.string()));
    ClosureRecord r;
    read_closure(*cl->as_table(), file, c.closure, r);
    c.closure_record = std::move(r);
  }
  return c;
}

}  // namespace granjump
