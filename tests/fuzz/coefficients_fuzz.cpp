// libFuzzer target: a hand-written coefficient file through load_coefficients (as
// `granjump size --coefficients FILE.toml`), for both dimensions.
// Contract: InputError with a one-line message naming the file, or a set with finite positive
// alpha, beta, gamma = alpha beta (to 1e-3) and a finite gamma_log_sd >= 0.
#include <cmath>
#include <cstdint>

#include "fuzz_support.h"
#include "granjump/core/coefficients.h"
#include "granjump/core/errors.h"

using namespace granjump;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fuzz::write_scratch(data, size, "-coefficients.toml");
  for (Dimension dim : {Dimension::two_d, Dimension::three_d}) {
    try {
      const ScalingCoefficients c = load_coefficients(path.string(), dim);
      for (double v : {c.alpha, c.beta, c.gamma, c.gamma_log_sd}) fuzz::require_finite("coefficient", v);
      if (!(c.alpha > 0 && c.beta > 0 && c.gamma > 0 && c.gamma_log_sd >= 0))
        fuzz::violation("coefficient out of range", c.source_file);
      if (!(std::fabs(c.gamma - c.alpha * c.beta) <= 1e-3 * c.gamma)) fuzz::violation("gamma != alpha beta", c.source_file);
      if (c.name.empty() || c.provenance.empty()) fuzz::violation("set without name or provenance", c.source_file);
    } catch (const InputError& e) {
      fuzz::require_one_line("InputError", e.what());
      if (std::string(e.what()).find(path.string()) == std::string::npos)
        fuzz::violation("InputError does not name the file", e.what());
    }
  }
  return 0;
}
