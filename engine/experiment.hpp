#pragma once
// The paper's experiment protocol (§4), run from a spec's factor graph and inference program:
// for every trial, the agent acts in the environment for N interactions in episodes of at most
// `episode_cap` steps (shorter when the environment's task is achieved); at each episode start it
// is shown an expert episode with probability expert_probability(n, N) while n < expert_until;
// every `update_every` interactions (checked at episode end) inference runs from scratch on every
// history so far, every sampled model is planned, and `test_episodes` test episodes (not added to
// the data) measure the new policy. Expert steps do not count towards n. An update's
// cumulative_reward sums the agent's training rewards; Table 1's cumulative line is the area under
// the test curve (run_directory.cpp; docs/choices.md).
// Reference policies run through the same protocol in every trial: uniformly random actions; the
// true model's plan (the ceiling) when the world has a tabular model; the expert, when it gives
// demonstrations.
//
// Streams: trial t draws its world from make_rng(seed, {t, kWorldStream}), its expert offers and
// episodes from {t, kExpertStream}, its actions from {t, kActStream}; update u's inference from
// derive_seed(seed, {t, kUpdateStream, u}); test episode e of update u from {t, kTestStream, u, e}.
// Trials run in parallel on `threads`; nothing depends on the thread count.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/agent.hpp"
#include "engine/executor.hpp"
#include "engine/factor_graph.hpp"
#include "engine/inference_program.hpp"
#include "engine/option_schema.hpp"
#include "engine/registry.hpp"
#include "runtime/episode_end.hpp"
#include "runtime/pomdp.hpp"
#include "runtime/world_simulator.hpp"

namespace ppi {

struct TrialCheckpoint;

/// The `experiment` settings, evaluated.
struct Protocol {
  int trials = 10;
  long long iterations = 2500;  ///< N
  long long update_every = 100;
  int episode_cap = 50;
  int test_episodes = 50;
  Formula expert_probability;    ///< in n and N
  double expert_until = 1875;    ///< in interactions
  std::shared_ptr<const ActionRule> act;       ///< training episodes
  std::shared_ptr<const ActionRule> test_act;  ///< test episodes
  EpisodeEndRule episode_end = EpisodeEndRule::task;

  /// From the checked `experiment` call: protocol_schema()'s decoder, then the action rules
  /// through their entries in `registry`.
  static Protocol from(const ResolvedCall& experiment, const Registry& registry);
  double expert_probability_at(long long n) const;
};

/// The `experiment` settings, each bound to its member of Protocol: the entry's signature, its
/// defaults (Protocol{}'s, the formulas' and action rules' declared with them) and the decoder.
const OptionSchema<Protocol>& protocol_schema();

/// A mean with its 95% confidence half-width (Student's t on n − 1 degrees of freedom).
struct MeanCi {
  double mean = 0;
  double ci95 = 0;
  int n = 0;
  static MeanCi of(const std::vector<double>& values);
};

/// One row of curves.csv: the state of one trial after one update.
struct UpdateRecord {
  int trial = 0;   ///< 1-based
  int update = 0;  ///< 1-based
  long long n = 0;              ///< the agent's interactions so far
  long long expert_steps = 0;   ///< expert steps shown so far
  int expert_episodes = 0;
  MeanCi test_return;           ///< undiscounted test-episode returns
  MeanCi test_discounted;       ///< discounted
  MeanCi test_per_step;         ///< each test episode's undiscounted return over its length (mean NaN: not recorded)
  double cumulative_reward = 0; ///< the agent's training rewards so far (curves.csv: training_reward)
  int samples = 0;              ///< samples the agent acts with
  double ess = 0;               ///< effective sample size of their weights
  double mh_acceptance = -1;    ///< -1: no MH step
  double world_states = -1;     ///< mean K of the sampled world models (-1: none)
  double policy_nodes = -1;     ///< mean K of the sampled controllers (-1: none)
  int fallbacks = 0;            ///< steps in which every model ruled out what happened (training, since the update before)
  int histories = -1;           ///< histories (expert and agent) the update's inference saw (checkpoints only; -1: unknown)
  // Timing (run.json and the progress line only; never in curves.csv, which must not depend on the machine).
  double seconds_inference = 0, seconds_planning = 0, seconds_test = 0;
};

/// Per sweep of one update: what the trace file keeps.
struct UpdateTrace {
  int trial = 0, update = 0;
  std::vector<SweepRecord> sweeps;
  std::vector<double> log_weights;  ///< of the samples acted with, unnormalised
  std::vector<double> weights;      ///< normalised
};

/// One trial's outcome for a policy that does not learn (random, the true-model plan).
struct ReferenceRecord {
  int trial = 0;
  double cumulative_reward = 0;
  MeanCi test_return, test_discounted, test_per_step;
};

struct TrialRecord {
  int trial = 0;
  std::vector<UpdateRecord> updates;
  double cumulative_reward = 0;
  long long agent_steps = 0, expert_steps = 0;
  int expert_episodes = 0, agent_episodes = 0;
  ReferenceRecord random;
  std::optional<ReferenceRecord> true_model;  ///< a world with a tabular model only
  std::optional<ReferenceRecord> expert;      ///< an expert who gives demonstrations only
  /// The final reward: the test mean after the last update (0 updates: the random policy's).
  double final_reward() const;
  /// The final reward per step: the mean per-step test reward after the last update (0 updates:
  /// the random policy's).
  double final_per_step() const;
};

/// What a run gives, and what it did not finish.
struct ExperimentResult {
  std::vector<TrialRecord> trials;  ///< in trial order (complete trials only)
  bool interrupted = false;
  double seconds = 0;
};

/// Hooks of a run (called from the trial's thread, under a lock the experiment holds).
struct ExperimentObserver {
  std::function<void(const UpdateRecord&, const UpdateTrace&)> on_update;
  std::function<void(const TrialRecord&)> on_trial;
  /// The first test episode of an update in a world with a picture (WorldSimulator::scenery): the
  /// world's fixed lines and the pose after every step (the first: before the first action).
  std::function<void(int trial, int update, const std::vector<Polyline>& scenery, const std::vector<Polyline>& poses)> on_path;
  /// The samples of an update, for --save-samples: the models (with their plans) and controllers.
  std::function<void(int trial, int update, const InferenceResult&)> on_samples;
  /// Polled before every episode and every sweep: true abandons the update in flight (a signal).
  std::function<bool()> interrupted;
  /// Polled after every update and before a trial starts: true ends every trial at that update
  /// boundary (a time limit). Either way the result is marked interrupted.
  std::function<bool()> stop_after_update;
  /// After every update (after on_update) and at the end of every trial (after on_trial): the
  /// trial's state, for `ppi infer --resume` (engine/checkpoint.hpp).
  std::function<void(const struct TrialCheckpoint&)> on_checkpoint;
};

struct ExperimentOptions {
  std::uint64_t seed = 1;
  int threads = 1;
  /// Threads each trial uses for its own work (chains, solves, a sweep's independent pieces), so
  /// that threads / threads_per_trial trials run at once. 0: min(threads, trials) trials at once,
  /// each with the threads left over. Results never depend on either.
  int threads_per_trial = 0;
  bool keep_samples = false;  ///< call on_samples
  /// Resume: the last checkpoint of every trial that has one (by trial number). A complete trial is
  /// taken as it is; a partial one continues from its update boundary, its agent rebuilt by
  /// re-running that update's inference with the update's own seed (with warm_start = on, the
  /// chains of the updates before it are replayed first, to start where they stopped).
  const std::map<int, TrialCheckpoint>* resume = nullptr;
  /// The trials this process runs (null: all); the others are another MPI rank's (engine/ranks.hpp).
  std::function<bool(int trial)> runs_trial;
};

/// The environment of a graph, built once per run and shared by its trials.
struct World {
  std::shared_ptr<const WorldSimulator> simulator;  ///< a TabularWorld for a table
  RewardSymbolTable rewards;                        ///< the rewards it declares
  std::string description;                          ///< "tiger", "pomdp(file = ...)"

  const WorldSymbols& symbols() const;
  /// The tabular model, when the world has one.
  const Pomdp* model() const { return simulator->model(); }
  /// What the models learn over: the world's symbols, reward set and discount.
  IpomdpProblem problem() const;
  /// `step` when it is one the world may give (an observation in range, a declared reward);
  /// std::runtime_error naming the environment otherwise.
  WorldStep checked(const WorldStep& step) const;
};

/// Builds the environment of `graph` through its registry entry.
World make_world(const FactorGraph& graph, const Registry& registry, EpisodeEndRule episode_end);

/// The planners of the graph's `plan` chain, through their registry entries.
PlanChain plan_chain_of(const FactorGraph& graph, const Registry& registry);

/// A compiled run bound to its registry entries, built once before any trial runs: the graph and
/// program, and what they are made into (the protocol, the environment, the plan chain).
struct RunPlan {
  FactorGraph graph;        ///< as compiled (what run.json records)
  FactorGraph sized_graph;  ///< `graph` sized to the environment (size_to_environment): what the kernels read
  InferenceProgram program;
  const Registry* registry = nullptr;
  Protocol protocol;
  World world;
  PlanChain planners;
};
/// Builds the run's protocol, world and plan chain through the registry (ppi::UsageError when an
/// entry cannot build them).
RunPlan bind_run(FactorGraph graph, InferenceProgram program, const Registry& registry);

/// What the test episodes of one update give: their returns, undiscounted and discounted, and each
/// episode's undiscounted return divided by its length (its reward per step).
struct TestReturns {
  MeanCi undiscounted, discounted, per_step;
};

/// Test episodes of a frozen agent (not added to any data): `protocol.test_episodes` episodes of
/// at most `protocol.episode_cap` steps with `protocol.test_act`, each from the agent as it is
/// now; episode e draws from make_rng(base, {e}). With `poses`, the first episode's poses
/// (WorldEpisode::pose, before the first step and after each).
TestReturns test_agent(const SampleAgent& agent, const World& world, const Protocol& protocol, std::uint64_t base,
                       std::vector<Polyline>* poses = nullptr);

/// Whether the approach acts with its controller samples (`act_with = policies`).
bool acts_with_policies(const InferenceProgram& program);

/// The agent of an update's samples: controllers when the approach acts with policies, else
/// every recorded world model with its plan and weight.
SampleAgent agent_of(const InferenceResult& result, const InferenceProgram& program, const IpomdpProblem& problem);

/// Runs the protocol. Throws KernelFailure / ExperimentFailure naming the trial and update.
ExperimentResult run_experiment(const RunPlan& plan, const ExperimentOptions& options, const ExperimentObserver& observer = {});
/// run_experiment on bind_run(graph, program, registry).
ExperimentResult run_experiment(const FactorGraph& graph, const InferenceProgram& program, const Registry& registry,
                                const ExperimentOptions& options, const ExperimentObserver& observer = {});

/// A failure during a run, with the coordinates a user needs to reproduce it.
class ExperimentFailure : public std::runtime_error {
  // what(): "<the failure> (trial T, update U, seed S)"; update 0 means before the first update.
 public:
  ExperimentFailure(int trial, int update, std::uint64_t seed, const std::string& what);
  int trial() const { return trial_; }
  int update() const { return update_; }

 private:
  int trial_, update_;
};

inline constexpr std::uint64_t kWorldStream = 1, kExpertStream = 2, kActStream = 3, kUpdateStream = 4, kTestStream = 5,
                               kReferenceStream = 6;

}  // namespace ppi
