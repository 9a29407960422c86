#pragma once
// The infinite finite-state-controller (iFSC) policy posterior (paper §3.1):
// the same beam sampler with the roles reversed. Inputs are the expert's observations, the output
// is the expert's action, emitted by the current node with no input dependence; the node after
// the last observation is dropped (marginalised exactly). Only expert histories are data.
//
// Each sample becomes a finite ppi::Fsc with K + 1 nodes: node K is one aggregate node for
// every uninstantiated node, with η(·|K, o) = β^π for every o and ψ(·|K) = H_a / Σ H_a (uniform);
// the remainder column of every row goes to node K; the start distribution is the start row.
// The controller is in the action-independent iFSC form: η(n'|n,a,o) is the same for every a.
#include <vector>

#include "inference/beam_sampler.hpp"
#include "inference/iohmm_data.hpp"
#include "inference/posterior_run.hpp"
#include "inference/prior_tail.hpp"
#include "runtime/fsc.hpp"
#include "runtime/history.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// The policy prior's defaults: α_π ~ Ga(1, 1), γ_π ~ Ga(5, 1) (as the world model), H_a = 0.1.
BeamSamplerOptions ifsc_default_options();

/// How a policy sample is completed from the prior's tail: over the paper's 50-step episode cap,
/// the chance of reaching a node the sample does not hold is at most 0.01, with at most 200 nodes
/// drawn beyond the sampler's (prior_tail.hpp).
PriorTailOptions ifsc_default_tail();

struct IfscOptions {
  BeamSamplerOptions sampler = ifsc_default_options();
  PriorTailOptions tail = ifsc_default_tail();  ///< how every sample is completed from the prior
  RunSchedule schedule;  ///< burn-in 500, 50 samples, thin 10
};

/// One posterior sample as a finite controller.
struct IfscSample : SampleInfo {
  Fsc fsc;                   ///< K + 1 nodes; node K is the aggregate new node
};

using IfscPosterior = PosteriorRun<IfscSample>;

/// The finite controller of the sampler parameters `params` (the policy_data layout), built as
/// the file comment says.
Fsc to_fsc(const HdpParameters& params, int num_actions, int num_observations);
IfscSample to_ifsc_sample(const HdpSample& sample, int num_actions, int num_observations);

/// Runs the sampler on the expert histories of `data` from a fresh random start, completes every
/// sample from the prior's tail (options.tail) and converts it. With no expert data the samples are
/// draws from the prior.
IfscPosterior sample_ifsc_posterior(const Dataset& data, int num_actions, int num_observations, const IfscOptions& options,
                                    Rng& rng, const RunCallbacks& callbacks = {});

/// Approach #3's pseudo-counts (paper §3.1 and Eq. 9: f_M approximated by Dirichlet counts
/// scaled by the temperature) from a controller whose first K nodes are the sampler's K nodes
/// (e.g. one BPI iteration from the current policy sample, which has those K nodes, the nodes drawn
/// from the prior's tail and the aggregate node): c^ψ[n][a] = scale·ψ(a|n) and
/// c^η[n][o][n'] = scale·η̃(n'|n,o) for n < K, where η̃ averages η over the node's actions
/// (Fsc::action_averaged_eta) and the columns of every node beyond K go to the remainder. The rows
/// of nodes beyond K are dropped: they hold no data, and the sampler keeps none of them.
/// Pass the result to BeamSampler::set_pseudo_counts. Throws std::invalid_argument on a shape mismatch.
PseudoCounts ifsc_pseudo_counts(const Fsc& fsc, int K, double scale);

}  // namespace ppi
