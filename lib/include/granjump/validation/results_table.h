// The validation results table: one row per standing-jump case, the columns the paper's
// supplementary spreadsheet would have (Escobar et al. 2023, sec. 2.2: incoming state at the jump
// start, the jump length L, the state behind the jump marked *), plus the profile-shape numbers the
// paper-fact checker reads, wall time and fidelity. Read and written as CSV (one header line).
//
// The validation concern owns this table, the calibration of alpha, beta, gamma (calibration.h), the
// paper-fact checker (paper_facts.h), the case set (case_set.h) and validation mode (validate.h), which
// calls the DEM and the measurement through their public headers.
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "granjump/core/constants.h"

namespace granjump {

inline constexpr double not_measured = std::numeric_limits<double>::quiet_NaN();

// One case. SI units; dimensionless where no unit is named. NaN = not measured (an empty CSV field).
struct CaseResult {
  std::string case_name;               // "case"
  Dimension dim = Dimension::two_d;    // "dim": 2d or 3d
  double zeta_deg = not_measured;      // slope
  double mu_b = not_measured;          // basal friction coefficient
  double mu = not_measured;            // grain-grain friction coefficient
  double H_over_d = not_measured;      // reservoir gate opening / d
  double d_m = not_measured;           // mean grain diameter
  double h_m = not_measured;           // incoming thickness at the jump start (phi = phi_lim surface)
  double u_m_s = not_measured;         // depth-averaged speed u at the jump start
  double phi = not_measured;           // depth-averaged volume fraction (areal in 2-D)
  double u_s_m_s = not_measured;       // slip velocity (mean within one d of the base)
  double L_m = not_measured;           // jump length
  double h_star_m = not_measured;      // thickness at the jump end
  double u_star_m_s = not_measured;    // depth-averaged speed at the jump end
  double phi_star = not_measured;      // depth-averaged volume fraction at the jump end
  double bagnold_r2 = not_measured;    // R^2 of a Bagnold-with-slip fit to u(z) at the jump start
  double wall_time_s = not_measured;   // wall-clock time of the simulation
  // The measured momentum budget in the closure's terms (measure/budget.h ClosureTerms), NaN without contact
  // data: residual and its standard error over the incoming momentum flux, k at the start and end, the
  // momentum-flux factors, held mass over the trapezoid, the friction of the weight term.
  double budget_residual = not_measured, budget_residual_se = not_measured;
  double budget_k_in = not_measured, budget_k_out = not_measured;
  double budget_flux_in = not_measured, budget_flux_out = not_measured;
  double budget_holdup = not_measured, budget_mu = not_measured;
  bool has_budget() const;  // every budget_* column present
  std::string fidelity;                // "quick", "paper", ... (empty if unknown)
  std::string engine;                  // "granjump", "yade", "paper-spreadsheet", ...
  std::string notes;
  std::string warnings;  // the measurement's own warnings (e.g. an ill-conditioned jump
                         // start), " | "-separated; empty if none

  // Derived columns (computed, never stored): eqs. (2.1)-(2.3), ratios. NaN if an input is missing.
  double froude() const;          // F  = u / sqrt(g h phi cos zeta), eq. (2.2)
  double froude_classic() const;  // Fr = u / sqrt(g h cos zeta), eq. (2.1)
  double froude_basal() const;    // F_s = u_s / sqrt(g d cos zeta), eq. (2.3)
  double length_over_h() const;   // L/h
  double length_over_d() const;   // L/d
  double slip_ratio() const;      // u_s/u: 1 = plug flow
  double friction_ratio() const;  // mu_b/mu
};

// The CSV header, in the order written. Derived columns (F, Fr, Fs, L_over_h, L_over_d, u_s_over_u,
// mu_b_over_mu) are written for the reader's convenience; on reading they are checked against the
// values recomputed from the primary columns (relative tolerance 1e-2) and an InputError names the
// row and column that disagree.
const std::vector<std::string>& results_table_columns();

// Reads a results CSV. Columns may come in any order; unknown columns are an InputError (naming the
// file and column), as are missing required columns (case, dim, zeta_deg, d_m, h_m, u_m_s, phi, L_m),
// a number field that is not wholly a finite number (nan, inf, "7.76kg"; primary and derived columns
// alike), non-positive lengths/speeds and phi outside (0, 1]. Empty number fields read as NaN.
std::vector<CaseResult> read_results_csv(const std::filesystem::path& file);

// The table as CSV text (header + one line per case; numbers in shortest round-trip form).
std::string results_csv(const std::vector<CaseResult>& rows);

// results_csv() written through write_file_atomically.
void write_results_csv(const std::filesystem::path& file, const std::vector<CaseResult>& rows);

}  // namespace granjump
