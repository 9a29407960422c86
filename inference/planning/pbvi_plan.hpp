#pragma once
// The conditional plans behind PBVI's alpha vectors, and a controller that carries them out.
//
// Every vector PBVI backs up is the value of a plan: take action a, then, after observation o,
// follow the plan of vector k_o of the previous backup. Acting greedily on the final vectors
// re-chooses a vector at every step, at beliefs the belief set may not cover, and can loop (on
// RockSample: checking the same rock for ever, docs/results/experts.md). Carrying out the chosen
// plan instead earns exactly its vector's value at the start belief, in expectation, in the model
// it was solved for; when the plan runs out (after as many steps as there were backups) the
// controller chooses again, greedily, at the belief it has reached.
#include <Eigen/Core>
#include <vector>

#include "inference/planning/alpha_vectors.hpp"
#include "runtime/policy.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

/// PBVI's choices, backup by backup: layer 0 is Γ_0 (actions only), layer t > 0 gives for each
/// of its vectors the action and, per observation, the vector of layer t − 1 it continues with.
/// The last layer is the final Γ.
class PbviPlan {
 public:
  /// Appends a layer: `actions[k]` and `next[k][o]` (empty for layer 0), indices into the layer
  /// before. Throws std::invalid_argument when the sizes disagree or an index is out of range.
  void add_layer(std::vector<int> actions, std::vector<std::vector<int>> next);
  bool empty() const { return actions_.empty(); }
  int layers() const { return static_cast<int>(actions_.size()); }
  int size(int layer) const { return static_cast<int>(actions_[static_cast<std::size_t>(layer)].size()); }
  int action(int layer, int k) const { return actions_[static_cast<std::size_t>(layer)][static_cast<std::size_t>(k)]; }
  /// The vector of layer − 1 that vector k of `layer` (> 0) continues with after `observation`.
  int next(int layer, int k, int observation) const {
    return next_[static_cast<std::size_t>(layer)][static_cast<std::size_t>(k)][static_cast<std::size_t>(observation)];
  }

 private:
  std::vector<std::vector<int>> actions_;
  std::vector<std::vector<std::vector<int>>> next_;
};

/// Carries out the plan of the best final vector at the current belief, step by step, and
/// chooses a plan again when one runs out. Tracks the belief of `model` exactly, with the
/// recoveries of AlphaVectorController for zero-probability observations. The model is held by
/// reference and must outlive the controller.
class PbviPlanController : public Controller {
 public:
  /// `policy` is the final Γ (the plan's last layer, the same vectors in the same order).
  PbviPlanController(const Pomdp& model, AlphaVectors policy, PbviPlan plan);
  PbviPlanController(Pomdp&&, AlphaVectors, PbviPlan) = delete;

  void reset(Rng& rng) override;
  int act(Rng& rng) override;
  void observe(int action, int observation, Rng& rng) override;

  const Eigen::VectorXd& belief() const { return belief_; }
  /// Plans chosen since construction (the first one of every episode included).
  int plans_started() const { return plans_started_; }

 private:
  const Pomdp& model_;
  AlphaVectors policy_;
  PbviPlan plan_;
  Eigen::VectorXd belief_;
  int layer_ = -1, node_ = -1;  ///< where in the plan; layer −1: choose a plan at the next act()
  int recoveries_ = 0;
  int plans_started_ = 0;
};

}  // namespace ppi
