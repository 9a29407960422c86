#pragma once
// The learning agent between two posterior updates (paper §3.3): a set of weighted samples,
// either world models (each with its plan and its belief, ModelTracker) or controllers (each with
// its node distribution, PolicyTracker, when approach #3 acts with policies). After every real
// step each model's weight is multiplied by the probability it gave to what happened (observation
// and reward) and its belief moves on; weights carry over across episodes until the next update;
// beliefs restart at every episode. Actions follow an ActionRule (engine/action_rule.hpp).
//
// All weights zero. When every model gives the step probability zero, the agent keeps the weights
// it had before the step (they remain the best information it has) and every model's belief
// restarts from what the observation alone says (ModelTracker::observe); the event is counted in
// fallbacks(). Weights never become NaN.
//
// Policy samples are not reweighted: their node distributions move on with every step, and the
// equal weights of the recorded draws are kept (the actions the agent took carry no evidence
// about which controller the expert runs).
#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "engine/action_rule.hpp"
#include "engine/model_tracker.hpp"
#include "inference/iohmm_data.hpp"
#include "runtime/rng.hpp"

namespace ppi {

class SampleAgent {
 public:
  /// Before the first update: uniformly random actions.
  static SampleAgent random(int actions);
  /// World-model samples with their prior log-weights (uniform: all 0; or App. 1/2's weights).
  static SampleAgent of_models(std::vector<ModelTracker> models, std::vector<double> log_weights, RewardSymbolTable rewards);
  /// Controller samples (equal weights unless given).
  static SampleAgent of_policies(std::vector<PolicyTracker> policies, std::vector<double> log_weights);

  int num_actions() const { return actions_; }
  /// Back to the start of an episode (beliefs to b0, start nodes); weights are kept.
  void begin_episode();
  /// The action under `rule` (uniformly random before the first update, whatever the rule).
  int act(const ActionRule& rule, Rng& rng) const;
  /// The world answered (observation, reward) to `action`.
  void observe(int action, int observation, double reward);
  /// Copies made from here on share a memo of the weighted mean scores (greedy_mean,
  /// epsilon_greedy) keyed by the steps since begin_episode. The scores are a function of that
  /// history alone as long as every episode starts from this agent's present state, which is how
  /// test episodes run (each from a fresh copy); a copy that begins a second episode has carried
  /// its weights over and leaves the memo. The actions are those computed without it, exactly.
  void share_episode_scores();

  /// Normalised weights.
  const std::vector<double>& weights() const { return weights_; }
  double effective_sample_size() const;
  int fallbacks() const { return fallbacks_; }
  int size() const { return static_cast<int>(weights_.size()); }
  bool is_random() const { return models_.empty() && policies_.empty(); }

  // What action rules read.
  /// Σ_i w_i score_i(·): the weighted mean of the samples' action scores (memoised, see
  /// share_episode_scores).
  Eigen::VectorXd mean_scores() const;
  /// The action sample `sample` prefers (ties broken from `rng`).
  int preferred(int sample, Rng& rng) const;
  /// The world-model samples (empty when the agent acts with controllers).
  const std::vector<ModelTracker>& models() const { return models_; }
  /// A sample a rule chose for this episode (-1: none yet); begin_episode forgets it.
  int& episode_sample() const { return episode_sample_; }

 private:
  SampleAgent() = default;
  void set_log_weights(std::vector<double> log_weights);

  int actions_ = 0;
  std::vector<ModelTracker> models_;
  std::vector<PolicyTracker> policies_;
  std::vector<double> log_weights_;
  std::vector<double> weights_;
  RewardSymbolTable rewards_;
  int fallbacks_ = 0;

  /// The mean scores met at each history node of the episodes of copies of one agent.
  struct ScoreMemo {
    std::vector<std::map<std::tuple<int, int, double>, int>> children{1};
    std::vector<Eigen::VectorXd> scores{1};  ///< empty until computed
  };
  std::shared_ptr<ScoreMemo> memo_;
  int memo_node_ = 0;
  bool memo_moved_ = false;  ///< observed a step since the memo's root state
  mutable int episode_sample_ = -1;  ///< a rule's choice for this episode (weighted_sample(per = episode))
};

}  // namespace ppi
