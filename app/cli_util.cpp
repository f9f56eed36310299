#include "cli_util.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "granjump/design/calculation_report.h"
#include "granjump/validation/calibration.h"

namespace granjump::cli {

namespace {

std::string lower(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

std::string range_text(long long lo, std::uint64_t hi) { return fmt::format("an integer from {} to {}", lo, hi); }

// The unit a flag implies: the last "[...]" of its help text ("thickness h [m]" -> "m").
std::string implied_unit(const CLI::Option& opt) {
  const std::string& d = opt.get_description();
  const auto close = d.rfind(']');
  const auto open = close == std::string::npos ? std::string::npos : d.rfind('[', close);
  if (open == std::string::npos) return "";
  return d.substr(open + 1, close - open - 1);
}

// "2m" -> {"2", "m"}; "5 m/s" -> {"5", "m/s"}; no number or no suffix -> {}.
std::pair<std::string, std::string> split_unit_suffix(const std::string& v) {
  const char* begin = v.c_str();
  char* end = nullptr;
  std::strtod(begin, &end);
  if (end == begin || !std::any_of(begin, static_cast<const char*>(end),
                                   [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
    return {};
  std::string rest(end);
  const auto first = rest.find_first_not_of(' ');
  if (first == std::string::npos) return {};
  rest = rest.substr(first);
  const auto c = static_cast<unsigned char>(rest.front());
  if (!(std::isalpha(c) || c == '/' || c == '%' || c == '*' || c == '^' || c >= 0x80)) return {};
  return {std::string(begin, static_cast<const char*>(end)), rest};
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

CLI::Validator integer_in(long long lo, std::uint64_t hi) {
  return CLI::Validator(
      [lo, hi](std::string& v) -> std::string {
        const std::string refused = fmt::format("{} is not {}", v, range_text(lo, hi));
        std::string s = v;
        if (!s.empty() && s.front() == '+') s.erase(0, 1);
        const bool negative = !s.empty() && s.front() == '-';
        const std::string digits = negative ? s.substr(1) : s;
        if (!digits.empty() && std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
          std::uint64_t magnitude = 0;
          const auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), magnitude);
          if (ec != std::errc() || p != digits.data() + digits.size())
            return fmt::format("{}: out of range, expected {}", v, range_text(lo, hi));
          if (negative) {
            if (lo >= 0 || magnitude > static_cast<std::uint64_t>(-(lo + 1)) + 1)
              return fmt::format("{}: out of range, expected {}", v, range_text(lo, hi));
            v = "-" + std::to_string(magnitude);
            return "";
          }
          if ((lo > 0 && magnitude < static_cast<std::uint64_t>(lo)) || magnitude > hi)
            return fmt::format("{}: out of range, expected {}", v, range_text(lo, hi));
          v = std::to_string(magnitude);
          return "";
        }
        // Scientific notation ("1e5"): exact integers below 2^53 only.
        char* end = nullptr;
        const double x = std::strtod(s.c_str(), &end);
        if (s.empty() || *end != '\0' || !std::isfinite(x) || x != std::floor(x)) return refused;
        if (x < static_cast<double>(lo) || x > static_cast<double>(hi))
          return fmt::format("{}: out of range, expected {}", v, range_text(lo, hi));
        if (std::fabs(x) > 9007199254740992.0) return fmt::format("{}: give this integer in digits", v);
        v = fmt::format("{}", static_cast<long long>(x));
        return "";
      },
      "", "integer range");
}

CLI::Validator finite_number(bool positive) {
  return CLI::Validator(
      [positive](std::string& v) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0') return fmt::format("{} is not a number", v);
        if (!std::isfinite(x) || (positive && !(x > 0)))
          return fmt::format("{}: out of range, expected a finite number{}", v, positive ? " > 0" : "");
        return "";
      },
      "", "finite number");
}

CLI::Validator one_of(std::initializer_list<const char*> choices) {
  std::vector<std::string> list(choices.begin(), choices.end());
  return CLI::Validator(
      [list](std::string& v) -> std::string {
        const std::string l = lower(v);
        for (const auto& c : list)
          if (c == l) {
            v = c;
            return "";
          }
        std::string all;
        for (const auto& c : list) all += (all.empty() ? "" : ",") + c;
        return fmt::format("{} not in {{{}}}", v, all);
      },
      "", "choice");
}

CLI::Validator lower_case() {
  return CLI::Validator(
      [](std::string& v) -> std::string {
        v = lower(v);
        return "";
      },
      "", "lower case");
}

void refuse_unit_suffixes(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands({})) {
    for (CLI::Option* opt : sub->get_options()) {
      const std::string type = opt->get_type_name();
      if (type.find("FLOAT") == std::string::npos && type.find("INT") == std::string::npos) continue;
      const std::string unit = implied_unit(*opt);
      const std::string name = opt->get_name();
      // A transform runs before the option's checks, so the unit is named before any range message.
      opt->transform(CLI::Validator(
          [unit, name](std::string& v) -> std::string {
            const auto [number, suffix] = split_unit_suffix(v);
            if (suffix.empty()) return "";
            if (unit.empty()) return fmt::format("'{}' has a suffix ('{}'); {} takes a plain number", v, suffix, name);
            if (unit == "-")
              return fmt::format("'{}' has a unit ('{}'), but {} is dimensionless: give {} {}", v, suffix, name, name,
                                 number);
            return fmt::format("'{}' has a unit ('{}'); the unit is implied ({}): give {} {}", v, suffix, unit, name,
                               number);
          },
          "", "no unit suffix"));
    }
  }
}

std::string did_you_mean(const CLI::App& app) {
  const CLI::App* sub = nullptr;
  for (const CLI::App* s : app.get_subcommands())
    if (s->parsed()) sub = s;
  if (!sub) {  // no subcommand recognised: the nearest subcommand name
    std::string out;
    for (const std::string& arg : app.remaining()) {
      if (arg.empty() || arg.front() == '-') continue;
      std::string best;
      std::size_t best_score = std::max<std::size_t>(2, arg.size() / 3) + 1;
      for (const CLI::App* s : app.get_subcommands({})) {
        const std::size_t score =
            s->get_name().rfind(lower(arg), 0) == 0 ? 0 : edit_distance(lower(arg), s->get_name());
        if (score < best_score) best_score = score, best = s->get_name();
      }
      if (!best.empty()) out += fmt::format("; did you mean {} (for {})?", best, arg);
    }
    return out;
  }
  std::vector<std::string> extras = sub->remaining();
  const std::vector<std::string> top = app.remaining();
  extras.insert(extras.end(), top.begin(), top.end());
  std::string out;
  for (std::string arg : extras) {
    if (arg.rfind("--", 0) != 0 || arg.size() < 3) continue;
    if (const auto eq = arg.find('='); eq != std::string::npos) arg = arg.substr(0, eq);
    const std::string typed = lower(arg.substr(2));
    std::string best;
    std::size_t best_score = static_cast<std::size_t>(-1);
    for (const CLI::Option* opt : sub->get_options()) {
      for (const std::string& name : opt->get_lnames()) {
        // A flag the typed text begins (--slope -> --slope-deg) is the nearest; then the edit distance.
        const bool prefix = name.rfind(typed, 0) == 0;
        const std::size_t score = prefix ? 0 : edit_distance(typed, name);
        const std::size_t allowed = std::max<std::size_t>(2, typed.size() / 3);
        if (score <= allowed && score < best_score) best_score = score, best = "--" + name;
      }
    }
    if (!best.empty()) out += fmt::format("; did you mean {} (for {})?", best, arg);
  }
  return out;
}

namespace {
std::vector<std::string>& stored_argv() {
  static std::vector<std::string> argv;
  return argv;
}
}  // namespace

void set_command_line(int argc, char** argv) { stored_argv().assign(argv, argv + argc); }

std::string command_line() { return shell_command_line(stored_argv()); }

void print_progress(const dem::Progress& p) {
  if (p.steps_planned > 0)
    fmt::print(stderr, "\r[{}] t = {:.2f} s, step {}/{}, {:.0f} steps/s, ETA {:.0f} s   ", p.phase, p.time_s,
               p.steps_done, p.steps_planned, p.steps_per_second, p.eta_s < 0 ? 0.0 : p.eta_s);
  else
    fmt::print(stderr, "\r[{}] t = {:.2f} s, step {}, {:.0f} steps/s   ", p.phase, p.time_s, p.steps_done,
               p.steps_per_second);
  std::fflush(stderr);
}

}  // namespace granjump::cli
