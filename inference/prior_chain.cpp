#include "inference/prior_chain.hpp"

#include <stdexcept>

namespace ppi {

void PriorChain::set_pseudo_counts(PseudoCounts) {
  throw std::logic_error("this prior's posterior kernel does not take pseudo-counts (approach #3's policy step needs them)");
}

RunResult PriorKernel::sample_posterior(const IohmmData& data, const RunSchedule& schedule, Rng& rng,
                                        const RunCallbacks& callbacks) const {
  if (schedule.burn_in < 0 || schedule.samples < 0 || schedule.thin < 1)
    throw std::invalid_argument("RunSchedule: burn_in >= 0, samples >= 0 and thin >= 1 required");
  RunResult result;
  const std::unique_ptr<PriorChain> chain = start(data, rng);
  const int total = schedule.total_sweeps();
  result.stats.reserve(static_cast<std::size_t>(total));
  for (int sweep = 1; sweep <= total; ++sweep) {
    if (callbacks.interrupted && callbacks.interrupted()) {
      result.interrupted = true;
      break;
    }
    chain->sweep(rng);
    IterationStats st = chain->stats();
    st.iteration = sweep;
    if (st.hit_max_states) ++result.max_state_hits;
    result.skipped_episodes += st.skipped_episodes;
    if (callbacks.on_iteration) callbacks.on_iteration(st);
    if (sweep > schedule.burn_in && (sweep - schedule.burn_in) % schedule.thin == 0) {
      HdpSample s;
      s.params = chain->parameters();
      s.iteration = sweep;
      s.log_joint = st.log_joint;
      s.log_likelihood = st.log_likelihood;
      result.samples.push_back(std::move(s));
    }
    result.stats.push_back(st);
  }
  return result;
}

BeamChain::BeamChain(IohmmData data, BeamSamplerOptions options, Rng& rng) : sampler_(std::move(data), std::move(options)) {
  sampler_.initialise(rng);
}

void BeamChain::sweep(Rng& rng) { sampler_.iterate(rng); }

std::unique_ptr<PriorChain> BeamKernel::start(const IohmmData& data, Rng& rng) const {
  return std::make_unique<BeamChain>(data, options_, rng);
}

}  // namespace ppi
