#include <catch2/catch.hpp>

#include <set>

#include "domain_test_support.hpp"
#include "stdlib/domains/gridworld.hpp"
#include "stdlib/domains/multicolored_gridworld.hpp"

using namespace ppi;
using namespace ppi::domain_tests;

TEST_CASE("gridworld: noisy moves, the obstacle, walls, rewards and the terminal state", "[domains]") {
  const Pomdp p = domains::gridworld();
  const int east = action(p, "east"), south = action(p, "south");
  const int start = state(p, "x1y1");
  CHECK(p.start[start] == 1.0);
  CHECK(t(p, east, start, state(p, "x2y1")) == Approx(0.8));
  CHECK(t(p, east, start, state(p, "x1y2")) == Approx(0.1));  // slipped south
  CHECK(t(p, east, start, start) == Approx(0.1));             // slipped north into the wall
  CHECK(t(p, south, state(p, "x2y1"), state(p, "x2y1")) == Approx(0.8));  // (2,2) is the obstacle
  CHECK(t(p, east, state(p, "x2y2"), state(p, "x2y2")) == 1.0);
  // (1,1): north and west are walls, east is open, south is open → 2 + 8.
  CHECK(o(p, east, start, observation(p, "walls-NW")) == 1.0);
  CHECK(observation(p, "walls-NW") == 10);
  // (2,1): the obstacle below → south blocked, plus north.
  CHECK(o(p, east, state(p, "x2y1"), observation(p, "walls-NS")) == 1.0);
  CHECK(p.R(state(p, "x5y5"), east) == 50.0);
  CHECK(p.R(state(p, "x3y3"), south) == -20.0);
  CHECK(p.R(state(p, "x1y5"), south) == -20.0);
  CHECK(p.R(start, south) == -1.0);
  CHECK(t(p, south, state(p, "x5y5"), state(p, "done")) == 1.0);
  CHECK(t(p, east, state(p, "done"), state(p, "done")) == 1.0);
  CHECK(p.R(state(p, "done"), east) == 0.0);
  CHECK(o(p, east, state(p, "done"), observation(p, "walls-ES")) == 1.0);

  const Pomdp m = domains::gridworld(domains::GridworldVariant::kMatlab25);
  CHECK(m.num_states() == 25);
  CHECK(t(m, east, state(m, "x5y5"), state(m, "x5y5")) == Approx(0.9));  // the goal moves like any cell
}

TEST_CASE("multicolored gridworld: walls times colour, no obstacle", "[domains]") {
  const Pomdp p = domains::multicolored_gridworld();
  const int east = action(p, "east"), north = action(p, "north");
  CHECK(t(p, action(p, "south"), state(p, "x2y1"), state(p, "x2y2")) == Approx(0.8));
  // Cell (2,3): colour ((2−1) + 2·(3−1)) mod 4 = 1, no walls.
  CHECK(o(p, north, state(p, "x2y3"), observation(p, "walls-none-c1")) == 1.0);
  CHECK(o(p, east, state(p, "x1y1"), observation(p, "walls-NW-c0")) == 1.0);
  CHECK(observation(p, "walls-NW-c0") == 4 * 10);
  // Neighbouring cells never share a colour; all four colours occur.
  std::set<int> colours;
  for (int y = 1; y <= 5; ++y)
    for (int x = 1; x <= 5; ++x) {
      const int colour = ((x - 1) + 2 * (y - 1)) % 4;
      colours.insert(colour);
      if (x < 5) CHECK(colour != (x + 2 * (y - 1)) % 4);
      if (y < 5) CHECK(colour != ((x - 1) + 2 * y) % 4);
    }
  CHECK(colours.size() == 4);

  const Pomdp by_action = domains::multicolored_gridworld(5, domains::ColourMode::kAction);
  CHECK(o(by_action, north, state(by_action, "x2y3"), observation(by_action, "walls-none-c3")) == 1.0);
  const Pomdp random = domains::multicolored_gridworld(5, domains::ColourMode::kRandom);
  CHECK(o(random, north, state(random, "x2y3"), observation(random, "walls-none-c2")) == Approx(0.25));
}

// The paper: "go east until the agent hits a wall, then go south". In the fully observed MDP that
// holds from the start and down the east wall; at (4,1) going south first is marginally better
// (Q 30.00 vs 29.93: a south move can slip east, an east move only into the north wall).
TEST_CASE("multicolored gridworld: the fully observed optimum goes east, then down the east wall", "[domains]") {
  const Pomdp p = domains::multicolored_gridworld();
  const int S = p.num_states(), A = p.num_actions();
  Eigen::VectorXd v = Eigen::VectorXd::Zero(S);
  Eigen::MatrixXd q(S, A);
  for (int iteration = 0; iteration < 2000; ++iteration) {
    for (int a = 0; a < A; ++a) q.col(a) = p.R.col(a) + p.discount * (p.T[a] * v);
    v = q.rowwise().maxCoeff();
  }
  auto best = [&](const std::string& cell) {
    Eigen::Index a;
    q.row(state(p, cell)).maxCoeff(&a);
    return p.action_names[static_cast<std::size_t>(a)];
  };
  for (const char* cell : {"x1y1", "x2y1", "x3y1"}) CHECK(best(cell) == "east");
  for (const char* cell : {"x5y1", "x5y2", "x5y3", "x5y4"}) CHECK(best(cell) == "south");
}
