#pragma once
// EM (Baum–Welch) for a finite input–output POMDP: the paper's EM baseline (Doshi-Velez et al.,
// NIPS 2010, §4: K = min(25, |S|) states, retrained from random starts at every update).
//
// Model: hidden states s_1..s_{L+1} for an episode of length L:
//   s_1 ~ π0,  r_t ~ Rw[a_t](s_t, ·),  s_{t+1} ~ T[a_t](s_t, ·),  o_t ~ Ω[a_t](s_{t+1}, ·).
// Rewards are categorical symbols: RewardSymbolTable (inference/iohmm_data.hpp, shared with the
// beam sampler) maps distinct values to symbols and back (rvals).
//
// What fit_em computes: a local maximum of the posterior p(θ | D) under independent symmetric
// Dirichlet(1 + κ) priors on every row (the MAP M-step with pseudo-counts κ), found by the scaled
// forward–backward E-step, with random restarts (rows from Dirichlet(1)), keeping the
// restart with the best final log-likelihood. Complexity O(L_tot · K²) per iteration.
// What it guarantees: every returned row is a probability vector with strictly positive entries;
// no NaN for any valid input (empty data, one-step episodes, unused actions or observations);
// results depend only on the data and the options (seed included), never on a global engine.
// What it does not: find the global optimum, or identify states (labels are arbitrary).
// Kernels never print.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "inference/iohmm_data.hpp"
#include "inference/ipomdp_posterior.hpp"
#include "runtime/history.hpp"
#include "runtime/pomdp.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// A finite input–output POMDP with K states, as EM estimates it. All matrices are dense and
/// row-stochastic (rows indexed by the state the distribution is conditioned on):
///   T[a](j, k)      = P(s_{t+1} = k | s_t = j, a_t = a)          K×K
///   Omega[a](k, o)  = P(o_t = o | s_{t+1} = k, a_t = a)          K×Z
///   Rw[a](j, r)     = P(reward symbol r | s_t = j, a_t = a)       K×|R|
struct EmParameters {
  Eigen::VectorXd start;  ///< π0, K
  std::vector<Eigen::MatrixXd> T;
  std::vector<Eigen::MatrixXd> Omega;
  std::vector<Eigen::MatrixXd> Rw;

  int num_states() const { return static_cast<int>(start.size()); }
  int num_actions() const { return static_cast<int>(T.size()); }
  int num_observations() const { return Omega.empty() ? 0 : static_cast<int>(Omega[0].cols()); }
  int num_rewards() const { return Rw.empty() ? 0 : static_cast<int>(Rw[0].cols()); }

  /// Every row (π0 included) drawn from Dirichlet(1), through exponential (Gamma(1)) variates.
  static EmParameters random(int states, int actions, int observations, int rewards, Rng& rng);
};

/// The E-step of one episode, exposed for tests. Column t of `gamma` is
/// γ_{t+1} = P(s_{t+1} | episode), t = 0..L; xi[t](j, k) = P(s_{t+1} = j, s_{t+2} = k | episode),
/// t = 0..L-1 (0-based storage of 1-based quantities).
struct EpisodePosterior {
  Eigen::MatrixXd gamma;              ///< K×(L+1)
  std::vector<Eigen::MatrixXd> xi;    ///< L matrices K×K
  double log_likelihood = 0.0;        ///< log p(o_{1:L}, r_{1:L} | a_{1:L}, θ)
};

/// Scaled forward–backward on one episode. Throws ppi::UsageError when an action, observation or
/// reward of the episode is outside the parameters' ranges, std::domain_error when the episode
/// has probability zero under `params`.
EpisodePosterior forward_backward(const EmParameters& params, const History& episode,
                                  const RewardSymbolTable& rewards);

/// log p(D | θ), summed over episodes with the same scaled forward pass.
double log_likelihood(const EmParameters& params, const Dataset& data, const RewardSymbolTable& rewards);

/// κ·Σ log θ over every entry of π0, T, Ω and Rw: the log density, up to a constant, of the
/// independent Dirichlet(1 + κ) row priors the MAP M-step uses.
double em_log_prior(const EmParameters& params, double pseudo_count);

struct EmOptions {
  int states = 0;               ///< K; the paper uses min(25, |S|)
  int max_iterations = 200;     ///< M-steps per restart (0: only evaluate the random start)
  double tolerance = 1e-6;      ///< stop when |Δ ll| ≤ tolerance·|ll| between iterations
  int restarts = 1;             ///< random starts; the best final log-likelihood is kept
  double pseudo_count = 1e-3;   ///< κ > 0 added to every expected count in the M-step
  std::uint64_t seed = 0;       ///< restart r draws from make_rng(seed, {r})
};

struct EmResult {
  EmParameters parameters;        ///< θ of the best restart
  RewardSymbolTable rewards;      ///< the symbol table Rw is indexed by (rvals)
  /// Log-likelihood of the best restart: entry 0 at the random start, entry i after M-step i.
  /// Non-decreasing in practice while the tolerance is not tiny; see log_posterior_trace.
  std::vector<double> log_likelihood_trace;
  /// log_likelihood_trace + em_log_prior of the same parameters: the objective the MAP M-step
  /// maximises, non-decreasing up to rounding at every iteration. (The log-likelihood alone can
  /// fall by ~1e-8 relative per iteration late in long runs, when κ pulls rows off a boundary.)
  std::vector<double> log_posterior_trace;
  int iterations = 0;             ///< M-steps taken by the best restart
  bool converged = false;         ///< the best restart met the tolerance before max_iterations
  double best_log_likelihood = 0.0;  ///< log p(D | parameters) = log_likelihood_trace.back()
  int best_restart = 0;
  std::vector<double> restart_log_likelihoods;  ///< final log-likelihood of every restart
};

/// Baum–Welch with random restarts. The reward table is built from the data.
/// Throws ppi::UsageError on invalid options or on data outside [0, num_actions) ×
/// [0, num_observations).
EmResult fit_em(const Dataset& data, int num_actions, int num_observations, const EmOptions& options);
/// The same, with the reward symbols given (e.g. RewardSymbolTable::from_pomdp, the domain's
/// reward set, so |R| does not change between updates); every reward in the data must be in it.
EmResult fit_em(const Dataset& data, int num_actions, int num_observations, const RewardSymbolTable& rewards,
                const EmOptions& options);

/// A planning model from an EM fit: T and O as estimated, start = π0, expected reward
/// R̄(s, a) = Σ_r Rw[a](s, r)·rvals[r] (0 when the reward set is empty). Names are s0.., a0.., o0...
/// Throws ppi::UsageError when `discount` is outside [0, 1].
Pomdp to_pomdp(const EmResult& result, double discount);

/// The fit as a world-model sample (the form the agent plans and filters with): to_pomdp with the
/// problem's discount and names, Rw as the reward distributions, num_instantiated = K, the
/// log-likelihood of the fit. The fit's reward symbols must be the problem's (fit with them).
IpomdpSample to_world_sample(const EmResult& result, const IpomdpProblem& problem);

}  // namespace ppi
