// iPOMDP world-model posterior: data builders, reward symbols, the §2.7 conversion, the
// predictive likelihood, and recovery of known models.
//
// Recovery thresholds were measured over seeds 1..6 (fixed seeds here, so the tests are
// deterministic): tiger (2,500 random-action steps, default priors, 500 + 50×10 sweeps): held-out
// posterior-predictive log-likelihood within 0.2–0.7 % of the true model's, median K 2–4 (truth 2);
// threshold 2 %. 4-state IO-HMM (1,000 steps; Van Gael's hyperpriors α0 ~ Ga(4,2), γ ~ Ga(3,6),
// 2,000 burn-in): within 1.8–4.5 %, median K 4–5 (truth 4); threshold 5 %. Longer chains keep
// moving K towards 4: the remaining extra state is a split that the beam sampler merges slowly.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "inference/ipomdp_posterior.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

namespace {

Dataset simulate_random_actions(const Pomdp& m, int episodes, int length, Rng& rng, Source source = Source::agent) {
  Dataset d;
  for (int e = 0; e < episodes; ++e) {
    Simulator sim(m, rng);
    History h;
    h.source = source;
    for (int t = 0; t < length; ++t) {
      const int a = std::min(static_cast<int>(uniform01(rng) * m.num_actions()), m.num_actions() - 1);
      const StepResult r = sim.step(a);
      h.steps.push_back({a, r.observation, r.reward});
    }
    d.histories.push_back(std::move(h));
  }
  return d;
}

// Four states on a ring, action 0 moves right (0.9), action 1 stays (0.9); state s emits o = s
// with 0.85; reward 1 for staying in state 0.
Pomdp four_state_model() {
  Pomdp p;
  p.state_names = numbered_names("s", 4);
  p.action_names = {"right", "stay"};
  p.observation_names = numbered_names("o", 4);
  Eigen::MatrixXd right = Eigen::MatrixXd::Zero(4, 4), stay = Eigen::MatrixXd::Zero(4, 4);
  Eigen::MatrixXd obs = Eigen::MatrixXd::Constant(4, 4, 0.05);
  for (int s = 0; s < 4; ++s) {
    right(s, (s + 1) % 4) = 0.9;
    right(s, s) = 0.1;
    stay(s, s) = 0.9;
    stay(s, (s + 3) % 4) = 0.1;
    obs(s, s) = 0.85;
  }
  p.T = {sparse_rows(right), sparse_rows(stay)};
  p.O = {sparse_cols(obs), sparse_cols(obs)};
  p.R = Eigen::MatrixXd::Zero(4, 2);
  p.R(0, 1) = 1.0;
  p.start = Eigen::VectorXd::Constant(4, 0.25);
  p.validate();
  return p;
}

// Held-out log-likelihood: of the true model, and of the posterior predictive (per episode the
// log of the mean likelihood over samples).
std::pair<double, double> held_out(const Pomdp& truth, const IpomdpPosterior& post, const RewardSymbolTable& rewards,
                                   const Dataset& test) {
  const auto true_rewards = deterministic_reward_probs(truth, rewards);
  double ll_true = 0, ll_post = 0;
  for (const auto& h : test.histories) {
    ll_true += history_log_likelihood(truth, true_rewards, rewards, h);
    std::vector<double> v;
    for (const auto& s : post.samples) v.push_back(history_log_likelihood(s, rewards, h));
    const double m = *std::max_element(v.begin(), v.end());
    double z = 0;
    for (double x : v) z += std::exp(x - m);
    ll_post += m + std::log(z / static_cast<double>(v.size()));
  }
  return {ll_true, ll_post};
}

int median_states(const IpomdpPosterior& post) {
  std::vector<int> k;
  for (const auto& s : post.samples) k.push_back(s.num_instantiated);
  std::sort(k.begin(), k.end());
  return k[k.size() / 2];
}

}  // namespace

TEST_CASE("reward symbols from the domain, from data, and lookup", "[ipomdp]") {
  const Pomdp tiger = domains::tiger();
  const auto r = RewardSymbolTable::from_pomdp(tiger);
  REQUIRE(r.size() == 3);
  CHECK(r.values() == std::vector<double>{-100.0, -1.0, 10.0});
  CHECK(r.symbol(-1.0) == 1);
  CHECK(r.symbol(10.0 + 1e-12) == 2);
  CHECK(r.find(3.0) == -1);
  CHECK_THROWS_AS(r.symbol(3.0), std::invalid_argument);
  Dataset d;
  d.histories.push_back({Source::agent, {{0, 0, 2.5}, {0, 1, -1.0}, {1, 0, 2.5}}});
  CHECK(RewardSymbolTable::from_data(d).values() == std::vector<double>{-1.0, 2.5});
}

TEST_CASE("world-model and policy data builders", "[ipomdp]") {
  Dataset d;
  d.histories.push_back({Source::agent, {{0, 1, -1.0}, {2, 0, 10.0}}});
  d.histories.push_back({Source::expert, {{1, 1, -100.0}}});
  d.histories.push_back({Source::expert, {}});
  const auto rewards = RewardSymbolTable::from_pomdp(domains::tiger());
  const IohmmData w = world_model_data(d, 3, 2, rewards);
  REQUIRE(w.episodes.size() == 2);  // agent and expert; the empty history is skipped
  CHECK(w.episodes[0].inputs == std::vector<int>{0, 2});
  CHECK(w.episodes[0].outputs[kObservationChannel] == std::vector<int>{1, 0});
  CHECK(w.episodes[0].outputs[kRewardChannel] == std::vector<int>{1, 2});
  CHECK(w.spec.channels[kObservationChannel].attach == Attach::next);
  CHECK(w.spec.channels[kRewardChannel].attach == Attach::current);
  CHECK(w.spec.final_state);
  const IohmmData p = policy_data(d, 3, 2);
  REQUIRE(p.episodes.size() == 1);  // expert histories only
  CHECK(p.episodes[0].inputs == std::vector<int>{1});
  CHECK(p.episodes[0].outputs[kActionChannel] == std::vector<int>{1});
  CHECK_FALSE(p.spec.final_state);
  CHECK_FALSE(p.spec.channels[0].depends_on_input);
  Dataset bad = d;
  bad.histories[0].steps[0].action = 3;
  CHECK_THROWS_AS(world_model_data(bad, 3, 2, rewards), std::invalid_argument);
  bad = d;
  bad.histories[0].steps[0].reward = 5.0;
  CHECK_THROWS_AS(world_model_data(bad, 3, 2, rewards), std::invalid_argument);
}

TEST_CASE("conversion of a sample to a finite POMDP follows §2.7", "[ipomdp]") {
  IpomdpProblem prob;
  prob.num_actions = 2;
  prob.num_observations = 3;
  prob.rewards = RewardSymbolTable::from_values({-1.0, 5.0});
  prob.discount = 0.9;
  HdpSample s;
  auto& p = s.params;
  p.K = 2;
  p.beta = Eigen::Vector3d(0.5, 0.3, 0.2);
  p.start = Eigen::Vector3d(0.7, 0.2, 0.1);
  RowMatrix T0(2, 3), T1(2, 3);
  T0 << 0.6, 0.3, 0.1, 0.2, 0.7, 0.1;
  T1 << 0.1, 0.8, 0.1, 0.5, 0.5, 0.0;
  p.transitions = {T0, T1};
  RowMatrix O(2, 3), R0(2, 2), R1(2, 2);
  O << 0.8, 0.1, 0.1, 0.1, 0.1, 0.8;
  R0 << 0.9, 0.1, 0.5, 0.5;
  R1 << 0.0, 1.0, 1.0, 0.0;
  p.emissions = {{O, O}, {R0, R1}};
  s.log_joint = -12.5;
  const IpomdpSample m = to_ipomdp_sample(s, prob, ipomdp_default_options());
  REQUIRE(m.pomdp.num_states() == 3);
  CHECK_NOTHROW(m.pomdp.validate());
  CHECK(m.num_instantiated == 2);
  CHECK(m.log_joint == -12.5);
  CHECK(m.pomdp.discount == 0.9);
  CHECK(m.pomdp.state_names.back() == "new");
  const Eigen::MatrixXd T0d(m.pomdp.T[0]);
  CHECK(T0d.topRows(2).isApprox(Eigen::MatrixXd(T0)));
  CHECK(T0d.row(2).isApprox(p.beta.transpose()));  // the aggregate state moves like a fresh row's mean
  const Eigen::MatrixXd Od(m.pomdp.O[1]);
  CHECK(Od.topRows(2).isApprox(Eigen::MatrixXd(O)));
  CHECK(Od.row(2).isApprox(Eigen::RowVector3d::Constant(1.0 / 3)));
  CHECK(m.pomdp.R(0, 0) == Approx(0.9 * -1 + 0.1 * 5));
  CHECK(m.pomdp.R(0, 1) == Approx(5.0));
  CHECK(m.pomdp.R(2, 0) == Approx(2.0));  // prior mean of the symmetric reward Dirichlet
  CHECK(m.pomdp.start.isApprox(p.start));
  REQUIRE(m.reward_probs.size() == 2);
  CHECK(m.reward_probs[1].row(1).isApprox(Eigen::RowVector2d(1.0, 0.0)));
  CHECK(m.reward_probs[1].row(2).isApprox(Eigen::RowVector2d(0.5, 0.5)));
  CHECK(m.rvals == std::vector<double>{-1.0, 5.0});
}

TEST_CASE("the predictive likelihood matches brute-force path enumeration", "[ipomdp]") {
  const Pomdp tiger = domains::tiger();
  const auto rewards = RewardSymbolTable::from_pomdp(tiger);
  const auto rp = deterministic_reward_probs(tiger, rewards);
  const History h{Source::agent, {{0, 0, -1.0}, {0, 0, -1.0}, {1, 1, 10.0}, {0, 1, -1.0}}};
  // Σ over s_1..s_5 of b0(s1) Π_t R(r_t|s_t,a_t) T(s_t,s_{t+1}) O(o_t|s_{t+1}).
  double total = 0;
  for (int code = 0; code < 32; ++code) {
    int s[5];
    for (int i = 0; i < 5; ++i) s[i] = (code >> i) & 1;
    double p = tiger.start[s[0]];
    for (int t = 0; t < 4; ++t) {
      const auto& st = h.steps[static_cast<std::size_t>(t)];
      p *= rp[static_cast<std::size_t>(st.action)](s[t], rewards.symbol(st.reward)) *
           tiger.T[static_cast<std::size_t>(st.action)].coeff(s[t], s[t + 1]) *
           tiger.O[static_cast<std::size_t>(st.action)].coeff(s[t + 1], st.observation);
    }
    total += p;
  }
  CHECK(history_log_likelihood(tiger, rp, rewards, h) == Approx(std::log(total)).epsilon(1e-12));
  History impossible{Source::agent, {{1, 0, -1.0}}};  // open-left never pays -1
  CHECK(history_log_likelihood(tiger, rp, rewards, impossible) == -std::numeric_limits<double>::infinity());
}

TEST_CASE("the posterior on an empty data set is a valid one-state model", "[ipomdp]") {
  const Pomdp tiger = domains::tiger();
  IpomdpOptions o;
  o.schedule = {5, 3, 2};
  Rng rng = make_rng(1);
  const IpomdpPosterior post = sample_ipomdp_posterior(Dataset{}, IpomdpProblem::from_domain(tiger), o, rng);
  REQUIRE(post.samples.size() == 3);
  for (const auto& s : post.samples) {
    CHECK(s.num_instantiated == 0);
    CHECK(s.pomdp.num_states() == 1);
    CHECK_NOTHROW(s.pomdp.validate());
  }
}

TEST_CASE("expert and agent histories both enter the world model", "[ipomdp]") {
  const Pomdp tiger = domains::tiger();
  Rng rng = make_rng(2);
  Dataset d = simulate_random_actions(tiger, 3, 10, rng, Source::agent);
  Dataset e = simulate_random_actions(tiger, 2, 10, rng, Source::expert);
  for (auto& h : e.histories) d.histories.push_back(h);
  const auto prob = IpomdpProblem::from_domain(tiger);
  const IohmmData w = world_model_data(d, prob.num_actions, prob.num_observations, prob.rewards);
  CHECK(w.episodes.size() == 5);
  IpomdpOptions o;
  o.schedule = {20, 5, 2};
  const IpomdpPosterior post = sample_ipomdp_posterior(d, prob, o, rng);
  CHECK(post.samples.size() == 5);
  CHECK(post.stats.size() == 30);
  for (const auto& s : post.samples) {
    CHECK_NOTHROW(s.pomdp.validate());
    CHECK(std::isfinite(s.log_joint));
    CHECK(s.rvals == prob.rewards.values());
  }
}

TEST_CASE("initial_states is K0 of either kernel's start, 0 its own default, checked against the kernel's bound", "[ipomdp]") {
  IpomdpOptions o;
  const int beam_default = o.sampler.initial_states;
  CHECK(o.beam_options().initial_states == beam_default);
  o.initial_states = 7;
  CHECK(o.beam_options().initial_states == 7);
  CHECK(o.sampler.initial_states == beam_default);  // the prior's own settings are left alone
  o.kernel = WorldKernel::beam;
  CHECK_NOTHROW(o.validate());
  o.initial_states = o.sampler.max_states + 1;
  CHECK_THROWS_AS(o.validate(), std::invalid_argument);
  o.kernel = WorldKernel::weak_limit;
  o.initial_states = o.truncation + 1;
  CHECK_THROWS_AS(o.validate(), std::invalid_argument);
  o.initial_states = o.truncation;
  CHECK_NOTHROW(o.validate());
}

TEST_CASE("recovery: tiger from random actions", "[ipomdp][slow]") {
  const Pomdp tiger = domains::tiger();
  Rng rng = make_rng(5);
  const Dataset train = simulate_random_actions(tiger, 50, 50, rng);  // 2,500 steps
  const Dataset test = simulate_random_actions(tiger, 20, 50, rng);
  const auto prob = IpomdpProblem::from_domain(tiger);
  const IpomdpPosterior post = sample_ipomdp_posterior(train, prob, IpomdpOptions{}, rng);
  REQUIRE(post.samples.size() == 50);
  const auto [ll_true, ll_post] = held_out(tiger, post, prob.rewards, test);
  CAPTURE(ll_true, ll_post, median_states(post));
  CHECK(ll_post / ll_true < 1.02);
  CHECK(median_states(post) >= 2);
  CHECK(median_states(post) <= 4);
  CHECK(post.max_state_hits == 0);
}

TEST_CASE("recovery: a 4-state IO-HMM with distinct emissions", "[ipomdp][slow]") {
  const Pomdp truth = four_state_model();
  Rng rng = make_rng(6);
  const Dataset train = simulate_random_actions(truth, 20, 50, rng);  // 1,000 steps
  const Dataset test = simulate_random_actions(truth, 20, 50, rng);
  const auto prob = IpomdpProblem::from_domain(truth);
  IpomdpOptions o;
  o.sampler.alpha0 = Concentration::gamma_prior(4.0, 2.0);
  o.sampler.gamma = Concentration::gamma_prior(3.0, 6.0);
  o.schedule.burn_in = 2000;
  const IpomdpPosterior post = sample_ipomdp_posterior(train, prob, o, rng);
  const auto [ll_true, ll_post] = held_out(truth, post, prob.rewards, test);
  int at_truth = 0;
  for (const auto& s : post.samples) at_truth += s.num_instantiated == 4;
  CAPTURE(ll_true, ll_post, median_states(post), at_truth);
  CHECK(ll_post / ll_true < 1.05);
  CHECK(median_states(post) >= 4);
  CHECK(median_states(post) <= 5);
}
