#pragma once
// The infinite finite-state-controller (iFSC) policy posterior (algorithms.md §3; paper §3.1):
// the same beam sampler with the roles reversed. Inputs are the expert's observations, the output
// is the expert's action, emitted by the current node with no input dependence; the node after
// the last observation is dropped (marginalised exactly). Only expert histories are data.
//
// Each sample becomes a finite ppi::Fsc with K + 1 nodes (§3.3): node K is one aggregate node for
// every uninstantiated node, with η(·|K, o) = β^π for every o and ψ(·|K) = H_a / Σ H_a (uniform);
// the remainder column of every row goes to node K; the start distribution is the start row.
// The controller is in the action-independent iFSC form: η(n'|n,a,o) is the same for every a.
#include <vector>

#include "inference/beam_sampler.hpp"
#include "inference/posterior_run.hpp"
#include "inference/iohmm_data.hpp"
#include "runtime/fsc.hpp"
#include "runtime/history.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// C3 defaults: α_π ~ Ga(1, 1), γ_π ~ Ga(5, 1) (as the world model), H_a = 0.1.
BeamSamplerOptions ifsc_default_options();

struct IfscOptions {
  BeamSamplerOptions sampler = ifsc_default_options();
  RunSchedule schedule;  ///< burn-in 500, 50 samples, thin 10
};

/// One posterior sample as a finite controller.
struct IfscSample : SampleInfo {
  Fsc fsc;                   ///< K + 1 nodes; node K is the aggregate new node
};

using IfscPosterior = PosteriorRun<IfscSample>;

/// §3.3: the finite controller of the sampler parameters `params` (the policy_data layout).
Fsc to_fsc(const HdpParameters& params, int num_actions, int num_observations);
IfscSample to_ifsc_sample(const HdpSample& sample, int num_actions, int num_observations);

/// Runs the sampler on the expert histories of `data` from a fresh random start and converts
/// every sample. With no expert data the samples are draws from the prior (C13).
IfscPosterior sample_ifsc_posterior(const Dataset& data, int num_actions, int num_observations, const IfscOptions& options,
                                    Rng& rng, const RunCallbacks& callbacks = {});

/// App. 3 pseudo-counts (§3.1, CHOICE C16) from a controller whose first K nodes are aligned with
/// the sampler's K nodes (e.g. one BPI iteration from to_fsc(sampler.params(), ...), which has
/// K + 1 nodes; a K-node controller is accepted too): c^ψ[n][a] = scale·ψ(a|n) and
/// c^η[n][o][n'] = scale·η̃(n'|n,o) for n < K, where η̃ is the action average of C8 and the
/// aggregate node's column (n' = K) goes to the remainder. The aggregate node's own row is dropped.
/// Pass the result to BeamSampler::set_pseudo_counts. Throws std::invalid_argument on a shape mismatch.
PseudoCounts ifsc_pseudo_counts(const Fsc& fsc, int K, double scale);

}  // namespace ppi
