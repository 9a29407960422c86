#include "inference/planning/pbvi_plan.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace ppi {

void PbviPlan::add_layer(std::vector<int> actions, std::vector<std::vector<int>> next) {
  if (!actions_.empty() && next.size() != actions.size())
    throw std::invalid_argument(fmt::format("PBVI plan: layer {} has {} vectors but {} successor lists", actions_.size(),
                                            actions.size(), next.size()));
  if (actions_.empty() && !next.empty()) throw std::invalid_argument("PBVI plan: the first layer has no successors");
  const int below = actions_.empty() ? 0 : static_cast<int>(actions_.back().size());
  for (const std::vector<int>& row : next)
    for (int k : row)
      if (k < 0 || k >= below)
        throw std::invalid_argument(fmt::format("PBVI plan: successor {} of layer {} is not a vector of the layer before ({})", k,
                                                actions_.size(), below));
  actions_.push_back(std::move(actions));
  next_.push_back(std::move(next));
}

PbviPlanController::PbviPlanController(const Pomdp& model, AlphaVectors policy, PbviPlan plan)
    : model_(model), policy_(std::move(policy)), plan_(std::move(plan)), belief_(model.start) {
  if (policy_.empty()) throw std::invalid_argument("PbviPlanController needs a non-empty alpha-vector set");
  if (plan_.empty() || plan_.size(plan_.layers() - 1) != policy_.size())
    throw std::invalid_argument("PbviPlanController: the plan's last layer is not the policy's vectors");
  for (int k = 0; k < policy_.size(); ++k)
    if (plan_.action(plan_.layers() - 1, k) != policy_.action(k))
      throw std::invalid_argument("PbviPlanController: the plan's last layer is not the policy's vectors");
  if (policy_.num_states() != model.num_states())
    throw std::invalid_argument(fmt::format("PbviPlanController: policy has {} states, model {}", policy_.num_states(),
                                            model.num_states()));
}

void PbviPlanController::reset(Rng&) {
  belief_ = model_.start;
  layer_ = node_ = -1;
}

int PbviPlanController::act(Rng&) {
  if (layer_ < 0) {
    layer_ = plan_.layers() - 1;
    node_ = policy_.best_index(belief_);
    ++plans_started_;
  }
  return plan_.action(layer_, node_);
}

void PbviPlanController::observe(int action, int observation, Rng&) {
  if (!advance_belief(model_, belief_, action, observation)) ++recoveries_;
  // The plan goes on when this step was its own; after its last step, or once the actions taken
  // left it, the next act() chooses again.
  if (layer_ > 0 && action == plan_.action(layer_, node_)) {
    node_ = plan_.next(layer_, node_, observation);
    --layer_;
  } else {
    layer_ = node_ = -1;
  }
}

}  // namespace ppi
