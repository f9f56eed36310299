// Flag parsing shared by the subcommands: documented ranges for counts and seeds, case-insensitive
// enums, numbers given with a unit, "did you mean" for a mistyped flag (issue 19 item 10, issue 18 item 3).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <initializer_list>
#include <string>

#include "granjump/dem/simulate.h"

namespace granjump::cli {

// An integer flag in [lo, hi]: accepts digits or an exact integer in scientific notation (1e5), rewrites it
// to digits for CLI11; anything else ("-5" for lo >= 0, "1e12" above hi, "2.5", a 25-digit seed) is refused
// naming the flag, the value and the range.
CLI::Validator integer_in(long long lo, std::uint64_t hi);

// A floating-point flag that must be finite (and > 0 when positive).
CLI::Validator finite_number(bool positive);

// A case-insensitive choice: "JSON" becomes "json"; anything else is refused listing the choices.
CLI::Validator one_of(std::initializer_list<const char*> choices);

// Lower-cases the value (enum flags whose choices the library checks, e.g. size --dim).
CLI::Validator lower_case();

// For every numeric option of every subcommand: a value with a unit suffix ("2m", "5m/s") is refused with
// a message naming the unit the flag implies (the "[unit]" at the end of its help text).
void refuse_unit_suffixes(CLI::App& app);

// After CLI11 refused the command line: for each unknown argument the nearest long flag of the subcommand
// parsed, or the nearest subcommand when none was recognised (prefix match, else edit distance), as
// "; did you mean --slope-deg (for --slope)?", or "" when none is close.
std::string did_you_mean(const CLI::App& app);

// The command line as given (main sets it), shell-quoted, for "re-run with" messages.
void set_command_line(int argc, char** argv);
std::string command_line();

// A DEM run's progress on one line of stderr (\r-rewritten): phase, simulated time, steps, steps/s, ETA.
void print_progress(const dem::Progress& p);

}  // namespace granjump::cli
