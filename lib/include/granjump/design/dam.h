// The design query behind `granjump size`: a case (file + flags) -> validated input ->
// the chain of chain.h -> a result that reports itself briefly, fully and as JSON.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "granjump/core/coefficients.h"
#include "granjump/design/chain.h"

namespace granjump {

// Every field optional: a case file fills it, command-line flags override it.
struct DesignCase {
  std::optional<std::string> dim, coefficients;
  std::optional<std::string> closure;  // "measured" or "paper" (default: the set's measured closure if it has one)
  std::optional<double> h, u, phi, slope_deg, d, phi_down, mu_b, mu_eff, mu, k, rho_p, snow_depth, freeboard,
      runup_lambda;
  std::optional<double> rho_bulk;             // bulk density phi rho_p [kg/m^3]: an alternative to rho_p or phi
  std::map<std::string, std::string> origin;  // field -> where it was set ("case.toml", "--h")
};

// One input field: its key (as in the case file, '_' for the flag's '-'), unit and meaning.
struct DesignField {
  const char* key;
  const char* unit;
  const char* meaning;
  std::optional<double> DesignCase::*member;
};
const std::vector<DesignField>& design_fields();
// rho_bulk, the bulk density rho = phi rho_p of the incoming flow (snow is given this way): a case-file key
// and `size` flag, not a sweep input, so it is kept out of design_fields().
const DesignField& bulk_density_field();

// Reads a case file (TOML, flat keys of design_fields() plus "dim" and "coefficients").
// Unknown keys, wrong types and unparsable files are InputErrors naming the file and key.
DesignCase read_case_file(const std::filesystem::path& file);

// Fields set in `over` replace those of `base`.
void overlay(DesignCase& base, const DesignCase& over);

struct DesignInput {
  Dimension dim = Dimension::three_d;
  ChainInput chain;
  double slope_deg = 0;
  std::optional<double> mu_b, mu;  // for the studied-range checks
  bool phi_down_defaulted = false, mu_eff_defaulted = false, k_defaulted = false;
  std::string coefficients;
  std::string closure;  // "", "measured" or "paper" (DesignCase::closure)
  // When rho_bulk was given: its value and the relation that gave phi or rho_p from it, with the numbers
  // ("rho_p = rho_bulk / phi = 300 / 0.45 = 666.7 kg/m^3"), printed by every report.
  std::optional<double> rho_bulk_kg_m3;
  std::string density_relation;
};

// Checks every field (presence, finiteness, physical range) and applies the documented defaults.
// Throws InputError: "<field> (<origin>) = <value> <unit>: expected <range>".
// rho_bulk with phi gives rho_p = rho_bulk/phi; with rho_p it gives phi = rho_bulk/rho_p; all three must
// agree to 0.1 % (rho_bulk = phi rho_p), else an InputError naming the three and where each came from.
DesignInput resolve_design_input(const DesignCase& c);

// The chain's coefficients for a case: the set's law, with its measured closure ([closure] of the file) unless
// the case asks for the paper's (closure = "paper") or the set has none. InputError when closure = "measured"
// and the set has none, or when the measured closure is used and the case gives mu_eff or k (inputs of the
// paper's closure only: the measured one computes both).
ChainCoefficients chain_coefficients(const DesignInput& in, const ScalingCoefficients& c);
// One line naming the closure a result used and its measured h2 error, for every report: "closure: " and
// closure_description (which reports that head their own line use alone).
std::string closure_summary(const ChainCoefficients& chain, const ScalingCoefficients& c);
std::string closure_description(const ChainCoefficients& chain, const ScalingCoefficients& c);

struct DesignResult {
  DesignInput input;
  ScalingCoefficients coefficients;
  ChainOutput out;
  ChainCoefficients chain;         // the law and the closure used
  std::string closure;             // closure_summary()
  std::string root_choice;         // why the balance root was chosen, or why none was ("" when F <= 1)
  std::string jump_absent_reason;  // "" when a jump forms; else why not (the dam is sized without it)
  std::vector<std::string> warnings;

  bool has_jump() const { return out.jump_formed(); }

  std::string brief_report() const;
  std::string full_report() const;
  std::string to_json() const;  // keys documented in manuals/user-guide.md
};

// Sizes the dam for every valid input: without a standing jump (F <= 1, or no physical root of the
// balance) by the criteria that remain, with jump_absent_reason set. Throws InputError when an
// intermediate value is not representable in double precision (naming the most extreme input).
DesignResult size_dam(const DesignInput& input, const ScalingCoefficients& coefficients);

// The paper's studied ranges (manuals/design.md §3; paper sec. 2.1): warnings for inputs outside them.
std::vector<std::string> studied_range_warnings(const DesignInput& input);

// The coefficient set's calibrated domain ([domain] of its file): one warning naming every group
// outside its range (F, h/d, phi, zeta, mu_b, and L/h with a jump), or saying the set records none.
std::vector<std::string> domain_warnings(const DesignInput& input, const ChainOutput& out,
                                         const ScalingCoefficients& coefficients);

}  // namespace granjump
