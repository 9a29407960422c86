#include "blind_planner.hpp"

#include <Eigen/Core>

#include <chrono>
#include <memory>

#include "inference/planning/alpha_vectors.hpp"
#include "inference/planning/plan_chain.hpp"
#include "inference/planning/planner.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/policy.hpp"
#include "runtime/world_simulator.hpp"

namespace blind {
namespace {

/// The blind policies' vectors, one column per action: value iteration α_a ← R(·, a) + γ T_a α_a
/// from 0 until no entry changes by more than `tolerance` (T_a is sparse: one product per sweep).
ppi::AlphaVectors blind_vectors(const ppi::Pomdp& pomdp, double tolerance) {
  const int S = pomdp.num_states(), A = pomdp.num_actions();
  Eigen::MatrixXd alpha(S, A);
  for (int a = 0; a < A; ++a) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(S);
    for (double change = tolerance + 1; change > tolerance;) {
      const Eigen::VectorXd next = pomdp.R.col(a) + pomdp.discount * (pomdp.T[static_cast<std::size_t>(a)] * v);
      change = (next - v).lpNorm<Eigen::Infinity>();
      v = next;
    }
    alpha.col(a) = v;
  }
  std::vector<int> actions(static_cast<std::size_t>(A));
  for (int a = 0; a < A; ++a) actions[static_cast<std::size_t>(a)] = a;
  return ppi::AlphaVectors(alpha, std::move(actions));
}

class BlindPlanner final : public ppi::Planner {
 public:
  explicit BlindPlanner(double tolerance) : tolerance_(tolerance) {}
  std::string name() const override { return "blind"; }

  ppi::PlannedPolicy plan(const ppi::Pomdp& pomdp, std::uint64_t) const override {
    const auto t0 = std::chrono::steady_clock::now();
    auto vectors = std::make_shared<const ppi::AlphaVectors>(blind_vectors(pomdp, tolerance_));
    ppi::PlannedPolicy out;
    out.planner = name();
    out.value = vectors->value(pomdp.start);
    out.value_kind = "lower bound";
    out.size = vectors->size();
    out.size_unit = "alpha_vectors";
    out.policy = vectors->to_json(pomdp.action_names);
    out.alpha_vectors = vectors;
    out.make_controller = [&pomdp, vectors] { return std::make_unique<ppi::AlphaVectorController>(pomdp, *vectors); };
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  }

  ppi::PlanStep solve_step(const ppi::Pomdp& pomdp, ppi::SolvedModel& model, std::uint64_t) const override {
    model.values = blind_vectors(pomdp, tolerance_);
    model.lookahead = true;  // act by the one-step lookahead on the vectors, as on PBVI's
    ppi::PlanStep step;
    step.planner = name();
    step.value = model.values->value(pomdp.start);
    step.value_kind = "lower bound";
    step.size = model.values->size();
    return step;
  }

  bool gives_values() const override { return true; }

 private:
  double tolerance_;
};

/// The expert's controller: one action, whatever is observed.
class RepeatController final : public ppi::Controller {
 public:
  explicit RepeatController(int action) : action_(action) {}
  void reset(ppi::Rng&) override {}
  int act(ppi::Rng&) override { return action_; }
  void observe(int, int, ppi::Rng&) override {}

 private:
  int action_;
};

}  // namespace

void register_blind_planner(ppi::Registry& registry) {
  ppi::Entry e;
  e.name = "blind";
  e.doc = "the blind policies' values: one vector per action, the value of repeating it forever (a lower bound on V*)";
  e.example = "plan blind();";
  e.params = {ppi::Param::real("tolerance", "value iteration stops once no entry changes by more").above(0).defaults_to(1e-9)};
  e.planner().make = [](const ppi::ResolvedCall& c) { return std::make_shared<const BlindPlanner>(c.number("tolerance")); };
  registry.register_planner(std::move(e));

  ppi::Entry x;
  x.name = "repeat";
  x.doc = "an expert who does not look: repeats one action (by default the best blind policy's at b0)";
  x.example = "expert demo = repeat(action = 0);";
  x.params = {ppi::Param::integer("action", "the action repeated (-1: the one of the best blind policy at b0)").at_least(-1).defaults_to(-1)};
  x.expert().make = [](const ppi::ResolvedCall& c, const ppi::Registry&, const ppi::WorldSimulator& world, std::uint64_t) {
    int action = static_cast<int>(c.integer("action"));
    if (action >= world.symbols().num_actions())
      throw ppi::UsageError("repeat: action " + std::to_string(action) + " is out of range (the problem has " +
                            std::to_string(world.symbols().num_actions()) + " actions)");
    if (action < 0) {
      if (!world.model()) throw ppi::UsageError("repeat(action = -1) picks the best blind policy of the world's tabular model, and it has none");
      const ppi::AlphaVectors v = blind_vectors(*world.model(), 1e-9);
      action = v.best_action(world.model()->start);
    }
    ppi::Expert out;
    out.make_controller = [action] { return std::make_unique<RepeatController>(action); };
    return out;
  };
  registry.register_expert(std::move(x));
}

}  // namespace blind
