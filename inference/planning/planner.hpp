#pragma once
// Planners as the registry makes them: PBVI (alpha vectors), BPI (a finite-state controller) and
// QMDP built in, others from plugins. Each solves a model on its own, yielding a runnable
// Controller and a serialisable policy, and as one step of a plan chain.
#include <nlohmann/json.hpp>

#include <cstdint>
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

struct SolvedModel;
struct PlanStep;

/// A planner, as a planner entry's factory makes it from a checked call (its options bound). It
/// solves a model on its own (`ppi solve`, an expert) and as one step of a plan chain, where it
/// reads and extends what the steps before it left (plan_chain.hpp).
class Planner {
 public:
  virtual ~Planner() = default;
  /// The entry's name ("pbvi"), for records and messages.
  virtual std::string name() const = 0;
  /// Solves `pomdp` on its own, seeded with `seed`; the controllers it makes refer to `pomdp`.
  virtual PlannedPolicy plan(const Pomdp& pomdp, std::uint64_t seed) const = 0;
  /// One step of a plan chain: sets or improves `model`'s value function or controller.
  virtual PlanStep solve_step(const Pomdp& pomdp, SolvedModel& model, std::uint64_t seed) const = 0;
  /// Whether the step leaves a value function the agent acts with (PBVI, QMDP); a step that only
  /// improves a controller (BPI) changes no action of an agent that acts on values.
  virtual bool gives_values() const = 0;
  PlannedPolicy plan(Pomdp&&, std::uint64_t) const = delete;
};

/// The chain of a spec's `plan` declaration, in order.
using PlanChain = std::vector<std::shared_ptr<const Planner>>;

/// Point-based value iteration (pbvi.hpp): alpha vectors, acted on by the one-step lookahead.
class PbviPlanner final : public Planner {
 public:
  explicit PbviPlanner(PbviOptions options) : options_(std::move(options)) {}
  std::string name() const override { return "pbvi"; }
  PlannedPolicy plan(const Pomdp& pomdp, std::uint64_t seed) const override;
  PlanStep solve_step(const Pomdp& pomdp, SolvedModel& model, std::uint64_t seed) const override;
  bool gives_values() const override { return true; }
  const PbviOptions& options() const { return options_; }
  /// PBVI with these options, its belief expansion seeded with `seed`.
  PbviResult solve(const Pomdp& pomdp, std::uint64_t seed) const;
  /// The same planner keeping the backups' choices, so that its controller carries out the best
  /// vector's plan (an expert `optimal(..., act = plan)`, `ppi solve --act plan`).
  std::shared_ptr<const PbviPlanner> carrying_out_plans() const;

 private:
  PbviOptions options_;
};

/// Where BPI starts when it plans on its own (in a chain it starts from the step before it).
enum class BpiStart {
  pbvi,   ///< the policy graph of PBVI's vectors (solved with the planner's PBVI options)
  blind,  ///< one deterministic node taking the best blind action
};

/// Bounded policy iteration (bpi.hpp): a finite-state controller.
class BpiPlanner final : public Planner {
 public:
  /// `start_pbvi`: the PBVI options of the start on its own (BpiStart::pbvi).
  BpiPlanner(BpiOptions options, BpiStart start = BpiStart::pbvi, PbviOptions start_pbvi = {})
      : options_(options), start_(start), start_pbvi_(std::move(start_pbvi)) {}
  std::string name() const override { return "bpi"; }
  PlannedPolicy plan(const Pomdp& pomdp, std::uint64_t seed) const override;
  PlanStep solve_step(const Pomdp& pomdp, SolvedModel& model, std::uint64_t seed) const override;
  bool gives_values() const override { return false; }
  const BpiOptions& options() const { return options_; }

 private:
  BpiOptions options_;
  BpiStart start_;
  PbviOptions start_pbvi_;
};

/// The QMDP approximation (qmdp.hpp): Q of the underlying MDP, acted on by bᵀQ.
class QmdpPlanner final : public Planner {
 public:
  explicit QmdpPlanner(QmdpOptions options) : options_(options) {}
  std::string name() const override { return "qmdp"; }
  PlannedPolicy plan(const Pomdp& pomdp, std::uint64_t seed) const override;
  PlanStep solve_step(const Pomdp& pomdp, SolvedModel& model, std::uint64_t seed) const override;
  bool gives_values() const override { return true; }

 private:
  QmdpOptions options_;
};

/// BPI's default options when it plans on its own: 50 sweeps, escape nodes up to 20.
BpiOptions default_bpi_options();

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

/// A policy read back from a JSON document written by plan(): alpha vectors
/// ("format": "ppi-alpha-vectors"), a finite-state controller (has "pi"), or QMDP ("format": "ppi-qmdp").
struct LoadedPolicy {
  std::string kind;  ///< "alpha_vectors", "fsc", "qmdp"
  /// The controller of an "fsc" policy (null otherwise): it acts on the symbols alone, in any
  /// world with as many actions and observations.
  std::shared_ptr<const Fsc> controller;
  std::function<std::unique_ptr<Controller>(const Pomdp&)> make_controller;
  /// Exact value at b0 when the policy can be evaluated exactly in a model (FSCs); empty otherwise.
  std::function<double(const Pomdp&)> exact_value;
  /// Throws ppi::UsageError when the policy does not fit the model's sizes.
  std::function<void(const Pomdp&)> check_fits;
};

/// Reads a policy document; `name` is used in error messages (ppi::UsageError).
LoadedPolicy load_policy(const nlohmann::json& doc, const std::string& name);

}  // namespace ppi
