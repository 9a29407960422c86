// One update's saved samples judged in a problem (report/sample_evaluation.hpp): rank correlation
// by hand, plans valued exactly on tiger, and the errors of a directory that is not one.
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "report/sample_evaluation.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/fsc.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/problem_source.hpp"

using namespace ppi;
using namespace ppi::report;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ppi_samples_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

/// One node repeating `action` in tiger (3 actions, 2 observations).
std::string repeat(int action) { return Fsc::deterministic(3, {action}, {{0, 0}}).to_json_text(); }

}  // namespace

TEST_CASE("Spearman rank correlation by hand and with ties and when it is undefined", "[report]") {
  CHECK(spearman_correlation({1, 2, 3, 4}, {10, 20, 30, 40}) == Approx(1.0));
  CHECK(spearman_correlation({1, 2, 3, 4}, {4, 3, 2, 1}) == Approx(-1.0));
  // d = (1, 1, 1, 1, 0): 1 − 6·4 / (5·24) = 0.8.
  CHECK(spearman_correlation({1, 2, 3, 4, 5}, {2, 1, 4, 3, 5}) == Approx(0.8));
  // Ties share their mean rank: ranks (2, 1, 0) against (0, 1.5, 1.5) give −1.5 / √(2 · 1.5).
  CHECK(spearman_correlation({0, -1.25, -1.94}, {-900, -20, -20}) == Approx(-1.5 / std::sqrt(3.0)));
  CHECK(std::isnan(spearman_correlation({1, 2}, {1, 2})));
  CHECK(std::isnan(spearman_correlation({1, 2, 3}, {5, 5, 5})));
  CHECK_THROWS_AS(spearman_correlation({1, 2, 3}, {1, 2}), std::invalid_argument);
}

TEST_CASE("a samples directory on tiger values each plan in its model and in the problem and ranks the heaviest",
          "[report]") {
  const Pomdp tiger = load_problem("builtin:tiger");
  std::ostringstream model;
  write_cassandra(model, tiger);
  const fs::path d = scratch("tiger");
  // Sample 1, the heaviest, opens the left door forever; samples 2 and 3 listen forever.
  put(d / "weights.csv",
      "sample,log_weight,weight,world_states,policy_nodes\n1,0,0.7,2,1\n2,-1.25,0.2,2,-1\n3,-1.94,0.1,2,-1\n");
  for (const char* i : {"001", "002", "003"}) put(d / fmt::format("model-{}.POMDP", i), model.str());
  put(d / "model-001.fsc.json", repeat(1));
  put(d / "model-002.fsc.json", repeat(0));
  put(d / "model-003.fsc.json", repeat(0));
  put(d / "policy-001.fsc.json", repeat(0));

  const SampleEvaluation e = evaluate_samples(d, tiger);
  REQUIRE(e.samples.size() == 3);
  // Listening costs 1 a step: −1 / (1 − 0.95) = −20; an open pays (10 − 100) / 2 a step and resets.
  CHECK(*e.samples[0].plan_in_problem == Approx(-45.0 / 0.05));
  CHECK(*e.samples[0].plan_in_model == Approx(*e.samples[0].plan_in_problem));
  CHECK(*e.samples[1].plan_in_problem == Approx(-20.0));
  CHECK(*e.samples[0].policy_in_problem == Approx(-20.0));
  CHECK_FALSE(e.samples[1].policy_in_problem.has_value());
  CHECK(e.samples[2].world_states == 2);
  CHECK(e.heaviest == 0);
  CHECK(e.plans == 3);
  CHECK(e.heaviest_plan_rank == 3);  // both listeners are worth more
  CHECK(e.weight_value_correlation == Approx(-1.5 / std::sqrt(3.0)));
  CHECK(e.ess == Approx(1.0 / (0.49 + 0.04 + 0.01)));
  fs::remove_all(d);
}

TEST_CASE("a directory that is not one update's samples is a usage error naming what is wrong", "[report]") {
  const Pomdp tiger = load_problem("builtin:tiger");
  const fs::path d = scratch("bad");
  CHECK_THROWS_WITH(evaluate_samples(d, tiger), Catch::Contains("no weights.csv"));
  put(d / "weights.csv", "sample,log_weight,weight\n1,zero,1\n");
  CHECK_THROWS_WITH(evaluate_samples(d, tiger), Catch::Contains("weights.csv:2") && Catch::Contains("log_weight"));
  put(d / "weights.csv", "sample,log_weight,weight\n");
  CHECK_THROWS_AS(evaluate_samples(d, tiger), UsageError);
  // A controller over other symbols than the problem's.
  put(d / "weights.csv", "sample,log_weight,weight\n1,0,1\n");
  put(d / "policy-001.fsc.json", Fsc::deterministic(2, {0}, {{0, 0, 0}}).to_json_text());
  CHECK_THROWS_WITH(evaluate_samples(d, tiger), Catch::Contains("policy-001.fsc.json"));
  put(d / "policy-001.fsc.json", "{\"nodes\": ");
  CHECK_THROWS_WITH(evaluate_samples(d, tiger), Catch::Contains("malformed JSON"));
  fs::remove_all(d);
}

TEST_CASE("world models weighed again by the policy samples' values: Eq. 8 by hand on two tiger models", "[report]") {
  const Pomdp tiger = load_problem("builtin:tiger");
  Pomdp loud = tiger;  // listening costs 2: the listener is worth −40 there
  loud.R(0, 0) = loud.R(1, 0) = -2;
  std::ostringstream a, b;
  write_cassandra(a, tiger);
  write_cassandra(b, loud);
  const fs::path d = scratch("reweigh");
  put(d / "weights.csv", "sample,log_weight,weight,world_states,policy_nodes\n1,0,0.5,2,1\n2,0,0.5,2,1\n");
  put(d / "model-001.POMDP", a.str());
  put(d / "model-002.POMDP", b.str());
  put(d / "model-001.fsc.json", repeat(0));  // listens: −20 in tiger
  put(d / "model-002.fsc.json", repeat(1));  // opens the left door: −900 in tiger
  put(d / "policy-001.fsc.json", repeat(0));
  put(d / "policy-002.fsc.json", repeat(1));
  const SampleEvaluation e = evaluate_samples(d, tiger);
  const PolicyValues values = policy_values_in_models(d, e);
  REQUIRE(values.models == std::vector<int>{0, 1});
  REQUIRE(values.V.size() == 2);
  CHECK(values.V[0][0] == Approx(-20.0));
  CHECK(values.V[1][0] == Approx(-40.0));
  CHECK(values.V[0][1] == Approx(-900.0));  // opening pays the same in both
  CHECK(values.V[1][1] == Approx(-900.0));

  const auto r = reweigh_by_policy_values(e, values, {0.1, 0.0});
  REQUIRE(r.size() == 2);
  // log w(M) = log(exp(0.1·V1) + exp(0.1·V2)): −2 + log(1 + e^−88) and −4 + log(1 + e^−86).
  CHECK(r[0].log_weights[0] == Approx(-2.0 + std::log1p(std::exp(-88.0))));
  CHECK(r[0].log_weights[1] == Approx(-4.0 + std::log1p(std::exp(-86.0))));
  const double w1 = 1 / (1 + std::exp(-2.0));
  CHECK(r[0].ess == Approx(1 / (w1 * w1 + (1 - w1) * (1 - w1))));
  CHECK(r[0].heaviest == 0);
  CHECK(r[0].heaviest_plan_rank == 1);  // model 1's plan, the listener, is the better in the problem
  CHECK(r[0].weighted_plan_value == Approx(w1 * -20.0 + (1 - w1) * -900.0));
  CHECK(std::isnan(r[0].weight_value_correlation));  // two plans: too few for a rank correlation
  CHECK(r[1].ess == Approx(2.0));
  CHECK(r[1].weighted_plan_value == Approx(-460.0));
  CHECK_THROWS_AS(reweigh_by_policy_values(e, values, {std::nan("")}), std::invalid_argument);

  fs::remove(d / "policy-001.fsc.json");
  fs::remove(d / "policy-002.fsc.json");
  CHECK_THROWS_WITH(policy_values_in_models(d, evaluate_samples(d, tiger)), Catch::Contains("no policy samples"));
  fs::remove_all(d);
}
