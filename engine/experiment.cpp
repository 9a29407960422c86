#include "engine/experiment.hpp"

#include "engine/checkpoint.hpp"

#include <fmt/format.h>

#include <boost/math/distributions/students_t.hpp>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>

#include "engine/expert.hpp"
#include "inference/ipomdp_posterior.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/parallel.hpp"
#include "runtime/timing.hpp"

namespace ppi {
namespace {

using timing::seconds_since;

Formula formula_of(const Value& v) { return v.type == Value::Type::formula ? *v.formula : Formula::constant(v.number()); }

std::shared_ptr<const ActionRule> action_rule_of(const ResolvedCall& c, const Registry& registry) {
  return registry.require(EntryKind::action_rule, c.entry).action_rule().make(c);
}

/// The outcome of one episode.
struct Episode {
  History history;
  double reward = 0, discounted = 0;
};

/// Runs one episode of at most `cap` steps (and at most `budget` steps when ≥ 0) with `pick`
/// choosing actions and `tell` learning what happened; with `poses`, the world's pose before the
/// first step and after each.
template <class Pick, class Tell>
Episode run_episode(const World& world, Rng& rng, int cap, long long budget, Source source, Pick pick, Tell tell,
                    std::vector<Polyline>* poses = nullptr) {
  Episode ep;
  ep.history.source = source;
  const std::unique_ptr<WorldEpisode> episode = world.simulator->reset(rng);
  if (poses) poses->push_back(episode->pose());
  const double gamma = world.symbols().discount;
  double discount = 1;
  for (int t = 0; t < cap && (budget < 0 || t < budget); ++t) {
    const int a = pick();
    const WorldStep r = world.checked(episode->step(a, rng));
    ep.history.steps.push_back({a, r.observation, r.reward});
    ep.reward += r.reward;
    ep.discounted += discount * r.reward;
    discount *= gamma;
    tell(a, r.observation, r.reward);
    if (poses) poses->push_back(episode->pose());
    if (r.done) break;
  }
  return ep;
}

/// A policy that does not learn, playing episodes: begin starts one (drawing from the episode's
/// stream before the world's first state), act picks an action, observe hears what happened.
class Player {
 public:
  virtual ~Player() = default;
  virtual void begin(Rng& rng) = 0;
  virtual int act(Rng& rng) = 0;
  virtual void observe(int action, int observation, double reward, Rng& rng) = 0;
};

/// A frozen agent acting by a rule.
class AgentPlayer final : public Player {
 public:
  AgentPlayer(const SampleAgent& agent, const ActionRule& rule) : agent_(agent), rule_(rule) {}
  void begin(Rng&) override { agent_.begin_episode(); }
  int act(Rng& rng) override { return agent_.act(rule_, rng); }
  void observe(int action, int observation, double reward, Rng&) override { agent_.observe(action, observation, reward); }

 private:
  SampleAgent agent_;
  const ActionRule& rule_;
};

/// The expert, a fresh controller every episode (as when it demonstrates).
class ExpertPlayer final : public Player {
 public:
  explicit ExpertPlayer(const Expert& expert) : expert_(expert) {}
  void begin(Rng& rng) override {
    controller_ = expert_.make_controller();
    controller_->reset(rng);
  }
  int act(Rng& rng) override { return controller_->act(rng); }
  void observe(int action, int observation, double, Rng& rng) override { controller_->observe(action, observation, rng); }

 private:
  const Expert& expert_;
  std::unique_ptr<Controller> controller_;
};

Episode play_episode(Player& player, const World& world, Rng& rng, int cap, long long budget,
                     std::vector<Polyline>* poses = nullptr) {
  player.begin(rng);
  return run_episode(
      world, rng, cap, budget, Source::agent, [&] { return player.act(rng); },
      [&](int a, int o, double r) { player.observe(a, o, r, rng); }, poses);
}

/// The test episodes of the protocol, each played by a fresh player; episode e draws from
/// make_rng(base, {e}); with `poses`, the first episode's.
TestReturns test_players(const std::function<std::unique_ptr<Player>()>& fresh, const World& world, const Protocol& protocol,
                         std::uint64_t base, std::vector<Polyline>* poses = nullptr) {
  std::vector<double> u, d, per_step;
  for (int e = 0; e < protocol.test_episodes; ++e) {
    Rng rng = make_rng(base, {static_cast<std::uint64_t>(e)});
    const std::unique_ptr<Player> player = fresh();
    const Episode ep = play_episode(*player, world, rng, protocol.episode_cap, -1, e == 0 ? poses : nullptr);
    u.push_back(ep.reward);
    d.push_back(ep.discounted);
    per_step.push_back(ep.history.size() == 0 ? 0.0 : ep.reward / ep.history.size());
  }
  return {MeanCi::of(u), MeanCi::of(d), MeanCi::of(per_step)};
}

}  // namespace

const WorldSymbols& World::symbols() const { return simulator->symbols(); }

WorldStep World::checked(const WorldStep& step) const {
  if (step.observation < 0 || step.observation >= symbols().num_observations())
    throw std::runtime_error(fmt::format("environment {} gave observation {}, outside 0..{}", description, step.observation,
                                         symbols().num_observations() - 1));
  if (rewards.find(step.reward) < 0)
    throw std::runtime_error(fmt::format("environment {} paid a reward of {}, which is not one of the rewards it declares ({})",
                                         description, step.reward, fmt::join(rewards.values(), ", ")));
  return step;
}

TestReturns test_agent(const SampleAgent& agent, const World& world, const Protocol& protocol, std::uint64_t base,
                       std::vector<Polyline>* poses) {
  // Every test episode starts from the update's agent, so the greedy scores along a history
  // are the same in every episode that meets it: computed once.
  SampleAgent start = agent;
  start.share_episode_scores();
  return test_players([&] { return std::make_unique<AgentPlayer>(start, *protocol.test_act); }, world, protocol, base, poses);
}

namespace {

/// The references' streams: {trial, kReferenceStream, which}.
constexpr std::uint64_t kRandomReference = 0, kTrueModelReference = 1, kExpertReference = 2;

/// A policy that does not learn, through the same protocol: N interactions in capped episodes
/// played by `player` (who acts by protocol.act), then the test episodes `test` plays from its seed.
ReferenceRecord run_reference(Player& player, const std::function<TestReturns(std::uint64_t)>& test, const World& world,
                              const Protocol& protocol, std::uint64_t seed, int trial, std::uint64_t which) {
  ReferenceRecord rec;
  rec.trial = trial;
  Rng rng = make_rng(seed, {static_cast<std::uint64_t>(trial), kReferenceStream, which});
  long long n = 0;
  while (n < protocol.iterations) {
    const Episode ep = play_episode(player, world, rng, protocol.episode_cap, protocol.iterations - n);
    n += ep.history.size();
    rec.cumulative_reward += ep.reward;
  }
  const TestReturns t = test(derive_seed(seed, {static_cast<std::uint64_t>(trial), kReferenceStream, which, 1}));
  rec.test_return = t.undiscounted;
  rec.test_discounted = t.discounted;
  rec.test_per_step = t.per_step;
  return rec;
}

/// run_reference for an agent that does not learn (random, the true model's plan).
ReferenceRecord agent_reference(const SampleAgent& agent, const World& world, const Protocol& protocol, std::uint64_t seed, int trial,
                                std::uint64_t which) {
  AgentPlayer player(agent, *protocol.act);
  return run_reference(
      player, [&](std::uint64_t base) { return test_agent(agent, world, protocol, base); }, world, protocol, seed, trial, which);
}

/// run_reference for the expert: its controllers acting in the agent's place.
ReferenceRecord expert_reference(const Expert& expert, const World& world, const Protocol& protocol, std::uint64_t seed, int trial) {
  ExpertPlayer player(expert);
  return run_reference(
      player,
      [&](std::uint64_t base) { return test_players([&] { return std::make_unique<ExpertPlayer>(expert); }, world, protocol, base); },
      world, protocol, seed, trial, kExpertReference);
}

}  // namespace

bool acts_with_policies(const InferenceProgram& program) {
  const Argument* a = program.settings.find("act_with");
  return a && a->value.type == Value::Type::word && a->value.text == "policies";
}

SampleAgent agent_of(const InferenceResult& res, const InferenceProgram& program, const IpomdpProblem& problem) {
  std::vector<double> log_weights;
  if (acts_with_policies(program)) {
    std::vector<PolicyTracker> policies;
    for (const RecordedSample& s : res.samples)
      if (s.policy) {
        policies.emplace_back(std::make_shared<const Fsc>(s.policy->fsc));
        log_weights.push_back(s.log_weight);
      }
    if (!policies.empty()) return SampleAgent::of_policies(std::move(policies), std::move(log_weights));
  }
  std::vector<ModelTracker> models;
  for (std::size_t i = 0; i < res.samples.size(); ++i) {
    const RecordedSample& s = res.samples[i];
    if (!s.world || i >= res.planned.size() || !res.planned[i]) continue;
    models.emplace_back(s.world, res.planned[i]);
    log_weights.push_back(s.log_weight);
  }
  if (models.empty()) throw std::runtime_error("the update recorded no world model to act with (is the plan chain empty?)");
  return SampleAgent::of_models(std::move(models), std::move(log_weights), problem.rewards);
}

namespace {

double mean_or(const std::vector<double>& v, double fallback) {
  if (v.empty()) return fallback;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

// ---- settings and statistics ------------------------------------------------------------------

const OptionSchema<Protocol>& protocol_schema() {
  static const OptionSchema<Protocol> schema = [] {
    OptionSchema<Protocol> s{Protocol{}};
    s.integer("trials", &Protocol::trials, "independent trials, each from its own seed stream").range(1, 100000);
    s.integer("iterations", &Protocol::iterations, "N, the agent's interactions per trial").range(1, 1e9);
    s.integer("update_every", &Protocol::update_every, "interactions between posterior updates").range(1, 1e9);
    s.integer("episode_cap", &Protocol::episode_cap, "steps after which an episode is cut").range(1, 1e7);
    s.integer("test_episodes", &Protocol::test_episodes, "test episodes after every update").range(0, 1e7);
    s.custom(Param::formula("expert_probability", {"n", "N"},
                            "probability of asking for an expert trajectory at an episode start (n: experience so far; the "
                            "paper's 0.5·n/N as written)")
                 .range(0, 1)
                 .defaults_to(Value::of_formula(Formula::apply(
                     Formula::Op::div, {Formula::apply(Formula::Op::mul, {Formula::constant(0.5), Formula::var("n")}), Formula::var("N")}))),
             [](const ResolvedCall& c, Protocol& p) { p.expert_probability = formula_of(c.at("expert_probability")); });
    s.custom(Param::formula("expert_until", {"N"}, "no expert trajectory once n reaches this")
                 .at_least(0)
                 .defaults_to(Value::of_formula(Formula::apply(Formula::Op::mul, {Formula::constant(0.75), Formula::var("N")}))),
             [](const ResolvedCall& c, Protocol& p) {  // after `iterations`, declared (and decoded) before it
               p.expert_until = formula_of(c.at("expert_until")).evaluate({{"N", static_cast<double>(p.iterations)}});
             });
    // The action rules are objects their entries build: Protocol::from makes them through the registry.
    s.custom(Param::entry("act", {EntryKind::action_rule}, "how the agent acts in its training episodes (paper §3.3)")
                 .defaults_to(Value::of_call(call_of(EntryKind::action_rule, "weighted_sample", {{"per", Value::of_word("step"), false}}))),
             [](const ResolvedCall&, Protocol&) {});
    s.custom(Param::entry("test_act", {EntryKind::action_rule}, "how it acts in the test episodes (greedy on the weighted mean, no exploration)")
                 .defaults_to(Value::of_call(call_of(EntryKind::action_rule, "greedy_mean"))),
             [](const ResolvedCall&, Protocol&) {});
    s.word("episode_end", &Protocol::episode_end, episode_end_rule_words(),
           [](EpisodeEndRule r) { return episode_end_rule_words().at(static_cast<std::size_t>(r)); }, episode_end_rule_of,
           "task: an episode also ends when the task is achieved (tiger: the +10 open; a .POMDP file: a step paying its "
           "largest reward); reset: also when the problem resets without it (tiger: either open); cap: only at episode_cap");
    return s;
  }();
  return schema;
}

Protocol Protocol::from(const ResolvedCall& c, const Registry& registry) {
  Protocol p = protocol_schema().decode(c);
  p.act = action_rule_of(c.call("act"), registry);
  p.test_act = action_rule_of(c.call("test_act"), registry);
  return p;
}

double Protocol::expert_probability_at(long long n) const {
  const double v = expert_probability.evaluate({{"n", static_cast<double>(n)}, {"N", static_cast<double>(iterations)}});
  return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0;
}

MeanCi MeanCi::of(const std::vector<double>& values) {
  MeanCi m;
  m.n = static_cast<int>(values.size());
  if (m.n == 0) return m;
  for (double v : values) m.mean += v;
  m.mean /= m.n;
  if (m.n < 2) return m;
  double ss = 0;
  for (double v : values) ss += (v - m.mean) * (v - m.mean);
  const double sd = std::sqrt(ss / (m.n - 1));
  const boost::math::students_t t(m.n - 1);
  m.ci95 = boost::math::quantile(boost::math::complement(t, 0.025)) * sd / std::sqrt(static_cast<double>(m.n));
  return m;
}

double TrialRecord::final_reward() const { return updates.empty() ? random.test_return.mean : updates.back().test_return.mean; }

double TrialRecord::final_per_step() const {
  return updates.empty() ? random.test_per_step.mean : updates.back().test_per_step.mean;
}

ExperimentFailure::ExperimentFailure(int trial, int update, std::uint64_t seed, const std::string& what)
    : std::runtime_error(fmt::format("{} (trial {}, update {}, seed {})", what, trial, update, seed)), trial_(trial), update_(update) {}

World make_world(const FactorGraph& graph, const Registry& registry, EpisodeEndRule episode_end) {
  const ResolvedCall& env = graph.environment.value;
  const Entry* e = registry.find(EntryKind::environment, env.entry);
  if (!e || !(e->environment().make || e->environment().simulator))
    throw UsageError(fmt::format("environment '{}' cannot be built", env.entry));
  World w;
  w.description = format_call(env);
  if (e->environment().simulator) {
    w.simulator = e->environment().simulator(env, episode_end);
    if (!w.simulator) throw UsageError(fmt::format("environment '{}' built no simulator", env.entry));
    try {
      w.simulator->symbols().validate();
    } catch (const std::invalid_argument& x) {
      throw UsageError(fmt::format("environment {}: {}", w.description, x.what()));
    }
  } else {
    Pomdp pomdp = e->environment().make(env);
    pomdp.validate();
    EpisodeEnd end;
    if (e->environment().episode_end) end = e->environment().episode_end(env, pomdp, episode_end);
    else if (episode_end != EpisodeEndRule::cap) end = EpisodeEnd::on_largest_reward(pomdp);
    w.simulator = std::make_shared<const TabularWorld>(std::move(pomdp), std::move(end));
  }
  w.rewards = RewardSymbolTable::from_values(w.symbols().rewards);
  return w;
}

IpomdpProblem World::problem() const { return IpomdpProblem::from_symbols(symbols()); }

PlanChain plan_chain_of(const FactorGraph& graph, const Registry& registry) {
  PlanChain planners;
  for (const ResolvedCall& c : graph.planners) planners.push_back(registry.require(EntryKind::planner, c.entry).planner().make(c));
  return planners;
}

RunPlan bind_run(FactorGraph graph, InferenceProgram program, const Registry& registry) {
  RunPlan plan;
  plan.protocol = Protocol::from(graph.experiment, registry);
  plan.world = make_world(graph, registry, plan.protocol.episode_end);
  plan.planners = plan_chain_of(graph, registry);
  plan.sized_graph = size_to_environment(graph, registry, plan.world.symbols().num_states);
  plan.graph = std::move(graph);
  plan.program = std::move(program);
  plan.registry = &registry;
  return plan;
}

// ---- the protocol -----------------------------------------------------------------------------

namespace {

/// What every trial of a run shares, built once: the protocol, the world and its expert, the plan
/// chain, the reference agents, and the run's options and observer.
struct TrialSetup {
  const FactorGraph& graph;
  const InferenceProgram& program;
  const Registry& registry;
  const ExperimentOptions& options;
  const ExperimentObserver& observer;
  const Protocol& protocol;
  const World& world;
  const PlanChain& planners;
  const IpomdpProblem& problem;
  const Expert& expert;
  /// The references: random actions; the true model's plan (a world with a tabular model); the
  /// expert (when it gives demonstrations).
  SampleAgent random_agent;
  std::optional<SampleAgent> true_agent;
  bool warm_start = false;
  int inner_threads = 1;  ///< threads each trial's inference may use
  std::vector<Polyline> scenery;  ///< the world's picture (empty: none)

  bool stop() const { return observer.interrupted && observer.interrupted(); }
};

/// One trial of the protocol: its streams, data and agent, advanced an episode and an update at a
/// time from the start or from a checkpoint.
class Trial {
 public:
  Trial(const TrialSetup& setup, int trial)
      : s_(setup),
        trial_(trial),
        t_(static_cast<std::uint64_t>(trial)),
        world_rng_(make_rng(setup.options.seed, {t_, kWorldStream})),
        expert_rng_(make_rng(setup.options.seed, {t_, kExpertStream})),
        act_rng_(make_rng(setup.options.seed, {t_, kActStream})),
        agent_(setup.random_agent) {
    rec_.trial = trial;
  }

  /// The update in progress or last done (for a failure's coordinates).
  int update() const { return update_; }

  /// Runs the trial to its end: its record, or nothing when it stopped (a signal, the time limit,
  /// an interrupted update). The observer is called holding `lock`.
  std::optional<TrialRecord> run(std::mutex& lock) {
    const auto& resume = s_.options.resume;
    const auto resumed = resume ? resume->find(trial_) : std::map<int, TrialCheckpoint>::const_iterator{};
    const bool has_checkpoint = resume && resumed != resume->end();
    if (has_checkpoint && resumed->second.complete) return resumed->second.record;  // a resumed run's finished trial, as it was
    if (s_.observer.stop_after_update && s_.observer.stop_after_update()) return std::nullopt;  // stopping: do not start it
    if (has_checkpoint && !restore(resumed->second)) return std::nullopt;
    while (n_ < s_.protocol.iterations) {
      if (s_.stop()) return std::nullopt;
      demonstrate();
      act();
      if (n_ - last_update_ < s_.protocol.update_every) continue;
      if (!learn(lock)) return std::nullopt;
    }
    rec_.agent_steps = n_;
    rec_.random = agent_reference(s_.random_agent, s_.world, s_.protocol, s_.options.seed, trial_, kRandomReference);
    if (s_.true_agent)
      rec_.true_model = agent_reference(*s_.true_agent, s_.world, s_.protocol, s_.options.seed, trial_, kTrueModelReference);
    if (s_.expert.gives_demonstrations())
      rec_.expert = expert_reference(s_.expert, s_.world, s_.protocol, s_.options.seed, trial_);
    std::lock_guard<std::mutex> g(lock);
    if (s_.observer.on_trial) s_.observer.on_trial(rec_);
    save(true);
    return rec_;
  }

 private:
  /// Inference, planning and the agent of update u on the data so far (its own seed: the same
  /// result whenever it runs, which is what lets a resume rebuild the agent instead of saving it).
  InferenceResult infer(int u, bool chains_only = false) {
    auto inputs = std::make_shared<InferenceInputs>();
    inputs->data = data_;
    inputs->problem = s_.problem;
    inputs->planners = s_.planners;
    ExecutorOptions eo;
    eo.threads = s_.inner_threads;
    eo.seed = derive_seed(s_.options.seed, {t_, kUpdateStream, static_cast<std::uint64_t>(u)});
    eo.plan_samples = !acts_with_policies(s_.program);
    eo.plan_controllers = s_.options.keep_samples;
    eo.interrupted = [this] { return s_.stop(); };
    if (s_.warm_start) eo.warm_start = &warm_;
    eo.chains_only = chains_only;
    return run_inference(s_.program, s_.graph, s_.registry, inputs, eo);
  }

  /// Continues from a checkpoint's update boundary, the agent rebuilt from its update; false when
  /// interrupted.
  bool restore(const TrialCheckpoint& c) {
    rec_ = c.record;
    data_ = c.data;
    n_ = c.n;
    last_update_ = c.last_update;
    update_ = c.update;
    world_rng_ = rng_from_state(c.world_rng);
    expert_rng_ = rng_from_state(c.expert_rng);
    act_rng_ = rng_from_state(c.act_rng);
    if (update_ > 0 && s_.warm_start) {
      // Update u's chains started where update u-1's stopped: replay the chains of updates 1..u-1
      // on the data each saw (same seeds, same starts) to reach that state again.
      const Dataset all = data_;
      for (int k = 1; k < update_; ++k) {
        const int h = rec_.updates[static_cast<std::size_t>(k - 1)].histories;
        if (h < 0 || static_cast<std::size_t>(h) > all.histories.size())
          throw std::runtime_error("this checkpoint does not say how many histories each update saw (written by an older ppi)");
        data_.histories.assign(all.histories.begin(), all.histories.begin() + h);
        const InferenceResult replay = infer(k, /*chains_only=*/true);
        if (replay.interrupted) return false;
        warm_ = replay.final_states;
      }
      data_ = all;
    }
    if (update_ > 0) {
      const InferenceResult res = infer(update_);
      if (res.interrupted) return false;
      if (s_.warm_start) warm_ = res.final_states;
      agent_ = agent_of(res, s_.program, s_.problem);
    }
    fallbacks_before_ = c.fallbacks_before;
    return true;
  }

  /// An expert episode before the agent's, with the protocol's probability until expert_until.
  void demonstrate() {
    const Protocol& p = s_.protocol;
    if (!s_.expert.gives_demonstrations() || !(static_cast<double>(n_) < p.expert_until) ||
        !(uniform01(expert_rng_) < p.expert_probability_at(n_)))
      return;
    std::unique_ptr<Controller> c = s_.expert.make_controller();
    c->reset(expert_rng_);
    Episode ep = run_episode(
        s_.world, expert_rng_, p.episode_cap, -1, Source::expert, [&] { return c->act(expert_rng_); },
        [&](int a, int o, double) { c->observe(a, o, expert_rng_); });
    rec_.expert_steps += ep.history.size();
    ++rec_.expert_episodes;
    data_.histories.push_back(std::move(ep.history));
  }

  /// One episode of the agent's own, within the trial's interactions.
  void act() {
    const Protocol& p = s_.protocol;
    agent_.begin_episode();
    Episode ep = run_episode(
        s_.world, world_rng_, p.episode_cap, p.iterations - n_, Source::agent, [&] { return agent_.act(*p.act, act_rng_); },
        [&](int a, int o, double r) { agent_.observe(a, o, r); });
    n_ += ep.history.size();
    rec_.cumulative_reward += ep.reward;
    ++rec_.agent_episodes;
    data_.histories.push_back(std::move(ep.history));
  }

  /// An update: inference from scratch on everything so far, plan, test; false when interrupted
  /// or when the run is to stop at this boundary.
  bool learn(std::mutex& lock) {
    last_update_ = n_;
    ++update_;
    UpdateRecord row;
    row.trial = trial_;
    row.update = update_;
    row.n = n_;
    row.expert_steps = rec_.expert_steps;
    row.expert_episodes = rec_.expert_episodes;
    row.cumulative_reward = rec_.cumulative_reward;
    row.fallbacks = agent_.fallbacks() - fallbacks_before_;
    row.histories = static_cast<int>(data_.histories.size());
    const InferenceResult res = infer(update_);
    if (res.interrupted) return false;
    if (s_.warm_start) warm_ = res.final_states;
    row.seconds_inference = res.seconds_sampling + res.seconds_weighting;
    row.seconds_planning = res.seconds_planning;
    agent_ = agent_of(res, s_.program, s_.problem);
    fallbacks_before_ = agent_.fallbacks();
    row.samples = agent_.size();
    row.ess = agent_.effective_sample_size();
    row.mh_acceptance = res.mh_proposals > 0 ? static_cast<double>(res.mh_accepted) / res.mh_proposals : -1.0;
    std::vector<double> ks, nodes;
    for (const RecordedSample& r : res.samples) {
      if (r.world) ks.push_back(r.world->num_instantiated);
      if (r.policy) nodes.push_back(r.policy->num_instantiated);
    }
    row.world_states = mean_or(ks, -1);
    row.policy_nodes = mean_or(nodes, -1);
    const auto t_test = std::chrono::steady_clock::now();
    std::vector<Polyline> poses;
    const bool drawn = s_.observer.on_path && !s_.scenery.empty();
    const TestReturns test = test_agent(agent_, s_.world, s_.protocol,
                                        derive_seed(s_.options.seed, {t_, kTestStream, static_cast<std::uint64_t>(update_)}),
                                        drawn ? &poses : nullptr);
    row.test_return = test.undiscounted;
    row.test_discounted = test.discounted;
    row.test_per_step = test.per_step;
    row.seconds_test = seconds_since(t_test);
    rec_.updates.push_back(row);
    UpdateTrace trace;
    trace.trial = trial_;
    trace.update = update_;
    trace.sweeps = res.trace;
    for (const RecordedSample& r : res.samples) trace.log_weights.push_back(r.log_weight);
    trace.weights = res.weights();
    std::lock_guard<std::mutex> g(lock);
    if (s_.observer.on_update) s_.observer.on_update(row, trace);
    if (drawn) s_.observer.on_path(trial_, update_, s_.scenery, poses);
    if (s_.options.keep_samples && s_.observer.on_samples) s_.observer.on_samples(trial_, update_, res);
    save(false);
    return !(s_.observer.stop_after_update && s_.observer.stop_after_update() && n_ < s_.protocol.iterations);
  }

  /// Hands the trial's state to the observer (`ppi infer --resume`).
  void save(bool complete) const {
    if (!s_.observer.on_checkpoint) return;
    TrialCheckpoint c;
    c.trial = trial_;
    c.complete = complete;
    c.record = rec_;
    c.data = data_;
    c.n = n_;
    c.last_update = last_update_;
    c.update = update_;
    c.fallbacks_before = fallbacks_before_;
    c.world_rng = rng_state(world_rng_);
    c.expert_rng = rng_state(expert_rng_);
    c.act_rng = rng_state(act_rng_);
    s_.observer.on_checkpoint(c);
  }

  const TrialSetup& s_;
  int trial_;
  std::uint64_t t_;
  TrialRecord rec_;
  Rng world_rng_, expert_rng_, act_rng_;
  Dataset data_;
  long long n_ = 0, last_update_ = 0;
  int update_ = 0;
  int fallbacks_before_ = 0;
  std::vector<WarmStart> warm_;  // where the last update's chains stopped (warm_start = on)
  SampleAgent agent_;
};

/// The true model's agent, the ceiling: its alpha-vector plan (the chain's PBVI or QMDP); BPI on
/// the policy graph of a large true model would cost minutes and does not change how it acts.
SampleAgent true_model_agent(const Pomdp& pomdp, const IpomdpProblem& problem, const PlanChain& planners, std::uint64_t seed) {
  auto truth = std::make_shared<const IpomdpSample>(known_model_sample(pomdp, problem.rewards));
  const auto plan = std::make_shared<const SolvedModel>(solve_plan_chain(pomdp, acting_planners(planners), derive_seed(seed, {kReferenceStream})));
  return SampleAgent::of_models({ModelTracker(truth, plan)}, {}, problem.rewards);
}


}  // namespace

ExperimentResult run_experiment(const FactorGraph& graph, const InferenceProgram& program, const Registry& registry,
                                const ExperimentOptions& options, const ExperimentObserver& observer) {
  return run_experiment(bind_run(graph, program, registry), options, observer);
}

ExperimentResult run_experiment(const RunPlan& plan, const ExperimentOptions& options, const ExperimentObserver& observer) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t seed = options.seed;
  const FactorGraph& graph = plan.sized_graph;
  const InferenceProgram& program = plan.program;
  const Registry& registry = *plan.registry;
  const Protocol& protocol = plan.protocol;
  const World& world = plan.world;
  const PlanChain& planners = plan.planners;
  const IpomdpProblem problem = world.problem();
  const Expert expert = graph.has_variable(kVarExpertObservations)
                            ? make_expert(graph.expert.value, registry, *world.simulator, derive_seed(seed, {kExpertStream}))
                            : Expert{};
  const Argument* warm_setting = program.settings.find("warm_start");

  std::vector<int> mine;  // 0-based indices of the trials this process runs
  for (int i = 0; i < protocol.trials; ++i)
    if (!options.runs_trial || options.runs_trial(i + 1)) mine.push_back(i);
  const int trials_at_once = options.threads_per_trial > 0 ? options.threads / std::min(options.threads, options.threads_per_trial)
                                                           : options.threads;
  const int outer = std::max(1, std::min(trials_at_once, static_cast<int>(mine.size())));
  const TrialSetup setup{graph,
                         program,
                         registry,
                         options,
                         observer,
                         protocol,
                         world,
                         planners,
                         problem,
                         expert,
                         SampleAgent::random(world.symbols().num_actions()),
                         world.model() ? std::optional<SampleAgent>(true_model_agent(*world.model(), problem, planners, seed))
                                       : std::nullopt,
                         warm_setting && warm_setting->value.text == "on",
                         std::max(1, options.threads / outer),
                         world.simulator->scenery()};
  std::mutex lock;
  std::vector<std::optional<TrialRecord>> trials(static_cast<std::size_t>(protocol.trials));
  bool interrupted = false;
  parallel_for(static_cast<int>(mine.size()), outer, [&](int k) {
    const int index = mine[static_cast<std::size_t>(k)];
    Trial trial(setup, index + 1);
    std::optional<TrialRecord> record;
    try {
      record = trial.run(lock);
    } catch (const ExperimentFailure&) {
      throw;
    } catch (const std::exception& e) {
      throw ExperimentFailure(index + 1, trial.update(), seed, e.what());
    }
    std::lock_guard<std::mutex> g(lock);
    if (record) trials[static_cast<std::size_t>(index)] = std::move(record);
    else interrupted = true;
  });

  ExperimentResult out;
  for (auto& t : trials)
    if (t) out.trials.push_back(std::move(*t));
  out.interrupted = interrupted;
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace ppi
