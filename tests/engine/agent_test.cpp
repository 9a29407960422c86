// The weighted-sample agent (engine/agent.hpp; paper §3.3): importance weights against
// independently computed forward-pass likelihoods (§7.4 test 3), exact zeros, the all-zero
// fallback, the action rules (greedy_mean, weighted_sample frequencies, random, ε-greedy,
// forward search at depth 0), policy agents, copies; and soft_greedy_probability (ε-soft greedy,
// engine/builtin_kernels.hpp).
//
// Statistical checks are chi-square goodness-of-fit tests with 2 degrees of freedom over a fixed set
// of seeds; the threshold 18.42 is the 1 − 10⁻⁴ quantile (for 2 dof the tail is exp(−x/2)), so a
// correct implementation fails one of them for a given seed set with probability 10⁻⁴.
#include "engine/agent.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>

#include "engine/builtin_kernels.hpp"
#include "inference/ipomdp_posterior.hpp"
#include "inference/planning/plan_chain.hpp"
#include "runtime/fsc.hpp"
#include "runtime/rng.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/domains/tiger.hpp"
#include "tests/engine/engine_fixtures.hpp"

using namespace ppi;
using namespace ppi::testing;

namespace {

// Ties are broken at random; these scores have none, so the stream only needs to exist.
Rng tie_rng = make_rng(7, {0x7e});

constexpr double kChi2Dof2 = 18.42;  // P(χ²₂ > 18.42) = 1e-4

std::shared_ptr<const SolvedModel> solved(const Pomdp& p, const std::string& planner = "pbvi") {
  PbviOptions pbvi;
  pbvi.beliefs = 100;
  pbvi.backups = 20;
  BpiOptions bpi = default_bpi_options();
  return solved_by(p, planner, pbvi, bpi, 9);
}

Pomdp tiger_with(double accuracy, double start_left = 0.5, double listen_reward = -1) {
  Pomdp p = domains::tiger(accuracy);
  p.start = Eigen::Vector2d(start_left, 1 - start_left);
  p.R(0, kListen) = p.R(1, kListen) = listen_reward;
  p.validate();
  return p;
}

/// One tracker per model, over a shared reward table.
std::vector<ModelTracker> trackers(const std::vector<Pomdp>& models, const RewardSymbolTable& rewards, const std::string& planner = "pbvi") {
  std::vector<ModelTracker> out;
  for (const Pomdp& m : models) out.emplace_back(as_sample(m, rewards), solved(m, planner));
  return out;
}

double chi_square(const std::vector<int>& counts, const std::vector<double>& p) {
  double total = 0;
  for (int c : counts) total += c;
  double x = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    const double e = total * p[i];
    x += (counts[i] - e) * (counts[i] - e) / e;
  }
  return x;
}

std::vector<int> action_counts(const SampleAgent& agent, const ActionRule& rule, int draws, std::uint64_t seed) {
  std::vector<int> counts(static_cast<std::size_t>(agent.num_actions()), 0);
  for (int i = 0; i < draws; ++i) {
    Rng rng = make_rng(seed, {static_cast<std::uint64_t>(i)});
    ++counts[static_cast<std::size_t>(agent.act(rule, rng))];
  }
  return counts;
}

enum class Rule { weighted_sample, greedy_mean, epsilon_greedy, forward_search };

/// A built-in rule, usable where a `const ActionRule&` is.
struct RuleHolder {
  std::shared_ptr<const ActionRule> p;
  operator const ActionRule&() const { return *p; }
  std::string name() const { return p->name(); }
};

RuleHolder rule(Rule kind, double epsilon = 0.1) {
  switch (kind) {
    case Rule::weighted_sample: return {std::make_shared<const WeightedSample>()};
    case Rule::greedy_mean: return {std::make_shared<const GreedyMean>()};
    case Rule::epsilon_greedy: return {std::make_shared<const EpsilonGreedy>(epsilon)};
    case Rule::forward_search: return {std::make_shared<const ForwardSearch>(ForwardSearchOptions{})};
  }
  return {};
}

/// argmax_a Σ_i w_i Q_i(b_i, a) computed from the trackers' own plans and beliefs (lowest on ties).
int weighted_argmax(const std::vector<ModelTracker>& models, const std::vector<double>& w) {
  Eigen::VectorXd total = Eigen::VectorXd::Zero(3);
  for (std::size_t i = 0; i < models.size(); ++i)
    if (w[i] > 0) total += w[i] * models[i].plan().q_values(models[i].model().pomdp, models[i].belief());
  int best = 0;
  for (int a = 1; a < total.size(); ++a)
    if (total[a] > total[best]) best = a;
  return best;
}

std::vector<double> normalised(std::vector<double> log_w) {
  double top = -std::numeric_limits<double>::infinity();
  for (double l : log_w) top = std::max(top, l);
  double z = 0;
  for (double& l : log_w) z += (l = std::exp(l - top));
  for (double& l : log_w) l /= z;
  return log_w;
}

}  // namespace

TEST_CASE("agent: weights are the normalised products of each model's filter probabilities", "[agent]") {
  const Pomdp truth = domains::tiger();
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(truth);
  const std::vector<Pomdp> models = {tiger_with(0.85), tiger_with(0.7), tiger_with(0.95), tiger_with(0.6, 0.8)};
  const std::vector<double> prior = {0.0, std::log(2.0), -0.5, 0.3};
  SampleAgent agent = SampleAgent::of_models(trackers(models, rewards), prior, rewards);
  REQUIRE(agent.size() == 4);
  {
    const std::vector<double> w0 = normalised(prior);
    for (std::size_t i = 0; i < w0.size(); ++i) CHECK(agent.weights()[i] == Approx(w0[i]).epsilon(1e-12));
  }
  Rng rng = make_rng(51, {0xd1});
  Simulator world(truth, rng);
  std::vector<History> episodes;
  for (int episode = 0; episode < 4; ++episode) {
    agent.begin_episode();
    world.reset();
    History h;
    for (int t = 0; t < 8; ++t) {
      const int a = uniform01(rng) < 0.75 ? kListen : (uniform01(rng) < 0.5 ? kOpenLeft : kOpenRight);
      const StepResult r = world.step(a);
      h.steps.push_back({a, r.observation, r.reward});
      agent.observe(a, r.observation, r.reward);
      if (a != kListen) break;
    }
    episodes.push_back(h);
    // Independently: prior + Σ over episodes of each model's forward-pass log-likelihood (beliefs
    // restart per episode, weights carry over).
    std::vector<double> log_w = prior;
    for (std::size_t i = 0; i < models.size(); ++i) {
      const auto probs = deterministic_reward_probs(models[i], rewards);
      for (const History& e : episodes) log_w[i] += history_log_likelihood(models[i], probs, rewards, e);
    }
    const std::vector<double> expected = normalised(log_w);
    double sum = 0;
    for (std::size_t i = 0; i < expected.size(); ++i) {
      INFO("episode " << episode << " model " << i);
      CHECK(agent.weights()[i] == Approx(expected[i]).epsilon(1e-9).margin(1e-300));
      sum += agent.weights()[i];
    }
    CHECK(sum == Approx(1.0).epsilon(1e-12));
  }
  CHECK(agent.fallbacks() == 0);
  // The data separates the models: the weights are no longer the prior's.
  CHECK(agent.effective_sample_size() < 3.9);
}

TEST_CASE("agent: a model that rules out what happened gets weight exactly zero, for good", "[agent]") {
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  // Model 1 hears perfectly: after "left" the tiger is surely left, and a second listen cannot hear "right".
  SampleAgent agent = SampleAgent::of_models(trackers({tiger_with(0.85), tiger_with(1.0)}, rewards), {}, rewards);
  CHECK(agent.weights() == std::vector<double>{0.5, 0.5});
  agent.observe(kListen, kHearLeft, -1.0);
  CHECK(agent.weights()[1] > 0);
  agent.observe(kListen, kHearRight, -1.0);
  CHECK(agent.weights()[1] == 0.0);
  CHECK(agent.weights()[0] == 1.0);
  CHECK(agent.fallbacks() == 0);
  // Later steps both models allow do not bring it back, nor does a new episode.
  agent.observe(kListen, kHearRight, -1.0);
  agent.begin_episode();
  agent.observe(kListen, kHearLeft, -1.0);
  CHECK(agent.weights()[1] == 0.0);
  CHECK(agent.weights()[0] == 1.0);
  CHECK(agent.effective_sample_size() == 1.0);
}

TEST_CASE("agent: a reward outside the symbol table is evidence, as in history_log_likelihood", "[agent]") {
  // Every model's reward distribution gives a reward it has no symbol for probability 0
  // (history_log_likelihood returns −∞ for such a history), so the step is an all-zero step:
  // weights kept, one fallback.
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  const std::vector<Pomdp> models = {tiger_with(0.85), tiger_with(0.6)};
  SampleAgent agent = SampleAgent::of_models(trackers(models, rewards), {}, rewards);
  agent.observe(kListen, kHearLeft, -1.0);
  agent.observe(kListen, kHearLeft, -1.0);
  const std::vector<double> before = agent.weights();
  const History h{Source::agent, {{kListen, kHearLeft, -1.0}, {kListen, kHearLeft, -1.0}, {kListen, kHearLeft, 12345.0}}};
  for (const Pomdp& m : models)
    REQUIRE(history_log_likelihood(m, deterministic_reward_probs(m, rewards), rewards, h) == -std::numeric_limits<double>::infinity());
  agent.observe(kListen, kHearLeft, 12345.0);
  CHECK(agent.fallbacks() == 1);
  CHECK(agent.weights() == before);
}

TEST_CASE("agent: when every model gives zero the weights stay as before and fallbacks counts it", "[agent]") {
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  SECTION("every model forbids the observation") {
    SampleAgent agent = SampleAgent::of_models(trackers({tiger_with(1.0), tiger_with(1.0, 0.7)}, rewards), {0.0, 1.0}, rewards);
    agent.observe(kListen, kHearLeft, -1.0);
    const std::vector<double> before = agent.weights();
    agent.observe(kListen, kHearRight, -1.0);  // both hear perfectly: impossible for both
    CHECK(agent.weights() == before);
    CHECK(agent.fallbacks() == 1);
    for (double w : agent.weights()) CHECK(std::isfinite(w));
    // Beliefs restarted from the observation (b ∝ Ω[listen](·, right) = tiger right), so a
    // further "right" is certain for both, and the weights are unchanged.
    agent.observe(kListen, kHearRight, -1.0);
    CHECK(agent.fallbacks() == 1);
    CHECK(agent.weights()[0] == Approx(before[0]).epsilon(1e-12));
    CHECK(agent.weights()[1] == Approx(before[1]).epsilon(1e-12));
  }
  SECTION("the only models that allow the step already have weight zero") {
    // Model 1's listening costs 2, so the first step (a listen costing 1) rules it out; the
    // second (a listen costing 2) is allowed only by it. Every w_i·p_i is zero.
    RewardSymbolTable table = RewardSymbolTable::from_values({-100.0, -2.0, -1.0, 10.0});
    SampleAgent agent =
        SampleAgent::of_models(trackers({tiger_with(0.85), tiger_with(0.85, 0.5, -2.0)}, table), {}, table);
    agent.observe(kListen, kHearLeft, -1.0);
    REQUIRE(agent.weights() == std::vector<double>{1.0, 0.0});
    agent.observe(kListen, kHearLeft, -2.0);
    CHECK(agent.weights() == std::vector<double>{1.0, 0.0});
    CHECK(agent.fallbacks() == 1);
  }
}

TEST_CASE("agent: greedy_mean takes the argmax of the weighted mean Q", "[agent]") {
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  // Model 0 is sure the tiger is left (open right), model 1 sure it is right (open left).
  const std::vector<Pomdp> models = {tiger_with(0.85, 0.99), tiger_with(0.85, 0.01)};
  std::set<int> seen;
  Rng rng = make_rng(52, {0xd2});
  for (double w0 : {1.0, 0.9, 0.75, 0.6, 0.5, 0.4, 0.25, 0.1, 0.0}) {
    const std::vector<double> log_w = {std::log(w0), std::log(1 - w0)};
    SampleAgent agent = SampleAgent::of_models(trackers(models, rewards), log_w, rewards);
    std::vector<ModelTracker> independent = trackers(models, rewards);
    for (int t = 0; t < 2; ++t) {
      INFO("w0 = " << w0 << " step " << t);
      const int a = agent.act(rule(Rule::greedy_mean), rng);
      CHECK(a == weighted_argmax(independent, agent.weights()));
      seen.insert(a);
      agent.observe(kListen, kHearRight, -1.0);
      for (ModelTracker& m : independent) m.observe(kListen, kHearRight, rewards.find(-1.0));
    }
  }
  // The rule is not constant over these weights: each action is chosen somewhere.
  CHECK(seen == std::set<int>{kListen, kOpenLeft, kOpenRight});
}

TEST_CASE("agent: weighted_sample picks a model by weight and takes its preferred action", "[agent]") {
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  // Preferred actions at b0: open right (tiger surely left), open left, listen.
  std::vector<ModelTracker> models = trackers({tiger_with(0.85, 0.99), tiger_with(0.85, 0.01), tiger_with(0.85, 0.5)}, rewards);
  REQUIRE(models[0].best_action(tie_rng) == kOpenRight);
  REQUIRE(models[1].best_action(tie_rng) == kOpenLeft);
  REQUIRE(models[2].best_action(tie_rng) == kListen);
  const std::vector<double> w = {0.5, 0.3, 0.2};
  const SampleAgent agent = SampleAgent::of_models(models, {std::log(w[0]), std::log(w[1]), std::log(w[2])}, rewards);
  const int draws = 20000;
  const std::vector<int> counts = action_counts(agent, rule(Rule::weighted_sample), draws, 53);
  // Action frequencies: listen ← model 2 (0.2), open-left ← model 1 (0.3), open-right ← model 0 (0.5).
  const double x = chi_square(counts, {w[2], w[1], w[0]});
  INFO("counts " << counts[0] << " " << counts[1] << " " << counts[2] << ", chi-square " << x);
  CHECK(x < kChi2Dof2);
  // A model of weight zero is never drawn.
  const SampleAgent one = SampleAgent::of_models(models, {0.0, -std::numeric_limits<double>::infinity(), 0.0}, rewards);
  CHECK(action_counts(one, rule(Rule::weighted_sample), 2000, 54)[kOpenLeft] == 0);
}

TEST_CASE("agent: the random agent and epsilon_greedy with epsilon 1 act uniformly", "[agent]") {
  const int draws = 30000;
  SECTION("random") {
    SampleAgent agent = SampleAgent::random(3);
    CHECK(agent.is_random());
    CHECK(agent.size() == 0);
    for (Rule k : {Rule::weighted_sample, Rule::greedy_mean, Rule::forward_search}) {
      const std::vector<int> counts = action_counts(agent, rule(k), draws, 55);
      const double x = chi_square(counts, {1.0 / 3, 1.0 / 3, 1.0 / 3});
      INFO(rule(k).name() << ": counts " << counts[0] << " " << counts[1] << " " << counts[2] << ", chi-square " << x);
      CHECK(x < kChi2Dof2);
    }
    agent.observe(kListen, kHearLeft, -1.0);  // nothing to update
    agent.begin_episode();
    CHECK(agent.weights().empty());
    CHECK(agent.fallbacks() == 0);
    CHECK_THROWS_AS(SampleAgent::random(0), std::invalid_argument);
  }
  SECTION("epsilon_greedy") {
    const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
    const SampleAgent agent = SampleAgent::of_models(trackers({tiger_with(0.85)}, rewards), {}, rewards);
    const std::vector<int> counts = action_counts(agent, rule(Rule::epsilon_greedy, 1.0), draws, 56);
    const double x = chi_square(counts, {1.0 / 3, 1.0 / 3, 1.0 / 3});
    INFO("counts " << counts[0] << " " << counts[1] << " " << counts[2] << ", chi-square " << x);
    CHECK(x < kChi2Dof2);
    // ε = 0 is greedy_mean: always listen at b0.
    CHECK(action_counts(agent, rule(Rule::epsilon_greedy, 0.0), 500, 57)[kListen] == 500);
    // ε = 0.3: the greedy action gets 1 − ε + ε/3 = 0.8, the others 0.1 each.
    const std::vector<int> mixed = action_counts(agent, rule(Rule::epsilon_greedy, 0.3), draws, 58);
    const double xm = chi_square(mixed, {0.8, 0.1, 0.1});
    INFO("ε = 0.3 counts " << mixed[0] << " " << mixed[1] << " " << mixed[2] << ", chi-square " << xm);
    CHECK(xm < kChi2Dof2);
  }
}

TEST_CASE("agent: forward_search at depth 0 equals greedy_mean", "[agent]") {
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  const std::vector<Pomdp> models = {tiger_with(0.85, 0.99), tiger_with(0.85, 0.01), tiger_with(0.7, 0.5)};
  ForwardSearchOptions depth0;
  depth0.depth = 0;
  depth0.branching = 2;
  const ForwardSearch search(depth0);
  Rng rng = make_rng(59, {0xd3});
  std::set<int> seen;
  for (int trial = 0; trial < 12; ++trial) {
    const std::vector<double> log_w = {std::log(uniform01(rng) + 0.01), std::log(uniform01(rng) + 0.01), std::log(uniform01(rng) + 0.01)};
    SampleAgent agent = SampleAgent::of_models(trackers(models, rewards), log_w, rewards);
    for (int t = 0; t < 3; ++t) {
      INFO("trial " << trial << " step " << t);
      const int greedy = agent.act(rule(Rule::greedy_mean), rng);
      CHECK(agent.act(search, rng) == greedy);
      seen.insert(greedy);
      agent.observe(kListen, uniform01(rng) < 0.5 ? kHearLeft : kHearRight, -1.0);
    }
  }
  CHECK(seen.size() >= 2);
}

TEST_CASE("agent: forward_search needs models with PBVI value functions", "[agent]") {
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  Rng rng = make_rng(60);
  const RuleHolder search = rule(Rule::forward_search);
  const SampleAgent policies = SampleAgent::of_policies({PolicyTracker(std::make_shared<const Fsc>(listen_twice()))}, {});
  CHECK_THROWS_AS(policies.act(search, rng), std::invalid_argument);
  const SampleAgent qmdp = SampleAgent::of_models(trackers({tiger_with(0.85)}, rewards, "qmdp"), {}, rewards);
  CHECK_THROWS_AS(qmdp.act(search, rng), std::invalid_argument);
  // greedy_mean works with either.
  CHECK(policies.act(rule(Rule::greedy_mean), rng) == kListen);
  CHECK_NOTHROW(qmdp.act(rule(Rule::greedy_mean), rng));
}

TEST_CASE("agent: copies are independent (test episodes run on a copy)", "[agent]") {
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  SampleAgent agent = SampleAgent::of_models(trackers({tiger_with(0.85), tiger_with(0.6), tiger_with(1.0)}, rewards), {}, rewards);
  agent.observe(kListen, kHearLeft, -1.0);
  const std::vector<double> weights = agent.weights();
  Rng rng = make_rng(61);
  const int action = agent.act(rule(Rule::greedy_mean), rng);
  SampleAgent copy = agent;
  copy.begin_episode();
  copy.observe(kListen, kHearRight, -1.0);
  copy.observe(kListen, kHearRight, -1.0);
  copy.observe(kListen, kHearRight, -1.0);
  CHECK(copy.weights() != weights);
  CHECK(copy.act(rule(Rule::greedy_mean), rng) == kOpenLeft);
  // The original is untouched: same weights, same belief (same greedy action), same fallbacks.
  CHECK(agent.weights() == weights);
  CHECK(agent.act(rule(Rule::greedy_mean), rng) == action);
  CHECK(agent.fallbacks() == 0);
  // And it continues as if the copy never existed.
  SampleAgent twin = SampleAgent::of_models(trackers({tiger_with(0.85), tiger_with(0.6), tiger_with(1.0)}, rewards), {}, rewards);
  twin.observe(kListen, kHearLeft, -1.0);
  agent.observe(kListen, kHearLeft, -1.0);
  twin.observe(kListen, kHearLeft, -1.0);
  CHECK(agent.weights() == twin.weights());
}

TEST_CASE("agent: shared episode scores give the actions computed without them", "[agent]") {
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  const SampleAgent plain =
      SampleAgent::of_models(trackers({tiger_with(0.85), tiger_with(0.6), tiger_with(1.0)}, rewards), {0.0, -0.5, -1.0}, rewards);
  SampleAgent start = plain;
  start.share_episode_scores();
  const Pomdp world = domains::tiger();
  const RuleHolder greedy = rule(Rule::greedy_mean);
  // Test episodes: every one from a fresh copy, many sharing their first steps.
  int steps = 0;
  for (std::uint64_t e = 0; e < 200; ++e) {
    SampleAgent a = start, b = plain;
    a.begin_episode();
    b.begin_episode();
    Rng world_rng = make_rng(63, {e});
    Simulator sim(world, world_rng);
    sim.reset();
    Rng ra = make_rng(64, {e}), rb = make_rng(64, {e});
    for (int t = 0; t < 6; ++t, ++steps) {
      const int act = a.act(greedy, ra);
      REQUIRE(act == b.act(greedy, rb));
      const StepResult r = sim.step(act);
      a.observe(act, r.observation, r.reward);
      b.observe(act, r.observation, r.reward);
    }
  }
  CHECK(steps == 1200);
  // A copy that begins a second episode has carried its weights over: the scores of its first
  // episode's histories no longer apply, and it acts as the plain agent does.
  const auto second_episode_action = [&](SampleAgent agent) {
    Rng rng = make_rng(65);
    agent.begin_episode();
    agent.act(greedy, rng);
    agent.observe(kListen, kHearLeft, -1.0);
    const int first_episode = agent.act(greedy, rng);
    for (int t = 0; t < 12; ++t) agent.observe(kListen, kHearLeft, -1.0);
    agent.begin_episode();
    agent.observe(kListen, kHearLeft, -1.0);
    return std::make_pair(first_episode, agent.act(greedy, rng));
  };
  const auto memo = second_episode_action(start), direct = second_episode_action(plain);
  CHECK(memo == direct);
  // The history of the two calls is the same, but the weights are not: the actions differ, so a
  // memo kept into the second episode would have been caught.
  CHECK(direct.first != direct.second);
}

TEST_CASE("agent: begin_episode restarts beliefs and keeps weights", "[agent]") {
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  SampleAgent agent = SampleAgent::of_models(trackers({tiger_with(0.85), tiger_with(0.7)}, rewards), {}, rewards);
  Rng rng = make_rng(62);
  for (int t = 0; t < 3; ++t) agent.observe(kListen, kHearLeft, -1.0);
  CHECK(agent.act(rule(Rule::greedy_mean), rng) == kOpenRight);
  const std::vector<double> w = agent.weights();
  agent.begin_episode();
  CHECK(agent.weights() == w);
  CHECK(agent.act(rule(Rule::greedy_mean), rng) == kListen);
}

TEST_CASE("agent: controller samples keep their weights and act by node distribution", "[agent]") {
  const auto listen = std::make_shared<const Fsc>(listen_twice());
  const auto open = std::make_shared<const Fsc>(Fsc::deterministic(3, {kOpenLeft}, {{0, 0}}));
  SampleAgent agent = SampleAgent::of_policies({PolicyTracker(listen), PolicyTracker(open)}, {std::log(0.7), std::log(0.3)});
  CHECK(agent.weights()[0] == Approx(0.7));
  CHECK(agent.weights()[1] == Approx(0.3));
  Rng rng = make_rng(63);
  CHECK(agent.act(rule(Rule::greedy_mean), rng) == kListen);  // 0.7·ψ_listen > 0.3·ψ_open
  const std::vector<int> counts = action_counts(agent, rule(Rule::weighted_sample), 20000, 64);
  CHECK(counts[kOpenRight] == 0);
  const double x = chi_square({counts[kListen], counts[kOpenLeft]}, {0.7, 0.3});  // 1 dof here
  INFO("counts " << counts[0] << " " << counts[1] << ", chi-square " << x);
  CHECK(x < 15.14);  // P(χ²₁ > 15.14) = 1e-4
  // The open-left controller gave listening probability 0: controller weights are not updated.
  agent.observe(kListen, kHearLeft, -1.0);
  agent.observe(kListen, kHearLeft, -1.0);  // listen_twice is now at node 3: open right
  CHECK(agent.weights()[0] == Approx(0.7));
  CHECK(agent.weights()[1] == Approx(0.3));
  CHECK(agent.fallbacks() == 0);
  CHECK(agent.act(rule(Rule::greedy_mean), rng) == kOpenRight);
  agent.begin_episode();
  CHECK(agent.act(rule(Rule::greedy_mean), rng) == kListen);
}

TEST_CASE("agent: construction checks its inputs and normalises log-weights", "[agent]") {
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  CHECK_THROWS_AS(SampleAgent::of_models({}, {}, rewards), std::invalid_argument);
  CHECK_THROWS_AS(SampleAgent::of_models(trackers({tiger_with(0.85)}, rewards), {0.0, 0.0}, rewards), std::invalid_argument);
  CHECK_THROWS_AS(SampleAgent::of_models(trackers({tiger_with(0.85)}, rewards), {std::nan("")}, rewards), std::invalid_argument);
  CHECK_THROWS_AS(SampleAgent::of_policies({}, {}), std::invalid_argument);
  // Huge log-weights do not overflow; all −∞ gives equal weights.
  const SampleAgent big = SampleAgent::of_models(trackers({tiger_with(0.85), tiger_with(0.7)}, rewards), {1e6, 1e6 - std::log(3.0)}, rewards);
  CHECK(big.weights()[0] == Approx(0.75).epsilon(1e-8));
  const double ninf = -std::numeric_limits<double>::infinity();
  const SampleAgent none = SampleAgent::of_models(trackers({tiger_with(0.85), tiger_with(0.7)}, rewards), {ninf, ninf}, rewards);
  CHECK(none.weights() == std::vector<double>{0.5, 0.5});
  CHECK(none.effective_sample_size() == Approx(2.0));
  SampleAgent agent = SampleAgent::of_models(trackers({tiger_with(0.85)}, rewards), {}, rewards);
  CHECK(agent.num_actions() == 3);
  CHECK_THROWS_AS(agent.observe(3, 0, -1.0), std::invalid_argument);
  CHECK_THROWS_AS(agent.observe(-1, 0, -1.0), std::invalid_argument);
  CHECK(rule(Rule::weighted_sample).name() == "weighted_sample");
  CHECK(rule(Rule::greedy_mean).name() == "greedy_mean");
  CHECK(rule(Rule::epsilon_greedy).name() == "epsilon_greedy");
  CHECK(rule(Rule::forward_search).name() == "forward_search");
}

TEST_CASE("soft greedy probability: sums to 1, ties share the greedy mass, epsilon 0 is greedy", "[agent][soft_greedy]") {
  Rng rng = make_rng(65, {0xd4});
  for (int trial = 0; trial < 50; ++trial) {
    const int A = 2 + trial % 5;
    Eigen::VectorXd q(A);
    for (int a = 0; a < A; ++a) q[a] = std::round(4 * uniform01(rng));  // integer values: ties are common
    for (double eps : {0.0, 0.05, 0.5, 1.0}) {
      double total = 0;
      for (int a = 0; a < A; ++a) {
        const double p = soft_greedy_probability(q, a, eps);
        CHECK(p >= 0);
        total += p;
      }
      INFO("trial " << trial << " ε " << eps);
      CHECK(total == Approx(1.0).epsilon(1e-12));
    }
  }
  const Eigen::Vector3d tied(1.0, 3.0, 3.0);
  const double eps = 0.05;
  CHECK(soft_greedy_probability(tied, 1, eps) == Approx((1 - eps) / 2 + eps / 3).epsilon(1e-14));
  CHECK(soft_greedy_probability(tied, 2, eps) == Approx((1 - eps) / 2 + eps / 3).epsilon(1e-14));
  CHECK(soft_greedy_probability(tied, 0, eps) == Approx(eps / 3).epsilon(1e-14));
  CHECK(soft_greedy_probability(tied, 0, 0.0) == 0.0);
  CHECK(soft_greedy_probability(tied, 1, 0.0) == 0.5);
  const Eigen::Vector3d single(1.0, 3.0, 2.0);
  CHECK(soft_greedy_probability(single, 1, 0.0) == 1.0);
  CHECK(soft_greedy_probability(single, 2, 0.0) == 0.0);
  CHECK(soft_greedy_probability(single, 1, 1.0) == Approx(1.0 / 3).epsilon(1e-14));
  // Ties are within 1e-9·max(1, max|Q|): near-equal large values tie, a real gap does not.
  const Eigen::Vector2d near(1000.0, 1000.0 - 1e-7);
  CHECK(soft_greedy_probability(near, 1, 0.0) == 0.5);
  const Eigen::Vector2d apart(1000.0, 999.99);
  CHECK(soft_greedy_probability(apart, 1, 0.0) == 0.0);
}

TEST_CASE("soft greedy probability: an out-of-range action throws", "[agent][soft_greedy]") {
  const Eigen::Vector3d q(1.0, 2.0, 3.0);
  CHECK_THROWS_AS(soft_greedy_probability(q, 3, 0.05), std::invalid_argument);
  CHECK_THROWS_AS(soft_greedy_probability(q, -1, 0.05), std::invalid_argument);
}

TEST_CASE("agent: equally good actions are chosen uniformly at random, by every rule", "[agent]") {
  // A controller whose one node takes the three actions with equal probability: every score ties.
  Eigen::MatrixXd psi = Eigen::MatrixXd::Constant(1, 3, 1.0 / 3);
  const auto uniform = std::make_shared<const Fsc>(
      Fsc::from_action_independent(psi, {Eigen::MatrixXd::Ones(1, 1), Eigen::MatrixXd::Ones(1, 1)}, Eigen::VectorXd::Ones(1)));
  const SampleAgent agent = SampleAgent::of_policies({PolicyTracker(uniform)}, {});
  for (Rule k : {Rule::weighted_sample, Rule::greedy_mean}) {
    INFO(rule(k).name());
    Rng rng = make_rng(61, {static_cast<std::uint64_t>(k)});
    std::vector<int> counts(3, 0);
    for (int i = 0; i < 6000; ++i) ++counts[static_cast<std::size_t>(agent.act(rule(k), rng))];
    CHECK(chi_square(counts, {1.0 / 3, 1.0 / 3, 1.0 / 3}) < 18.4);  // 2 dof, p = 1e-4
  }
}
