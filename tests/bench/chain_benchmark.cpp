// Cost of one evaluation of the design chain (Froude -> L/h -> augmented Belanger -> dam criteria).
#include <benchmark/benchmark.h>

#include "granjump/core/flow.h"
#include "granjump/design/chain.h"

// state.range(0): 0 = every root (GSL's closed form, as `size`), 1 = the physical root only (the sweep).
static void BM_Chain(benchmark::State& state) {
  const auto roots = state.range(0) ? granjump::BalanceRoots::physical : granjump::BalanceRoots::all;
  granjump::ChainInput in;
  in.h_m = 1.2, in.u_m_s = 14, in.phi = 0.45, in.slope_rad = granjump::degrees_to_radians(30), in.d_m = 0.04;
  in.phi_down = 0.64, in.mu_eff = 0.35;
  const granjump::ChainCoefficients c{38.5, 1.32, 38.5 * 1.32};
  granjump::ChainOutput out;
  double u = 10;
  for (auto _ : state) {
    in.u_m_s = u;
    u = u < 20 ? u + 1e-3 : 10;
    benchmark::DoNotOptimize(granjump::evaluate_chain(in, c, out, roots));
    benchmark::DoNotOptimize(out.required_height_m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Chain)->Arg(0)->Arg(1);

static void BM_BalanceOnly(benchmark::State& state) {
  double fr2 = 4;
  for (auto _ : state) {
    fr2 = fr2 < 100 ? fr2 + 1e-3 : 4;
    auto s = state.range(0) ? granjump::solve_augmented_belanger_largest({fr2, 1.4, 1.1, 1.0})
                            : granjump::solve_augmented_belanger({fr2, 1.4, 1.1, 1.0});
    benchmark::DoNotOptimize(s.height_ratio);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BalanceOnly)->Arg(0)->Arg(1);  // 0: closed form + polish, 1: largest-root Newton

BENCHMARK_MAIN();
