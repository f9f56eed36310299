// libFuzzer target: a hand-written case file through read_case_file -> resolve_design_input ->
// size_dam -> the three reports, as `granjump size --case FILE` does (with fixed coefficients, so
// the run never touches data/; the coefficient loader has its own target).
// Contract: InputError or NoJumpError with a one-line message, or a result whose every number is
// finite. Anything else (another exception, a sanitizer report, a hang) is a bug.
#include <cstdint>

#include "fuzz_support.h"
#include "granjump/core/errors.h"
#include "granjump/design/dam.h"

using namespace granjump;

namespace {
ScalingCoefficients fixed_coefficients(Dimension dim) {
  ScalingCoefficients c;
  c.name = "fuzz", c.dim = dim, c.provisional = true;
  c.alpha = 33.808164, c.beta = 1.289377, c.gamma = 43.591483, c.gamma_log_sd = 0.28;
  c.provenance = "fixed in the fuzz target", c.source_file = "tests/fuzz/case_file_fuzz.cpp";
  return c;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fuzz::write_scratch(data, size, ".toml");
  try {
    const DesignInput input = resolve_design_input(read_case_file(path));
    const DesignResult r = size_dam(input, fixed_coefficients(input.dim));
    const ChainOutput& o = r.out;
    const double reported[] = {o.froude, o.froude_minus_one, o.froude_classic, o.slip_velocity_m_s, o.froude_basal,
                               o.length_over_h, o.length_over_d, o.length_m, o.lambda, o.density_ratio,
                               o.height_ratio, o.height_ratio_classic, o.downstream_height_m,
                               o.downstream_velocity_m_s, o.downstream_froude_classic, o.downstream_froude,
                               o.criterion_height_m[0], o.criterion_height_m[1], o.criterion_height_m[2],
                               o.required_height_m, o.load_pressure_n_m, o.load_momentum_n_m,
                               o.load_per_width_n_m, o.balance.residual_relative, o.balance.condition_number};
    for (double v : reported) fuzz::require_finite("size_dam output", v);
    if (!(o.balance.residual_relative <= 1e-12)) fuzz::violation("balance residual above 1e-12", r.root_choice);
    (void)r.brief_report();
    (void)r.full_report();
    (void)r.to_json();
  } catch (const InputError& e) {
    fuzz::require_one_line("InputError", e.what());
  } catch (const NoJumpError& e) {
    fuzz::require_one_line("NoJumpError", e.what());
  }
  return 0;
}
