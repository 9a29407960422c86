#include <catch2/catch.hpp>

#include "domain_test_support.hpp"
#include "stdlib/domains/beach.hpp"
#include "stdlib/domains/follow.hpp"

using namespace ppi;
using namespace ppi::domain_tests;

TEST_CASE("follow: action plus person move, losing the person, noisy direction", "[domains]") {
  const Pomdp p = domains::follow();
  const int none = action(p, "none"), east = action(p, "E");
  const int centre = state(p, "x3y3");
  CHECK(t(p, none, centre, centre) == Approx(0.3));
  CHECK(t(p, none, centre, state(p, "x3y2")) == Approx(0.4));  // the person's "N" move
  CHECK(t(p, east, centre, state(p, "x4y3")) == Approx(0.3));
  CHECK(t(p, east, centre, state(p, "x3y3")) == Approx(0.05));  // E then W: back to the centre
  // From the corner (1,1), N and W person moves leave the window.
  CHECK(t(p, none, state(p, "x1y1"), state(p, "lost")) == Approx(0.45));
  CHECK(t(p, action(p, "W"), state(p, "lost"), state(p, "x1y1")) == 1.0);
  CHECK(o(p, none, centre, observation(p, "same")) == Approx(0.8));
  CHECK(o(p, none, centre, observation(p, "out")) == Approx(0.2));
  CHECK(o(p, none, state(p, "x1y1"), observation(p, "W")) == Approx(0.8));   // tie → east/west
  CHECK(o(p, none, state(p, "x2y5"), observation(p, "S")) == Approx(0.8));
  CHECK(o(p, none, state(p, "lost"), observation(p, "out")) == 1.0);
  CHECK(p.R(centre, none) == 10.0);
  CHECK(p.R(state(p, "x2y4"), none) == 0.0);
  CHECK(p.R(state(p, "x5y3"), none) == -1.0);
  CHECK(p.R(state(p, "lost"), none) == -20.0);
  CHECK(p.start[state(p, "x1y1")] == 1.0);
}

TEST_CASE("beach: the ball drifts on a torus, the view follows the agent", "[domains]") {
  const Pomdp p = domains::beach();
  const int stay = action(p, "aX"), left = action(p, "aL");
  CHECK(state(p, "S33U") == 4 * (5 * 2 + 2) + 0);
  CHECK(p.start[state(p, "S33U")] == 1.0);
  CHECK(t(p, stay, state(p, "S33U"), state(p, "S32U")) == Approx(0.925));
  CHECK(t(p, stay, state(p, "S33U"), state(p, "S43R")) == Approx(0.025));
  CHECK(t(p, left, state(p, "S33U"), state(p, "S42U")) == Approx(0.925));  // agent left → ball right
  CHECK(t(p, stay, state(p, "S11U"), state(p, "S15U")) == Approx(0.925));  // wraps around
  CHECK(o(p, stay, state(p, "S33L"), observation(p, "B")) == 1.0);
  CHECK(o(p, stay, state(p, "S34L"), observation(p, "b")) == 1.0);
  CHECK(p.R(state(p, "S33D"), left) == 1.0);
  CHECK(p.R(state(p, "S23D"), left) == 0.0);
}
