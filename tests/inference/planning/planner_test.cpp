// Planner::plan() (inference/planning/planner.hpp): one planner on its own, as `ppi solve` and an
// expert's `optimal(planner = ...)` use it.
#include "inference/planning/planner.hpp"

#include <catch2/catch.hpp>

#include "runtime/diagnostic.hpp"
#include "runtime/evaluation.hpp"
#include "stdlib/domains/shuttle.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

TEST_CASE("plan: BPI starts from PBVI's policy graph unless told to start blind", "[planner][planning]") {
  const Pomdp shuttle = domains::shuttle();
  BpiOptions o = default_bpi_options();
  o.iterations = 1;
  const PlannedPolicy from_pbvi = BpiPlanner(o).plan(shuttle, 0);
  CHECK(from_pbvi.details["start"]["controller"] == "pbvi");
  CHECK(from_pbvi.details["start"]["value"].get<double>() == Approx(32.8897).margin(1e-3));
  CHECK(from_pbvi.value >= from_pbvi.details["start"]["value"].get<double>() - 1e-9);
  auto controller = from_pbvi.make_controller();
  CHECK(simulate_return(shuttle, *controller, 2000, 100, 7).mean > 31.5);

  // From one blind node BPI stays there on shuttle (the reason for the default).
  const PlannedPolicy blind = BpiPlanner(o, BpiStart::blind).plan(shuttle, 0);
  CHECK(blind.details["start"]["controller"] == "blind");
  CHECK(blind.value < 1.0);
}

TEST_CASE("plan: PBVI's value is labelled the backups-step value it is", "[planner][planning]") {
  PbviOptions o;
  o.backups = 25;
  const Pomdp tiger = domains::tiger();
  const PlannedPolicy p = PbviPlanner(o).plan(tiger, 0);
  CHECK(p.value_kind == "25-step value");
  CHECK(p.value == Approx(13.4146).margin(1e-3));  // V* = 19.37: a 25-step value, not a bound on the return
}
