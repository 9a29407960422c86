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
#include "runtime/simulator.hpp"
#include "runtime/timing.hpp"

namespace ppi {
namespace {

using timing::seconds_since;

Formula formula_of(const Value& v) { return v.type == Value::Type::formula ? *v.formula : Formula::constant(v.number()); }

ActionRule action_rule_of(const ResolvedCall& c) {
  ActionRule r;
  if (c.entry == "weighted_sample") r.kind = ActionRule::Kind::weighted_sample, r.per_episode = c.word("per") == "episode";
  else if (c.entry == "greedy_mean") r.kind = ActionRule::Kind::greedy_mean;
  else if (c.entry == "epsilon_greedy") r.kind = ActionRule::Kind::epsilon_greedy, r.epsilon = c.number("epsilon");
  else if (c.entry == "forward_search") {
    r.kind = ActionRule::Kind::forward_search;
    r.search.depth = static_cast<int>(c.integer("depth"));
    r.search.branching = static_cast<int>(c.integer("branching"));
  } else {
    throw UsageError(fmt::format("action rule '{}' is not one ppi can run", c.entry));
  }
  return r;
}

/// The outcome of one episode.
struct Episode {
  History history;
  double reward = 0, discounted = 0;
};

/// Runs one episode of at most `cap` steps (and at most `budget` steps when ≥ 0) with `pick`
/// choosing actions and `tell` learning what happened.
template <class Pick, class Tell>
Episode run_episode(const World& world, Rng& rng, int cap, long long budget, Source source, Pick pick, Tell tell) {
  Episode ep;
  ep.history.source = source;
  Simulator sim(world.pomdp, rng);
  sim.reset();
  double discount = 1;
  for (int t = 0; t < cap && (budget < 0 || t < budget); ++t) {
    const int a = pick();
    const StepResult r = sim.step(a);
    ep.history.steps.push_back({a, r.observation, r.reward});
    ep.reward += r.reward;
    ep.discounted += discount * r.reward;
    discount *= world.pomdp.discount;
    tell(a, r.observation, r.reward);
    if (world.episode_end.ends(a, r.next_state, r.reward)) break;
  }
  return ep;
}

}  // namespace

TestReturns test_agent(const SampleAgent& agent, const World& world, const Protocol& protocol, std::uint64_t base) {
  std::vector<double> u, d, per_step;
  // Every test episode starts from the update's agent, so the greedy scores along a history
  // are the same in every episode that meets it: computed once.
  SampleAgent start = agent;
  start.share_episode_scores();
  for (int e = 0; e < protocol.test_episodes; ++e) {
    Rng rng = make_rng(base, {static_cast<std::uint64_t>(e)});
    SampleAgent a = start;
    a.begin_episode();
    const Episode ep = run_episode(
        world, rng, protocol.episode_cap, -1, Source::agent, [&] { return a.act(protocol.test_act, rng); },
        [&](int act, int o, double r) { a.observe(act, o, r); });
    u.push_back(ep.reward);
    d.push_back(ep.discounted);
    per_step.push_back(ep.history.size() == 0 ? 0.0 : ep.reward / ep.history.size());
  }
  return {MeanCi::of(u), MeanCi::of(d), MeanCi::of(per_step)};
}

namespace {

/// A policy that does not learn, through the same protocol: N interactions in capped episodes,
/// then the test episodes.
ReferenceRecord run_reference(const SampleAgent& agent, const World& world, const Protocol& protocol, std::uint64_t seed,
                              int trial, std::uint64_t which) {
  ReferenceRecord rec;
  rec.trial = trial;
  Rng rng = make_rng(seed, {static_cast<std::uint64_t>(trial), kReferenceStream, which});
  long long n = 0;
  SampleAgent a = agent;
  while (n < protocol.iterations) {
    a.begin_episode();
    const Episode ep = run_episode(
        world, rng, protocol.episode_cap, protocol.iterations - n, Source::agent, [&] { return a.act(protocol.act, rng); },
        [&](int act, int o, double r) { a.observe(act, o, r); });
    n += ep.history.size();
    rec.cumulative_reward += ep.reward;
  }
  const TestReturns test =
      test_agent(agent, world, protocol, derive_seed(seed, {static_cast<std::uint64_t>(trial), kReferenceStream, which, 1}));
  rec.test_return = test.undiscounted;
  rec.test_discounted = test.discounted;
  rec.test_per_step = test.per_step;
  return rec;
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

Protocol Protocol::from(const ResolvedCall& c) {
  Protocol p;
  p.trials = static_cast<int>(c.integer("trials"));
  p.iterations = c.integer("iterations");
  p.update_every = c.integer("update_every");
  p.episode_cap = static_cast<int>(c.integer("episode_cap"));
  p.test_episodes = static_cast<int>(c.integer("test_episodes"));
  p.expert_probability = formula_of(c.at("expert_probability"));
  p.expert_until = formula_of(c.at("expert_until")).evaluate({{"N", static_cast<double>(p.iterations)}});
  p.act = action_rule_of(c.call("act"));
  p.test_act = action_rule_of(c.call("test_act"));
  p.episode_end = episode_end_rule_of(c.word("episode_end"));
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
  if (!e || !e->make_environment) throw UsageError(fmt::format("environment '{}' cannot be built", env.entry));
  World w;
  w.pomdp = e->make_environment(env);
  w.pomdp.validate();
  if (e->episode_end) w.episode_end = e->episode_end(env, w.pomdp, episode_end);
  else if (episode_end != EpisodeEndRule::cap) w.episode_end = EpisodeEnd::on_largest_reward(w.pomdp);
  w.description = format_call(env);
  return w;
}

// ---- the protocol -----------------------------------------------------------------------------

ExperimentResult run_experiment(const FactorGraph& graph, const InferenceProgram& program, const Registry& registry,
                                const ExperimentOptions& options, const ExperimentObserver& observer) {
  const auto t0 = std::chrono::steady_clock::now();
  const Protocol protocol = Protocol::from(graph.experiment);
  const World world = make_world(graph, registry, protocol.episode_end);
  const std::uint64_t seed = options.seed;

  PlanChain planners;
  for (const ResolvedCall& c : graph.planners) {
    const Entry* p = registry.find(EntryKind::planner, c.entry);
    if (!p || !p->make_planner) throw UsageError(fmt::format("planner '{}' cannot plan", c.entry));
    planners.push_back(p->make_planner(c));
  }
  const IpomdpProblem problem = IpomdpProblem::from_domain(world.pomdp);
  const Expert expert = graph.has_variable(kVarExpertObservations)
                            ? make_expert(graph.expert.value, registry, world.pomdp, derive_seed(seed, {kExpertStream}))
                            : Expert{};

  // The references: random actions, and the true model's plan (the ceiling).
  const SampleAgent random_agent = SampleAgent::random(world.pomdp.num_actions());
  auto truth = std::make_shared<IpomdpSample>();
  truth->pomdp = world.pomdp;
  truth->reward_probs = deterministic_reward_probs(world.pomdp, problem.rewards);
  truth->rvals = problem.rewards.values();
  truth->num_instantiated = world.pomdp.num_states();
  // The ceiling is the true model's alpha-vector plan (the chain's PBVI or QMDP): BPI on the policy
  // graph of a large true model would cost minutes and does not change how the agent acts.
  const auto truth_plan = std::make_shared<const SolvedModel>(
      solve_plan_chain(world.pomdp, acting_planners(planners), derive_seed(seed, {kReferenceStream})));
  const SampleAgent true_agent = SampleAgent::of_models({ModelTracker(truth, truth_plan)}, {}, problem.rewards);

  std::vector<int> mine;  // 0-based indices of the trials this process runs
  for (int i = 0; i < protocol.trials; ++i)
    if (!options.runs_trial || options.runs_trial(i + 1)) mine.push_back(i);
  const int outer = std::max(1, std::min(options.threads, static_cast<int>(mine.size())));
  const int inner = std::max(1, options.threads / outer);
  std::mutex lock;
  std::vector<std::optional<TrialRecord>> trials(static_cast<std::size_t>(protocol.trials));
  bool interrupted = false;
  const auto stop = [&] { return observer.interrupted && observer.interrupted(); };
  // A trial that stops here (a signal, the time limit, an interrupted update) marks the result.
  const auto stop_trial = [&] {
    std::lock_guard<std::mutex> g(lock);
    interrupted = true;
  };
  const Argument* warm_setting = program.settings.find("warm_start");
  const bool warm_start = warm_setting && warm_setting->value.text == "on";

  parallel_for(static_cast<int>(mine.size()), outer, [&](int k) {
    const int index = mine[static_cast<std::size_t>(k)];
    const int trial = index + 1;
    int update = 0;
    try {
      TrialRecord rec;
      rec.trial = trial;
      const auto t = static_cast<std::uint64_t>(trial);
      Rng world_rng = make_rng(seed, {t, kWorldStream});
      Rng expert_rng = make_rng(seed, {t, kExpertStream});
      Rng act_rng = make_rng(seed, {t, kActStream});
      Dataset data;
      long long n = 0, last_update = 0;
      int fallbacks_before = 0;
      std::vector<WarmStart> warm;  // where the last update's chains stopped (warm_start = on)
      SampleAgent agent = random_agent;
      // Inference, planning and the agent of update u on `data` (its own seed: the same result
      // whenever it runs, which is what lets a resume rebuild the agent instead of saving it).
      const auto infer_update = [&](int u, bool chains_only = false) {
        auto inputs = std::make_shared<InferenceInputs>();
        inputs->data = data;
        inputs->problem = problem;
        inputs->true_states = world.pomdp.num_states();
        inputs->planners = planners;
        ExecutorOptions eo;
        eo.threads = inner;
        eo.seed = derive_seed(seed, {t, kUpdateStream, static_cast<std::uint64_t>(u)});
        eo.plan_samples = !acts_with_policies(program);
        eo.plan_controllers = options.keep_samples;
        eo.interrupted = stop;
        if (warm_start) eo.warm_start = &warm;
        eo.chains_only = chains_only;
        return run_inference(program, graph, registry, inputs, eo);
      };
      const auto checkpoint = [&](bool complete) {
        if (!observer.on_checkpoint) return;
        TrialCheckpoint c;
        c.trial = trial;
        c.complete = complete;
        c.record = rec;
        c.data = data;
        c.n = n;
        c.last_update = last_update;
        c.update = update;
        c.fallbacks_before = fallbacks_before;
        c.world_rng = rng_state(world_rng);
        c.expert_rng = rng_state(expert_rng);
        c.act_rng = rng_state(act_rng);
        observer.on_checkpoint(c);
      };
      const auto resumed = options.resume ? options.resume->find(trial) : std::map<int, TrialCheckpoint>::const_iterator{};
      const bool has_checkpoint = options.resume && resumed != options.resume->end();
      if (has_checkpoint && resumed->second.complete) {  // a resumed run's finished trial, as it was
        std::lock_guard<std::mutex> g(lock);
        trials[static_cast<std::size_t>(index)] = resumed->second.record;
        return;
      }
      if (observer.stop_after_update && observer.stop_after_update()) {  // stopping: do not start this trial
        stop_trial();
        return;
      }
      if (has_checkpoint) {  // continue from the update boundary, the agent rebuilt from its update
        const TrialCheckpoint& c = resumed->second;
        rec = c.record;
        data = c.data;
        n = c.n;
        last_update = c.last_update;
        update = c.update;
        world_rng = rng_from_state(c.world_rng);
        expert_rng = rng_from_state(c.expert_rng);
        act_rng = rng_from_state(c.act_rng);
        if (update > 0 && warm_start) {
          // Update u's chains started where update u-1's stopped: replay the chains of updates
          // 1..u-1 on the data each saw (same seeds, same starts) to reach that state again.
          const Dataset all = data;
          for (int k = 1; k < update; ++k) {
            const int h = rec.updates[static_cast<std::size_t>(k - 1)].histories;
            if (h < 0 || static_cast<std::size_t>(h) > all.histories.size())
              throw std::runtime_error("this checkpoint does not say how many histories each update saw (written by an older ppi)");
            data.histories.assign(all.histories.begin(), all.histories.begin() + h);
            const InferenceResult replay = infer_update(k, /*chains_only=*/true);
            if (replay.interrupted) {
              stop_trial();
              return;
            }
            warm = replay.final_states;
          }
          data = all;
        }
        if (update > 0) {
          const InferenceResult res = infer_update(update);
          if (res.interrupted) {
            stop_trial();
            return;
          }
          if (warm_start) warm = res.final_states;
          agent = agent_of(res, program, problem);
        }
        fallbacks_before = c.fallbacks_before;
      }
      while (n < protocol.iterations) {
        if (stop()) {
          stop_trial();
          return;
        }
        if (expert.gives_demonstrations() && static_cast<double>(n) < protocol.expert_until &&
            uniform01(expert_rng) < protocol.expert_probability_at(n)) {
          std::unique_ptr<Controller> c = expert.make_controller();
          c->reset(expert_rng);
          Episode ep = run_episode(
              world, expert_rng, protocol.episode_cap, -1, Source::expert, [&] { return c->act(expert_rng); },
              [&](int a, int o, double) { c->observe(a, o, expert_rng); });
          rec.expert_steps += ep.history.size();
          ++rec.expert_episodes;
          data.histories.push_back(std::move(ep.history));
        }
        agent.begin_episode();
        Episode ep = run_episode(
            world, world_rng, protocol.episode_cap, protocol.iterations - n, Source::agent,
            [&] { return agent.act(protocol.act, act_rng); }, [&](int a, int o, double r) { agent.observe(a, o, r); });
        n += ep.history.size();
        rec.cumulative_reward += ep.reward;
        ++rec.agent_episodes;
        data.histories.push_back(std::move(ep.history));
        if (n - last_update < protocol.update_every) continue;

        // An update: inference from scratch on everything so far, plan, test.
        last_update = n;
        ++update;
        UpdateRecord row;
        row.trial = trial;
        row.update = update;
        row.n = n;
        row.expert_steps = rec.expert_steps;
        row.expert_episodes = rec.expert_episodes;
        row.cumulative_reward = rec.cumulative_reward;
        row.fallbacks = agent.fallbacks() - fallbacks_before;
        row.histories = static_cast<int>(data.histories.size());
        const InferenceResult res = infer_update(update);
        if (res.interrupted) {
          stop_trial();
          return;
        }
        if (warm_start) warm = res.final_states;
        row.seconds_inference = res.seconds_sampling + res.seconds_weighting;
        row.seconds_planning = res.seconds_planning;
        agent = agent_of(res, program, problem);
        fallbacks_before = agent.fallbacks();
        row.samples = agent.size();
        row.ess = agent.effective_sample_size();
        row.mh_acceptance = res.mh_proposals > 0 ? static_cast<double>(res.mh_accepted) / res.mh_proposals : -1.0;
        std::vector<double> ks, nodes;
        for (const RecordedSample& s : res.samples) {
          if (s.world) ks.push_back(s.world->num_instantiated);
          if (s.policy) nodes.push_back(s.policy->num_instantiated);
        }
        row.world_states = mean_or(ks, -1);
        row.policy_nodes = mean_or(nodes, -1);
        const auto t_test = std::chrono::steady_clock::now();
        const TestReturns test = test_agent(agent, world, protocol, derive_seed(seed, {t, kTestStream, static_cast<std::uint64_t>(update)}));
        row.test_return = test.undiscounted;
        row.test_discounted = test.discounted;
        row.test_per_step = test.per_step;
        row.seconds_test = seconds_since(t_test);
        rec.updates.push_back(row);
        UpdateTrace trace;
        trace.trial = trial;
        trace.update = update;
        trace.sweeps = res.trace;
        for (const RecordedSample& s : res.samples) trace.log_weights.push_back(s.log_weight);
        trace.weights = res.weights();
        std::lock_guard<std::mutex> g(lock);
        if (observer.on_update) observer.on_update(row, trace);
        if (options.keep_samples && observer.on_samples) observer.on_samples(trial, update, res);
        checkpoint(false);
        if (observer.stop_after_update && observer.stop_after_update() && n < protocol.iterations) {
          interrupted = true;
          return;
        }
      }
      rec.agent_steps = n;
      rec.random = run_reference(random_agent, world, protocol, seed, trial, 0);
      rec.true_model = run_reference(true_agent, world, protocol, seed, trial, 1);
      std::lock_guard<std::mutex> g(lock);
      trials[static_cast<std::size_t>(index)] = rec;
      if (observer.on_trial) observer.on_trial(rec);
      checkpoint(true);
    } catch (const ExperimentFailure&) {
      throw;
    } catch (const std::exception& e) {
      throw ExperimentFailure(trial, update, seed, e.what());
    }
  });

  ExperimentResult out;
  for (auto& t : trials)
    if (t) out.trials.push_back(std::move(*t));
  out.interrupted = interrupted;
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace ppi
