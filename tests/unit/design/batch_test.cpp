// Batch design queries (issue 18, item 2): header convention, per-row status, rows equal single queries.
#include "granjump/design/batch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "granjump/core/coefficients.h"
#include "granjump/core/errors.h"

using namespace granjump;

namespace {

std::vector<std::vector<std::string>> rows_of(const std::string& table) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(table);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"')
        quoted = !quoted;
      else if (ch == ',' && !quoted)
        cells.push_back(cell), cell.clear();
      else
        cell += ch;
    }
    cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

std::string cell(const std::vector<std::vector<std::string>>& t, std::size_t row, const std::string& column) {
  for (std::size_t j = 0; j < t[0].size(); ++j)
    if (t[0][j] == column) return t[row][j];
  ADD_FAILURE() << "no column " << column;
  return "";
}

std::string header_error(const std::string& csv) {
  BatchSummary s;
  try {
    run_batch_text(csv, "cases.csv", {}, s);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Batch, ColumnNamesCarryTheCaseFileUnits) {
  std::vector<std::string> names;
  for (const auto& f : design_fields()) names.push_back(batch_column(f));
  const std::vector<std::string> expected{"h_m",         "u_m_s",        "phi",         "slope_deg",   "d_m",
                                          "phi_down",    "mu_b",         "mu_eff",      "mu",          "k",
                                          "rho_p_kg_m3", "snow_depth_m", "freeboard_m", "runup_lambda"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(batch_column(bulk_density_field()), "rho_bulk_kg_m3");
}

TEST(Batch, BadHeadersAreRefusedBeforeAnyRow) {
  EXPECT_NE(header_error("h,u_m_s\n1,14\n").find("column 'h': the header carries the unit, expected 'h_m'"),
            std::string::npos)
      << header_error("h,u_m_s\n1,14\n");
  EXPECT_NE(header_error("h_m,speed\n1,14\n").find("unknown column 'speed'; known columns: id, dim"),
            std::string::npos);
  EXPECT_NE(header_error("h_m,h_m\n1,1\n").find("column 'h_m' appears twice"), std::string::npos);
  EXPECT_NE(header_error("h_m,u_m_s\n").find("a header but no case rows"), std::string::npos);
  EXPECT_NE(header_error("").find("empty"), std::string::npos);
}

// Rows: ok; defaults (phi_down, k, rho_p ... unset); a bad value; not a number; subcritical; wrong cell count;
// a quoted id with a comma. Every row gets its own status; the ok rows equal single design queries.
TEST(Batch, EveryRowHasItsStatusAndOkRowsEqualSizeDam) {
  const std::string csv =
      "id,dim,h_m,u_m_s,phi,slope_deg,d_m,mu_b,snow_depth_m,freeboard_m,runup_lambda,phi_down,k\n"
      "full,3d,1.2,14,0.45,30,0.04,0.35,0.5,0.5,1.5,0.6,1.2\n"
      "defaults,3d,1.2,14,0.45,30,0.04,0.35,,,,,\n"
      "bad,3d,-1,14,0.45,30,0.04,0.35,,,,,\n"
      "unit,3d,1.2m,14,0.45,30,0.04,0.35,,,,,\n"
      "slow,3d,1.2,1,0.45,30,0.04,0.35,,,,,\n"
      "short,3d,1.2\n"
      "\"a, b\",2d,0.2,3,0.5,24,0.04,0.24,,,,,\n";
  BatchSummary s;
  DesignCase base;  // the paper's closure, whose k the "full" row sets
  base.closure = "paper";
  const auto t = rows_of(run_batch_text(csv, "cases.csv", base, s));
  ASSERT_EQ(t.size(), 8u);
  for (const auto& r : t) EXPECT_EQ(r.size(), t[0].size());
  EXPECT_EQ(s.rows, 7u);
  EXPECT_EQ(s.ok, 3u);
  EXPECT_EQ(s.no_jump, 1u);
  EXPECT_EQ(s.input_error, 3u);
  EXPECT_EQ(cell(t, 1, "status"), "ok");
  EXPECT_EQ(cell(t, 3, "status"), "input error: row 3: h (row 3, column h_m) = -1 m: out of range, expected h > 0 m");
  EXPECT_EQ(cell(t, 4, "status"),
            "input error: row 4, column h_m: '1.2m' is not a number (the unit, m, is in the column name)");
  // no standing jump is a result: the status says why, the dam is sized by the criteria that remain
  EXPECT_EQ(cell(t, 5, "status").rfind("no jump (F = 0.466878): the incoming flow is subcritical, F <= 1", 0), 0u)
      << cell(t, 5, "status");
  EXPECT_EQ(cell(t, 5, "height_jump_augmented_belanger_m"), "");
  EXPECT_EQ(cell(t, 5, "governing_criterion"), "incoming_flow_depth");
  EXPECT_DOUBLE_EQ(std::stod(cell(t, 5, "required_height_m")), 1.2);  // h, no snow, no freeboard
  EXPECT_EQ(cell(t, 6, "status"), "input error: row 6 (line 7) has 3 cells, the header 13 columns");
  // h/d = 30 lies outside the dem-3d set's calibrated domain (h/d 3.06-5.10 in data/coefficients/dem-3d.toml)
  EXPECT_EQ(cell(t, 1, "in_calibrated_domain"), "no");
  EXPECT_EQ(cell(t, 3, "in_calibrated_domain"), "");  // an input error: nothing sized
  EXPECT_EQ(cell(t, 7, "id"), "a, b");
  EXPECT_EQ(cell(t, 7, "status"), "ok");

  const char* columns[] = {"required_height_m", "downstream_height_m", "length_m", "load_per_width_n_m", "F", "Fs"};
  for (std::size_t row : {1, 2, 7}) {
    DesignCase c;
    c.dim = cell(t, row, "dim");
    c.closure = "paper";
    for (const auto& f : design_fields()) {
      const std::string v = cell(t, row, batch_column(f));
      if (!v.empty()) c.*(f.member) = std::stod(v);
    }
    if (row == 2) {
      EXPECT_EQ(cell(t, row, "phi_down"), "0.64");  // the default, resolved
    }
    const DesignInput in = resolve_design_input(c);
    const DesignResult r = size_dam(in, load_coefficients(in.coefficients, in.dim));
    const double expected[] = {
        r.out.required_height_m, r.out.downstream_height_m, r.out.length_m, r.out.load_per_width_n_m, r.out.froude,
        r.out.froude_basal};
    for (int k = 0; k < 6; ++k)
      EXPECT_NEAR(std::stod(cell(t, row, columns[k])) / expected[k], 1.0, 1e-12) << row << " " << columns[k];
    EXPECT_EQ(cell(t, row, "governing_criterion"), to_string(r.out.governing));
  }
  // with the set's measured closure (the default), k is not an input: that row alone is refused
  BatchSummary m;
  const auto tm = rows_of(run_batch_text("id,h_m,u_m_s,phi,slope_deg,d_m,mu_b,k\na,1.2,14,0.45,30,0.04,0.35,1.2\n"
                                         "b,1.2,14,0.45,30,0.04,0.35,\n",
                                         "cases.csv", {}, m));
  EXPECT_EQ(m.input_error, 1u);
  EXPECT_NE(cell(tm, 1, "status").find("k is an input of the paper's closure only"), std::string::npos)
      << cell(tm, 1, "status");
  EXPECT_EQ(cell(tm, 2, "status"), "ok");
}

// --case/flag values apply where the row leaves a key empty; the row wins where it sets one.
TEST(Batch, BaseCaseFillsEmptyCells) {
  DesignCase base;
  base.dim = "3d", base.phi = 0.45, base.slope_deg = 30, base.d = 0.04, base.mu_b = 0.35, base.u = 20;
  base.origin["u"] = "--u";
  BatchSummary s;
  const auto t = rows_of(run_batch_text("h_m,u_m_s\n1.2,\n1.2,14\n", "cases.csv", base, s));
  EXPECT_EQ(cell(t, 1, "u_m_s"), "20");
  EXPECT_EQ(cell(t, 2, "u_m_s"), "14");
  EXPECT_EQ(s.ok, 2u);
}
