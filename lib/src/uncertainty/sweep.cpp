#include "granjump/uncertainty/sweep.h"

#include <gsl/gsl_cdf.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <iterator>
#include <limits>
#include <numeric>
#include <optional>
#include <nlohmann/json.hpp>

#include "granjump/platform/atomic_file.h"
#include "granjump/core/errors.h"
#include "granjump/design/dam.h"

namespace granjump {

int default_replicates(SamplingMethod m) { return m == SamplingMethod::qmc ? 8 : 16; }

void apply_spec_defaults(const SweepSpec& spec, SweepSettings& s, const std::vector<std::string>& cli) {
  auto from_cli = [&](const char* name) { return std::find(cli.begin(), cli.end(), name) != cli.end(); };
  const std::string where = spec.source.empty() ? "spec" : spec.source;
  if (spec.method && !from_cli("method")) s.sampling.method = parse_sampling_method(*spec.method, where + ": sweep.method");
  if (spec.sequence && !from_cli("sequence"))
    s.sampling.sequence = parse_qmc_sequence(*spec.sequence, where + ": sweep.sequence");
  if (spec.samples && !from_cli("samples")) s.sampling.samples = *spec.samples;
  if (spec.seed && !from_cli("seed")) s.sampling.seed = *spec.seed;
  if (spec.replicates && !from_cli("replicates")) s.sampling.replicates = *spec.replicates;
  if (!from_cli("replicates") && !spec.replicates) s.sampling.replicates = default_replicates(s.sampling.method);
  if (spec.quantiles && !from_cli("quantiles")) s.quantiles = *spec.quantiles;
  if (spec.confidence && !from_cli("confidence")) s.confidence = *spec.confidence;
  if (spec.dam_height_m && !from_cli("dam-height")) s.dam_height_m = spec.dam_height_m;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

bool replicated(const SweepSettings& s) { return s.sampling.method != SamplingMethod::mc; }

// "F [1.392, 7.578], h/d [...], ...": the recorded ranges of a calibrated domain.
std::string domain_text(const CoefficientDomain& d) {
  std::string s;
  const std::pair<const char*, const ValueRange*> keys[] = {{"F", &d.froude},  {"h/d", &d.h_over_d},
                                                            {"phi", &d.phi},   {"slope_deg", &d.zeta_deg},
                                                            {"mu_b", &d.mu_b}, {"L/h", &d.length_over_h}};
  for (const auto& [name, r] : keys)
    if (r->recorded) s += fmt::format("{}{} [{:g}, {:g}]", s.empty() ? "" : ", ", name, r->lo, r->hi);
  return s;
}

struct OutputWork {
  OutputSummary summary;
  double level_lo = 0, level_hi = 0;  // q_0.001, q_0.999 (exceedance range)
};

OutputWork summarise(const SampleTable& t, SweepOutput out, const SweepSettings& s) {
  OutputWork w;
  OutputSummary& r = w.summary;
  r.output = out;
  const auto col = static_cast<std::size_t>(out);
  const double* x = t.outputs[col].data();
  const std::uint8_t* st = t.status.data();
  const KeptStatus* kept = &t.kept[col];
  // Replicate by replicate (mc: one segment); the column is read in place, never copied or reordered.
  // Mean, sd, min and max from the moments the sampling loop took per group (in group order).
  const auto& off = t.replicate_offsets;
  const std::size_t reps = off.size() - 1;
  std::vector<RunningMoments> seg(reps);
  const bool have_groups = t.group_moments.size() + 1 == t.group_offsets.size() && !t.group_offsets.empty();
  for (std::size_t g = 0, q = 0; g < reps; ++g) {
    if (!have_groups) {
      seg[g] = RunningMoments::of(x + off[g], st + off[g], off[g + 1] - off[g], kept);
      continue;
    }
    for (; q + 1 < t.group_offsets.size() && t.group_offsets[q + 1] <= off[g + 1]; ++q) seg[g].merge(t.group_moments[q][col]);
  }
  RunningMoments all;
  for (const auto& m : seg) all.merge(m);
  const std::size_t n = all.n;
  r.mean = all.mean;
  r.min = all.min, r.max = all.max;
  r.sd = n > 1 ? std::sqrt(all.m2 / static_cast<double>(n - 1)) : 0.0;
  if (n == 0) return w;  // no sample has this output (L, L/h, h2 when no sample forms a jump)
  // Ranks wanted: per replicate (replicated designs) the quantiles; pooled the quantiles, their
  // order-statistic interval ranks (mc) and, for the required height, q_0.001 and q_0.999.
  std::vector<std::vector<std::size_t>> seg_ranks(reps);
  if (replicated(s))
    for (std::size_t g = 0; g < reps; ++g)
      if (seg[g].n > 0)
        for (double p : s.quantiles) seg_ranks[g].push_back(quantile_rank(seg[g].n, p));
  std::vector<std::size_t> ranks;
  for (double p : s.quantiles) {
    ranks.push_back(quantile_rank(n, p));
    if (!replicated(s)) {
      const auto [l, u] = order_statistic_interval(n, p, s.confidence);
      ranks.push_back(l), ranks.push_back(u);
    }
  }
  const bool levels = out == SweepOutput::required_height_m;  // the exceedance curve's range
  if (levels) ranks.push_back(quantile_rank(n, 0.001)), ranks.push_back(quantile_rank(n, 0.999));
  const SegmentedOrderStatistics os = segmented_order_statistics(x, st, off, seg_ranks, ranks, all.min, all.max, kept);
  std::size_t k = 0;
  for (double p : s.quantiles) {
    QuantileEstimate q;
    q.p = p, q.value = os.pooled[k++];
    if (!replicated(s)) q.interval = {os.pooled[k], os.pooled[k + 1]}, k += 2;
    r.quantiles.push_back(q);
  }
  if (levels) w.level_lo = os.pooled[k], w.level_hi = os.pooled[k + 1];
  if (!replicated(s)) {
    const double half = n > 1 ? gsl_cdf_tdist_Pinv(0.5 + 0.5 * s.confidence, static_cast<double>(n - 1)) * r.sd /
                                    std::sqrt(static_cast<double>(n))
                              : 0.0;
    r.mean_interval = {r.mean - half, r.mean + half};
    return w;
  }
  // Replicated designs: the spread of the R replicate estimates.
  std::vector<double> means;
  std::vector<std::vector<double>> qs(s.quantiles.size());
  for (std::size_t g = 0; g < reps; ++g) {
    if (seg[g].n == 0) continue;
    means.push_back(seg[g].mean);
    for (std::size_t i = 0; i < qs.size(); ++i) qs[i].push_back(os.segment[g][i]);
  }
  r.mean_interval = replicate_interval(means, r.mean, s.confidence);
  for (std::size_t i = 0; i < qs.size(); ++i) r.quantiles[i].interval = replicate_interval(qs[i], r.quantiles[i].value, s.confidence);
  return w;
}

// P(required height > H) for every level of `levels` (ascending, evenly spaced) and for the extra
// level (the dam height, if any), with intervals: one pass over the column, cut into chunks inside one
// group each, counted independently (count(c) may run in parallel; integer counts, so the sums do not
// depend on the thread count).
class ExceedanceCounts {
 public:
  ExceedanceCounts(const SampleTable& t, std::vector<double> levels, std::optional<double> extra)
      : t_(t), levels_(std::move(levels)), extra_(extra) {
    const auto& off = t.replicate_offsets;
    for (std::size_t g = 0; g + 1 < off.size(); ++g)
      for (std::size_t i = off[g]; i < off[g + 1]; i += chunk) chunks_.emplace_back(g, i);
    below_.resize(chunks_.size());
    const std::size_t m = levels_.size();
    const double span = levels_.back() - levels_.front();
    inv_step_ = m > 1 && span > 0 ? static_cast<double>(m - 1) / span : 0.0;
  }
  std::size_t chunk_count() const { return chunks_.size(); }

  // below_[c][j]: samples of chunk c with exactly j levels < x; [m + 1]: above the extra level; [m + 2]:
  // without a design value.
  void count(std::size_t c) {
    const auto [g, first] = chunks_[c];
    const std::size_t last = std::min(first + chunk, t_.replicate_offsets[g + 1]), m = levels_.size();
    const double* x = t_.outputs[static_cast<std::size_t>(SweepOutput::required_height_m)].data();
    const double extra = extra_.value_or(std::numeric_limits<double>::infinity());
    const KeptStatus& kept = t_.kept[static_cast<std::size_t>(SweepOutput::required_height_m)];
    std::vector<std::size_t> b(m + 3, 0);
    for (std::size_t i = first; i < last; ++i) {
      if (!kept[t_.status[i]]) {
        ++b[m + 2];
        continue;
      }
      // Number of levels below x (= lower_bound's index): guessed from the even spacing, then made
      // exact against the levels themselves.
      const double guess = (x[i] - levels_.front()) * inv_step_;  // truncated: the loops below make it exact
      std::size_t j = guess > 0 ? (guess < static_cast<double>(m) ? static_cast<std::size_t>(guess) : m) : 0;
      while (j > 0 && !(levels_[j - 1] < x[i])) --j;
      while (j < m && levels_[j] < x[i]) ++j;
      ++b[j];
      b[m + 1] += x[i] > extra;
    }
    below_[c] = std::move(b);
  }

  // The estimates of the levels and, last, of the extra level (if any).
  std::vector<ProbabilityEstimate> estimates(const SweepSettings& s) const {
    const std::size_t reps = t_.replicate_offsets.size() - 1, m = levels_.size();
    // counts[g][j] = samples of group g with x > level j (j = m: the extra level); valid[g] = samples with a
    // design value (with or without a jump).
    std::vector<std::vector<std::size_t>> counts(reps, std::vector<std::size_t>(m + 1, 0));
    std::vector<std::size_t> valid(reps, 0);
    for (std::size_t c = 0; c < chunks_.size(); ++c) {
      const std::size_t g = chunks_[c].first;
      const std::vector<std::size_t>& b = below_[c];
      for (std::size_t j = 0; j <= m; ++j) valid[g] += b[j];
      // x > levels[j] <=> more than j levels are below x.
      std::size_t acc = 0;
      for (std::size_t j = m; j-- > 0;) {
        acc += b[j + 1];
        counts[g][j] += acc;
      }
      counts[g][m] += b[m + 1];
    }
    std::size_t n_valid = 0;
    for (auto v : valid) n_valid += v;
    std::vector<ProbabilityEstimate> out;
    for (std::size_t j = 0; j < m + (extra_ ? 1 : 0); ++j) {
      std::size_t k = 0;
      for (std::size_t g = 0; g < reps; ++g) k += counts[g][j];
      ProbabilityEstimate e;
      e.level_m = j < m ? levels_[j] : *extra_;
      e.probability = static_cast<double>(k) / static_cast<double>(n_valid);
      if (!replicated(s)) {
        e.interval = clopper_pearson(k, n_valid, s.confidence);
      } else {
        std::vector<double> ps;
        for (std::size_t g = 0; g < reps; ++g)
          if (valid[g]) ps.push_back(static_cast<double>(counts[g][j]) / static_cast<double>(valid[g]));
        e.interval = replicate_interval(ps, e.probability, s.confidence);
        e.interval.lo = std::max(0.0, e.interval.lo), e.interval.hi = std::min(1.0, e.interval.hi);
      }
      out.push_back(e);
    }
    return out;
  }

 private:
  static constexpr std::size_t chunk = std::size_t{1} << 16;
  const SampleTable& t_;
  std::vector<double> levels_;
  std::optional<double> extra_;
  double inv_step_ = 0;
  std::vector<std::pair<std::size_t, std::size_t>> chunks_;  // (group, first sample)
  std::vector<std::vector<std::size_t>> below_;
};

}  // namespace

SweepResult run_sweep(const SweepSpec& spec, const SweepSettings& settings, const ProgressFn& progress) {
  for (double p : settings.quantiles)
    if (!(p > 0 && p < 1)) throw InputError(fmt::format("--quantiles: {} is not a probability in (0, 1)", p));
  if (settings.quantiles.empty()) throw InputError("--quantiles: give at least one probability in (0, 1)");
  if (!(settings.confidence > 0 && settings.confidence < 1))
    throw InputError(fmt::format("--confidence = {}: expected 0 < confidence < 1", settings.confidence));
  if (settings.dam_height_m && !(*settings.dam_height_m > 0))
    throw InputError(fmt::format("--dam-height = {} m: expected a dam height > 0 m", *settings.dam_height_m));
  settings.sampling.validate();

  SweepResult r;
  r.spec = spec;
  r.settings = settings;
  const Dimension dim = spec.dim == "2d" ? Dimension::two_d : Dimension::three_d;
  // A set fitted at a fidelity with a recorded bias is used corrected, the bias's uncertainty in gamma's sd.
  r.coefficients =
      bias_corrected(load_coefficients(spec.coefficients.empty() ? default_coefficient_set() : spec.coefficients, dim));
  if (!r.coefficients.correction.empty())
    r.warnings.push_back(fmt::format("coefficients '{}' ({}): {}", r.coefficients.name, r.coefficients.source_file,
                                     r.coefficients.correction));
  const ChainSweepModel model(spec, r.coefficients);
  r.closure = closure_summary(ChainCoefficients{r.coefficients.alpha, r.coefficients.beta, r.coefficients.gamma,
                                                model.closure()},
                              r.coefficients);
  r.closure_measured = model.closure().active;
  r.uncertain = model.uncertain();
  r.threads = sweep_thread_count(settings.sampling);
  r.samples = settings.sampling.samples;

  const auto t0 = Clock::now();
  SamplingOptions sampling = settings.sampling;
  if (sampling.method == SamplingMethod::qmc && settings.qmc_importance_order && r.uncertain.size() > 1 &&
      sampling.qmc_coordinates.empty()) {
    // A pilot Saltelli design (qmc, its own seed streams) ranks the inputs by total Sobol index of the
    // required height; ties keep the spec order. Deterministic for a seed, whatever the thread count.
    SamplingOptions pilot = sampling;
    pilot.samples = std::max<std::size_t>(settings.qmc_pilot_rows, 2 * static_cast<std::size_t>(pilot.replicates));
    const SensitivityResult sr = sobol_indices(model.marginals(), model, static_cast<std::size_t>(SweepOutput::required_height_m),
                                               pilot, 10, settings.confidence);
    std::vector<std::size_t> order(r.uncertain.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (sr.rows_used > 0)
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t a, std::size_t b) { return sr.indices[a].total > sr.indices[b].total; });
    sampling.qmc_coordinates.assign(order.size(), 0);
    for (std::size_t c = 0; c < order.size(); ++c) sampling.qmc_coordinates[order[c]] = c;
  }
  if (sampling.method == SamplingMethod::qmc) {
    r.qmc_coordinate_keys.assign(r.uncertain.size(), "");
    for (std::size_t j = 0; j < r.uncertain.size(); ++j)
      r.qmc_coordinate_keys[sampling.qmc_coordinates.empty() ? j : sampling.qmc_coordinates[j]] = r.uncertain[j].key;
  }
  model.reset_domain_counts();  // the pilot design above is not the sweep's sample
  r.table = draw_and_evaluate(model.marginals(), model.rank_correlation(), model, sampling,
                              settings.keep_inputs, progress);
  r.domain = model.domain_counts();
  r.seconds_sampling = seconds_since(t0);

  const auto t1 = Clock::now();
  std::vector<std::size_t> cause_count(static_cast<std::size_t>(SampleCause::count), 0);
  for (std::uint8_t st : r.table.status) ++cause_count[st];
  r.with_jump = cause_count[0];
  for (std::size_t c = 0; c < cause_count.size(); ++c)
    if (has_output(static_cast<SampleCause>(c), SweepOutput::required_height_m)) r.valid += cause_count[c];
  for (std::size_t c = 1; c < cause_count.size(); ++c)
    if (cause_count[c]) r.causes.emplace_back(static_cast<SampleCause>(c), cause_count[c]);
  if (r.valid == 0) {
    std::string why;
    for (const auto& [c, k] : r.causes) why += fmt::format("; {}: {}", describe(c), k);
    throw InputError(
        fmt::format("no sample of {} has a design value (every sample has a non-physical input){}", r.samples, why));
  }
  // P(no jump) among the samples with a design value, per replicate for the replicated designs.
  {
    const std::size_t reps = r.table.replicate_offsets.size() - 1;
    std::vector<std::size_t> rep_valid(reps, 0), rep_no_jump(reps, 0);
    for (std::size_t g = 0; g < reps; ++g)
      for (std::size_t i = r.table.replicate_offsets[g]; i < r.table.replicate_offsets[g + 1]; ++i) {
        const auto c = static_cast<SampleCause>(r.table.status[i]);
        rep_valid[g] += has_output(c, SweepOutput::required_height_m);
        rep_no_jump[g] += is_no_jump(c);
      }
    const std::size_t no_jump = r.valid - r.with_jump;
    r.no_jump.probability = static_cast<double>(no_jump) / static_cast<double>(r.valid);
    // Replicated designs: the replicate spread, except when no sample or every one lacks a jump (a spread
    // of zero says nothing): then Clopper-Pearson on the pooled count.
    if (!replicated(settings) || no_jump == 0 || no_jump == r.valid) {
      r.no_jump.interval = clopper_pearson(no_jump, r.valid, settings.confidence);
    } else {
      std::vector<double> ps;
      for (std::size_t g = 0; g < reps; ++g)
        if (rep_valid[g])
          ps.push_back(static_cast<double>(rep_no_jump[g]) / static_cast<double>(rep_valid[g]));
        else
          r.warnings.push_back(
              fmt::format("replicate {} has no sample with a design value: its intervals use "
                          "fewer replicates",
                          g));
      r.no_jump.interval = replicate_interval(ps, r.no_jump.probability, settings.confidence);
      r.no_jump.interval.lo = std::max(0.0, r.no_jump.interval.lo);
      r.no_jump.interval.hi = std::min(1.0, r.no_jump.interval.hi);
    }
  }

  // The five summaries and the exceedance counts as tasks: the required height first, since the
  // exceedance levels come from its quantiles; its chunks then fill the threads beside the other summaries.
  std::vector<OutputWork> work(sweep_output_count);
  std::optional<ExceedanceCounts> counts;
  const auto required = static_cast<std::size_t>(SweepOutput::required_height_m);
#pragma omp parallel num_threads(r.threads)
#pragma omp single
  {
#pragma omp task
    {
      work[required] = summarise(r.table, SweepOutput::required_height_m, settings);
      const OutputWork& hw = work[required];
      std::vector<double> levels;
      const int m = std::max(2, settings.exceedance_points);
      for (int j = 0; j < m; ++j) levels.push_back(hw.level_lo + (hw.level_hi - hw.level_lo) * j / (m - 1.0));
      levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
      counts.emplace(r.table, std::move(levels), settings.dam_height_m);
      for (std::size_t c = 0; c < counts->chunk_count(); ++c) {
#pragma omp task
        counts->count(c);
      }
    }
    for (std::size_t k = 0; k < work.size(); ++k) {
      if (k == required) continue;
#pragma omp task
      work[k] = summarise(r.table, static_cast<SweepOutput>(k), settings);
    }
  }
  for (const auto& w : work) r.outputs.push_back(w.summary);
  r.exceedance = counts->estimates(settings);
  if (settings.dam_height_m) {
    r.overflow = r.exceedance.back();
    r.exceedance.pop_back();
  }
  r.seconds_statistics = seconds_since(t1);

  if (settings.sensitivity) {
    const auto t2 = Clock::now();
    SamplingOptions so = settings.sampling;
    so.samples = settings.sensitivity_samples;
    r.sensitivity = sobol_indices(model.marginals(), model, static_cast<std::size_t>(SweepOutput::required_height_m),
                                  so, settings.bootstrap, settings.confidence);
    r.seconds_sensitivity = seconds_since(t2);
    if (!spec.correlations.empty())
      r.warnings.push_back("Sobol indices assume independent inputs: the rank correlations of the spec are not "
                           "applied to the sensitivity design");
    if (r.sensitivity->rank_transformed)
      r.warnings.push_back(fmt::format(
          "Sobol indices: half the variance of the required height rests on {} of {} runs ({:.2g} %): heavy-tailed, "
          "so the indices are those of its ranks (of F_Y(Y), the same for any monotone transform of Y), not of its "
          "raw values",
          r.sensitivity->variance_carriers, 2 * r.sensitivity->rows_used,
          100.0 * r.sensitivity->variance_carriers / (2.0 * r.sensitivity->rows_used)));
    if (r.sensitivity->rows_used < r.sensitivity->base_rows)
      r.warnings.push_back(fmt::format("Sobol indices: {} of {} rows dropped (a run without a design value); the "
                                       "indices are those of the valid region",
                                       r.sensitivity->base_rows - r.sensitivity->rows_used, r.sensitivity->base_rows));
  }
  if (r.valid < r.samples)
    r.warnings.push_back(
        fmt::format("{} of {} samples ({:.3g} %) have a non-physical input and no design value (see "
                    "the causes above); every statistic is over the other {}",
                    r.samples - r.valid, r.samples, 100.0 * (r.samples - r.valid) / r.samples, r.valid));
  if (r.with_jump < r.valid)
    r.warnings.push_back(
        fmt::format("{} samples ({:.3g} % of those with a design value) form no standing jump: their "
                    "dam is sized without the jump criterion and counts in the required height, the "
                    "load and every probability; L, L/h and h2 are over the {} samples with a jump",
                    r.valid - r.with_jump, 100.0 * (r.valid - r.with_jump) / r.valid, r.with_jump));
  if (!r.coefficients.domain.recorded())
    r.warnings.push_back(
        fmt::format("coefficient set '{}' records no calibrated domain ([domain] in {}): whether the "
                    "samples lie inside the cases it was fitted on is unknown",
                    r.coefficients.name, r.coefficients.source_file));
  else if (r.domain.outside > 0)
    r.warnings.push_back(
        fmt::format("{} of {} samples with a design value ({:.3g} %) lie outside the calibrated domain "
                    "of coefficient set '{}' ({}): the set is extrapolated there",
                    r.domain.outside, r.domain.evaluated, 100.0 * r.domain.outside / r.domain.evaluated,
                    r.coefficients.name, domain_text(r.coefficients.domain)));
  if (r.domain.near_critical > 0)
    r.warnings.push_back(
        fmt::format("{} samples ({:.3g} %) are near critical (1 < F < {:g}): L/h held at its value at "
                    "F = {:g}, h2/h interpolated to 1 at F = 1 (manuals/theory.md, \"Near F = 1\")",
                    r.domain.near_critical, 100.0 * r.domain.near_critical / r.domain.evaluated, near_critical_froude,
                    near_critical_froude));
  if (r.coefficients.provisional)
    r.warnings.push_back(fmt::format("coefficients '{}' are PROVISIONAL ({}): treat L and the heights as indicative",
                                     r.coefficients.name, r.coefficients.source_file));
  return r;
}

std::string SweepResult::interval_method() const {
  const int c = static_cast<int>(std::lround(100 * settings.confidence));
  if (settings.sampling.method == SamplingMethod::mc)
    return fmt::format("{} % intervals: quantiles by order statistics (exact binomial, distribution-free), "
                       "probabilities by Clopper-Pearson, means by Student t",
                       c);
  return fmt::format("{} % intervals: Student t on the spread of the {} independent {} replicates", c,
                     settings.sampling.replicates, to_string(settings.sampling.method));
}

namespace {

std::string method_line(const SweepResult& r) {
  const auto& o = r.settings.sampling;
  std::string m = to_string(o.method);
  if (o.method == SamplingMethod::qmc)
    m += o.sequence == QmcSequence::sobol ? " (Sobol, linear matrix scramble + digital shift)" : " (Halton, random shift)";
  if (o.method != SamplingMethod::mc) m += fmt::format(", {} replicates", o.replicates);
  if (!r.qmc_coordinate_keys.empty()) {
    m += r.settings.qmc_importance_order ? "; coordinates by importance:" : "; coordinates in spec order:";
    for (std::size_t c = 0; c < r.qmc_coordinate_keys.size(); ++c) m += fmt::format("{}{}", c ? ", " : " ", r.qmc_coordinate_keys[c]);
  }
  return m;
}

std::string pct(double p) { return fmt::format("{:g} %", 100 * p); }

}  // namespace

std::string SweepResult::text_report() const {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "granjump sweep{}\n", spec.source.empty() ? "" : ": " + spec.source);
  fmt::format_to(out, "  method {}, {} samples, seed {}, {} thread(s); sampling {:.3f} s, statistics {:.3f} s\n",
                 method_line(*this), samples, settings.sampling.seed, threads, seconds_sampling, seconds_statistics);
  fmt::format_to(out, "  coefficients '{}' ({}, {}): gamma = {:g}, beta = {:g}\n", coefficients.name, spec.dim,
                 coefficients.provisional ? "provisional" : "calibrated on granjump's DEM runs", coefficients.gamma,
                 coefficients.beta);
  fmt::format_to(out, "  {}\n", closure);
  fmt::format_to(out, "uncertain inputs ({}):\n", uncertain.size());
  for (const auto& in : uncertain) fmt::format_to(out, "  {:<13} [{}] {}\n", in.key, in.unit, in.text);
  for (const auto& c : spec.correlations) fmt::format_to(out, "  rank correlation ({}, {}) = {:g}\n", c.a, c.b, c.rank);
  fmt::format_to(out, "samples: {} with a design value of {} ({:.4g} %), {} with a standing jump\n", valid, samples,
                 100.0 * valid / samples, with_jump);
  for (const auto& [c, k] : causes)
    fmt::format_to(out, "  {}: {} samples ({:.3g} %): {}\n",
                   is_no_jump(c) ? "no jump, dam sized without it" : "no design value", k, 100.0 * k / samples,
                   describe(c));
  fmt::format_to(out, "{}\n", interval_method());
  fmt::format_to(out, "P(no standing jump) = {:.5g} (CI {:.5g} to {:.5g}), over the samples with a design value\n",
                 no_jump.probability, no_jump.interval.lo, no_jump.interval.hi);
  for (const auto& o : outputs) {
    const char* u = output_unit(o.output);
    const bool jump_only = !has_output(SampleCause::subcritical, o.output);
    if (jump_only && with_jump == 0) {
      fmt::format_to(out, "{} [{}]: no sample forms a standing jump\n", output_label(o.output), u);
      continue;
    }
    fmt::format_to(out, "{} [{}]{}: mean {:.5g} {} ({:.5g} to {:.5g}), sd {:.4g} {}, range {:.4g} to {:.4g} {}\n",
                   output_label(o.output), u, jump_only && with_jump < valid ? " (given a jump)" : "", o.mean, u,
                   o.mean_interval.lo, o.mean_interval.hi, o.sd, u, o.min, o.max, u);
    for (const auto& q : o.quantiles)
      fmt::format_to(out, "  {:>7} quantile {:10.5g} {}   CI {:.5g} to {:.5g} {}\n", pct(q.p), q.value, u,
                     q.interval.lo, q.interval.hi, u);
  }
  fmt::format_to(out, "exceedance P(required dam height > H), every sample with a design value (jump or not):\n");
  const std::size_t step = std::max<std::size_t>(1, exceedance.size() / 8);
  for (std::size_t i = 0; i < exceedance.size(); i += step) {
    const auto& e = exceedance[i];
    fmt::format_to(out, "  H = {:8.4g} m   P = {:.4g}   CI {:.4g} to {:.4g}\n", e.level_m, e.probability,
                   e.interval.lo, e.interval.hi);
  }
  if (overflow)
    fmt::format_to(out, "overflow probability of a {:g} m dam: P(required height > {:g} m) = {:.5g} (CI {:.5g} to {:.5g})\n",
                   overflow->level_m, overflow->level_m, overflow->probability, overflow->interval.lo,
                   overflow->interval.hi);
  if (sensitivity) {
    const auto& s = *sensitivity;
    fmt::format_to(out,
                   "Sobol indices of the required dam height{} (Saltelli 2010 first order, Jansen total; {} base rows, "
                   "{} runs, {} rows used, bootstrap {} resamples, {:.3f} s):\n",
                   s.rank_transformed ? ", of its ranks (heavy-tailed)" : "", s.base_rows, s.evaluations, s.rows_used,
                   s.bootstrap, seconds_sensitivity);
    fmt::format_to(out, "  {:<13} {:>8} {:>19} {:>8} {:>19}\n", "input", "S_i", "CI", "ST_i", "CI");
    for (std::size_t i = 0; i < s.indices.size(); ++i) {
      const auto& x = s.indices[i];
      fmt::format_to(out, "  {:<13} {:8.4f} [{:7.4f}, {:7.4f}] {:8.4f} [{:7.4f}, {:7.4f}]\n", uncertain[i].key, x.first,
                     x.first_interval.lo, x.first_interval.hi, x.total, x.total_interval.lo, x.total_interval.hi);
    }
  }
  for (const auto& w : warnings) fmt::format_to(out, "warning: {}\n", w);
  return fmt::to_string(b);
}

std::string SweepResult::to_json() const {
  using nlohmann::json;
  json j;
  j["spec"] = spec.source;
  j["method"] = to_string(settings.sampling.method);
  if (settings.sampling.method == SamplingMethod::qmc) j["sequence"] = to_string(settings.sampling.sequence);
  if (settings.sampling.method != SamplingMethod::mc) j["replicates"] = settings.sampling.replicates;
  if (!qmc_coordinate_keys.empty()) j["qmc_coordinates"] = qmc_coordinate_keys;
  j["samples"] = samples;
  j["seed"] = settings.sampling.seed;
  j["threads"] = threads;
  j["seconds"] = {{"sampling", seconds_sampling}, {"statistics", seconds_statistics}, {"sensitivity", seconds_sensitivity}};
  j["coefficients"] = {{"name", coefficients.name}, {"dim", spec.dim}, {"provisional", coefficients.provisional},
                       {"gamma", coefficients.gamma}, {"beta", coefficients.beta}};
  j["closure"] = {{"measured", closure_measured}, {"summary", closure}};
  json ins = json::array();
  for (const auto& in : uncertain) ins.push_back({{"key", in.key}, {"unit", in.unit}, {"distribution", in.text}});
  j["uncertain_inputs"] = ins;
  json corr = json::array();
  for (const auto& c : spec.correlations) corr.push_back({{"between", {c.a, c.b}}, {"rank", c.rank}});
  j["correlations"] = corr;
  j["valid"] = valid;
  j["with_jump"] = with_jump;
  json causes_j = json::object(), no_jump_j = json::object();
  for (const auto& [c, k] : causes) (is_no_jump(c) ? no_jump_j : causes_j)[describe(c)] = k;
  j["no_design_value"] = causes_j;
  j["calibrated_domain"] = {{"samples_outside", domain.outside},
                            {"samples_near_critical", domain.near_critical},
                            {"samples_with_design_value", domain.evaluated},
                            {"recorded", coefficients.domain.recorded()}};
  j["no_jump"] = {
      {"p", no_jump.probability}, {"lo", no_jump.interval.lo}, {"hi", no_jump.interval.hi}, {"causes", no_jump_j}};
  j["confidence"] = settings.confidence;
  j["interval_method"] = interval_method();
  json outs = json::object();
  for (const auto& o : outputs) {
    if (!has_output(SampleCause::subcritical, o.output) && with_jump == 0) {
      outs[output_key(o.output)] = nullptr;  // no sample forms a jump
      continue;
    }
    json q = json::array();
    for (const auto& e : o.quantiles) q.push_back({{"p", e.p}, {"value", e.value}, {"lo", e.interval.lo}, {"hi", e.interval.hi}});
    outs[output_key(o.output)] = {{"unit", output_unit(o.output)}, {"mean", o.mean},
                                  {"mean_lo", o.mean_interval.lo},  {"mean_hi", o.mean_interval.hi},
                                  {"sd", o.sd},                     {"min", o.min},
                                  {"max", o.max},                   {"quantiles", q}};
  }
  j["outputs"] = outs;
  json ex = json::array();
  for (const auto& e : exceedance)
    ex.push_back({{"height_m", e.level_m}, {"p", e.probability}, {"lo", e.interval.lo}, {"hi", e.interval.hi}});
  j["exceedance_required_height"] = ex;
  if (overflow)
    j["overflow"] = {{"dam_height_m", overflow->level_m}, {"p", overflow->probability}, {"lo", overflow->interval.lo},
                     {"hi", overflow->interval.hi}};
  if (sensitivity) {
    json s = json::object();
    for (std::size_t i = 0; i < sensitivity->indices.size(); ++i) {
      const auto& x = sensitivity->indices[i];
      s[uncertain[i].key] = {{"first", x.first}, {"first_lo", x.first_interval.lo}, {"first_hi", x.first_interval.hi},
                             {"total", x.total}, {"total_lo", x.total_interval.lo}, {"total_hi", x.total_interval.hi}};
    }
    j["sobol_required_height"] = {{"indices", s},
                                  {"base_rows", sensitivity->base_rows},
                                  {"rows_used", sensitivity->rows_used},
                                  {"evaluations", sensitivity->evaluations},
                                  {"rank_transformed", sensitivity->rank_transformed},
                                  {"variance_carriers", sensitivity->variance_carriers},
                                  {"bootstrap", sensitivity->bootstrap}};
  }
  j["warnings"] = warnings;
  return j.dump(2) + "\n";
}

std::string SweepResult::to_csv() const {
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "output,statistic,p,value,lo,hi,unit\n");
  fmt::format_to(out, "no_jump,probability,,{:.10g},{:.10g},{:.10g},-\n", no_jump.probability, no_jump.interval.lo,
                 no_jump.interval.hi);
  if (domain.evaluated > 0) {
    fmt::format_to(out, "calibrated_domain,outside_fraction,,{:.10g},,,-\n",
                   static_cast<double>(domain.outside) / static_cast<double>(domain.evaluated));
    fmt::format_to(out, "near_critical,fraction,,{:.10g},,,-\n",
                   static_cast<double>(domain.near_critical) / static_cast<double>(domain.evaluated));
  }
  for (const auto& o : outputs) {
    const char* k = output_key(o.output);
    const char* u = output_unit(o.output);
    if (!has_output(SampleCause::subcritical, o.output) && with_jump == 0) continue;
    fmt::format_to(out, "{},mean,,{:.10g},{:.10g},{:.10g},{}\n", k, o.mean, o.mean_interval.lo, o.mean_interval.hi, u);
    fmt::format_to(out, "{},sd,,{:.10g},,,{}\n", k, o.sd, u);
    for (const auto& q : o.quantiles)
      fmt::format_to(out, "{},quantile,{:g},{:.10g},{:.10g},{:.10g},{}\n", k, q.p, q.value, q.interval.lo,
                     q.interval.hi, u);
  }
  for (const auto& e : exceedance)
    fmt::format_to(out, "required_height_m,exceedance,{:.10g},{:.10g},{:.10g},{:.10g},m\n", e.level_m, e.probability,
                   e.interval.lo, e.interval.hi);
  if (overflow)
    fmt::format_to(out, "required_height_m,overflow,{:.10g},{:.10g},{:.10g},{:.10g},m\n", overflow->level_m,
                   overflow->probability, overflow->interval.lo, overflow->interval.hi);
  if (sensitivity)
    for (std::size_t i = 0; i < sensitivity->indices.size(); ++i) {
      const auto& x = sensitivity->indices[i];
      fmt::format_to(out, "required_height_m,sobol_first,{},{:.6g},{:.6g},{:.6g},-\n", uncertain[i].key, x.first,
                     x.first_interval.lo, x.first_interval.hi);
      fmt::format_to(out, "required_height_m,sobol_total,{},{:.6g},{:.6g},{:.6g},-\n", uncertain[i].key, x.total,
                     x.total_interval.lo, x.total_interval.hi);
    }
  return fmt::to_string(b);
}

void write_sample_table(const SweepResult& r, const std::filesystem::path& file) {
  if (r.table.inputs.size() != r.uncertain.size())
    throw std::logic_error("write_sample_table: the sweep did not keep its inputs (settings.keep_inputs)");
  AtomicFile f(file);
  // The governing criterion is not kept by the sweep: the chain is evaluated again on the kept inputs,
  // block by block (the same inputs give the same outputs).
  const ChainSweepModel model(r.spec, r.coefficients);
  constexpr std::size_t block = 1024;
  std::vector<double> scratch(sweep_output_count * block);
  std::vector<double*> out_ptr(sweep_output_count);
  for (int k = 0; k < sweep_output_count; ++k) out_ptr[static_cast<std::size_t>(k)] = scratch.data() + k * block;
  std::vector<const double*> in_ptr(r.table.inputs.size());
  std::vector<std::uint8_t> status(block);
  std::vector<DamCriterion> governing(block);
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "sample,status");
  for (const auto& in : r.uncertain) fmt::format_to(out, ",{} [{}]", in.key, in.unit);
  for (int k = 0; k < sweep_output_count; ++k)
    fmt::format_to(out, ",{} [{}]", output_key(static_cast<SweepOutput>(k)), output_unit(static_cast<SweepOutput>(k)));
  fmt::format_to(out, ",governing_criterion\n");
  for (std::size_t first = 0; first < r.table.size; first += block) {
    const std::size_t nb = std::min(block, r.table.size - first);
    for (std::size_t j = 0; j < in_ptr.size(); ++j) in_ptr[j] = r.table.inputs[j].data() + first;
    model.evaluate_detailed(nb, in_ptr.data(), out_ptr.data(), status.data(), governing.data());
    for (std::size_t q = 0; q < nb; ++q) {
      const std::size_t i = first + q;
      const auto st = static_cast<SampleCause>(r.table.status[i]);
      fmt::format_to(out, "{},\"{}\"", i, st == SampleCause::valid ? "valid" : describe(st));
      for (const auto& col : r.table.inputs) fmt::format_to(out, ",{:.9g}", col[i]);
      for (int k = 0; k < sweep_output_count; ++k) {
        if (has_output(st, static_cast<SweepOutput>(k)))
          fmt::format_to(out, ",{:.9g}", r.table.outputs[static_cast<std::size_t>(k)][i]);
        else
          fmt::format_to(out, ",");
      }
      if (has_output(st, SweepOutput::required_height_m))
        fmt::format_to(out, ",{}", to_string(governing[q]));
      else fmt::format_to(out, ",");
      fmt::format_to(out, "\n");
    }
    if (b.size() > (1u << 20)) {
      f.stream().write(b.data(), static_cast<std::streamsize>(b.size()));
      b.clear();
    }
  }
  f.stream().write(b.data(), static_cast<std::streamsize>(b.size()));
  f.commit();
}

}  // namespace granjump
