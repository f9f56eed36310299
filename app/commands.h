// Each subcommand registers its options and a callback on the CLI11 app.
#pragma once

#include <CLI/CLI.hpp>

namespace granjump::cli {

void register_size(CLI::App& app);

}  // namespace granjump::cli
