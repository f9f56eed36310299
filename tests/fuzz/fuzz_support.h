// Shared pieces of the libFuzzer targets: the input goes to a per-process scratch file (the parsers
// take paths, as the command line does), and the contract checks abort on a violation so that
// libFuzzer reports it as a crash with the input that caused it.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace granjump::fuzz {

inline std::filesystem::path write_scratch(const uint8_t* data, size_t size, const char* suffix) {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("granjump-fuzz-" + std::to_string(::getpid()) + suffix);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  return path;
}

[[noreturn]] inline void violation(const char* what, const std::string& detail) {
  std::fprintf(stderr, "granjump fuzz contract violated: %s: %s\n", what, detail.c_str());
  std::abort();
}

// Bad-input contract (issue 8, item 4): an error message is one non-empty line.
inline void require_one_line(const char* what, const std::string& message) {
  if (message.empty() || message.find('\n') != std::string::npos) violation(what, "message is not one line: " + message);
}

// No NaN or infinity is ever printed as an answer.
inline void require_finite(const char* name, double v) {
  if (!std::isfinite(v)) violation("non-finite result", name);
}

}  // namespace granjump::fuzz
