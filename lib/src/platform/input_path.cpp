#include "granjump/platform/input_path.h"

#include <cstdlib>
#include <filesystem>

#include "granjump/core/coefficients.h"

namespace granjump {

namespace fs = std::filesystem;

namespace {

// The path exists, or it is a pattern (dump.*) whose directory exists (the current one when it names none).
bool found(const fs::path& p) {
  std::error_code ec;
  if (fs::exists(p, ec)) return true;
  if (p.filename().string().find_first_of("*?[") == std::string::npos) return false;
  const fs::path dir = p.parent_path();
  return dir.empty() || fs::is_directory(dir, ec);
}

}  // namespace

std::string resolve_input_path(const std::string& path) {
  const fs::path p(path);
  if (path.empty() || p.is_absolute() || found(p)) return path;
  if (const auto first = p.begin(); first != p.end() && *first == "data") {
    const fs::path in_data = data_directory() / p.lexically_relative("data");
    if (found(in_data)) return in_data.string();
  }
  const fs::path source_data(GRANJUMP_SOURCE_DATA_DIR);
  std::error_code ec;
  if (fs::is_directory(source_data, ec)) {
    const fs::path in_source = source_data.parent_path() / p;
    if (found(in_source)) return in_source.string();
  }
  return path;
}

std::string cache_directory() {
  auto env = [](const char* name) -> std::string {
    const char* v = std::getenv(name);
    return v && *v ? std::string(v) : std::string();
  };
  if (std::string d = env("GRANJUMP_CACHE_DIR"); !d.empty()) return d;
  if (std::string d = env("XDG_CACHE_HOME"); !d.empty()) return d + "/granjump";
  if (std::string d = env("HOME"); !d.empty()) return d + "/.cache/granjump";
  return {};
}

}  // namespace granjump
