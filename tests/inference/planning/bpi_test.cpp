#include "inference/planning/bpi.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "inference/planning/fsc_evaluation.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/evaluation.hpp"
#include "stdlib/domains/tiger.hpp"
#include "tests/runtime/random_fsc.hpp"

using namespace ppi;
using ppi::testing::random_distribution;

namespace {

Fsc random_fsc(std::uint64_t seed, int N, int A, int Z) {
  Rng rng = make_rng(seed);
  return testing::random_fsc(rng, N, A, Z);
}

Pomdp random_pomdp(std::uint64_t seed, int S, int A, int Z) {
  Rng rng = make_rng(seed);
  Pomdp p;
  p.state_names = numbered_names("s", S);
  p.action_names = numbered_names("a", A);
  p.observation_names = numbered_names("o", Z);
  p.discount = 0.9;
  for (int a = 0; a < A; ++a) {
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(S, S), O = Eigen::MatrixXd::Zero(S, Z);
    for (int s = 0; s < S; ++s) {
      for (int k = 0; k < 2; ++k) T(s, static_cast<int>(uniform01(rng) * S)) += 0.1 + uniform01(rng);
      for (int k = 0; k < 2; ++k) O(s, static_cast<int>(uniform01(rng) * Z)) += 0.1 + uniform01(rng);
      T.row(s) /= T.row(s).sum();
      O.row(s) /= O.row(s).sum();
    }
    p.T.push_back(sparse_rows(T));
    p.O.push_back(sparse_cols(O));
  }
  p.R = Eigen::MatrixXd::NullaryExpr(S, A, [&] { return std::round(10 * (uniform01(rng) - 0.5)); });
  p.start = random_distribution(rng, S);
  p.validate();
  return p;
}

// Runs single sweeps and checks V_new(n,s) ≥ V_old(n,s) − 1e-8 on the nodes that existed before.
void check_monotone(const Pomdp& p, Fsc f, int sweeps, int max_nodes, bool column_generation = true) {
  BpiOptions opt;
  opt.column_generation = column_generation;
  opt.iterations = 1;
  opt.max_nodes = max_nodes;
  opt.stop_when_converged = false;
  Eigen::MatrixXd V = evaluate_fsc(f, p).V;
  double value = fsc_start_value(f, p, V);
  for (int k = 0; k < sweeps; ++k) {
    const BpiResult r = bounded_policy_iteration(p, f, opt);
    REQUIRE(r.fsc.num_nodes() >= f.num_nodes());
    REQUIRE(r.fsc.num_nodes() <= std::max(f.num_nodes(), max_nodes));
    const double drop = (V - r.V.topRows(V.rows())).maxCoeff();
    INFO("sweep " << k << ": largest decrease " << drop);
    CHECK(drop <= 1e-8);
    CHECK(r.trace.back().value >= value - 1e-8);
    f = r.fsc;
    V = r.V;
    value = r.trace.back().value;
  }
}

}  // namespace

TEST_CASE("BPI: the node LP on tiger: always-open improves, always-listen is a local optimum", "[bpi]") {
  const Pomdp p = domains::tiger();
  ClpLpSolver clp;
  // Always open-left: V = (−955, −845). Listening once first is better in both states.
  const Fsc open_left = Fsc::deterministic(3, {1}, {{0, 0}});
  const Eigen::MatrixXd Vo = evaluate_fsc(open_left, p).V;
  const NodeImprovement up = improve_node(p, open_left, Vo, 0, clp);
  REQUIRE(up.status == LpStatus::optimal);
  CHECK(up.epsilon > 40);  // listen then open-left: −1 + 0.95 V(s) − V(s) = −1 − 0.05 V(s) ≥ 41.25
  CHECK(up.psi.sum() == Approx(1.0));
  CHECK(up.eta.rows() == 3 * 2);
  CHECK(up.tangent_belief.sum() == Approx(1.0));
  CHECK(up.tangent_belief.minCoeff() >= 0);

  // Always listen: V = −20 everywhere. No mixture of actions beats −20 in both states at once (the
  // one node's own backup is the best), so ε = 0 and BPI needs the escape step to go further.
  const Fsc listen = Fsc::deterministic(3, {0}, {{0, 0}});
  const Eigen::MatrixXd Vl = evaluate_fsc(listen, p).V;
  const NodeImprovement stuck = improve_node(p, listen, Vl, 0, clp);
  REQUIRE(stuck.status == LpStatus::optimal);
  CHECK(stuck.epsilon == Approx(0.0).margin(1e-9));
  CHECK(stuck.tangent_belief.sum() == Approx(1.0));
  CHECK_THROWS_AS(improve_node(p, listen, Vl, 1, clp), std::invalid_argument);
}

TEST_CASE("BPI: every sweep is monotone on tiger", "[bpi]") {
  const Pomdp p = domains::tiger();
  SECTION("stochastic 4-node start, no node addition") { check_monotone(p, random_fsc(1, 4, 3, 2), 25, 0); }
  SECTION("one node, with escape up to 8 nodes") { check_monotone(p, Fsc(1, 3, 2), 40, 8); }
  SECTION("the full LP instead of column generation") { check_monotone(p, random_fsc(4, 4, 3, 2), 10, 6, false); }
}

TEST_CASE("BPI: every sweep is monotone on a random POMDP", "[bpi]") {
  const Pomdp p = random_pomdp(2, 5, 3, 3);
  check_monotone(p, random_fsc(3, 3, 3, 3), 15, 6);
}

TEST_CASE("BPI: with enough nodes and iterations it nears the tiger optimum 19.37", "[bpi]") {
  // Measured (bench_fsc): from one uniform node, escape adding 1 node at a time,
  //   cap 10 → 18.897 (16 sweeps), cap 20 → 19.261 (37), cap 40 → 19.3711 (63);
  // adding 2 at a time: cap 10 → 19.117, cap 20 → 19.310, cap 40 → 19.3706.
  const Pomdp p = domains::tiger();
  struct Case {
    int cap, per_escape;
    double at_least;
  };
  for (const Case c : {Case{10, 1, 18.8}, Case{20, 2, 19.25}, Case{40, 1, 19.36}}) {
    BpiOptions opt;
    opt.iterations = 500;
    opt.max_nodes = c.cap;
    opt.max_new_nodes_per_escape = c.per_escape;
    const BpiResult r = bounded_policy_iteration(p, Fsc(1, 3, 2), opt);
    const double v = r.value_trace().back();
    INFO("cap " << c.cap << ", " << c.per_escape << " per escape: " << r.trace.size() << " sweeps, "
                << r.fsc.num_nodes() << " nodes, V(b0) " << v);
    CHECK(v >= c.at_least);
    CHECK(v <= 19.3714 + 1e-4);  // never above the optimum
    CHECK(r.converged);
    CHECK(r.fsc.num_nodes() <= c.cap);
    CHECK_NOTHROW(r.fsc.validate());
    CHECK(fsc_value(r.fsc, p) == Approx(v).margin(1e-9));
    const std::vector<double> trace = r.value_trace();
    for (std::size_t k = 1; k < trace.size(); ++k) CHECK(trace[k] >= trace[k - 1] - 1e-8);
  }
}

TEST_CASE("BPI: the improved tiger controller simulates at its exact value", "[bpi]") {
  const Pomdp p = domains::tiger();
  BpiOptions opt;
  opt.iterations = 500;
  opt.max_nodes = 20;
  opt.max_new_nodes_per_escape = 2;
  const BpiResult r = bounded_policy_iteration(p, Fsc(1, 3, 2), opt);
  FscController c(r.fsc);
  const SimulatedReturn mc = simulate_return(p, c, 20000, 300, 12);
  INFO("exact " << r.value_trace().back() << ", simulated " << mc.mean << " ± " << mc.ci95);
  CHECK(std::abs(mc.mean - r.value_trace().back()) <= 1.5 * mc.ci95 + 1e-3);  // ≈ 3 se
}

TEST_CASE("BPI: column generation reaches the full LP's optimum", "[bpi]") {
  // Same controller, same V: per-node ε from the full LP (improve_node) equals the sweep's, and a
  // sweep with and without column generation gives the same values.
  const Pomdp p = random_pomdp(7, 6, 3, 3);
  const Fsc f = random_fsc(8, 5, 3, 3);
  BpiOptions with, without;
  without.column_generation = false;
  with.reselect_start = without.reselect_start = false;
  const BpiResult a = bounded_policy_iteration(p, f, with), b = bounded_policy_iteration(p, f, without);
  CHECK(a.trace[0].max_improvement == Approx(b.trace[0].max_improvement).margin(1e-7));
  CHECK(a.trace[0].lp_columns <= b.trace[0].lp_columns);
  CHECK(b.trace[0].lp_columns == 3 * 3 * 5);
  const Eigen::MatrixXd V = evaluate_fsc(f, p).V;
  ClpLpSolver clp;
  double best = -1e300;
  for (int n = 0; n < f.num_nodes(); ++n) best = std::max(best, improve_node(p, f, V, n, clp).epsilon);
  CHECK(best == Approx(a.trace[0].max_improvement).margin(1e-7));
  // Per-node pools (what large controllers use) reach the same optimum node by node.
  BpiOptions per_node = with;
  per_node.shared_pool_max_nodes = 0;
  const BpiResult c = bounded_policy_iteration(p, f, per_node);
  CHECK(c.trace[0].max_improvement == Approx(a.trace[0].max_improvement).margin(1e-7));
  CHECK(c.trace[0].improved_nodes == a.trace[0].improved_nodes);
  CHECK(c.trace[0].value >= c.initial_value);
  // Both sweeps improve; the values they reach can differ only where the LP optimum is not unique.
  CHECK(a.trace[0].value > a.initial_value);
  CHECK(b.trace[0].value > b.initial_value);
}

TEST_CASE("BPI: a dense controller's LPs start from the best successors alone and reach the same optimum", "[bpi]") {
  // Every successor of a random controller is positive: its support is all A·Z·N columns, far more
  // than a basic solution of the node's LP (|S| + 1 + |A||Z| = 16 here).
  const Pomdp p = random_pomdp(11, 6, 3, 3);
  const Fsc dense = random_fsc(12, 12, 3, 3);
  BpiOptions sparse, always;
  sparse.reselect_start = always.reselect_start = false;
  always.pool_seed = PoolSeed::always;
  REQUIRE(sparse.pool_seed == PoolSeed::sparse);  // the default
  const BpiResult a = bounded_policy_iteration(p, dense, sparse), b = bounded_policy_iteration(p, dense, always);
  CHECK(b.trace[0].lp_columns == 3 * 3 * 12);  // seeded with every column: the full LP
  CHECK(a.trace[0].lp_columns < b.trace[0].lp_columns);
  CHECK(a.trace[0].max_improvement == Approx(b.trace[0].max_improvement).margin(1e-7));
  CHECK(a.trace[0].improved_nodes == b.trace[0].improved_nodes);
  CHECK(a.trace[0].value > a.initial_value);
  CHECK(a.trace[0].value == Approx(b.trace[0].value).margin(1e-6));
  for (int limit : {64, 0}) {  // one pool for the sweep, and the rule for large controllers
    BpiOptions o = sparse;
    o.shared_pool_max_nodes = limit;
    const BpiResult c = bounded_policy_iteration(p, dense, o);
    CHECK(c.trace[0].max_improvement == Approx(b.trace[0].max_improvement).margin(1e-7));
  }

  // A deterministic controller's nodes are sparse: both seeds build the same pools, LP by LP.
  const Fsc det = Fsc::deterministic(3, {0, 1, 2, 1}, {{1, 2, 3}, {0, 0, 2}, {3, 1, 0}, {2, 3, 1}});
  for (int limit : {64, 2}) {
    BpiOptions s2 = sparse, a2 = always;
    s2.shared_pool_max_nodes = a2.shared_pool_max_nodes = limit;
    s2.iterations = a2.iterations = 3;
    const BpiResult x = bounded_policy_iteration(p, det, s2), y = bounded_policy_iteration(p, det, a2);
    CHECK(x.fsc == y.fsc);
    CHECK(x.V == y.V);
    REQUIRE(x.trace.size() == y.trace.size());
    for (std::size_t i = 0; i < x.trace.size(); ++i) CHECK(x.trace[i].lp_columns == y.trace[i].lp_columns);
  }
  CHECK(parse_pool_seed(to_string(PoolSeed::always)) == PoolSeed::always);
  CHECK_THROWS_AS(parse_pool_seed("dense"), UsageError);
}

TEST_CASE("BPI: zero iterations, the paper's one iteration, and averaging over actions", "[bpi]") {
  const Pomdp p = domains::tiger();
  const Fsc f = random_fsc(5, 3, 3, 2);
  BpiOptions none;
  none.iterations = 0;
  none.reselect_start = false;
  const BpiResult r0 = bounded_policy_iteration(p, f, none);
  CHECK(r0.trace.empty());
  CHECK(r0.fsc == f);
  CHECK(r0.value_trace().size() == 1);

  const BpiResult r1 = bounded_policy_iteration(p, f);  // defaults: one sweep, no node addition
  REQUIRE(r1.trace.size() == 1);
  CHECK(r1.fsc.num_nodes() == 3);
  CHECK(r1.trace[0].value > r1.initial_value);
  CHECK(r1.trace[0].improved_nodes > 0);
  const Fsc collapsed = r1.fsc.action_averaged();
  CHECK_NOTHROW(collapsed.validate());
  CHECK(collapsed.action_independent());
  CHECK_THROWS_AS(bounded_policy_iteration(p, Fsc(2, 2, 2)), std::invalid_argument);
}

TEST_CASE("BPI: the last sweep's controller left unevaluated keeps the values it was improved against", "[bpi]") {
  const Pomdp p = domains::tiger();
  const Fsc f = random_fsc(5, 3, 3, 2);
  BpiOptions lazy;
  lazy.reselect_start = false;
  lazy.evaluate_last_sweep = false;
  BpiOptions eager = lazy;
  eager.evaluate_last_sweep = true;
  const BpiResult r = bounded_policy_iteration(p, f, lazy), full = bounded_policy_iteration(p, f, eager);
  REQUIRE(full.trace.at(0).improved_nodes > 0);
  CHECK_FALSE(r.evaluated);
  CHECK(r.fsc == full.fsc);                        // the same controller
  CHECK(r.V == evaluate_fsc(f, p).V);              // the values of the controller passed in
  CHECK(std::isnan(r.value_trace().back()));
  CHECK(full.evaluated);
  CHECK(full.value_trace().back() > full.initial_value);
  // Start reselection needs the new values: the option is then ignored.
  BpiOptions reselect = lazy;
  reselect.reselect_start = true;
  CHECK(bounded_policy_iteration(p, f, reselect).evaluated);
}

namespace {

/// Clp, except that every `every`-th warm solve reports "unbounded" — what Clp's dual simplex
/// sometimes concludes after a bound change on a sampled model — and, with `cold_fails`, so does
/// every solve from scratch.
class FlakyLp : public ClpLpSolver {
 public:
  FlakyLp(int every, bool cold_fails) : every_(every), cold_fails_(cold_fails) {}
  LpSolution solve_loaded(const std::vector<double>& lower, const std::vector<double>& upper) override {
    LpSolution s = ClpLpSolver::solve_loaded(lower, upper);
    if (++calls_ % every_ == 0) s.status = LpStatus::unbounded;
    return s;
  }
  LpSolution solve(const LpProblem& p) override {
    if (!cold_fails_) return ClpLpSolver::solve(p);
    LpSolution s;
    s.status = LpStatus::unbounded;
    return s;
  }

 private:
  int every_, calls_ = 0;
  bool cold_fails_;
};

}  // namespace

TEST_CASE("BPI: a node LP the warm simplex gets wrong is solved again from scratch, or the node is left as it was", "[bpi]") {
  const Pomdp p = domains::tiger();
  BpiOptions opt;
  opt.iterations = 40;
  opt.max_nodes = 8;
  const BpiResult clean = bounded_policy_iteration(p, Fsc(1, 3, 2), opt);
  for (bool column_generation : {true, false}) {
    opt.column_generation = column_generation;
    FlakyLp retried(3, false);
    const BpiResult r = bounded_policy_iteration(p, Fsc(1, 3, 2), opt, &retried);
    int retries = 0;
    for (const BpiIteration& it : r.trace) retries += it.lp_retries;
    CHECK(retries > 0);
    CHECK(r.value_trace().back() == Approx(clean.value_trace().back()).epsilon(0.02));
    FlakyLp broken(3, true);
    const BpiResult kept = bounded_policy_iteration(p, Fsc(1, 3, 2), opt, &broken);
    int failures = 0;
    for (const BpiIteration& it : kept.trace) failures += it.lp_failures;
    CHECK(failures > 0);
    CHECK_NOTHROW(kept.fsc.validate());
    const std::vector<double> trace = kept.value_trace();
    for (std::size_t k = 1; k < trace.size(); ++k) CHECK(trace[k] >= trace[k - 1] - 1e-8);  // still monotone
  }
}
