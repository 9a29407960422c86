// The greedy choice (engine/greedy.hpp): ties within rounding are broken uniformly at random, a
// unique best takes no draw, and the agent's greedy rule inherits it.
#include <catch2/catch.hpp>

#include <array>

#include "engine/greedy.hpp"

using namespace ppi;

TEST_CASE("greedy: ties are broken uniformly at random", "[greedy]") {
  Eigen::VectorXd q(4);
  q << 1.0, 3.0, 3.0 + 1e-12, 3.0;  // three tied within the relative tolerance
  CHECK(greedy_count(q) == 3);
  CHECK(is_greedy(q, 1));
  CHECK_FALSE(is_greedy(q, 0));
  Rng rng = make_rng(5);
  std::array<int, 4> seen{};
  const int draws = 30000;
  for (int i = 0; i < draws; ++i) ++seen[static_cast<std::size_t>(greedy_action(q, rng))];
  CHECK(seen[0] == 0);
  for (int a = 1; a < 4; ++a) CHECK(seen[static_cast<std::size_t>(a)] == Approx(draws / 3.0).margin(4.5 * std::sqrt(draws * 2.0 / 9)));
}

TEST_CASE("greedy: a unique best is taken without a draw", "[greedy]") {
  Eigen::VectorXd q(3);
  q << -2.0, 5.0, 4.999;
  Rng rng = make_rng(6);
  const Rng before = rng;
  CHECK(greedy_action(q, rng) == 1);
  CHECK(rng == before);
  CHECK_THROWS_AS(greedy_action(Eigen::VectorXd(), rng), std::invalid_argument);
}
