// plan(M) by a chain of planners (inference/planning/plan_chain.hpp): PBVI gives a value function
// acted on by lookahead, QMDP one acted on by bᵀQ, BPI improves the policy graph of the vectors
// before it (or the best blind node), the chain is seeded and errors are UsageErrors.
#include "inference/planning/plan_chain.hpp"

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "inference/planning/fsc_evaluation.hpp"
#include "inference/planning/pbvi.hpp"
#include "inference/planning/policy_graph.hpp"
#include "inference/planning/qmdp.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/evaluation.hpp"
#include "runtime/rng.hpp"
#include "stdlib/domains/builtin.hpp"

using namespace ppi;

namespace {

std::shared_ptr<const Planner> pbvi(int beliefs = 100, int backups = 15) {
  PbviOptions o;
  o.beliefs = beliefs;
  o.backups = backups;
  return std::make_shared<const PbviPlanner>(o);
}

std::shared_ptr<const Planner> bpi(int iterations = 1, int max_nodes = 0) {
  BpiOptions o = default_bpi_options();
  o.iterations = iterations;
  o.max_nodes = max_nodes;
  return std::make_shared<const BpiPlanner>(o);
}

BpiOptions bpi_options(int iterations, int max_nodes) { return dynamic_cast<const BpiPlanner&>(*bpi(iterations, max_nodes)).options(); }

std::shared_ptr<const Planner> qmdp() { return std::make_shared<const QmdpPlanner>(QmdpOptions{}); }

/// A planner of the user's own: one vector, the value of repeating `action` forever.
class RepeatPlanner : public Planner {
 public:
  explicit RepeatPlanner(int action) : action_(action) {}
  std::string name() const override { return "repeat"; }
  PlannedPolicy plan(const Pomdp&, std::uint64_t) const override { throw std::logic_error("not used here"); }
  PlanStep solve_step(const Pomdp& pomdp, SolvedModel& model, std::uint64_t) const override {
    const Fsc f = Fsc::deterministic(pomdp.num_actions(), {action_}, {std::vector<int>(static_cast<std::size_t>(pomdp.num_observations()), 0)});
    const Eigen::VectorXd v = evaluate_fsc(f, pomdp).V.row(0).transpose();
    model.values = AlphaVectors(v, {action_});
    model.lookahead = false;
    PlanStep step;
    step.planner = name();
    step.value = v.dot(pomdp.start);
    step.value_kind = "exact";
    step.size = 1;
    return step;
  }
  bool gives_values() const override { return true; }

 private:
  int action_;
};

Eigen::VectorXd random_belief(Rng& rng, int S) {
  Eigen::VectorXd b(S);
  for (int s = 0; s < S; ++s) b[s] = -std::log(1 - uniform01(rng));
  return b / b.sum();
}

}  // namespace

TEST_CASE("plan chain: pbvi alone gives a value function acted on by one-step lookahead", "[plan_chain]") {
  const Pomdp tiger = domains::make_builtin("tiger");
  const SolvedModel m = solve_plan_chain(tiger, {pbvi()}, 7);
  REQUIRE(m.values.has_value());
  CHECK_FALSE(m.values->empty());
  CHECK(m.lookahead);
  CHECK_FALSE(m.controller.has_value());
  REQUIRE(m.steps.size() == 1);
  CHECK(m.steps[0].planner == "pbvi");
  CHECK(m.steps[0].size == m.values->size());
  // The step's value is V_Γ(b0) of the returned vectors.
  CHECK(m.steps[0].value == Approx(m.values->value(tiger.start)).epsilon(1e-12));
  CHECK(m.steps[0].value_kind == "15-step value");
  // The same vectors as PBVI run directly with that seed.
  PbviOptions o = dynamic_cast<const PbviPlanner&>(*pbvi()).options();
  o.seed = 7;
  CHECK(*m.values == solve_pbvi(tiger, o).policy);
  // q_values is the exact one-step lookahead Q at any belief.
  Rng rng = make_rng(21, {0xb1});
  for (int i = 0; i < 10; ++i) {
    const Eigen::VectorXd b = random_belief(rng, 2);
    const Eigen::VectorXd q = m.q_values(tiger, b);
    REQUIRE(q.size() == 3);
    for (int a = 0; a < 3; ++a) CHECK(q[a] == Approx(m.values->q_value(tiger, b, a)).epsilon(1e-12));
  }
  // Tiger at b0: listening is the only sensible first move.
  const Eigen::VectorXd q0 = m.q_values(tiger, tiger.start);
  CHECK(q0[0] > q0[1]);
  CHECK(q0[0] > q0[2]);
}

TEST_CASE("plan chain: pbvi then bpi never does worse than the policy graph BPI starts from", "[plan_chain]") {
  for (const char* name : {"tiger", "shuttle"}) {
    const Pomdp p = domains::make_builtin(name);
    // Caps below and above the uncapped graph's size (tiger 5 nodes, shuttle 7 at these settings).
    for (int max_nodes : {2, 3, 30}) {
      INFO(name << ", BPI node cap " << max_nodes);
      const SolvedModel m = solve_plan_chain(p, {pbvi(), bpi(2, max_nodes)}, 3);
      REQUIRE(m.values.has_value());
      REQUIRE(m.controller.has_value());
      CHECK(m.lookahead);  // the value function of PBVI is still what the agent acts with
      REQUIRE(m.steps.size() == 2);
      CHECK(m.steps[1].planner == "bpi");
      CHECK(m.steps[1].value_kind == "exact");
      // BPI started from the policy graph of exactly these vectors (bpi does not change them),
      // capped at BPI's node budget and improved for b0.
      const Fsc start = policy_graph(p, *m.values, bpi_start_graph_options(bpi_options(2, max_nodes)));
      const double v_start = fsc_value(start, p);
      const double v = fsc_value(*m.controller, p);
      CHECK(v >= v_start - 1e-8);
      CHECK(m.steps[1].value == Approx(v).epsilon(1e-9).margin(1e-9));
      CHECK(m.steps[1].size == m.controller->num_nodes());
      CHECK(m.controller->num_nodes() <= std::max(start.num_nodes(), max_nodes));
      CHECK_NOTHROW(m.controller->validate());
    }
    // Above the graph's size the cap changes nothing: BPI starts from the full policy graph,
    // which is worth more than the PBVI vectors' own bound at b0 here.
    const SolvedModel full = solve_plan_chain(p, {pbvi(), bpi(1, 30)}, 3);
    const double v_graph = fsc_value(policy_graph(p, *full.values), p);
    CHECK(fsc_value(*full.controller, p) >= v_graph - 1e-8);
    CHECK(v_graph >= full.steps[0].value - 1e-8);
  }
}

TEST_CASE("plan chain: a bpi without node budget starts from the whole policy graph", "[plan_chain]") {
  // BpiOptions::max_nodes = 0 means "no node addition" (bpi.hpp), and PolicyGraphOptions::max_nodes
  // = 0 means "no cap": BPI then starts from the whole graph (tiger 19.37, shuttle 32.89), not from
  // one node (−20, 0). Not reachable from a spec (bpi's `nodes` is at least 1), only from the API.
  for (const char* name : {"tiger", "shuttle"}) {
    INFO(name);
    const Pomdp p = domains::make_builtin(name);
    const SolvedModel m = solve_plan_chain(p, {pbvi(), bpi(1, 0)}, 3);
    const Fsc start = policy_graph(p, *m.values, bpi_start_graph_options(bpi_options(1, 0)));
    CHECK(start.num_nodes() == policy_graph(p, *m.values).num_nodes());
    CHECK(fsc_value(*m.controller, p) >= fsc_value(start, p) - 1e-8);
    CHECK(m.controller->num_nodes() == start.num_nodes());
  }
}

namespace {

// The paper's chain (PBVI 500 beliefs × 25 backups, then BPI) on `problem`: BPI's exact value
// against the start controller's and against PBVI's greedy policy simulated for 4000 episodes of
// 300 steps (the protocol of policy_graph_test.cpp). "Within noise": at least the simulated mean
// minus 3 standard errors (a one-sided false alarm rate of 0.13% when the two are equal; with 2 the
// rate is 2.3% per problem, and shuttle's optimal controller, 32.8897, would fail against the
// greedy's 33.058 ± 0.077), minus the simulation's tail γ^300·max|R|/(1−γ).
void check_bpi_against_greedy(const char* problem, int iterations, int nodes) {
  const Pomdp p = domains::make_builtin(problem);
  const std::uint64_t seed = 1;
  const SolvedModel m = solve_plan_chain(p, {pbvi(500, 25), bpi(iterations, nodes)}, seed);
  REQUIRE(m.values.has_value());
  REQUIRE(m.controller.has_value());
  const Fsc start = policy_graph(p, *m.values, bpi_start_graph_options(bpi_options(iterations, nodes)));
  const double v_start = fsc_value(start, p), v_bpi = fsc_value(*m.controller, p);
  AlphaVectorController greedy(p, *m.values);
  const int steps = 300;
  const SimulatedReturn sim = simulate_return(p, greedy, 4000, steps, 7);
  const double se = sim.ci95 / 1.96;
  const double tail = std::pow(p.discount, steps) * p.R.cwiseAbs().maxCoeff() / (1 - p.discount);
  INFO(problem << ": PBVI V_Γ(b0) " << m.steps[0].value << " (" << m.values->size() << " vectors), greedy simulated "
               << sim.mean << " ± " << se << " (1 se); BPI start " << v_start << " (" << start.num_nodes()
               << " nodes), after " << m.steps[1].planner << " " << v_bpi << " (" << m.controller->num_nodes()
               << " nodes, " << m.steps[1].seconds << " s)");
  CHECK(v_bpi >= v_start - 1e-8);  // BPI never lowers the controller's value
  CHECK(m.steps[1].value == Approx(v_bpi).margin(1e-9));
  CHECK(v_bpi >= sim.mean - 3 * se - tail);  // within 3 standard errors of the greedy policy, or above
}

}  // namespace

TEST_CASE("plan chain: pbvi then one bpi sweep is within noise of PBVI's greedy return (shuttle, RockSample, network)",
          "[plan_chain][bpi]") {
  // The paper's chain with the default node budget (20). Measured (seed 1; see docs/results/planners.md):
  //   shuttle         greedy 33.058 ± 0.077 (1 se), start 6 nodes 32.8897 (optimal), BPI 32.8897
  //   rocksample 4×4  greedy 16.509 ± 0.094,        start 11 nodes 16.528,           BPI 16.528
  //   network         greedy 290.8 ± 2.8,           start 20 nodes 293.18,           BPI 293.18
  for (const char* problem : {"shuttle", "rocksample", "network"}) check_bpi_against_greedy(problem, 1, 20);
}

TEST_CASE("plan chain: pbvi then one bpi sweep on hallway with a 150-node budget is within noise of the greedy return",
          "[plan_chain][bpi][slow]") {
  // Hallway needs the nodes: the greedy policy simulates at 1.0265 ± 0.0072 here (1.019 ± 0.0026
  // over 30000 episodes), the policy graph has 420 nodes, and the 150 most visited, improved, are
  // worth 1.0136 (20 nodes: 0.92). BPI's one sweep adds nothing to it (most of the test's ~40 s).
  check_bpi_against_greedy("hallway", 1, 150);
}

TEST_CASE("plan chain: bpi alone starts from the best blind node", "[plan_chain]") {
  const Pomdp tiger = domains::make_builtin("tiger");
  SECTION("zero sweeps return the start itself: tiger's best blind action is listen (−20 against −900)") {
    const SolvedModel m = solve_plan_chain(tiger, {bpi(0)}, 1);
    REQUIRE(m.controller.has_value());
    CHECK_FALSE(m.values.has_value());
    REQUIRE(m.controller->num_nodes() == 1);
    CHECK(m.controller->psi()(0, 0) == 1.0);
    CHECK(*m.controller == best_blind_controller(tiger));
    CHECK(m.steps[0].value == Approx(-20.0).epsilon(1e-10));
    // No value function: q_values is a logic error.
    CHECK_THROWS_AS(m.q_values(tiger, tiger.start), std::logic_error);
  }
  SECTION("sweeps from the blind node keep at least its value, on every built-in small problem") {
    for (const char* name : {"tiger", "shuttle", "network"}) {
      INFO(name);
      const Pomdp p = domains::make_builtin(name);
      const double blind = fsc_value(best_blind_controller(p), p);
      const SolvedModel m = solve_plan_chain(p, {bpi(3, 5)}, 1);
      REQUIRE(m.controller.has_value());
      CHECK(fsc_value(*m.controller, p) >= blind - 1e-8);
      CHECK(m.controller->num_nodes() <= 5);
    }
  }
}

TEST_CASE("plan chain: a second bpi continues from the first one's controller", "[plan_chain]") {
  const Pomdp tiger = domains::make_builtin("tiger");
  const SolvedModel once = solve_plan_chain(tiger, {bpi(1, 4)}, 1);
  const SolvedModel twice = solve_plan_chain(tiger, {bpi(1, 4), bpi(1, 4)}, 1);
  REQUIRE(twice.steps.size() == 2);
  // The first step of both runs is the same computation.
  CHECK(twice.steps[0].value == once.steps[0].value);
  CHECK(twice.steps[1].value >= twice.steps[0].value - 1e-8);
  // The chain of two equals BPI from the blind node, then BPI again from its result.
  BpiOptions one = bpi_options(1, 4);
  one.stop_when_converged = false;
  const BpiResult direct1 = bounded_policy_iteration(tiger, best_blind_controller(tiger), one);
  const BpiResult direct2 = bounded_policy_iteration(tiger, direct1.fsc, one);
  CHECK(fsc_value(*twice.controller, tiger) == Approx(fsc_value(direct2.fsc, tiger)).epsilon(1e-9));
}

TEST_CASE("plan chain: qmdp gives bᵀQ and argmax acting, with an upper bound at b0", "[plan_chain]") {
  for (const char* name : {"tiger", "shuttle"}) {
    INFO(name);
    const Pomdp p = domains::make_builtin(name);
    const SolvedModel m = solve_plan_chain(p, {qmdp()}, 5);
    REQUIRE(m.values.has_value());
    CHECK_FALSE(m.lookahead);
    CHECK_FALSE(m.controller.has_value());
    const QmdpResult direct = solve_qmdp(p);
    Rng rng = make_rng(22, {0xb2});
    for (int i = 0; i < 10; ++i) {
      const Eigen::VectorXd b = random_belief(rng, p.num_states());
      const Eigen::VectorXd q = m.q_values(p, b);
      const Eigen::VectorXd expected = (b.transpose() * direct.Q).transpose();
      REQUIRE(q.size() == p.num_actions());
      for (int a = 0; a < p.num_actions(); ++a) CHECK(q[a] == Approx(expected[a]).epsilon(1e-12).margin(1e-12));
    }
    REQUIRE(m.steps.size() == 1);
    CHECK(m.steps[0].value_kind == "upper bound");
    CHECK(m.steps[0].value == Approx(qmdp_value(direct.Q, p.start)).epsilon(1e-12));
    // An upper bound: at least PBVI's lower bound at b0.
    const SolvedModel lower = solve_plan_chain(p, {pbvi()}, 5);
    CHECK(m.steps[0].value >= lower.steps[0].value - 1e-6);
  }
}

TEST_CASE("plan chain: the last alpha-vector planner gives the value function", "[plan_chain]") {
  const Pomdp tiger = domains::make_builtin("tiger");
  const SolvedModel pq = solve_plan_chain(tiger, {pbvi(), qmdp()}, 5);
  CHECK_FALSE(pq.lookahead);
  CHECK(pq.values->size() == 3);  // one Q column per action
  const SolvedModel qp = solve_plan_chain(tiger, {qmdp(), pbvi()}, 5);
  CHECK(qp.lookahead);
  CHECK(*qp.values == *solve_plan_chain(tiger, {pbvi()}, 5).values);
  CHECK(qp.steps.size() == 2);
  CHECK(qp.steps[0].planner == "qmdp");
  CHECK(qp.steps[1].planner == "pbvi");
}

TEST_CASE("plan chain: an empty chain is a usage error", "[plan_chain]") {
  const Pomdp tiger = domains::make_builtin("tiger");
  CHECK_THROWS_AS(solve_plan_chain(tiger, {}, 1), UsageError);
}

TEST_CASE("plan chain: a planner of the user's own runs as a step like the built-ins", "[plan_chain]") {
  const Pomdp tiger = domains::make_builtin("tiger");
  const SolvedModel m = solve_plan_chain(tiger, {std::make_shared<const RepeatPlanner>(0)}, 1);
  REQUIRE(m.values);
  CHECK(m.values->size() == 1);
  CHECK(m.values->action(0) == 0);
  CHECK(m.steps.at(0).planner == "repeat");
  CHECK(m.steps.at(0).value == Approx(-1.0 / (1 - tiger.discount)));  // listening forever
  // BPI after it starts from the policy graph of its one vector: a one-node controller that listens.
  const SolvedModel chained = solve_plan_chain(tiger, {std::make_shared<const RepeatPlanner>(0), bpi(0, 5)}, 1);
  REQUIRE(chained.controller);
  CHECK(chained.controller->num_nodes() == 1);
  CHECK(acting_planners({std::make_shared<const RepeatPlanner>(0), bpi()}).size() == 1);
}

TEST_CASE("plan chain: the same seed gives the same solution", "[plan_chain]") {
  const Pomdp shuttle = domains::make_builtin("shuttle");
  const PlanChain chain = {pbvi(60, 10), bpi(1, 10)};
  const SolvedModel a = solve_plan_chain(shuttle, chain, 1234);
  const SolvedModel b = solve_plan_chain(shuttle, chain, 1234);
  REQUIRE(a.values.has_value());
  REQUIRE(b.values.has_value());
  CHECK(*a.values == *b.values);
  REQUIRE(a.controller.has_value());
  REQUIRE(b.controller.has_value());
  CHECK(*a.controller == *b.controller);
  REQUIRE(a.steps.size() == b.steps.size());
  for (std::size_t i = 0; i < a.steps.size(); ++i) {
    CHECK(a.steps[i].value == b.steps[i].value);
    CHECK(a.steps[i].size == b.steps[i].size);
  }
  // The seed is PBVI's: the chain equals PBVI run with it.
  PbviOptions o = dynamic_cast<const PbviPlanner&>(*chain[0]).options();
  o.seed = 1234;
  CHECK(*a.values == solve_pbvi(shuttle, o).policy);
}

TEST_CASE("plan chain: what the agent acts with leaves out a BPI after an alpha-vector planner", "[plan_chain]") {
  const auto names = [](const PlanChain& chain) {
    std::vector<std::string> out;
    for (const auto& p : chain) out.push_back(p->name());
    return out;
  };
  CHECK(names(acting_planners({pbvi(), bpi()})) == std::vector<std::string>{"pbvi"});
  CHECK(names(acting_planners({qmdp(), bpi(), bpi()})) == std::vector<std::string>{"qmdp"});
  CHECK(names(acting_planners({bpi(), bpi(2)})) == std::vector<std::string>{"bpi", "bpi"});  // BPI alone: its controller acts
  // The values an agent acts with are those of the whole chain.
  const Pomdp tiger = domains::make_builtin("tiger");
  const SolvedModel whole = solve_plan_chain(tiger, {pbvi(), bpi()}, 7);
  const SolvedModel acting = solve_plan_chain(tiger, acting_planners({pbvi(), bpi()}), 7);
  REQUIRE(whole.controller);
  CHECK_FALSE(acting.controller);
  const Eigen::VectorXd b = tiger.start;
  CHECK(whole.q_values(tiger, b) == acting.q_values(tiger, b));
}
