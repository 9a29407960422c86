#pragma once
// plan(M): a model solved by the spec's chain of planners (`plan pbvi(...), bpi(...)`), in order.
// An alpha-vector planner (PBVI, QMDP) gives the value function the agent acts with (Q(b, a) by
// the exact one-step lookahead for PBVI, bᵀQ for QMDP); BPI improves a controller: the
// policy graph of the alpha vectors before it when there are some (the paper's "25 backups of
// PBVI ... one iteration of bounded policy iteration"), else the best blind node. The policy graph
// is capped at BPI's node budget and its edges are improved for the value at b0 before BPI starts
// (bpi_start_graph_options; policy_graph.hpp). Each planner's time, value and size are kept.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "inference/planning/alpha_vectors.hpp"
#include "inference/planning/planner.hpp"
#include "inference/planning/policy_graph.hpp"
#include "runtime/fsc.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

/// One planner of the chain, as it ran.
struct PlanStep {
  std::string planner;
  double seconds = 0;
  double value = 0;        ///< its value at b0 (PBVI: V_Γ(b0), the backups-step value; BPI: exact; QMDP: upper bound)
  std::string value_kind;  ///< "backups-step value", "exact", "upper bound"
  int size = 0;            ///< alpha vectors, nodes or actions
};

/// A model solved by a plan chain.
struct SolvedModel {
  /// The value function of the last alpha-vector planner (QMDP: the Q columns as vectors).
  std::optional<AlphaVectors> values;
  /// true: act by the exact one-step lookahead on `values` (PBVI); false: by argmax over the
  /// vectors, which is QMDP's rule.
  bool lookahead = true;
  /// The controller of the last BPI in the chain.
  std::optional<Fsc> controller;
  std::vector<PlanStep> steps;
  double seconds = 0;

  /// Q(b, ·) of the value function; std::logic_error without one.
  Eigen::VectorXd q_values(const Pomdp& pomdp, const Eigen::VectorXd& belief) const;
};

/// Runs the chain on `pomdp`, each planner seeded with `seed` (the caller derives it from its own
/// stream, so results do not depend on scheduling). Throws ppi::UsageError for an empty chain.
SolvedModel solve_plan_chain(const Pomdp& pomdp, const PlanChain& chain, std::uint64_t seed);

/// The planners of `chain` whose result an agent acts with: the chain without the steps that only
/// improve a controller (BPI) when a planner that gives values (PBVI, QMDP) is in it, since acting
/// then uses those values and the controller would change nothing; else the whole chain.
PlanChain acting_planners(const PlanChain& chain);

}  // namespace ppi
