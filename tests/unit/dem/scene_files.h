// Scene files for the dem tests: a scene text written to a temporary file, and the InputError it is refused with.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "granjump/core/errors.h"
#include "granjump/dem/scene.h"

namespace granjump::dem::testing {

inline std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / ("granjump-dem-" + name);
  std::ofstream(p) << text;
  return p;
}

// The message load_scene refuses the file with, "" when it loads.
inline std::string message_of(const std::filesystem::path& p) {
  try {
    (void)load_scene(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace granjump::dem::testing
