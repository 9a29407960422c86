#include <catch2/catch.hpp>

#include "inference/planning/belief_set.hpp"
#include "planning_fixtures.hpp"
#include "runtime/diagnostic.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;
using ppi::testing::random_pomdp;

TEST_CASE("Belief expansion: b0 first, probability vectors, at least 0.05 apart (C6)", "[planning][pbvi]") {
  const Pomdp m = random_pomdp(4, 10, 3, 4, 0.5);
  Rng rng = make_rng(1);
  BeliefExpansionOptions o;
  o.max_beliefs = 120;
  const BeliefSet B = expand_beliefs(m, o, rng);
  REQUIRE(!B.empty());
  CHECK(static_cast<int>(B.size()) <= o.max_beliefs);
  CHECK(B[0] == m.start);
  for (std::size_t i = 0; i < B.size(); ++i) {
    CHECK(B[i].sum() == Approx(1).margin(1e-12));
    CHECK(B[i].minCoeff() >= 0);
    for (std::size_t j = 0; j < i; ++j) CHECK((B[i] - B[j]).lpNorm<1>() >= o.min_distance - 1e-12);
  }
}

TEST_CASE("Belief expansion is reproducible and fills the cap on a rich model", "[planning][pbvi]") {
  const Pomdp m = random_pomdp(6, 12, 3, 5, 0.2);
  BeliefExpansionOptions o;
  o.max_beliefs = 200;
  Rng r1 = make_rng(3), r2 = make_rng(3), r3 = make_rng(4);
  const BeliefSet a = expand_beliefs(m, o, r1), b = expand_beliefs(m, o, r2), c = expand_beliefs(m, o, r3);
  CHECK(a == b);
  CHECK(a.size() == 200);
  CHECK(a != c);
}

TEST_CASE("Belief expansion stops after stagnant rounds on tiger", "[planning][pbvi]") {
  const Pomdp tiger = domains::tiger();
  Rng rng = make_rng(0);
  const BeliefSet B = expand_beliefs(tiger, BeliefExpansionOptions{}, rng);
  // Listening walks 0.5 → 0.85 → 0.97 → ...; beyond a few steps the posteriors are < 0.05 apart.
  CHECK(B.size() >= 5);
  CHECK(B.size() < 20);
}

TEST_CASE("Belief expansion options are validated", "[planning][pbvi]") {
  const Pomdp tiger = domains::tiger();
  Rng rng = make_rng(0);
  BeliefExpansionOptions o;
  o.max_beliefs = 0;
  CHECK_THROWS_AS(expand_beliefs(tiger, o, rng), UsageError);
  o = {};
  o.min_distance = -0.1;
  CHECK_THROWS_AS(expand_beliefs(tiger, o, rng), UsageError);
  o = {};
  o.max_stagnant_rounds = 0;
  CHECK_THROWS_AS(expand_beliefs(tiger, o, rng), UsageError);
}

TEST_CASE("L1 distance to a set", "[planning][pbvi]") {
  const BeliefSet B{Eigen::Vector2d(1, 0), Eigen::Vector2d(0.5, 0.5)};
  CHECK(l1_distance_to_set(B, Eigen::Vector2d(0.25, 0.75)) == Approx(0.5));
  CHECK(std::isinf(l1_distance_to_set({}, Eigen::Vector2d(0.25, 0.75))));
}
