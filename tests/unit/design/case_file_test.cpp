#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "granjump/core/errors.h"
#include "granjump/design/dam.h"

using namespace granjump;

namespace {
std::filesystem::path write_case(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}
std::string error_of(const std::filesystem::path& p) {
  try {
    resolve_design_input(read_case_file(p));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(CaseFile, ReadsBundledExample) {
  const DesignCase c = read_case_file(std::filesystem::path(GRANJUMP_SOURCE_DIR) / "examples/catching-dam.toml");
  EXPECT_EQ(*c.h, 1.2);
  EXPECT_EQ(*c.dim, "3d");
  EXPECT_NO_THROW(resolve_design_input(c));
}

TEST(CaseFile, UnknownKeyIsNamed) {
  const auto e = error_of(write_case("gj_unknown.toml", "h = 1.0\nspeed = 3.0\n"));
  EXPECT_NE(e.find("unknown key 'speed'"), std::string::npos) << e;
}

TEST(CaseFile, WrongTypeIsNamed) {
  const auto e = error_of(write_case("gj_type.toml", "h = \"one metre\"\n"));
  EXPECT_NE(e.find("key 'h' must be a number"), std::string::npos) << e;
}

TEST(CaseFile, UnparsableFileGivesLine) {
  const auto p = write_case("gj_syntax.toml", "h = 1.0\nu = = 3\n");
  const auto e = error_of(p);
  EXPECT_NE(e.find(p.string() + ":2:"), std::string::npos) << e;
}

TEST(CaseFile, OriginNamedInRangeErrors) {
  const auto p = write_case("gj_range.toml", "dim='2d'\nh = 1.0\nu = 3\nphi = 1.5\nslope_deg = 20\nd = 0.04\nmu_b = 0.2\n");
  const auto e = error_of(p);
  EXPECT_NE(e.find("phi (" + p.string() + ") = 1.5"), std::string::npos) << e;
}

TEST(CaseFile, FlagsOverrideFile) {
  DesignCase base = read_case_file(std::filesystem::path(GRANJUMP_SOURCE_DIR) / "examples/catching-dam.toml");
  DesignCase flags;
  flags.h = 2.0;
  flags.origin["h"] = "--h";
  overlay(base, flags);
  EXPECT_EQ(*base.h, 2.0);
  EXPECT_EQ(base.origin["h"], "--h");
  EXPECT_EQ(*base.u, 14.0);
}

TEST(CaseFile, MissingFileIsInputError) {
  EXPECT_THROW(read_case_file("/nonexistent/case.toml"), InputError);
}
