// ppi simulate and ppi posterior end to end: files, formats, determinism across --threads, errors.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/app_runner.hpp"
#include "runtime/fsc.hpp"
#include "runtime/history.hpp"
#include "stdlib/cassandra.hpp"

namespace fs = std::filesystem;

namespace {

int count_lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

}  // namespace

TEST_CASE("ppi simulate writes seeded JSON Lines histories", "[cli]") {
  const fs::path d = fresh_dir("ppi_sim");
  const std::string file = (d / "data.jsonl").string();
  const RunResult r = run_ppi("simulate builtin:tiger --episodes 7 --steps 5 --data " + file + " --seed 3 -q");
  REQUIRE(r.status == 0);
  std::ifstream in(file);
  const ppi::Dataset data = ppi::Dataset::read_jsonl(in, file);
  REQUIRE(data.histories.size() == 7);
  for (const auto& h : data.histories) {
    CHECK(h.size() == 5);
    CHECK(h.source == ppi::Source::agent);
    for (const auto& s : h.steps) {
      CHECK(s.action >= 0);
      CHECK(s.action < 3);
    }
  }
  // Same seed, same file; --out DIR writes DIR/data.jsonl; a .jsonl --out is refused.
  const RunResult r2 = run_ppi("simulate builtin:tiger --episodes 7 --steps 5 --seed 3 -q --out " + (d / "o").string());
  REQUIRE(r2.status == 0);
  CHECK(slurp(d / "o" / "data.jsonl") == slurp(file));
  const RunResult r3 = run_ppi("simulate builtin:tiger --out " + (d / "x.jsonl").string());
  CHECK(r3.status == 2);
  CHECK(r3.err.find("--data") != std::string::npos);
  CHECK(run_ppi("simulate builtin:tiger --source nobody --data " + file).status == 2);
  CHECK(run_ppi("simulate builtin:tiger --policy " + (d / "missing.json").string() + " --data " + file).status == 2);
}

TEST_CASE("ppi posterior model: samples, trace, summary, identical across --threads", "[cli]") {
  const fs::path d = fresh_dir("ppi_post_model");
  const std::string data = (d / "data.jsonl").string();
  REQUIRE(run_ppi("simulate builtin:tiger --episodes 10 --steps 20 -q --data " + data).status == 0);
  const std::string common =
      "posterior model " + data + " --problem builtin:tiger --burnin 20 --samples 3 --thin 2 --chains 2 --seed 5 ";
  const RunResult a = run_ppi(common + "--threads 1 -q --out " + (d / "a").string());
  REQUIRE(a.status == 0);
  const RunResult b = run_ppi(common + "--threads 2 --json --out " + (d / "b").string());
  REQUIRE(b.status == 0);

  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < 3; ++i) {
      const std::string name = "model_" + std::to_string(c) + "_" + std::to_string(i) + ".POMDP";
      const fs::path p = d / "a" / "samples" / name;
      REQUIRE(fs::exists(p));
      const ppi::Pomdp m = ppi::read_cassandra_file(p.string());
      CHECK_NOTHROW(m.validate(1e-6));
      CHECK(m.num_actions() == 3);
      CHECK(m.num_observations() == 2);
      CHECK(slurp(p) == slurp(d / "b" / "samples" / name));
    }
  const std::string trace = slurp(d / "a" / "trace.csv");
  CHECK(trace.rfind("chain,sweep,log_joint,log_likelihood,states,alpha,gamma\n", 0) == 0);
  CHECK(count_lines(trace) == 1 + 2 * (20 + 3 * 2));
  CHECK(trace == slurp(d / "b" / "trace.csv"));
  CHECK(slurp(d / "a" / "summary.json") == slurp(d / "b" / "summary.json"));
  CHECK(slurp(d / "a" / "trace.json") == slurp(d / "b" / "trace.json"));

  const auto meta = nlohmann::json::parse(slurp(d / "a" / "trace.json"));
  CHECK(meta["seed"] == 5);
  CHECK(meta["schedule"]["burnin"] == 20);
  CHECK(meta.contains("ppi_version"));
  const auto summary = nlohmann::json::parse(slurp(d / "a" / "summary.json"));
  REQUIRE(summary["quantities"].size() == 5);
  CHECK(summary["quantities"][0]["name"] == "log_joint");
  CHECK(summary["quantities"][1]["name"] == "log_likelihood");
  CHECK(summary["quantities"][2]["name"] == "states");
  // log p(Y | Θ) of discrete data: a log probability.
  CHECK(summary["quantities"][1]["mean"].get<double>() < 0);
  const auto printed = nlohmann::json::parse(b.out);
  CHECK(printed["quantities"] == summary["quantities"]);
  CHECK(printed["threads"] == 2);
  CHECK(summary["truncation_hits"] == 0);

  // A truncation too small for the data is reported, with what to do.
  const RunResult tight = run_ppi(common + "--truncation 2");
  REQUIRE(tight.status == 0);
  CHECK_THAT(tight.out, Catch::Contains("the chains used all 2 states of the truncation") && Catch::Contains("raise --truncation"));
  const RunResult beam = run_ppi(common + "--sampler beam --json");
  REQUIRE(beam.status == 0);
  CHECK(nlohmann::json::parse(beam.out)["truncation_hits"] == 0);
  // Split–merge proposals are counted; they are a move of the weak limit only.
  const RunResult sm = run_ppi(common + "--split-merge 3 --json");
  REQUIRE(sm.status == 0);
  CHECK(nlohmann::json::parse(sm.out)["split_merge_accepted"] > 0);
  CHECK(summary["split_merge_accepted"] == 0);
  const RunResult sm_beam = run_ppi(common + "--sampler beam --split-merge 3");
  CHECK(sm_beam.status == 2);
  CHECK_THAT(sm_beam.err, Catch::Contains("moves of the weak-limit sampler"));
  const RunResult pt = run_ppi(common + "--replicas 3 --hottest 0.3");
  CHECK(pt.status == 0);
  CHECK(run_ppi(common + "--replicas 3 --split-merge 2").status == 2);

  // Chains that disagree are said to: no burn-in, each sample straight from its random start.
  const RunResult raw = run_ppi("posterior model " + data + " --problem builtin:tiger --burnin 0 --samples 8 --thin 1 --chains 4 --seed 5 --json");
  REQUIRE(raw.status == 0);
  const auto raw_ll = nlohmann::json::parse(raw.out)["quantities"][1];
  REQUIRE(raw_ll["name"] == "log_likelihood");
  const RunResult said = run_ppi("posterior model " + data + " --problem builtin:tiger --burnin 0 --samples 8 --thin 1 --chains 4 --seed 5");
  REQUIRE(said.status == 0);
  const bool disagree = raw_ll["rhat"].get<double>() >= 1.05;
  CHECK(disagree);  // from 4 random starts after 8 sweeps
  CHECK((said.out.find("the chains disagree on the log likelihood") != std::string::npos) == disagree);
  CHECK(raw.out.find("warning") == std::string::npos);  // --json prints the object only
}

TEST_CASE("ppi posterior policy on expert data from a saved BPI policy", "[cli]") {
  const fs::path d = fresh_dir("ppi_post_policy");
  REQUIRE(run_ppi("solve builtin:tiger --planner bpi --iterations 10 --episodes 10 -q --out " + (d / "sol").string())
              .status == 0);
  const std::string data = (d / "expert.jsonl").string();
  REQUIRE(run_ppi("simulate builtin:tiger --policy " + (d / "sol" / "policy.json").string() +
                  " --source expert --episodes 10 --steps 10 -q --data " + data)
              .status == 0);
  const RunResult r = run_ppi("posterior policy " + data +
                              " --actions 3 --observations 2 --burnin 20 --samples 3 --thin 2 --chains 2 --threads 2 "
                              "--out " +
                              (d / "post").string());
  REQUIRE(r.status == 0);
  CHECK(r.out.find("R_hat") != std::string::npos);
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < 3; ++i) {
      const fs::path p = d / "post" / "samples" / ("policy_" + std::to_string(c) + "_" + std::to_string(i) + ".json");
      REQUIRE(fs::exists(p));
      const ppi::Fsc f = ppi::Fsc::read_json_file(p.string());
      CHECK(f.num_actions() == 3);
    }
  CHECK(count_lines(slurp(d / "post" / "trace.csv")) == 1 + 2 * 26);
}

TEST_CASE("ppi posterior rejects bad input with exit 2", "[cli]") {
  const fs::path d = fresh_dir("ppi_post_bad");
  const fs::path bad_json = d / "bad.jsonl", bad_action = d / "action.jsonl";
  std::ofstream(bad_json) << "{\"source\":\"agent\",\"actions\":[0],\"observations\":[0],\"rewards\":[-1]}\n{\"source\":\n";
  std::ofstream(bad_action) << "{\"source\":\"agent\",\"actions\":[0,7],\"observations\":[0,1],\"rewards\":[-1,-1]}\n";
  const RunResult r1 = run_ppi("posterior model " + bad_json.string() + " --problem builtin:tiger");
  CHECK(r1.status == 2);
  CHECK(r1.err.find(bad_json.string() + ":2:") != std::string::npos);
  const RunResult r2 = run_ppi("posterior model " + bad_action.string() + " --problem builtin:tiger");
  CHECK(r2.status == 2);
  CHECK(r2.err.find("action 7 is out of range") != std::string::npos);
  CHECK(run_ppi("posterior model " + bad_action.string()).status == 2);  // no sizes
  CHECK(run_ppi("posterior world " + bad_action.string() + " --problem builtin:tiger").status == 2);
  CHECK(run_ppi("posterior model " + (d / "none.jsonl").string() + " --problem builtin:tiger").status == 2);
  const RunResult r3 = run_ppi("posterior policy " + bad_action.string() + " --problem builtin:tiger --sampler weak_limit");
  CHECK(r3.status == 2);
  CHECK_THAT(r3.err, Catch::Contains("the policy posterior uses the beam sampler"));
  CHECK(run_ppi("posterior model " + bad_json.string() + " --problem builtin:tiger --sampler gibbs").status != 0);
  // The world model's flags are the ipomdp prior's parameters, checked as a spec's values: its
  // ranges, and its cross-parameter checks (split-merge is a move of the weak limit).
  const std::string good = (d / "good.jsonl").string();
  std::ofstream(good) << "{\"source\":\"agent\",\"actions\":[0,0],\"observations\":[0,1],\"rewards\":[-1,-1]}\n";
  const RunResult range = run_ppi("posterior model " + good + " --problem builtin:tiger --truncation 2001");
  CHECK(range.status == 2);
  CHECK_THAT(range.err, Catch::Contains("--truncation=2001: out of range (expected whole number in [1, 2000])"));
  const RunResult moves = run_ppi("posterior model " + good + " --problem builtin:tiger --sampler beam --split-merge 2");
  CHECK(moves.status == 2);
  CHECK_THAT(moves.err, Catch::Contains("weak-limit sampler"));
  CHECK(run_ppi("posterior model " + good + " --problem builtin:tiger --sampler beam --max-states 0").status == 2);
  CHECK(run_ppi("posterior model " + good + " --problem builtin:tiger --sampler beam --max-states 50 --burnin 2 --samples 1 --thin 1 "
                "--chains 1 -q")
            .status == 0);
}
