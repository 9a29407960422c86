#pragma once
// The interface every prior's posterior sampler implements (what a user kernel provides): a
// PriorKernel starts Markov chains on a data set; a PriorChain is one running chain, advanced one
// sweep at a time. The inference runtime interleaves sweeps of several chains (approach #2 runs the
// world-model and policy chains side by side; approach #3 re-weights the policy chain's prior with
// pseudo-counts before each of its sweeps), so chains are driven from outside, sweep by sweep,
// rather than running a whole schedule themselves.
//
// Draws are HDP-IOHMM parameters in the K + 1 layout of HdpParameters (index K = the remainder); a
// finite prior leaves the remainder empty (β_K = 0 and every remainder column 0). A chain never
// prints and never keeps global state; every random draw comes from the Rng passed in.
#include <memory>
#include <optional>

#include "inference/beam_sampler.hpp"
#include "inference/iohmm_data.hpp"
#include "inference/prior_tail.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// One running chain over a prior's posterior p(θ, S | data).
class PriorChain {
 public:
  virtual ~PriorChain() = default;
  /// One sweep: a transition that leaves the posterior invariant.
  virtual void sweep(Rng& rng) = 0;
  /// The current draw, compact (K × (K + 1) transition blocks), in the labels of the chain.
  virtual HdpParameters parameters() const = 0;
  /// The current draw as the runtime uses it (to plan with, to act with, to weigh): parameters()
  /// completed by complete().
  HdpParameters draw(Rng& rng) const;
  /// Instantiates as much of the prior's tail after the K states of `draw` (a parameters() of this
  /// chain) as the kernel is set to (prior_tail.hpp), with random draws from `rng`; the first K
  /// states stay as they are. The default leaves `draw` alone and draws nothing.
  virtual void complete(HdpParameters& draw, Rng& rng) const;
  /// Diagnostics of the last sweep (iteration 0 before the first).
  virtual IterationStats stats() const = 0;
  /// Whether set_pseudo_counts is supported (approach #3's policy step needs it).
  virtual bool accepts_pseudo_counts() const { return false; }
  /// Additive Dirichlet pseudo-counts aligned with the current labels, used from the next sweep on
  /// (PseudoCounts documents the layout). The default throws std::logic_error.
  virtual void set_pseudo_counts(PseudoCounts counts);
  /// The chain's whole state (every row, in the labels of the state sequences), from which
  /// PriorKernel::resume continues on more data (warm starts). Empty: not supported.
  virtual std::optional<BeamState> snapshot() const { return std::nullopt; }
};

/// Starts chains of one prior's posterior (built by a registry kernel entry from the prior's call).
class PriorKernel {
 public:
  virtual ~PriorKernel() = default;
  /// A chain on `data` from a fresh random start (no warm start: the paper retrains from scratch
  /// at every update). Throws std::invalid_argument when the data do not fit the prior.
  virtual std::unique_ptr<PriorChain> start(const IohmmData& data, Rng& rng) const = 0;
  /// A chain on `data` that continues from `from`, a snapshot of a chain on a prefix of these
  /// episodes (a warm start: the update before, with episodes appended since). Any start leaves
  /// the posterior invariant, so this only changes how fast the chain gets there. The default
  /// starts afresh (start()).
  virtual std::unique_ptr<PriorChain> resume(const IohmmData& data, const BeamState& from, Rng& rng) const;
  /// Convenience on top of start(): burn-in, then one draw every `schedule.thin` sweeps.
  RunResult sample_posterior(const IohmmData& data, const RunSchedule& schedule, Rng& rng,
                             const RunCallbacks& callbacks = {}) const;
};

/// Runs a chain for a schedule: burn-in, then one draw every `schedule.thin` sweeps (what
/// PriorKernel::sample_posterior does after start(); also for a resumed chain).
RunResult run_chain(PriorChain& chain, const RunSchedule& schedule, Rng& rng, const RunCallbacks& callbacks = {});

/// The state sequences for `data` continuing `from` (a snapshot on a prefix of data's episodes):
/// every old episode keeps its labels (cut, or extended), and every new position is drawn forward
/// from the snapshot's start and transition rows over its K states, so every path has positive
/// probability under them.
std::vector<std::vector<int>> continue_states(const IohmmData& data, const BeamState& from, Rng& rng);

/// The beam sampler (HDP-IOHMM) as a chain.
class BeamChain : public PriorChain {
 public:
  BeamChain(IohmmData data, BeamSamplerOptions options, Rng& rng, PriorTailOptions tail = {});
  /// Continues from a snapshot (continue_states extends its sequences to `data`).
  BeamChain(IohmmData data, BeamSamplerOptions options, const BeamState& from, Rng& rng, PriorTailOptions tail = {});
  void sweep(Rng& rng) override;
  HdpParameters parameters() const override { return sampler_.params(); }
  void complete(HdpParameters& draw, Rng& rng) const override;
  IterationStats stats() const override { return sampler_.last_stats(); }
  bool accepts_pseudo_counts() const override { return true; }
  void set_pseudo_counts(PseudoCounts counts) override { sampler_.set_pseudo_counts(std::move(counts)); }
  std::optional<BeamState> snapshot() const override { return BeamState{sampler_.params(), sampler_.states()}; }
  const BeamSampler& sampler() const { return sampler_; }

 private:
  BeamSampler sampler_;
  PriorTailOptions tail_;
};

/// The beam sampler's kernel: iPOMDP world models and iFSC policies alike, by its options.
class BeamKernel : public PriorKernel {
 public:
  /// `tail`: how draw() completes the chains' draws (the iFSC policy prior's policy samples).
  explicit BeamKernel(BeamSamplerOptions options, PriorTailOptions tail = {});
  std::unique_ptr<PriorChain> start(const IohmmData& data, Rng& rng) const override;
  std::unique_ptr<PriorChain> resume(const IohmmData& data, const BeamState& from, Rng& rng) const override;
  const BeamSamplerOptions& options() const { return options_; }
  const PriorTailOptions& tail() const { return tail_; }

 private:
  BeamSamplerOptions options_;
  PriorTailOptions tail_;
};

}  // namespace ppi
