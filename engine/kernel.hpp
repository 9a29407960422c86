#pragma once
// The kernel interface of inference programs. A program step (engine/inference_program.hpp) names
// a registry kernel entry; the executor builds one Kernel per step and chain from the entry's
// factory and calls it, phase by phase:
//   pool and sweeps phases   begin() once, then sweep() once per sweep k (the executor records
//                            samples every `thin` sweeps after the burn-in);
//   fit phases               begin(), then sweep() once;
//   per-sample phases        weigh() for every recorded sample, possibly concurrently.
// A prior's posterior sampler (a PriorKernel, inference/prior_chain.hpp) needs no Kernel of its
// own: the executor wraps it in a step that advances a chain and sets M or π_e. Kernels never
// print; they report through InferenceState::note().
#include <memory>
#include <vector>

#include "engine/factor_graph.hpp"
#include "engine/inference_program.hpp"
#include "engine/inference_state.hpp"
#include "engine/registry.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// What a kernel is built from: the checked spec as a graph, the program and the step.
struct KernelContext {
  const Registry& registry;
  const FactorGraph& graph;
  const InferenceProgram& program;
  const KernelApplication& step;
  const PlanChain& planners;  ///< the plan chain

  /// The checked call of the factor's entry (world prior, policy prior or coupling); nullptr when
  /// the graph has no such factor.
  const ResolvedCall* factor(FactorRole role) const;
  /// The prior's posterior kernel (its `posterior` role), built from its checked call; nullptr when
  /// the graph has no such prior. std::logic_error when the entry's kernel cannot sample.
  std::unique_ptr<PriorKernel> posterior_kernel(FactorRole prior) const;
  /// The BPI settings of the plan chain (its first `bpi`), or one iteration by default, as in the paper.
  BpiOptions bpi() const;
};

/// One step of an inference program.
class Kernel {
 public:
  virtual ~Kernel() = default;
  /// Before the phase's first application: a fresh start (the paper retrains from scratch), or
  /// with `warm_start = on` a prior chain continued from the previous update
  /// (InferenceState::start_chain).
  virtual void begin(InferenceState& state, Rng& rng);
  /// One application in a pool, sweeps or fit phase. The default throws std::logic_error.
  virtual void sweep(InferenceState& state, Rng& rng);
  /// After the phase's last application (prior chains keep their state for a warm start).
  virtual void end(InferenceState& state);
  /// The log-weight factor of recorded sample `sample` (per-sample phases); may be called
  /// concurrently for different samples. The default throws std::logic_error.
  virtual double weigh(const InferenceState& state, int sample, Rng& rng) const;
};

/// A prior's posterior kernel as a program step: begin() starts a chain on the data of `target`
/// (M: world_data; π_e: policy_data), sweep() advances it and sets the variable.
std::unique_ptr<Kernel> make_prior_step(std::unique_ptr<PriorKernel> prior, FactorRole target);

}  // namespace ppi
