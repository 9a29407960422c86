// The coupling factor f_M(π) of approach #3's MH step (inference/coupling.hpp; paper
// Eqs. 9–10): scale 0 is f ≡ 1, exp_value is a·V(π|M), the MH log ratio between two
// hand-built tiger models with hand-computed controller values, smoothed ≤ 0 with 0 at a
// BPI-optimal controller, and counts maximised by π_M itself (Gibbs' inequality).
#include "inference/coupling.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>

#include "inference/planning/bpi.hpp"
#include "inference/planning/fsc_evaluation.hpp"
#include "runtime/fsc.hpp"
#include "runtime/rng.hpp"
#include "stdlib/domains/tiger.hpp"
#include "tests/runtime/random_fsc.hpp"

using namespace ppi;
using namespace ppi::testing;

namespace {

constexpr int kListen = 0, kOpenLeft = 1, kOpenRight = 2;

/// The 1-node controller repeating `action` (tiger: 3 actions, 2 observations).
Fsc always(int action) { return Fsc::deterministic(3, {action}, {{0, 0}}); }

/// Tiger with the tiger behind the left door with probability `left` at the start.
Pomdp tiger_starting(double left) {
  Pomdp p = domains::tiger();
  p.start = Eigen::Vector2d(left, 1 - left);
  p.validate();
  return p;
}

}  // namespace

TEST_CASE("coupling: form names map to the three forms, anything else throws", "[coupling]") {
  CHECK(coupling_form("exp_value") == CouplingForm::exp_value);
  CHECK(coupling_form("smoothed") == CouplingForm::smoothed);
  CHECK(coupling_form("counts") == CouplingForm::counts);
  CHECK_THROWS_AS(coupling_form("delta_plan"), std::invalid_argument);
  CHECK_THROWS_AS(coupling_form(""), std::invalid_argument);
}

TEST_CASE("coupling: scale 0 gives log f = 0 for every form, so MH accepts every proposal", "[coupling]") {
  const Pomdp left = tiger_starting(0.5), skewed = tiger_starting(0.9);
  const BpiOptions bpi;
  for (const Fsc& pi : {always(kListen), always(kOpenLeft), always(kOpenRight)})
    for (CouplingForm form : {CouplingForm::exp_value, CouplingForm::smoothed, CouplingForm::counts}) {
      const double current = coupling_log_factor(form, 0.0, pi, 1, left, bpi);
      const double proposed = coupling_log_factor(form, 0.0, pi, 1, skewed, bpi);
      CHECK(current == 0.0);
      CHECK(proposed == 0.0);
      // log u < log ratio = 0 for every u in [0, 1): accepted.
      CHECK(proposed - current == 0.0);
    }
}

TEST_CASE("coupling: exp_value is exactly scale times the exact controller value", "[coupling]") {
  Rng rng = make_rng(11, {0xc0});
  const Pomdp tiger = domains::tiger();
  for (int trial = 0; trial < 5; ++trial) {
    const Fsc pi = random_fsc(rng, 3, 3, 2, 0.02);
    for (double scale : {1.0, 0.1, 2.5}) {
      INFO("trial " << trial << " scale " << scale);
      CHECK(coupling_log_factor(CouplingForm::exp_value, scale, pi, 3, tiger, BpiOptions{}) == scale * fsc_value(pi, tiger));
    }
  }
  // The analytic tiger.95 values: always-listen −1/(1−γ) = −20,
  // always-open-left (0.5·10 + 0.5·(−100))/(1−γ) = −900.
  CHECK(coupling_log_factor(CouplingForm::exp_value, 1.0, always(kListen), 1, tiger, {}) == Approx(-20.0).epsilon(1e-12));
  CHECK(coupling_log_factor(CouplingForm::exp_value, 1.0, always(kOpenLeft), 1, tiger, {}) == Approx(-900.0).epsilon(1e-12));
  CHECK(coupling_log_factor(CouplingForm::exp_value, 0.5, always(kOpenLeft), 1, tiger, {}) == Approx(-450.0).epsilon(1e-12));
}

TEST_CASE("coupling: the MH log acceptance ratio between two hand-built tiger models", "[coupling]") {
  // M = tiger.95 (b0 uniform), M' = the same with b0 = (0.9, 0.1): the tiger is probably left.
  // Always-open-left in M': the first step pays 0.9·(−100) + 0.1·10 = −89, then the tiger is reset
  // uniformly and the controller is worth −900 from there: V = −89 + 0.95·(−900) = −944.
  // Always-open-right in M': 0.9·10 + 0.1·(−100) = −1 first: V = −1 − 855 = −856.
  // Always-listen costs 1 per step whatever the state: −20 in both.
  const Pomdp M = tiger_starting(0.5), Mp = tiger_starting(0.9);
  const BpiOptions bpi;
  const auto log_ratio = [&](const Fsc& pi, double a, const Pomdp& current, const Pomdp& proposed) {
    return coupling_log_factor(CouplingForm::exp_value, a, pi, 1, proposed, bpi) -
           coupling_log_factor(CouplingForm::exp_value, a, pi, 1, current, bpi);
  };
  // Cross-check the hand values with the exact evaluator first.
  REQUIRE(fsc_value(always(kOpenLeft), Mp) == Approx(-944.0).epsilon(1e-12));
  REQUIRE(fsc_value(always(kOpenRight), Mp) == Approx(-856.0).epsilon(1e-12));
  REQUIRE(fsc_value(always(kListen), Mp) == Approx(-20.0).epsilon(1e-12));

  const double a = 0.5;
  // Opening left: M' is worse for π, the ratio is a·(−944 + 900) = −22: accepted with e^−22.
  CHECK(log_ratio(always(kOpenLeft), a, M, Mp) == Approx(-22.0).epsilon(1e-10));
  // The reverse move is a·44/2 = +22 > 0: always accepted.
  CHECK(log_ratio(always(kOpenLeft), a, Mp, M) == Approx(22.0).epsilon(1e-10));
  // Opening right: M' is better for π: +a·44 = +22.
  CHECK(log_ratio(always(kOpenRight), a, M, Mp) == Approx(22.0).epsilon(1e-10));
  // Listening is worth −20 in both models: the ratio is 0 (up to rounding), i.e. accept.
  CHECK(std::abs(log_ratio(always(kListen), a, M, Mp)) < 1e-9);
  // The ratio scales linearly with the temperature a.
  CHECK(log_ratio(always(kOpenLeft), 10.0, M, Mp) == Approx(-440.0).epsilon(1e-10));
}

TEST_CASE("coupling: smoothed is a negative squared value gap, zero at a BPI-optimal controller", "[coupling]") {
  const Pomdp tiger = domains::tiger();
  const BpiOptions bpi;  // one sweep
  SECTION("always-listen cannot be improved by one node's LP: smoothed = 0") {
    // With one node any mixture with an open action loses 99·c at the tiger's door (§6.2 LP), so
    // BPI leaves the controller as it is.
    const Fsc pi = always(kListen);
    CHECK(coupling_log_factor(CouplingForm::smoothed, 1.0, pi, 1, tiger, bpi) == Approx(0.0).margin(1e-12));
    CHECK(coupling_log_factor(CouplingForm::smoothed, 1.0, pi, 1, tiger, bpi, &pi) == 0.0);
  }
  SECTION("always-open-left improves to always-listen: −a·(−900 − (−20))²") {
    // The node LP at V(·, left) = −955, V(·, right) = −845: listening gains (46.75, 41.25), any
    // weight on open-right loses at the right state, so π_M = always-listen, worth −20.
    const Fsc pi = always(kOpenLeft);
    const Fsc improved = improve_in_model(pi, tiger, bpi).fsc;
    REQUIRE(improved.num_nodes() == 1);
    CHECK(improved.psi()(0, kListen) == Approx(1.0).margin(1e-9));
    CHECK(fsc_value(improved, tiger) == Approx(-20.0).epsilon(1e-9));
    const double a = 1e-3;
    CHECK(coupling_log_factor(CouplingForm::smoothed, a, pi, 1, tiger, bpi) == Approx(-a * 880.0 * 880.0).epsilon(1e-8));
    // Passing π_M gives the same number.
    CHECK(coupling_log_factor(CouplingForm::smoothed, a, pi, 1, tiger, bpi, &improved) ==
          Approx(-a * 880.0 * 880.0).epsilon(1e-8));
  }
  SECTION("random controllers: always ≤ 0") {
    Rng rng = make_rng(12, {0xc1});
    for (int trial = 0; trial < 10; ++trial) {
      const Fsc pi = random_fsc(rng, 2, 3, 2, 0.02);
      const double f = coupling_log_factor(CouplingForm::smoothed, 0.7, pi, 2, tiger, bpi);
      INFO("trial " << trial);
      CHECK(f <= 0.0);
      CHECK(std::isfinite(f));
      // It is −a·(V(π) − V(π_M))² with π_M = improve_in_model (BPI never lowers the value).
      const Fsc improved = improve_in_model(pi, tiger, bpi).fsc;
      const double gap = fsc_value(improved, tiger) - fsc_value(pi, tiger);
      CHECK(gap >= -1e-8);
      CHECK(f == Approx(-0.7 * gap * gap).epsilon(1e-9).margin(1e-9));
    }
  }
}

TEST_CASE("coupling: improve_in_model keeps the node count and does not lower the value", "[coupling]") {
  Rng rng = make_rng(13, {0xc2});
  const Pomdp tiger = domains::tiger();
  BpiOptions bpi;
  bpi.max_nodes = 10;  // improve_in_model must ignore this: no node may be added
  bpi.iterations = 3;
  for (int trial = 0; trial < 5; ++trial) {
    const Fsc pi = random_fsc(rng, 3, 3, 2, 0.02);
    const Fsc improved = improve_in_model(pi, tiger, bpi).fsc;
    INFO("trial " << trial);
    CHECK(improved.num_nodes() == pi.num_nodes());
    CHECK(improved.start() == pi.start());  // no start reselection: node labels and p0 stay aligned
    CHECK(fsc_value(improved, tiger) >= fsc_value(pi, tiger) - 1e-8);
    CHECK_NOTHROW(improved.validate());
  }
}

TEST_CASE("coupling: the improved controller's value on demand is BPI's own evaluation of it", "[coupling]") {
  // improve_in_model leaves π_M unevaluated (the MH step needs only the controller); value_after
  // must give exactly what a BPI run that evaluates its last sweep reports.
  Rng rng = make_rng(15, {0xc4});
  const Pomdp tiger = domains::tiger();
  for (int sweeps : {1, 3}) {
    BpiOptions bpi;
    bpi.iterations = sweeps;
    bpi.reselect_start = false;
    for (int trial = 0; trial < 5; ++trial) {
      const Fsc pi = random_fsc(rng, 3, 3, 2, 0.02);
      const ImprovedPolicy improved = improve_in_model(pi, tiger, bpi);
      const BpiResult reference = bounded_policy_iteration(tiger, pi, bpi);
      INFO("sweeps " << sweeps << " trial " << trial);
      CHECK(improved.value_before == reference.initial_value);
      CHECK(improved.value_after(tiger) == reference.value_trace().back());
      CHECK(improved.value_after(tiger) >= improved.value_before - 1e-9);
    }
  }
  // A controller BPI cannot improve: its value is the one BPI evaluated before its sweep.
  BpiOptions converge;
  converge.iterations = 500;
  converge.reselect_start = false;
  const BpiResult fixed_point = bounded_policy_iteration(tiger, random_fsc(rng, 3, 3, 2, 0.02), converge);
  REQUIRE(fixed_point.converged);
  const ImprovedPolicy again = improve_in_model(fixed_point.fsc, tiger, BpiOptions{});
  CHECK(again.known_value.has_value());
  CHECK(again.value_after(tiger) == again.value_before);
}

TEST_CASE("coupling: counts is maximised by the improved controller itself (Gibbs' inequality)", "[coupling]") {
  Rng rng = make_rng(14, {0xc3});
  const Pomdp tiger = domains::tiger();
  const BpiOptions bpi;
  const int N = 3, K = 3;
  for (int target_trial = 0; target_trial < 3; ++target_trial) {
    const Fsc improved = random_fsc(rng, N, 3, 2, 0.02);
    const double best = coupling_log_factor(CouplingForm::counts, 1.0, improved, K, tiger, bpi, &improved);
    REQUIRE(std::isfinite(best));
    REQUIRE(best < 0);
    for (int trial = 0; trial < 100; ++trial) {
      const Fsc other = random_fsc(rng, N, 3, 2, 0.02);
      const double f = coupling_log_factor(CouplingForm::counts, 1.0, other, K, tiger, bpi, &improved);
      INFO("target " << target_trial << " trial " << trial);
      CHECK(f <= best + 1e-12);
    }
    // A controller a little off the target in one ψ row is (strictly) worse.
    Fsc near = improved;
    near.psi().row(0) = 0.9 * improved.psi().row(0) + 0.1 * Eigen::RowVector3d(1, 0, 0);
    CHECK(coupling_log_factor(CouplingForm::counts, 1.0, near, K, tiger, bpi, &improved) < best);
    // Scale is a plain factor.
    CHECK(coupling_log_factor(CouplingForm::counts, 2.5, improved, K, tiger, bpi, &improved) == Approx(2.5 * best).epsilon(1e-12));
  }
}

TEST_CASE("coupling: counts ignores the aggregate node and its explicit value is hand-checkable", "[coupling]") {
  const Pomdp tiger = domains::tiger();
  const BpiOptions bpi;
  // Two nodes, node 1 the aggregate (K = 1). Target ψ(·|0) = (0.5, 0.25, 0.25); η̃ from node 0 is
  // (0.5, 0.5) for both observations, so the counts term of node 0 is
  // Σ ψ_M log ψ + Σ_o Σ_n' η̃_M log η̃ with the policy's own ψ and η.
  Fsc target(2, 3, 2);
  target.psi().row(0) << 0.5, 0.25, 0.25;
  Fsc pi(2, 3, 2);  // uniform everywhere
  const double expected = std::log(1.0 / 3) + 2 * std::log(0.5);  // Σ_a ψ_M(a)·log(1/3) + 2·Σ_n' 0.5·log 0.5
  CHECK(coupling_log_factor(CouplingForm::counts, 1.0, pi, 1, tiger, bpi, &target) == Approx(expected).epsilon(1e-12));
  // Changing the aggregate node (index K = 1) of either controller changes nothing.
  Fsc pi2 = pi;
  pi2.psi().row(1) << 0.9, 0.05, 0.05;
  for (int a = 0; a < 3; ++a)
    for (int o = 0; o < 2; ++o) pi2.eta(a, o).row(1) << 0.1, 0.9;
  Fsc target2 = target;
  target2.psi().row(1) << 0.0, 0.0, 1.0;
  CHECK(coupling_log_factor(CouplingForm::counts, 1.0, pi2, 1, tiger, bpi, &target2) == Approx(expected).epsilon(1e-12));
  // With K = 2 the second node counts: the sum changes.
  CHECK(coupling_log_factor(CouplingForm::counts, 1.0, pi2, 2, tiger, bpi, &target2) != Approx(expected).epsilon(1e-6));
  // K = 0: nothing is counted.
  CHECK(coupling_log_factor(CouplingForm::counts, 1.0, pi2, 0, tiger, bpi, &target2) == 0.0);
}

TEST_CASE("coupling: a zero policy entry under a positive count gives a very low, finite factor", "[coupling]") {
  const Pomdp tiger = domains::tiger();
  Fsc target(1, 3, 2);  // uniform ψ: every action counted
  Fsc pi = always(kListen);
  const double f = coupling_log_factor(CouplingForm::counts, 1.0, pi, 1, tiger, BpiOptions{}, &target);
  CHECK(std::isfinite(f));
  // Two thirds of the counts sit on actions π never takes: far below any controller with positive
  // entries (the uniform one scores log(1/3) ≈ −1.1 here).
  CHECK(f < -100);
  CHECK(f < coupling_log_factor(CouplingForm::counts, 1.0, target, 1, tiger, BpiOptions{}, &target) - 100);
}

TEST_CASE("coupling: bad arguments throw", "[coupling]") {
  const Pomdp tiger = domains::tiger();
  const BpiOptions bpi;
  const Fsc pi(2, 3, 2), one(1, 3, 2), three(3, 3, 2);
  SECTION("a node-count mismatch between π and π_M") {
    CHECK_THROWS_AS(coupling_log_factor(CouplingForm::counts, 1.0, pi, 2, tiger, bpi, &one), std::invalid_argument);
    CHECK_THROWS_AS(coupling_log_factor(CouplingForm::counts, 1.0, pi, 2, tiger, bpi, &three), std::invalid_argument);
    CHECK_THROWS_AS(coupling_log_factor(CouplingForm::smoothed, 1.0, pi, 2, tiger, bpi, &three), std::invalid_argument);
  }
  SECTION("a negative or non-finite scale") {
    CHECK_THROWS_AS(coupling_log_factor(CouplingForm::exp_value, -1.0, pi, 2, tiger, bpi), std::invalid_argument);
    CHECK_THROWS_AS(coupling_log_factor(CouplingForm::exp_value, std::nan(""), pi, 2, tiger, bpi), std::invalid_argument);
    CHECK_THROWS_AS(coupling_log_factor(CouplingForm::exp_value, HUGE_VAL, pi, 2, tiger, bpi), std::invalid_argument);
  }
  SECTION("more instantiated nodes than the controller has") {
    CHECK_THROWS_AS(coupling_log_factor(CouplingForm::counts, 1.0, pi, 3, tiger, bpi, &pi), std::invalid_argument);
    CHECK_THROWS_AS(coupling_log_factor(CouplingForm::counts, 1.0, pi, -1, tiger, bpi, &pi), std::invalid_argument);
  }
}
