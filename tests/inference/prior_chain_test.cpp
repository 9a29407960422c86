// Warm starts (inference/prior_chain.hpp): a chain snapshot continued on more data, by the beam
// sampler and the weak-limit sampler alike.
#include "inference/prior_chain.hpp"

#include <catch2/catch.hpp>

#include "inference/finite_gibbs.hpp"
#include "inference/ipomdp_posterior.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

namespace {

/// Random-policy tiger histories as world-model data.
IohmmData tiger_data(int episodes, std::uint64_t seed) {
  const Pomdp tiger = domains::tiger();
  Dataset data;
  for (int e = 0; e < episodes; ++e) {
    Rng rng = make_rng(seed, {static_cast<std::uint64_t>(e)});
    Simulator sim(tiger, rng);
    History h;
    for (int t = 0; t < 10; ++t) {
      const int a = static_cast<int>(uniform01(rng) * 3) % 3;
      const StepResult r = sim.step(a);
      h.steps.push_back({a, r.observation, r.reward});
    }
    data.histories.push_back(std::move(h));
  }
  const IpomdpProblem problem = IpomdpProblem::from_domain(tiger);
  return world_model_data(data, problem.num_actions, problem.num_observations, problem.rewards);
}

void check_resume(const PriorKernel& kernel) {
  const IohmmData few = tiger_data(10, 3), more = tiger_data(20, 3);  // `few` is a prefix of `more`
  Rng rng = make_rng(5);
  auto chain = kernel.start(few, rng);
  for (int i = 0; i < 30; ++i) chain->sweep(rng);
  const auto snap = chain->snapshot();
  REQUIRE(snap.has_value());
  // continue_states keeps every old label and draws the new positions inside the K states.
  const auto states = continue_states(more, *snap, rng);
  REQUIRE(states.size() == more.episodes.size());
  for (std::size_t e = 0; e < states.size(); ++e) {
    CHECK(static_cast<int>(states[e].size()) == more.episodes[e].num_states(more.spec));
    if (e < snap->states.size()) CHECK(std::equal(snap->states[e].begin(), snap->states[e].end(), states[e].begin()));
    for (int k : states[e]) CHECK((k >= 0 && k < snap->params.K));
  }
  auto resumed = kernel.resume(more, *snap, rng);
  const auto start = resumed->snapshot();
  REQUIRE(start.has_value());
  CHECK(start->params.K == snap->params.K);
  CHECK(start->params.alpha0 == snap->params.alpha0);
  CHECK((start->params.transitions[0] - snap->params.transitions[0]).cwiseAbs().maxCoeff() == 0);
  CHECK(start->states.front() == snap->states.front());
  for (int i = 0; i < 5; ++i) resumed->sweep(rng);
  resumed->parameters().check(more.spec);
}

}  // namespace

TEST_CASE("warm start: the beam sampler continues from a snapshot on more episodes", "[prior_chain][warm_start]") {
  check_resume(BeamKernel(ipomdp_default_options()));
}

TEST_CASE("warm start: the weak-limit sampler continues from a snapshot on more episodes", "[prior_chain][warm_start]") {
  check_resume(FiniteGibbsKernel(weak_limit_options(ipomdp_default_options(), 12)));
  // A snapshot of another size cannot be continued: the chain starts afresh.
  const IohmmData d = tiger_data(5, 1);
  Rng rng = make_rng(2);
  const FiniteGibbsKernel small(weak_limit_options(ipomdp_default_options(), 4));
  const auto snap = FiniteGibbsKernel(weak_limit_options(ipomdp_default_options(), 6)).start(d, rng)->snapshot();
  CHECK(small.resume(d, *snap, rng)->snapshot()->params.K == 4);
}

TEST_CASE("warm start: a policy chain that had no data continues by starting afresh", "[prior_chain][warm_start]") {
  // The iFSC before the first demonstration has no nodes; the next update has data to start on.
  const BeamKernel kernel(ipomdp_default_options());
  Rng rng = make_rng(8);
  const BeamState empty;  // K = 0: what a chain on no episodes holds
  REQUIRE(empty.params.K == 0);
  CHECK_THROWS(continue_states(tiger_data(4, 1), empty, rng));
  const IohmmData some = tiger_data(4, 1);
  std::unique_ptr<PriorChain> resumed;
  REQUIRE_NOTHROW(resumed = kernel.resume(some, empty, rng));
  CHECK(resumed->parameters().K >= 1);
  resumed->sweep(rng);
  resumed->parameters().check(some.spec);
}
