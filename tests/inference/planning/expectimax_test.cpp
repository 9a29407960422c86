#include <catch2/catch.hpp>

#include "inference/planning/expectimax.hpp"
#include "runtime/belief.hpp"
#include "runtime/diagnostic.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

TEST_CASE("Expectimax on tiger: small horizons by hand", "[planning][pbvi]") {
  const Pomdp tiger = domains::tiger();
  const Eigen::VectorXd b0 = tiger.start;
  CHECK(expectimax_value(tiger, b0, 0) == 0);
  CHECK(expectimax_value(tiger, b0, 1) == Approx(-1));  // listen beats opening (−45)
  // h = 2 at b = ½: listen then (open −45 at the posterior 0.85 → 0.85·10 − 0.15·100 = −6.5, or
  // listen −1): −1 + 0.95·(−1) = −1.95.
  CHECK(expectimax_value(tiger, b0, 2) == Approx(-1.95));
  // At b = (1, 0) opening right pays 10 immediately.
  const Eigen::Vector2d left(1, 0);
  CHECK(expectimax_value(tiger, left, 1) == Approx(10));
  const Eigen::VectorXd q = expectimax_q_values(tiger, b0, 1);
  CHECK(q[0] == Approx(-1));
  CHECK(q[1] == Approx(-45));
  CHECK(q[2] == Approx(-45));
}

TEST_CASE("Expectimax Q and value agree on tiger", "[planning][pbvi]") {
  const Pomdp tiger = domains::tiger();
  for (int h = 1; h <= 6; ++h) {
    const double v = expectimax_value(tiger, tiger.start, h);
    CHECK(expectimax_q_values(tiger, tiger.start, h).maxCoeff() == Approx(v).margin(1e-12));
  }
  // Finite-horizon values need not grow with h (h = 3 can open a door, h = 4 pays for more
  // listening first); they do stay below the infinite-horizon optimum 19.37 plus the tail bound.
  CHECK(expectimax_value(tiger, tiger.start, 6) < 19.3715);
}

TEST_CASE("Reachable beliefs of tiger", "[planning][pbvi]") {
  const Pomdp tiger = domains::tiger();
  const auto r0 = reachable_beliefs(tiger, tiger.start, 0);
  REQUIRE(r0.size() == 1);
  // One step: listen gives 0.85 / 0.15; opening resets to ½ (already known).
  const auto r1 = reachable_beliefs(tiger, tiger.start, 1);
  CHECK(r1.size() == 3);
  // Each further step adds the two next listen posteriors: 2h + 1 beliefs.
  for (int h = 2; h <= 5; ++h) CHECK(reachable_beliefs(tiger, tiger.start, h).size() == static_cast<std::size_t>(2 * h + 1));
  for (const auto& b : reachable_beliefs(tiger, tiger.start, 4)) {
    CHECK(b.sum() == Approx(1));
    CHECK(b.minCoeff() >= 0);
  }
  CHECK_THROWS_AS(reachable_beliefs(tiger, tiger.start, -1), UsageError);
  CHECK_THROWS_AS(expectimax_value(tiger, tiger.start, -1), UsageError);
  CHECK_THROWS_AS(expectimax_q_values(tiger, tiger.start, 0), UsageError);
}
