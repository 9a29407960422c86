#pragma once
// Finite-state controllers (FSCs): the policy representation of the iFSC prior (paper §3.1) and of
// Bounded Policy Iteration (Poupart & Boutilier 2003).
//
// Naming: ψ(a|n) is the action distribution of node n (the paper's π(a|n));
// η(n'|n,a,o) is the node transition (the paper's β(n'|n,o)). User-facing output (the JSON form)
// uses the paper's names "pi" and "beta".
//
// Time order within one step: a_t ~ ψ(·|n_t), the world answers o_t,
// then n_{t+1} ~ η(·|n_t, a_t, o_t).
#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "runtime/history.hpp"
#include "runtime/policy.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// A stochastic finite-state controller with N nodes over A actions and Z observations.
///
/// η is stored per (action, observation) as an N×N row-stochastic matrix, so both forms fit:
/// the iFSC form η(n'|n,o) (the same matrix for every action; build it with
/// `from_action_independent`) and BPI's η(n'|n,a,o). `action_averaged` collapses the second to
/// the first by averaging over the node's actions: η̃(n'|n,o) = Σ_a ψ(a|n) η(n'|n,a,o).
///
/// Invariants (checked by validate()): every ψ row, every η row and the start distribution are
/// probability vectors (finite, non-negative, sum 1), including η rows of actions a node never
/// takes.
class Fsc {
 public:
  Fsc() = default;
  /// N nodes, every distribution uniform. Throws std::invalid_argument unless N, A, Z ≥ 1.
  Fsc(int nodes, int actions, int observations);

  /// The iFSC form: psi is N×A, eta_by_observation[o] is N×N with (n, n') = η(n'|n,o), start has N
  /// entries. The result is validated.
  static Fsc from_action_independent(Eigen::MatrixXd psi, const std::vector<Eigen::MatrixXd>& eta_by_observation,
                                     Eigen::VectorXd start);
  /// A deterministic controller: node n takes action[n] and moves to next[n][o] after o; starts in
  /// `start_node`. Handy for hand-written policies and tests.
  static Fsc deterministic(int actions, const std::vector<int>& action, const std::vector<std::vector<int>>& next,
                           int start_node = 0);

  int num_nodes() const { return static_cast<int>(psi_.rows()); }
  int num_actions() const { return static_cast<int>(psi_.cols()); }
  int num_observations() const { return num_observations_; }

  /// ψ: N×A, (n, a) = ψ(a|n).
  const Eigen::MatrixXd& psi() const { return psi_; }
  Eigen::MatrixXd& psi() { return psi_; }
  /// η for one (a, o): N×N, (n, n') = η(n'|n,a,o).
  const Eigen::MatrixXd& eta(int a, int o) const { return eta_[index(a, o)]; }
  Eigen::MatrixXd& eta(int a, int o) { return eta_[index(a, o)]; }
  double eta(int n, int a, int o, int next) const { return eta_[index(a, o)](n, next); }
  /// Start node distribution p0(n).
  const Eigen::VectorXd& start() const { return start_; }
  Eigen::VectorXd& start() { return start_; }

  /// Sets η(·|·,a,o) for every action a to `m` (N×N).
  void set_eta_all_actions(int o, const Eigen::MatrixXd& m);
  /// True when η(n'|n,a,o) does not depend on a within `tol` (the iFSC form).
  bool action_independent(double tol = 0.0) const;
  /// Averaging over the node's actions, per o: η̃(n'|n,o) = Σ_a ψ(a|n) η(n'|n,a,o). Rows stay stochastic.
  std::vector<Eigen::MatrixXd> action_averaged_eta() const;
  /// This controller with η replaced by action_averaged_eta() (the form the iFSC sampler takes).
  Fsc action_averaged() const;
  /// Appends a node (its ψ row, and per (a, o) its η row; existing nodes get η = 0 towards it) with
  /// p0 = 0. `eta_rows` has A·Z rows of length N+1, row a·Z + o = η(·|new, a, o). Returns its index.
  int add_node(const Eigen::VectorXd& psi_row, const Eigen::MatrixXd& eta_rows);

  /// Throws std::invalid_argument naming the first broken invariant (node, action, observation and
  /// the offending value), with the paper's names π and β.
  void validate(double tol = 1e-9) const;
  /// Throws std::invalid_argument unless A and Z match `actions` and `observations`.
  void check_shape(int actions, int observations) const;

  /// JSON form: {"format":"ppi-fsc","version":1,"nodes":N,"actions":A,"observations":Z,
  /// "start":[N], "pi":[N][A], and either "beta":[N][Z][N] (action-independent: β(n'|n,o)) or
  /// "beta_by_action":[N][A][Z][N] (β(n'|n,a,o))}. to_json picks "beta" when the controller is
  /// exactly action-independent.
  nlohmann::json to_json() const;
  /// Reads the JSON form; throws std::invalid_argument naming the bad key and index, then validates.
  static Fsc from_json(const nlohmann::json& j);
  /// Text helpers: parse errors are ppi::InputError at `name`:line:col; shape/probability errors
  /// are ppi::UsageError prefixed with `name`.
  std::string to_json_text(int indent = 1) const;
  static Fsc read_json(std::string_view text, const std::string& name);
  static Fsc read_json_file(const std::string& path);

  bool operator==(const Fsc& other) const;

 private:
  int index(int a, int o) const { return a * num_observations_ + o; }

  int num_observations_ = 0;
  Eigen::MatrixXd psi_;
  std::vector<Eigen::MatrixXd> eta_;  ///< A·Z matrices, index a·Z + o
  Eigen::VectorXd start_;
};

/// The node belief P(n_t | a_{1:t-1}, o_{1:t-1}) tracked along a history by the scaled forward pass
/// of the action likelihood. Holds a reference: the Fsc must outlive the filter.
class FscNodeFilter {
 public:
  explicit FscNodeFilter(const Fsc& fsc);
  /// Back to p0.
  void reset();
  /// log P(a_t = a | past): log Σ_n b(n) ψ(a|n), then conditions b on a. Returns −∞ (and keeps
  /// returning it from step()) when the action is impossible.
  double condition_on_action(int a);
  /// b(n') ← Σ_n b(n) η(n'|n,a,o) (call after condition_on_action(a)).
  void advance(int a, int o);
  /// condition_on_action(a) then advance(a, o); returns log P(a | past).
  double step(int a, int o);
  /// P(a_t = · | past) = Σ_n b(n) ψ(·|n).
  Eigen::VectorXd action_distribution() const;
  const Eigen::VectorXd& belief() const { return b_; }
  bool impossible() const { return impossible_; }

 private:
  const Fsc& fsc_;
  Eigen::VectorXd b_;
  bool impossible_ = false;
};

/// log p(a_{1:L} | o_{1:L}, FSC) by the scaled forward pass over nodes; −∞ when some
/// action has probability zero. Throws std::invalid_argument on length mismatch or bad indices.
double action_log_likelihood(const Fsc& fsc, const std::vector<int>& actions, const std::vector<int>& observations);
double action_log_likelihood(const Fsc& fsc, const History& history);
/// Sum over the histories (filter with Dataset::only(Source::expert) for D_e^a).
double action_log_likelihood(const Fsc& fsc, const Dataset& data);

/// Runs an Fsc in a simulator: n_1 ~ p0, a ~ ψ(·|n), n' ~ η(·|n,a,o). Keeps its own copy.
class FscController : public Controller {
 public:
  explicit FscController(Fsc fsc);
  void reset(Rng& rng) override;
  int act(Rng& rng) override;
  void observe(int action, int observation, Rng& rng) override;
  int node() const { return node_; }
  const Fsc& fsc() const { return fsc_; }

 private:
  Fsc fsc_;
  int node_ = 0;
};

}  // namespace ppi
