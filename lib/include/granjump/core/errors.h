// Error hierarchy: the library throws, the CLI maps each type to an exit code.
#pragma once
#include <stdexcept>
#include <string>

namespace granjump {

// Bad user input (a field, flag or file): exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The input is valid but has no physical solution (e.g. F <= 1: no standing jump): exit code 3.
class NoJumpError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A numerical computation failed or a simulation became unstable: exit code 1.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Exit codes of the command-line tool, one per error type.
enum class ExitCode : int { ok = 0, internal = 1, input = 2, no_solution = 3 };

}  // namespace granjump
