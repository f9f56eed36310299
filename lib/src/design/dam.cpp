#include "../core/toml_input.h"
#include "granjump/design/dam.h"

#include <cctype>
#include <cmath>
#include <utility>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "granjump/core/errors.h"
#include "granjump/core/flow.h"

namespace granjump {

const std::vector<DesignField>& design_fields() {
  static const std::vector<DesignField> fields = {
      {"h", "m", "incoming flow thickness at the jump start", &DesignCase::h},
      {"u", "m/s", "incoming depth-averaged speed", &DesignCase::u},
      {"phi", "-", "incoming depth-averaged volume fraction (areal in 2-D)", &DesignCase::phi},
      {"slope_deg", "deg", "slope angle zeta", &DesignCase::slope_deg},
      {"d", "m", "mean grain diameter", &DesignCase::d},
      {"phi_down", "-", "volume fraction behind the jump (default: random close packing)", &DesignCase::phi_down},
      {"mu_b", "-", "basal friction coefficient of the chute", &DesignCase::mu_b},
      {"mu_eff", "-", "effective basal friction over the jump (default mu_b)", &DesignCase::mu_eff},
      {"mu", "-", "interparticle friction coefficient (range checks only)", &DesignCase::mu},
      {"k", "-", "earth-pressure coefficient (default 1)", &DesignCase::k},
      {"rho_p", "kg/m^3", "grain material density (default 2500)", &DesignCase::rho_p},
      {"snow_depth", "m", "snow cover / deposit depth at the dam (default 0)", &DesignCase::snow_depth},
      {"freeboard", "m", "freeboard added to every criterion (default 0)", &DesignCase::freeboard},
      {"runup_lambda", "-", "energy-loss factor of the run-up criterion, >= 1 (default 1)",
       &DesignCase::runup_lambda},
  };
  return fields;
}

const DesignField& bulk_density_field() {
  static const DesignField f{"rho_bulk", "kg/m^3",
                             "bulk density of the incoming flow, rho = phi rho_p (instead of rho_p, or of phi)",
                             &DesignCase::rho_bulk};
  return f;
}

DesignCase read_case_file(const std::filesystem::path& file) {
  const toml::table t = granjump::detail::parse_toml_input(file, "--case");
  DesignCase c;
  const std::string where = file.string();
  for (const auto& [key_node, node] : t) {
    const std::string key(key_node.str());
    if (key == "dim" || key == "coefficients" || key == "closure") {
      const auto s = node.value<std::string>();
      if (!s || !node.is_string())
        throw InputError(fmt::format("{}: key '{}' must be a string", where, key));
      (key == "dim" ? c.dim : key == "closure" ? c.closure : c.coefficients) = *s;
      c.origin[key] = where;
      continue;
    }
    const DesignField* field = nullptr;
    for (const auto& f : design_fields())
      if (key == f.key) field = &f;
    if (key == bulk_density_field().key) field = &bulk_density_field();
    if (!field) {
      std::string known = "dim, coefficients, closure";
      for (const auto& f : design_fields()) known += fmt::format(", {}", f.key);
      known += fmt::format(", {}", bulk_density_field().key);
      throw InputError(fmt::format("{}: unknown key '{}'; known keys: {}", where, key, known));
    }
    if (!node.is_number())
      throw InputError(fmt::format("{}: key '{}' must be a number ({}), got a {}", where, key, field->unit,
                                   toml::impl::node_type_friendly_names[static_cast<int>(node.type())]));
    c.*(field->member) = node.value<double>();
    c.origin[key] = where;
  }
  return c;
}

void overlay(DesignCase& base, const DesignCase& over) {
  auto take = [&](const DesignField& f) {
    if (over.*(f.member)) {
      base.*(f.member) = over.*(f.member);
      base.origin[f.key] = over.origin.count(f.key) ? over.origin.at(f.key) : "";
    }
  };
  for (const auto& f : design_fields()) take(f);
  take(bulk_density_field());
  if (over.dim) base.dim = over.dim, base.origin["dim"] = over.origin.count("dim") ? over.origin.at("dim") : "";
  if (over.coefficients)
    base.coefficients = over.coefficients,
    base.origin["coefficients"] = over.origin.count("coefficients") ? over.origin.at("coefficients") : "";
  if (over.closure)
    base.closure = over.closure, base.origin["closure"] = over.origin.count("closure") ? over.origin.at("closure") : "";
}

namespace {

std::string origin_of(const DesignCase& c, const std::string& key) {
  auto it = c.origin.find(key);
  return it == c.origin.end() || it->second.empty() ? "" : fmt::format(" ({})", it->second);
}

const DesignField& field(const char* key) {
  for (const auto& f : design_fields())
    if (std::string(key) == f.key) return f;
  if (std::string(key) == bulk_density_field().key) return bulk_density_field();
  throw std::logic_error(key);
}

// A field that must be set, finite and satisfy `ok`; `range` says what is expected.
template <class Pred>
double checked(const DesignCase& c, const char* key, std::optional<double> fallback, Pred ok, const char* range) {
  const DesignField& f = field(key);
  const std::optional<double>& v = c.*(f.member);
  if (!v) {
    if (fallback) return *fallback;
    throw InputError(fmt::format("missing input '{}' [{}] ({}): set it in the case file or with --{}", key, f.unit,
                                 f.meaning, std::string(key) == "slope_deg" ? "slope-deg" : key));
  }
  if (!std::isfinite(*v) || !ok(*v))
    throw InputError(fmt::format("{}{} = {} {}: out of range, expected {}", key, origin_of(c, key), *v, f.unit, range));
  return *v;
}

}  // namespace

DesignInput resolve_design_input(const DesignCase& c) {
  DesignInput in;
  std::string dim = c.dim.value_or("3d");
  for (auto& ch : dim) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));  // "3D" is "3d"
  if (dim == "2d") in.dim = Dimension::two_d;
  else if (dim == "3d") in.dim = Dimension::three_d;
  else throw InputError(fmt::format("dim{} = '{}': expected '2d' or '3d'", origin_of(c, "dim"), dim));
  in.coefficients = c.coefficients.value_or(default_coefficient_set());
  in.closure = c.closure.value_or("");
  if (!in.closure.empty() && in.closure != "measured" && in.closure != "paper")
    throw InputError(fmt::format("closure{} = '{}': expected 'measured' (the coefficient set's closure calibrated on "
                                 "measured momentum budgets) or 'paper' (mu_eff = mu_b, k = 1, trapezoid hold-up)",
                                 origin_of(c, "closure"), in.closure));

  ChainInput& x = in.chain;
  x.h_m = checked(c, "h", {}, chain_input_range::h, "h > 0 m");
  x.u_m_s = checked(c, "u", {}, chain_input_range::u, "u > 0 m/s (flow down the slope)");
  // Bulk density rho = phi rho_p (theory.md sec. 3: rho_1 = phi rho_p): with rho_bulk, phi or rho_p follows.
  const std::optional<double> bulk =
      c.rho_bulk ? std::optional(checked(c, "rho_bulk", {}, chain_input_range::rho_p, "rho_bulk > 0 kg/m^3"))
                 : std::nullopt;
  in.rho_bulk_kg_m3 = bulk;
  if (bulk && !c.phi && !c.rho_p)
    throw InputError(
        fmt::format("rho_bulk{} = {} kg/m^3 alone does not give phi: rho_bulk = phi rho_p; set phi "
                    "(then rho_p = rho_bulk/phi) or rho_p (then phi = rho_bulk/rho_p)",
                    origin_of(c, "rho_bulk"), *bulk));
  if (bulk && !c.phi) {
    x.rho_p_kg_m3 = checked(c, "rho_p", {}, chain_input_range::rho_p, "rho_p > 0 kg/m^3");
    x.phi = *bulk / x.rho_p_kg_m3;
    if (!chain_input_range::phi(x.phi))
      throw InputError(
          fmt::format("phi = rho_bulk / rho_p = {} / {} = {:.6g} (rho_bulk{}, rho_p{}): out of range, "
                      "expected 0 < phi < 1 (a bulk density below the grain density)",
                      *bulk, x.rho_p_kg_m3, x.phi, origin_of(c, "rho_bulk"), origin_of(c, "rho_p")));
    in.density_relation = fmt::format("phi = rho_bulk / rho_p = {:g} / {:g} = {:.6g}", *bulk, x.rho_p_kg_m3, x.phi);
  } else {
    x.phi = checked(c, "phi", {}, chain_input_range::phi, "0 < phi < 1");
  }
  in.slope_deg = checked(c, "slope_deg", {}, chain_input_range::slope_deg, "0 < slope_deg < 90");
  x.slope_rad = degrees_to_radians(in.slope_deg);
  x.d_m = checked(c, "d", {}, [&](double v) { return chain_input_range::d(v, x.h_m); },
                  "0 < d < h (a flow at least one grain thick)");
  in.phi_down_defaulted = !c.phi_down;
  const double phi = x.phi;
  x.phi_down = checked(c, "phi_down", random_close_packing(in.dim), [&](double v) { return chain_input_range::phi_down(v, phi); },
                       "phi <= phi_down < 1 (the jump compacts the flow)");
  if (x.phi_down < phi)
    throw InputError(fmt::format("phi{} = {}: exceeds the default phi_down = {} (random close packing, sec. 2.2); "
                                 "expected phi < phi_down, or set phi_down",
                                 origin_of(c, "phi"), phi, x.phi_down));
  if (c.mu_b) in.mu_b = checked(c, "mu_b", {}, chain_input_range::friction, "mu_b >= 0");
  in.mu_eff_defaulted = !c.mu_eff;
  if (!c.mu_eff && !c.mu_b)
    throw InputError("missing input 'mu_b' (basal friction coefficient): set mu_b, or mu_eff for the jump directly");
  x.mu_eff = c.mu_eff ? checked(c, "mu_eff", {}, chain_input_range::friction, "mu_eff >= 0") : *in.mu_b;
  if (c.mu) in.mu = checked(c, "mu", {}, [](double v) { return v > 0; }, "mu > 0");
  x.k = checked(c, "k", 1.0, chain_input_range::k, "k > 0");
  in.k_defaulted = !c.k;
  if (bulk && c.phi && !c.rho_p) {
    x.rho_p_kg_m3 = *bulk / x.phi;
    in.density_relation =
        fmt::format("rho_p = rho_bulk / phi = {:g} / {:g} = {:.6g} kg/m^3", *bulk, x.phi, x.rho_p_kg_m3);
  } else if (!bulk || c.phi) {
    x.rho_p_kg_m3 = checked(c, "rho_p", 2500.0, chain_input_range::rho_p, "rho_p > 0 kg/m^3");
  }
  if (bulk && c.phi && c.rho_p) {
    if (std::fabs(x.phi * x.rho_p_kg_m3 - *bulk) > 1e-3 * *bulk)
      throw InputError(
          fmt::format("rho_bulk{} = {} kg/m^3 but phi{} x rho_p{} = {} x {} = {:.6g} kg/m^3: the three "
                      "must satisfy rho_bulk = phi rho_p (to 0.1 %); give two of them",
                      origin_of(c, "rho_bulk"), *bulk, origin_of(c, "phi"), origin_of(c, "rho_p"), x.phi, x.rho_p_kg_m3,
                      x.phi * x.rho_p_kg_m3));
    in.density_relation =
        fmt::format("rho_bulk = phi rho_p: {:g} = {:g} x {:g} (consistent to 0.1 %)", *bulk, x.phi, x.rho_p_kg_m3);
  }
  x.snow_depth_m = checked(c, "snow_depth", 0.0, chain_input_range::allowance, "snow_depth >= 0 m");
  x.freeboard_m = checked(c, "freeboard", 0.0, chain_input_range::allowance, "freeboard >= 0 m");
  // lambda of the run-up height u^2/(2 g lambda), the traditional criterion of the EU guideline for avalanche
  // dams (Johannesson et al. 2009, EUR 23339): energy dissipated in the impact and run-up; any lambda >= 1.
  x.runup_lambda = checked(c, "runup_lambda", 1.0, chain_input_range::runup_lambda,
                           "runup_lambda >= 1 (1 = no energy loss, an upper bound)");
  return in;
}

std::vector<std::string> studied_range_warnings(const DesignInput& in) {
  std::vector<std::string> w;
  auto outside = [&](const char* name, double v, double lo, double hi, const char* unit) {
    if (v < lo || v > hi)
      w.push_back(fmt::format("{} = {:g}{} is outside the paper's studied range {:g}-{:g}{} (sec. 2.1): "
                              "the prediction is an extrapolation",
                              name, v, unit, lo, hi, unit));
  };
  outside("slope_deg", in.slope_deg, 8.5, 48.0, " deg");
  outside("d", in.chain.d_m, 0.02, 0.06, " m");
  if (in.mu_b) outside("mu_b", *in.mu_b, 0.0315, 0.72, "");
  if (in.mu) outside("mu", *in.mu, 0.25, 0.72, "");
  if (in.mu_b && in.mu && *in.mu_b > *in.mu)
    w.push_back(fmt::format("mu_b/mu = {:.3g} > 1: the paper studied mu_b/mu <= 1 only (sec. 2.1)", *in.mu_b / *in.mu));
  return w;
}

namespace {

// The input whose magnitude is the most extreme (farthest from 1 in decades): the one to name when an
// intermediate value overflows.
std::pair<const char*, double> most_extreme_input(const ChainInput& x) {
  const std::pair<const char*, double> candidates[] = {{"h", x.h_m},
                                                       {"u", x.u_m_s},
                                                       {"d", x.d_m},
                                                       {"rho_p", x.rho_p_kg_m3},
                                                       {"k", x.k},
                                                       {"snow_depth", x.snow_depth_m},
                                                       {"freeboard", x.freeboard_m},
                                                       {"mu_eff", x.mu_eff}};
  std::pair<const char*, double> worst = candidates[0];
  double decades = -1;
  for (const auto& c : candidates)
    if (c.second > 0 && std::fabs(std::log10(c.second)) > decades) worst = c, decades = std::fabs(std::log10(c.second));
  return worst;
}

}  // namespace

std::vector<std::string> domain_warnings(const DesignInput& in, const ChainOutput& o, const ScalingCoefficients& c) {
  const CoefficientDomain& d = c.domain;
  if (!d.recorded())
    return {
        fmt::format("coefficient set '{}' records no calibrated domain ([domain] in {}): whether this case lies "
                    "inside the cases it was fitted on is unknown",
                    c.name, c.source_file)};
  const ChainInput& x = in.chain;
  std::string outside;
  auto check = [&](const char* name, const ValueRange& r, double v) {
    if (!r.contains(v))
      outside += fmt::format("{}{} = {:.4g} not in [{:g}, {:g}]", outside.empty() ? "" : "; ", name, v, r.lo, r.hi);
  };
  check("F", d.froude, o.froude);
  check("h/d", d.h_over_d, x.h_m / x.d_m);
  check("phi", d.phi, x.phi);
  check("slope_deg", d.zeta_deg, in.slope_deg);
  check(in.mu_b ? "mu_b" : "mu_eff", d.mu_b, in.mu_b.value_or(x.mu_eff));
  if (o.jump_formed()) check("L/h", d.length_over_h, o.length_over_h);
  if (outside.empty()) return {};
  return {
      fmt::format("outside the calibrated domain of coefficient set '{}' ([domain] of {}): {}; the set is "
                  "extrapolated there",
                  c.name, c.source_file, outside)};
}

ChainCoefficients chain_coefficients(const DesignInput& in, const ScalingCoefficients& c) {
  ChainCoefficients chain{c.alpha, c.beta, c.gamma};
  if (in.closure == "paper") return chain;
  if (!c.closure.active) {
    if (in.closure == "measured")
      throw InputError(fmt::format("closure = 'measured': coefficient set '{}' ({}) has no measured closure "
                                   "([closure]); use closure = 'paper' or a set that has one",
                                   c.name, c.source_file));
    return chain;
  }
  for (const auto& [given, key] : {std::pair{!in.mu_eff_defaulted, "mu_eff"}, std::pair{!in.k_defaulted, "k"}})
    if (given)
      throw InputError(fmt::format(
          "{} is an input of the paper's closure only: coefficient set '{}' carries the measured closure '{}', "
          "which computes the jump's friction and earth pressures from mu_b and F; remove {}, or set closure = "
          "'paper' (--closure paper) to use it",
          key, c.name, c.closure_record ? c.closure_record->name : "measured", key));
  chain.closure = c.closure;
  return chain;
}

std::string closure_description(const ChainCoefficients& chain, const ScalingCoefficients& c) {
  if (!chain.closure.active || !c.closure_record)
    return c.closure_record ? fmt::format("paper's (mu_eff = mu_b unless given, k = 1, trapezoid hold-up), "
                                          "asked for; the set's measured closure '{}' has h2 error median {:.1f} %, "
                                          "p90 {:.1f} % ({})",
                                          c.closure_record->name, 100 * c.closure_record->h2_median_abs,
                                          100 * c.closure_record->h2_p90_abs, c.closure_record->h2_error_method)
                            : "paper's (mu_eff = mu_b unless given, k = 1, trapezoid hold-up); its h2 error "
                              "is not measured for this coefficient set";
  const ClosureRecord& r = *c.closure_record;
  return fmt::format("'{}' (measured momentum budgets, {} cases, F {:g}-{:g}): h2 error median {:.1f} %, "
                     "p90 {:.1f} %, max {:.1f} %, {} of {} refused ({})",
                     r.name, r.cases, chain.closure.froude_lo, chain.closure.froude_hi, 100 * r.h2_median_abs,
                     100 * r.h2_p90_abs, 100 * r.h2_max_abs, r.h2_refused, r.h2_cases, r.h2_error_method);
}

std::string closure_summary(const ChainCoefficients& chain, const ScalingCoefficients& c) {
  return "closure: " + closure_description(chain, c);
}

DesignResult size_dam(const DesignInput& input, const ScalingCoefficients& coefficients) {
  DesignResult r;
  r.input = input;
  r.coefficients = coefficients;
  r.chain = chain_coefficients(input, coefficients);
  r.closure = closure_summary(r.chain, coefficients);
  const ChainStatus status = evaluate_chain(input.chain, r.chain, r.out);
  const ChainOutput& o = r.out;
  const ChainInput& x = input.chain;
  if (status == ChainStatus::not_representable) {
    // Inputs far outside physical magnitudes (u ~ 1e155 m/s, h ~ 1e300 m) overflow double precision
    // somewhere in the chain (Fr^2, the cubic, loads ~ rho g h^2): an input error, not physics.
    const auto [key, value] = most_extreme_input(x);
    const DesignField& f = field(key);
    throw InputError(
        fmt::format("{} = {:g} {}: the intermediate {} exceeds {:g}, not representable in double "
                    "precision (inputs h = {:g} m, u = {:g} m/s, d = {:g} m, rho_p = {:g} kg/m^3); "
                    "expected physical magnitudes",
                    key, value, f.unit, o.unrepresentable ? o.unrepresentable : "an intermediate value",
                    representable_limit, x.h_m, x.u_m_s, x.d_m, x.rho_p_kg_m3));
  }
  const BalanceInput bal = balance_input(x, o);
  if (status == ChainStatus::subcritical)
    r.jump_absent_reason = fmt::format(
        "no standing jump: incoming flow is subcritical, F = {:.6g} <= 1 "
        "(F = u/sqrt(g h phi cos zeta), eq. 2.2; a jump needs F > 1)",
        o.froude);
  else {
    r.root_choice = explain_root_choice(bal, o.balance);
    if (status != ChainStatus::ok)
      r.jump_absent_reason = fmt::format(
          "no standing jump balances: augmented Belanger with F = {:.6g}, L/h = {:.6g}, "
          "lambda = {:.6g}, R = {:.6g}, k = {:g}: {}",
          o.froude, o.length_over_h, o.lambda, o.density_ratio, x.k, r.root_choice);
  }
  r.warnings = studied_range_warnings(input);
  for (auto& w : domain_warnings(input, o, coefficients)) r.warnings.push_back(std::move(w));
  if (const MeasuredClosure& mc = r.chain.closure;
      mc.active && o.froude_minus_one > 0 && (o.froude < mc.froude_lo || o.froude > mc.froude_hi))
    r.warnings.push_back(fmt::format("F = {:.4g} is outside the measured closure's calibrated range F {:g}-{:g}: its "
                                     "factors are held at their values at F = {:g}",
                                     o.froude, mc.froude_lo, mc.froude_hi,
                                     o.froude < mc.froude_lo ? mc.froude_lo : mc.froude_hi));
  if (coefficients.provisional)
    r.warnings.push_back(fmt::format("coefficients '{}' are PROVISIONAL: derived from facts the paper states, not "
                                     "fitted to simulations ({}); treat L and the heights as indicative",
                                     coefficients.name, coefficients.source_file));
  if (o.near_critical)
    r.warnings.push_back(fmt::format(
        "F = {:.6g} is near critical (1 < F < {:g}, below the smallest F at which granjump's DEM holds a standing "
        "jump): L/h is held at its value at F = {:g} instead of following the 1/(F - 1) divergence of (4.4){} "
        "(manuals/theory.md, \"Near F = 1\")",
        o.froude, near_critical_froude, near_critical_froude,
        o.jump_formed() ? fmt::format(", and h2/h = {:.5g} is interpolated linearly in F between 1 (F = 1) and the "
                                      "balance's root {:.5g} at F = {:g}",
                                      o.height_ratio, o.near_critical_height_ratio, near_critical_froude)
                        : fmt::format(", and the balance has no physical root at F = {:g}", near_critical_froude)));
  if (!o.jump_formed()) return r;  // the jump's own range checks do not apply
  if (input.dim == Dimension::two_d && o.length_over_h > 25)
    r.warnings.push_back(fmt::format("L/h = {:.3g} > 25: in 2-D the paper's predictions are not good above 25 "
                                     "(sec. 4.3)", o.length_over_h));
  if (input.dim == Dimension::three_d && (o.length_over_h < 6 || o.length_over_h > 15))
    r.warnings.push_back(fmt::format("L/h = {:.3g} is outside the 3-D range the paper measured, about 6-15 (sec. 4.3)",
                                     o.length_over_h));
  if (o.froude_classic <= 1)
    r.warnings.push_back(fmt::format("Fr = {:.4g} <= 1: the classic Belanger relation (incompressible) has no jump "
                                     "here; its height ratio {:.4g} is shown for comparison only",
                                     o.froude_classic, o.height_ratio_classic));
  if (o.balance.condition_number > 1e6)
    r.warnings.push_back(fmt::format("the balance root is ill-conditioned (condition number {:.3g}): H is sensitive "
                                     "to the inputs",
                                     o.balance.condition_number));
  return r;
}

}  // namespace granjump
