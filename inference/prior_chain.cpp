#include "inference/prior_chain.hpp"

#include <stdexcept>

#include "inference/distributions.hpp"

namespace ppi {

void PriorChain::set_pseudo_counts(PseudoCounts) {
  throw std::logic_error("this prior's posterior kernel does not take pseudo-counts (approach #3's policy step needs them)");
}

RunResult PriorKernel::sample_posterior(const IohmmData& data, const RunSchedule& schedule, Rng& rng,
                                        const RunCallbacks& callbacks) const {
  const std::unique_ptr<PriorChain> chain = start(data, rng);
  return run_chain(*chain, schedule, rng, callbacks);
}

RunResult run_chain(PriorChain& chain, const RunSchedule& schedule, Rng& rng, const RunCallbacks& callbacks) {
  if (schedule.burn_in < 0 || schedule.samples < 0 || schedule.thin < 1)
    throw std::invalid_argument("RunSchedule: burn_in >= 0, samples >= 0 and thin >= 1 required");
  RunResult result;
  const int total = schedule.total_sweeps();
  result.stats.reserve(static_cast<std::size_t>(total));
  for (int sweep = 1; sweep <= total; ++sweep) {
    if (callbacks.interrupted && callbacks.interrupted()) {
      result.interrupted = true;
      break;
    }
    chain.sweep(rng);
    IterationStats st = chain.stats();
    st.iteration = sweep;
    if (st.hit_max_states) ++result.max_state_hits;
    result.skipped_episodes += st.skipped_episodes;
    if (callbacks.on_iteration) callbacks.on_iteration(st);
    if (sweep > schedule.burn_in && (sweep - schedule.burn_in) % schedule.thin == 0) {
      HdpSample s;
      s.params = chain.parameters();
      s.iteration = sweep;
      s.log_joint = st.log_joint;
      s.log_likelihood = st.log_likelihood;
      result.samples.push_back(std::move(s));
    }
    result.stats.push_back(st);
  }
  return result;
}

std::unique_ptr<PriorChain> PriorKernel::resume(const IohmmData& data, const BeamState&, Rng& rng) const {
  return start(data, rng);
}

std::vector<std::vector<int>> continue_states(const IohmmData& data, const BeamState& from, Rng& rng) {
  const HdpParameters& p = from.params;
  const int K = p.K;
  if (K < 1) throw std::invalid_argument("continue_states: the snapshot has no states");
  std::vector<std::vector<int>> out(data.episodes.size());
  std::vector<double> w(static_cast<std::size_t>(K));
  for (std::size_t e = 0; e < data.episodes.size(); ++e) {
    const auto& ep = data.episodes[e];
    auto& s = out[e];
    s.resize(static_cast<std::size_t>(ep.num_states(data.spec)));
    const std::vector<int>* old = e < from.states.size() ? &from.states[e] : nullptr;
    for (std::size_t q = 0; q < s.size(); ++q) {
      if (old && q < old->size() && (*old)[q] >= 0 && (*old)[q] < K) {
        s[q] = (*old)[q];
        continue;
      }
      // Forward from the rows over the K instantiated states (the remainder column left out).
      double total = 0;
      for (int k = 0; k < K; ++k) {
        const double v = q == 0 ? p.start[k] : p.transitions[static_cast<std::size_t>(ep.inputs[q - 1])](s[q - 1], k);
        total += w[static_cast<std::size_t>(k)] = v;
      }
      s[q] = total > 0 ? dist::categorical(rng, w, K, total) : static_cast<int>(dist::uniform01_fast(rng) * K) % K;
    }
  }
  return out;
}

HdpParameters PriorChain::draw(Rng& rng) const {
  HdpParameters p = parameters();
  complete(p, rng);
  return p;
}

void PriorChain::complete(HdpParameters&, Rng&) const {}

BeamChain::BeamChain(IohmmData data, BeamSamplerOptions options, Rng& rng, PriorTailOptions tail)
    : sampler_(std::move(data), std::move(options)), tail_(tail) {
  tail_.validate();
  sampler_.initialise(rng);
}

BeamChain::BeamChain(IohmmData data, BeamSamplerOptions options, const BeamState& from, Rng& rng, PriorTailOptions tail)
    : sampler_(std::move(data), std::move(options)), tail_(tail) {
  tail_.validate();
  sampler_.set_state({from.params, continue_states(sampler_.data(), from, rng)});
}

void BeamChain::sweep(Rng& rng) { sampler_.iterate(rng); }

void BeamChain::complete(HdpParameters& draw, Rng& rng) const {
  extend_tail(draw, sampler_.data().spec, sampler_.options(), tail_, rng);
}

BeamKernel::BeamKernel(BeamSamplerOptions options, PriorTailOptions tail) : options_(std::move(options)), tail_(tail) {
  tail_.validate();
}

std::unique_ptr<PriorChain> BeamKernel::start(const IohmmData& data, Rng& rng) const {
  return std::make_unique<BeamChain>(data, options_, rng, tail_);
}

std::unique_ptr<PriorChain> BeamKernel::resume(const IohmmData& data, const BeamState& from, Rng& rng) const {
  // A chain that had no data (a policy prior before the first demonstration) holds no state to
  // continue from: it starts afresh.
  if (from.params.K < 1) return start(data, rng);
  return std::make_unique<BeamChain>(data, options_, from, rng, tail_);
}

}  // namespace ppi
