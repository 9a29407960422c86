// The agent's view of one sampled model (engine/model_tracker.hpp): the exact filter step of §7.2
// (by observation and reward) against the forward-pass likelihood, recoveries from impossible
// observations, scores from the plan; PolicyTracker against FscNodeFilter. Also filter_step and
// to_ipomdp_sample (inference/ipomdp_posterior.hpp), which the tracker is built on.
#include "engine/model_tracker.hpp"

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "inference/ipomdp_posterior.hpp"
#include "inference/planning/plan_chain.hpp"
#include "runtime/fsc.hpp"
#include "runtime/rng.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/domains/tiger.hpp"
#include "tests/engine/engine_fixtures.hpp"
#include "tests/runtime/random_fsc.hpp"

using namespace ppi;
using namespace ppi::testing;

namespace {

// Ties are broken at random; these scores have none, so the stream only needs to exist.
Rng tie_rng = make_rng(7, {0x7e});


std::shared_ptr<const SolvedModel> solved(const Pomdp& p, const std::string& planner = "pbvi") {
  PbviOptions pbvi;
  pbvi.beliefs = 100;
  pbvi.backups = 15;
  BpiOptions bpi = default_bpi_options();
  bpi.iterations = 2;
  bpi.max_nodes = 5;
  return solved_by(p, planner, pbvi, bpi, 5);
}

bool is_distribution(const Eigen::VectorXd& b, double tol = 1e-12) {
  return (b.array() >= 0).all() && std::abs(b.sum() - 1) <= tol && b.allFinite();
}

int uniform_action(Rng& rng, int A) { return std::min(static_cast<int>(uniform01(rng) * A), A - 1); }

}  // namespace

TEST_CASE("model tracker: on the true tiger the product of step probabilities is the history likelihood", "[model_tracker]") {
  const Pomdp tiger = domains::tiger();
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(tiger);
  const auto model = as_sample(tiger, rewards);
  ModelTracker track(model, solved(tiger));
  Rng rng = make_rng(41, {0xa1});
  for (int episode = 0; episode < 20; ++episode) {
    Simulator sim(tiger, rng);
    sim.reset();
    track.reset();
    CHECK(track.belief() == tiger.start);
    History h;
    double log_product = 0;
    for (int t = 0; t < 12; ++t) {
      const int a = t % 3 == 2 ? uniform_action(rng, 3) : kListen;
      const StepResult r = sim.step(a);
      h.steps.push_back({a, r.observation, r.reward});
      const double p = track.observe(a, r.observation, rewards.find(r.reward));
      REQUIRE(p > 0);
      REQUIRE(p <= 1);
      log_product += std::log(p);
      CHECK(is_distribution(track.belief()));
    }
    INFO("episode " << episode);
    CHECK(std::exp(log_product) == Approx(std::exp(history_log_likelihood(*model, rewards, h))).epsilon(1e-9));
    CHECK(log_product == Approx(history_log_likelihood(*model, rewards, h)).epsilon(1e-12));
  }
  CHECK(track.recoveries() == 0);
}

TEST_CASE("model tracker: hand-computed tiger filter steps", "[model_tracker]") {
  const Pomdp tiger = domains::tiger();
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(tiger);
  ModelTracker track(as_sample(tiger, rewards), solved(tiger));
  const int listen_cost = rewards.find(-1.0);
  // Listen at (0.5, 0.5) and hear the tiger on the left: P(o, r = −1) = 0.5; b = (0.85, 0.15).
  CHECK(track.observe(kListen, kHearLeft, listen_cost) == Approx(0.5).epsilon(1e-14));
  CHECK(track.belief()[0] == Approx(0.85).epsilon(1e-14));
  // Again: P = 0.85² + 0.15² = 0.745; b(left) = 0.85²/0.745.
  CHECK(track.observe(kListen, kHearLeft, listen_cost) == Approx(0.745).epsilon(1e-14));
  CHECK(track.belief()[0] == Approx(0.7225 / 0.745).epsilon(1e-14));
  // Opening the right door pays +10 only when the tiger is left: P(o = left, r = 10) = b(left)·0.5.
  const double b_left = track.belief()[0];
  CHECK(track.observe(kOpenRight, kHearLeft, rewards.find(10.0)) == Approx(0.5 * b_left).epsilon(1e-14));
  CHECK(track.belief().isApprox(Eigen::Vector2d(0.5, 0.5), 1e-14));  // the tiger is reset
  // A negative reward symbol conditions on the observation only: P(o = left | listen) = 0.5.
  CHECK(track.observe(kListen, kHearLeft, -1) == Approx(0.5).epsilon(1e-14));
  CHECK(track.recoveries() == 0);
}

TEST_CASE("model tracker: an impossible observation returns 0, counts a recovery and leaves a belief", "[model_tracker]") {
  // Tiger with perfect hearing: after hearing left the tiger is surely left, and hearing right is
  // impossible.
  const Pomdp perfect = domains::tiger(1.0);
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(perfect);
  const int listen_cost = rewards.find(-1.0);
  ModelTracker track(as_sample(perfect, rewards), solved(perfect));
  REQUIRE(track.observe(kListen, kHearLeft, listen_cost) == Approx(0.5));
  REQUIRE(track.belief().isApprox(Eigen::Vector2d(1, 0)));
  SECTION("an observation of probability zero: the belief restarts from what it says") {
    CHECK(track.observe(kListen, kHearRight, listen_cost) == 0.0);
    CHECK(track.recoveries() == 1);
    CHECK(is_distribution(track.belief()));
    CHECK(track.belief().isApprox(Eigen::Vector2d(0, 1)));  // b ∝ Ω[listen](·, right)
    // Tracking goes on normally from there.
    CHECK(track.observe(kListen, kHearRight, listen_cost) == Approx(1.0));
    CHECK(track.recoveries() == 1);
  }
  SECTION("a reward of probability zero is the same event") {
    CHECK(track.observe(kListen, kHearLeft, rewards.find(10.0)) == 0.0);  // listening never pays 10
    CHECK(track.recoveries() == 1);
    CHECK(track.belief().isApprox(Eigen::Vector2d(1, 0)));  // b ∝ Ω[listen](·, left) = (1, 0)
  }
}

TEST_CASE("model tracker: an observation the model can never emit keeps the predicted belief", "[model_tracker]") {
  // Tiger with a third observation that no action ever emits.
  Pomdp p = domains::tiger(0.85);
  p.observation_names.push_back("silence");
  for (auto& O : p.O) {
    Eigen::MatrixXd d = Eigen::MatrixXd(O);
    d.conservativeResize(Eigen::NoChange, 3);
    d.col(2).setZero();
    O = sparse_cols(d);
  }
  p.validate();
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(p);
  ModelTracker track(as_sample(p, rewards), solved(p));
  REQUIRE(track.observe(kListen, kHearLeft, rewards.find(-1.0)) == Approx(0.5));
  const Eigen::VectorXd before = track.belief();
  // Listening keeps the tiger where it is: the prediction b·T[listen] is the belief itself.
  CHECK(track.observe(kListen, 2, rewards.find(-1.0)) == 0.0);
  CHECK(track.recoveries() == 1);
  CHECK(track.belief().isApprox(before));
  // Opening resets it: the prediction is uniform.
  CHECK(track.observe(kOpenLeft, 2, rewards.find(10.0)) == 0.0);
  CHECK(track.recoveries() == 2);
  CHECK(track.belief().isApprox(Eigen::Vector2d(0.5, 0.5)));
  CHECK(is_distribution(track.belief()));
}

TEST_CASE("model tracker: scores are the plan's Q at the tracked belief", "[model_tracker]") {
  const Pomdp tiger = domains::tiger();
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(tiger);
  for (const char* planner : {"pbvi", "qmdp"}) {
    INFO(planner);
    const auto plan = solved(tiger, planner);
    ModelTracker track(as_sample(tiger, rewards), plan);
    Eigen::VectorXd b = tiger.start;
    const auto probs = deterministic_reward_probs(tiger, rewards);
    for (int t = 0; t < 4; ++t) {
      const Eigen::VectorXd q = track.scores();
      const Eigen::VectorXd expected = plan->q_values(tiger, b);
      REQUIRE(q.size() == 3);
      CHECK(q.isApprox(expected, 1e-12));
      int best = 0;
      for (int a = 1; a < 3; ++a)
        if (expected[a] > expected[best]) best = a;
      CHECK(track.best_action(tie_rng) == best);
      track.observe(kListen, kHearLeft, rewards.find(-1.0));
      REQUIRE(filter_step(tiger, probs, b, kListen, kHearLeft, rewards.find(-1.0)) > 0);
      CHECK(track.belief().isApprox(b, 1e-14));
    }
    // After three growls on the left (b(left) ≈ 0.99), PBVI opens the right door.
    if (std::string(planner) == "pbvi") CHECK(track.best_action(tie_rng) == kOpenRight);
    track.reset();
    CHECK(track.belief() == tiger.start);
    CHECK(track.best_action(tie_rng) == kListen);
  }
}

TEST_CASE("model tracker: a controller-only plan scores by the node distribution", "[model_tracker]") {
  const Pomdp tiger = domains::tiger();
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(tiger);
  auto plan = std::make_shared<SolvedModel>();
  plan->controller = listen_twice();
  ModelTracker track(as_sample(tiger, rewards), plan);
  FscNodeFilter filter(*plan->controller);
  Rng rng = make_rng(42, {0xa2});
  Simulator sim(tiger, rng);
  sim.reset();
  for (int t = 0; t < 30; ++t) {
    CHECK(track.scores().isApprox(filter.action_distribution(), 1e-14));
    const int a = track.best_action(tie_rng);
    const StepResult r = sim.step(a);
    track.observe(a, r.observation, rewards.find(r.reward));
    REQUIRE(std::isfinite(filter.step(a, r.observation)));
  }
  track.reset();
  CHECK(track.scores().isApprox(Eigen::Vector3d(1, 0, 0)));
}

TEST_CASE("model tracker: a model and a plan are required", "[model_tracker]") {
  const Pomdp tiger = domains::tiger();
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(tiger);
  CHECK_THROWS_AS(ModelTracker(nullptr, solved(tiger)), std::invalid_argument);
  CHECK_THROWS_AS(ModelTracker(as_sample(tiger, rewards), nullptr), std::invalid_argument);
  CHECK_THROWS_AS(ModelTracker(as_sample(tiger, rewards), std::make_shared<const SolvedModel>()), std::invalid_argument);
  CHECK_THROWS_AS(PolicyTracker(nullptr), std::invalid_argument);
}

TEST_CASE("model tracker: copies track independently", "[model_tracker]") {
  const Pomdp tiger = domains::tiger();
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(tiger);
  ModelTracker a(as_sample(tiger, rewards), solved(tiger));
  ModelTracker b = a;
  b.observe(kListen, kHearLeft, rewards.find(-1.0));
  CHECK(a.belief() == tiger.start);
  CHECK(b.belief() != tiger.start);
  CHECK(&a.model() == &b.model());  // the model itself is shared, not copied
}

TEST_CASE("policy tracker: the node distribution follows FscNodeFilter", "[model_tracker]") {
  SECTION("a deterministic controller, its own actions") {
    const auto fsc = std::make_shared<const Fsc>(listen_twice());
    PolicyTracker track(fsc);
    FscNodeFilter filter(*fsc);
    const std::vector<int> heard = {kHearLeft, kHearRight, kHearLeft, kHearLeft, kHearLeft, kHearRight, kHearRight, kHearLeft};
    for (int o : heard) {
      CHECK(track.scores().isApprox(filter.action_distribution(), 1e-14));
      const int a = track.best_action(tie_rng);
      CHECK(track.observe(a, o) == 1.0);
      filter.step(a, o);
    }
    CHECK(track.scores().isApprox(filter.action_distribution(), 1e-14));
  }
  SECTION("a stochastic controller: observe returns Σ_n q(n) ψ(a|n)") {
    Rng rng = make_rng(43, {0xa3});
    const auto fsc = std::make_shared<const Fsc>(random_fsc(rng, 4, 3, 2));
    PolicyTracker track(fsc);
    FscNodeFilter filter(*fsc);
    for (int t = 0; t < 40; ++t) {
      const Eigen::VectorXd dist = track.scores();
      CHECK(dist.isApprox(filter.action_distribution(), 1e-12));
      CHECK(dist.sum() == Approx(1.0).epsilon(1e-12));
      const int a = sample_index(rng, dist, dist.sum());
      const int o = uniform_action(rng, 2);
      const double p = track.observe(a, o);
      CHECK(p == Approx(std::exp(filter.step(a, o))).epsilon(1e-12));
    }
    track.reset();
    filter.reset();
    CHECK(track.scores().isApprox(filter.action_distribution(), 1e-14));
  }
}

TEST_CASE("policy tracker: an action the controller never takes returns 0 and moves on unconditioned", "[model_tracker]") {
  const auto fsc = std::make_shared<const Fsc>(listen_twice());
  PolicyTracker track(fsc);
  // Node 0 listens; opening the left door has probability 0. η(·|0, open-left, o) is node 0's
  // row for any action (deterministic controllers fill every action), here o = right → node 2.
  CHECK(track.observe(kOpenLeft, kHearRight) == 0.0);
  CHECK(track.scores().isApprox(Eigen::Vector3d(1, 0, 0)));  // node 2 listens
  // Hearing right again from node 2 leads to node 4, which opens left.
  CHECK(track.observe(kListen, kHearRight) == 1.0);
  CHECK(track.best_action(tie_rng) == kOpenLeft);
  CHECK(track.scores().allFinite());
}

TEST_CASE("filter step: predictive probability and posterior of (o, r), the belief untouched when impossible", "[model_tracker]") {
  const Pomdp tiger = domains::tiger();
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(tiger);
  const auto probs = deterministic_reward_probs(tiger, rewards);
  Eigen::VectorXd b(2);
  b << 0.3, 0.7;
  // Open-left at (0.3, 0.7): r = −100 only when the tiger is left (0.3); then o is uniform.
  Eigen::VectorXd c = b;
  CHECK(filter_step(tiger, probs, c, kOpenLeft, kHearRight, rewards.find(-100.0)) == Approx(0.15).epsilon(1e-14));
  CHECK(c.isApprox(Eigen::Vector2d(0.5, 0.5)));
  c = b;
  CHECK(filter_step(tiger, probs, c, kOpenLeft, kHearRight, -1) == Approx(0.5).epsilon(1e-14));  // reward ignored
  // Listening never pays −100: p = 0, b unchanged.
  c = b;
  CHECK(filter_step(tiger, probs, c, kListen, kHearRight, rewards.find(-100.0)) == 0.0);
  CHECK(c == b);
}

TEST_CASE("to_ipomdp_sample: an empty remainder gives a K-state model without the aggregate state", "[model_tracker]") {
  IpomdpProblem problem;
  problem.num_actions = 2;
  problem.num_observations = 2;
  problem.rewards = RewardSymbolTable::from_values({0.0, 1.0});
  problem.discount = 0.9;
  HdpSample s;
  HdpParameters& p = s.params;
  p.K = 2;
  p.beta = Eigen::Vector3d(0.6, 0.4, 0.0);
  p.start = Eigen::Vector3d(1.0, 0.0, 0.0);
  RowMatrix T0(2, 3), T1(2, 3);
  T0 << 0.9, 0.1, 0.0, 0.2, 0.8, 0.0;
  T1 << 0.5, 0.5, 0.0, 0.0, 1.0, 0.0;
  p.transitions = {T0, T1};
  RowMatrix O(2, 2), R0(2, 2), R1(2, 2);
  O << 0.8, 0.2, 0.3, 0.7;
  R0 << 1.0, 0.0, 0.0, 1.0;
  R1 << 0.5, 0.5, 1.0, 0.0;
  p.emissions = {{O, O}, {R0, R1}};
  const IpomdpSample m = to_ipomdp_sample(s, problem, ipomdp_default_options());
  REQUIRE(m.pomdp.num_states() == 2);
  CHECK(m.num_instantiated == 2);
  CHECK(std::find(m.pomdp.state_names.begin(), m.pomdp.state_names.end(), "new") == m.pomdp.state_names.end());
  CHECK_NOTHROW(m.pomdp.validate());
  CHECK(Eigen::MatrixXd(m.pomdp.T[0]).isApprox(Eigen::MatrixXd(T0.leftCols(2))));
  CHECK(Eigen::MatrixXd(m.pomdp.T[1]).isApprox(Eigen::MatrixXd(T1.leftCols(2))));
  CHECK(Eigen::MatrixXd(m.pomdp.O[0]).isApprox(Eigen::MatrixXd(O)));
  CHECK(m.pomdp.start.isApprox(Eigen::Vector2d(1, 0)));
  REQUIRE(m.reward_probs.size() == 2);
  CHECK(m.reward_probs[1].isApprox(Eigen::MatrixXd(R1)));
  CHECK(m.pomdp.R(0, 1) == Approx(0.5));
  CHECK(m.pomdp.R(1, 1) == Approx(0.0));
  CHECK(m.pomdp.R(1, 0) == Approx(1.0));

  // The same draw with mass left in the remainder keeps the aggregate state K.
  HdpSample open = s;
  open.params.beta = Eigen::Vector3d(0.5, 0.3, 0.2);
  const IpomdpSample k1 = to_ipomdp_sample(open, problem, ipomdp_default_options());
  CHECK(k1.pomdp.num_states() == 3);
  CHECK(k1.pomdp.state_names.back() == "new");
  // ... and so does a transition into the remainder.
  HdpSample leak = s;
  leak.params.transitions[1] << 0.5, 0.4, 0.1, 0.0, 1.0, 0.0;
  CHECK(to_ipomdp_sample(leak, problem, ipomdp_default_options()).pomdp.num_states() == 3);

  // The K-state model is tracked like any other.
  auto model = std::make_shared<const IpomdpSample>(m);
  ModelTracker track(model, solved(m.pomdp));
  const double pr = track.observe(0, 0, 1);  // from s0: r = 1 w.p. 0 under a0 (R0 row 0 = (1, 0))
  CHECK(pr == 0.0);
  track.reset();
  const double pr2 = track.observe(0, 0, 0);  // r = 0 w.p. 1; s' ~ (0.9, 0.1); o = 0 w.p. 0.9·0.8 + 0.1·0.3
  CHECK(pr2 == Approx(0.75).epsilon(1e-12));
}
