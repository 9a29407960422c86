#include "inference/planning/plan_chain.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>

#include "inference/planning/bpi.hpp"
#include "inference/planning/pbvi.hpp"
#include "inference/planning/policy_graph.hpp"
#include "inference/planning/qmdp.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi {

Eigen::VectorXd SolvedModel::q_values(const Pomdp& pomdp, const Eigen::VectorXd& belief) const {
  if (!values) throw std::logic_error("SolvedModel::q_values: the plan chain gave no value function");
  if (lookahead) return values->q_values(pomdp, belief);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(pomdp.num_actions(), -std::numeric_limits<double>::infinity());
  for (int k = 0; k < values->size(); ++k) q[values->action(k)] = std::max(q[values->action(k)], values->vector(k).dot(belief));
  return q;
}

std::vector<PlannerSettings> acting_planners(const std::vector<PlannerSettings>& chain) {
  std::vector<PlannerSettings> values;
  for (const PlannerSettings& p : chain)
    if (p.name != "bpi") values.push_back(p);
  return values.empty() ? chain : values;
}

SolvedModel solve_plan_chain(const Pomdp& pomdp, const std::vector<PlannerSettings>& chain, std::uint64_t seed) {
  if (chain.empty()) throw UsageError("the plan chain is empty: name at least one planner");
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  SolvedModel out;
  for (const PlannerSettings& settings : chain) {
    const auto t = std::chrono::steady_clock::now();
    PlanStep step;
    step.planner = settings.name;
    if (settings.name == "pbvi") {
      PbviOptions o = settings.pbvi;
      o.seed = seed;
      PbviResult r = solve_pbvi(pomdp, o);
      step.value = r.value_at_start;
      step.value_kind = pbvi_value_kind(r.backups_done, o.init);
      step.size = r.policy.size();
      out.values = std::move(r.policy);
      out.lookahead = true;
    } else if (settings.name == "qmdp") {
      const QmdpResult r = solve_qmdp(pomdp, settings.qmdp);
      std::vector<int> actions(static_cast<std::size_t>(r.Q.cols()));
      for (std::size_t a = 0; a < actions.size(); ++a) actions[a] = static_cast<int>(a);
      out.values = AlphaVectors(r.Q, std::move(actions));
      out.lookahead = false;
      step.value = qmdp_value(r.Q, pomdp.start);
      step.value_kind = "upper bound";
      step.size = static_cast<int>(r.Q.cols());
    } else if (settings.name == "bpi") {
      // The policy graph is capped at BPI's node budget: one BPI sweep costs an LP per node, and
      // an uncapped graph of a large value function (hallway: 420 nodes) takes minutes.
      Fsc start = out.controller ? *out.controller
                  : out.values   ? policy_graph(pomdp, *out.values, bpi_start_graph_options(settings.bpi))
                                 : best_blind_controller(pomdp);
      BpiResult r = bounded_policy_iteration(pomdp, std::move(start), settings.bpi);
      step.value = r.value_trace().back();
      step.value_kind = "exact";
      step.size = r.fsc.num_nodes();
      out.controller = std::move(r.fsc);
    } else {
      throw UsageError(fmt::format("unknown planner '{}' (choose pbvi, bpi or qmdp)", settings.name));
    }
    step.seconds = since(t);
    out.steps.push_back(std::move(step));
  }
  out.seconds = since(t0);
  return out;
}

}  // namespace ppi
