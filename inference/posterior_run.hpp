#pragma once
// What a posterior sampler run returns, whatever its samples are (finite world models, finite
// controllers, raw parameters): the samples, the per-sweep diagnostics and how the run ended; and
// the fields every sample carries beside its model.
#include <utility>
#include <vector>

#include "inference/beam_sampler.hpp"

namespace ppi {

/// Where a posterior sample came from and its diagnostics.
struct SampleInfo {
  int num_instantiated = 0;  ///< K (the sample's model has K + 1 states or nodes with the aggregate one)
  int iteration = 0;
  double alpha0 = 0.0;
  double gamma = 0.0;
  double log_joint = 0.0;
  double log_likelihood = 0.0;
  double log_weight = 0.0;  ///< importance log-weight; 0 (uniform) from the sampler

  /// The fields of a sampler draw.
  static SampleInfo of(const HdpSample& sample);
};

/// The per-sweep trace of one chain: the quantities the run summary diagnoses.
struct ChainTrace {
  std::vector<int> sweep;           ///< 1-based sweep numbers
  std::vector<double> log_joint;
  /// beam sampler: log p(Y | S, Θ) along the sampled path; weak limit: log p(Y | Θ), states summed out
  std::vector<double> log_likelihood;
  std::vector<double> states;       ///< K occupied states after pruning (as double for diagnostics)
  std::vector<double> alpha0;
  std::vector<double> gamma;

  static ChainTrace from_stats(const std::vector<IterationStats>& stats);
  int size() const { return static_cast<int>(sweep.size()); }
  bool operator==(const ChainTrace&) const = default;
};

/// One run of a sampler (one chain): its samples and its per-sweep stats.
template <class Sample>
struct PosteriorRun {
  std::vector<Sample> samples;
  std::vector<IterationStats> stats;  ///< one per sweep
  bool interrupted = false;
  int max_state_hits = 0;    ///< sweeps in which the K_max guard fired
  int skipped_episodes = 0;  ///< total over sweeps
  ChainTrace trace() const { return ChainTrace::from_stats(stats); }
};

/// A sampler run with every draw converted by `convert(const HdpSample&) -> Sample`.
template <class Sample, class Convert>
PosteriorRun<Sample> convert_run(RunResult run, Convert convert) {
  PosteriorRun<Sample> out;
  out.samples.reserve(run.samples.size());
  for (const HdpSample& s : run.samples) out.samples.push_back(convert(s));
  out.stats = std::move(run.stats);
  out.interrupted = run.interrupted;
  out.max_state_hits = run.max_state_hits;
  out.skipped_episodes = run.skipped_episodes;
  return out;
}

}  // namespace ppi
