#include "inference/planning/fsc_evaluation.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "runtime/evaluation.hpp"
#include "runtime/fsc.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/domains/tiger.hpp"
#include "tests/runtime/random_fsc.hpp"

using namespace ppi;
using namespace ppi::testing;

namespace {

// A random POMDP: `succ` successor states per (s, a), `obs` possible observations per state.
Pomdp random_pomdp(std::uint64_t seed, int S, int A, int Z, int succ, int obs, double discount = 0.9) {
  Rng rng = make_rng(seed);
  Pomdp p;
  p.state_names = numbered_names("s", S);
  p.action_names = numbered_names("a", A);
  p.observation_names = numbered_names("o", Z);
  p.discount = discount;
  for (int a = 0; a < A; ++a) {
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(S, S), O = Eigen::MatrixXd::Zero(S, Z);
    for (int s = 0; s < S; ++s) {
      for (int k = 0; k < succ; ++k) T(s, static_cast<int>(uniform01(rng) * S)) += 0.1 + uniform01(rng);
      for (int k = 0; k < obs; ++k) O(s, static_cast<int>(uniform01(rng) * Z)) += 0.1 + uniform01(rng);
      T.row(s) /= T.row(s).sum();
      O.row(s) /= O.row(s).sum();
    }
    p.T.push_back(sparse_rows(T));
    p.O.push_back(sparse_cols(O));
  }
  p.R = Eigen::MatrixXd::NullaryExpr(S, A, [&] { return std::round(10 * (uniform01(rng) - 0.5)); });
  p.start = random_distribution_with_zeros(rng, S, 0.0);
  p.validate();
  return p;
}

// Tiger actions: 0 listen, 1 open-left, 2 open-right; observations: 0 hear-left, 1 hear-right.
// Listen until the growl count differs by 2, then open the other door: nodes 0 (difference 0),
// 1 (one more left), 2 (one more right) listen; 3 opens right, 4 opens left; both go back to 0.
Fsc tiger_count_to_two() { return Fsc::deterministic(3, {0, 0, 0, 2, 1}, {{1, 2}, {3, 0}, {0, 4}, {0, 0}, {0, 0}}); }

// |MC − exact| within 3 standard errors plus the truncation bound γ^H max|V|.
void check_against_monte_carlo(const Pomdp& p, const Fsc& f, int episodes, int steps, std::uint64_t seed) {
  const FscEvaluation ev = evaluate_fsc(f, p);
  const double exact = fsc_start_value(f, p, ev.V);
  FscController c(f);
  const SimulatedReturn mc = simulate_return(p, c, episodes, steps, seed);
  const double se = mc.ci95 / 1.96;
  const double truncation = std::pow(p.discount, steps) * ev.V.cwiseAbs().maxCoeff();
  INFO("exact " << exact << ", Monte Carlo " << mc.mean << " ± " << se << " (se), seed " << seed);
  CHECK(std::abs(mc.mean - exact) <= 3 * se + truncation);
}

}  // namespace

TEST_CASE("FSC evaluation: one node, one state gives R/(1-γ)", "[fsc]") {
  Pomdp p;
  p.state_names = {"s"};
  p.action_names = {"a", "b"};
  p.observation_names = {"o"};
  p.discount = 0.9;
  p.T = {sparse_rows(Eigen::MatrixXd::Ones(1, 1)), sparse_rows(Eigen::MatrixXd::Ones(1, 1))};
  p.O = {sparse_cols(Eigen::MatrixXd::Ones(1, 1)), sparse_cols(Eigen::MatrixXd::Ones(1, 1))};
  p.R.resize(1, 2);
  p.R << 3, -1;
  p.start = Eigen::VectorXd::Ones(1);
  p.validate();
  Fsc f(1, 2, 1);
  f.psi() << 0.6, 0.4;
  for (FscSolver s : {FscSolver::dense_lu, FscSolver::sparse_lu, FscSolver::bicgstab, FscSolver::gauss_seidel}) {
    FscEvaluationOptions opt;
    opt.solver = s;
    const FscEvaluation ev = evaluate_fsc(f, p, opt);
    INFO(to_string(s));
    CHECK(ev.V(0, 0) == Approx((0.6 * 3 - 0.4) / 0.1).epsilon(1e-10));
    CHECK(fsc_start_value(f, p, ev.V) == Approx(14.0).epsilon(1e-10));
  }
}

TEST_CASE("FSC evaluation: analytic tiger.95 controllers", "[fsc]") {
  const Pomdp p = domains::tiger();
  const Fsc listen = Fsc::deterministic(3, {0}, {{0, 0}});
  CHECK(fsc_value(listen, p) == Approx(-20.0).epsilon(1e-12));
  const Fsc open_left = Fsc::deterministic(3, {1}, {{0, 0}});
  const FscEvaluation ev = evaluate_fsc(open_left, p);
  CHECK(fsc_start_value(open_left, p, ev.V) == Approx(-900.0).epsilon(1e-12));
  CHECK(ev.V(0, 0) == Approx(-100 + 0.95 * -900).epsilon(1e-12));  // tiger behind the left door
  CHECK(ev.residual < 1e-9);
  CHECK(ev.solver == FscSolver::dense_lu);
}

TEST_CASE("FSC evaluation: the listen-until-two tiger controller matches Monte Carlo and is optimal", "[fsc]") {
  const Pomdp p = domains::tiger();
  const Fsc f = tiger_count_to_two();
  const double v = fsc_value(f, p);
  // This deterministic policy is the optimal tiger.95 policy: V*(b0) = 19.3714 (reference-values.md).
  CHECK(v == Approx(19.3714).margin(1e-4));
  check_against_monte_carlo(p, f, 20000, 300, 7);
}

TEST_CASE("FSC evaluation: a random FSC on a random POMDP matches Monte Carlo", "[fsc]") {
  const Pomdp p = random_pomdp(3, 6, 3, 3, 2, 2, 0.9);
  const Fsc f = random_fsc_with_zeros(4, 4, 3, 3, 0.3);
  check_against_monte_carlo(p, f, 20000, 200, 8);
}

TEST_CASE("FSC evaluation: P is stochastic and every solver agrees", "[fsc]") {
  const Pomdp p = random_pomdp(5, 12, 3, 4, 3, 2, 0.95);
  const Fsc f = random_fsc_with_zeros(6, 9, 3, 4, 0.5);
  const FscLinearSystem sys = fsc_linear_system(f, p);
  REQUIRE(sys.P.rows() == 9 * 12);
  const Eigen::VectorXd sums = sys.P * Eigen::VectorXd::Ones(sys.P.cols());
  CHECK((sums.array() - 1.0).abs().maxCoeff() < 1e-12);
  CHECK(sys.P.coeffs().minCoeff() >= 0.0);

  FscEvaluationOptions dense;
  dense.solver = FscSolver::dense_lu;
  const Eigen::MatrixXd ref = evaluate_fsc(f, p, dense).V;
  for (FscSolver s : {FscSolver::sparse_lu, FscSolver::bicgstab, FscSolver::gauss_seidel, FscSolver::automatic}) {
    FscEvaluationOptions opt;
    opt.solver = s;
    const FscEvaluation ev = evaluate_fsc(f, p, opt);
    INFO(to_string(s) << " used " << to_string(ev.solver) << ", residual " << ev.residual);
    CHECK((ev.V - ref).cwiseAbs().maxCoeff() < 1e-8);
    CHECK(ev.residual <= 1e-12 * 5 / 0.05 + 1e-15);
  }
  // A warm start from the answer converges immediately.
  FscEvaluationOptions warm;
  warm.solver = FscSolver::gauss_seidel;
  warm.warm_start = ref;
  CHECK(evaluate_fsc(f, p, warm).iterations <= 2);
}

TEST_CASE("FSC evaluation: errors for mismatched shapes and an undiscounted model", "[fsc]") {
  Pomdp p = domains::tiger();
  CHECK_THROWS_AS(evaluate_fsc(Fsc(2, 2, 2), p), std::invalid_argument);
  Fsc bad(2, 3, 2);
  bad.psi()(0, 0) = 5;
  CHECK_THROWS_AS(evaluate_fsc(bad, p), std::invalid_argument);
  p.discount = 1.0;
  CHECK_THROWS_WITH(evaluate_fsc(Fsc(1, 3, 2), p), Catch::Contains("discount in [0, 1)"));
  CHECK_THROWS_AS(fsc_start_value(Fsc(2, 3, 2), p, Eigen::MatrixXd::Zero(3, 2)), std::invalid_argument);
}

// Speed is measured by bench/bench_fsc, never asserted here: these check the large solver path.
TEST_CASE("FSC evaluation: 50 nodes on a hallway-sized problem (3000 unknowns)", "[fsc]") {
  // Hallway's shape: 60 states, 5 actions, 21 observations, a few successors and observations each.
  const Pomdp p = random_pomdp(9, 60, 5, 21, 3, 2, 0.95);
  const Fsc f = random_fsc_with_zeros(10, 50, 5, 21, 0.9);  // sparse η, as BPI and the iFSC sampler produce
  const FscEvaluation ev = evaluate_fsc(f, p);
  INFO("solver " << to_string(ev.solver) << ", nnz(factors of P) " << ev.nonzeros);
  FscEvaluationOptions gs;
  gs.solver = FscSolver::gauss_seidel;
  CHECK((evaluate_fsc(f, p, gs).V - ev.V).cwiseAbs().maxCoeff() < 1e-8);
}

TEST_CASE("FSC evaluation: a 50-node controller on hallway.POMDP", "[fsc]") {
  const Pomdp p = read_cassandra_file(std::string(PPI_PROBLEMS_DIR) + "/hallway.POMDP");
  REQUIRE(p.num_states() * 50 == 3000);
  for (double zero_probability : {0.95, 0.0}) {  // sparse and dense η
    const Fsc f = random_fsc_with_zeros(12, 50, p.num_actions(), p.num_observations(), zero_probability);
    const FscEvaluation ev = evaluate_fsc(f, p);
    INFO("η zero probability " << zero_probability << ": " << to_string(ev.solver) << ", " << ev.iterations
                               << " iterations");
    CHECK(ev.solver == FscSolver::bicgstab);
    FscEvaluationOptions gs;
    gs.solver = FscSolver::gauss_seidel;
    CHECK((evaluate_fsc(f, p, gs).V - ev.V).cwiseAbs().maxCoeff() < 1e-9);
  }
}

TEST_CASE("FSC evaluation agrees with 10^5 Monte Carlo episodes", "[fsc][slow]") {
  check_against_monte_carlo(domains::tiger(), tiger_count_to_two(), 100000, 300, 31);
  check_against_monte_carlo(random_pomdp(13, 8, 3, 4, 3, 2, 0.95), random_fsc_with_zeros(14, 6, 3, 4, 0.4), 100000, 400, 32);
}
