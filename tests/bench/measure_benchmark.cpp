// The measurement's cost: coarse graining 10 snapshots of ~3000 grains on a 0.25d grid with a 2.5d
// support (the paper's settings), in 2-D and 3-D (width average), and the whole pipeline in 2-D.
// Run: build/tests/bench/bench_measure (Release). Figures in manuals/measure.md.
#include <benchmark/benchmark.h>

#include <random>

#include "../unit/measure/synthetic.h"
#include "granjump/measure/measure.h"

namespace {

using namespace granjump;
using namespace granjump::measure;

constexpr double d = 0.04, r = 0.02;

// 10 snapshots of a standing-jump-like layer along a 6 m chute: about 3000 grains each.
SnapshotSet scene(bool three_d) {
  std::mt19937_64 rng(1);
  SnapshotSet set;
  set.dim = three_d ? Dimension::three_d : Dimension::two_d;
  set.slope_deg = 24;
  set.d_m = d;
  set.width_m = 10 * 0.045;
  set.ignore_x_below_m = 0.3;
  // thickness 0.45 m upstream of x = 3 m rising to 1.4 m behind a "jump", scaled to about 3000 grains
  const double scale = three_d ? 0.12 : 1.2;
  auto top = [scale](double x) { return scale * (x < 3 ? 0.45 : x < 4 ? 0.45 + 0.95 * (x - 3) : 1.4); };
  auto u = [](double x) { return x < 3 ? 1.5 + 0.3 * x : x < 4 ? 2.4 - 1.6 * (x - 3) : 0.8; };
  for (int t = 0; t < 10; ++t) {
    set.snapshots.push_back(testing::stratified_packing(three_d, r, 0.045, 0, 6, 10, top, u, rng));
    set.snapshots.back().time_s = 0.3 * t;
  }
  return set;
}

void coarse_grain_10_snapshots(benchmark::State& state) {
  const bool three_d = state.range(0) == 3;
  const SnapshotSet set = scene(three_d);
  CoarseGrainOptions o;
  o.support_m = 2.5 * d, o.spacing_m = 0.25 * d, o.x_min_m = 0.3, o.x_max_m = 6, o.width_m = *set.width_m;
  o.slip_layer_m = d;
  std::size_t evaluations = 0;
  for (auto _ : state) {
    const CoarseFields f = coarse_grain(set, o);
    evaluations = f.kernel_evaluations;
    benchmark::DoNotOptimize(f.phi.data());
  }
  state.counters["grains_per_snapshot"] = static_cast<double>(set.snapshots.front().grains.size());
  state.counters["kernel_evaluations"] = static_cast<double>(evaluations);
}
BENCHMARK(coarse_grain_10_snapshots)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond);

void measure_jump_10_snapshots_2d(benchmark::State& state) {
  const SnapshotSet set = scene(false);
  for (auto _ : state) {
    const MeasureResult m = measure_jump(set, MeasureOptions{});
    benchmark::DoNotOptimize(m.length_m);
  }
  state.counters["grains_per_snapshot"] = static_cast<double>(set.snapshots.front().grains.size());
}
BENCHMARK(measure_jump_10_snapshots_2d)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
