// Reading run directories back (report/run_reader.hpp): what finished, torn lines, bad files.
#include <catch2/catch.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "report/run_reader.hpp"
#include "runtime/diagnostic.hpp"

using namespace ppi;
using namespace ppi::report;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ppi_report_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "trace");
  return d;
}

void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

const char* kRunJson = R"json({"format": "ppi-run", "approach": "joint", "environment": "tiger()", "status": "interrupted",
  "seed": 3, "protocol": {"trials": 2, "iterations": 400, "update_every": 100, "expert_until": 300.0, "expert": true},
  "program": {"settings": {"burnin": "10"}}})json";

const char* kCurvesHeader =
    "trial,update,n,expert_steps,expert_episodes,test_return_mean,test_return_ci95,test_discounted_mean,test_discounted_ci95,"
    "test_episodes,cumulative_reward,samples,ess,mh_acceptance,world_states,policy_nodes,fallbacks\n";

}  // namespace

TEST_CASE("a run directory reads back as what finished", "[report]") {
  const fs::path d = scratch("read");
  put(d / "run.json", kRunJson);
  put(d / "curves.csv", std::string(kCurvesHeader) + "1,2,201,9,3,5.5,1,4,1,4,-900,10,9.5,,4.5,3,0\n"
                                                     "1,1,100,5,2,-20,3,-15,2,4,-700,10,10,,4,,0\n");
  put(d / "trace" / "trial-1.csv",
      "trial,update,chain,phase,sweep,temperature,world_states,world_log_joint,policy_nodes,policy_log_joint,world_alpha,"
      "world_gamma,policy_alpha,policy_gamma,extra\n"
      "1,1,0,pool,1,1,5,-300.5,-1,0,1.5,4,,,\n"
      "1,1,0,pool,2,1,6,-290");  // torn: the process died mid-append
  const RunRecord r = read_run(d);
  CHECK(r.problem() == "tiger");
  CHECK(r.approach == "joint");
  CHECK(r.seed == 3);
  CHECK(r.trials_planned == 2);
  CHECK(r.planned_updates() == 4);
  CHECK(r.burnin == 10);
  REQUIRE(r.curves.size() == 2);
  CHECK(r.curves[0].update == 1);  // sorted
  CHECK(r.curves[1].test_return == 5.5);
  CHECK(r.curves[1].world_states == 4.5);
  CHECK(r.curves[0].policy_nodes == -1);
  CHECK(r.complete.empty());
  const auto missing = r.missing();
  REQUIRE(missing.size() == 3);
  CHECK(missing[1] == "trial 1 stopped after 2 of at most 4 updates");
  const auto trace = read_trace(r, 1);
  REQUIRE(trace.size() == 1);
  CHECK(trace[0].world_alpha == 1.5);
  CHECK(std::isnan(trace[0].policy_alpha));
  CHECK_THROWS_AS(read_trace(r, 2), UsageError);
  fs::remove_all(d);
}

TEST_CASE("a run's summary gives each trial's cumulative reward (the test curve's area) and its training reward", "[report]") {
  const fs::path d = scratch("summary");
  put(d / "run.json", kRunJson);
  put(d / "summary.json", R"json({"format": "ppi-summary", "version": 2, "per_trial": [{"trial": 1, "updates": 2,
    "cumulative_reward": -14.5, "training_reward": -900, "final_reward": 5.5,
    "random": {"cumulative_reward": -90, "training_reward": -3000, "final_reward": -45},
    "true_model": {"cumulative_reward": 38, "training_reward": 400, "final_reward": 19}}]})json");
  const RunRecord r = read_run(d);
  REQUIRE(r.complete.size() == 1);
  const TrialOutcome& o = r.complete[0];
  CHECK(o.cumulative == -14.5);
  CHECK(o.training == -900);
  CHECK(o.final_reward == 5.5);
  CHECK(o.references.at("random").cumulative == -90);
  CHECK(o.references.at("random").training == -3000);
  CHECK(o.references.at("true_model").cumulative == 38);
  CHECK(o.references.at("true_model").training == 400);
  fs::remove_all(d);
}

TEST_CASE("an older summary without the training reward reads its sum as that, the area from curves.csv", "[report]") {
  const fs::path d = scratch("old_summary");
  put(d / "run.json", kRunJson);
  put(d / "curves.csv", std::string(kCurvesHeader) + "1,1,100,5,2,-20,3,-15,2,4,-700,10,10,,4,,0\n"
                                                     "1,2,201,9,3,5.5,1,4,1,4,-900,10,9.5,,4.5,3,0\n"
                                                     "2,1,100,0,0,-30,3,-15,2,4,-800,10,10,,4,,0\n");
  // Trial 2 says it made 2 updates but curves.csv holds one of them: its area is not known.
  put(d / "summary.json", R"json({"format": "ppi-summary", "version": 1, "per_trial": [
    {"trial": 1, "updates": 2, "cumulative_reward": -900, "final_reward": 5.5,
     "random": {"cumulative_reward": -3000, "final_reward": -45}, "true_model": {"cumulative_reward": 400, "final_reward": 19}},
    {"trial": 2, "updates": 2, "cumulative_reward": -950, "final_reward": 1,
     "random": {"cumulative_reward": -3100, "final_reward": -44}, "true_model": {"cumulative_reward": 410, "final_reward": 18}}]})json");
  const RunRecord r = read_run(d);
  REQUIRE(r.complete.size() == 2);
  const TrialOutcome& o = r.complete[0];
  CHECK(o.training == -900);
  CHECK(o.cumulative == Approx(-14.5));
  CHECK(o.references.at("random").training == -3000);
  CHECK(o.references.at("random").cumulative == Approx(-90));
  CHECK(o.references.at("true_model").training == 400);
  CHECK(o.references.at("true_model").cumulative == Approx(38));
  CHECK(r.curves[0].training_reward == -700);  // the column's older name
  CHECK(r.complete[1].training == -950);
  CHECK(std::isnan(r.complete[1].cumulative));
  CHECK(std::isnan(r.complete[1].references.at("random").cumulative));
  fs::remove_all(d);
}

TEST_CASE("curves.csv's training_reward column reads as the training reward so far", "[report]") {
  const fs::path d = scratch("training_column");
  put(d / "run.json", kRunJson);
  std::string header = kCurvesHeader;
  header.replace(header.find("cumulative_reward"), 17, "training_reward");
  put(d / "curves.csv", header + "1,1,100,5,2,-20,3,-15,2,4,-700,10,10,,4,,0\n");
  const RunRecord r = read_run(d);
  REQUIRE(r.curves.size() == 1);
  CHECK(r.curves[0].training_reward == -700);
  fs::remove_all(d);
}

TEST_CASE("a run's Table 1 row is run.json's problem name when it has one", "[report]") {
  const fs::path d = scratch("problem_name");
  std::string run = kRunJson;
  const std::string tiger = "\"environment\": \"tiger()\"";
  run.replace(run.find(tiger), tiger.size(),
              "\"environment\": \"pomdp(file = \\\"/data/cheese.95.POMDP\\\")\", \"problem\": \"cheese\"");
  put(d / "run.json", run);
  CHECK(read_run(d).problem() == "cheese");
  fs::remove_all(d);
}

TEST_CASE("a directory that is not a run, or a malformed file, is an error naming the file", "[report]") {
  const fs::path d = scratch("bad");
  CHECK_THROWS_WITH(read_run(d), Catch::Contains("has no run.json"));
  put(d / "run.json", "{\"format\": \"other\"}");
  CHECK_THROWS_WITH(read_run(d), Catch::Contains("not a ppi run"));
  put(d / "run.json", "{not json");
  CHECK_THROWS_WITH(read_run(d), Catch::Contains("run.json: not valid JSON"));
  put(d / "run.json", kRunJson);
  put(d / "curves.csv", std::string(kCurvesHeader) + "1,1,100,5\n");
  CHECK_THROWS_WITH(read_run(d), Catch::Contains("curves.csv:2: 4 fields where the header has 17"));
  put(d / "curves.csv", std::string(kCurvesHeader) + "1,1,100,5,2,abc,3,-15,2,4,-700,10,10,,4,,0\n");
  CHECK_THROWS_WITH(read_run(d), Catch::Contains("curves.csv:2: column test_return_mean holds 'abc'"));
  fs::remove_all(d);
}
