// Each subcommand registers its options and a callback on the CLI11 app.
#pragma once

#include <CLI/CLI.hpp>

namespace granjump::cli {

void register_size(CLI::App& app);
void register_export(CLI::App& app);
void register_sweep(CLI::App& app);
void register_calibrate(CLI::App& app);
void register_validate(CLI::App& app);
void register_measure(CLI::App& app);
void register_simulate(CLI::App& app);

}  // namespace granjump::cli
