// The experiment driver end to end (engine/experiment.hpp, engine/executor.hpp): every example
// spec runs under a tiny protocol, the protocol's parameters do what they say, failures name
// where they happened, and a zero-probability observation under every sampled model is survived.
#include <catch2/catch.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "engine/experiment.hpp"
#include "engine/run_directory.hpp"
#include "engine/registry.hpp"
#include "inference/prior_chain.hpp"
#include "lang/lower.hpp"
#include "lang/overrides.hpp"

namespace fs = std::filesystem;
using namespace ppi;

namespace {

/// The tiny protocol every test uses (what `--set` does on the command line).
std::vector<std::string> tiny(const InferenceProgram& program) {
  std::vector<std::string> s = {"experiment.trials=1",     "experiment.iterations=120", "experiment.update_every=60",
                                "experiment.episode_cap=20", "experiment.test_episodes=3"};
  if (program.approach == "em") {
    s.push_back("infer.iterations=20");
  } else {
    s.insert(s.end(), {"infer.burnin=6", "infer.samples=3", "infer.thin=2"});
    if (program.settings.find("pool")) s.push_back("infer.pool=3");
  }
  return s;
}

struct Compiled {
  lang::Compilation c;
  FactorGraph graph;
  InferenceProgram program;
};

Compiled compile(const std::string& path_or_name, const Registry& registry, const std::vector<std::string>& extra = {},
                 const std::string& text = {}) {
  const auto compile_with = [&](const std::vector<std::string>& sets) {
    lang::CompileOptions options;
    options.overrides = sets;
    lang::Compilation c = text.empty() ? lang::compile_file(path_or_name, registry, options)
                                       : lang::compile_text(path_or_name, text, registry, options);
    INFO(lang::render(c.sources, c.diagnostics));
    REQUIRE(c.ok());
    return c;
  };
  // The spec as written says which approach and planners the tiny protocol has to shrink.
  const lang::Compilation as_written = compile_with({});
  std::vector<std::string> sets = tiny(*as_written.program);
  for (const ResolvedCall& p : as_written.graph->planners) {
    if (p.entry == "pbvi") sets.insert(sets.end(), {"pbvi.beliefs=20", "pbvi.backups=4"});
  }
  sets.insert(sets.end(), extra.begin(), extra.end());  // last: a test's own settings win
  Compiled out{compile_with(sets), {}, {}};
  out.graph = *out.c.graph;
  out.program = *out.c.program;
  return out;
}

/// `v` with every PBVI planner inside it given the tiny protocol's budget (the experts' plans of
/// the true problems: on tag or RockSample the full budget is most of a run's time, and what these
/// tests check does not need a good expert).
Value with_tiny_planners(const Value& v, const Registry& registry) {
  if (v.type != Value::Type::call) return v;
  ResolvedCall c = *v.call;
  for (Argument& a : c.args) a.value = with_tiny_planners(a.value, registry);
  if (c.entry == "pbvi")
    for (const char* s : {"pbvi.beliefs=20", "pbvi.backups=4"}) lang::set_setting(c, registry, lang::Override::parse(s));
  return Value::of_call(std::move(c), v.prior);
}

bool finite_row(const UpdateRecord& r) {
  return std::isfinite(r.test_return.mean) && std::isfinite(r.test_return.ci95) && std::isfinite(r.cumulative_reward) &&
         std::isfinite(r.ess);
}

// ---- a world prior whose models forbid an observation, and one whose kernel fails ---------------

/// A 1-state "model" that never emits observation 1 (tiger's growl-right): every real step with
/// that observation has probability 0 under every sample.
class BlindChain : public PriorChain {
 public:
  BlindChain(const IohmmData& data, bool fail) : spec_(data.spec), fail_(fail) {}
  void sweep(Rng&) override {
    if (fail_ && ++sweeps_ == 3) throw std::runtime_error("deliberate failure in sweep 3");
  }
  HdpParameters parameters() const override {
    HdpParameters p;
    p.K = 1;
    p.beta = Eigen::VectorXd::Zero(2);
    p.beta[0] = 1;
    p.start = p.beta;
    p.transitions.assign(static_cast<std::size_t>(spec_.num_inputs), RowMatrix::Zero(1, 2));
    for (auto& T : p.transitions) T(0, 0) = 1;
    p.emissions.resize(spec_.channels.size());
    for (std::size_t c = 0; c < spec_.channels.size(); ++c) {
      const OutputChannel& ch = spec_.channels[c];
      for (int r = 0; r < ch.num_rows(spec_.num_inputs); ++r) {
        RowMatrix E = RowMatrix::Constant(1, ch.num_symbols, 1.0 / ch.num_symbols);
        if (c == kObservationChannel && ch.num_symbols > 1) {
          E.setZero();
          E(0, 0) = 1;  // only observation 0, ever
        }
        p.emissions[c].push_back(E);
      }
    }
    return p;
  }
  IterationStats stats() const override {
    IterationStats s;
    s.num_states = 1;
    return s;
  }

 private:
  IohmmSpec spec_;
  bool fail_;
  int sweeps_ = 0;
};

class BlindKernel : public PriorKernel {
 public:
  explicit BlindKernel(bool fail) : fail_(fail) {}
  std::unique_ptr<PriorChain> start(const IohmmData& data, Rng&) const override { return std::make_unique<BlindChain>(data, fail_); }

 private:
  bool fail_;
};

Registry registry_with_test_priors() {
  Registry r = make_registry();
  for (const bool fail : {false, true}) {
    Entry prior;
    prior.name = fail ? "failing_world" : "blind_world";
    prior.doc = "test prior";
    prior.example = "world M ~ blind_world();";
    prior.factor().kernels = {{"posterior", fail ? "failing_kernel" : "blind_kernel"}};
    r.register_world_prior(prior);
    Entry k;
    k.name = fail ? "failing_kernel" : "blind_kernel";
    k.doc = "test kernel";
    k.example = "infer ipomdp;";
    k.kernel().make_prior = [fail](const ResolvedCall&) { return std::make_unique<BlindKernel>(fail); };
    r.register_kernel(k);
  }
  return r;
}

}  // namespace

TEST_CASE("experiment: every example spec runs end to end under a tiny protocol", "[experiment][slow]") {
  const Registry& registry = default_registry();
  int ran = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(PPI_SOURCE_DIR) / "examples")) {
    if (entry.path().extension() != ".ppl" || entry.path().filename() == "paper_protocol.ppl") continue;
    const std::string name = entry.path().filename().string();
    if (name == "image_search.ppl") continue;  // 16321 states: its own test below
    INFO(name);
    // Approach #3 improves its policy by BPI at every sweep (an LP per node; with the multicoloured
    // gridworld's 64 observations, seconds a sweep): three sweeps show it end to end.
    const bool joint = lang::compile_file(entry.path().string(), registry).program->approach == "joint";
    Compiled c = compile(entry.path().string(), registry,
                         joint ? std::vector<std::string>{"infer.burnin=1", "infer.samples=2", "infer.thin=1", "infer.pool=2"}
                               : std::vector<std::string>{});
    c.graph.expert.value = *with_tiny_planners(Value::of_call(c.graph.expert.value), registry).call;
    const ExperimentResult r = run_experiment(c.graph, c.program, registry, {});
    REQUIRE(r.trials.size() == 1);
    const TrialRecord& t = r.trials[0];
    CHECK(t.updates.size() >= 1);  // at the first episode end after 60 interactions, and maybe after 120
    CHECK(t.agent_steps == 120);
    for (const UpdateRecord& u : t.updates) {
      CHECK(finite_row(u));
      CHECK(u.samples >= 1);
      CHECK(u.test_return.n == 3);
    }
    ++ran;
  }
  CHECK(ran >= 18);
}

TEST_CASE("experiment: image-search runs end to end under a tiny protocol", "[experiment][slow]") {
  const Registry& registry = default_registry();
  Compiled c = compile((fs::path(PPI_SOURCE_DIR) / "examples" / "image_search.ppl").string(), registry);
  const ExperimentResult r = run_experiment(c.graph, c.program, registry, {});
  REQUIRE(r.trials.size() == 1);
  CHECK(r.trials[0].updates.size() >= 1);
  for (const UpdateRecord& u : r.trials[0].updates) CHECK(finite_row(u));
}

TEST_CASE("experiment: run_to_directory writes the run a program linking ppi asks for", "[experiment]") {
  const Registry& registry = default_registry();
  Compiled c = compile("lib.ppl", registry, {"experiment.trials=2"}, "environment t = tiger;\ninfer ipomdp;\n");
  const RunPlan plan = bind_run(c.graph, c.program, registry);
  const fs::path dir = fs::temp_directory_path() / fmt::format("ppi-run-to-directory-{}", ::getpid());
  fs::remove_all(dir);
  const ExperimentResult r = run_to_directory(plan, dir, describe_run(plan));
  REQUIRE(r.trials.size() == 2);
  const auto json_of = [&](const char* f) { std::ifstream in(dir / f); return nlohmann::json::parse(in); };
  CHECK(json_of("run.json")["status"] == "complete");
  CHECK(json_of("summary.json")["trials"] == 2);
  std::ifstream curves(dir / "curves.csv");
  std::size_t lines = 0;
  for (std::string line; std::getline(curves, line);) ++lines;
  CHECK(lines == 1 + r.trials[0].updates.size() + r.trials[1].updates.size());  // a header, a row an update
  CHECK_THROWS(run_to_directory(plan, dir, describe_run(plan)));                 // a run is there: not replaced
  CHECK(json_of("run.json")["status"] == "complete");
  fs::remove_all(dir);
}

TEST_CASE("experiment: the protocol counts interactions, updates and expert steps as specified", "[experiment]") {
  const Registry& registry = default_registry();
  const std::string spec = "environment t = tiger;\ninfer ipomdp;\n";
  SECTION("expert probability 0: no demonstrations") {
    Compiled c = compile("p0.ppl", registry, {"experiment.expert_probability=0", "experiment.trials=2"}, spec);
    const ExperimentResult r = run_experiment(c.graph, c.program, registry, {});
    REQUIRE(r.trials.size() == 2);
    for (const TrialRecord& t : r.trials) {
      CHECK(t.expert_steps == 0);
      CHECK(t.expert_episodes == 0);
      for (const UpdateRecord& u : t.updates) CHECK(u.expert_steps == 0);
    }
  }
  SECTION("expert probability 1: a demonstration before every agent episode until expert_until") {
    Compiled c = compile("p1.ppl", registry, {"experiment.expert_probability=1", "experiment.expert_until=120"}, spec);
    const ExperimentResult r = run_experiment(c.graph, c.program, registry, {});
    REQUIRE(r.trials.size() == 1);
    const TrialRecord& t = r.trials[0];
    CHECK(t.expert_episodes == t.agent_episodes);
    CHECK(t.expert_steps >= t.expert_episodes);
  }
  SECTION("expert_until 0: none either") {
    Compiled c = compile("u0.ppl", registry, {"experiment.expert_probability=1", "experiment.expert_until=0"}, spec);
    CHECK(run_experiment(c.graph, c.program, registry, {}).trials[0].expert_steps == 0);
  }
  SECTION("updates fall at episode ends once update_every interactions have passed") {
    Compiled c = compile("u.ppl", registry, {"experiment.iterations=300", "experiment.update_every=100"}, spec);
    const TrialRecord t = run_experiment(c.graph, c.program, registry, {}).trials.at(0);
    long long last = 0;
    for (const UpdateRecord& u : t.updates) {
      CHECK(u.n - last >= 100);
      last = u.n;
    }
    CHECK(t.updates.size() >= 2);
    CHECK(t.agent_steps == 300);
  }
}

TEST_CASE("experiment: the per-step test reward is each test episode's return over its length", "[experiment]") {
  const Registry& registry = default_registry();
  SECTION("network: episodes never end before the cap, so the rate is the return over the cap") {
    Compiled c = compile("n.ppl", registry, {}, "environment n = network;\ninfer ipomdp;\n");
    const TrialRecord t = run_experiment(c.graph, c.program, registry, {}).trials.at(0);
    REQUIRE(!t.updates.empty());
    for (const UpdateRecord& u : t.updates) {
      CHECK(u.test_per_step.mean == Approx(u.test_return.mean / 20));
      CHECK(u.test_per_step.n == 3);
    }
    CHECK(t.random.test_per_step.mean == Approx(t.random.test_return.mean / 20));
    REQUIRE(t.true_model);
    CHECK(t.true_model->test_per_step.mean == Approx(t.true_model->test_return.mean / 20));
  }
  SECTION("tiger: episodes end at the task, so the rate lies between the rewards' extremes and is not return / cap") {
    Compiled c = compile("t.ppl", registry, {"experiment.test_episodes=20"}, "environment t = tiger;\ninfer ipomdp;\n");
    const TrialRecord t = run_experiment(c.graph, c.program, registry, {}).trials.at(0);
    REQUIRE(t.true_model);
    const ReferenceRecord& plan = *t.true_model;
    CHECK(plan.test_per_step.mean >= -100);
    CHECK(plan.test_per_step.mean <= 10);
    // The true model's plan listens a few times and opens: its episodes are shorter than the cap.
    CHECK(plan.test_per_step.mean != Approx(plan.test_return.mean / 20));
  }
}

TEST_CASE("experiment: with no expert data the policy samples are draws from the policy prior", "[experiment]") {
  // Without demonstrations the iFSC posterior is its prior: approach #2 weighs the world models by
  // controllers drawn from g_π (several nodes, not one uniform node), and approach #3's f_M(π)
  // is not identically 1, so its MH step for M | π rejects some proposals.
  const Registry& registry = default_registry();
  const std::vector<std::string> none = {"experiment.expert_probability=0", "experiment.iterations=240",
                                         "experiment.update_every=100"};
  SECTION("approach #2") {
    Compiled c = compile("wp0.ppl", registry, none, "environment t = tiger;\ninfer weighted_policy;\n");
    const TrialRecord t = run_experiment(c.graph, c.program, registry, {}).trials.at(0);
    REQUIRE(t.updates.size() >= 2);
    for (const UpdateRecord& u : t.updates) {
      CHECK(u.expert_steps == 0);
      CHECK(u.policy_nodes > 1);
    }
  }
  SECTION("approach #3") {
    Compiled c = compile("j0.ppl", registry, none, "environment t = tiger;\ninfer joint;\n");
    const TrialRecord t = run_experiment(c.graph, c.program, registry, {}).trials.at(0);
    REQUIRE(t.updates.size() >= 2);
    double lowest = 1;
    for (const UpdateRecord& u : t.updates) {
      CHECK(u.policy_nodes > 1);
      lowest = std::min(lowest, u.mh_acceptance);
    }
    CHECK(lowest < 1);
  }
}

TEST_CASE("experiment: keeping the samples (and so BPI's controllers) changes no number", "[experiment]") {
  const Registry& registry = default_registry();
  Compiled c = compile("keep.ppl", registry, {}, "environment t = tiger;\ninfer weighted_plan;\nplan pbvi(beliefs = 20, backups = 4), bpi(iterations = 1);\n");
  ExperimentOptions plain, keep;
  keep.keep_samples = true;
  int controllers = 0;
  ExperimentObserver seen;
  seen.on_samples = [&](int, int, const InferenceResult& res) {
    for (const auto& p : res.planned) controllers += p && p->controller ? 1 : 0;
  };
  const ExperimentResult a = run_experiment(c.graph, c.program, registry, plain);
  const ExperimentResult b = run_experiment(c.graph, c.program, registry, keep, seen);
  CHECK(controllers > 0);  // the saved plans carry the whole chain's result
  REQUIRE(a.trials.at(0).updates.size() == b.trials.at(0).updates.size());
  for (std::size_t u = 0; u < a.trials[0].updates.size(); ++u) {
    CHECK(a.trials[0].updates[u].test_return.mean == b.trials[0].updates[u].test_return.mean);
    CHECK(a.trials[0].updates[u].ess == b.trials[0].updates[u].ess);
  }
  CHECK(a.trials[0].cumulative_reward == b.trials[0].cumulative_reward);
}

TEST_CASE("experiment: the same seed gives the same numbers whatever the thread count", "[experiment]") {
  const Registry& registry = default_registry();
  Compiled c = compile("det.ppl", registry, {"experiment.trials=3"}, "environment t = tiger;\ninfer weighted_plan;\n");
  ExperimentOptions one, two;
  one.seed = two.seed = 42;
  one.threads = 1;
  two.threads = 2;
  const ExperimentResult a = run_experiment(c.graph, c.program, registry, one);
  const ExperimentResult b = run_experiment(c.graph, c.program, registry, two);
  REQUIRE(a.trials.size() == b.trials.size());
  for (std::size_t i = 0; i < a.trials.size(); ++i) {
    CHECK(a.trials[i].cumulative_reward == b.trials[i].cumulative_reward);
    REQUIRE(a.trials[i].updates.size() == b.trials[i].updates.size());
    for (std::size_t u = 0; u < a.trials[i].updates.size(); ++u) {
      CHECK(a.trials[i].updates[u].test_return.mean == b.trials[i].updates[u].test_return.mean);
      CHECK(a.trials[i].updates[u].ess == b.trials[i].updates[u].ess);
    }
  }
  ExperimentOptions other = one;
  other.seed = 43;
  const ExperimentResult d = run_experiment(c.graph, c.program, registry, other);
  CHECK(d.trials[0].cumulative_reward != a.trials[0].cumulative_reward);
}

TEST_CASE("experiment: samples weighed on 4 threads at once give the numbers of one thread", "[experiment]") {
  // One trial: every thread goes to the update's own work, so the per-sample weigh() calls of
  // approach #1 run concurrently on one shared state (they once raced to build its expert data).
  const Registry& registry = default_registry();
  Compiled c = compile("weigh.ppl", registry, {"experiment.trials=1", "experiment.iterations=300", "infer.burnin=40", "infer.samples=16", "infer.thin=2"},
                       "environment t = tiger;\ninfer weighted_plan;\nplan pbvi(beliefs = 30, backups = 5);\n");
  ExperimentOptions one, four;
  one.threads = 1;
  four.threads = 4;
  const ExperimentResult a = run_experiment(c.graph, c.program, registry, one);
  for (int repeat = 0; repeat < 4; ++repeat) {
    const ExperimentResult b = run_experiment(c.graph, c.program, registry, four);
    REQUIRE(b.trials.size() == 1);
    REQUIRE(b.trials[0].updates.size() == a.trials[0].updates.size());
    for (std::size_t u = 0; u < a.trials[0].updates.size(); ++u) {
      CHECK(b.trials[0].updates[u].ess == a.trials[0].updates[u].ess);
      CHECK(b.trials[0].updates[u].test_return.mean == a.trials[0].updates[u].test_return.mean);
    }
  }
}

TEST_CASE("experiment: warm_start = on continues each update's chains, reproducibly", "[experiment][warm_start]") {
  const Registry& registry = default_registry();
  const std::string spec = "environment t = tiger;\ninfer joint;\n";
  Compiled cold = compile("cold.ppl", registry, {"experiment.iterations=240"}, spec);
  Compiled warm = compile("warm.ppl", registry, {"experiment.iterations=240", "infer.warm_start=on"}, spec);
  ExperimentOptions one, two;
  one.seed = two.seed = 7;
  one.threads = 1;
  two.threads = 2;
  const ExperimentResult c = run_experiment(cold.graph, cold.program, registry, one);
  const ExperimentResult a = run_experiment(warm.graph, warm.program, registry, one);
  const ExperimentResult b = run_experiment(warm.graph, warm.program, registry, two);
  REQUIRE(a.trials.size() == 1);
  REQUIRE(a.trials[0].updates.size() == c.trials[0].updates.size());
  REQUIRE(a.trials[0].updates.size() >= 3);
  for (std::size_t u = 0; u < a.trials[0].updates.size(); ++u) {
    CHECK(finite_row(a.trials[0].updates[u]));
    CHECK(a.trials[0].updates[u].test_return.mean == b.trials[0].updates[u].test_return.mean);
    CHECK(a.trials[0].updates[u].world_states == b.trials[0].updates[u].world_states);
  }
  // The first update has nothing to continue from: it is the cold run's, and the later ones differ.
  CHECK(a.trials[0].updates[0].world_states == c.trials[0].updates[0].world_states);
  bool differs = false;
  for (std::size_t u = 1; u < a.trials[0].updates.size(); ++u)
    differs = differs || a.trials[0].updates[u].world_states != c.trials[0].updates[u].world_states ||
              a.trials[0].updates[u].policy_nodes != c.trials[0].updates[u].policy_nodes;
  CHECK(differs);
}

TEST_CASE("experiment: every model ruling out the real observation is survived, no NaN", "[experiment]") {
  const Registry registry = registry_with_test_priors();
  Compiled c = compile("blind.ppl", registry, {"experiment.iterations=200"}, "environment t = tiger;\nworld M ~ blind_world();\ninfer ipomdp;\n");
  const ExperimentResult r = run_experiment(c.graph, c.program, registry, {});
  REQUIRE(r.trials.size() == 1);
  const TrialRecord& t = r.trials[0];
  REQUIRE(t.updates.size() >= 2);
  CHECK(t.updates[1].fallbacks > 0);  // the agent met growl-right while acting with blind models
  for (const UpdateRecord& u : t.updates) CHECK(finite_row(u));
}

TEST_CASE("experiment: a failure inside a kernel names the kernel, the trial, the update and the seed", "[experiment]") {
  const Registry registry = registry_with_test_priors();
  Compiled c = compile("fail.ppl", registry, {}, "environment t = tiger;\nworld M ~ failing_world();\ninfer ipomdp;\n");
  ExperimentOptions o;
  o.seed = 7;
  try {
    run_experiment(c.graph, c.program, registry, o);
    FAIL("no failure");
  } catch (const ExperimentFailure& e) {
    const std::string what = e.what();
    CHECK_THAT(what, Catch::Contains("failing_kernel"));
    CHECK_THAT(what, Catch::Contains("deliberate failure in sweep 3"));
    CHECK_THAT(what, Catch::Contains("sweep 3"));
    CHECK_THAT(what, Catch::Contains("trial 1, update 1, seed 7"));
    CHECK(e.trial() == 1);
    CHECK(e.update() == 1);
  }
}

// ---- the paper's claim, measured ----------------------------------------------------------------

namespace {

struct CurveEnds {
  std::vector<double> agent, random;
  static double mean(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  }
  static double std_error(const std::vector<double>& v) {
    const double m = mean(v);
    double ss = 0;
    for (double x : v) ss += (x - m) * (x - m);
    return std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
  }
};

/// Where each trial of one tiger example ends under the reduced protocol of the ordering test: the
/// mean test return of its last three updates (n = 700, 800, 900), and random's over the trial.
CurveEnds tiger_curve_ends(const std::string& example) {
  constexpr std::size_t tail_updates = 3;
  const Registry& registry = default_registry();
  // Enough data and samples for the approaches to differ, small enough for CI: 10 trials of 1000
  // interactions, about 9 updates each, 20 samples per update, 50 test episodes after each.
  std::vector<std::string> protocol = {"experiment.trials=10",       "experiment.iterations=1000",
                                       "experiment.update_every=100", "experiment.episode_cap=50",
                                       "experiment.test_episodes=50", "pbvi.beliefs=100",
                                       "pbvi.backups=15"};
  protocol.insert(protocol.end(), {"infer.burnin=200", "infer.samples=20", "infer.thin=5"});
  if (example == "tiger.ppl") protocol.push_back("infer.pool=50");  // the paper's pool, not tiny()'s
  Compiled c = compile((fs::path(PPI_SOURCE_DIR) / "examples" / example).string(), registry, protocol);
  ExperimentOptions options;
  options.seed = 20101206;
  options.threads = 2;
  const ExperimentResult r = run_experiment(c.graph, c.program, registry, options);
  CurveEnds f;
  for (const TrialRecord& t : r.trials) {
    REQUIRE(t.updates.size() >= tail_updates);
    double tail = 0;
    for (std::size_t k = t.updates.size() - tail_updates; k < t.updates.size(); ++k) tail += t.updates[k].test_return.mean;
    f.agent.push_back(tail / static_cast<double>(tail_updates));
    f.random.push_back(t.random.test_return.mean);
  }
  REQUIRE(f.agent.size() == 10);
  return f;
}

}  // namespace

// Sec. 4 of the paper: on tiger, the approaches that use the expert's policy (approach 1, importance
// weighting of world models by their plan's agreement with the expert; approach 3, joint inference)
// end above the iPOMDP baseline, which learns the world model alone, and all end far above random.
// Where a curve ends is read as the mean test return over each trial's last three updates: one
// update's 50 test episodes alone swing by 30 units when the posterior passes through a model that
// opens at once, and which update that happens at is luck. Over 40 trials (this protocol, seeds
// 20101206, 1, 2 and 3) the last three updates give iPOMDP 0.43 +- 0.91 s.e., approach 1 3.55 +-
// 0.34, approach 3 1.66 +- 0.65 (BPI's default pool seed; 2.09 +- 0.60 seeding every node's whole
// support); the last update alone gives 1.10 +- 1.58, 3.52 +- 0.39, 0.02 +- 1.59 and 3.11 +- 0.51,
// the gap between approach 3's two seedings being five trials that dip at update 9 against none,
// while updates 6-8 hold four such dips against nine. At this test's seed: iPOMDP 1.23 +- 1.67,
// approach 1 3.63 +- 0.63, approach 3 1.96 +- 1.40. Tolerances: "above random" means by 20 reward
// units (random scores near -90 over its 50-step test episodes, a learned tiger policy near +3);
// "above the baseline" means a higher mean over the 10 trials, no slack. If this fails, the
// numbers are the finding: do not loosen it.
TEST_CASE("experiment: on tiger, approaches 1 and 3 end above the iPOMDP baseline and random", "[experiment][slow][paper]") {
  const CurveEnds ipomdp = tiger_curve_ends("ipomdp_tiger.ppl");
  const CurveEnds app1 = tiger_curve_ends("weighted_plan_tiger.ppl");
  const CurveEnds app3 = tiger_curve_ends("tiger.ppl");
  const auto report = [](const char* name, const CurveEnds& f) {
    return fmt::format("{}: last three updates {:.2f} +- {:.2f} (s.e.), random {:.2f}", name, CurveEnds::mean(f.agent),
                       CurveEnds::std_error(f.agent), CurveEnds::mean(f.random));
  };
  INFO(report("iPOMDP", ipomdp));
  INFO(report("approach 1", app1));
  INFO(report("approach 3", app3));
  for (const CurveEnds* f : {&ipomdp, &app1, &app3}) CHECK(CurveEnds::mean(f->agent) > CurveEnds::mean(f->random) + 20);
  for (const CurveEnds* f : {&app1, &app3}) CHECK(CurveEnds::mean(f->agent) > CurveEnds::mean(ipomdp.agent));
}
