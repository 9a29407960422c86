#pragma once
// What one run of an inference program works on: the data, the current values of the latent
// variables of the factor graph (the world model M and the expert's policy π_e), approach #3's
// pool, the samples recorded so far, where the program is (phase, sweep k, a_k), and the sweep's
// diagnostics. Kernels (engine/kernel.hpp) read and write it; the executor (engine/executor.hpp)
// owns it, one per chain.
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/factor_graph.hpp"
#include "inference/beam_sampler.hpp"
#include "inference/coupling.hpp"
#include "inference/ifsc_posterior.hpp"
#include "inference/iohmm_data.hpp"
#include "inference/ipomdp_posterior.hpp"
#include "inference/planning/plan_chain.hpp"
#include "inference/prior_chain.hpp"
#include "runtime/history.hpp"

namespace ppi {

/// What every chain of an update shares: the data and what is known of the domain.
struct InferenceInputs {
  Dataset data;               ///< every history so far (agent and expert), in order
  IpomdpProblem problem;      ///< sizes, names, reward symbols, discount of the world
  PlanChain planners;  ///< plan(M): the spec's `plan` chain
};

/// A recorded draw of the program: the world model, the expert's policy or both, and its
/// importance log-weight (0 until a per-sample kernel adds to it).
struct RecordedSample {
  std::shared_ptr<const IpomdpSample> world;  ///< null when the program records no world model
  std::shared_ptr<const IfscSample> policy;   ///< null when it records no policy
  double log_weight = 0;
  int chain = 0;
  long long sweep = 0;  ///< the sweep that produced it (0 for a fit)
};

/// Where one chain's prior chains stopped (their PriorChain::snapshot), carried from an update
/// to the next when the spec asks for warm starts (`infer { warm_start = on; }`).
struct WarmStart {
  std::optional<BeamState> world, policy;
};

/// The state of one chain of one inference run.
class InferenceState {
 public:
  explicit InferenceState(std::shared_ptr<const InferenceInputs> inputs, int chain = 0);

  const InferenceInputs& inputs() const { return *inputs_; }
  /// Computes the lazily built views of the data (expert_data, world_data, policy_data) now, so
  /// that threads that only read the state afterwards (the per-sample weigh() calls, which run in
  /// parallel) never build them at the same time.
  void prepare_concurrent_reads() const;
  const Dataset& data() const { return inputs_->data; }
  const IpomdpProblem& problem() const { return inputs_->problem; }
  int chain() const { return chain_; }
  /// Threads this chain may use inside a sweep (a kernel's independent pieces of work; the results
  /// never depend on it).
  int threads = 1;
  /// The expert's histories only (D_e).
  const Dataset& expert_data() const;
  /// The world-model sequences of every history (world_model_data), built on first use.
  const IohmmData& world_data() const;
  /// The expert's (a, o) sequences as policy data (policy_data), built on first use.
  const IohmmData& policy_data() const;

  // ---- the world model M --------------------------------------------------------------------
  /// M = a draw of a prior chain (world-model layout); converted to a finite model on demand.
  void set_world(HdpParameters params, const IterationStats& stats);
  /// M = a ready finite model (a pool draw, an EM fit).
  void set_world(std::shared_ptr<const IpomdpSample> model);
  bool has_world() const { return world_params_.has_value() || world_model_ != nullptr; }
  /// M as a finite model. std::logic_error when no kernel has set M yet.
  const std::shared_ptr<const IpomdpSample>& world() const;
  /// Diagnostics of the sweep that drew M (iteration 0 for a ready model).
  const IterationStats& world_stats() const { return world_stats_; }

  // ---- the expert's policy π_e --------------------------------------------------------------
  /// π_e = `params`; `complete`, when given, fills in what the draw leaves to its prior (the tail
  /// of the stick-breaking construction, PriorChain::complete) the first time π_e is read, so a
  /// sweep whose π_e nothing reads (one not recorded) does not pay for it.
  void set_policy(HdpParameters params, const IterationStats& stats, std::function<void(HdpParameters&)> complete = {});
  bool has_policy() const { return policy_params_.has_value() || policy_ != nullptr; }
  /// π_e as a finite controller. std::logic_error when no kernel has set π_e yet.
  const std::shared_ptr<const IfscSample>& policy() const;
  /// The compact parameters of π_e (node-aligned with the chain that drew it).
  const HdpParameters& policy_parameters() const;
  const IterationStats& policy_stats() const { return policy_stats_; }

  /// π_e improved by BPI in a world model, remembered for the current π_e (approach #3 computes
  /// it in the MH step, and the next policy step needs the same one): the stored entry for `world`,
  /// or null. Setting π_e forgets every entry.
  std::shared_ptr<const ImprovedPolicy> improved_policy(const IpomdpSample* world) const;
  void remember_improved_policy(const IpomdpSample* world, std::shared_ptr<const ImprovedPolicy> improved);

  // ---- warm starts ---------------------------------------------------------------------------
  /// The previous update's final chain states (null or empty: every chain starts afresh).
  const WarmStart* warm_from = nullptr;
  /// This run's, filled by finish_chain.
  WarmStart warm_to;
  /// A chain of `prior` on the data of `role` (world_prior: world_data, policy_prior:
  /// policy_data), resumed from warm_from when it holds a snapshot for the role.
  std::unique_ptr<PriorChain> start_chain(const PriorKernel& prior, FactorRole role, Rng& rng) const;
  /// Keeps the chain's snapshot as the role's warm start for the next update.
  void finish_chain(FactorRole role, const PriorChain& chain);

  // ---- approach #3's pool of world models ---------------------------------------------------
  std::vector<std::shared_ptr<const IpomdpSample>> pool;

  // ---- recorded samples ---------------------------------------------------------------------
  std::vector<RecordedSample> samples;
  /// Solved samples for the per-sample phases: planned[i] = plan(samples[i].world).
  std::vector<std::shared_ptr<const SolvedModel>> planned;

  // ---- where the program is -----------------------------------------------------------------
  std::string phase;        ///< the phase's name
  long long sweep = 0;      ///< k, 1-based within the phase
  long long sweeps = 0;     ///< the phase's total
  long long burnin = 0;
  double temperature = 1;   ///< a_k of the coupling at this sweep (1 without a coupling)

  // ---- diagnostics of the current sweep (written to the run's trace) -------------------------
  /// Records a named figure of this sweep ("mh_accept" = 1 or 0, "policy_nodes", ...).
  void note(std::string_view name, double value) { notes_[std::string(name)] = value; }
  const std::map<std::string, double, std::less<>>& notes() const { return notes_; }
  void clear_notes() { notes_.clear(); }

 private:
  std::shared_ptr<const InferenceInputs> inputs_;
  int chain_ = 0;
  mutable std::optional<Dataset> expert_;
  mutable std::optional<IohmmData> world_data_, policy_data_;
  std::optional<HdpParameters> world_params_;
  mutable std::shared_ptr<const IpomdpSample> world_model_;
  IterationStats world_stats_;
  mutable std::optional<HdpParameters> policy_params_;
  mutable std::function<void(HdpParameters&)> policy_complete_;
  void complete_policy() const;
  mutable std::shared_ptr<const IfscSample> policy_;
  IterationStats policy_stats_;
  std::vector<std::pair<const IpomdpSample*, std::shared_ptr<const ImprovedPolicy>>> improved_;
  std::map<std::string, double, std::less<>> notes_;
};

}  // namespace ppi
