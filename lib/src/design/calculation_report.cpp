// The calculation report (`granjump size --report`): one document model, rendered as Markdown or HTML.
#include "granjump/design/calculation_report.h"

#include <fmt/format.h>
#include <openssl/evp.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"
#include "granjump/platform/gnuplot.h"
#include "granjump/design/build_info.h"
#include "granjump/validation/calibration.h"

namespace granjump {

namespace fs = std::filesystem;

ReportFormat report_format(const fs::path& file, const char* flag) {
  const std::string ext = file.extension().string();
  if (ext == ".md") return ReportFormat::markdown;
  if (ext == ".html" || ext == ".htm") return ReportFormat::html;
  throw InputError(
      fmt::format("{} '{}': unknown report format '{}'; expected a file ending in .md (Markdown) or "
                  ".html (one self-contained HTML file)",
                  flag, file.string(), ext));
}

void check_output_path(const fs::path& file, const char* flag) {
  if (file.empty()) throw InputError(fmt::format("{}: empty file name", flag));
  std::error_code ec;
  if (fs::is_directory(file, ec))
    throw InputError(fmt::format("{} '{}': is a directory; expected a file name", flag, file.string()));
  const fs::path dir = file.parent_path().empty() ? fs::path(".") : file.parent_path();
  if (!fs::is_directory(dir, ec))
    throw InputError(fmt::format("{} '{}': no such directory '{}'", flag, file.string(), dir.string()));
  // The probe is the temporary AtomicFile writes later, removed again: a real test of the directory.
  try {
    AtomicFile probe(file);
  } catch (const InputError&) {
    throw InputError(fmt::format("{} '{}': cannot create a file in '{}'", flag, file.string(), dir.string()));
  }
}

fs::path report_figure_path(const fs::path& report) {
  fs::path p = report;
  p.replace_filename(report.stem().string() + "-flow.svg");
  return p;
}

std::string shell_command_line(const std::vector<std::string>& argv) {
  std::string line;
  for (const auto& word : argv) {
    const bool plain = !word.empty() && word.find_first_not_of(
                                            "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                            "0123456789_@%+=:,./-") == std::string::npos;
    line += (line.empty() ? "" : " ") + (plain ? word : shell_quote(word));
  }
  return line;
}

std::string sha256_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read '{}' for its SHA-256", file.string()));
  std::unique_ptr<EVP_MD_CTX, void (*)(EVP_MD_CTX*)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("OpenSSL: cannot initialise SHA-256");
  std::array<char, 1 << 16> buf{};
  while (in) {
    in.read(buf.data(), buf.size());
    if (in.gcount() > 0 && EVP_DigestUpdate(ctx.get(), buf.data(), static_cast<std::size_t>(in.gcount())) != 1)
      throw std::runtime_error("OpenSSL: SHA-256 update failed");
  }
  if (in.bad()) throw InputError(fmt::format("cannot read '{}' for its SHA-256", file.string()));
  std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
  unsigned int n = 0;
  if (EVP_DigestFinal_ex(ctx.get(), md.data(), &n) != 1) throw std::runtime_error("OpenSSL: SHA-256 final failed");
  std::string hex;
  for (unsigned int i = 0; i < n; ++i) hex += fmt::format("{:02x}", md[i]);
  return hex;
}

fs::path coefficient_file_path(const std::string& spec, Dimension dim) {
  if (names_coefficient_file(spec)) return spec;
  return data_directory() / "coefficients" / fmt::format("{}-{}.toml", spec, to_string(dim));
}

namespace {

// Six significant digits: what the report prints of every computed number (the JSON has all 17).
std::string num(double v) { return fmt::format("{:.6g}", v); }
// "+ 3" or "− 3": a polynomial's next term.
std::string signed_term(double v) { return (v < 0 ? "− " : "+ ") + num(std::fabs(v)); }

// ---- the document model -------------------------------------------------------------------------
// Text may hold `code` spans; each renderer escapes the rest.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};
struct Block {
  enum Kind { paragraph, table, list, figure } kind = paragraph;
  std::string text;  // paragraph; figure caption
  Table tab;
  std::vector<std::string> items;
};
struct Section {
  std::string title;
  std::vector<Block> blocks;
};

Block para(std::string t) { return {Block::paragraph, std::move(t), {}, {}}; }
Block table(Table t) { return {Block::table, "", std::move(t), {}}; }
Block list(std::vector<std::string> items) { return {Block::list, "", {}, std::move(items)}; }

const char* slope_frame_note =
    "Slope-aligned frame: x along the bed, z normal to it; lengths and heights to one scale. The jump's shape "
    "between its start and its end is drawn as a straight ramp (the law gives its length, not its shape), and "
    "the distance from the jump's end to the dam is not computed.";

// Where a field's value came from: the file or flag, "(default) why", or the relation that derived it.
std::string source_of(const DesignCase& c, const DesignInput& in, const std::string& key) {
  if (auto it = c.origin.find(key); it != c.origin.end()) return it->second.empty() ? "given" : "`" + it->second + "`";
  if ((key == "phi" || key == "rho_p") && in.rho_bulk_kg_m3) return "derived: " + in.density_relation;
  const bool two_d = in.dim == Dimension::two_d;
  if (key == "phi_down")
    return fmt::format(
        "(default) random close packing, {} (paper §2.2): the densest the deposit gets, so the "
        "lowest h₂ for the mass flux",
        two_d ? "0.83 in 2-D (areal)" : "0.64 in 3-D");
  if (key == "mu_eff") return "(default) = μ_b: on a smooth base the grains slide (paper §3.1)";
  if (key == "k") return "(default) 1: hydrostatic (isotropic) earth pressure, the classic Bélanger assumption";
  if (key == "rho_p")
    return "(default) 2500 kg/m³, the paper's glass beads; for snow give `rho_p` (ice 917 kg/m³) or `rho_bulk`";
  if (key == "snow_depth") return "(default) 0: no snow cover or deposit at the dam";
  if (key == "freeboard") return "(default) 0: no freeboard";
  if (key == "runup_lambda")
    return "(default) 1: no energy dissipated in the run-up, the upper bound of the run-up height";
  if (key == "dim") return "(default) 3d: real avalanches are three-dimensional";
  if (key == "coefficients") return "(default) the DEM-calibrated set";
  return "not given";
}

std::optional<double> resolved_value(const DesignInput& in, const std::string& key) {
  const ChainInput& x = in.chain;
  if (key == "h") return x.h_m;
  if (key == "u") return x.u_m_s;
  if (key == "phi") return x.phi;
  if (key == "slope_deg") return in.slope_deg;
  if (key == "d") return x.d_m;
  if (key == "phi_down") return x.phi_down;
  if (key == "mu_b") return in.mu_b;
  if (key == "mu_eff") return x.mu_eff;
  if (key == "mu") return in.mu;
  if (key == "k") return x.k;
  if (key == "rho_p") return x.rho_p_kg_m3;
  if (key == "snow_depth") return x.snow_depth_m;
  if (key == "freeboard") return x.freeboard_m;
  if (key == "runup_lambda") return x.runup_lambda;
  return std::nullopt;
}

const char* criterion_name(DamCriterion c) {
  switch (c) {
    case DamCriterion::jump_augmented:
      return "jump, augmented Bélanger (shock)";
    case DamCriterion::jump_classic:
      return "jump, classic Bélanger";
    case DamCriterion::energy_runup:
      return "energy run-up";
    case DamCriterion::incoming_flow:
      return "incoming flow depth";
  }
  return "?";
}

// The run-up criterion and its lambda, with the guideline it comes from.
std::string runup_note(double lambda_runup) {
  return fmt::format(
      "The run-up criterion is the traditional one of the EU guideline for avalanche dams (Jóhannesson, Gauer, "
      "Issler & Lied (eds.) 2009, *The design of avalanche protection dams*, EUR 23339): the flow's kinetic energy "
      "turned into height, ū²/(2 g λ), where λ ≥ 1 is the factor by which energy dissipated in the impact and the "
      "run-up lowers the height (λ = 1: none, the upper bound). granjump's `runup_lambda` is that λ; it allows "
      "any λ ≥ 1 (default 1). This report used λ = {}. Take the value for the dam type and the snow from the "
      "guideline; granjump does not choose it.",
      num(lambda_runup));
}

std::vector<Section> build_document(const DesignCase& c, const DesignResult& r, const ReportRun& run,
                                    const std::string& sha256) {
  const DesignInput& in = r.input;
  const ChainInput& x = in.chain;
  const ChainOutput& o = r.out;
  const ScalingCoefficients& co = r.coefficients;
  const double g = gravity_m_s2, zeta = in.slope_deg;
  const double s = x.snow_depth_m, f = x.freeboard_m, h2 = o.downstream_height_m;
  const bool jump = r.has_jump();
  // The state that reaches the dam: behind the jump, or without one the incoming flow.
  const double h_dam = jump ? h2 : x.h_m, u_dam = jump ? o.downstream_velocity_m_s : x.u_m_s;
  const double rho_dam = (jump ? x.phi_down : x.phi) * x.rho_p_kg_m3;
  std::vector<Section> doc;

  // 1. Summary
  const double p = o.load_pressure_n_m, m = o.load_momentum_n_m;
  const double z_resultant = (p * h_dam / 3 + m * h_dam / 2) / (p + m);  // above the flow's base at the dam
  Table summary{{"quantity", "value", "unit"},
                {{"required dam height", num(o.required_height_m), "m"},
                 {"governing criterion", criterion_name(o.governing), ""}}};
  if (jump) {
    summary.rows.push_back({"jump length L (space the jump needs upstream of the dam)", num(o.length_m), "m"});
    summary.rows.push_back({"height behind the jump h₂", num(h2), "m"});
  } else {
    summary.rows.push_back({"standing jump", "none — " + r.jump_absent_reason, ""});
  }
  summary.rows.push_back(
      {jump ? "load on the dam per unit width" : "load on the dam per unit width (the incoming flow)",
       num(o.load_per_width_n_m / 1e3), "kN/m"});
  summary.rows.push_back({"height of the load's resultant above the dam foot", num(s + z_resultant), "m"});
  doc.push_back({"Result",
                 {table(summary),
                  para(fmt::format("Design case{}: a catching dam {} ({}), sized by granjump from the jump-length "
                                   "scaling law of Escobar, Guillard, Einav & Faug (J. Fluid Mech. 2023) closing an "
                                   "augmented Bélanger momentum balance.",
                                   run.case_file.empty() ? "" : " `" + run.case_file + "`",
                                   jump ? "fed by a standing granular jump" : "where no standing jump forms",
                                   to_string(in.dim)))}});

  // 2. Inputs
  Table inputs{{"key", "quantity", "value", "unit", "source"}, {}};
  inputs.rows.push_back({"`dim`", "dimension of the flow", to_string(in.dim), "", source_of(c, in, "dim")});
  inputs.rows.push_back({"`coefficients`", "coefficient set", in.coefficients, "", source_of(c, in, "coefficients")});
  for (const auto& fld : design_fields()) {
    const auto v = resolved_value(in, fld.key);
    std::string src = source_of(c, in, fld.key);
    if (!v && std::string(fld.key) == "mu") src = "not given: the μ ranges of the paper are not checked";
    if (!v && std::string(fld.key) == "mu_b") src = "not given: μ_eff was given directly";
    if (r.chain.closure.active && std::string(fld.key) == "mu_eff" && in.mu_eff_defaulted)
      src = "(default) = μ_b, the measured closure's input: its friction over the jump is s min(μ_b, tan ζ) + c "
            "(calculation)";
    if (r.chain.closure.active && std::string(fld.key) == "k")
      src = "(default) 1: of the load's earth pressure only; the balance's k₁, k₂ come from the measured closure";
    inputs.rows.push_back({fmt::format("`{}`", fld.key), fld.meaning, v ? num(*v) : "–",
                           std::string(fld.unit) == "-" ? "–" : fld.unit, src});
  }
  inputs.rows.push_back({"`rho_bulk`", "bulk density of the incoming flow ρ₁ = φ̄ ρ_p", num(x.phi * x.rho_p_kg_m3),
                         "kg/m^3",
                         in.rho_bulk_kg_m3 ? source_of(c, in, "rho_bulk") + "; " + in.density_relation
                                           : fmt::format("derived: φ̄ ρ_p = {} × {}", num(x.phi), num(x.rho_p_kg_m3))});
  doc.push_back({"Inputs",
                 {table(inputs), para("SI units; g = 9.81 m/s². A value tagged (default) was not given and "
                                      "takes the documented default for the reason stated "
                                      "(`manuals/theory.md` §5).")}});

  // 3. Calculation
  const double tz = std::tan(x.slope_rad);
  const std::string zs = fmt::format("cos {}°", num(zeta));
  // Near F = 1 (1 < F < F_c, manuals/theory.md "Near F = 1") the law and the balance are taken at F_c.
  const bool nc = o.near_critical;
  const double fc = near_critical_froude;
  const BalanceInput bal = balance_input(x, o);
  const double fr_balance = std::sqrt(bal.froude_sq), R = o.density_ratio, lam = o.lambda;
  const ClosureFactors& cf = o.closure;
  const bool measured = r.chain.closure.active;
  const auto [a0, a1, a2, a3] = belanger_cubic_coefficients(bal);
  std::string roots;
  for (int i = 0; i < o.balance.real_root_count; ++i) roots += (i ? ", " : "") + num(o.balance.real_roots[i]);
  Table calc{{"quantity", "formula", "eq.", "numbers put in", "result", "unit"}, {}};
  auto row = [&](std::string q, std::string formula, std::string eq, std::string numbers, double v, std::string unit) {
    calc.rows.push_back({std::move(q), std::move(formula), std::move(eq), std::move(numbers), num(v), std::move(unit)});
  };
  row("Froude number Fr", "ū / √(g h cos ζ)", "(2.1)",
      fmt::format("{} / √({} × {} × {})", num(x.u_m_s), g, num(x.h_m), zs), o.froude_classic, "–");
  row("Froude number F", "ū / √(g h φ̄ cos ζ)", "(2.2)",
      fmt::format("{} / √({} × {} × {} × {})", num(x.u_m_s), g, num(x.h_m), num(x.phi), zs), o.froude, "–");
  row("slip velocity u_s", "β ū (d φ̄ / h)^0.1", "(4.2)",
      fmt::format("{} × {} × ({} × {} / {})^0.1", num(co.beta), num(x.u_m_s), num(x.d_m), num(x.phi), num(x.h_m)),
      o.slip_velocity_m_s, "m/s");
  row("basal Froude number F_s", "u_s / √(g d cos ζ)", "(2.3)",
      fmt::format("{} / √({} × {} × {})", num(o.slip_velocity_m_s), g, num(x.d_m), zs), o.froude_basal, "–");
  const bool law_evaluated = o.status != ChainStatus::subcritical;  // F > 1: L/h and the balance exist
  if (law_evaluated) {
    row("jump length ratio L/h",
        nc ? fmt::format("γ (φ̄ d / h)^0.6 F_c / (F_c − 1): F < F_c = {}, the near-critical bound holds F at F_c",
                         num(fc))
           : std::string("γ (φ̄ d / h)^0.6 F / (F − 1)"),
        nc ? "(4.4), theory \"Near F = 1\"" : "(4.4)",
        fmt::format("{} × ({} × {} / {})^0.6 × {} / {}", num(co.gamma), num(x.phi), num(x.d_m), num(x.h_m),
                    num(nc ? fc : o.froude), num(nc ? fc - 1 : o.froude_minus_one)),
        o.length_over_h, "–");
    row("jump length L", "(L/h) h", "(4.4)", fmt::format("{} × {}", num(o.length_over_h), num(x.h_m)), o.length_m, "m");
    row("jump length in grains L/d", "(L/h) (h/d)", "(4.3)",
        fmt::format("{} × {} / {}", num(o.length_over_h), num(x.h_m), num(x.d_m)), o.length_over_d, "–");
    row("density ratio R", "φ₂ / φ̄", "theory §3", fmt::format("{} / {}", num(x.phi_down), num(x.phi)), R, "–");
    if (measured) {
      const MeasuredClosure& mc = r.chain.closure;
      const double Fc = std::fmin(std::fmax(nc ? fc : o.froude, mc.froude_lo), mc.froude_hi);
      const std::string at = fmt::format("c₀ + c₁ ln F + c₂ ln² F at F = {}{}", num(Fc),
                                         Fc != (nc ? fc : o.froude) ? " (held at the calibrated range's end)" : "");
      for (int i = 0; i < MeasuredClosure::factor_count; ++i)
        row(fmt::format("measured closure: {}", closure_factor_name(i)), at, "theory §3.3",
            fmt::format("{} {} {} × {} {} {} × {}²", num(mc.intercept[i]), mc.slope_ln_froude[i] < 0 ? "−" : "+",
                        num(std::fabs(mc.slope_ln_froude[i])), num(std::log(Fc)),
                        mc.curvature_ln_froude[i] < 0 ? "−" : "+", num(std::fabs(mc.curvature_ln_froude[i])),
                        num(std::log(Fc))),
            mc.factor(i, Fc), "–");
      row("measured closure: μ_eff", "s min(μ_b, tan ζ) + c", "theory §3.3",
          fmt::format("{} × min({}, {}) {} {}", num(mc.mu_scale), num(x.mu_eff), num(tz), mc.mu_offset < 0 ? "−" : "+",
                      num(std::fabs(mc.mu_offset))),
          o.mu_closure, "–");
      row("friction term λ", "c (L/h) (tan ζ − μ_eff)", "theory §3.3",
          fmt::format("{} × {} × ({} − {})", num(cf.holdup), num(o.length_over_h), num(tz), num(o.mu_closure)), lam, "–");
    } else {
      row("friction term λ", "(L/h) (tan ζ − μ_eff)", "theory §3",
          fmt::format("{} × ({} − {})", num(o.length_over_h), num(tz), num(x.mu_eff)), lam, "–");
    }
    calc.rows.push_back({"augmented Bélanger balance",
                         measured ? "k₂ R² H³ − λ R² H² − (2 b₁ Fr² + k₁ + λ) R H + 2 b₂ Fr² = 0"
                                  : "k R² H³ − λ R² H² − (2Fr² + k + λ) R H + 2Fr² = 0",
                         measured ? "(B), theory §3.3" : "(B), theory §3",
                         fmt::format("{}{} H³ {} H² {} H {} = 0; real roots {}",
                                     nc ? fmt::format("Fr = F_c √φ̄ = {}: ", num(fr_balance)) : "", num(a3),
                                     signed_term(a2), signed_term(a1), signed_term(a0), roots),
                         "", ""});
  }
  if (jump) {
    if (nc) {
      row("balance root at F_c, H_c", "largest root H > 1 with a subcritical downstream state, Fr = F_c √φ̄", "(B)",
          r.root_choice, o.near_critical_height_ratio, "–");
      row("height ratio H = h₂/h", "1 + (H_c − 1)(F − 1)/(F_c − 1): near-critical interpolation",
          "theory \"Near F = 1\"",
          fmt::format("1 + ({} − 1) × {} / {}", num(o.near_critical_height_ratio), num(o.froude_minus_one),
                      num(fc - 1)),
          o.height_ratio, "–");
    } else {
      row("height ratio H = h₂/h", "largest root H > 1 with a subcritical downstream state", "(B)", r.root_choice,
          o.height_ratio, "–");
    }
    row("classic Bélanger ratio H_B", "(√(1 + 8 Fr²) − 1) / 2", "theory §3",
        fmt::format("(√(1 + 8 × {}²) − 1) / 2", num(o.froude_classic)), o.height_ratio_classic, "–");
    row("height behind the jump h₂", "H h", "theory §4", fmt::format("{} × {}", num(o.height_ratio), num(x.h_m)), h2,
        "m");
    row("speed behind the jump u₂", "ū / (R H)", "theory §4 (mass)",
        fmt::format("{} / ({} × {})", num(x.u_m_s), num(R), num(o.height_ratio)), o.downstream_velocity_m_s, "m/s");
    row("downstream Froude number Fr₂", "u₂ / √(g h₂ cos ζ)", "theory §4",
        fmt::format("{} / √({} × {} × {})", num(o.downstream_velocity_m_s), g, num(h2), zs),
        o.downstream_froude_classic, "–");
  } else {
    calc.rows.push_back({"standing jump", law_evaluated ? "a root of (B) with H > 1 and Fr₂² < k" : "F > 1", "",
                         r.jump_absent_reason, "none", ""});
  }
  const std::string eq_note =
      "Equation numbers (2.1)–(4.4) are the paper's; (B) and the sections are those of "
      "`manuals/theory.md`.";
  doc.push_back({"Calculation",
                 {table(calc),
                  para(jump ? fmt::format("Balance root: relative residual {:.2g}, condition number {} (the relative "
                                          "change of H per relative change of the coefficients). {}",
                                          o.balance.residual_relative, num(o.balance.condition_number), eq_note)
                            : eq_note)}});

  // 4. Dam criteria
  Table crit{{"criterion", "height", "numbers put in", "result", "unit", "role"}, {}};
  const std::string allow = fmt::format("{} + {}", num(s), num(f));
  for (int i = 0; i < dam_criterion_count; ++i) {
    const auto k = static_cast<DamCriterion>(i);
    std::string formula, numbers;
    switch (k) {
      case DamCriterion::jump_augmented:
        formula = "h₂ + snow depth + freeboard", numbers = fmt::format("{} + {}", num(h2), allow);
        break;
      case DamCriterion::jump_classic:
        formula = "H_B h + snow depth + freeboard",
        numbers = fmt::format("{} × {} + {}", num(o.height_ratio_classic), num(x.h_m), allow);
        break;
      case DamCriterion::energy_runup:
        formula = "ū² / (2 g λ) + snow depth + freeboard",
        numbers = fmt::format("{}² / (2 × {} × {}) + {}", num(x.u_m_s), g, num(x.runup_lambda), allow);
        break;
      case DamCriterion::incoming_flow:
        formula = "h + snow depth + freeboard", numbers = fmt::format("{} + {}", num(x.h_m), allow);
        break;
    }
    if (!o.criterion_available[i]) {
      crit.rows.push_back({criterion_name(k), formula, "", "absent", "", "absent: no standing jump"});
      continue;
    }
    crit.rows.push_back({criterion_name(k), formula, numbers, num(o.criterion_height_m[i]), "m",
                         k == o.governing ? "GOVERNS"
                         : governs(k)     ? "in the governing set"
                                          : "comparison only"});
  }
  std::vector<Block> crit_blocks{table(crit)};
  if (jump)
    crit_blocks.push_back(
        para(fmt::format("The required dam height is the largest criterion of the governing set: "
                         "{} m, by the {} criterion. The classic Bélanger height (incompressible "
                         "flow, no friction over the jump) is shown for comparison with "
                         "traditional practice only.",
                         num(o.required_height_m), criterion_name(o.governing))));
  else
    crit_blocks.push_back(
        para(fmt::format("The jump criteria are absent: {}. The dam is sized by the criteria "
                         "that remain; the largest is the {} criterion, {} m.",
                         r.jump_absent_reason, criterion_name(o.governing), num(o.required_height_m))));
  crit_blocks.push_back(para(runup_note(x.runup_lambda)));
  doc.push_back({"Dam criteria", crit_blocks});

  // 5. Load
  const std::string hs = jump ? "h₂" : "h", us = jump ? "u₂" : "ū", rs = jump ? "ρ₂" : "ρ₁";
  Table load{{"component", "formula", "numbers put in", "result", "unit", "acts at (above the dam foot)"}, {}};
  load.rows.push_back({"earth pressure",
                       fmt::format("(k/2) {} g cos ζ {}², {}", rs, hs, jump ? "ρ₂ = φ₂ ρ_p" : "ρ₁ = φ̄ ρ_p"),
                       fmt::format("({}/2) × {} × {} × {} × {}²", num(x.k), num(rho_dam), g, zs, num(h_dam)),
                       num(p / 1e3), "kN/m", fmt::format("snow depth + {}/3 = {} m", hs, num(s + h_dam / 3))});
  load.rows.push_back({"momentum flux", fmt::format("{} {} {}²", rs, hs, us),
                       fmt::format("{} × {} × {}²", num(rho_dam), num(h_dam), num(u_dam)), num(m / 1e3), "kN/m",
                       fmt::format("snow depth + {}/2 = {} m", hs, num(s + h_dam / 2))});
  load.rows.push_back({"load per unit width", "sum", fmt::format("{} + {}", num(p / 1e3), num(m / 1e3)),
                       num(o.load_per_width_n_m / 1e3), "kN/m",
                       fmt::format("resultant at {} m", num(s + z_resultant))});
  doc.push_back(
      {"Load on the dam",
       {table(load),
        para(fmt::format("The load acts on the dam's upstream face, along the slope, from {} (`manuals/theory.md` "
                         "§6). Points of action: the earth pressure k {} g cos ζ ({} − z) grows linearly with depth, "
                         "so its resultant is at {}/3 above the flow's base; the momentum flux is taken uniform over "
                         "{}, at {}/2; the flow's base at the dam is the top of the snow cover.",
                         jump ? "the state behind the jump" : "the incoming flow, which reaches the dam without a jump",
                         rs, hs, hs, hs, hs))}});

  // 6. Closure and coefficients
  doc.push_back(
      {"Closure and coefficients",
       {para("Closure: the jump length L/h of the scaling law (4.4), evaluated on the incoming state, enters the "
             "momentum balance of the control volume from the jump's start to its end through the weight minus the "
             "basal friction of the mass held in the jump (λ), which makes the balance the cubic (B); the density "
             "ratio R = φ₂/φ̄ accounts for the compaction across the jump (`manuals/theory.md` §3)."),
        para(r.closure),
        table({{"item", "value"},
               {{"coefficient set", fmt::format("`{}` ({}), {}", co.name, to_string(co.dim),
                                                co.provisional ? "PROVISIONAL (not fitted to simulations)"
                                                               : "calibrated on granjump's own DEM simulations")},
                {"α (4.1)", num(co.alpha)},
                {"β (4.2)", num(co.beta)},
                {"γ = αβ (4.3, 4.4)", num(co.gamma)},
                {"standard deviation of ln γ", num(co.gamma_log_sd)},
                {"provenance", co.provenance},
                {"file", "`" + co.source_file + "`"},
                {"SHA-256 of the file", "`" + sha256 + "`"}}})}});

  // 7. Warnings
  doc.push_back({"Validity warnings",
                 {r.warnings.empty() ? para("None: every input is inside the paper's studied "
                                            "ranges and the result inside its measured ranges.")
                                     : list(r.warnings)}});

  // 8. Figure
  Block fig{Block::figure,
            std::string("Flow along the slope: the incoming flow, the jump over its length L, the "
                        "height h₂ behind it and the dam with the snow cover and the freeboard. ") +
                slope_frame_note,
            {},
            {}};
  doc.push_back({"Figure", {fig}});

  // 9. Reproduce
  const BuildInfo& b = build_info();
  doc.push_back({"Reproduce",
                 {table({{"item", "value"},
                         {{"command", "`" + run.command + "`"},
                          {"granjump", fmt::format("{}, commit `{}`{}", b.version, b.commit,
                                                   b.modified ? " with uncommitted changes" : "")},
                          {"date (UTC)", run.date}}})}});
  return doc;
}

// ---- renderers ----------------------------------------------------------------------------------
std::string md_cell(const std::string& s) {
  std::string out;
  for (char ch : s) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

std::string render_markdown(const std::vector<Section>& doc, const std::string& figure_file) {
  std::string s = "# Calculation report: catching dam (granjump size)\n";
  int n = 0;
  for (const auto& sec : doc) {
    s += fmt::format("\n## {}. {}\n", ++n, sec.title);
    for (const auto& b : sec.blocks) {
      s += "\n";
      if (b.kind == Block::paragraph) s += b.text + "\n";
      if (b.kind == Block::list)
        for (const auto& it : b.items) s += "- " + it + "\n";
      if (b.kind == Block::figure) s += fmt::format("![flow along the slope]({})\n\n*{}*\n", figure_file, b.text);
      if (b.kind == Block::table) {
        auto line = [&](const std::vector<std::string>& cells) {
          s += "|";
          for (const auto& c : cells) s += fmt::format(" {} |", md_cell(c));
          s += "\n";
        };
        line(b.tab.header);
        s += "|";
        for (std::size_t i = 0; i < b.tab.header.size(); ++i) s += " --- |";
        s += "\n";
        for (const auto& r : b.tab.rows) line(r);
      }
    }
  }
  return s;
}

std::string html_escape(const std::string& t) {
  std::string out;
  for (char ch : t) {
    if (ch == '&')
      out += "&amp;";
    else if (ch == '<')
      out += "&lt;";
    else if (ch == '>')
      out += "&gt;";
    else if (ch == '"')
      out += "&quot;";
    else
      out += ch;
  }
  return out;
}

// Escapes, then `code` -> <code>code</code> and *emphasis* -> <em>emphasis</em>.
std::string html_inline(const std::string& t) {
  const std::string e = html_escape(t);
  std::string out;
  bool code = false, em = false;
  for (char ch : e) {
    if (ch == '`')
      out += (code = !code) ? "<code>" : "</code>";
    else if (ch == '*' && !code)
      out += (em = !em) ? "<em>" : "</em>";
    else
      out += ch;
  }
  if (code) out += "</code>";
  if (em) out += "</em>";
  return out;
}

const char* html_style =
    R"(body{font-family:"DejaVu Sans",Arial,sans-serif;max-width:60em;margin:2em auto;padding:0 1em;
color:#111;line-height:1.4;font-size:15px}
h1{font-size:1.6em;border-bottom:2px solid #333}h2{font-size:1.25em;margin-top:1.6em;border-bottom:1px solid #999}
table{border-collapse:collapse;margin:.6em 0;width:100%}th,td{border:1px solid #aaa;padding:.25em .5em;
vertical-align:top;text-align:left}th{background:#eee}td.num{text-align:right;white-space:nowrap}
code{font-family:"DejaVu Sans Mono",monospace;font-size:.92em;overflow-wrap:anywhere}
td:first-child code{white-space:nowrap;overflow-wrap:normal}
figure{margin:1em 0}figure svg{width:100%;height:auto;border:1px solid #ccc}figcaption{font-size:.92em;color:#333}
@media print{body{max-width:none;margin:0;font-size:10pt}h2{break-after:avoid}table,figure{break-inside:avoid}
a{color:inherit}}
@page{size:A4;margin:14mm})";

std::string render_html(const std::vector<Section>& doc, const std::string& svg) {
  std::string s =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<title>Calculation report: catching dam (granjump size)</title>\n<style>\n";
  s += html_style;
  s += "\n</style>\n</head>\n<body>\n<h1>Calculation report: catching dam (granjump size)</h1>\n";
  int n = 0;
  for (const auto& sec : doc) {
    s += fmt::format("<h2>{}. {}</h2>\n", ++n, html_inline(sec.title));
    for (const auto& b : sec.blocks) {
      if (b.kind == Block::paragraph) s += "<p>" + html_inline(b.text) + "</p>\n";
      if (b.kind == Block::list) {
        s += "<ul>\n";
        for (const auto& it : b.items) s += "<li>" + html_inline(it) + "</li>\n";
        s += "</ul>\n";
      }
      if (b.kind == Block::figure)
        s += "<figure>\n" + svg + "\n<figcaption>" + html_inline(b.text) + "</figcaption>\n</figure>\n";
      if (b.kind == Block::table) {
        s += "<table>\n<tr>";
        for (const auto& h : b.tab.header) s += "<th>" + html_inline(h) + "</th>";
        s += "</tr>\n";
        for (const auto& r : b.tab.rows) {
          s += "<tr>";
          for (std::size_t i = 0; i < r.size(); ++i) {
            double ignored = 0;
            const auto [end, ec] = std::from_chars(r[i].data(), r[i].data() + r[i].size(), ignored);
            const bool numeric = !r[i].empty() && ec == std::errc() && end == r[i].data() + r[i].size();
            s += (numeric ? "<td class=\"num\">" : "<td>") + html_inline(r[i]) + "</td>";
          }
          s += "</tr>\n";
        }
        s += "</table>\n";
      }
    }
  }
  return s + "</body>\n</html>\n";
}

// gnuplot's SVG without the XML prologue and DOCTYPE, for inlining in HTML.
std::string inline_svg(const std::string& svg) {
  const auto at = svg.find("<svg");
  return at == std::string::npos ? svg : svg.substr(at);
}

std::string gp_text(const std::string& s) {  // a gnuplot double-quoted string
  std::string out = "\"";
  for (char ch : s) out += ch == '"' || ch == '\\' ? std::string("\\") + ch : std::string(1, ch);
  return out + "\"";
}

std::string figure_script(const DesignResult& r, const fs::path& svg_out) {
  const ChainInput& x = r.input.chain;
  const ChainOutput& o = r.out;
  const bool jump = r.has_jump();
  // Without a jump the incoming flow runs to the dam: drawn as a jump of length 0 and h2 = h.
  const double h = x.h_m, L = jump ? o.length_m : 0, h2 = jump ? o.downstream_height_m : x.h_m;
  const double s = x.snow_depth_m, f = x.freeboard_m;
  const double top = o.required_height_m;
  const double x0 = -std::max({0.75 * L, 3 * h, 0.3 * top});
  const double xd = L + 0.3 * std::max({L, h2, 0.5 * top});  // dam's upstream face (schematic distance)
  const double w = 0.25 * top;                               // dam crest width (schematic)
  const double span = xd + w - x0;
  const double xa = xd + w + 0.04 * span;  // dimension arrows right of the dam
  const double dy = 0.02 * top;
  std::string g;
  g += "set encoding utf8\n";
  g += fmt::format("set terminal svg size 1000,640 dynamic enhanced font 'DejaVu Sans,13' background rgb 'white'\n");
  g += fmt::format("set output {}\n", gnuplot_quoted(svg_out));
  g += "set size ratio -1\nunset key\nset border 3\nset tics nomirror out\n";
  g += "set xlabel 'x along the slope [m]'\nset ylabel 'z normal to the slope [m]'\n";
  g += fmt::format(
      "set title {}\n",
      gp_text(fmt::format("Flow along the slope (ζ = {:g}°), to scale in the slope-aligned frame", r.input.slope_deg)));
  g += fmt::format("set xrange [{}:{}]\nset yrange [{}:{}]\n", x0 - 0.02 * span, xa + 0.5 * span, -0.16 * top,
                   1.12 * top);
  int obj = 0;
  auto poly = [&](const std::vector<std::pair<double, double>>& pts, const char* colour, const char* border) {
    std::string p = fmt::format("set object {} polygon from {},{}", ++obj, pts[0].first, pts[0].second);
    for (std::size_t i = 1; i < pts.size(); ++i) p += fmt::format(" to {},{}", pts[i].first, pts[i].second);
    p += fmt::format(" to {},{}", pts[0].first, pts[0].second);
    g += p + fmt::format(" fc rgb '{}' fs solid 1.0 border rgb '{}' back\n", colour, border);
  };
  if (s > 0) poly({{x0, 0}, {xd, 0}, {xd, s}, {x0, s}}, "#dfe9f5", "#7a9cc6");
  poly({{x0, s}, {x0, s + h}, {0, s + h}, {L, s + h2}, {xd, s + h2}, {xd, s}}, "#e0c48a", "#8a6a2a");
  poly({{xd, 0}, {xd + w, 0}, {xd + w, top}, {xd, top}}, "#9a9a9a", "#333333");
  int arrow = 0;
  auto dim_arrow = [&](double xa0, double ya, double xb, double yb) {
    g += fmt::format("set arrow {} from {},{} to {},{} heads size screen 0.008,25 lw 1.2 lc rgb '#000000' front\n",
                     ++arrow, xa0, ya, xb, yb);
  };
  auto line = [&](double xa0, double ya, double xb, double yb, const char* colour) {
    g += fmt::format("set arrow {} from {},{} to {},{} nohead dt 2 lw 1 lc rgb '{}' front\n", ++arrow, xa0, ya, xb, yb,
                     colour);
  };
  int label = 0;
  auto text = [&](double lx, double ly, const std::string& t, const char* align) {
    g += fmt::format("set label {} {} at {},{} {} front\n", ++label, gp_text(t), lx, ly, align);
  };
  // bed
  g += fmt::format("set arrow {} from {},0 to {},0 nohead lw 2 lc rgb '#000000' front\n", ++arrow, x0, xd + w);
  // incoming flow thickness and the jump length
  const double xh = x0 * 0.55;
  dim_arrow(xh, s, xh, s + h);
  text(x0 + 0.01 * span, s + h + 0.05 * top, fmt::format("incoming flow: h = {:.3g} m, ū = {:.3g} m/s", h, x.u_m_s),
       "left");
  if (jump) {
    dim_arrow(0, -0.07 * top, L, -0.07 * top);
    line(0, -0.1 * top, 0, s + h, "#555555");
    line(L, -0.1 * top, L, s + h2, "#555555");
    text(0.5 * L, -0.12 * top, fmt::format("jump length L = {:.4g} m (eq. 4.4)", L), "center");
    text(0.5 * L, s + 0.5 * (h + h2) + 0.06 * top, "jump", "right");
  } else {
    text(x0 + 0.01 * span, -0.1 * top, "no standing jump: the incoming flow reaches the dam", "left");
  }
  // heights at the dam
  if (s > 0) {
    dim_arrow(xa, 0, xa, s);
    text(xa + 0.015 * span, 0.5 * s, fmt::format("snow depth {:.3g} m", s), "left");
  }
  dim_arrow(xa, s, xa, s + h2);
  text(xa + 0.015 * span, s + 0.5 * h2,
       jump ? fmt::format("h_2 = {:.4g} m behind the jump", h2) : fmt::format("h = {:.4g} m, no jump", h2), "left");
  line(L, s + h2, xa, s + h2, "#8a6a2a");
  if (f > 0) {
    dim_arrow(xa, s + h2, xa, s + h2 + f);
    text(xa + 0.015 * span, s + h2 + 0.5 * f - dy, fmt::format("freeboard {:.3g} m", f), "left");
    line(xd, s + h2 + f, xa, s + h2 + f, "#555555");
  }
  const char* governing = o.governing == DamCriterion::energy_runup     ? "run-up"
                          : o.governing == DamCriterion::incoming_flow  ? "incoming flow"
                          : o.governing == DamCriterion::jump_augmented ? "jump"
                                                                        : "classic jump";
  text(xa + 0.015 * span, top + dy, fmt::format("crest {:.4g} m ({} governs)", top, governing), "left");
  line(xd, top, xa, top, "#333333");
  text(xd + 0.5 * w, 0.5 * top, "dam", "center");
  if (s > 0) text(x0 + 0.02 * span, 0.5 * s, "snow cover", "left");
  // a dummy plot: everything is drawn by objects, arrows and labels
  g += "plot NaN notitle\n";
  return g;
}

}  // namespace

std::string flow_figure_svg(const DesignResult& r) {
  std::error_code ec;
  const fs::path dir = fs::temp_directory_path() / fmt::format("granjump-report-{}", static_cast<long>(::getpid()));
  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(
        fmt::format("--report: cannot create a temporary directory for the figure: {}", ec.message()));
  struct Cleanup {
    fs::path d;
    ~Cleanup() {
      std::error_code e;
      fs::remove_all(d, e);
    }
  } cleanup{dir};
  const fs::path script = dir / "flow.gp", svg = dir / "flow.svg";
  std::ofstream(script) << figure_script(r, svg);
  run_gnuplot(script);
  std::ifstream in(svg, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.find("<svg") == std::string::npos) throw std::runtime_error("--report: gnuplot wrote no SVG for the figure");
  return text;
}

std::string calculation_report_text(const DesignCase& c, const DesignResult& r, ReportFormat format,
                                    const ReportRun& run, const std::string& figure) {
  const std::string sha = sha256_file(coefficient_file_path(r.input.coefficients, r.input.dim));
  const auto doc = build_document(c, r, run, sha);
  return format == ReportFormat::markdown ? render_markdown(doc, figure) : render_html(doc, inline_svg(figure));
}

std::vector<fs::path> write_calculation_report(const DesignCase& c, const DesignResult& r, const fs::path& file,
                                               const ReportRun& run) {
  const ReportFormat format = report_format(file);
  const std::string svg = flow_figure_svg(r);
  if (format == ReportFormat::html) {
    write_file_atomically(file, calculation_report_text(c, r, format, run, svg));
    return {file};
  }
  const fs::path fig = report_figure_path(file);
  const std::string text = calculation_report_text(c, r, format, run, fig.filename().string());
  write_file_atomically(fig, svg);
  write_file_atomically(file, text);
  return {file, fig};
}

}  // namespace granjump
