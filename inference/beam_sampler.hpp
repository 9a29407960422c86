#pragma once
// The input–output HDP-HMM beam sampler (Van Gael, Saatci, Teh & Ghahramani 2008), one generic
// implementation used both ways:
//   * the iPOMDP world model (inputs = actions; observation from the next state, reward symbol
//     from the current state), see ipomdp_posterior.hpp;
//   * the infinite FSC policy prior (inputs = observations; action from the current node, no
//     input dependence, optional pseudo-counts), see ifsc_posterior.hpp.
//
// Model: β ~ GEM(γ); every (state j, input x) has its own transition row T[x](j,·) ~ DP(α0, β)
// (its own restaurant: inputs are not merged); the start row P0 ~ DP(α0, β) is one more
// restaurant, or the start is fixed to state 0 (test flag). Emission rows are symmetric
// Dirichlet(H_c) per channel, state and (if the channel depends on it) input.
//
// One iteration, steps 1–8 (the Step comments of beam_sampler.cpp): (1) slice variables;
// (2) extension of the instantiated set until no remainder exceeds the smallest slice (K_max
// guard); (3) FFBS over the above-slice pairs only; (4) pruning of unvisited states; (5) counts;
// (6) tables per restaurant (6a, Chinese-restaurant-table draws), β ~ Dir(m_·1..m_·K, γ) (6b), α0
// (6c) and γ (6d) by auxiliary variables (Teh et al. 2006; Escobar & West 1995 with K components,
// not K+1); (7) emission rows; (8) transition rows given the new β. Every Beta/Dirichlet is drawn
// exactly in log space, however small its parameters.
//
// Deviation from that order, for exactness: γ's auxiliary-variable update uses p(K | γ, m), in
// which β is integrated out, so the block (γ, β) | m is drawn as γ | m, then β | m, γ. (Drawing β
// first and then γ | m leaves β distributed under the old γ.)
//
// Fixed-start flag: s_1 ≡ state 0 for every episode. State 0 is then the first stick of the GEM,
// a size-biased pick from β, which in the direct-assignment scheme is exactly one extra top-level
// table for dish 0 (it enters β's and γ's updates, not α0's). This keeps β_0 > 0.
//
// Guarantees: exact MCMC kernel for the model above (tested by exact enumeration and a Geweke
// test, tests/inference/beam_*_test.cpp). Not guaranteed: anything after the K_max guard fires
// (then transitions into uninstantiated states are forbidden for that sweep; it is counted).
// Kernels never print; the run loop talks through RunCallbacks.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "inference/iohmm_data.hpp"
#include "runtime/rng.hpp"

namespace ppi {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A concentration parameter (α0 or γ): fixed, or sampled under a Gamma(shape, rate) hyperprior.
struct Concentration {
  bool sampled = true;
  double value = 1.0;  ///< the fixed value; when sampled, the initial value (≤ 0: the prior mean)
  double shape = 1.0;  ///< Gamma hyperprior shape
  double rate = 1.0;   ///< Gamma hyperprior rate (mean = shape / rate)

  static Concentration fixed(double v) { return {false, v, 1.0, 1.0}; }
  static Concentration gamma_prior(double shape, double rate) { return {true, 0.0, shape, rate}; }
  double initial_value() const { return sampled && value <= 0 ? shape / rate : value; }
};

/// Deliberately wrong variants, for the Geweke test's negative controls only.
enum class InjectedBug {
  none,
  emission_prior_plus_one,   ///< emission rows redrawn from Dir(H + 1 + counts) (the "H_r + 1" bug)
  escobar_west_k_plus_one,   ///< γ update counts K + 1 components (Van Gael's off-by-one)
  merge_inputs_for_tables,   ///< tables drawn from counts summed over inputs (the iPOMDP reference bug)
};

struct BeamSamplerOptions {
  Concentration alpha0 = Concentration::gamma_prior(1.0, 1.0);  ///< α0 ~ Ga(1, 1) (the paper gives none)
  Concentration gamma = Concentration::gamma_prior(5.0, 1.0);   ///< γ ~ Ga(5, 1) (the paper gives none)
  /// Symmetric Dirichlet parameter H_c of each output channel; empty means 1.0 for every channel.
  std::vector<double> emission_prior;
  int initial_states = 5;      ///< K0 of the random initialisation
  int init_hyper_rounds = 5;   ///< tables/α0/γ/β rounds at initialisation
  int max_states = 500;        ///< K_max guard of the extension loop (step 2)
  int hyper_iterations = 20;   ///< R_h auxiliary-variable rounds for α0 and for γ
  bool fixed_start = false;    ///< s_1 ≡ 0 (tests of the simpler model only)
  bool compute_log_joint = true;
  InjectedBug inject = InjectedBug::none;

  /// H of channel c.
  double channel_prior(std::size_t c) const { return emission_prior.empty() ? 1.0 : emission_prior.at(c); }
  /// Throws std::invalid_argument on an impossible setting for `spec`.
  void validate(const IohmmSpec& spec) const;
};

/// The parameters of the instantiated part of an HDP-IOHMM: K states, index K = the remainder.
struct HdpParameters {
  int K = 0;
  Eigen::VectorXd beta;                           ///< K + 1 top-level weights, beta[K] = β_rem
  Eigen::VectorXd start;                          ///< K + 1, the start row P0 (start[K] = remainder)
  std::vector<RowMatrix> transitions;             ///< [input] K × (K + 1); column K = remainder
  std::vector<std::vector<RowMatrix>> emissions;  ///< [channel][row] K × num_symbols
  double alpha0 = 1.0;
  double gamma = 1.0;

  /// Throws std::logic_error naming the first broken invariant (sizes, finite, ≥ 0, sums to 1).
  void check(const IohmmSpec& spec, double tol = 1e-9) const;
};

/// The whole sampler state: parameters and the state sequence of every episode.
struct BeamState {
  HdpParameters params;
  std::vector<std::vector<int>> states;  ///< [episode][position], num_states(spec) entries each
};

/// Additive Dirichlet pseudo-counts aligned with the current state labels (approach #3, Eq. 9). They act
/// as part of the prior of the rows; they are not CRF customers (no tables). Either part may be
/// empty. Pruned states lose their rows and their columns merge into the remainder column; new
/// states get zeros.
struct PseudoCounts {
  std::vector<RowMatrix> transitions;             ///< [input] K × (K + 1), or empty
  std::vector<std::vector<RowMatrix>> emissions;  ///< [channel][row] K × num_symbols, or empty
  bool empty() const { return transitions.empty() && emissions.empty(); }
};

/// Diagnostics of one iteration.
struct IterationStats {
  int iteration = 0;            ///< 1-based sweep number (0 = just initialised)
  int num_states = 0;           ///< K after pruning
  int states_added = 0;         ///< by the extension step
  int states_pruned = 0;
  double alpha0 = 0.0;
  double gamma = 0.0;
  /// log p(S, Y | β, α0, H) with the transition and emission rows integrated out (Van Gael's
  /// joint log-likelihood); NaN when options.compute_log_joint is false.
  double log_joint = 0.0;
  double log_likelihood = 0.0;      ///< log p(Y | S, Θ) along the sampled path, fresh Θ
  double slice_log_evidence = 0.0;  ///< Σ log normalisers of the sliced forward pass
  std::int64_t trellis_pairs = 0;   ///< above-slice (j, k) pairs with f(j) > 0 visited by FFBS
  int total_tables = 0;             ///< m_·· (the fixed-start virtual table included)
  bool hit_max_states = false;      ///< the K_max guard fired
  int skipped_episodes = 0;         ///< forward pass normalised to 0 (bug or underflow)
  int split_merge_accepted = 0;     ///< weak limit: split–merge proposals accepted this sweep
  int swaps_accepted = 0;           ///< tempering: replica swaps accepted so far
};

/// One posterior draw of the parameters, with its diagnostics and an importance log-weight that
/// later stages (App. 1/2) may set; 0 = uniform.
struct HdpSample {
  HdpParameters params;
  int iteration = 0;
  double log_joint = 0.0;
  double log_likelihood = 0.0;
  double log_weight = 0.0;
};

/// The beam sampler. Owns its data. Call initialise() then iterate() repeatedly.
class BeamSampler {
 public:
  BeamSampler(IohmmData data, BeamSamplerOptions options);

  /// Random states over K0, β uniform, hyper/β rounds, then rows drawn from their conditionals.
  void initialise(Rng& rng);
  /// One full iteration, steps 1–8 (file comment); returns its stats.
  const IterationStats& iterate(Rng& rng);

  const IohmmData& data() const { return data_; }
  const BeamSamplerOptions& options() const { return options_; }
  /// The current parameters (a compact copy: K × (K+1) transition blocks).
  HdpParameters params() const;
  int num_states() const { return params_.K; }
  double alpha0() const { return params_.alpha0; }
  double gamma() const { return params_.gamma; }
  /// The state sequences, [episode][position].
  std::vector<std::vector<int>> states() const;
  /// The state of one position of one episode.
  int state(int episode, int position) const { return s_[static_cast<std::size_t>(offset_[static_cast<std::size_t>(episode)] + position)]; }
  BeamState state() const { return {params(), states()}; }
  const IterationStats& last_stats() const { return stats_; }
  HdpSample sample() const;

  /// Replaces the whole state (e.g. with a forward sample). Validated against the data.
  void set_state(const BeamState& state);
  /// Replaces the outputs (same inputs and lengths), e.g. for the Geweke successive-conditional chain.
  void set_outputs(const IohmmData& data);
  /// Sets pseudo-counts aligned with the current labels (shapes checked); clear with {}.
  void set_pseudo_counts(PseudoCounts counts);
  const PseudoCounts& pseudo_counts() const { return pseudo_; }

 private:
  void compile_layout();
  void reset_lazy_flags();
  void slice(Rng& rng);
  void extend(Rng& rng);
  void add_state_lazy(Rng& rng);
  void ready_row(int x, int j, Rng& rng);
  void ready_emissions(int k, Rng& rng);
  void ffbs(Rng& rng);
  void prune();
  void count();
  void sample_tables(Rng& rng);
  void sample_alpha0(Rng& rng);
  void sample_gamma(Rng& rng);
  void sample_beta(Rng& rng);
  void sample_emissions(Rng& rng);
  void sample_transitions(Rng& rng);
  void compute_stats();

  IohmmData data_;
  BeamSamplerOptions options_;
  /// Working parameters: matrices are padded to a capacity (rows ≥ K, transition columns ≥ K+1)
  /// so that instantiating a state never reallocates; only the leading K (K+1) block is live.
  HdpParameters params_;
  PseudoCounts pseudo_;
  IterationStats stats_;
  int iteration_ = 0;

  // Flat layout of the data: positions p = 0..P-1, episode e owns [offset_[e], offset_[e+1]).
  std::vector<int> offset_;
  std::vector<int> input_;     ///< input_[p] drives p → p+1; −1 at the last position of an episode
  std::vector<int> emit_row_;  ///< [p·C + c]: emission row of channel c at position p, or −1
  std::vector<int> emit_sym_;  ///< [p·C + c]: emitted symbol
  std::vector<int> s_;         ///< current state of every position

  // Lazy instantiation of the states created by the extension step (exact, see the .cpp).
  std::vector<int> row_pending_;       ///< [x·cap + j]: K at creation if the row's head is not drawn, else −1
  std::vector<double> head_mass_;      ///< [x·cap + j]: mass of that undrawn head
  std::vector<char> emis_pending_;     ///< [k]: emission rows not drawn yet
  std::vector<char> active_;           ///< [x·cap + j]: remainder still above u_min during extension
  std::vector<int> order_off_;         ///< [x·K + j]: offset of the row's sorted column list, or −1
  std::vector<int> order_len_;
  std::vector<int> order_pool_;

  // Work buffers.
  std::vector<double> u_;
  double u_min_ = 0.0;
  std::vector<int> sup_off_;     ///< forward support of position p: [sup_off_[p], sup_off_[p+1])
  std::vector<int> sup_k_;
  std::vector<double> sup_f_;
  std::vector<double> acc_;
  std::vector<int> mark_;
  std::vector<int> touched_;
  int stamp_ = 0;
  std::vector<int> n_;                     ///< transition counts [input][j][k]
  std::vector<int> n0_;                    ///< start counts [k]
  std::vector<std::vector<int>> ce_;       ///< emission counts [channel][(row·K + k)·Y + y]
  std::vector<int> tables_;                ///< m_·k per dish
  std::vector<int> restaurant_sizes_;      ///< n_r of the DP(α0) restaurants with n_r > 0
  int alpha_tables_ = 0;                   ///< tables in the DP(α0) restaurants
};

/// Iteration schedule of a run: after burn_in sweeps, one sample every thin sweeps.
struct RunSchedule {
  int burn_in = 500;
  int samples = 50;
  int thin = 10;
  int total_sweeps() const { return burn_in + samples * thin; }
};

/// Hooks of the run loop: `interrupted` is polled before every sweep (true stops the run);
/// `on_iteration` sees every sweep's stats. Either may be empty.
struct RunCallbacks {
  std::function<bool()> interrupted;
  std::function<void(const IterationStats&)> on_iteration;
};

struct RunResult {
  std::vector<HdpSample> samples;
  std::vector<IterationStats> stats;  ///< one per sweep
  bool interrupted = false;
  int max_state_hits = 0;    ///< sweeps in which the K_max guard fired
  int skipped_episodes = 0;  ///< total over sweeps
};

/// Initialises `sampler` (fresh random start, no warm start) and runs the schedule.
RunResult run_beam_sampler(BeamSampler& sampler, const RunSchedule& schedule, Rng& rng,
                           const RunCallbacks& callbacks = {});

// Building blocks, exposed for tests and for other samplers.

/// α0 | m, n by the auxiliary variables of Teh et al. (2006, appendix A), `rounds` rounds from
/// `alpha0`: per restaurant w_r ~ Beta(α0 + 1, n_r), s_r ~ Bernoulli(n_r / (n_r + α0)), then
/// α0 ~ Gamma(shape + m − Σ s_r, rate − Σ log w_r). Restaurants with n_r = 0 are skipped.
double resample_alpha0(Rng& rng, double alpha0, const std::vector<int>& restaurant_sizes, int tables, double shape,
                       double rate, int rounds);

/// γ | K, m by Escobar & West (1995), `rounds` rounds from `gamma`: η ~ Beta(γ + 1, m), then γ from
/// the two-component Gamma mixture with odds (shape + K − 1) / (m (rate − log η)). m = 0 gives a
/// prior draw. K is the number of instantiated components.
double resample_gamma(Rng& rng, double gamma, int components, int tables, double shape, double rate, int rounds);

/// The stick split as the sampler's extension step does it: draws state K's rows from the
/// prior with the current β (transitions Dir(α0 β), emissions Dir(H)), breaks ν ~ Beta(1, γ) off
/// β_rem, and splits every row's remainder (P0 too unless options.fixed_start) with independent
/// ξ ~ Beta(α0 β_K, α0 β_rem). `params` must be compact (K × (K+1) blocks); K grows by one.
void instantiate_state(HdpParameters& params, const IohmmSpec& spec, const BeamSamplerOptions& options, Rng& rng);

/// The states k of compact `params` with keep[k] (K entries), in order; the others' β, start
/// and transition-column mass merge into the remainder and their rows are dropped (the beam
/// sampler's pruning step, also how the weak-limit sampler reports its draws).
HdpParameters keep_states(HdpParameters params, const std::vector<char>& keep);

/// Forward (ancestral) draw from the HDP-IOHMM prior given the inputs and lengths in `data`:
/// (α0, γ) from their priors, then β, rows and states lazily by stick-breaking, then the
/// outputs, which are written into `data`. Returns the state pruned to visited states, in the form
/// the sampler keeps (unvisited atoms merged into the remainders).
BeamState sample_prior(IohmmData& data, const BeamSamplerOptions& options, Rng& rng);

/// Redraws every output of `data` given the states and emission rows of `state`.
void sample_outputs(const BeamState& state, IohmmData& data, Rng& rng);

}  // namespace ppi
