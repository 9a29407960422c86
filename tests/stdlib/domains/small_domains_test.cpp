// Hand-checked entries of network and shuttle, from their published tables.
#include <catch2/catch.hpp>

#include "domain_test_support.hpp"
#include "stdlib/domains/network.hpp"
#include "stdlib/domains/shuttle.hpp"

using namespace ppi;
using namespace ppi::domain_tests;

TEST_CASE("network: load changes, crash, reboot, sensing and rewards", "[domains]") {
  const Pomdp p = domains::network();
  const int unrestrict = action(p, "unrestrict"), restrict = action(p, "restrict"), reboot = action(p, "reboot");
  CHECK(t(p, unrestrict, state(p, "s000"), state(p, "s000")) == Approx(0.5));  // −2, −1 and 0 clamp to 0
  CHECK(t(p, unrestrict, state(p, "s100"), state(p, "crash")) == Approx(0.5));
  CHECK(t(p, restrict, state(p, "s100"), state(p, "s020")) == Approx(0.1));   // the −4 step
  CHECK(t(p, action(p, "steady"), state(p, "crash"), state(p, "crash")) == 1.0);
  CHECK(t(p, reboot, state(p, "crash"), state(p, "s000")) == 1.0);
  CHECK(o(p, reboot, state(p, "s080"), observation(p, "up")) == Approx(0.7));
  CHECK(o(p, 0, state(p, "crash"), observation(p, "down")) == 1.0);
  CHECK(p.R(state(p, "s100"), unrestrict) == 80.0);
  CHECK(p.R(state(p, "s000"), reboot) == -40.0);
  CHECK(p.R(state(p, "crash"), restrict) == -20.0);
  CHECK(p.start.isApproxToConstant(1.0 / 7));
}

TEST_CASE("shuttle: docking, backing up and the sightings", "[domains]") {
  const Pomdp p = domains::shuttle();
  const int backup = action(p, "backup"), forward = action(p, "go-forward");
  CHECK(t(p, backup, state(p, "back-lrv"), state(p, "docked-lrv")) == Approx(0.7));
  CHECK(p.R(state(p, "back-lrv"), backup) == Approx(7.0));  // +10 on docking, in expectation
  CHECK(t(p, action(p, "turn-around"), state(p, "docked-mrv"), state(p, "front-mrv")) == 1.0);
  CHECK(t(p, forward, state(p, "front-mrv"), state(p, "front-mrv")) == 1.0);
  CHECK(p.R(state(p, "front-mrv"), forward) == -3.0);
  CHECK(o(p, forward, state(p, "space-facing-mrv"), observation(p, "see-lrv")) == Approx(0.7));
  CHECK(p.start[state(p, "docked-mrv")] == 1.0);
}
