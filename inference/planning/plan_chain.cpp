#include "inference/planning/plan_chain.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>

#include "runtime/diagnostic.hpp"
#include "runtime/timing.hpp"

namespace ppi {

using timing::seconds_since;

Eigen::VectorXd SolvedModel::q_values(const Pomdp& pomdp, const Eigen::VectorXd& belief) const {
  if (!values) throw std::logic_error("SolvedModel::q_values: the plan chain gave no value function");
  if (lookahead) return values->q_values(pomdp, belief);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(pomdp.num_actions(), -std::numeric_limits<double>::infinity());
  for (int k = 0; k < values->size(); ++k) q[values->action(k)] = std::max(q[values->action(k)], values->vector(k).dot(belief));
  return q;
}

PlanChain acting_planners(const PlanChain& chain) {
  PlanChain values;
  for (const auto& p : chain)
    if (p->gives_values()) values.push_back(p);
  return values.empty() ? chain : values;
}

SolvedModel solve_plan_chain(const Pomdp& pomdp, const PlanChain& chain, std::uint64_t seed) {
  if (chain.empty()) throw UsageError("the plan chain is empty: name at least one planner");
  const auto t0 = std::chrono::steady_clock::now();
  SolvedModel out;
  for (const auto& planner : chain) {
    const auto t = std::chrono::steady_clock::now();
    PlanStep step = planner->solve_step(pomdp, out, seed);
    step.seconds = seconds_since(t);
    out.steps.push_back(std::move(step));
  }
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace ppi
