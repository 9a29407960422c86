#include "inference/planning/qmdp.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "inference/planning/fsc_evaluation.hpp"
#include "runtime/evaluation.hpp"
#include "runtime/fsc.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

TEST_CASE("QMDP on tiger: the MDP values are known in closed form", "[qmdp]") {
  const Pomdp p = domains::tiger();
  const QmdpResult q = solve_qmdp(p);
  REQUIRE(q.converged);
  // Knowing the state, always open the tiger-free door: V(s) = 10/(1 − 0.95) = 200.
  CHECK(q.V[0] == Approx(200).margin(1e-8));
  CHECK(q.V[1] == Approx(200).margin(1e-8));
  CHECK(q.Q(0, 0) == Approx(-1 + 0.95 * 200).margin(1e-8));    // listen
  CHECK(q.Q(0, 1) == Approx(-100 + 0.95 * 200).margin(1e-8));  // open the tiger's door
  CHECK(q.Q(0, 2) == Approx(10 + 0.95 * 200).margin(1e-8));
  // An upper bound on the POMDP value at b0 (V* = 19.37).
  const double at_b0 = qmdp_value(q.Q, p.start);
  CHECK(at_b0 == Approx(189).margin(1e-8));
  CHECK(at_b0 >= 19.37);
  CHECK(qmdp_action(q.Q, p.start) == 0);  // listens at b0
  // Opens once the belief passes 0.9 (110 p − 100 > −1).
  CHECK(qmdp_action(q.Q, Eigen::Vector2d(0.95, 0.05)) == 2);
  CHECK(qmdp_action(q.Q, Eigen::Vector2d(0.05, 0.95)) == 1);
  CHECK(qmdp_action(q.Q, Eigen::Vector2d(0.85, 0.15)) == 0);
  CHECK_THROWS_AS(qmdp_action(q.Q, Eigen::Vector3d(1, 0, 0)), std::invalid_argument);
}

TEST_CASE("QMDP's greedy tiger policy simulates like the optimal policy", "[qmdp]") {
  // QMDP's tiger policy listens until the growl difference is 2 and then opens: the optimal
  // policy, V*(b0) = 19.3714. Simulated returns must match that within Monte Carlo error.
  const Pomdp p = domains::tiger();
  QmdpController c(p, solve_qmdp(p).Q);
  const SimulatedReturn r = simulate_return(p, c, 20000, 300, 3);
  const double se = r.ci95 / 1.96;
  INFO("QMDP simulated " << r.mean << " ± " << se);
  CHECK(std::abs(r.mean - 19.3714) < 3 * se + 1e-3);
  CHECK(r.mean > 18.0);
  CHECK(c.impossible_observations() == 0);
}

TEST_CASE("QmdpController tracks the belief with Bayes' rule", "[qmdp]") {
  const Pomdp p = domains::tiger();
  QmdpController c(p, solve_qmdp(p).Q);
  Rng rng = make_rng(1);
  c.reset(rng);
  CHECK(c.belief()[0] == Approx(0.5));
  CHECK(c.act(rng) == 0);
  c.observe(0, 0, rng);
  CHECK(c.belief()[0] == Approx(0.85));
  c.observe(0, 0, rng);
  CHECK(c.belief()[0] == Approx(0.7225 / 0.745));
  CHECK(c.act(rng) == 2);
  c.observe(2, 1, rng);  // opening resets the tiger
  CHECK(c.belief()[0] == Approx(0.5));
  c.reset(rng);
  CHECK(c.belief()[0] == Approx(0.5));
  CHECK_THROWS_AS(QmdpController(p, Eigen::MatrixXd::Zero(3, 3)), std::invalid_argument);
}

TEST_CASE("QMDP stops at the requested tolerance and bounds the FSC values", "[qmdp]") {
  const Pomdp p = domains::tiger();
  QmdpOptions loose;
  loose.tolerance = 1e-2;
  const QmdpResult a = solve_qmdp(p, loose), b = solve_qmdp(p);
  CHECK(a.iterations < b.iterations);
  CHECK((a.V - b.V).cwiseAbs().maxCoeff() <= 1e-2);
  QmdpOptions capped;
  capped.max_iterations = 3;
  const QmdpResult c = solve_qmdp(p, capped);
  CHECK_FALSE(c.converged);
  CHECK(c.iterations == 3);
  // V_QMDP(s) ≥ V_FSC(n, s) for every node of any controller.
  const Fsc f = Fsc::deterministic(3, {0, 0, 0, 2, 1}, {{1, 2}, {3, 0}, {0, 4}, {0, 0}, {0, 0}});
  const Eigen::MatrixXd V = evaluate_fsc(f, p).V;
  for (int n = 0; n < f.num_nodes(); ++n) CHECK((b.V.transpose() - V.row(n)).minCoeff() >= 0);
}
