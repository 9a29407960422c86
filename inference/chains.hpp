#pragma once
// Several independent MCMC chains of one sampler, run in parallel. Chain c draws from its own stream make_rng(seed, {c}) and writes only its own
// result slot, so the samples and traces are bit-identical whatever the thread count: threads
// only decide which chain runs where, never which numbers a chain sees.
#include <cstdint>
#include <exception>
#include <functional>
#include <vector>

#include "inference/beam_sampler.hpp"
#include "inference/ifsc_posterior.hpp"
#include "inference/ipomdp_posterior.hpp"
#include "inference/posterior_run.hpp"
#include "runtime/history.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// What one chain returns: its samples (any type) and its per-sweep stats.
template <class Sample>
using ChainResult = PosteriorRun<Sample>;

/// Runs body(c) for c = 0..chains-1 on min(threads, chains) std::threads (threads ≤ 1: in the
/// calling thread, in order). Chains are handed out in index order. If any body throws, the
/// remaining chains are still joined and the exception of the lowest-numbered failing chain is
/// rethrown. Throws std::invalid_argument for chains < 0.
void for_each_chain(int chains, int threads, const std::function<void(int chain)>& body);

/// Runs `chains` chains: chain c calls run(c, rng) with rng = make_rng(seed, {c}).
template <class Sample>
std::vector<ChainResult<Sample>> run_chains(int chains, int threads, std::uint64_t seed,
                                            const std::function<ChainResult<Sample>(int chain, Rng& rng)>& run) {
  std::vector<ChainResult<Sample>> results(static_cast<std::size_t>(chains < 0 ? 0 : chains));
  for_each_chain(chains, threads, [&](int c) {
    Rng rng = make_rng(seed, {static_cast<std::uint64_t>(c)});
    results[static_cast<std::size_t>(c)] = run(c, rng);
  });
  return results;
}

/// Chains of the iPOMDP world-model posterior (sample_ipomdp_posterior per chain).
std::vector<ChainResult<IpomdpSample>> run_ipomdp_chains(const Dataset& data, const IpomdpProblem& problem,
                                                         const IpomdpOptions& options, int chains, int threads,
                                                         std::uint64_t seed);

/// Chains of the iFSC policy posterior (sample_ifsc_posterior per chain).
std::vector<ChainResult<IfscSample>> run_ifsc_chains(const Dataset& data, int num_actions, int num_observations,
                                                     const IfscOptions& options, int chains, int threads,
                                                     std::uint64_t seed);

}  // namespace ppi
