#include "inference/chains.hpp"

#include <algorithm>
#include <atomic>
#include <stdexcept>
#include <thread>

namespace ppi {

ChainTrace ChainTrace::from_stats(const std::vector<IterationStats>& stats) {
  ChainTrace t;
  const std::size_t n = stats.size();
  t.sweep.reserve(n);
  t.log_joint.reserve(n);
  t.states.reserve(n);
  t.alpha0.reserve(n);
  t.gamma.reserve(n);
  for (const auto& s : stats) {
    t.sweep.push_back(s.iteration);
    t.log_joint.push_back(s.log_joint);
    t.states.push_back(static_cast<double>(s.num_states));
    t.alpha0.push_back(s.alpha0);
    t.gamma.push_back(s.gamma);
  }
  return t;
}

void for_each_chain(int chains, int threads, const std::function<void(int chain)>& body) {
  if (chains < 0) throw std::invalid_argument("for_each_chain: chains must be >= 0");
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(chains));
  auto guarded = [&](int c) {
    try {
      body(c);
    } catch (...) {
      errors[static_cast<std::size_t>(c)] = std::current_exception();
    }
  };
  const int workers = std::min(std::max(threads, 1), chains);
  if (workers <= 1) {
    for (int c = 0; c < chains; ++c) guarded(c);
  } else {
    std::atomic<int> next{0};
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(workers));
    for (int w = 0; w < workers; ++w)
      pool.emplace_back([&] {
        for (int c = next.fetch_add(1); c < chains; c = next.fetch_add(1)) guarded(c);
      });
    for (auto& t : pool) t.join();
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

std::vector<ChainResult<IpomdpSample>> run_ipomdp_chains(const Dataset& data, const IpomdpProblem& problem,
                                                         const IpomdpOptions& options, int chains, int threads,
                                                         std::uint64_t seed) {
  return run_chains<IpomdpSample>(chains, threads, seed, [&](int, Rng& rng) {
    IpomdpPosterior post = sample_ipomdp_posterior(data, problem, options, rng);
    ChainResult<IpomdpSample> r;
    r.samples = std::move(post.samples);
    r.stats = std::move(post.stats);
    r.interrupted = post.interrupted;
    r.max_state_hits = post.max_state_hits;
    r.skipped_episodes = post.skipped_episodes;
    return r;
  });
}

std::vector<ChainResult<IfscSample>> run_ifsc_chains(const Dataset& data, int num_actions, int num_observations,
                                                     const IfscOptions& options, int chains, int threads,
                                                     std::uint64_t seed) {
  return run_chains<IfscSample>(chains, threads, seed, [&](int, Rng& rng) {
    IfscPosterior post = sample_ifsc_posterior(data, num_actions, num_observations, options, rng);
    ChainResult<IfscSample> r;
    r.samples = std::move(post.samples);
    r.stats = std::move(post.stats);
    r.interrupted = post.interrupted;
    r.max_state_hits = post.max_state_hits;
    r.skipped_episodes = post.skipped_episodes;
    return r;
  });
}

}  // namespace ppi
