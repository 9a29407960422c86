#include "inference/planning/planner.hpp"

#include <fmt/format.h>

#include <chrono>

#include "inference/planning/plan_chain.hpp"
#include "runtime/belief.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/fsc.hpp"
#include "runtime/timing.hpp"

namespace ppi {
namespace {

using timing::seconds_since;

nlohmann::json qmdp_json(const Eigen::MatrixXd& Q, const Pomdp& pomdp) {
  nlohmann::json rows = nlohmann::json::array();
  for (int s = 0; s < Q.rows(); ++s) {
    std::vector<double> row;
    for (int a = 0; a < Q.cols(); ++a) row.push_back(Q(s, a));
    rows.push_back(row);
  }
  return {{"format", "ppi-qmdp"}, {"version", 1}, {"actions", pomdp.action_names}, {"Q", rows}};
}

void check_sizes(const std::string& name, int states, int actions, int observations, const Pomdp& p) {
  if ((states >= 0 && states != p.num_states()) || (actions >= 0 && actions != p.num_actions()) ||
      (observations >= 0 && observations != p.num_observations()))
    throw UsageError(fmt::format("{}: the policy does not fit the problem ({} states, {} actions, {} observations)",
                                 name, p.num_states(), p.num_actions(), p.num_observations()));
}

}  // namespace

PolicyGraphOptions bpi_start_graph_options(const BpiOptions& bpi) {
  PolicyGraphOptions o;
  o.max_nodes = std::max(0, bpi.max_nodes);  // 0: no budget, the whole graph
  o.cap = PolicyGraphCap::best;
  o.improvement_rounds = kBpiStartImprovementRounds;
  return o;
}

std::string pbvi_value_kind(int backups, PbviInit init) {
  return init == PbviInit::blind ? std::string("lower bound") : fmt::format("{}-step value", backups);
}

Fsc best_blind_controller(const Pomdp& pomdp) {
  const int Z = pomdp.num_observations();
  int best = 0;
  double best_value = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < pomdp.num_actions(); ++a) {
    const Fsc f = Fsc::deterministic(pomdp.num_actions(), {a}, {std::vector<int>(static_cast<std::size_t>(Z), 0)});
    const double v = fsc_value(f, pomdp);
    if (v > best_value) best_value = v, best = a;
  }
  return Fsc::deterministic(pomdp.num_actions(), {best}, {std::vector<int>(static_cast<std::size_t>(Z), 0)});
}

BpiOptions default_bpi_options() {
  BpiOptions o;
  o.iterations = 50;
  o.max_nodes = 20;
  return o;
}

// ---- PBVI ---------------------------------------------------------------------------------------

std::shared_ptr<const PbviPlanner> PbviPlanner::carrying_out_plans() const {
  PbviOptions o = options_;
  o.record_plan = true;
  return std::make_shared<const PbviPlanner>(std::move(o));
}

PbviResult PbviPlanner::solve(const Pomdp& pomdp, std::uint64_t seed) const {
  PbviOptions o = options_;
  o.seed = seed;
  return solve_pbvi(pomdp, o);
}

PlannedPolicy PbviPlanner::plan(const Pomdp& pomdp, std::uint64_t seed) const {
  const auto t0 = std::chrono::steady_clock::now();
  PbviResult r = solve(pomdp, seed);
  PlannedPolicy out;
  out.planner = name();
  out.value = r.value_at_start;
  out.value_kind = pbvi_value_kind(r.backups_done, options_.init);
  out.size = r.policy.size();
  out.size_unit = "alpha_vectors";
  out.iterations = r.backups_done;
  out.policy = r.policy.to_json(pomdp.action_names);
  out.details = {{"beliefs", r.beliefs_used}, {"backups", r.backups_done}};
  auto policy = std::make_shared<const AlphaVectors>(std::move(r.policy));
  out.alpha_vectors = policy;
  if (!r.plan.empty()) {
    auto steps = std::make_shared<const PbviPlan>(std::move(r.plan));
    out.make_controller = [&pomdp, policy, steps] { return std::make_unique<PbviPlanController>(pomdp, *policy, *steps); };
  } else {
    out.make_controller = [&pomdp, policy] { return std::make_unique<AlphaVectorController>(pomdp, *policy); };
  }
  out.seconds = seconds_since(t0);
  return out;
}

PlanStep PbviPlanner::solve_step(const Pomdp& pomdp, SolvedModel& model, std::uint64_t seed) const {
  PbviResult r = solve(pomdp, seed);
  PlanStep step;
  step.planner = name();
  step.value = r.value_at_start;
  step.value_kind = pbvi_value_kind(r.backups_done, options_.init);
  step.size = r.policy.size();
  model.values = std::move(r.policy);
  model.lookahead = true;
  return step;
}

// ---- BPI ----------------------------------------------------------------------------------------

PlannedPolicy BpiPlanner::plan(const Pomdp& pomdp, std::uint64_t seed) const {
  const auto t0 = std::chrono::steady_clock::now();
  // BPI from one blind node gets stuck there on shuttle (0.0) and RockSample (8.57); from PBVI's
  // policy graph it starts at PBVI's greedy return (docs/results/planners.md).
  nlohmann::json start;
  Fsc start_fsc;
  if (start_ == BpiStart::pbvi) {
    const PbviResult pbvi = PbviPlanner(start_pbvi_).solve(pomdp, seed);
    PolicyGraph graph = build_policy_graph(pomdp, pbvi.policy, bpi_start_graph_options(options_));
    start = {{"controller", "pbvi"},
             {"alpha_vectors", pbvi.policy.size()},
             {"pbvi_value", pbvi.value_at_start},
             {"pbvi_value_kind", pbvi_value_kind(pbvi.backups_done, start_pbvi_.init)},
             {"graph_nodes", graph.uncapped_nodes},
             {"nodes", graph.fsc.num_nodes()},
             {"improvement_rounds", static_cast<int>(graph.value_trace.size()) - 1}};
    start_fsc = std::move(graph.fsc);
  } else {
    start = {{"controller", "blind"}};
    start_fsc = best_blind_controller(pomdp);
  }
  BpiResult r = bounded_policy_iteration(pomdp, std::move(start_fsc), options_);
  start["value"] = r.initial_value;
  PlannedPolicy out;
  out.planner = name();
  out.value = r.value_trace().back();
  out.value_kind = "exact";
  out.size = r.fsc.num_nodes();
  out.size_unit = "nodes";
  out.iterations = static_cast<int>(r.trace.size());
  out.policy = r.fsc.to_json();
  out.details = {{"value_trace", r.value_trace()}, {"converged", r.converged}, {"start", start}};
  auto fsc = std::make_shared<Fsc>(std::move(r.fsc));
  out.make_controller = [fsc] { return std::make_unique<FscController>(*fsc); };
  out.seconds = seconds_since(t0);
  return out;
}

PlanStep BpiPlanner::solve_step(const Pomdp& pomdp, SolvedModel& model, std::uint64_t) const {
  // The policy graph is capped at BPI's node budget: one BPI sweep costs an LP per node, and an
  // uncapped graph of a large value function (hallway: 420 nodes) takes minutes.
  Fsc start = model.controller ? *model.controller
              : model.values   ? policy_graph(pomdp, *model.values, bpi_start_graph_options(options_))
                               : best_blind_controller(pomdp);
  BpiResult r = bounded_policy_iteration(pomdp, std::move(start), options_);
  PlanStep step;
  step.planner = name();
  step.value = r.value_trace().back();
  step.value_kind = "exact";
  step.size = r.fsc.num_nodes();
  model.controller = std::move(r.fsc);
  return step;
}

// ---- QMDP ---------------------------------------------------------------------------------------

PlannedPolicy QmdpPlanner::plan(const Pomdp& pomdp, std::uint64_t) const {
  const auto t0 = std::chrono::steady_clock::now();
  QmdpResult r = solve_qmdp(pomdp, options_);
  PlannedPolicy out;
  out.planner = name();
  out.value = qmdp_value(r.Q, pomdp.start);
  out.value_kind = "upper bound";
  out.size = static_cast<int>(r.Q.cols());
  out.size_unit = "actions";
  out.iterations = r.iterations;
  out.policy = qmdp_json(r.Q, pomdp);
  out.details = {{"residual", r.residual}, {"converged", r.converged}};
  auto Q = std::make_shared<Eigen::MatrixXd>(std::move(r.Q));
  out.make_controller = [&pomdp, Q] { return std::make_unique<QmdpController>(pomdp, *Q); };
  out.seconds = seconds_since(t0);
  return out;
}

PlanStep QmdpPlanner::solve_step(const Pomdp& pomdp, SolvedModel& model, std::uint64_t) const {
  const QmdpResult r = solve_qmdp(pomdp, options_);
  std::vector<int> actions(static_cast<std::size_t>(r.Q.cols()));
  for (std::size_t a = 0; a < actions.size(); ++a) actions[a] = static_cast<int>(a);
  model.values = AlphaVectors(r.Q, std::move(actions));
  model.lookahead = false;
  PlanStep step;
  step.planner = name();
  step.value = qmdp_value(r.Q, pomdp.start);
  step.value_kind = "upper bound";
  step.size = static_cast<int>(r.Q.cols());
  return step;
}

LoadedPolicy load_policy(const nlohmann::json& doc, const std::string& name) {
  LoadedPolicy out;
  if (!doc.is_object()) throw UsageError(fmt::format("{}: a policy must be a JSON object", name));
  const std::string format = doc.value("format", "");
  if (format == "ppi-alpha-vectors") {
    auto policy = std::make_shared<AlphaVectors>(AlphaVectors::from_json(doc, name));
    out.kind = "alpha_vectors";
    out.check_fits = [policy, name](const Pomdp& p) {
      check_sizes(name, policy->num_states(), -1, -1, p);
      for (int a : policy->actions()) if (a >= p.num_actions()) check_sizes(name, -1, a + 1, -1, p);
    };
    out.make_controller = [policy](const Pomdp& p) { return std::make_unique<AlphaVectorController>(p, *policy); };
  } else if (format == "ppi-qmdp") {
    if (!doc.contains("Q") || !doc["Q"].is_array() || doc["Q"].empty())
      throw UsageError(fmt::format("{}: a QMDP policy needs a non-empty \"Q\" array", name));
    const auto& rows = doc["Q"];
    const std::size_t A = rows[0].size();
    auto Q = std::make_shared<Eigen::MatrixXd>(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(A));
    for (std::size_t s = 0; s < rows.size(); ++s) {
      if (!rows[s].is_array() || rows[s].size() != A)
        throw UsageError(fmt::format("{}: Q row {} does not have {} numbers", name, s, A));
      for (std::size_t a = 0; a < A; ++a) {
        if (!rows[s][a].is_number()) throw UsageError(fmt::format("{}: Q[{}][{}] is not a number", name, s, a));
        (*Q)(static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(a)) = rows[s][a].get<double>();
      }
    }
    out.kind = "qmdp";
    out.check_fits = [Q, name](const Pomdp& p) { check_sizes(name, static_cast<int>(Q->rows()), static_cast<int>(Q->cols()), -1, p); };
    out.make_controller = [Q](const Pomdp& p) { return std::make_unique<QmdpController>(p, *Q); };
  } else if (doc.contains("pi")) {
    std::shared_ptr<Fsc> fsc;
    try {
      fsc = std::make_shared<Fsc>(Fsc::from_json(doc));
    } catch (const UsageError&) {
      throw;
    } catch (const std::exception& e) {
      throw UsageError(fmt::format("{}: {}", name, e.what()));
    }
    out.kind = "fsc";
    out.controller = fsc;
    out.check_fits = [fsc, name](const Pomdp& p) { check_sizes(name, -1, fsc->num_actions(), fsc->num_observations(), p); };
    out.make_controller = [fsc](const Pomdp&) { return std::make_unique<FscController>(*fsc); };
    out.exact_value = [fsc](const Pomdp& p) { return fsc_value(*fsc, p); };
  } else {
    throw UsageError(fmt::format("{}: not a ppi policy (expected alpha vectors, a finite-state controller or QMDP values)", name));
  }
  return out;
}

}  // namespace ppi
