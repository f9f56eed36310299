// Where granjump looks for an input file given by a relative path (every subcommand alike).
#pragma once

#include <string>

namespace granjump {

// A relative input path is looked for, in order: (1) in the current directory; (2) if it starts with
// data/, in data_directory() ($GRANJUMP_DATA_DIR, the source tree's data/, or the installed
// share/granjump); (3) in the source tree granjump was built from (where examples/, data/ and tests/ are).
// It counts as found where the path, or for a pattern like dump.* its directory, exists. Absolute paths
// and paths found nowhere are returned unchanged, so an error names what was typed.
std::string resolve_input_path(const std::string& path);

// Where granjump keeps what it can rebuild (the DEM's inflow templates): $GRANJUMP_CACHE_DIR, else
// $XDG_CACHE_HOME/granjump, else $HOME/.cache/granjump; empty (keep nothing) when none is set.
std::string cache_directory();

}  // namespace granjump
