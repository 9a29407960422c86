#include "inference/chains.hpp"

#include "runtime/parallel.hpp"

#include <stdexcept>

namespace ppi {

void for_each_chain(int chains, int threads, const std::function<void(int chain)>& body) {
  if (chains < 0) throw std::invalid_argument("for_each_chain: chains must be >= 0");
  parallel_for(chains, threads, body);
}

std::vector<ChainResult<IpomdpSample>> run_ipomdp_chains(const Dataset& data, const IpomdpProblem& problem,
                                                         const IpomdpOptions& options, int chains, int threads,
                                                         std::uint64_t seed) {
  return run_chains<IpomdpSample>(chains, threads, seed, [&](int, Rng& rng) {
    return sample_ipomdp_posterior(data, problem, options, rng);
  });
}

std::vector<ChainResult<IfscSample>> run_ifsc_chains(const Dataset& data, int num_actions, int num_observations,
                                                     const IfscOptions& options, int chains, int threads,
                                                     std::uint64_t seed) {
  return run_chains<IfscSample>(chains, threads, seed, [&](int, Rng& rng) {
    return sample_ifsc_posterior(data, num_actions, num_observations, options, rng);
  });
}

}  // namespace ppi
