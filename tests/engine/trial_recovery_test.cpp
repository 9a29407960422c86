// Complete trials rebuilt from summary.json and curves.csv (engine/trial_recovery.hpp): what a
// resume writes back from a rebuilt trial is what it read, and a trial whose files disagree runs again.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "engine/run_directory.hpp"
#include "engine/trial_recovery.hpp"

using namespace ppi;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

/// A trial of `updates` updates whose numbers have no short decimal form (thirds, square roots), with
/// an MH rate, sampled sizes and a missing (NaN) statistic where a real run has them.
TrialRecord odd_trial(int trial, int updates, bool joint) {
  TrialRecord t;
  t.trial = trial;
  for (int u = 1; u <= updates; ++u) {
    UpdateRecord r;
    r.trial = trial;
    r.update = u;
    r.n = 100 * u;
    r.expert_steps = 7 * u;
    r.expert_episodes = u;
    r.test_return = {-10.0 / 3.0 * u + trial, std::sqrt(2.0 * u), 50};
    r.test_discounted = {-1.0 / 7.0 * u, u == 2 ? kNan : 0.1 * u, 50};
    r.test_per_step = {-1.0 / 9.0 * u, 1e-17 * u, 50};
    r.cumulative_reward = -300.5 * u + 1.0 / 3.0;
    r.samples = 50;
    r.ess = 1.0 + std::sqrt(3.0) * u;
    r.mh_acceptance = joint ? 0.25 / u : -1;
    r.world_states = 5.0 + 1.0 / u;
    r.policy_nodes = joint ? 47.78 + u : -1;
    r.fallbacks = u % 2;
    t.updates.push_back(r);
  }
  t.cumulative_reward = -4009.2 + trial;
  t.agent_steps = 100LL * updates;
  t.agent_episodes = 51;
  t.expert_steps = 62;
  t.expert_episodes = 4;
  t.random = {trial, -6751.0, {-133.64, 9.5, 50}, {-40.0 / 3.0, 1.5, 50}, {-2.710318488529014, 0.2, 50}};
  t.true_model = ReferenceRecord{trial, -1774.0, {-22.24, 3, 50}, {-7.1, 1, 50}, {-0.23388450798596863, 0.01, 50}};
  t.expert = ReferenceRecord{trial, -1081.0, {-9.92, 2, 50}, {-3.3, 1, 50}, {-0.19513922013832502, 0.02, 50}};
  return t;
}

std::vector<UpdateRecord> rows_of(const std::vector<TrialRecord>& trials) {
  std::vector<UpdateRecord> rows;
  for (const TrialRecord& t : trials) rows.insert(rows.end(), t.updates.begin(), t.updates.end());
  return rows;
}

RunInfo tag_info() {
  RunInfo info;
  info.approach = "weighted_policy";
  info.environment = "tag(variant = rule)";
  return info;
}

}  // namespace

TEST_CASE("curves.csv read back and written again is the same text", "[engine][resume]") {
  const std::vector<UpdateRecord> rows = rows_of({odd_trial(1, 4, true), odd_trial(2, 3, false)});
  const std::string text = RunDirectory::curves_csv(rows);
  const std::vector<UpdateRecord> back = RunDirectory::read_curves_csv(text, "curves.csv");
  REQUIRE(back.size() == rows.size());
  CHECK(RunDirectory::curves_csv(back) == text);
  CHECK(back[0].mh_acceptance == 0.25);
  CHECK(back[4].mh_acceptance == -1);  // an approach without MH leaves the column empty
  CHECK(back[4].policy_nodes == -1);
  CHECK(std::isnan(back[1].test_discounted.ci95));
  CHECK(back[2].test_return.mean == rows[2].test_return.mean);  // shortest round-trip text: the same double
  CHECK_THROWS_WITH(RunDirectory::read_curves_csv(text.substr(0, text.find('\n') + 1) + "1,1,x,0,0,0,0,0,0,0,0,50,0,50,1,,,,0\n", "c.csv"),
                    Catch::Contains("c.csv:2") && Catch::Contains("column n holds 'x'"));
}

TEST_CASE("complete trials are rebuilt from summary.json and curves.csv and give back the same summary", "[engine][resume]") {
  const RunInfo info = tag_info();
  const std::vector<TrialRecord> trials = {odd_trial(1, 24, false), odd_trial(2, 24, false), odd_trial(3, 23, false)};
  const nlohmann::json summary = RunDirectory::summary_json(info, trials);
  // Trial 4 stopped mid-way: rows in curves.csv, no entry in the summary.
  std::vector<UpdateRecord> rows = rows_of(trials);
  for (const UpdateRecord& r : odd_trial(4, 5, false).updates) rows.push_back(r);
  const std::string curves = RunDirectory::curves_csv(rows);
  const nlohmann::json run = {{"trial_seconds", {{"2", {{"inference", 40.5}, {"planning", 1000.25}, {"test_episodes", 3}}}}}};

  const RecoveredTrials found = recover_complete_trials(info, summary, curves, "curves.csv", run, {});
  CHECK(found.refused.empty());
  REQUIRE(found.trials.size() == 3);
  std::vector<TrialRecord> rebuilt;
  for (const auto& [t, cp] : found.trials) {
    CHECK(cp.complete);
    CHECK(cp.trial == t);
    CHECK(cp.data.histories.empty());
    rebuilt.push_back(cp.record);
  }
  CHECK(RunDirectory::summary_json(info, rebuilt).dump() == summary.dump());
  CHECK(RunDirectory::curves_csv(rows_of(rebuilt)) == RunDirectory::curves_csv(rows_of(trials)));
  CHECK(found.trials.at(3).record.updates.size() == 23);
  REQUIRE(found.seconds.size() == 1);
  CHECK(found.seconds.at(2).planning == 1000.25);
  // A checkpoint comes first: trials that have one are not rebuilt.
  const RecoveredTrials some = recover_complete_trials(info, summary, curves, "curves.csv", run, {1, 3});
  REQUIRE(some.trials.size() == 1);
  CHECK(some.trials.count(2) == 1);
  // A rebuilt record survives the checkpoint JSON that MPI ranks exchange (its unknown spreads are null).
  const TrialCheckpoint again = TrialCheckpoint::from_json(found.trials.at(1).to_json());
  CHECK(RunDirectory::summary_json(info, {again.record}).dump() == RunDirectory::summary_json(info, {trials[0]}).dump());
}

TEST_CASE("a trial whose curves.csv rows disagree with summary.json is not rebuilt", "[engine][resume]") {
  const RunInfo info = tag_info();
  const std::vector<TrialRecord> trials = {odd_trial(1, 6, true), odd_trial(2, 6, true)};
  const nlohmann::json summary = RunDirectory::summary_json(info, trials);
  SECTION("a number changed") {
    std::vector<UpdateRecord> rows = rows_of(trials);
    rows[8].test_return.mean += 1e-9;  // trial 2, update 3
    const RecoveredTrials found = recover_complete_trials(info, summary, RunDirectory::curves_csv(rows), "curves.csv", {}, {});
    CHECK(found.trials.count(1) == 1);
    CHECK(found.trials.count(2) == 0);
    REQUIRE(found.refused.size() == 1);
    CHECK_THAT(found.refused[0], Catch::Contains("trial 2 runs again") && Catch::Contains("do not give the numbers"));
  }
  SECTION("a row missing") {
    std::vector<UpdateRecord> rows = rows_of(trials);
    rows.erase(rows.begin() + 2);  // trial 1, update 3
    const RecoveredTrials found = recover_complete_trials(info, summary, RunDirectory::curves_csv(rows), "curves.csv", {}, {});
    CHECK(found.trials.count(1) == 0);
    CHECK(found.trials.count(2) == 1);
    REQUIRE(found.refused.size() == 1);
    CHECK_THAT(found.refused[0], Catch::Contains("trial 1 runs again") && Catch::Contains("no row for its update 3"));
  }
  SECTION("not a summary, or curves.csv unreadable") {
    const std::string curves = RunDirectory::curves_csv(rows_of(trials));
    CHECK(recover_complete_trials(info, nlohmann::json::parse("[1, 2]"), curves, "curves.csv", {}, {}).trials.empty());
    CHECK(recover_complete_trials(info, {{"format", "other"}}, curves, "curves.csv", {}, {}).trials.empty());
    const std::string cut = curves.substr(0, curves.find('\n', curves.find('\n') + 1) + 30) + "\n";  // a row cut short
    const RecoveredTrials torn = recover_complete_trials(info, summary, cut, "curves.csv", {}, {});
    CHECK(torn.trials.empty());
    REQUIRE(torn.refused.size() == 1);
    CHECK_THAT(torn.refused[0], Catch::Contains("no complete trial could be rebuilt") && Catch::Contains("curves.csv:"));
  }
}
