#include "granjump/validation/results_table.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "../core/csv_record.h"
#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"
#include "granjump/core/flow.h"
#include "granjump/validation/closure_check.h"

namespace granjump {

namespace fs = std::filesystem;

namespace {

bool finite(double x) { return std::isfinite(x); }

// eq. (2.2), NaN-propagating.
double froude_of(const CaseResult& r) {
  if (!(finite(r.u_m_s) && finite(r.h_m) && finite(r.phi) && finite(r.zeta_deg))) return not_measured;
  return froude_mass_holdup(r.u_m_s, r.h_m, r.phi, degrees_to_radians(r.zeta_deg));
}

}  // namespace

double CaseResult::froude() const { return froude_of(*this); }

double CaseResult::froude_classic() const {  // eq. (2.1)
  if (!(finite(u_m_s) && finite(h_m) && finite(zeta_deg))) return not_measured;
  return granjump::froude_classic(u_m_s, h_m, degrees_to_radians(zeta_deg));
}

double CaseResult::froude_basal() const {  // eq. (2.3)
  if (!(finite(u_s_m_s) && finite(d_m) && finite(zeta_deg))) return not_measured;
  return granjump::froude_basal(u_s_m_s, d_m, degrees_to_radians(zeta_deg));
}

double CaseResult::length_over_h() const { return L_m / h_m; }
double CaseResult::length_over_d() const { return L_m / d_m; }
double CaseResult::slip_ratio() const { return u_s_m_s / u_m_s; }
double CaseResult::friction_ratio() const { return mu_b / mu; }
bool CaseResult::has_budget() const {
  for (double v : {budget_residual, budget_residual_se, budget_k_in, budget_k_out, budget_flux_in, budget_flux_out,
                   budget_holdup, budget_mu})
    if (!finite(v)) return false;
  return true;
}

namespace {

struct NumberColumn {
  const char* name;
  double CaseResult::*member;
  bool required;
  bool positive;  // must be > 0 when present
};

const std::vector<NumberColumn>& number_columns() {
  static const std::vector<NumberColumn> cols = {
      {"zeta_deg", &CaseResult::zeta_deg, true, false},   {"mu_b", &CaseResult::mu_b, false, true},
      {"mu", &CaseResult::mu, false, true},              {"H_over_d", &CaseResult::H_over_d, false, true},
      {"d_m", &CaseResult::d_m, true, true},             {"h_m", &CaseResult::h_m, true, true},
      {"u_m_s", &CaseResult::u_m_s, true, true},         {"phi", &CaseResult::phi, true, true},
      {"u_s_m_s", &CaseResult::u_s_m_s, false, true},    {"L_m", &CaseResult::L_m, true, true},
      {"h_star_m", &CaseResult::h_star_m, false, true},  {"u_star_m_s", &CaseResult::u_star_m_s, false, false},
      {"phi_star", &CaseResult::phi_star, false, true},  {"bagnold_r2", &CaseResult::bagnold_r2, false, false},
      {"wall_time_s", &CaseResult::wall_time_s, false, false},
      {"budget_residual", &CaseResult::budget_residual, false, false},
      {"budget_residual_se", &CaseResult::budget_residual_se, false, true},
      {"budget_k_in", &CaseResult::budget_k_in, false, true},
      {"budget_k_out", &CaseResult::budget_k_out, false, true},
      {"budget_flux_in", &CaseResult::budget_flux_in, false, true},
      {"budget_flux_out", &CaseResult::budget_flux_out, false, true},
      {"budget_holdup", &CaseResult::budget_holdup, false, true},
      {"budget_mu", &CaseResult::budget_mu, false, false}};
  return cols;
}

struct DerivedColumn {
  std::string name;
  std::function<double(const CaseResult&)> value;
};

const std::vector<DerivedColumn>& derived_columns() {
  static const std::vector<DerivedColumn> cols = {
      {"F", [](const CaseResult& r) { return r.froude(); }},
      {"Fr", [](const CaseResult& r) { return r.froude_classic(); }},
      {"Fs", [](const CaseResult& r) { return r.froude_basal(); }},
      {"L_over_h", [](const CaseResult& r) { return r.length_over_h(); }},
      {"L_over_d", [](const CaseResult& r) { return r.length_over_d(); }},
      {"u_s_over_u", [](const CaseResult& r) { return r.slip_ratio(); }},
      {"mu_b_over_mu", [](const CaseResult& r) { return r.friction_ratio(); }}};
  return cols;
}

// h2 predicted by the closures that need nothing but the row (closure_check.h), and their errors against
// h_star_m; written after phi_star. The coefficient-dependent `size` closure is in predictions.csv.
const std::vector<DerivedColumn>& h2_columns() {
  static const std::vector<DerivedColumn> cols = [] {
    std::vector<DerivedColumn> c;
    for (const Closure k : {Closure::augmented_measured_L, Closure::classic, Closure::lambda_zero_measured_R}) {
      const std::string name = to_string(k);
      c.push_back({fmt::format("h2_{}_m", name),
                   [k](const CaseResult& r) { return predict_h2(r, k, ScalingCoefficients{}).h2_m; }});
      c.push_back({fmt::format("h2_{}_error", name),
                   [k](const CaseResult& r) { return predict_h2(r, k, ScalingCoefficients{}).error; }});
    }
    return c;
  }();
  return cols;
}

// Every derived column, as checked on reading.
const std::vector<DerivedColumn>& checked_columns() {
  static const std::vector<DerivedColumn> cols = [] {
    std::vector<DerivedColumn> c = derived_columns();
    c.insert(c.end(), h2_columns().begin(), h2_columns().end());
    return c;
  }();
  return cols;
}

std::vector<std::string> split_csv_line(const std::string& line, const fs::path& file, int line_no) {
  auto fields = detail::split_csv_record(line, false);
  if (!fields) throw InputError(fmt::format("{}:{}: unterminated quoted field", file.string(), line_no));
  return *fields;
}

std::string number_field(double x) { return finite(x) ? fmt::format("{}", x) : std::string(); }

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// A (trimmed, non-empty) field as a finite number: the whole field must be one (no unit, no trailing
// text, no nan/inf), else an InputError naming the file, line, case, column and the field.
double checked_number(const std::string& s, const fs::path& file, int line_no, const std::string& case_name,
                      const char* column) {
  double v = 0;
  const char* first = s.data() + (s.front() == '+' ? 1 : 0);
  const auto [end, ec] = std::from_chars(first, s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !finite(v))
    throw InputError(
        fmt::format("{}:{}: case '{}': column '{}' = '{}': expected a finite number (no unit, no "
                    "trailing text)",
                    file.string(), line_no, case_name, column, s));
  return v;
}

}  // namespace

const std::vector<std::string>& results_table_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"case", "dim"};
    for (const auto& c : number_columns()) {
      n.push_back(c.name);
      if (std::string(c.name) == "u_s_m_s") {
        for (const auto& d : derived_columns()) n.push_back(d.name);
      }
      if (std::string(c.name) == "phi_star")
        for (const auto& d : h2_columns()) n.push_back(d.name);
    }
    n.push_back("fidelity");
    n.push_back("engine");
    n.push_back("notes");
    n.push_back("warnings");
    return n;
  }();
  return names;
}

std::vector<CaseResult> read_results_csv(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("--data '{}': no such file or not readable", file.string()));
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (!trim(line).empty() && trim(line)[0] != '#') {
      header = split_csv_line(line, file, line_no);
      break;
    }
  }
  if (header.empty()) throw InputError(fmt::format("{}: empty file, expected a CSV header line", file.string()));
  std::map<std::string, std::size_t> index;
  const auto& known = results_table_columns();
  for (std::size_t i = 0; i < header.size(); ++i) {
    const std::string name = trim(header[i]);
    if (std::find(known.begin(), known.end(), name) == known.end())
      throw InputError(fmt::format("{}:{}: unknown column '{}'; known columns: {}", file.string(), line_no, name,
                                   fmt::join(known, ", ")));
    if (index.count(name)) throw InputError(fmt::format("{}:{}: column '{}' appears twice", file.string(), line_no, name));
    index[name] = i;
  }
  for (const char* req : {"case", "dim"})
    if (!index.count(req)) throw InputError(fmt::format("{}: missing required column '{}'", file.string(), req));
  for (const auto& c : number_columns())
    if (c.required && !index.count(c.name))
      throw InputError(fmt::format("{}: missing required column '{}'", file.string(), c.name));

  std::vector<CaseResult> rows;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    const auto f = split_csv_line(line, file, line_no);
    if (f.size() != header.size())
      throw InputError(fmt::format("{}:{}: {} fields, but the header has {}", file.string(), line_no, f.size(),
                                   header.size()));
    auto field = [&](const std::string& name) { return index.count(name) ? trim(f[index[name]]) : std::string(); };
    CaseResult r;
    r.case_name = field("case");
    if (r.case_name.empty()) throw InputError(fmt::format("{}:{}: column 'case' is empty", file.string(), line_no));
    const std::string dim = field("dim");
    if (dim == "2d") r.dim = Dimension::two_d;
    else if (dim == "3d") r.dim = Dimension::three_d;
    else
      throw InputError(fmt::format("{}:{}: case '{}': column 'dim' is '{}'; expected 2d or 3d", file.string(),
                                   line_no, r.case_name, dim));
    for (const auto& c : number_columns()) {
      const std::string s = field(c.name);
      if (s.empty()) {
        if (c.required)
          throw InputError(fmt::format("{}:{}: case '{}': required column '{}' is empty", file.string(), line_no,
                                       r.case_name, c.name));
        continue;
      }
      const double v = checked_number(s, file, line_no, r.case_name, c.name);
      if (c.positive && v <= 0)
        throw InputError(fmt::format("{}:{}: case '{}': column '{}' = {}: out of range, expected > 0",
                                     file.string(), line_no, r.case_name, c.name, v));
      r.*(c.member) = v;
    }
    if (r.phi > 1)
      throw InputError(fmt::format("{}:{}: case '{}': column 'phi' = {}: out of range, expected 0 < phi <= 1",
                                   file.string(), line_no, r.case_name, r.phi));
    if (r.zeta_deg < 0 || r.zeta_deg >= 90)
      throw InputError(fmt::format("{}:{}: case '{}': column 'zeta_deg' = {}: out of range, expected 0 <= zeta < 90",
                                   file.string(), line_no, r.case_name, r.zeta_deg));
    r.fidelity = field("fidelity");
    r.engine = field("engine");
    r.notes = field("notes");
    r.warnings = field("warnings");
    for (const auto& d : checked_columns()) {
      const std::string s = field(d.name);
      if (s.empty()) continue;
      const double stored = checked_number(s, file, line_no, r.case_name, d.name.c_str());
      const double recomputed = d.value(r);
      if (!finite(recomputed) || std::fabs(stored - recomputed) > 1e-2 * std::fabs(recomputed))
        throw InputError(fmt::format(
            "{}:{}: case '{}': column '{}' = {} disagrees with {:.6g} recomputed from the primary columns "
            "(tolerance 1 %); fix the row or leave the derived column empty",
            file.string(), line_no, r.case_name, d.name, s, recomputed));
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string results_csv(const std::vector<CaseResult>& rows) {
  std::ostringstream out;
  out << fmt::format("{}\n", fmt::join(results_table_columns(), ","));
  for (const auto& r : rows) {
    std::vector<std::string> f = {detail::csv_quoted(r.case_name), to_string(r.dim)};
    for (const auto& c : number_columns()) {
      f.push_back(number_field(r.*(c.member)));
      if (std::string(c.name) == "u_s_m_s")
        for (const auto& d : derived_columns()) f.push_back(number_field(d.value(r)));
      if (std::string(c.name) == "phi_star")
        for (const auto& d : h2_columns()) f.push_back(number_field(d.value(r)));
    }
    f.push_back(detail::csv_quoted(r.fidelity));
    f.push_back(detail::csv_quoted(r.engine));
    f.push_back(detail::csv_quoted(r.notes));
    f.push_back(detail::csv_quoted(r.warnings));
    out << fmt::format("{}\n", fmt::join(f, ","));
  }
  return out.str();
}

void write_results_csv(const fs::path& file, const std::vector<CaseResult>& rows) {
  write_file_atomically(file, results_csv(rows));
}

}  // namespace granjump
