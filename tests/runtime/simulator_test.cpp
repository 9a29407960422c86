#include <catch2/catch.hpp>

#include "runtime/evaluation.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

TEST_CASE("the simulator follows T and O", "[simulator]") {
  const Pomdp p = domains::tiger();
  Rng rng = make_rng(5);
  Simulator sim(p, rng);
  int correct = 0, n = 20000, stayed = 0;
  for (int i = 0; i < n; ++i) {
    const int s = sim.state();
    const StepResult r = sim.step(0);
    CHECK(r.reward == -1.0);
    stayed += r.next_state == s;
    correct += r.observation == r.next_state;
  }
  CHECK(stayed == n);
  CHECK(correct / double(n) == Approx(0.85).margin(0.013));  // > 5 sd
}

TEST_CASE("the same seed gives the same trajectory", "[simulator]") {
  const Pomdp p = domains::tiger();
  auto run = [&](std::uint64_t seed) {
    Rng rng = make_rng(seed);
    Simulator sim(p, rng);
    std::vector<int> obs;
    for (int i = 0; i < 50; ++i) obs.push_back(sim.step(i % 3).observation);
    return obs;
  };
  CHECK(run(9) == run(9));
  CHECK(run(9) != run(10));
}

namespace {
struct FixedAction : Controller {
  int action;
  explicit FixedAction(int a) : action(a) {}
  void reset(Rng&) override {}
  int act(Rng&) override { return action; }
  void observe(int, int, Rng&) override {}
};
}  // namespace

TEST_CASE("simulated returns of fixed policies match their exact values", "[evaluation]") {
  const Pomdp p = domains::tiger();
  FixedAction listen(0);
  const SimulatedReturn r = simulate_return(p, listen, 10, 60, 1);
  CHECK(r.mean == Approx(-(1 - std::pow(0.95, 60)) / 0.05));
  CHECK(r.ci95 == Approx(0.0).margin(1e-9));
  CHECK(r.undiscounted_mean == Approx(-60));
  // Always opening the left door: expected reward -45 per step, reset uniformly each time.
  FixedAction open_left(1);
  const SimulatedReturn o = simulate_return(p, open_left, 4000, 40, 2);
  const double exact = -45 * (1 - std::pow(0.95, 40)) / 0.05;
  CHECK(std::abs(o.mean - exact) < 1.5 * o.ci95);  // ~3 sd
  CHECK_THROWS(simulate_return(p, listen, 0, 10, 1));
}
