// What a run directory's summary.json and curves.csv hold (engine/run_directory.hpp): Table 1's
// cumulative reward is the area under the test curve, the training reward is beside it.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "engine/run_directory.hpp"

using namespace ppi;

namespace {

/// A trial whose agent's test means after its three updates are -20, -5 and 10, whose training
/// rewards sum to -900, and whose references' test means are -45 (random) and 19 (the true model).
TrialRecord trial_with_three_updates() {
  TrialRecord t;
  t.trial = 1;
  for (int u = 1; u <= 3; ++u) {
    UpdateRecord r;
    r.trial = 1;
    r.update = u;
    r.n = 100 * u;
    r.test_return = {-35.0 + 15.0 * u, 2, 5};
    r.cumulative_reward = -300.0 * u;
    t.updates.push_back(r);
  }
  t.cumulative_reward = -900;
  t.random.cumulative_reward = -3000;
  t.random.test_return = {-45, 10, 5};
  t.true_model.emplace();
  t.true_model->cumulative_reward = 400;
  t.true_model->test_return = {19, 1, 5};
  return t;
}

}  // namespace

TEST_CASE("a trial's cumulative reward is the area under its test curve", "[engine]") {
  const TrialRecord t = trial_with_three_updates();
  CHECK(test_curve_area(t) == Approx(-15));
  // The references do not learn: a flat curve at their test mean over the trial's three updates.
  CHECK(reference_curve_area(t, t.random) == Approx(-135));
  CHECK(reference_curve_area(t, *t.true_model) == Approx(57));
  CHECK(test_curve_area(TrialRecord{}) == 0);
}

TEST_CASE("summary.json gives the cumulative reward as the test curve's area and the training reward beside it", "[engine]") {
  RunInfo info;
  info.approach = "ipomdp";
  info.environment = "tiger()";
  const nlohmann::json s = RunDirectory::summary_json(info, {trial_with_three_updates()});
  CHECK(s["version"] == 2);
  const nlohmann::json& per = s["per_trial"][0];
  CHECK(per["cumulative_reward"].get<double>() == Approx(-15));
  CHECK(per["training_reward"].get<double>() == Approx(-900));
  CHECK(per["final_reward"].get<double>() == Approx(10));
  CHECK(per["random"]["cumulative_reward"].get<double>() == Approx(-135));
  CHECK(per["random"]["training_reward"].get<double>() == Approx(-3000));
  CHECK(per["true_model"]["cumulative_reward"].get<double>() == Approx(57));
  CHECK(per["true_model"]["training_reward"].get<double>() == Approx(400));
  CHECK(s["agent"]["cumulative_reward"]["mean"].get<double>() == Approx(-15));
  CHECK(s["agent"]["training_reward"]["mean"].get<double>() == Approx(-900));
  CHECK(s["agent"]["training_reward"]["n"] == 1);
  CHECK(s["random"]["cumulative_reward"]["mean"].get<double>() == Approx(-135));
  CHECK(s["true_model"]["training_reward"]["mean"].get<double>() == Approx(400));
}

TEST_CASE("curves.csv names the running sum of the agent's rewards the training reward", "[engine]") {
  const TrialRecord t = trial_with_three_updates();
  const std::string csv = RunDirectory::curves_csv(t.updates);
  CHECK_THAT(csv, Catch::Contains(",test_episodes,training_reward,samples,"));
  CHECK_THAT(csv, Catch::Contains("\n1,3,300,0,0,10,2,0,0,0,0,5,-900,"));
}

TEST_CASE("the per-step cumulative reward counts each update's per-step test reward for the interactions before it", "[engine]") {
  TrialRecord t;
  const std::vector<std::pair<long long, double>> updates = {{100, -2.0}, {250, 0.5}, {300, 1.0}};
  for (const auto& [n, rate] : updates) {
    UpdateRecord r;
    r.n = n;
    r.test_per_step = {rate, 0.1, 5};
    t.updates.push_back(r);
  }
  t.random.test_per_step = {-3, 0.2, 5};
  // -2·100 + 0.5·150 + 1·50
  CHECK(per_step_curve_area(t) == Approx(-75));
  CHECK(t.final_per_step() == Approx(1.0));
  // A reference does not learn: its rate over all 300 interactions.
  CHECK(reference_per_step_area(t, t.random) == Approx(-900));
  CHECK(per_step_curve_area(TrialRecord{}) == 0);
  CHECK(reference_per_step_area(TrialRecord{}, t.random) == 0);

  RunInfo info;
  const nlohmann::json s = RunDirectory::summary_json(info, {t});
  CHECK(s["per_trial"][0]["cumulative_per_step"].get<double>() == Approx(-75));
  CHECK(s["per_trial"][0]["final_per_step"].get<double>() == Approx(1.0));
  CHECK(s["per_trial"][0]["random"]["cumulative_per_step"].get<double>() == Approx(-900));
  CHECK(s["agent"]["final_per_step"]["mean"].get<double>() == Approx(1.0));
}
