// The design chain (design/chain.h) as a SweepModel, with per-sample validity checks.
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <vector>

#include "granjump/core/errors.h"
#include "granjump/core/flow.h"
#include "granjump/uncertainty/sweep.h"

namespace granjump {

const char* output_key(SweepOutput o) {
  switch (o) {
    case SweepOutput::length_m: return "L_m";
    case SweepOutput::length_over_h: return "L_over_h";
    case SweepOutput::downstream_height_m: return "h2_m";
    case SweepOutput::required_height_m: return "required_height_m";
    case SweepOutput::load_kn_m: return "load_kN_per_m";
  }
  return "?";
}

const char* output_label(SweepOutput o) {
  switch (o) {
    case SweepOutput::length_m: return "jump length L";
    case SweepOutput::length_over_h: return "jump length ratio L/h";
    case SweepOutput::downstream_height_m: return "height behind the jump h2";
    case SweepOutput::required_height_m: return "required dam height";
    case SweepOutput::load_kn_m: return "load on the dam per width";
  }
  return "?";
}

const char* output_unit(SweepOutput o) {
  switch (o) {
    case SweepOutput::length_over_h: return "-";
    case SweepOutput::load_kn_m: return "kN/m";
    default: return "m";
  }
}

const char* describe(SampleCause c) {
  switch (c) {
    case SampleCause::valid: return "valid";
    case SampleCause::subcritical: return "no standing jump: F <= 1 (eq. 2.2)";
    case SampleCause::no_balance_root: return "augmented Belanger balance has no root H > 1";
    case SampleCause::no_subcritical_root: return "augmented Belanger: every root H > 1 leaves a supercritical flow";
    case SampleCause::bad_h: return "non-physical input: h <= 0";
    case SampleCause::bad_u: return "non-physical input: u <= 0";
    case SampleCause::bad_phi: return "non-physical input: phi outside (0, 1)";
    case SampleCause::bad_slope: return "non-physical input: slope_deg outside (0, 90)";
    case SampleCause::bad_d: return "non-physical input: d outside (0, h)";
    case SampleCause::bad_phi_down: return "non-physical input: phi_down < phi or phi_down >= 1";
    case SampleCause::bad_mu_eff: return "non-physical input: mu_eff (or mu_b) < 0";
    case SampleCause::bad_k: return "non-physical input: k <= 0";
    case SampleCause::bad_rho_p: return "non-physical input: rho_p <= 0";
    case SampleCause::bad_snow_depth: return "non-physical input: snow_depth < 0";
    case SampleCause::bad_freeboard: return "non-physical input: freeboard < 0";
    case SampleCause::bad_runup_lambda: return "non-physical input: runup_lambda < 1";
    case SampleCause::bad_gamma: return "non-physical input: gamma <= 0";
    case SampleCause::not_representable:
      return "non-physical input: an intermediate value (Fr^2, the balance cubic, a load) is not representable in "
             "double precision";
    case SampleCause::count: break;
  }
  return "?";
}

bool has_output(SampleCause c, SweepOutput o) {
  if (c == SampleCause::valid) return true;
  return is_no_jump(c) && (o == SweepOutput::required_height_m || o == SweepOutput::load_kn_m);
}

namespace {

// The ranges of resolve_design_input (design/dam.cpp), from their one definition (design/chain.h).
SampleCause check(const ChainInput& x, double gamma) {
  namespace r = chain_input_range;
  if (!r::h(x.h_m)) return SampleCause::bad_h;
  if (!r::u(x.u_m_s)) return SampleCause::bad_u;
  if (!r::phi(x.phi)) return SampleCause::bad_phi;
  if (!r::slope_rad(x.slope_rad)) return SampleCause::bad_slope;
  if (!r::d(x.d_m, x.h_m)) return SampleCause::bad_d;
  if (!r::phi_down(x.phi_down, x.phi)) return SampleCause::bad_phi_down;
  if (!r::friction(x.mu_eff)) return SampleCause::bad_mu_eff;
  if (!r::k(x.k)) return SampleCause::bad_k;
  if (!r::rho_p(x.rho_p_kg_m3)) return SampleCause::bad_rho_p;
  if (!r::allowance(x.snow_depth_m)) return SampleCause::bad_snow_depth;
  if (!r::allowance(x.freeboard_m)) return SampleCause::bad_freeboard;
  if (!r::runup_lambda(x.runup_lambda)) return SampleCause::bad_runup_lambda;
  if (!(gamma > 0)) return SampleCause::bad_gamma;
  return SampleCause::valid;
}

}  // namespace

ChainSweepModel::ChainSweepModel(const SweepSpec& spec, const ScalingCoefficients& coefficients) {
  const Dimension dim = spec.dim == "2d" ? Dimension::two_d : Dimension::three_d;
  const std::string where = spec.source.empty() ? "spec" : spec.source;
  beta_ = coefficients.beta;
  base_gamma_ = coefficients.gamma;
  domain_ = coefficients.domain;
  auto fixed = [&](const char* key) -> std::optional<double> {
    const SpecInput* in = spec.find(key);
    if (!in || !in->dist.is_fixed() || (std::string(key) == "gamma" && spec.gamma_calibrated)) return std::nullopt;
    return in->dist.a;
  };
  for (const char* key : {"h", "u", "phi", "slope_deg", "d"})
    if (!spec.find(key))
      throw InputError(fmt::format("{}: missing input '{}': give a number or a distribution", where, key));
  if (!spec.find("mu_b") && !spec.find("mu_eff"))
    throw InputError(fmt::format("{}: missing input 'mu_b' (basal friction): give mu_b, or mu_eff for the jump", where));
  mu_eff_follows_mu_b_ = !spec.find("mu_eff");
  // The closure: the set's measured one unless the spec asks for the paper's (same rule as `size`).
  if (spec.closure == "measured" && !coefficients.closure.active)
    throw InputError(fmt::format("{}: closure = 'measured': coefficient set '{}' ({}) has no measured closure "
                                 "([closure]); use closure = 'paper' or a set that has one",
                                 where, coefficients.name, coefficients.source_file));
  if (spec.closure != "paper" && coefficients.closure.active) {
    for (const char* key : {"mu_eff", "k"})
      if (spec.find(key))
        throw InputError(fmt::format(
            "{}: {} is an input of the paper's closure only: coefficient set '{}' carries a measured closure, which "
            "computes the jump's friction and earth pressures from mu_b and F; remove {}, or set closure = 'paper'",
            where, key, coefficients.name, key));
    closure_ = coefficients.closure;
  }

  // Fixed values: checked once, with the ranges of `size`.
  auto single = [&](const char* key, double fallback, bool (*ok)(double), const char* range) {
    const std::optional<double> v = fixed(key);
    if (v && !ok(*v))
      throw InputError(fmt::format("{}: {} = {}: out of range, expected {}", where, key, *v, range));
    return v.value_or(fallback);
  };
  ChainInput& x = base_;
  namespace range = chain_input_range;
  x.h_m = single("h", 0, range::h, "h > 0 m");
  x.u_m_s = single("u", 0, range::u, "u > 0 m/s");
  x.phi = single("phi", 0, range::phi, "0 < phi < 1");
  x.slope_rad = degrees_to_radians(single("slope_deg", 0, range::slope_deg, "0 < slope_deg < 90"));
  x.d_m = single("d", 0, [](double v) { return v > 0; }, "d > 0 m");
  x.phi_down = single("phi_down", random_close_packing(dim), [](double v) { return v > 0 && v < 1; }, "0 < phi_down < 1");
  const double mu_b = single("mu_b", 0, range::friction, "mu_b >= 0");
  x.mu_eff = mu_eff_follows_mu_b_ ? mu_b : single("mu_eff", 0, range::friction, "mu_eff >= 0");
  x.k = single("k", 1.0, range::k, "k > 0");
  x.rho_p_kg_m3 = single("rho_p", 2500.0, range::rho_p, "rho_p > 0 kg/m^3");
  x.snow_depth_m = single("snow_depth", 0.0, range::allowance, "snow_depth >= 0 m");
  x.freeboard_m = single("freeboard", 0.0, range::allowance, "freeboard >= 0 m");
  x.runup_lambda = single("runup_lambda", 1.0, range::runup_lambda, "runup_lambda >= 1");
  base_gamma_ = single("gamma", coefficients.gamma, [](double v) { return v > 0; }, "gamma > 0");

  static const std::vector<std::pair<const char*, Slot>> slot_of = {
      {"h", Slot::h}, {"u", Slot::u}, {"phi", Slot::phi}, {"slope_deg", Slot::slope_deg}, {"d", Slot::d},
      {"phi_down", Slot::phi_down}, {"mu_b", Slot::mu_b}, {"mu_eff", Slot::mu_eff}, {"k", Slot::k},
      {"rho_p", Slot::rho_p}, {"snow_depth", Slot::snow_depth}, {"freeboard", Slot::freeboard},
      {"runup_lambda", Slot::runup_lambda}, {"gamma", Slot::gamma}};
  for (const auto& [key, slot] : slot_of) {
    const SpecInput* in = spec.find(key);
    if (!in) continue;
    if (std::string(key) == "gamma" && spec.gamma_calibrated) {
      if (!(coefficients.gamma_log_sd > 0))
        throw InputError(fmt::format("{}: gamma = \"calibrated\", but coefficient set '{}' states no uncertainty "
                                     "(gamma_log_sd = 0)",
                                     where, coefficients.name));
      SpecInput g = *in;
      g.dist = Distribution::lognormal_median(coefficients.gamma, coefficients.gamma_log_sd);
      g.text = fmt::format("calibrated: {} of set '{}' (alpha = gamma/beta, beta = {:g} fixed)", g.dist.describe(),
                           coefficients.name, coefficients.beta);
      uncertain_.push_back(g);
      slots_.push_back(slot);
    } else if (!in->dist.is_fixed()) {
      uncertain_.push_back(*in);
      slots_.push_back(slot);
    }
  }
  if (!spec.correlations.empty()) {
    const auto d = static_cast<Eigen::Index>(uncertain_.size());
    rank_correlation_ = Eigen::MatrixXd::Identity(d, d);
    auto index = [&](const std::string& key) {
      for (Eigen::Index i = 0; i < d; ++i)
        if (uncertain_[static_cast<std::size_t>(i)].key == key) return i;
      throw InputError(fmt::format("{}: correlation names '{}', which is not uncertain", where, key));
    };
    for (const auto& c : spec.correlations) {
      const Eigen::Index a = index(c.a), b = index(c.b);
      rank_correlation_(a, b) = rank_correlation_(b, a) = c.rank;
    }
  }
}

std::vector<Distribution> ChainSweepModel::marginals() const {
  std::vector<Distribution> m;
  for (const auto& in : uncertain_) m.push_back(in.dist);
  return m;
}

KeptStatus ChainSweepModel::kept_status(std::size_t output) const {
  KeptStatus k{};
  for (std::size_t c = 0; c < static_cast<std::size_t>(SampleCause::count); ++c)
    k[c] = has_output(static_cast<SampleCause>(c), static_cast<SweepOutput>(output));
  return k;
}

void ChainSweepModel::reset_domain_counts() const { evaluated_ = 0, outside_ = 0, near_critical_ = 0; }

ChainSweepModel::DomainCounts ChainSweepModel::domain_counts() const {
  return {evaluated_.load(), outside_.load(), near_critical_.load()};
}

void ChainSweepModel::evaluate(std::size_t n, const double* const* inputs, double* const* outputs,
                               std::uint8_t* status) const {
  evaluate_detailed(n, inputs, outputs, status, nullptr);
}

void ChainSweepModel::evaluate_detailed(std::size_t n, const double* const* inputs, double* const* outputs,
                                        std::uint8_t* status, DamCriterion* governing) const {
  const std::size_t d = slots_.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ChainOutput o;
  // The inputs of the block, assembled column by column (one dispatch on the slot per column).
  thread_local std::vector<ChainInput> xs;
  thread_local std::vector<double> gammas;
  xs.assign(n, base_);
  gammas.assign(n, base_gamma_);
  for (std::size_t j = 0; j < d; ++j) {
    const double* v = inputs[j];
    switch (slots_[j]) {
      case Slot::h: for (std::size_t i = 0; i < n; ++i) xs[i].h_m = v[i]; break;
      case Slot::u: for (std::size_t i = 0; i < n; ++i) xs[i].u_m_s = v[i]; break;
      case Slot::phi: for (std::size_t i = 0; i < n; ++i) xs[i].phi = v[i]; break;
      case Slot::slope_deg: for (std::size_t i = 0; i < n; ++i) xs[i].slope_rad = v[i] * (pi / 180.0); break;
      case Slot::d: for (std::size_t i = 0; i < n; ++i) xs[i].d_m = v[i]; break;
      case Slot::phi_down: for (std::size_t i = 0; i < n; ++i) xs[i].phi_down = v[i]; break;
      case Slot::mu_b:
        if (mu_eff_follows_mu_b_)  // mu_eff defaults to mu_b, as in `size`
          for (std::size_t i = 0; i < n; ++i) xs[i].mu_eff = v[i];
        break;
      case Slot::mu_eff: for (std::size_t i = 0; i < n; ++i) xs[i].mu_eff = v[i]; break;
      case Slot::k: for (std::size_t i = 0; i < n; ++i) xs[i].k = v[i]; break;
      case Slot::rho_p: for (std::size_t i = 0; i < n; ++i) xs[i].rho_p_kg_m3 = v[i]; break;
      case Slot::snow_depth: for (std::size_t i = 0; i < n; ++i) xs[i].snow_depth_m = v[i]; break;
      case Slot::freeboard: for (std::size_t i = 0; i < n; ++i) xs[i].freeboard_m = v[i]; break;
      case Slot::runup_lambda: for (std::size_t i = 0; i < n; ++i) xs[i].runup_lambda = v[i]; break;
      case Slot::gamma: for (std::size_t i = 0; i < n; ++i) gammas[i] = v[i]; break;
    }
  }
  std::size_t evaluated = 0, outside = 0, near_critical = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const ChainInput& x = xs[i];
    const double gamma = gammas[i];
    SampleCause cause = check(x, gamma);
    if (cause == SampleCause::valid) {
      // gamma uncertain: beta fixed, alpha = gamma / beta (gamma = alpha beta, sec. 4.2).
      switch (evaluate_chain(x, {gamma / beta_, beta_, gamma, closure_}, o, BalanceRoots::physical)) {
        case ChainStatus::ok: break;
        case ChainStatus::subcritical: cause = SampleCause::subcritical; break;
        case ChainStatus::no_balance_root: cause = SampleCause::no_balance_root; break;
        case ChainStatus::no_subcritical_root: cause = SampleCause::no_subcritical_root; break;
        case ChainStatus::not_representable:
          cause = SampleCause::not_representable;
          break;
      }
    }
    status[i] = static_cast<std::uint8_t>(cause);
    if (governing) governing[i] = o.governing;
    if (cause != SampleCause::valid && !is_no_jump(cause)) {
      for (int k = 0; k < sweep_output_count; ++k) outputs[k][i] = nan;
      continue;
    }
    ++evaluated;
    outside += !inside_domain(domain_, x, o, x.mu_eff);
    near_critical += o.near_critical;
    // Without a jump: no L, L/h, h2 (NaN, not kept); the dam sized by the remaining criteria.
    const bool jump = cause == SampleCause::valid;
    outputs[0][i] = jump ? o.length_m : nan;
    outputs[1][i] = jump ? o.length_over_h : nan;
    outputs[2][i] = jump ? o.downstream_height_m : nan;
    outputs[3][i] = o.required_height_m;
    outputs[4][i] = 1e-3 * o.load_per_width_n_m;  // N/m -> kN/m
  }
  evaluated_ += evaluated, outside_ += outside, near_critical_ += near_critical;
}

}  // namespace granjump
