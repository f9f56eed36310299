// Reading a sweep spec (TOML): every input of `granjump size` as a number or a distribution table.
#include <toml++/toml.h>

#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <fmt/format.h>
#include <set>

#include "../core/toml_input.h"
#include "granjump/core/errors.h"
#include "granjump/design/dam.h"
#include "granjump/uncertainty/sweep.h"

namespace granjump {

const SpecInput* SweepSpec::find(const std::string& key) const {
  for (const auto& in : inputs)
    if (in.key == key) return &in;
  return nullptr;
}

std::vector<std::string> sweep_spec_keys() {
  std::vector<std::string> keys{"dim", "coefficients", "closure"};
  for (const auto& f : design_fields()) keys.emplace_back(f.key);
  keys.emplace_back("gamma");
  keys.emplace_back("correlation");
  keys.emplace_back("sweep");
  return keys;
}

namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

double number(const toml::node& node, const std::string& where) {
  if (!node.is_number()) throw InputError(fmt::format("{}: expected a number", where));
  const double v = *node.value<double>();
  if (!std::isfinite(v)) throw InputError(fmt::format("{}: expected a finite number, got {}", where, v));
  return v;
}

// A distribution table, e.g. { dist = "normal", mean = 14, sd = 2, min = 5 }.
Distribution read_distribution(const toml::table& t, const std::string& where) {
  const auto name = t["dist"].value<std::string>();
  if (!name)
    throw InputError(fmt::format("{}: a distribution table needs dist = \"normal\" | \"lognormal\" | \"uniform\" | "
                                 "\"triangular\" | \"pert\"",
                                 where));
  static const std::map<std::string, std::vector<std::string>> allowed = {
      {"normal", {"mean", "sd", "min", "max"}},
      {"lognormal", {"median", "sigma", "mean", "cv", "min", "max"}},
      {"uniform", {"min", "max"}},
      {"triangular", {"min", "mode", "max"}},
      {"pert", {"min", "mode", "max"}}};
  const auto it = allowed.find(*name);
  if (it == allowed.end())
    throw InputError(fmt::format("{}: dist = '{}': expected normal, lognormal, uniform, triangular or pert", where, *name));
  std::map<std::string, double> p;
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (key == "dist") continue;
    if (std::find(it->second.begin(), it->second.end(), key) == it->second.end())
      throw InputError(fmt::format("{}: unknown parameter '{}' for dist = '{}'; expected {}", where, key, *name,
                                   join(it->second)));
    p[key] = number(v, fmt::format("{}.{}", where, key));
  }
  auto need = [&](const char* key) {
    if (!p.count(key)) throw InputError(fmt::format("{}: dist = '{}' needs '{}'", where, *name, key));
    return p.at(key);
  };
  const double inf = std::numeric_limits<double>::infinity();
  Distribution d;
  if (*name == "normal") d = Distribution::normal(need("mean"), need("sd"));
  else if (*name == "lognormal") {
    const bool by_median = p.count("median") || p.count("sigma");
    const bool by_mean = p.count("mean") || p.count("cv");
    if (by_median == by_mean)
      throw InputError(fmt::format("{}: dist = 'lognormal' needs either median and sigma (of ln x) or mean and cv",
                                   where));
    d = by_median ? Distribution::lognormal_median(need("median"), need("sigma"))
                  : Distribution::lognormal_mean_cv(need("mean"), need("cv"));
  } else if (*name == "uniform") d = Distribution::uniform(need("min"), need("max"));
  else if (*name == "triangular") d = Distribution::triangular(need("min"), need("mode"), need("max"));
  else d = Distribution::pert(need("min"), need("mode"), need("max"));
  if ((*name == "normal" || *name == "lognormal") && (p.count("min") || p.count("max"))) {
    d.validate(where);
    d = d.truncate(p.count("min") ? p.at("min") : -inf, p.count("max") ? p.at("max") : inf);
  }
  d.validate(where);
  return d;
}

}  // namespace

SweepSpec read_sweep_spec(const std::filesystem::path& file) {
  const toml::table t = granjump::detail::parse_toml_input(file, "--spec");
  SweepSpec s;
  s.source = file.string();
  const std::string f = file.string();
  const auto keys = sweep_spec_keys();
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    if (std::find(keys.begin(), keys.end(), key) == keys.end())
      throw InputError(fmt::format("{}: unknown key '{}'; known keys: {}", f, key, join(keys)));
  }
  if (auto dim = t["dim"]) {
    if (!dim.is_string()) throw InputError(fmt::format("{}: key 'dim' must be a string, \"2d\" or \"3d\"", f));
    s.dim = *dim.value<std::string>();
    for (auto& ch : s.dim) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));  // "3D" is "3d"
    if (s.dim != "2d" && s.dim != "3d") throw InputError(fmt::format("{}: dim = '{}': expected '2d' or '3d'", f, s.dim));
  }
  if (auto c = t["coefficients"]) {
    if (!c.is_string()) throw InputError(fmt::format("{}: key 'coefficients' must be a string", f));
    s.coefficients = *c.value<std::string>();
  }
  if (auto c = t["closure"]) {
    if (!c.is_string()) throw InputError(fmt::format("{}: key 'closure' must be a string, \"measured\" or \"paper\"", f));
    s.closure = *c.value<std::string>();
    if (s.closure != "measured" && s.closure != "paper")
      throw InputError(fmt::format("{}: closure = '{}': expected 'measured' (the coefficient set's closure calibrated "
                                   "on measured momentum budgets) or 'paper'", f, s.closure));
  }
  auto read_input = [&](const std::string& key, const std::string& unit) {
    const toml::node* node = t.get(key);
    if (!node) return;
    const std::string where = fmt::format("{}: key '{}'", f, key);
    SpecInput in{key, unit, {}, {}};
    if (node->is_number()) {
      in.dist = Distribution::constant(number(*node, where));
    } else if (node->is_table()) {
      in.dist = read_distribution(*node->as_table(), where);
    } else if (key == "gamma" && node->is_string() && *node->value<std::string>() == "calibrated") {
      s.gamma_calibrated = true;  // resolved against the coefficient set by the model
    } else {
      throw InputError(fmt::format("{}: expected a number [{}] or a distribution table such as "
                                   "{{ dist = \"normal\", mean = 1, sd = 0.1 }}{}",
                                   where, unit, key == "gamma" ? " or \"calibrated\"" : ""));
    }
    in.text = s.gamma_calibrated && key == "gamma" ? "calibrated" : in.dist.describe();
    s.inputs.push_back(in);
  };
  for (const auto& fld : design_fields()) {
    if (std::string(fld.key) == "mu") {  // range checks of `size` only: a number, not sampled
      if (const toml::node* node = t.get("mu")) {
        number(*node, fmt::format("{}: key 'mu' (interparticle friction; range checks only, not sampled)", f));
      }
      continue;
    }
    read_input(fld.key, fld.unit);
  }
  read_input("gamma", "-");

  if (const toml::node* node = t.get("correlation")) {
    const toml::array* arr = node->as_array();
    if (!arr)
      throw InputError(fmt::format("{}: key 'correlation' must be an array of tables "
                                   "[[correlation]] between = [\"h\", \"u\"], rank = 0.5",
                                   f));
    std::set<std::pair<std::string, std::string>> seen;
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const std::string where = fmt::format("{}: correlation[{}]", f, i);
      const toml::table* ct = arr->get(i)->as_table();
      if (!ct) throw InputError(fmt::format("{}: expected a table with 'between' and 'rank'", where));
      for (const auto& [k, v] : *ct)
        if (k.str() != "between" && k.str() != "rank")
          throw InputError(fmt::format("{}: unknown key '{}'; expected 'between' and 'rank'", where, k.str()));
      const toml::array* between = (*ct)["between"].as_array();
      if (!between || between->size() != 2 || !between->get(0)->is_string() || !between->get(1)->is_string())
        throw InputError(fmt::format("{}: 'between' must be two input names, e.g. [\"h\", \"u\"]", where));
      SpecCorrelation c;
      c.a = *between->get(0)->value<std::string>();
      c.b = *between->get(1)->value<std::string>();
      const toml::node* rank = ct->get("rank");
      if (!rank) throw InputError(fmt::format("{}: missing 'rank' (Spearman rank correlation, -1 < rank < 1)", where));
      c.rank = number(*rank, where + ".rank");
      if (!(c.rank > -1 && c.rank < 1))
        throw InputError(fmt::format("{}.rank = {}: expected -1 < rank < 1", where, c.rank));
      if (c.a == c.b) throw InputError(fmt::format("{}: an input cannot be correlated with itself ('{}')", where, c.a));
      for (const auto& name : {c.a, c.b}) {
        const SpecInput* in = s.find(name);
        if (!in) throw InputError(fmt::format("{}: '{}' is not an input of this spec", where, name));
        if (in->dist.is_fixed() && !(name == "gamma" && s.gamma_calibrated))
          throw InputError(fmt::format("{}: '{}' is fixed; only uncertain inputs can be correlated", where, name));
      }
      const auto pair = std::minmax(c.a, c.b);
      if (!seen.insert(pair).second)
        throw InputError(fmt::format("{}: the pair ({}, {}) is given twice", where, pair.first, pair.second));
      s.correlations.push_back(c);
    }
  }

  if (const toml::node* node = t.get("sweep")) {
    const toml::table* st = node->as_table();
    if (!st) throw InputError(fmt::format("{}: key 'sweep' must be a table", f));
    const std::vector<std::string> known{"method", "sequence", "samples", "seed", "replicates", "quantiles",
                                         "confidence", "dam_height"};
    for (const auto& [k, v] : *st) {
      const std::string key(k.str()), where = fmt::format("{}: sweep.{}", f, key);
      if (std::find(known.begin(), known.end(), key) == known.end())
        throw InputError(fmt::format("{}: unknown key; known keys: {}", where, join(known)));
      if (key == "method" || key == "sequence") {
        if (!v.is_string()) throw InputError(fmt::format("{}: expected a string", where));
        const std::string val = *v.value<std::string>();
        if (key == "method") parse_sampling_method(val, where), s.method = val;
        else parse_qmc_sequence(val, where), s.sequence = val;
      } else if (key == "samples" || key == "seed" || key == "replicates") {
        if (!v.is_integer() || *v.value<std::int64_t>() < 1)
          throw InputError(fmt::format("{}: expected a positive integer", where));
        const auto val = *v.value<std::int64_t>();
        if (key == "samples") s.samples = static_cast<std::size_t>(val);
        else if (key == "seed") s.seed = static_cast<std::uint64_t>(val);
        else s.replicates = static_cast<int>(val);
      } else if (key == "quantiles") {
        const toml::array* qa = v.as_array();
        if (!qa || qa->empty()) throw InputError(fmt::format("{}: expected an array of probabilities in (0, 1)", where));
        std::vector<double> q;
        for (std::size_t i = 0; i < qa->size(); ++i) {
          const double p = number(*qa->get(i), fmt::format("{}[{}]", where, i));
          if (!(p > 0 && p < 1)) throw InputError(fmt::format("{}[{}] = {}: expected 0 < p < 1", where, i, p));
          q.push_back(p);
        }
        s.quantiles = q;
      } else if (key == "confidence") {
        const double c = number(v, where);
        if (!(c > 0 && c < 1)) throw InputError(fmt::format("{} = {}: expected 0 < confidence < 1", where, c));
        s.confidence = c;
      } else {
        const double h = number(v, where);
        if (!(h > 0)) throw InputError(fmt::format("{} = {} m: expected a dam height > 0 m", where, h));
        s.dam_height_m = h;
      }
    }
  }
  return s;
}

}  // namespace granjump
