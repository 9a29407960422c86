#include "engine/model_tracker.hpp"

#include <stdexcept>

#include "engine/greedy.hpp"

namespace ppi {
namespace {

/// q(n') ← Σ_n q(n) w(n) η(n'|n, a, o), with w = ψ(a|·) when it leaves mass, else 1.
/// Returns Σ_n q(n) ψ(a|n).
double advance_nodes(const Fsc& fsc, Eigen::VectorXd& q, int action, int observation) {
  Eigen::VectorXd conditioned = q.cwiseProduct(fsc.psi().col(action));
  const double p = conditioned.sum();
  if (p > 0) conditioned /= p;
  else conditioned = q;
  q = (conditioned.transpose() * fsc.eta(action, observation)).transpose();
  const double z = q.sum();
  if (z > 0) q /= z;
  return p;
}

}  // namespace

ModelTracker::ModelTracker(std::shared_ptr<const IpomdpSample> model, std::shared_ptr<const SolvedModel> plan)
    : model_(std::move(model)), plan_(std::move(plan)) {
  if (!model_ || !plan_) throw std::invalid_argument("ModelTracker: a model and its plan are needed");
  if (!plan_->values && !plan_->controller) throw std::invalid_argument("ModelTracker: the plan has neither values nor a controller");
  reset();
}

void ModelTracker::reset() {
  belief_ = model_->pomdp.start;
  if (plan_->controller) nodes_ = plan_->controller->start();
}

Eigen::VectorXd ModelTracker::scores() const {
  if (plan_->values) return plan_->q_values(model_->pomdp, belief_);
  return (nodes_.transpose() * plan_->controller->psi()).transpose();
}

int ModelTracker::best_action(Rng& rng) const { return greedy_action(scores(), rng); }

double ModelTracker::observe(int action, int observation, int reward_symbol) {
  const Pomdp& m = model_->pomdp;
  if (plan_->controller) advance_nodes(*plan_->controller, nodes_, action, observation);
  const Eigen::VectorXd before = belief_;
  const double p = filter_step(m, model_->reward_probs, belief_, action, observation, reward_symbol);
  if (p > 0) return p;
  ++recoveries_;
  Eigen::VectorXd fresh = Eigen::VectorXd(m.O[static_cast<std::size_t>(action)].col(observation));
  if (fresh.sum() > 0) {
    belief_ = fresh / fresh.sum();
  } else {
    belief_ = (before.transpose() * m.T[static_cast<std::size_t>(action)]).transpose();
    belief_ /= belief_.sum();
  }
  return 0;
}

PolicyTracker::PolicyTracker(std::shared_ptr<const Fsc> fsc) : fsc_(std::move(fsc)) {
  if (!fsc_) throw std::invalid_argument("PolicyTracker: no controller");
  reset();
}

void PolicyTracker::reset() { nodes_ = fsc_->start(); }

Eigen::VectorXd PolicyTracker::scores() const { return (nodes_.transpose() * fsc_->psi()).transpose(); }

int PolicyTracker::best_action(Rng& rng) const { return greedy_action(scores(), rng); }

double PolicyTracker::observe(int action, int observation) { return advance_nodes(*fsc_, nodes_, action, observation); }

}  // namespace ppi
