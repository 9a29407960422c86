#pragma once
// The iPOMDP world-model posterior (Doshi-Velez 2009): the beam sampler on all episodes (agent
// and expert: actions are exogenous inputs), each sample converted to a finite POMDP with K + 1
// states, where state K is one aggregate "new state" standing for every uninstantiated state:
//   T'[a](j, ·) = T[a](j, 0..K) for j < K (column K = the remainder),  T'[a](K, ·) = β;
//   Ω'[a](k, ·) = Ω[a](k, ·) for k < K,  Ω'[a](K, ·) = H_o / Σ H_o = uniform;
//   R(r | k, a) likewise with H_r; R̄'(k, a) = Σ_r R(r | k, a) · rvals[r];  b0 = P0.
// The full reward-symbol distributions are kept beside the Pomdp (the agent's weight and
// belief updates use them).
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "inference/tempering.hpp"
#include "inference/beam_sampler.hpp"
#include "inference/posterior_run.hpp"
#include "inference/iohmm_data.hpp"
#include "runtime/history.hpp"
#include "runtime/pomdp.hpp"
#include "runtime/world_simulator.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// What the world model knows about the domain: sizes, names, reward symbols, discount.
struct IpomdpProblem {
  int num_actions = 1;
  int num_observations = 1;
  RewardSymbolTable rewards;
  std::vector<std::string> action_names;       ///< empty: "a0", "a1", ...
  std::vector<std::string> observation_names;  ///< empty: "o0", "o1", ...
  double discount = 0.95;

  /// Sizes, names, discount and the reward set (distinct R(s,a)) of a known domain, so that |R|
  /// does not change between updates.
  static IpomdpProblem from_domain(const Pomdp& domain);
  /// A world's symbols, reward set and discount (for a table the same as from_domain).
  static IpomdpProblem from_symbols(const WorldSymbols& symbols);
  /// Sizes given, reward symbols from the data (when the domain's reward set is unknown).
  static IpomdpProblem from_data(const Dataset& data, int num_actions, int num_observations, double discount = 0.95);
};

/// Defaults for the world model (the paper gives none): α0 ~ Ga(1, 1), γ ~ Ga(5, 1), H_o = 1,
/// H_r = 0.1.
BeamSamplerOptions ipomdp_default_options();

/// The MCMC kernel of the world-model posterior; both are kept so results can be compared
/// (docs/results/posterior.md).
enum class WorldKernel {
  beam,        ///< the beam sampler, the paper's
  weak_limit,  ///< blocked Gibbs on the weak-limit truncation (finite_gibbs.hpp), same prior
};
const char* to_string(WorldKernel k);
const std::vector<std::string>& world_kernel_names();
/// Parses a name of world_kernel_names(); ppi::UsageError naming the choices otherwise.
WorldKernel parse_world_kernel(std::string_view name);

struct IpomdpOptions {
  BeamSamplerOptions sampler = ipomdp_default_options();  ///< the prior (either kernel) and the beam's settings
  /// The default by measured predictive quality (docs/results/posterior.md): at the paper's 1000
  /// sweeps the weak-limit chains recover 0.95 of the held-out gap on shuttle (beam: 0.74) and
  /// 0.64 on gridworld (0.47), level elsewhere, at about half the beam sampler's sweeps/s.
  WorldKernel kernel = WorldKernel::weak_limit;
  int truncation = 30;  ///< weak_limit: the number of states K of the truncation (≥ 2× the states the chains use)
  int split_merge = 0;  ///< weak_limit: split–merge proposals per sweep (finite_gibbs.hpp)
  /// K0 of the random start, labels uniform over K0 states; 0: the kernel's default (the beam
  /// sampler sampler.initial_states, the weak limit all `truncation` states).
  int initial_states = 0;
  TemperingOptions tempering;  ///< weak_limit: replicas > 1 runs parallel tempering (tempering.hpp)
  RunSchedule schedule;  ///< burn-in 500, 50 samples, thin 10

  /// The beam sampler's settings: `sampler` with K0 = initial_states when that is set.
  BeamSamplerOptions beam_options() const;
  /// Throws std::invalid_argument when the settings do not fit together: split–merge or replicas
  /// with the beam sampler, split–merge with replicas > 1, a start with more states than the
  /// truncation (weak limit) or max_states (beam).
  void validate() const;
};

/// The beam sampler of the world model's posterior (options.kernel is not read).
std::unique_ptr<PriorKernel> beam_world_kernel(const IpomdpOptions& options);
/// Blocked Gibbs on the weak-limit truncation, with parallel tempering when options.tempering has
/// replicas > 1 (options.kernel is not read).
std::unique_ptr<PriorKernel> weak_limit_world_kernel(const IpomdpOptions& options);
/// The one of the two options.kernel names.
std::unique_ptr<PriorKernel> world_kernel(const IpomdpOptions& options);

/// One posterior sample as a finite model.
struct IpomdpSample : SampleInfo {
  Pomdp pomdp;                                ///< K + 1 states; state K is the aggregate new state
  std::vector<Eigen::MatrixXd> reward_probs;  ///< [action] (K + 1) × |R|: P(r | s, a)
  std::vector<double> rvals;                  ///< rvals[r], the value of reward symbol r
};

using IpomdpPosterior = PosteriorRun<IpomdpSample>;

/// Converts one sampler draw as the file comment says (world-model channel layout of world_model_data).
IpomdpSample to_ipomdp_sample(const HdpSample& sample, const IpomdpProblem& problem, const BeamSamplerOptions& options);

/// Runs the sampler on every history of `data` from a fresh random start and converts every sample.
IpomdpPosterior sample_ipomdp_posterior(const Dataset& data, const IpomdpProblem& problem, const IpomdpOptions& options,
                                        Rng& rng, const RunCallbacks& callbacks = {});

/// Deterministic reward distributions of a known model: P(r | s, a) = 1[r = symbol(R(s, a))].
std::vector<Eigen::MatrixXd> deterministic_reward_probs(const Pomdp& pomdp, const RewardSymbolTable& rewards);

/// A known model as a world-model sample: its POMDP, deterministic reward distributions over
/// `rewards`, every state instantiated (the true model's agent, and tests of acting).
IpomdpSample known_model_sample(const Pomdp& pomdp, const RewardSymbolTable& rewards);

/// One step of the exact filter of a finite model with reward distributions (the reward is
/// evidence too): p = P(o, r | b, a) = Σ_s b(s) R(r | s, a) Σ_s' T[a](s, s') Ω[a](s', o), and,
/// when p > 0, b ← the posterior over the next state. Returns p; leaves b unchanged when p = 0
/// (the caller decides how to recover). `reward_symbol` < 0 conditions on the observation only.
double filter_step(const Pomdp& pomdp, const std::vector<Eigen::MatrixXd>& reward_probs, Eigen::VectorXd& belief,
                   int action, int observation, int reward_symbol);

/// log p(o_{1:L}, r_{1:L} | a_{1:L}) of one history under a finite model with reward
/// distributions, by the scaled forward pass (r from the current state, o from the next).
/// −∞ when the history is impossible.
double history_log_likelihood(const Pomdp& pomdp, const std::vector<Eigen::MatrixXd>& reward_probs,
                              const RewardSymbolTable& rewards, const History& history);
double history_log_likelihood(const IpomdpSample& sample, const RewardSymbolTable& rewards, const History& history);
/// log p(o_{1:L} | a_{1:L}) of one history under a finite model, rewards ignored (the held-out
/// predictive score of `ppi score`). −∞ when the history is impossible.
double observation_log_likelihood(const Pomdp& pomdp, const History& history);

}  // namespace ppi
