// Throughput of the sweep's hot loop on examples/sweep-catching-dam.toml:
//   BM_SweepChain: ChainSweepModel::evaluate (validity checks + evaluate_chain) on blocks of 1024 samples;
//   BM_SweepTransform: the inverse-CDF transform of the 6 uncertain inputs;
//   BM_SweepDrawAndEvaluate/<method>: the whole sampling + chain stage, one thread (no statistics).
// items_per_second is samples per second per core (CPU time).
#include <benchmark/benchmark.h>

#include "granjump/uncertainty/sweep.h"

namespace {

const std::string spec_file = std::string(GRANJUMP_SOURCE_DIR) + "/examples/sweep-catching-dam.toml";

struct Fixture {
  granjump::SweepSpec spec = granjump::read_sweep_spec(spec_file);
  granjump::ScalingCoefficients coefficients = granjump::load_coefficients("provisional", granjump::Dimension::three_d);
  granjump::ChainSweepModel model{spec, coefficients};
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

}  // namespace

static void BM_SweepChain(benchmark::State& state) {
  auto& f = fixture();
  const auto m = f.model.marginals();
  const std::size_t n = 1024, d = m.size();
  std::vector<std::vector<double>> x(d, std::vector<double>(n)), out(5, std::vector<double>(n));
  for (std::size_t j = 0; j < d; ++j)
    for (std::size_t i = 0; i < n; ++i) x[j][i] = m[j].quantile((i * 7919 % n + 0.5) / n);
  std::vector<const double*> in;
  for (auto& c : x) in.push_back(c.data());
  std::vector<double*> o;
  for (auto& c : out) o.push_back(c.data());
  std::vector<std::uint8_t> status(n);
  for (auto _ : state) {
    f.model.evaluate(n, in.data(), o.data(), status.data());
    benchmark::DoNotOptimize(out[3][n / 2]);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
}
BENCHMARK(BM_SweepChain);

static void BM_SweepTransform(benchmark::State& state) {
  const auto m = fixture().model.marginals();
  double u = 0.5, s = 0;
  for (auto _ : state) {
    for (const auto& dist : m) s += dist.quantile(u);
    u = u < 0.999 ? u + 1e-4 : 1e-3;
  }
  benchmark::DoNotOptimize(s);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_SweepTransform);

static void BM_SweepDrawAndEvaluate(benchmark::State& state) {
  auto& f = fixture();
  granjump::SamplingOptions o;
  o.method = static_cast<granjump::SamplingMethod>(state.range(0));
  o.samples = 1 << 18;
  o.threads = 1;
  for (auto _ : state) {
    auto t = granjump::draw_and_evaluate(f.model.marginals(), f.model.rank_correlation(), f.model, o, false);
    benchmark::DoNotOptimize(t.outputs[3][0]);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * (1 << 18));
  state.SetLabel(granjump::to_string(o.method));
}
BENCHMARK(BM_SweepDrawAndEvaluate)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
