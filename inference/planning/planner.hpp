#pragma once
// One entry point for "solve this model with the named planner": PBVI (alpha vectors), BPI
// (a finite-state controller) or QMDP. The CLI and the agents use it so every planner is
// reachable the same way and yields a runnable Controller plus a serialisable policy.
#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "inference/planning/bpi.hpp"
#include "inference/planning/pbvi.hpp"
#include "inference/planning/policy_graph.hpp"
#include "inference/planning/qmdp.hpp"
#include "runtime/policy.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

/// The controller plan()'s BPI starts from.
enum class BpiStart {
  pbvi,   ///< the policy graph of PBVI's vectors (solved with PlannerSettings::pbvi), as in the chain pbvi, bpi
  blind,  ///< one deterministic node taking the best blind action
};

/// Which planner to run and its parameters (only the chosen planner's fields are used).
struct PlannerSettings {
  std::string name = "pbvi";  ///< pbvi | bpi | qmdp
  PbviOptions pbvi;
  /// BPI starts from `bpi_start`, then runs bpi.iterations sweeps with node addition up to
  /// bpi.max_nodes.
  BpiStart bpi_start = BpiStart::pbvi;
  BpiOptions bpi = [] {
    BpiOptions o;
    o.iterations = 50;
    o.max_nodes = 20;
    return o;
  }();
  QmdpOptions qmdp;
};

/// The planners `PlannerSettings::name` accepts.
const std::vector<std::string>& planner_names();

/// A solved policy, whatever the planner.
struct PlannedPolicy {
  std::string planner;
  /// The planner's own value at b0: PBVI's V_Γ(b0), BPI's exact controller value, QMDP's upper bound.
  double value = 0;
  std::string value_kind;  ///< "25-step value" (pbvi_value_kind), "exact", "upper bound"
  int size = 0;            ///< alpha vectors, controller nodes, or Q columns
  std::string size_unit;   ///< "alpha_vectors", "nodes", "actions"
  int iterations = 0;      ///< backups, BPI sweeps, or value-iteration sweeps
  double seconds = 0;
  nlohmann::json policy;   ///< the policy document (alpha vectors, FSC or Q)
  nlohmann::json details;  ///< planner-specific figures (PBVI: beliefs, backups; BPI: value per sweep)
  std::shared_ptr<const AlphaVectors> alpha_vectors;  ///< PBVI: its vectors (null for the other planners)
  /// Makes a fresh controller that runs the policy in `pomdp` (the model it was solved for).
  std::function<std::unique_ptr<Controller>()> make_controller;
};

/// Rounds of successor improvement of the policy graph BPI starts from (policy_graph.hpp).
inline constexpr int kBpiStartImprovementRounds = 50;

/// The policy graph BPI starts from after alpha vectors: capped at bpi.max_nodes (≤ 0: the whole
/// graph) by creation order or by occupancy, whichever is worth more after
/// kBpiStartImprovementRounds rounds of successor improvement (PolicyGraphCap::best).
PolicyGraphOptions bpi_start_graph_options(const BpiOptions& bpi);

/// What V_Γ(b0) of a PBVI vector set is: with Γ_0 = R̄ (PbviInit::reward) the value of the backed-up
/// conditional plans, a lower bound on the optimal `backups`-step value, not on any policy's
/// infinite-horizon return (tiger: 13.41 at 25 backups, V* = 19.37). "25-step value".
/// With a blind start (PbviInit::blind) V_Γ(b0) is a lower bound on V*(b0): "lower bound".
std::string pbvi_value_kind(int backups, PbviInit init = PbviInit::reward);

/// The single-node controller repeating the action with the best blind value at b0 (BPI's start
/// when no better controller is known).
Fsc best_blind_controller(const Pomdp& pomdp);

/// Solves `pomdp` with the planner named in `settings`; ppi::UsageError for an unknown name.
/// BPI's details hold "start": the controller it started from and that controller's exact value.
/// The controllers it makes hold a reference to `pomdp`, so a temporary is refused.
PlannedPolicy plan(const Pomdp& pomdp, const PlannerSettings& settings);
PlannedPolicy plan(Pomdp&&, const PlannerSettings&) = delete;

/// A policy read back from a JSON document written by plan(): alpha vectors
/// ("format": "ppi-alpha-vectors"), a finite-state controller (has "pi"), or QMDP ("format": "ppi-qmdp").
struct LoadedPolicy {
  std::string kind;  ///< "alpha_vectors", "fsc", "qmdp"
  std::function<std::unique_ptr<Controller>(const Pomdp&)> make_controller;
  /// Exact value at b0 when the policy can be evaluated exactly in a model (FSCs); empty otherwise.
  std::function<double(const Pomdp&)> exact_value;
  /// Throws ppi::UsageError when the policy does not fit the model's sizes.
  std::function<void(const Pomdp&)> check_fits;
};

/// Reads a policy document; `name` is used in error messages (ppi::UsageError).
LoadedPolicy load_policy(const nlohmann::json& doc, const std::string& name);

}  // namespace ppi
