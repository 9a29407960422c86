#pragma once
// The prior's tail of a sampler draw, instantiated until it no longer matters over a horizon.
//
// A draw of the HDP-IOHMM (HdpParameters) holds the K states or nodes the data visit and one
// aggregate index K for all the others. For a world model that is the right summary (it becomes
// the finite model's aggregate new state), but a policy sample with little or no data would then
// be one aggregate node whose action distribution is the prior mean: a uniformly random
// controller, not a draw from g_π. Breaking more sticks off the remainder (the stick split of
// instantiate_state: ν ~ Beta(1, γ) off β_rem, the new rows from the prior given β, every row's
// remainder split in proportion) draws more of the same infinite object, conditional on the draw,
// so the result is still a draw from the posterior, only more of it is explicit.
//
// How many: until the chance that a run of `horizon` steps ever reaches the aggregate index is at
// most `tolerance`, whatever the inputs are (bounded from above by a max-product recursion over
// the instantiated states that takes the worst input at every state and step). Behaviour over the horizon is
// then a draw from the posterior up to `tolerance` in total variation.
#include "inference/beam_sampler.hpp"

namespace ppi {

/// When a draw's tail is instantiated. horizon = 0: never (the draw stays as the sampler holds it).
struct PriorTailOptions {
  int horizon = 0;          ///< steps over which behaviour must be a draw (an episode's cap)
  double tolerance = 0.01;  ///< bound on the chance of reaching the aggregate index in that many steps
  int max_added = 200;      ///< at most this many states or nodes instantiated per draw
  bool enabled() const { return horizon > 0; }
  /// Throws std::invalid_argument on an impossible setting.
  void validate() const;
};

/// What extend_tail did.
struct TailReport {
  int added = 0;        ///< states or nodes instantiated
  double bound = 0.0;   ///< reach probability bound after it (≤ tolerance unless max_added stopped it)
};

/// The largest probability, over input sequences, that a run of `horizon` steps started from
/// params.start visits the aggregate index K: p0(K) + Σ_n p0(n) r_{H−1}(n) with r_0 = 0 and
/// r_t(n) = max_x [T[x](n, K) + Σ_m T[x](n, m) r_{t−1}(m)]. Compact parameters.
double aggregate_reach_bound(const HdpParameters& params, int horizon);

/// Instantiates states of `params` (compact) from the prior by stick splits until
/// aggregate_reach_bound ≤ tolerance or max_added states were added.
TailReport extend_tail(HdpParameters& params, const IohmmSpec& spec, const BeamSamplerOptions& prior,
                       const PriorTailOptions& tail, Rng& rng);

}  // namespace ppi
