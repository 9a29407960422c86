#pragma once
// `gibbs_finite`: a blocked Gibbs sampler for a FIXED-size Dirichlet input–output HMM, on the
// data layout of inference/iohmm_data.hpp, so it serves both uses: the world model (inputs =
// actions, observation from the next state, reward symbol from the current state) and the policy
// (inputs = observations, one action channel from the current node, final node dropped).
//
// Model (K states, indices 0..K-1):
//   start row        π0 ~ Dir(start · 1_K)                       s_1 ~ π0
//   transition rows  T[x](j, ·) ~ Dir(transitions · 1_K)         for every input x and state j
//   emission rows    E_c[r](k, ·) ~ Dir(H_c · 1_{Y_c})           channel c, row r (= x_t when the
//                                                                channel depends on the input, else 0)
// The symbol y^c_t of step t is emitted by s_t (attach = current) or s_{t+1} (attach = next) from
// row x_t (or 0); s_t → s_{t+1} is driven by x_t (IohmmData's conventions).
//
// One sweep (blocked Gibbs, both blocks exact):
//   1. rows | states: conjugate Dirichlet draws from the prior plus the counts of the current
//      state sequences, plus the pseudo-counts when set (they are part of the rows' prior);
//   2. states | rows: per episode, scaled forward filtering (each step normalised, the log
//      normalisers summed) and backward sampling.
// Every Dirichlet draw is in log space (inference/distributions.hpp), so tiny parameters such as
// H = 1e-6 never give NaN or an all-zero row. An episode of probability zero under the rows
// (possible only through parameters set by hand or underflow) throws std::runtime_error.
//
// Draws come in the HdpParameters K + 1 layout with an EMPTY remainder: beta[k < K] = 1/K,
// beta[K] = 0, start[K] = 0, column K of every transition row 0; alpha0 = transitions · K and
// gamma = 1 (unused by a finite prior).
//
// Weak-limit HDP mode (`weak_limit` set; Fox, Sudderth, Jordan & Willsky 2008/2011): the start
// and transition rows are Dir(α0·β) around shared top-level weights β ~ Dir(γ/K, …, γ/K), which
// tends to the HDP of the beam sampler as the truncation K grows; α0 and γ fixed or under Gamma
// hyperpriors. A sweep is then: states | rows (FFBS over all K states, no slice); the block
// (tables, α0, γ, β) | states with the rows integrated out — tables by Chinese-restaurant-table
// draws m_rk ~ CRT(n_rk, α0 β_k), α0 | m, n by Escobar–West auxiliary variables (exact with β
// fixed), γ | m with β integrated out by random-walk Metropolis on log γ (the exact density
// p(γ) Γ(γ)/Γ(γ + m_··) Π_k Γ(γ/K + m_·k)/Γ(γ/K)), then β | m, γ ~ Dir(γ/K + m_·k); finally rows |
// states, β, α0. parameters() then keeps only the states some sequence visits and folds the
// others into the remainder (β_rem, start and transition mass), the layout of the beam sampler's
// draws; full_parameters() keeps all K. Pseudo-counts are not supported in this mode.
//
// Split–merge moves (weak limit, `split_merge` > 0; Jain & Neal 2004, restricted Gibbs launch):
// after the states and before the hyperparameters, Metropolis–Hastings moves on (S, β) with the
// rows integrated out, target p(β | γ) p(S, Y | α0 β). Two positions i ≠ j are drawn. Same
// label c: a split gives j and some of c's positions a free (unvisited) label k, chosen by
// restricted Gibbs scans over {c, k} (a random launch, kSplitMergeScans − 1 intermediate scans,
// the final scan's probability in the ratio), and re-divides β_c + β_k by u ~ U(0, 1). Labels
// c ≠ k: a merge relabels k as c and gives k the share v ~ Beta(γ/K, 1) of β_c + β_k; the ratio
// holds the probability of the reverse split's final scan reaching the current labels. The
// rows are drawn afresh at the end of the sweep, so the move is exact (partial collapsing); a
// split needs a free label, so with every label visited only merges are proposed.
//
// Stats: iteration (sweeps done), num_states = K (weak-limit mode: the states visited), log_likelihood = log p(Y | rows) of the
// forward pass of the last sweep (the sum of its log normalisers, the states summed out; note
// that this differs from the beam sampler's "along the sampled path"), log_joint = log p(S, Y)
// of the new states with every row integrated out (Dirichlet–multinomial marginals under the
// prior including the pseudo-counts), alpha0, gamma. The beam-specific fields stay 0.
#include <memory>
#include <optional>
#include <vector>

#include "inference/beam_sampler.hpp"
#include "inference/iohmm_data.hpp"
#include "inference/prior_chain.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// The weak-limit HDP prior of the start and transition rows (see the file comment).
struct WeakLimitPrior {
  Concentration alpha0 = Concentration::gamma_prior(1.0, 1.0);  ///< α0 ~ Ga(1, 1) (the paper gives none)
  Concentration gamma = Concentration::gamma_prior(5.0, 1.0);   ///< γ ~ Ga(5, 1) (the paper gives none)
  int hyper_iterations = 20;  ///< auxiliary-variable rounds for α0, Metropolis steps for log γ
  /// Split–merge proposals per sweep (0 = none): Jain & Neal's restricted-Gibbs moves on the
  /// state labels, rows integrated out (the file comment).
  int split_merge = 0;
};

struct FiniteGibbsOptions {
  int states = 0;                     ///< K ≥ 1 (weak-limit mode: the truncation)
  /// The random start: every position's label uniform over the first K0 states (0: all K).
  /// Fewer shortens the burn-in where the data need few states, at the risk of starting below
  /// what they need (docs/results/posterior.md, "Where the chains start").
  int initial_states = 0;
  double transitions = 1.0;           ///< symmetric Dirichlet parameter of every transition row, > 0
  double start = 1.0;                 ///< symmetric Dirichlet parameter of the start row, > 0
  std::vector<double> emission_prior; ///< H per output channel, each > 0; empty = 1.0 for every channel
  /// Set: the weak-limit HDP prior replaces the symmetric `transitions` and `start` parameters.
  std::optional<WeakLimitPrior> weak_limit;

  /// H of channel c.
  double channel_prior(std::size_t c) const { return emission_prior.empty() ? 1.0 : emission_prior.at(c); }
  /// Throws std::invalid_argument with a sentence naming the bad setting for `spec`.
  void validate(const IohmmSpec& spec) const;
};

/// The weak-limit counterpart of a beam sampler's prior: the same α0 and γ (and their
/// hyperpriors), emission priors and hyperparameter rounds, truncated at `truncation` states,
/// with `split_merge` split–merge proposals per sweep.
FiniteGibbsOptions weak_limit_options(const BeamSamplerOptions& beam, int truncation, int split_merge = 0, int initial_states = 0);

/// One chain of the finite sampler. Owns its data.
class FiniteGibbsChain : public PriorChain {
 public:
  /// Validates data and options, draws every state uniformly at random, then the rows from their
  /// conditionals given those states (stats().iteration = 0).
  FiniteGibbsChain(IohmmData data, FiniteGibbsOptions options, Rng& rng);

  /// sample_rows, then sample_states (weak-limit mode: sample_states, sample_hyper, sample_rows).
  void sweep(Rng& rng) override;
  /// The draw; in weak-limit mode compacted to the visited states plus the remainder.
  HdpParameters parameters() const override;
  /// All K states in the chain's labels (no remainder); beta holds the weak-limit β when set.
  HdpParameters full_parameters() const;
  std::optional<BeamState> snapshot() const override { return BeamState{full_parameters(), s_}; }
  IterationStats stats() const override { return stats_; }
  bool accepts_pseudo_counts() const override { return !options_.weak_limit; }
  /// Transition blocks [input] K × (K + 1) (column K ignored: the finite model has no remainder),
  /// emission blocks [channel][row] K × Y_c; either part, or one channel's emission set, may be
  /// empty (= zeros). Entries must be finite and ≥ 0. Throws std::invalid_argument otherwise.
  void set_pseudo_counts(PseudoCounts counts) override;
  const PseudoCounts& pseudo_counts() const { return pseudo_; }

  // Building blocks (tests, Geweke's successive-conditional simulator).

  /// Block 1: every row | the current states (and the pseudo-counts, or β and α0).
  void sample_rows(Rng& rng);
  /// Weak-limit mode: (tables, α0, γ, β) | the current states, the rows integrated out.
  void sample_hyper(Rng& rng);
  /// Weak-limit mode: one split–merge proposal on (states, β), the rows integrated out (they
  /// are stale until the next sample_rows). Returns whether it was accepted.
  bool split_merge(Rng& rng);
  /// Weak-limit mode: sets β (K entries, a probability vector), α0 and γ (> 0). Throws
  /// std::invalid_argument otherwise, or when the chain is not in weak-limit mode.
  void set_hyper(const Eigen::VectorXd& beta, double alpha0, double gamma);
  double alpha0() const { return alpha0_; }
  double gamma() const { return gamma_; }
  const Eigen::VectorXd& beta() const { return beta_; }
  /// Block 2: every episode's states | the current rows, by FFBS. Sets log_likelihood in stats()
  /// (sweep() then sets the log joint of the whole new point). Throws std::runtime_error if an episode has probability zero (the
  /// episodes before it already hold their new states).
  void sample_states(Rng& rng);
  /// Tempering (weak-limit mode): the target becomes prior × p(S | rows) × p(Y | S, rows)^power
  /// (inference/tempering.hpp); power in (0, 1], 1 = the posterior. Emission rows are drawn from
  /// Dir(H + power · counts), the forward pass uses their power-th powers; the transitions and
  /// hyperparameters are unchanged. Split–merge needs power 1. Throws std::invalid_argument.
  void set_likelihood_power(double power);
  double likelihood_power() const { return power_; }
  /// log p(Y | S, emission rows) along the current states (untempered): the tempering swaps' ratio.
  double emission_log_likelihood() const;
  /// The state sequences, [episode][position].
  const std::vector<std::vector<int>>& states() const { return s_; }
  /// Replaces the states and rows (params in the layout parameters() returns; checked).
  void set_state(const BeamState& state);
  /// Replaces the outputs (same spec, inputs and lengths), e.g. for a Geweke test.
  void set_outputs(const IohmmData& data);
  const IohmmData& data() const { return data_; }
  const FiniteGibbsOptions& options() const { return options_; }
  /// log p(S, Y) with every row integrated out, for the given state sequences.
  double log_joint(const std::vector<std::vector<int>>& states) const;

 private:
  void compile_layout();
  /// The Dirichlet parameter of column k of the start row / of every transition row.
  double start_prior(int k) const { return options_.weak_limit ? alpha0_ * beta_[k] : options_.start; }
  double transition_prior(int k) const { return options_.weak_limit ? alpha0_ * beta_[k] : options_.transitions; }
  /// Sets num_states (weak limit: the visited states), α0, γ and the log joint of the current point.
  void update_stats();
  /// visited()[k]: some state sequence is in state k.
  std::vector<char> visited() const;
  /// log p(β | γ) up to a constant, for the split–merge ratio.
  double log_beta_prior(const Eigen::VectorXd& beta) const;
  /// Copies the rows into trans_t_ and emis_t_ for the passes over the data.
  void transpose_rows();
  /// Scaled forward pass of episode e into f_ (P × K, each position normalised); returns the sum
  /// of the log normalisers. Throws std::runtime_error when a normaliser is 0.
  double forward(std::size_t e);

  IohmmData data_;
  FiniteGibbsOptions options_;
  int K_ = 0;
  std::vector<std::vector<int>> s_;  ///< [episode][position]
  Eigen::VectorXd start_;            ///< K
  std::vector<RowMatrix> trans_;     ///< [input] K × K
  std::vector<std::vector<RowMatrix>> emis_;  ///< [channel][row] K × Y_c
  PseudoCounts pseudo_;
  Eigen::VectorXd beta_;  ///< weak-limit mode: K top-level weights
  double alpha0_ = 0, gamma_ = 1;
  double power_ = 1;  ///< the emission likelihood's power (tempering)
  IterationStats stats_;

  // Flat layout: for every episode and position q, the (channel, row, symbol) emissions.
  struct Emission {
    int channel, row, symbol;
  };
  std::vector<std::vector<int>> emit_off_;  ///< [episode] P + 1 offsets into emit_
  std::vector<Emission> emit_;
  std::vector<double> f_, w_;  ///< work buffers
  // Transposed copies for contiguous access in forward filtering and backward sampling:
  // trans_t_[x](k, j) = T[x](j, k); emis_t_[c][r](y, k) = E_c[r](k, y).
  std::vector<RowMatrix> trans_t_;
  std::vector<std::vector<RowMatrix>> emis_t_;
};

/// The kernel (registry name `gibbs_finite`).
class FiniteGibbsKernel : public PriorKernel {
 public:
  /// Throws std::invalid_argument if states < 1 or a concentration is not finite and > 0 (the
  /// per-channel emission priors are checked against the data's spec in start()).
  explicit FiniteGibbsKernel(FiniteGibbsOptions options);
  std::unique_ptr<PriorChain> start(const IohmmData& data, Rng& rng) const override;
  /// Continues from a snapshot of a chain of this kernel (K states); another snapshot starts afresh.
  std::unique_ptr<PriorChain> resume(const IohmmData& data, const BeamState& from, Rng& rng) const override;
  const FiniteGibbsOptions& options() const { return options_; }

 private:
  FiniteGibbsOptions options_;
};

}  // namespace ppi
