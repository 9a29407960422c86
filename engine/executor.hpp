#pragma once
// The executor: runs an InferenceProgram (engine/inference_program.hpp) on one data set, phase by
// phase, calling every step's kernel through the registry (engine/kernel.hpp). There is no code
// per approach here: the program says which kernels run, in which phase, how often.
//
//   1. every chain c (in parallel over `threads`), from its own stream, runs the pool, sweeps and
//      fit phases in order on its own InferenceState:
//        pool    burn-in sweeps, then `pool` draws of M every `thin` sweeps into the pool;
//        sweeps  k = 1..burnin + samples·thin; after the burn-in, every `thin` sweeps the current
//                (M, π_e) is recorded;
//        fit     one application, then M is recorded;
//   2. every recorded world model is solved with the plan chain (plan(M)), in parallel;
//   3. every per-sample phase adds each kernel's log-weight factor to each recorded sample.
// a_k (the coupling's scale at sweep k of the sweeps phase) is set on the state before each sweep.
// Every figure of every sweep goes to the trace.
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/factor_graph.hpp"
#include "engine/inference_program.hpp"
#include "engine/inference_state.hpp"
#include "engine/registry.hpp"

namespace ppi {

/// One sweep of one chain, as the trace keeps it.
struct SweepRecord {
  int chain = 0;
  std::string phase;
  long long sweep = 0;
  double temperature = 1;
  int world_states = -1;             ///< K of M after the sweep (-1: M not set)
  double world_log_joint = 0;
  double world_log_likelihood = std::nan("");  ///< the world kernel's log likelihood (NaN: M not set)
  int policy_nodes = -1;             ///< K of π_e (-1: π_e not set)
  double policy_log_joint = 0;
  double world_alpha = std::nan(""), world_gamma = std::nan("");    ///< M's α0 and γ (NaN: M not set)
  double policy_alpha = std::nan(""), policy_gamma = std::nan("");  ///< π_e's α0 and γ
  std::map<std::string, double, std::less<>> notes;  ///< the kernels' own figures (mh_accept, ...)
};

struct ExecutorOptions {
  int threads = 1;
  std::uint64_t seed = 0;     ///< chain c draws from make_rng(seed, {c}); solve i from derive_seed(seed, {kPlanStream, i})
  bool plan_samples = true;   ///< step 2; per-sample phases force it
  /// Step 2 solves the whole plan chain, BPI's controller too (--save-samples writes it); otherwise
  /// only acting_planners(), what the agent and the weights use.
  bool plan_controllers = false;
  std::function<bool()> interrupted;  ///< polled before every sweep
  /// Warm starts: chain c continues from (*warm_start)[c] (InferenceResult::final_states of the
  /// update before); null or shorter: those chains start afresh.
  const std::vector<WarmStart>* warm_start = nullptr;
  /// Step 1 only: the chains (their trace, samples and final states), no planning or weighting
  /// (a resume replaying earlier updates to reach a warm start).
  bool chains_only = false;
};

/// What a run of the program gives.
struct InferenceResult {
  std::vector<RecordedSample> samples;                       ///< every chain's, in chain order
  std::vector<std::shared_ptr<const SolvedModel>> planned;   ///< plan(samples[i].world), when planned
  std::vector<SweepRecord> trace;
  int mh_proposals = 0, mh_accepted = 0;                     ///< from the kernels' "mh_accept" notes
  double seconds_sampling = 0, seconds_planning = 0, seconds_weighting = 0;
  bool interrupted = false;
  /// Where every chain's prior chains stopped, for the next update's warm start.
  std::vector<WarmStart> final_states;

  /// Normalised weights of the samples (log-sum-exp; all −∞ gives equal weights).
  std::vector<double> weights() const;
  /// Effective sample size (Σw)² / Σw² of weights().
  double effective_sample_size() const;
};

/// A failure inside a kernel, with where it happened.
class KernelFailure : public std::runtime_error {
 public:
  KernelFailure(std::string kernel, std::string where, const std::string& what);
  const std::string& kernel() const { return kernel_; }
  const std::string& where() const { return where_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string kernel_, where_, reason_;
};

/// The stream index of the solves in step 2: solve i uses derive_seed(seed, {kPlanStream, i}).
inline constexpr std::uint64_t kPlanStream = 1u << 20;
/// The stream index of the per-sample weights: sample i uses make_rng(seed, {kWeightStream, i}).
inline constexpr std::uint64_t kWeightStream = (1u << 20) + 1;

/// Runs `program` (built from `graph`, sized to its environment: size_to_environment) on `inputs`.
/// Throws KernelFailure when a kernel throws.
InferenceResult run_inference(const InferenceProgram& program, const FactorGraph& graph, const Registry& registry,
                              std::shared_ptr<const InferenceInputs> inputs, const ExecutorOptions& options);

/// `graph` with every integer parameter of its factors that the entry marks as sized by the
/// environment (Param::environment_sized) and that is 0 replaced by min(cap, true_states):
/// `finite(states = 0)` means min(25, |S|), the paper's EM baseline. std::invalid_argument when
/// such a parameter is 0 and `true_states` is not positive.
FactorGraph size_to_environment(FactorGraph graph, const Registry& registry, int true_states);

}  // namespace ppi
