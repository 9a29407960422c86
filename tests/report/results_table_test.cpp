// Table 1 from run records (report/results_table.hpp): pooling, ranking, references, formats.
#include <catch2/catch.hpp>

#include <cmath>

#include "report/results_table.hpp"

using namespace ppi;
using namespace ppi::report;

namespace {

RunRecord run(const std::string& approach, const std::string& env, std::uint64_t seed, std::vector<double> cumulative,
              std::vector<double> finals, int planned = -1) {
  RunRecord r;
  r.dir = "runs/" + approach;
  r.approach = approach;
  r.environment = env;
  r.status = "complete";
  r.seed = seed;
  r.iterations = 2500;
  r.update_every = 100;
  for (std::size_t i = 0; i < cumulative.size(); ++i) {
    TrialOutcome o;
    o.trial = static_cast<int>(i) + 1;
    o.cumulative = cumulative[i];
    o.training = 10 * cumulative[i];
    o.final_reward = finals[i];
    PolicyOutcome& random = o.references["random"];
    random.cumulative = -100.0 * (i + 1);
    random.training = -1000.0 * (i + 1);
    random.final_reward = -50;
    PolicyOutcome& truth = o.references["true_model"];
    truth.cumulative = 500;
    truth.training = 5000;
    truth.final_reward = 8 + static_cast<double>(i);
    r.complete.push_back(o);
  }
  r.trials_planned = planned < 0 ? static_cast<int>(cumulative.size()) : planned;
  return r;
}

}  // namespace

TEST_CASE("Table 1: a row per problem, the paper's column order, the best approach in bold", "[report]") {
  const std::vector<RunRecord> runs = {run("joint", "tiger()", 1, {-200, -100}, {3, 4}), run("ipomdp", "tiger()", 1, {-3000, -3500}, {3.5, 3.0}),
                                       run("em", "network()", 1, {10, 20}, {1, 2})};
  const ResultsTable t = build_table(runs);
  CHECK(t.problems == std::vector<std::string>{"tiger", "network"});
  CHECK(t.columns == std::vector<std::string>{"ipomdp", "joint", "em", "random", "true_model"});
  const std::string md = t.markdown();
  CHECK_THAT(md, Catch::StartsWith("| problem | trials | reward | iPOMDP | App. 3 | EM | random | true model |\n"));
  // tiger: App. 3 best on cumulative, iPOMDP and App. 3 tie-free on final (3.25 vs 3.5): App. 3 bold.
  CHECK_THAT(md, Catch::Contains("| tiger | 2 | cumulative | -3250 ± 3177 | **-150 ± 635** | — | -150 ± 635 | 500 ± 0 |"));
  CHECK_THAT(md, Catch::Contains("| | | final | 3.25 ± 3.18 | **3.50 ± 6.35** | — |"));
  CHECK_THAT(md, Catch::Contains("| network | 2 | cumulative | — | — | **15.0 ± 63.5** |"));
  CHECK(ResultsTable::best(t.final_reward.at("tiger"), t.columns) == "joint");
  CHECK(t.notes.empty());
}

TEST_CASE("Table 1 pools runs of one problem and approach and counts shared reference trials once", "[report]") {
  const std::vector<RunRecord> runs = {run("joint", "tiger()", 1, {-200, -100}, {3, 4}), run("joint", "tiger()", 2, {-300}, {5}),
                                       run("ipomdp", "tiger()", 1, {-3000, -3500}, {3.5, 3.0})};
  const ResultsTable t = build_table(runs);
  CHECK(t.cumulative.at("tiger").at("joint").stat.n == 3);
  CHECK(t.cumulative.at("tiger").at("joint").stat.mean == Approx(-200));
  // Seed 1's two trials (shared by both seed-1 runs) + seed 2's one trial.
  CHECK(t.cumulative.at("tiger").at("random").stat.n == 3);
  CHECK_THAT(t.markdown(), Catch::Contains("| tiger | iPOMDP 2, App. 3 3 | cumulative |"));
}

TEST_CASE("Table 1 says what did not finish", "[report]") {
  RunRecord r = run("joint", "tiger()", 1, {-200}, {3}, 3);
  r.status = "interrupted";
  CurvePoint p;
  p.trial = 2;
  p.update = 4;
  r.curves = {p};
  const ResultsTable t = build_table({r});
  REQUIRE(t.notes.size() == 3);
  CHECK_THAT(t.notes[0], Catch::Contains("1 of 3 trials complete (status interrupted)"));
  CHECK_THAT(t.notes[1], Catch::Contains("trial 2 stopped after 4 of at most 25 updates"));
  CHECK_THAT(t.notes[2], Catch::Contains("1 trial did not start"));
  CHECK_THAT(t.markdown(), Catch::Contains("Not finished:"));
  // No complete trial at all: dashes, not zeros, and no reference column (none ran).
  RunRecord none = run("joint", "tiger()", 1, {}, {}, 2);
  none.status = "interrupted";
  CHECK_THAT(build_table({none}).markdown(), Catch::Contains("| problem | trials | reward | App. 3 |\n") &&
                                               Catch::Contains("| tiger | 0 | cumulative | — |\n"));
}

TEST_CASE("Table 1 as CSV and LaTeX", "[report]") {
  const ResultsTable t = build_table({run("weighted_plan", "tiger()", 1, {-200, -100}, {3, 4})});
  const std::string csv = t.csv();
  CHECK_THAT(csv, Catch::StartsWith("problem,reward,weighted_plan_mean,weighted_plan_ci95,weighted_plan_trials,random_mean,"));
  CHECK_THAT(csv, Catch::Contains("\ntiger,cumulative,-150,635.3102"));
  CHECK_THAT(csv, Catch::Contains("\ntiger,final,3.5,6.35"));
  const std::string tex = t.latex();
  CHECK_THAT(tex, Catch::Contains("\\begin{tabular}{llrrrr}") && Catch::Contains("App. 1 & random & true model") &&
                      Catch::Contains("$\\mathbf{-150 \\pm 635}$") && Catch::Contains("\\bottomrule"));
  CHECK_THAT(t.html(), Catch::Contains("<td><b>-150 ± 635</b></td>"));
}

TEST_CASE("Table 1 shows the training reward on a line of its own below the cumulative reward", "[report]") {
  const ResultsTable t = build_table({run("joint", "tiger()", 1, {-200, -100}, {3, 4}), run("ipomdp", "tiger()", 1, {-3000, -3500}, {3.5, 3.0})});
  const std::string md = t.markdown();
  const std::string cumulative = "| tiger | 2 | cumulative | -3250 ± 3177 | **-150 ± 635** | -150 ± 635 | 500 ± 0 |\n";
  const std::string training = "| | | training reward | -32500 ± 31766 | **-1500 ± 6353** | -1500 ± 6353 | 5000 ± 0 |\n";
  const std::string final_line = "| | | final | 3.25 ± 3.18 | **3.50 ± 6.35** | -50.0 ± 0.0 | 8.50 ± 6.35 |\n";
  CHECK_THAT(md, Catch::Contains(cumulative + training + final_line));
  CHECK(t.training.at("tiger").at("ipomdp").stat.mean == Approx(-32500));
  CHECK_THAT(t.csv(), Catch::Contains("\ntiger,cumulative,-3250,") && Catch::Contains("\ntiger,training reward,-32500,") &&
                          Catch::Contains("\ntiger,final,3.25,"));
  CHECK_THAT(t.latex(), Catch::Contains(" & & training reward & $-32500 \\pm 31766$"));
  CHECK_THAT(t.html(), Catch::Contains("<tr><td></td><td></td><td>training reward</td><td>-32500 ± 31766</td>"));
}

TEST_CASE("Table 1's footnote says in words what each line is", "[report]") {
  const std::string md = build_table({run("joint", "tiger()", 1, {-200, -100}, {3, 4})}).markdown();
  CHECK_THAT(md, Catch::Contains("Cumulative reward, the paper's Table 1 column: the area under the test curve"));
  CHECK_THAT(md, Catch::Contains("Training reward: the agent's own rewards summed over its training interactions"));
  CHECK_THAT(md, !Catch::Contains("CHOICE") && !Catch::Contains("C21") && !Catch::Contains("C20"));
}

TEST_CASE("Table 1 leaves a cumulative reward it cannot know blank and still counts the trials", "[report]") {
  RunRecord r = run("joint", "tiger()", 1, {-200, -100}, {3, 4});
  for (TrialOutcome& o : r.complete) o.cumulative = o.references["random"].cumulative = o.references["true_model"].cumulative = std::nan("");
  const std::string md = build_table({r}).markdown();
  CHECK_THAT(md, Catch::Contains("| tiger | 2 | cumulative | — | — | — |\n| | | training reward | **-1500 ± 6353** |"));
}

TEST_CASE("mean ± CI shows three significant digits", "[report]") {
  CHECK(format_mean_ci({-3291.4, 738.2, 10}) == "-3291 ± 738");
  CHECK(format_mean_ci({3.456, 1.851, 10}) == "3.46 ± 1.85");
  CHECK(format_mean_ci({97.5, 2026.6, 2}) == "98 ± 2027");
  CHECK(format_mean_ci({0.123456, 0.01, 5}) == "0.123 ± 0.010");
  CHECK(format_mean_ci({7.25, 0, 1}) == "7.25");
}

TEST_CASE("Table 1 adds the per-step lines only where some run recorded them", "[report]") {
  RunRecord with = run("joint", "tiger()", 1, {-200, -100}, {3, 4});
  for (TrialOutcome& o : with.complete) {
    o.cumulative_per_step = 0.5 * o.cumulative;
    o.final_per_step = 0.25 * o.final_reward;
    o.references["random"].cumulative_per_step = -900;
    o.references["random"].final_per_step = -3;
  }
  CHECK_THAT(build_table({with}).markdown(), Catch::Contains("| | | final | **3.50 ± 6.35** | -50.0 ± 0.0 | 8.50 ± 6.35 |\n"
                                                            "| | | cumulative per step | **-75 ± 318** | -900 ± 0 | — |\n"
                                                            "| | | final per step | **0.88 ± 1.59** | -3.00 ± 0.00 | — |\n"));
  // network's run has no per-step numbers: its row has the three lines only.
  const std::string md = build_table({with, run("ipomdp", "network()", 1, {10, 20}, {1, 2})}).markdown();
  CHECK_THAT(md, Catch::Contains("| network | 2 | cumulative |"));
  CHECK(md.find("per step", md.find("| network |")) == std::string::npos);
}
