// `ppi infer` from the command line: the run directory and its files, reproducibility across
// thread counts, overrides, refusing to overwrite a run, failures and their exit codes, saved
// samples that `ppi evaluate` reads, and a --plugin kernel running like a built-in.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <sys/wait.h>
#include <fstream>
#include <string>
#include <vector>

#include "app/app_runner.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kSource = PPI_SOURCE_DIR;
const std::string kPlugin = PPI_CUSTOM_KERNEL_PLUGIN;

std::string example(const std::string& name) { return kSource + "/examples/" + name; }

/// A fresh directory under the temp directory (removed first).
fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ppi_infer_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

const std::string kTiny =
    " --set experiment.trials=2 --set experiment.iterations=150 --set experiment.update_every=50"
    " --set experiment.episode_cap=20 --set experiment.test_episodes=4 --set infer.burnin=10 --set infer.samples=4"
    " --set infer.thin=2 --set pbvi.beliefs=30 --set pbvi.backups=5";

int lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

}  // namespace

TEST_CASE("ppi infer: writes the run directory, every file parses", "[cli][infer]") {
  const fs::path dir = fresh("files");
  const auto r = run_ppi("infer " + example("ipomdp_tiger.ppl") + " --out " + dir.string() + kTiny + " --seed 5");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.out, Catch::Contains("| problem | trials | reward | iPOMDP | random | true model |") &&
                        Catch::Contains("| tiger | 2 | cumulative | **"));
  CHECK_THAT(r.err, Catch::Contains("trial 2/2 update"));

  const auto run = nlohmann::json::parse(slurp(dir / "run.json"));
  CHECK(run["status"] == "complete");
  CHECK(run["seed"] == 5);
  CHECK_THAT(run["versions"]["eigen"].get<std::string>(), Catch::StartsWith("3."));
  CHECK_THAT(run["versions"]["compiler"].get<std::string>(), Catch::StartsWith("g++ "));
  CHECK(run["approach"] == "ipomdp");
  CHECK_THAT(run["spec"].get<std::string>(), Catch::Contains("experiment {"));
  CHECK_THAT(run["command_line"].get<std::string>(), Catch::Contains("--seed 5"));
  CHECK(run["episode_end"] == "on a reward of 10");  // the task: tiger's +10 open
  CHECK(run.contains("started"));
  CHECK(run.contains("finished"));
  CHECK(run["seconds"]["total"].get<double>() > 0);

  // Updates fall at the first episode end after each 50 interactions: 2 or 3 per trial.
  const auto summary = nlohmann::json::parse(slurp(dir / "summary.json"));
  const int u1 = summary["per_trial"][0]["updates"], u2 = summary["per_trial"][1]["updates"];
  CHECK(u1 >= 2);
  CHECK(u2 >= 2);
  const std::string curves = slurp(dir / "curves.csv");
  CHECK_THAT(curves, Catch::StartsWith("trial,update,n,expert_steps,"));
  CHECK(lines(curves) == 1 + u1 + u2);

  CHECK(summary["trials"] == 2);
  CHECK(summary["agent"]["final_reward"]["n"] == 2);
  CHECK(summary["random"]["cumulative_reward"]["mean"].get<double>() < 0);
  CHECK(summary["per_trial"].size() == 2);
  // Table 1's cumulative reward is the area under the test curve: the trial's test means summed.
  {
    std::istringstream rows(curves);
    std::string row;
    std::getline(rows, row);
    CHECK_THAT(row, Catch::Contains(",training_reward,"));
    double area = 0;
    while (std::getline(rows, row)) {
      std::vector<std::string> f;
      std::stringstream fields(row);
      for (std::string x; std::getline(fields, x, ',');) f.push_back(x);
      if (f[0] != "1") continue;
      area += std::stod(f[5]);  // test_return_mean
    }
    CHECK(summary["per_trial"][0]["cumulative_reward"].get<double>() == Approx(area));
    CHECK(summary["per_trial"][0]["training_reward"].is_number());  // the training interactions' rewards summed
  }
  // The report of the run: the same code as ppi report.
  CHECK_THAT(slurp(dir / "table.md"), Catch::Contains("| tiger | 2 | cumulative | **"));
  CHECK_THAT(slurp(dir / "table.csv"), Catch::StartsWith("problem,reward,ipomdp_mean,ipomdp_ci95,ipomdp_trials,random_mean"));
  CHECK(fs::exists(dir / "curves.png"));
  CHECK(fs::exists(dir / "curves.svg"));
  CHECK_THAT(slurp(dir / "report.html"), Catch::Contains("<svg") && Catch::Contains("ipomdp_tiger.ppl"));

  const std::string trace = slurp(dir / "trace" / "trial-1.csv");
  CHECK_THAT(trace, Catch::StartsWith("trial,update,chain,phase,sweep,temperature,"));
  CHECK(lines(trace) == 1 + u1 * 18);  // every update: 10 burn-in + 4 × 2 sweeps
  CHECK(lines(slurp(dir / "trace" / "trial-2-weights.csv")) == 1 + u2 * 4);

  // A directory holding a run is not overwritten without --force.
  const auto again = run_ppi("infer " + example("ipomdp_tiger.ppl") + " --out " + dir.string() + kTiny);
  CHECK(again.status == 2);
  CHECK_THAT(again.err, Catch::Contains("already holds a run") && Catch::Contains("--force"));
  CHECK(run_ppi("infer " + example("ipomdp_tiger.ppl") + " --out " + dir.string() + kTiny + " --force -q").status == 0);
  fs::remove_all(dir);
}

TEST_CASE("ppi infer: the same seed gives byte-identical curves and summary for --threads 1 and 2", "[cli][infer]") {
  const fs::path a = fresh("t1"), b = fresh("t2");
  REQUIRE(run_ppi("infer " + example("tiger.ppl") + " --out " + a.string() + kTiny + " --set infer.pool=4 -q --threads 1").status == 0);
  REQUIRE(run_ppi("infer " + example("tiger.ppl") + " --out " + b.string() + kTiny + " --set infer.pool=4 -q --threads 2").status == 0);
  CHECK(slurp(a / "curves.csv") == slurp(b / "curves.csv"));
  CHECK(slurp(a / "summary.json") == slurp(b / "summary.json"));
  CHECK(slurp(a / "trace" / "trial-2.csv") == slurp(b / "trace" / "trial-2.csv"));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_CASE("ppi infer: one trial of approach #3 on 2 threads, its MH step's two models side by side, gives the files of 1 thread",
          "[cli][infer]") {
  const fs::path a = fresh("one_trial_t1"), b = fresh("one_trial_t2");
  const std::string one = kTiny + " --set experiment.trials=1 --set infer.burnin=40 -q";
  REQUIRE(run_ppi("infer " + example("tiger.ppl") + " --out " + a.string() + one + " --threads 1").status == 0);
  REQUIRE(run_ppi("infer " + example("tiger.ppl") + " --out " + b.string() + one + " --threads 2").status == 0);
  for (const char* f : {"curves.csv", "summary.json", "trace/trial-1.csv", "trace/trial-1-weights.csv"}) {
    INFO(f);
    CHECK(slurp(a / f) == slurp(b / f));
  }
  // The MH step ran: curves.csv's mh_acceptance (the 16th column) is filled.
  std::istringstream curves(slurp(a / "curves.csv"));
  std::string header, row, field;
  std::getline(curves, header);
  std::getline(curves, row);
  std::istringstream fields(row);
  for (int i = 0; i < 16; ++i) std::getline(fields, field, ',');
  CHECK_FALSE(field.empty());
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_CASE("ppi infer --threads-per-trial: trials one at a time, each on every thread, give the same files", "[cli][infer]") {
  const fs::path a = fresh("per_trial_t1"), b = fresh("per_trial_t2");
  REQUIRE(run_ppi("infer " + example("tiger.ppl") + " --out " + a.string() + kTiny + " -q --threads 1").status == 0);
  const auto r = run_ppi("infer " + example("tiger.ppl") + " --out " + b.string() + kTiny + " -q --threads 2 --threads-per-trial 2");
  INFO(r.err);
  REQUIRE(r.status == 0);
  for (const char* f : {"curves.csv", "summary.json", "trace/trial-1.csv", "trace/trial-2.csv"}) {
    INFO(f);
    CHECK(slurp(a / f) == slurp(b / f));
  }
  const auto zero = run_ppi("infer " + example("tiger.ppl") + " --out " + b.string() + kTiny + " --force -q --threads-per-trial 0");
  CHECK(zero.status == 2);
  CHECK_THAT(zero.err, Catch::Contains("--threads-per-trial"));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_CASE("ppi infer: bad overrides are usage errors, a failure during the run exits 1 with its coordinates", "[cli][infer]") {
  const fs::path dir = fresh("bad");
  const auto key = run_ppi("infer " + example("tiger.ppl") + " --out " + dir.string() + " --set experiment.trails=2");
  CHECK(key.status == 2);
  CHECK_THAT(key.err, Catch::Contains("has no setting 'trails'"));
  const auto range = run_ppi("infer " + example("tiger.ppl") + " --out " + dir.string() + " --set infer.burnin=-1");
  CHECK(range.status == 2);
  CHECK_THAT(range.err, Catch::Contains("out of range"));
  // A spec error is positioned and shown even with --quiet, and nothing is written.
  const fs::path spec = fresh("bad.ppl");
  {
    std::ofstream(spec) << "environment t = tiger;\ncouple f(pi | M) = exp_value(scale = 1);\ninfer weighted_policy;\n";
  }
  const auto quiet = run_ppi("infer " + spec.string() + " --out " + dir.string() + " -q");
  CHECK(quiet.status == 2);
  CHECK_THAT(quiet.err, Catch::Contains("bad.ppl:2:10: error") && Catch::Contains("^"));
  CHECK_FALSE(fs::exists(dir / "run.json"));
  fs::remove(spec);
  // Forward search needs model samples; here approach #3 acts with its controllers.
  const auto run = run_ppi("infer " + example("tiger.ppl") + " --out " + dir.string() + kTiny +
                           " --set infer.pool=4 --set infer.act_with=policies --set experiment.act=forward_search --seed 3 -q");
  CHECK(run.status == 1);
  CHECK_THAT(run.err, Catch::Contains("forward_search") && Catch::Contains("(trial 1, update 1, seed 3)"));
  const auto status = nlohmann::json::parse(slurp(dir / "run.json"));
  CHECK(status["status"] == "failed");
  CHECK_THAT(status["message"].get<std::string>(), Catch::Contains("forward_search"));
  fs::remove_all(dir);
}

TEST_CASE("ppi infer: --save-samples writes models and plans that ppi evaluate reads", "[cli][infer]") {
  const fs::path dir = fresh("samples");
  REQUIRE(run_ppi("infer " + example("weighted_policy_tiger.ppl") + " --out " + dir.string() + kTiny +
                  " --set experiment.trials=1 --save-samples -q")
              .status == 0);
  const fs::path u = dir / "samples" / "trial-1" / "update-01";
  REQUIRE(fs::exists(u / "model-001.POMDP"));
  REQUIRE(fs::exists(u / "model-001.policy.json"));
  CHECK(fs::exists(u / "model-001.fsc.json"));
  CHECK(fs::exists(u / "policy-001.fsc.json"));
  CHECK(lines(slurp(u / "weights.csv")) == 1 + 4);
  const auto ev = run_ppi("evaluate " + (u / "model-001.policy.json").string() + " " + (u / "model-001.POMDP").string() +
                          " --episodes 20 --steps 20 --json");
  INFO(ev.err);
  CHECK(ev.status == 0);
  const auto fsc = run_ppi("evaluate " + (u / "model-001.fsc.json").string() + " " + (u / "model-001.POMDP").string() + " --exact --json");
  CHECK(fsc.status == 0);
  // The whole update beside its weights, in the true problem: the heaviest sample's plan is the
  // one whose value in the problem the rank counts from, and the weights sum to 1.
  const auto all = run_ppi("evaluate " + u.string() + " builtin:tiger --json");
  INFO(all.err);
  REQUIRE(all.status == 0);
  const auto j = nlohmann::json::parse(all.out);
  REQUIRE(j["samples"].size() == 4);
  double total = 0, heaviest_value = 0, heaviest_weight = -1;
  for (const auto& s : j["samples"]) {
    total += s["weight"].get<double>();
    CHECK(s["plan_in_model"].is_number());
    CHECK(s["policy_in_problem"].is_number());
    if (s["weight"].get<double>() > heaviest_weight) {
      heaviest_weight = s["weight"];
      heaviest_value = s["plan_in_problem"];
    }
  }
  CHECK(total == Approx(1.0));
  int better = 0;
  for (const auto& s : j["samples"]) better += s["plan_in_problem"].get<double>() > heaviest_value;
  CHECK(j["heaviest_plan_rank"] == 1 + better);
  CHECK(j["ess"].get<double>() >= 1.0);
  CHECK(j["ess"].get<double>() <= 4.0 + 1e-9);
  const auto text = run_ppi("evaluate " + u.string() + " builtin:tiger");
  CHECK_THAT(text.out, Catch::Contains("The heaviest sample") && Catch::Contains("plan in problem"));
  const auto shuttle = run_ppi("evaluate " + u.string() + " builtin:shuttle");
  CHECK(shuttle.status == 2);
  CHECK_THAT(shuttle.err, Catch::Contains("model-001.fsc.json"));
  // Weighed again by the policy samples' values: at the run's own scale (1, no schedule) the
  // log-weights are the run's; at 0 every model weighs the same.
  const auto again = run_ppi("evaluate " + u.string() + " builtin:tiger --value-scales 1,0 --json");
  INFO(again.err);
  REQUIRE(again.status == 0);
  const auto r = nlohmann::json::parse(again.out);
  CHECK(r["policy_samples"] == 4);
  REQUIRE(r["reweighted"].size() == 2);
  for (std::size_t i = 0; i < 4; ++i)
    CHECK(r["reweighted"][0]["log_weights"][i].get<double>() == Approx(r["samples"][i]["log_weight"].get<double>()).margin(1e-9));
  CHECK(r["reweighted"][0]["ess"].get<double>() == Approx(r["ess"].get<double>()));
  CHECK(r["reweighted"][1]["ess"].get<double>() == Approx(4.0));
  CHECK(r["reweighted"][1]["weight_value_correlation"].is_null());
  CHECK_THAT(run_ppi("evaluate " + u.string() + " builtin:tiger --value-scales 0.1").out, Catch::Contains("weighed again"));
  for (const char* bad : {"nan", "-1", "x"}) {
    const auto refused = run_ppi("evaluate " + u.string() + " builtin:tiger --value-scales " + bad);
    CHECK(refused.status == 2);
    CHECK_THAT(refused.err, Catch::Contains("--value-scales"));
  }
  const auto file = run_ppi("evaluate " + (u / "model-001.fsc.json").string() + " builtin:tiger --value-scales 1");
  CHECK(file.status == 2);
  CHECK_THAT(file.err, Catch::Contains("samples directory"));
  fs::remove_all(dir);
}

TEST_CASE("ppi infer --plugin: a user kernel runs exactly like a built-in", "[cli][infer][plugin]") {
  const fs::path dir = fresh("plugin");
  const auto r = run_ppi("infer --plugin " + kPlugin + " " + kSource + "/examples/custom_kernel/sticky.ppl --out " + dir.string() + " -q");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const int updates = lines(slurp(dir / "curves.csv")) - 1;  // 1 trial, updates at the episode ends after n = 100, 200
  CHECK(updates >= 1);
  const std::string trace = slurp(dir / "trace" / "trial-1.csv");
  CHECK(lines(trace) == 1 + updates * 30);  // 20 burn-in + 5 × 2 sweeps of sticky_gibbs per update
  CHECK_THAT(slurp(dir / "run.json"), Catch::Contains("sticky_gibbs"));
  fs::remove_all(dir);
}

// ---- interrupts and time limits -------------------------------------------------------------------

namespace {

/// Every file of a run directory parses: run.json and summary.json as JSON, every CSV line with
/// its header's number of fields.
void check_run_files(const fs::path& dir) {
  REQUIRE(fs::exists(dir / "run.json"));
  CHECK_NOTHROW(nlohmann::json::parse(slurp(dir / "run.json")));
  if (fs::exists(dir / "summary.json")) CHECK_NOTHROW(nlohmann::json::parse(slurp(dir / "summary.json")));
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.path().extension() != ".csv") continue;
    const std::string text = slurp(entry.path());
    INFO(entry.path().string());
    REQUIRE(!text.empty());
    CHECK(text.back() == '\n');
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    const auto fields = std::count(line.begin(), line.end(), ',');
    while (std::getline(in, line)) CHECK(std::count(line.begin(), line.end(), ',') == fields);
  }
}

/// Runs `ppi ARGS`, sends `signal` after `seconds`; the exit status.
int run_and_signal(const std::string& args, const char* signal, double seconds) {
  const std::string cmd = "timeout --preserve-status -s " + std::string(signal) + " " + std::to_string(seconds) + " " +
                          std::string(PPI_EXE) + " " + args + " </dev/null >/dev/null 2>&1";
  const int raw = std::system(cmd.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
}

// Each update of approach #3 on tiger takes about a second here.
const std::string kSlow = " --set experiment.trials=2 --set experiment.iterations=1000 --set experiment.update_every=100"
                          " --set experiment.test_episodes=4 --set infer.burnin=100 --threads 2";

}  // namespace

TEST_CASE("ppi infer: SIGINT and SIGTERM stop cleanly at any point, every file parses", "[cli][infer]") {
  // Stop points spread over the run: before the first update, inside updates, between them.
  const std::vector<std::pair<const char*, double>> stops = {{"INT", 0.3}, {"INT", 1.7}, {"TERM", 2.6}, {"INT", 4.1}};
  int i = 0;
  for (const auto& [signal, seconds] : stops) {
    const fs::path dir = fresh("signal" + std::to_string(i++));
    const int status = run_and_signal("infer " + example("tiger.ppl") + " --out " + dir.string() + kSlow, signal, seconds);
    CAPTURE(signal, seconds, status);
    if (!fs::exists(dir / "run.json")) {  // stopped before the run directory was made (a slow start)
      CHECK(status == (std::string(signal) == "INT" ? 130 : 143));
      CHECK_FALSE(fs::exists(dir));
      continue;
    }
    const auto run = nlohmann::json::parse(slurp(dir / "run.json"));
    if (status == 0) {  // the run finished first
      CHECK(run["status"] == "complete");
    } else {
      CHECK(status == (std::string(signal) == "INT" ? 130 : 143));
      CHECK(run["status"] == "interrupted");
      CHECK(run["protocol"]["trials"] == 2);
      CHECK(run.contains("finished"));
    }
    check_run_files(dir);
    if (fs::exists(dir / "curves.csv"))
      CHECK(run["updates_done"].get<int>() + 1 == lines(slurp(dir / "curves.csv")));
    fs::remove_all(dir);
  }
}

TEST_CASE("ppi infer --time-limit stops at an update boundary with status time_limit", "[cli][infer]") {
  const fs::path dir = fresh("time_limit");
  const auto r = run_ppi("infer " + example("ipomdp_tiger.ppl") + " --out " + dir.string() + kSlow + " --time-limit 1.5");
  CHECK(r.status == 0);
  CHECK_THAT(r.err, Catch::Contains("the time limit (1.5 s) has passed") && Catch::Contains("stopped at the time limit"));
  const auto run = nlohmann::json::parse(slurp(dir / "run.json"));
  CHECK(run["status"] == "time_limit");
  CHECK(run["time_limit"] == 1.5);
  const int done = run["updates_done"];
  CHECK(done >= 1);
  CHECK(done < 18);
  CHECK(lines(slurp(dir / "curves.csv")) == 1 + done);  // only whole updates
  check_run_files(dir);
  CHECK(run_ppi("infer " + example("tiger.ppl") + " --time-limit 0").status == 2);
  fs::remove_all(dir);
}

// ---- checkpoint and resume --------------------------------------------------------------------------

namespace {

const std::string kResumeRun = " --set experiment.trials=2 --set experiment.iterations=600 --set experiment.update_every=50"
                               " --set experiment.episode_cap=20 --set experiment.test_episodes=4 --set infer.burnin=30"
                               " --set infer.samples=4 --set infer.thin=2 --set pbvi.beliefs=30 --set pbvi.backups=5 --threads 2 -q";

}  // namespace

TEST_CASE("ppi infer --resume after 20 SIGKILLs at random points gives the files of a run never stopped", "[cli][infer]") {
  const fs::path ref = fresh("resume_ref"), dir = fresh("resume_killed");
  const std::string spec = example("tiger.ppl");
  REQUIRE(run_ppi("infer " + spec + " --out " + ref.string() + kResumeRun).status == 0);
  // Kill points drawn once from a fixed seed: 20 in 0.05–0.9 s, each followed by a resume.
  FixedSequence kill_points(12345);
  const auto next = [&] { return kill_points.next(); };
  int kills = 0, runs = 0;
  while (kills < 20) {
    const bool started = fs::exists(dir / "run.json");
    const std::string args = "infer " + spec + (started ? " --resume " : " --out ") + dir.string() + kResumeRun;
    const int status = run_and_kill(args, 0.05 + 0.85 * next());
    ++runs;
    if (status == 128 + SIGKILL) {
      ++kills;
      if (fs::exists(dir / "run.json")) check_run_files(dir);  // nothing torn at any moment
      continue;
    }
    INFO("run " << runs << " exited " << status);
    REQUIRE(status == 0);  // it finished before its kill: start the same sequence again
    fs::remove_all(dir);
  }
  const auto last = run_ppi("infer " + spec + (fs::exists(dir / "run.json") ? " --resume " : " --out ") + dir.string() + kResumeRun);
  INFO(last.err);
  REQUIRE(last.status == 0);
  for (const char* f : {"curves.csv", "summary.json", "table.md", "table.csv", "trace/trial-1.csv", "trace/trial-2.csv",
                        "trace/trial-1-weights.csv", "trace/trial-2-weights.csv"}) {
    INFO(f);
    CHECK(slurp(dir / f) == slurp(ref / f));
  }
  const auto run = nlohmann::json::parse(slurp(dir / "run.json"));
  CHECK(run["status"] == "complete");
  CHECK(run["resumes"].get<int>() >= 1);
  fs::remove_all(ref);
  fs::remove_all(dir);
}

TEST_CASE("ppi infer --resume of a warm-started run replays the chains and gives the files of a run never stopped", "[cli][infer]") {
  const fs::path ref = fresh("resume_warm_ref"), dir = fresh("resume_warm_killed");
  const std::string spec = example("tiger.ppl");
  const std::string warm = kResumeRun + " --set infer.warm_start=on";
  REQUIRE(run_ppi("infer " + spec + " --out " + ref.string() + warm).status == 0);
  FixedSequence kill_points(4242);
  int kills = 0;
  while (kills < 6) {
    const bool started = fs::exists(dir / "run.json");
    const int status = run_and_kill("infer " + spec + (started ? " --resume " : " --out ") + dir.string() + warm, 0.3 + 1.2 * kill_points.next());
    if (status == 128 + SIGKILL) {
      ++kills;
      continue;
    }
    REQUIRE(status == 0);
    fs::remove_all(dir);
  }
  const auto last = run_ppi("infer " + spec + (fs::exists(dir / "run.json") ? " --resume " : " --out ") + dir.string() + warm);
  INFO(last.err);
  REQUIRE(last.status == 0);
  for (const char* f : {"curves.csv", "summary.json", "table.md", "trace/trial-1.csv", "trace/trial-2.csv", "trace/trial-2-weights.csv"}) {
    INFO(f);
    CHECK(slurp(dir / f) == slurp(ref / f));
  }
  CHECK(nlohmann::json::parse(slurp(dir / "run.json"))["resumes"].get<int>() >= 1);
  fs::remove_all(ref);
  fs::remove_all(dir);
}

TEST_CASE("ppi infer --resume of a run kept as its small files keeps its complete trials and runs the others again", "[cli][infer]") {
  const fs::path ref = fresh("resume_small_ref"), dir = fresh("resume_small");
  const std::string spec = example("tiger.ppl");
  REQUIRE(run_ppi("infer " + spec + " --out " + ref.string() + kResumeRun).status == 0);
  // What a repository keeps of a run stopped in trial 2: run.json, summary.json with trial 1,
  // curves.csv with trial 1's rows and a few of trial 2's; no checkpoints, no traces.
  const auto keep_small_files = [&](bool tamper) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    nlohmann::json run = nlohmann::json::parse(slurp(ref / "run.json"));
    run["status"] = "interrupted";
    write_file_in(dir, "run.json", run.dump(2) + "\n");
    nlohmann::json summary = nlohmann::json::parse(slurp(ref / "summary.json"));
    nlohmann::json& per = summary["per_trial"];
    per.erase(std::remove_if(per.begin(), per.end(), [](const nlohmann::json& t) { return t["trial"] == 2; }), per.end());
    write_file_in(dir, "summary.json", summary.dump(2) + "\n");
    std::istringstream in(slurp(ref / "curves.csv"));
    std::string curves, line;
    int trial_2_rows = 0;
    while (std::getline(in, line)) {
      if (line.starts_with("2,") && ++trial_2_rows > 3) continue;
      if (tamper && line.starts_with("1,5,")) line.insert(4, "1");  // n of trial 1's update 5: 10 times larger
      curves += line + "\n";
    }
    write_file_in(dir, "curves.csv", curves);
  };
  SECTION("trial 1 is rebuilt") {
    keep_small_files(false);
    const auto r = run_ppi("infer --resume " + dir.string() + " --threads 2");
    INFO(r.err);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.err, Catch::Contains("1 of 2 trials complete") && Catch::Contains("rebuilt from summary.json and curves.csv"));
    for (const char* f : {"curves.csv", "summary.json", "table.md", "table.csv", "trace/trial-2.csv", "trace/trial-2-weights.csv"}) {
      INFO(f);
      CHECK(slurp(dir / f) == slurp(ref / f));
    }
    CHECK_FALSE(fs::exists(dir / "trace/trial-1.csv"));
    const auto run = nlohmann::json::parse(slurp(dir / "run.json")), run_ref = nlohmann::json::parse(slurp(ref / "run.json"));
    CHECK(run["status"] == "complete");
    CHECK(run["rebuilt_trials"] == nlohmann::json::array({1}));
    CHECK_FALSE(run.contains("trials_without_seconds"));
    CHECK(run["trial_seconds"]["1"] == run_ref["trial_seconds"]["1"]);
    REQUIRE(run["trial_seconds"].contains("2"));
  }
  SECTION("a trial whose rows were changed runs again") {
    keep_small_files(true);
    const auto r = run_ppi("infer --resume " + dir.string() + " --threads 2");
    INFO(r.err);
    REQUIRE(r.status == 0);
    CHECK_THAT(r.err, Catch::Contains("trial 1 runs again") && Catch::Contains("0 of 2 trials complete"));
    for (const char* f : {"curves.csv", "summary.json", "table.md", "trace/trial-1.csv", "trace/trial-2.csv"}) {
      INFO(f);
      CHECK(slurp(dir / f) == slurp(ref / f));
    }
    CHECK_FALSE(nlohmann::json::parse(slurp(dir / "run.json")).contains("rebuilt_trials"));
  }
  fs::remove_all(ref);
  fs::remove_all(dir);
}

TEST_CASE("ppi infer --resume refuses another spec, seed or a complete run's second pass is only its report", "[cli][infer]") {
  const fs::path dir = fresh("resume_refuse");
  const std::string spec = example("tiger.ppl");
  REQUIRE(run_and_kill("infer " + spec + " --out " + dir.string() + kResumeRun, 1.0) == 128 + SIGKILL);
  REQUIRE(fs::exists(dir / "run.json"));
  const auto seed = run_ppi("infer " + spec + " --resume " + dir.string() + kResumeRun + " --seed 7");
  CHECK(seed.status == 2);
  CHECK_THAT(seed.err, Catch::Contains("it was run with --seed 1, not 7"));
  const auto other = run_ppi("infer " + spec + " --resume " + dir.string() + kResumeRun + " --set experiment.test_episodes=5");
  CHECK(other.status == 2);
  CHECK_THAT(other.err, Catch::Contains("a different spec"));
  const auto both = run_ppi("infer " + spec + " --resume " + dir.string() + " --out x" + kResumeRun);
  CHECK(both.status == 2);
  REQUIRE(run_ppi("infer " + spec + " --resume " + dir.string() + kResumeRun).status == 0);
  const auto again = run_ppi("infer " + spec + " --resume " + dir.string() + kResumeRun);
  CHECK(again.status == 0);
  const auto missing = run_ppi("infer " + spec + " --resume " + (dir / "nothing").string() + kResumeRun);
  CHECK(missing.status == 2);
  CHECK_THAT(missing.err, Catch::Contains("it holds no run"));
  fs::remove_all(dir);
}

TEST_CASE("ppi infer --resume DIR alone takes the spec, overrides and seed from DIR's run.json", "[cli][infer]") {
  const fs::path ref = fresh("resume_alone_ref"), dir = fresh("resume_alone");
  const std::string spec = example("tiger.ppl");
  REQUIRE(run_ppi("infer " + spec + " --out " + ref.string() + kResumeRun + " --seed 5").status == 0);
  REQUIRE(run_and_kill("infer " + spec + " --out " + dir.string() + kResumeRun + " --seed 5", 1.0) == 128 + SIGKILL);
  REQUIRE(fs::exists(dir / "run.json"));
  const auto seed = run_ppi("infer --resume " + dir.string() + " --seed 7 -q");
  CHECK(seed.status == 2);
  CHECK_THAT(seed.err, Catch::Contains("it was run with --seed 5, not 7"));
  const auto other = run_ppi("infer --resume " + dir.string() + " --set experiment.test_episodes=5 -q");
  CHECK(other.status == 2);
  CHECK_THAT(other.err, Catch::Contains("a different spec"));
  const auto resumed = run_ppi("infer --resume " + dir.string() + " --threads 2 -q");
  INFO(resumed.err);
  REQUIRE(resumed.status == 0);
  for (const char* f : {"curves.csv", "summary.json", "table.md", "trace/trial-1.csv", "trace/trial-2.csv"}) {
    INFO(f);
    CHECK(slurp(dir / f) == slurp(ref / f));
  }
  const auto run = nlohmann::json::parse(slurp(dir / "run.json"));
  CHECK(run["seed"] == 5);
  CHECK(run["overrides"] == nlohmann::json::parse(slurp(ref / "run.json"))["overrides"]);
  CHECK(run_ppi("infer -q").status == 2);  // neither a spec nor a run to resume
  fs::remove_all(ref);
  fs::remove_all(dir);
}

TEST_CASE("ppi infer --resume warns when this build compiles the recorded spec to another graph", "[cli][infer]") {
  const fs::path dir = fresh("resume_graph");
  const std::string spec = example("tiger.ppl");
  // Long enough that each sitting below stops at its time limit.
  const std::string settings = " --set experiment.trials=2 --set experiment.iterations=5000 --set experiment.update_every=50"
                               " --set experiment.episode_cap=20 --set experiment.test_episodes=4 --set infer.burnin=30"
                               " --set infer.samples=4 --set infer.thin=2 --set pbvi.beliefs=30 --set pbvi.backups=5 -q";
  REQUIRE(run_ppi("infer " + spec + " --out " + dir.string() + settings + " --time-limit 1").status == 0);
  REQUIRE(nlohmann::json::parse(slurp(dir / "run.json"))["status"] == "time_limit");
  const auto same = run_ppi("infer --resume " + dir.string() + " --time-limit 1");
  REQUIRE(same.status == 0);
  CHECK_THAT(same.err, !Catch::Contains("warning"));
  // What run.json holds after a build whose bpi had one setting fewer started the run.
  auto run = nlohmann::json::parse(slurp(dir / "run.json"));
  REQUIRE(run["status"] == "time_limit");
  std::string bpi = run["graph"]["planners"][1];
  const std::string seed_setting = ", pool_seed = sparse";
  REQUIRE(bpi.find(seed_setting) != std::string::npos);
  bpi.erase(bpi.find(seed_setting), seed_setting.size());
  run["graph"]["planners"][1] = bpi;
  std::ofstream(dir / "run.json") << run.dump(2);
  const auto other = run_ppi("infer --resume " + dir.string() + " --time-limit 1");
  INFO(other.err);
  CHECK(other.status == 0);
  CHECK_THAT(other.err, Catch::Contains("warning: " + dir.string() + " was started by a build that compiles its spec to another graph") &&
                            Catch::Contains("/planners/1: \"" + bpi + "\" in run.json") &&
                            Catch::Contains("resume with the build that started it"));
  fs::remove_all(dir);
}

TEST_CASE("ppi infer on a problem file names its Table 1 row by the spec's declaration", "[cli][infer]") {
  const fs::path dir = fresh("file_row"), spec = fresh("file_row_spec.ppl");
  const std::string problem = std::string(PPI_PROBLEMS_DIR) + "/cheese.95.POMDP";
  std::ofstream(spec) << "environment cheese = pomdp(\"" << problem << "\");\nexpert demo = optimal(cheese);\ninfer ipomdp;\n";
  const auto r = run_ppi("infer " + spec.string() + " --out " + dir.string() + kTiny + " -q");
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(nlohmann::json::parse(slurp(dir / "run.json"))["problem"] == "cheese");
  CHECK_THAT(slurp(dir / "table.md"), Catch::Contains("| cheese | 2 | cumulative |"));
  fs::remove_all(dir);
  fs::remove(spec);
}
