// libFuzzer target: a hand-written DEM scene through load_scene (every fidelity level), as
// `granjump simulate --scene FILE [--fidelity L]` reads it before running anything.
// Contract: InputError with a one-line message, or a scene whose binary contact time is finite and
// positive (the time-step guard divides by it).
#include <cmath>
#include <cstdint>

#include "fuzz_support.h"
#include "granjump/core/errors.h"
#include "granjump/dem/scene.h"

using namespace granjump;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fuzz::write_scratch(data, size, "-scene.toml");
  for (const char* fidelity : {"", "paper", "medium", "quick"}) {
    try {
      const dem::Scene s = *fidelity ? dem::load_scene(path, fidelity) : dem::load_scene(path);
      const double tc = dem::binary_contact_time_s(s);
      if (!(std::isfinite(tc) && tc > 0)) fuzz::violation("scene loaded with a non-positive contact time", path.string());
    } catch (const InputError& e) {
      fuzz::require_one_line("InputError", e.what());
    }
  }
  return 0;
}
