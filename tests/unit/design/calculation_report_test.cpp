// The calculation report (issue 18, item 1): formats, paths, SHA-256, defaults tagged, the load's lever arm.
#include "granjump/design/calculation_report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "granjump/core/coefficients.h"
#include "granjump/core/errors.h"

using namespace granjump;
namespace fs = std::filesystem;

namespace {

fs::path temp_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// The Markdown table row whose first cell is `first`.
std::string md_row(const std::string& md, const std::string& first) {
  std::istringstream in(md);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("| " + first + " |", 0) == 0) return line;
  return "";
}

DesignResult example_result(DesignCase& c) {
  c = read_case_file(fs::path(GRANJUMP_SOURCE_DIR) / "examples/catching-dam.toml");
  const DesignInput in = resolve_design_input(c);
  return size_dam(in, load_coefficients(in.coefficients, in.dim));
}

}  // namespace

// FIPS 180-2 test vectors: SHA-256("abc") and of the empty message.
TEST(CalculationReport, Sha256OfKnownMessages) {
  EXPECT_EQ(sha256_file(temp_file("gj_sha_abc.txt", "abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_file(temp_file("gj_sha_empty.txt", "")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_THROW(sha256_file(fs::temp_directory_path() / "gj_no_such_file"), InputError);
}

TEST(CalculationReport, FormatByExtension) {
  EXPECT_EQ(report_format("a/b.md"), ReportFormat::markdown);
  EXPECT_EQ(report_format("b.html"), ReportFormat::html);
  try {
    report_format("report.pdf");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--report 'report.pdf': unknown report format '.pdf'"), std::string::npos)
        << e.what();
  }
}

TEST(CalculationReport, OutputPathCheckedBeforeWork) {
  EXPECT_THROW(check_output_path(fs::temp_directory_path() / "gj-no-such-dir" / "r.md", "--report"), InputError);
  EXPECT_THROW(check_output_path(fs::temp_directory_path(), "--report"), InputError);
  const fs::path ok = fs::temp_directory_path() / "gj_report_probe.md";
  fs::remove(ok);
  EXPECT_NO_THROW(check_output_path(ok, "--report"));
  EXPECT_FALSE(fs::exists(ok));  // the probe leaves nothing behind
}

TEST(CalculationReport, ShellCommandLineRoundTrips) {
  EXPECT_EQ(shell_command_line({"granjump", "size", "--case", "examples/catching-dam.toml", "--note", "a b", "it's"}),
            "granjump size --case examples/catching-dam.toml --note 'a b' 'it'\\''s'");
}

// Defaulted inputs say "(default)" with the reason; given ones name their source.
TEST(CalculationReport, DefaultsAreTagged) {
  DesignCase c;
  const DesignResult r = example_result(c);
  const std::string md = calculation_report_text(c, r, ReportFormat::markdown, {"granjump size", "now", ""}, "f.svg");
  for (const char* key : {"`rho_p`", "`k`", "`phi_down`", "`mu_eff`", "`coefficients`"})
    EXPECT_NE(md_row(md, key).find("(default)"), std::string::npos) << key << ": " << md_row(md, key);
  // dem-3d's measured closure takes mu_b and computes the jump's friction from it; the report says so
  EXPECT_NE(md_row(md, "`mu_eff`").find("measured closure's input"), std::string::npos) << md_row(md, "`mu_eff`");
  EXPECT_NE(md_row(md, "`rho_p`").find("2500"), std::string::npos);
  for (const char* key : {"`h`", "`u`", "`snow_depth`", "`runup_lambda`", "`dim`"})
    EXPECT_EQ(md_row(md, key).find("(default)"), std::string::npos) << key << ": " << md_row(md, key);
  DesignCase flagged = c;
  flagged.rho_p = 917, flagged.origin["rho_p"] = "--rho-p";
  const DesignInput in = resolve_design_input(flagged);
  const DesignResult r2 = size_dam(in, r.coefficients);
  const std::string md2 = calculation_report_text(flagged, r2, ReportFormat::markdown, {"x", "now", ""}, "f.svg");
  EXPECT_NE(md_row(md2, "`rho_p`").find("`--rho-p`"), std::string::npos) << md_row(md2, "`rho_p`");
  EXPECT_EQ(md_row(md2, "`rho_p`").find("(default)"), std::string::npos);
}

// The load's resultant by hand from the example's printed numbers (`granjump size --case
// examples/catching-dam.toml --format json`, measured closure of dem-3d): earth pressure 104.109 kN/m at
// h2/3 = 1.30460 m, momentum flux 57.0432 kN/m at h2/2 = 1.95691 m, on 0.5 m of snow:
// (104.109 x 1.30460 + 57.0432 x 1.95691) / 161.152 + 0.5 = 2.0355 m.
TEST(CalculationReport, LoadActsAtTheResultantOfItsDistributions) {
  DesignCase c;
  const DesignResult r = example_result(c);
  const std::string md = calculation_report_text(c, r, ReportFormat::markdown, {"x", "now", ""}, "f.svg");
  const std::string row = md_row(md, "height of the load's resultant above the dam foot");
  ASSERT_FALSE(row.empty());
  EXPECT_NEAR(std::stod(row.substr(row.find("| ", 2) + 2)), 2.0355, 2e-4) << row;
}

// The HTML is one file: the figure is inline, nothing is loaded from elsewhere.
TEST(CalculationReport, HtmlIsSelfContained) {
  DesignCase c;
  const DesignResult r = example_result(c);
  const std::string svg = flow_figure_svg(r);
  const std::string html = calculation_report_text(c, r, ReportFormat::html, {"x", "now", ""}, svg);
  EXPECT_NE(html.find("<svg"), std::string::npos);
  EXPECT_EQ(html.find("<?xml"), std::string::npos);
  // gnuplot's SVG refers to its own point symbols (href='#gpPt7'); nothing may point outside the file
  EXPECT_FALSE(std::regex_search(html, std::regex(R"((href|src)\s*=\s*['"][^#'"])")));
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(url\(\s*[^#\s])")));
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_NE(html.find("@media print"), std::string::npos);
  // every labelled element of the figure is in it
  for (const char* label :
       {"incoming flow", "jump length L", "behind the jump", "snow depth", "freeboard", "dam", "crest"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
}
