#pragma once
// The agent's view of one sampled world model while acting: the model's belief over its states,
// and, when its plan is a controller, the node distribution of the controller; the preferred
// actions from either; and the exact filter step that gives the probability of what happened
// (the importance weight's factor: observation and reward).
#include <Eigen/Core>
#include <memory>

#include "inference/ipomdp_posterior.hpp"
#include "inference/planning/plan_chain.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// Tracks one (model, plan) pair along an episode. Holds shared pointers: cheap to copy.
class ModelTracker {
 public:
  ModelTracker(std::shared_ptr<const IpomdpSample> model, std::shared_ptr<const SolvedModel> plan);

  /// Back to the start of an episode: b = b0, the controller's start distribution.
  void reset();
  /// Preferred-action scores at the current belief: Q(b, ·) when the plan has a value function
  /// (an exact one-step lookahead for PBVI), otherwise the controller's action distribution
  /// Σ_n q(n) ψ(·|n).
  Eigen::VectorXd scores() const;
  /// An argmax of scores(), ties broken uniformly at random (greedy.hpp).
  int best_action(Rng& rng) const;
  /// What happened after `action`: returns P(o, r | b, a) under the model (r as a symbol of the
  /// model's table, < 0 to ignore the reward) and moves the belief and the node distribution on.
  /// When the probability is 0 the belief restarts from what the observation alone says
  /// (b ∝ Ω[a](·, o)), or, if the model cannot emit o at all, from the prediction b·T[a]; the
  /// event is counted in recoveries().
  double observe(int action, int observation, int reward_symbol);

  const IpomdpSample& model() const { return *model_; }
  const SolvedModel& plan() const { return *plan_; }
  const std::shared_ptr<const IpomdpSample>& model_ptr() const { return model_; }
  const Eigen::VectorXd& belief() const { return belief_; }
  int recoveries() const { return recoveries_; }

 private:
  std::shared_ptr<const IpomdpSample> model_;
  std::shared_ptr<const SolvedModel> plan_;
  Eigen::VectorXd belief_;
  Eigen::VectorXd nodes_;  ///< controller node distribution (empty without a controller)
  int recoveries_ = 0;
};

/// Tracks one sampled controller (approach #3 acting with policies): the node distribution
/// given the history, the preferred action, and the probability the controller gives an action.
class PolicyTracker {
 public:
  explicit PolicyTracker(std::shared_ptr<const Fsc> fsc);
  void reset();
  /// The action distribution Σ_n q(n) ψ(·|n).
  Eigen::VectorXd scores() const;
  /// An argmax of scores(), ties broken uniformly at random (greedy.hpp).
  int best_action(Rng& rng) const;
  /// After the world answered `observation` to `action`: returns Σ_n q(n) ψ(a|n) and moves q on
  /// (conditioned on the action, then η(·|n, a, o)). When the controller gives the action
  /// probability 0, q moves on unconditioned (the probability 0 goes to the caller's weights).
  double observe(int action, int observation);
  const Fsc& fsc() const { return *fsc_; }

 private:
  std::shared_ptr<const Fsc> fsc_;
  Eigen::VectorXd nodes_;
};

}  // namespace ppi
