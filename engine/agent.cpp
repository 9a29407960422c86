#include "engine/agent.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/greedy.hpp"
#include "inference/distributions.hpp"

namespace ppi {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

}  // namespace

SampleAgent SampleAgent::random(int actions) {
  if (actions < 1) throw std::invalid_argument("SampleAgent::random: at least one action");
  SampleAgent a;
  a.actions_ = actions;
  return a;
}

SampleAgent SampleAgent::of_models(std::vector<ModelTracker> models, std::vector<double> log_weights, RewardSymbolTable rewards) {
  if (models.empty()) throw std::invalid_argument("SampleAgent::of_models: no models");
  SampleAgent a;
  a.actions_ = models.front().model().pomdp.num_actions();
  a.models_ = std::move(models);
  a.rewards_ = std::move(rewards);
  if (log_weights.empty()) log_weights.assign(a.models_.size(), 0.0);
  if (log_weights.size() != a.models_.size()) throw std::invalid_argument("SampleAgent::of_models: one log-weight per model");
  a.set_log_weights(std::move(log_weights));
  return a;
}

SampleAgent SampleAgent::of_policies(std::vector<PolicyTracker> policies, std::vector<double> log_weights) {
  if (policies.empty()) throw std::invalid_argument("SampleAgent::of_policies: no controllers");
  SampleAgent a;
  a.actions_ = policies.front().fsc().num_actions();
  a.policies_ = std::move(policies);
  if (log_weights.empty()) log_weights.assign(a.policies_.size(), 0.0);
  if (log_weights.size() != a.policies_.size()) throw std::invalid_argument("SampleAgent::of_policies: one log-weight per controller");
  a.set_log_weights(std::move(log_weights));
  return a;
}

void SampleAgent::set_log_weights(std::vector<double> log_weights) {
  double top = kNegInf;
  for (double l : log_weights) {
    if (std::isnan(l)) throw std::invalid_argument("SampleAgent: a log-weight is NaN");
    top = std::max(top, l);
  }
  if (!std::isfinite(top)) {  // nothing to tell them apart: equal weights
    std::fill(log_weights.begin(), log_weights.end(), 0.0);
    top = 0;
  }
  weights_ = dist::normalised_weights(log_weights);
  // Keep log-weights relative to the best, so they never drift towards overflow.
  for (double& l : log_weights) l -= top;
  log_weights_ = std::move(log_weights);
}

void SampleAgent::share_episode_scores() {
  memo_ = std::make_shared<ScoreMemo>();
  memo_node_ = 0;
  memo_moved_ = false;
}

void SampleAgent::begin_episode() {
  if (memo_moved_) memo_.reset();
  memo_node_ = 0;
  episode_sample_ = -1;
  for (ModelTracker& m : models_) m.reset();
  for (PolicyTracker& p : policies_) p.reset();
}

int SampleAgent::preferred(int i, Rng& rng) const {
  return models_.empty() ? policies_[static_cast<std::size_t>(i)].best_action(rng) : models_[static_cast<std::size_t>(i)].best_action(rng);
}

Eigen::VectorXd SampleAgent::mean_scores() const {
  const auto node = static_cast<std::size_t>(memo_node_);
  if (memo_ && memo_->scores[node].size() > 0) return memo_->scores[node];
  Eigen::VectorXd total = Eigen::VectorXd::Zero(actions_);
  for (std::size_t i = 0; i < weights_.size(); ++i) {
    if (weights_[i] == 0) continue;
    total += weights_[i] * (models_.empty() ? policies_[i].scores() : models_[i].scores());
  }
  if (memo_) memo_->scores[node] = total;
  return total;
}

int SampleAgent::act(const ActionRule& rule, Rng& rng) const {
  if (is_random()) return uniform_index(rng, actions_);
  return rule.act(*this, rng);
}

void SampleAgent::observe(int action, int observation, double reward) {
  if (action < 0 || action >= actions_) throw std::invalid_argument("SampleAgent::observe: action out of range");
  if (memo_) {
    const auto [it, added] = memo_->children[static_cast<std::size_t>(memo_node_)].try_emplace(
        std::tuple<int, int, double>(action, observation, reward), static_cast<int>(memo_->scores.size()));
    memo_node_ = it->second;
    if (added) {
      memo_->children.emplace_back();
      memo_->scores.emplace_back();
    }
    memo_moved_ = true;
  }
  if (!policies_.empty()) {
    for (PolicyTracker& p : policies_) p.observe(action, observation);
    return;
  }
  if (models_.empty()) return;
  // A reward outside the models' symbol table has probability 0 under every model (as in
  // history_log_likelihood); the beliefs still move on with the observation.
  const int symbol = rewards_.find(reward);
  std::vector<double> next = log_weights_;
  bool any = false;
  for (std::size_t i = 0; i < models_.size(); ++i) {
    const double p = models_[i].observe(action, observation, symbol) * (symbol < 0 ? 0.0 : 1.0);
    next[i] += p > 0 ? std::log(p) : kNegInf;
    any = any || (p > 0 && std::isfinite(log_weights_[i]));
  }
  if (!any) {
    ++fallbacks_;  // every model ruled out what happened: keep the weights from before the step
    return;
  }
  set_log_weights(std::move(next));
}

double SampleAgent::effective_sample_size() const { return dist::effective_sample_size(weights_); }

}  // namespace ppi
