// Library-private: read a TOML input file, turning a missing file or a syntax error into an
// InputError that names the flag, the file, line and column.
#pragma once

#include <filesystem>
#include <fmt/format.h>
#include <toml++/toml.h>

#include "granjump/core/errors.h"

namespace granjump::detail {

inline toml::table parse_toml_input(const std::filesystem::path& file, const char* flag) {
  if (!std::filesystem::exists(file)) throw InputError(fmt::format("{}: no such file '{}'", flag, file.string()));
  try {
    return toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: not valid TOML: {}", file.string(), e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
}

}  // namespace granjump::detail
