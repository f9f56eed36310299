// `granjump size --batch`: CSV rows -> the chain's fast path -> one results row per case.
#include "granjump/design/batch.h"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>

#include "../core/csv_record.h"
#include "granjump/platform/atomic_file.h"
#include "granjump/core/coefficients.h"
#include "granjump/core/errors.h"
#include "granjump/design/chain.h"

namespace granjump {

namespace fs = std::filesystem;

std::string batch_column(const DesignField& field) {
  const std::string key = field.key, unit = field.unit;
  if (unit == "-" || unit == "deg") return key;  // slope_deg carries its unit already
  if (unit == "m") return key + "_m";
  if (unit == "m/s") return key + "_m_s";
  if (unit == "kg/m^3") return key + "_kg_m3";
  throw std::logic_error("batch_column: unit " + unit);
}

namespace {

// One CSV record of the batch file (spaces around unquoted cells dropped); an unclosed quote is the row's error.
std::vector<std::string> split_csv(std::string_view line, const std::string& where) {
  auto cells = detail::split_csv_record(line, true);
  if (!cells) throw InputError(fmt::format("{}: a quoted cell is not closed (a \" without its closing \")", where));
  return *cells;
}

enum class ColumnKind { id, dim, coefficients, number };
struct Column {
  ColumnKind kind;
  std::string name;
  const DesignField* field = nullptr;
};

std::vector<const DesignField*> all_fields() {
  std::vector<const DesignField*> v;
  for (const auto& f : design_fields()) v.push_back(&f);
  v.push_back(&bulk_density_field());
  return v;
}

std::vector<Column> read_header(const std::vector<std::string>& cells, const std::string& source) {
  const auto fields = all_fields();
  std::string known = "id, dim, coefficients";
  for (const auto* f : fields) known += ", " + batch_column(*f);
  std::vector<Column> cols;
  for (const auto& name : cells) {
    for (const auto& c : cols)
      if (c.name == name) throw InputError(fmt::format("{}: column '{}' appears twice in the header", source, name));
    if (name == "id")
      cols.push_back({ColumnKind::id, name});
    else if (name == "dim")
      cols.push_back({ColumnKind::dim, name});
    else if (name == "coefficients")
      cols.push_back({ColumnKind::coefficients, name});
    else {
      const DesignField* match = nullptr;
      for (const auto* f : fields) {
        if (batch_column(*f) == name)
          match = f;
        else if (f->key == name)
          throw InputError(
              fmt::format("{}: column '{}': the header carries the unit, expected '{}' ({} in {}, as in "
                          "the case file)",
                          source, name, batch_column(*f), f->key, f->unit));
      }
      if (!match) throw InputError(fmt::format("{}: unknown column '{}'; known columns: {}", source, name, known));
      cols.push_back({ColumnKind::number, name, match});
    }
  }
  return cols;
}

// The output header: the resolved inputs, then the results (the names of `size --format json`).
const char* output_header =
    "row,id,status,dim,coefficients,h_m,u_m_s,phi,slope_deg,d_m,phi_down,mu_b,mu_eff,mu,k,rho_p_kg_m3,snow_depth_m,"
    "freeboard_m,runup_lambda,F,Fr,Fs,slip_velocity_m_s,length_over_h,length_m,height_ratio,downstream_height_m,"
    "downstream_velocity_m_s,height_jump_augmented_belanger_m,height_jump_classic_belanger_m,height_energy_runup_m,"
    "height_incoming_flow_depth_m,"
    "required_height_m,governing_criterion,load_per_width_n_m,load_earth_pressure_n_m,load_momentum_flux_n_m,"
    "range_warnings,in_calibrated_domain\n";
constexpr int output_columns = 21 + 14 + dam_criterion_count;

struct CoefficientCache {
  std::map<std::pair<std::string, Dimension>, ScalingCoefficients> sets;
  const ScalingCoefficients& get(const std::string& spec, Dimension dim) {
    const auto key = std::make_pair(spec, dim);
    auto it = sets.find(key);
    if (it == sets.end()) it = sets.emplace(key, load_coefficients(spec, dim)).first;
    return it->second;
  }
};

void append(fmt::memory_buffer& out, double v) {
  out.push_back(',');
  fmt::format_to(fmt::appender(out), FMT_COMPILE("{}"), v);
}
void append(fmt::memory_buffer& out, std::string_view s) { out.append(s.data(), s.data() + s.size()); }

}  // namespace

std::string run_batch_text(const std::string& csv, const std::string& source, const DesignCase& base,
                           BatchSummary& summary) {
  summary = {};
  std::vector<std::pair<std::size_t, std::string_view>> lines;  // (line number, text) of non-blank records
  {
    std::size_t start = 0, number = 0;
    while (start < csv.size()) {
      std::size_t end = csv.find('\n', start);
      if (end == std::string::npos) end = csv.size();
      std::string_view line(csv.data() + start, end - start);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      ++number;
      if (line.find_first_not_of(" \t") != std::string_view::npos && line.front() != '#')
        lines.emplace_back(number, line);
      start = end + 1;
    }
  }
  if (lines.empty()) throw InputError(fmt::format("{}: empty; expected a header line and one case per row", source));
  const std::vector<Column> cols = read_header(split_csv(lines[0].second, fmt::format("{}: header", source)), source);
  if (lines.size() == 1) throw InputError(fmt::format("{}: a header but no case rows", source));

  DesignCase quiet = base;  // without origins: a row is resolved with them only to word its error
  quiet.origin.clear();
  CoefficientCache coefficients;
  fmt::memory_buffer out;
  out.reserve(lines.size() * 480);
  append(out, std::string_view(output_header));
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::size_t row = i;
    const auto record = detail::split_csv_record(lines[i].second, true);
    const std::vector<std::string> cells = record.value_or(std::vector<std::string>{});
    std::string id, status;
    DesignCase c = quiet;
    auto fail = [&](const std::string& message) { status = "input error: " + message; };
    if (!record)
      fail(fmt::format("row {} (line {}): a quoted cell is not closed", row, lines[i].first));
    else if (cells.size() != cols.size())
      fail(fmt::format("row {} (line {}) has {} cells, the header {} columns", row, lines[i].first, cells.size(),
                       cols.size()));
    for (std::size_t j = 0; status.empty() && j < cols.size(); ++j) {
      const std::string& cell = cells[j];
      if (cols[j].kind == ColumnKind::id) id = cell;
      if (cell.empty() || cols[j].kind == ColumnKind::id) continue;
      if (cols[j].kind == ColumnKind::dim)
        c.dim = cell;
      else if (cols[j].kind == ColumnKind::coefficients)
        c.coefficients = cell;
      else {
        double v = 0;
        const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
        if (ec != std::errc() || end != cell.data() + cell.size())
          fail(fmt::format("row {}, column {}: '{}' is not a number (the unit, {}, is in the column name)", row,
                           cols[j].name, cell, cols[j].field->unit));
        else
          c.*(cols[j].field->member) = v;
      }
    }
    DesignInput input;
    ChainOutput o;
    if (status.empty()) {
      try {
        input = resolve_design_input(c);
      } catch (const InputError&) {
        // Again with origins, for the message: "h (row 3, column h_m) = -1 m: ..."
        DesignCase named = c;
        named.origin = base.origin;
        for (std::size_t j = 0; j < cols.size(); ++j)
          if (cols[j].kind != ColumnKind::id && !cells[j].empty()) {
            const std::string key = cols[j].field ? cols[j].field->key : cols[j].name;
            named.origin[key] = fmt::format("row {}, column {}", row, cols[j].name);
          }
        try {
          resolve_design_input(named);
          fail(fmt::format("row {}: input rejected", row));
        } catch (const InputError& e) {
          fail(fmt::format("row {}: {}", row, e.what()));
        }
      }
    }
    const ScalingCoefficients* set = nullptr;
    if (status.empty()) {
      try {
        set = &coefficients.get(input.coefficients, input.dim);
      } catch (const InputError& e) {
        fail(fmt::format("row {}: {}", row, e.what()));
      }
    }
    ChainCoefficients chain;
    if (status.empty()) {
      try {
        chain = chain_coefficients(input, *set);
      } catch (const InputError& e) {
        fail(fmt::format("row {}: {}", row, e.what()));
      }
    }
    if (status.empty()) {
      const ChainStatus st = evaluate_chain(input.chain, chain, o, BalanceRoots::physical);
      if (st == ChainStatus::not_representable)
        fail(
            fmt::format("row {}: the inputs (h = {} m, u = {} m/s, d = {} m, rho_p = {} kg/m^3) give {} beyond "
                        "double precision; expected physical magnitudes",
                        row, input.chain.h_m, input.chain.u_m_s, input.chain.d_m, input.chain.rho_p_kg_m3,
                        o.unrepresentable ? o.unrepresentable : "an intermediate value"));
      else if (st != ChainStatus::ok)  // no jump: a result, the dam sized by the criteria that remain
        status = fmt::format("no jump (F = {:.6g}): {}", o.froude, jump_absent_reason(st));
      else
        status = "ok";
    }
    const bool error = status.rfind("input error", 0) == 0, ok = status == "ok";
    ++summary.rows;
    summary.ok += ok;
    summary.input_error += error;
    summary.no_jump += !ok && !error;

    fmt::format_to(fmt::appender(out), "{},{},{}", row, detail::csv_quoted(id), detail::csv_quoted(status));
    int written = 3;
    if (!error) {
      const ChainInput& x = input.chain;
      fmt::format_to(fmt::appender(out), ",{},{}", to_string(input.dim), detail::csv_quoted(input.coefficients));
      for (double v : {x.h_m, x.u_m_s, x.phi, input.slope_deg, x.d_m, x.phi_down}) append(out, v);
      input.mu_b ? append(out, *input.mu_b) : append(out, ",");
      append(out, x.mu_eff);
      input.mu ? append(out, *input.mu) : append(out, ",");
      for (double v : {x.k, x.rho_p_kg_m3, x.snow_depth_m, x.freeboard_m, x.runup_lambda, o.froude, o.froude_classic})
        append(out, v);
      written += 18;
    }
    if (!error) {  // with or without a jump: the absent quantities stay empty
      const bool law = o.status != ChainStatus::subcritical;
      auto maybe = [&](bool present, double v) { present ? append(out, v) : append(out, ","); };
      for (double v : {o.froude_basal, o.slip_velocity_m_s}) append(out, v);
      for (double v : {o.length_over_h, o.length_m}) maybe(law, v);
      for (double v : {o.height_ratio, o.downstream_height_m, o.downstream_velocity_m_s}) maybe(ok, v);
      for (int i = 0; i < dam_criterion_count; ++i) maybe(o.criterion_available[i], o.criterion_height_m[i]);
      append(out, o.required_height_m);
      fmt::format_to(fmt::appender(out), ",{}", to_string(o.governing));
      for (double v : {o.load_per_width_n_m, o.load_pressure_n_m, o.load_momentum_n_m}) append(out, v);
      std::string warnings;
      for (const auto& w : studied_range_warnings(input)) warnings += (warnings.empty() ? "" : "; ") + w;
      append(out, ",");
      append(out, detail::csv_quoted(warnings));
      // One flag, not domain_warnings' sentence per row (a sentence costs as much as the row): `size` on the
      // row names what lies outside.
      append(out, set->domain.recorded()
                      ? (inside_domain(set->domain, input.chain, o, input.mu_b.value_or(input.chain.mu_eff)) ? ",yes"
                                                                                                             : ",no")
                      : ",unknown");
      written += 14 + dam_criterion_count;
    }
    for (; written < output_columns; ++written) append(out, ",");
    append(out, "\n");
  }
  return fmt::to_string(out);
}

BatchSummary run_batch(const fs::path& cases, const fs::path& out, const DesignCase& base) {
  std::ifstream in(cases, std::ios::binary);
  if (!in) throw InputError(fmt::format("--batch: no such file '{}'", cases.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  BatchSummary summary;
  const std::string table = run_batch_text(ss.str(), cases.string(), base, summary);
  write_file_atomically(out, table);
  return summary;
}

}  // namespace granjump
