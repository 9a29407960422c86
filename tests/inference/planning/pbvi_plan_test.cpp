// Carrying out PBVI's plans (inference/planning/pbvi_plan.hpp): recording them leaves the
// vectors as they were; the plan's layers point where the backups chose; the controller follows
// them step by step and chooses again when a plan runs out or the actions leave it; and on
// RockSample, where greedy choice among the final vectors loops, carrying out the plans earns the
// vectors' value at b0 (the guarantee a conditional plan has and the greedy policy lacks).
#include "inference/planning/pbvi_plan.hpp"

#include <catch2/catch.hpp>
#include <stdexcept>

#include "inference/planning/pbvi.hpp"
#include "runtime/evaluation.hpp"
#include "runtime/rng.hpp"
#include "stdlib/domains/rocksample.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

TEST_CASE("PBVI plan: recording it leaves the vectors as they were, and every layer points into the one before", "[pbvi][plan]") {
  for (const Pomdp& p : {domains::tiger(), domains::rocksample(4, 4)}) {
    PbviOptions o;
    o.beliefs = 200;
    o.backups = 12;
    o.seed = 5;
    const PbviResult plain = solve_pbvi(p, o);
    o.record_plan = true;
    const PbviResult r = solve_pbvi(p, o);
    CHECK(r.policy == plain.policy);
    REQUIRE(r.plan.layers() == r.backups_done);
    const int top = r.plan.layers() - 1;
    REQUIRE(r.plan.size(top) == r.policy.size());
    for (int k = 0; k < r.policy.size(); ++k) CHECK(r.plan.action(top, k) == r.policy.action(k));
    for (int t = 1; t <= top; ++t)
      for (int k = 0; k < r.plan.size(t); ++k)
        for (int obs = 0; obs < p.num_observations(); ++obs) {
          const int next = r.plan.next(t, k, obs);
          CHECK(next >= 0);
          CHECK(next < r.plan.size(t - 1));
        }
  }
}

TEST_CASE("PBVI plan: the controller follows the pointers, and chooses again when the plan runs out or is left", "[pbvi][plan]") {
  const Pomdp tiger = domains::tiger();  // actions listen 0, open-left 1, open-right 2; observations 0, 1
  // Γ_0 = the three one-step vectors; layer 1: one vector, "listen, then open right after
  // hearing left (0), open left after hearing right (1)".
  PbviPlan plan;
  plan.add_layer({0, 1, 2}, {});
  plan.add_layer({0}, {{2, 1}});
  Eigen::MatrixXd v(2, 1);
  v << 1, 1;
  PbviPlanController c(tiger, AlphaVectors(v, {0}), plan);
  Rng rng = make_rng(1);
  c.reset(rng);
  CHECK(c.act(rng) == 0);
  c.observe(0, 0, rng);
  CHECK(c.act(rng) == 2);  // layer 0's vector 2
  c.observe(2, 1, rng);
  CHECK(c.act(rng) == 0);  // the plan ran out: the best (only) final vector again
  CHECK(c.plans_started() == 2);
  c.observe(1, 1, rng);     // an action the plan did not take: it is left
  CHECK(c.act(rng) == 0);
  CHECK(c.plans_started() == 3);
  c.observe(0, 1, rng);
  CHECK(c.act(rng) == 1);
  // Malformed plans and plans that are not the policy's are refused.
  PbviPlan bad;
  bad.add_layer({0, 1}, {});
  CHECK_THROWS_AS(bad.add_layer({0}, {{0, 2}}), std::invalid_argument);  // index 2 is not in the layer before
  CHECK_THROWS_AS(bad.add_layer({0, 1}, {{0, 1}}), std::invalid_argument);  // one successor list for two vectors
  CHECK_THROWS_AS(PbviPlanController(tiger, AlphaVectors(v, {1}), plan), std::invalid_argument);  // another action
}

TEST_CASE("PBVI plan: on RockSample carrying out the plans earns the vectors' value, where greedy choice loops", "[pbvi][plan]") {
  const Pomdp rs = domains::rocksample(4, 4);
  PbviOptions o;
  o.backups = 100;
  o.init = PbviInit::blind;  // V_Γ(b0) is then a lower bound on the optimum (17.92)
  o.seed = derive_seed(1, {0});
  o.record_plan = true;
  const PbviResult r = solve_pbvi(rs, o);
  PbviPlanController plan(rs, r.policy, r.plan);
  AlphaVectorController greedy(rs, r.policy);
  const SimulatedReturn p = simulate_return(rs, plan, 1000, 100, 7);
  const SimulatedReturn g = simulate_return(rs, greedy, 1000, 100, 7);
  INFO("V_Γ(b0) " << r.value_at_start << ", plan " << p.mean << " ± " << p.ci95 << ", greedy "
                  << g.mean);
  CHECK(r.value_at_start > 17.5);
  CHECK(p.mean > r.value_at_start - 2 * p.ci95);  // a plan earns its value, in expectation
  CHECK(g.mean < r.value_at_start - 5);                       // the greedy policy loops (checks a rock for ever)
}
