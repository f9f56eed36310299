// Error hierarchy: the library throws, the CLI maps each type to an exit code.
#pragma once
#include <stdexcept>
#include <string>

namespace granjump {

namespace detail {
// Every error message is one line (the CLI prints it as one line on stderr): control characters that
// come from user input (a newline in a quoted TOML key, a parser echoing the offending byte) are
// written as escapes, \n, \r, \t, \xHH.
inline std::string one_line(const std::string& s) {
  static constexpr char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const auto ch = static_cast<unsigned char>(c);
    if (ch == '\n') out += "\\n";
    else if (ch == '\r') out += "\\r";
    else if (ch == '\t') out += "\\t";
    else if (ch < 0x20 || ch == 0x7f) out += std::string("\\x") + hex[ch >> 4] + hex[ch & 15];
    else out += c;
  }
  return out;
}
}  // namespace detail

// Bad user input (a field, flag or file): exit code 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(detail::one_line(what)) {}
  explicit InputError(const char* what) : InputError(std::string(what)) {}
};

// The input is valid but has no physical solution (e.g. F <= 1: no standing jump): exit code 3.
class NoJumpError : public std::runtime_error {
 public:
  explicit NoJumpError(const std::string& what) : std::runtime_error(detail::one_line(what)) {}
  explicit NoJumpError(const char* what) : NoJumpError(std::string(what)) {}
};

// A numerical computation failed or a simulation became unstable: exit code 1.
class NumericalError : public std::runtime_error {
 public:
  explicit NumericalError(const std::string& what) : std::runtime_error(detail::one_line(what)) {}
  explicit NumericalError(const char* what) : NumericalError(std::string(what)) {}
};

// The tool ran to completion but a check it was asked to make failed (a paper fact in `validate`): exit 4.
class CheckFailedError : public std::runtime_error {
 public:
  explicit CheckFailedError(const std::string& what) : std::runtime_error(detail::one_line(what)) {}
};

// Exit codes of the command-line tool, one per error type.
enum class ExitCode : int { ok = 0, internal = 1, input = 2, no_solution = 3, check_failed = 4 };

}  // namespace granjump
