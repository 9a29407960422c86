#include "inference/posterior_run.hpp"

namespace ppi {

ChainTrace ChainTrace::from_stats(const std::vector<IterationStats>& stats) {
  ChainTrace t;
  const std::size_t n = stats.size();
  t.sweep.reserve(n);
  t.log_joint.reserve(n);
  t.log_likelihood.reserve(n);
  t.states.reserve(n);
  t.alpha0.reserve(n);
  t.gamma.reserve(n);
  for (const auto& s : stats) {
    t.sweep.push_back(s.iteration);
    t.log_joint.push_back(s.log_joint);
    t.log_likelihood.push_back(s.log_likelihood);
    t.states.push_back(static_cast<double>(s.num_states));
    t.alpha0.push_back(s.alpha0);
    t.gamma.push_back(s.gamma);
  }
  return t;
}

}  // namespace ppi
