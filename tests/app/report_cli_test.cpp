// `ppi report` from the command line: Table 1 across runs, the pictures, report.html, --samples,
// and the errors a user sees.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "app/app_runner.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kExamples = std::string(PPI_SOURCE_DIR) + "/examples/";
const std::string kProtocol =
    " --set experiment.trials=2 --set experiment.iterations=150 --set experiment.update_every=50"
    " --set experiment.episode_cap=20 --set experiment.test_episodes=4 --set pbvi.beliefs=30 --set pbvi.backups=5 -q";
const std::string kTiny = kProtocol + " --set infer.burnin=10 --set infer.samples=4 --set infer.thin=2";

}  // namespace

TEST_CASE("ppi report: Table 1 and the curves of two approaches, report.html, LaTeX", "[cli][report]") {
  const fs::path d = fresh_dir("ppi_report_cli");
  REQUIRE(run_ppi("infer " + kExamples + "ipomdp_tiger.ppl --out " + (d / "ipomdp").string() + kTiny).status == 0);
  REQUIRE(run_ppi("infer " + kExamples + "em_tiger.ppl --out " + (d / "em").string() + kProtocol + " --set infer.restarts=1").status == 0);
  const auto r = run_ppi("report " + (d / "ipomdp").string() + " " + (d / "em").string() + " --out " + (d / "rep").string() + " --latex");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("| problem | trials | reward | iPOMDP | EM | random | true model |") &&
                        Catch::Contains("| tiger | 2 | cumulative |") && Catch::Contains("**"));
  for (const char* f : {"table.md", "table.csv", "table.tex", "curves.png", "curves.svg", "report.html"})
    CHECK(fs::exists(d / "rep" / f));
  const std::string html = slurp(d / "rep" / "report.html");
  CHECK_THAT(html, Catch::StartsWith("<!DOCTYPE html>") && Catch::Contains("<table>") && Catch::Contains("<svg") &&
                       Catch::Contains("ipomdp_tiger.ppl") && Catch::Contains("em_tiger.ppl") && Catch::Contains("experiment {"));
  CHECK(html.find("src=\"http") == std::string::npos);  // self-contained
  // --json lists the files.
  const auto j = run_ppi("report " + (d / "ipomdp").string() + " --no-plots --json --out " + (d / "rep2").string());
  REQUIRE(j.status == 0);
  const auto doc = nlohmann::json::parse(j.out);
  CHECK(doc["files"].size() == 3);  // table.md, table.csv, report.html
  CHECK(doc["not_finished"].empty());
  // Without --out the report goes into the first directory.
  CHECK(run_ppi("report " + (d / "em").string() + " -q").status == 0);
  CHECK_THAT(slurp(d / "em" / "table.md"), Catch::Contains("| EM |"));
}

TEST_CASE("ppi report --samples draws one update's posterior pictures", "[cli][report]") {
  const fs::path d = fresh_dir("ppi_report_samples");
  REQUIRE(run_ppi("infer " + kExamples + "tiger.ppl --out " + (d / "run").string() + kTiny + " --set infer.pool=4").status == 0);
  const auto r = run_ppi("report --samples " + (d / "run").string() + " --trial 2 --update 1");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("posterior-trial-2-update-1.png"));
  CHECK(fs::file_size(d / "run" / "posterior-trial-2-update-1.png") > 10000);
  const std::string svg = slurp(d / "run" / "posterior-trial-2-update-1.svg");
  CHECK_THAT(svg, Catch::Contains("instantiated states / nodes") && Catch::Contains("log joint") &&
                      Catch::Contains("alpha0 and gamma") && Catch::Contains("effective sample size"));
  // Whether the update's world-model chains agree, from the trace's log likelihood.
  CHECK_THAT(r.out, Catch::Contains("The world model's chains") && Catch::Contains("world_log_likelihood") &&
                        Catch::Contains("R_hat"));
  const auto j = run_ppi("report --samples " + (d / "run").string() + " --trial 2 --update 1 --json");
  REQUIRE(j.status == 0);
  const auto chains = nlohmann::json::parse(j.out)["chains"];
  REQUIRE(chains.size() == 2);
  CHECK(chains[0]["name"] == "world_log_likelihood");
  CHECK(chains[0]["draws_per_chain"].get<int>() > 0);
  CHECK(chains[1]["name"] == "world_log_joint");
  // The last update by default; an update that is not there is named.
  CHECK(run_ppi("report --samples " + (d / "run").string() + " -q").status == 0);
  const auto bad = run_ppi("report --samples " + (d / "run").string() + " --update 99");
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains("trial 1 has no update 99"));
}

TEST_CASE("ppi report: a directory that is not a run is a usage error and nothing is written", "[cli][report]") {
  const fs::path d = fresh_dir("ppi_report_bad");
  const auto r = run_ppi("report " + d.string() + " --out " + (d / "rep").string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains("is not a run directory: it has no run.json"));
  CHECK_FALSE(fs::exists(d / "rep"));
}

TEST_CASE("ppi report: the end of the expert's demonstrations is marked only where there were some", "[cli][report]") {
  const fs::path d = fresh_dir("ppi_report_expert_mark");
  // expert_until = 100 of 150 interactions: before the end, so a mark would be drawn.
  const std::string protocol = kTiny + " --set experiment.expert_until=100";
  REQUIRE(run_ppi("infer " + kExamples + "ipomdp_tiger.ppl --out " + (d / "with").string() + protocol +
                  " --set experiment.expert_probability=1")
              .status == 0);
  REQUIRE(run_ppi("infer " + kExamples + "ipomdp_tiger.ppl --out " + (d / "without").string() + protocol +
                  " --set experiment.expert_probability=0")
              .status == 0);
  CHECK_THAT(slurp(d / "with" / "curves.svg"), Catch::Contains("expert demonstrations stop"));
  CHECK_THAT(slurp(d / "without" / "curves.svg"), !Catch::Contains("expert demonstrations stop"));
  fs::remove_all(d);
}
