#pragma once
// Alpha-vector value functions (piecewise-linear and convex in the belief), the greedy policy
// they define, the exact one-step lookahead Q(b,a), their JSON form,
// and a Controller that acts with them while tracking the belief exactly.
#include <Eigen/Core>
#include <iosfwd>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "runtime/policy.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

/// A set Γ of alpha vectors over S states, each tagged with the action that starts its plan.
/// V(b) = max_k α_k·b. Guarantees: when every vector is the value of some conditional plan (as
/// PBVI's are), V(b) is a lower bound on the optimal value at every belief b.
/// Ties in every argmax below are broken towards the lowest index.
class AlphaVectors {
 public:
  AlphaVectors() = default;
  /// `vectors` is S×K (column k is α_k), `actions[k]` the action of α_k. Throws
  /// std::invalid_argument when the sizes disagree, an action is negative or an entry is not finite.
  AlphaVectors(Eigen::MatrixXd vectors, std::vector<int> actions);
  /// Γ_0 = {R̄(·,a) : a ∈ A}: the exact one-step value function.
  static AlphaVectors immediate_reward(const Pomdp& pomdp);
  /// Γ_0 = {V of "always take a" : a ∈ A}, each solved by value iteration and then lowered by its
  /// remaining error bound, so every entry is at most the blind policy's exact value: a lower
  /// bound on V* at every belief, and so is every backup of it. Needs discount < 1
  /// (std::invalid_argument otherwise).
  static AlphaVectors blind_policy(const Pomdp& pomdp);

  int num_states() const { return static_cast<int>(vectors_.rows()); }
  int size() const { return static_cast<int>(vectors_.cols()); }
  bool empty() const { return vectors_.cols() == 0; }
  const Eigen::MatrixXd& vectors() const { return vectors_; }
  const std::vector<int>& actions() const { return actions_; }
  Eigen::MatrixXd::ConstColXpr vector(int k) const { return vectors_.col(k); }
  int action(int k) const { return actions_[static_cast<std::size_t>(k)]; }

  /// V(b) = max_k α_k·b. Needs a non-empty set.
  double value(const Eigen::VectorXd& b) const;
  /// argmax_k α_k·b.
  int best_index(const Eigen::VectorXd& b) const;
  /// The action of the best vector at b (the classic alpha-vector greedy policy).
  int best_action(const Eigen::VectorXd& b) const { return action(best_index(b)); }

  /// Q(b,a) = R̄(b,a) + γ Σ_o P(o|b,a) max_k α_k·b_{a,o}, an exact one-step lookahead on
  /// this Γ, valid for any belief (not only those PBVI backed up). Observations with P(o|b,a) = 0
  /// contribute nothing. `pomdp` must have this set's number of states.
  double q_value(const Pomdp& pomdp, const Eigen::VectorXd& b, int action) const;
  /// Q(b,a) for every action (size A).
  Eigen::VectorXd q_values(const Pomdp& pomdp, const Eigen::VectorXd& b) const;

  /// {"format":"ppi-alpha-vectors","version":1,"num_states":S,"actions":[..K],"vectors":[[..S]..K]}
  /// plus "action_names" when given (informational; the reader ignores them).
  /// Doubles are written in shortest round-trip form, so read(write(Γ)) == Γ exactly.
  nlohmann::json to_json(const std::vector<std::string>& action_names = {}) const;
  /// Throws ppi::UsageError naming `name` and the problem when the document is not a valid policy.
  static AlphaVectors from_json(const nlohmann::json& doc, const std::string& name = "<json>");
  void write_json(std::ostream& out, const std::vector<std::string>& action_names = {}) const;
  /// Parses a stream written by write_json; malformed JSON is a ppi::UsageError naming `name`.
  static AlphaVectors read_json(std::istream& in, const std::string& name);

  bool operator==(const AlphaVectors& other) const {
    return actions_ == other.actions_ && vectors_.rows() == other.vectors_.rows() &&
           vectors_.cols() == other.vectors_.cols() && vectors_ == other.vectors_;
  }

 private:
  /// Q(b,a) without the argument checks; `pred` and `scores` are work space.
  double lookahead(const Pomdp& pomdp, const Eigen::VectorXd& b, int a, Eigen::VectorXd& pred, Eigen::VectorXd& scores) const;

  Eigen::MatrixXd vectors_;     ///< S×K
  Eigen::MatrixXd transposed_;  ///< K×S, the same values: the lookahead's axpys run over contiguous columns
  std::vector<int> actions_;
};

/// A subset of Γ that keeps, at every belief b of `beliefs` (probability vectors of size S),
/// max_{α∈subset} α·b ≥ max_{α∈Γ} α·b − tolerance (tolerance ≥ 0, absolute). With tolerance 0
/// it drops the vectors that are nowhere strictly needed on `beliefs` (duplicates, vectors
/// dominated at every belief of the set); with tolerance > 0 also those whose loss is at most
/// that much at every belief. Greedy cover: the vectors within tolerance of the best at the most
/// beliefs are tried first, each kept when it covers a belief not yet covered. The kept vectors
/// stay in their order in Γ. Values outside `beliefs` may fall (at most by what the dropped
/// vectors gave there). Throws std::invalid_argument for a belief of the wrong size, a
/// negative or non-finite tolerance.
AlphaVectors prune_at_beliefs(const AlphaVectors& gamma, const std::vector<Eigen::VectorXd>& beliefs, double tolerance);
/// The same with the beliefs as the columns of an S×N matrix.
AlphaVectors prune_at_beliefs(const AlphaVectors& gamma, const Eigen::MatrixXd& beliefs, double tolerance);
/// The indices (increasing) of the vectors prune_at_beliefs keeps.
std::vector<int> kept_at_beliefs(const AlphaVectors& gamma, const Eigen::MatrixXd& beliefs, double tolerance);
/// The vectors `kept` (indices into Γ, increasing), in that order.
AlphaVectors subset(const AlphaVectors& gamma, const std::vector<int>& kept);

/// The exact belief update b' ∝ (b·T[a]) ∘ O[a](·, o), with AlphaVectorController's two
/// recoveries when o has probability zero under b (then returns false).
bool advance_belief(const Pomdp& model, Eigen::VectorXd& belief, int action, int observation);

/// Acts greedily with an AlphaVectors policy while tracking the belief of `model` exactly.
/// The model is held by reference and must outlive the controller (as with Simulator).
///
/// Zero-probability observations: when the world produces an observation that has probability
/// zero under the tracked belief (possible whenever `model` is only an approximation of the
/// world, e.g. a sampled iPOMDP), the Bayes update is undefined. The controller then recovers in
/// this order, and counts the event in recoveries():
///   1. b' ∝ O[a](·,o): the observation conditioned on a uniform prior over states (forget the
///      history but keep what the observation says), if P(o | s', a) > 0 for some s';
///   2. otherwise (the model says o can never follow a) b' = b·T[a], the predicted belief.
class AlphaVectorController : public Controller {
 public:
  enum class Rule {
    alpha_argmax,  ///< the action of argmax_k α_k·b (cheap; the textbook alpha-vector policy)
    lookahead,     ///< argmax_a Q(b,a) by the exact one-step lookahead (q_values)
  };

  AlphaVectorController(const Pomdp& model, AlphaVectors policy, Rule rule = Rule::alpha_argmax);
  /// Holds a reference to the model: a temporary would dangle.
  AlphaVectorController(Pomdp&&, AlphaVectors, Rule = Rule::alpha_argmax) = delete;

  void reset(Rng& rng) override;
  int act(Rng& rng) override;
  void observe(int action, int observation, Rng& rng) override;

  const Eigen::VectorXd& belief() const { return belief_; }
  const AlphaVectors& policy() const { return policy_; }
  /// How many zero-probability observations were recovered from since construction.
  int recoveries() const { return recoveries_; }

 private:
  const Pomdp& model_;
  AlphaVectors policy_;
  Rule rule_;
  Eigen::VectorXd belief_;
  int recoveries_ = 0;
};

}  // namespace ppi
