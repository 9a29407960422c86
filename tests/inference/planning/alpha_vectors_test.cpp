#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>
#include <sstream>

#include "inference/planning/alpha_vectors.hpp"
#include "inference/planning/expectimax.hpp"
#include "inference/planning/pbvi.hpp"
#include "planning_fixtures.hpp"
#include "runtime/belief.hpp"
#include "runtime/diagnostic.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;
using ppi::testing::random_belief;
using ppi::testing::random_pomdp;

TEST_CASE("Alpha vectors: value, best index and action, ties to the lowest index", "[planning][pbvi]") {
  Eigen::MatrixXd m(2, 3);
  m << 1, 0, 1,  //
      0, 1, 0;
  const AlphaVectors g(m, {2, 0, 1});
  CHECK(g.size() == 3);
  CHECK(g.num_states() == 2);
  CHECK(g.value(Eigen::Vector2d(0.7, 0.3)) == Approx(0.7));
  CHECK(g.best_index(Eigen::Vector2d(0.7, 0.3)) == 0);  // vectors 0 and 2 tie
  CHECK(g.best_action(Eigen::Vector2d(0.7, 0.3)) == 2);
  CHECK(g.best_action(Eigen::Vector2d(0.2, 0.8)) == 0);
  CHECK_THROWS_AS(AlphaVectors(m, {0, 1}), std::invalid_argument);
  CHECK_THROWS_AS(AlphaVectors(m, {0, 1, -1}), std::invalid_argument);
  CHECK_THROWS_AS(g.value(Eigen::Vector3d(1, 0, 0)), std::invalid_argument);
}

TEST_CASE("Q(b,a) is the exact one-step lookahead", "[planning][pbvi]") {
  const Pomdp m = random_pomdp(12, 6, 3, 4, 0.4);
  const PbviResult r = solve_pbvi(m, PbviOptions{100, 8, 0, 1});
  Rng rng = make_rng(3);
  for (int i = 0; i < 30; ++i) {
    const Eigen::VectorXd b = random_belief(rng, m.num_states(), i % 2 == 0);
    const Belief bel(b);
    for (int a = 0; a < m.num_actions(); ++a) {
      double expected = bel.expected_reward(m, a);
      for (int o = 0; o < m.num_observations(); ++o) {
        const double p = bel.observation_probability(m, a, o);
        if (p > 0) expected += m.discount * p * r.policy.value(bel.update(m, a, o).probabilities());
      }
      CHECK(r.policy.q_value(m, b, a) == Approx(expected).margin(1e-9));
    }
  }
}

TEST_CASE("Lookahead on Gamma_{h-1} gives the exact h-step Q on tiger", "[planning][pbvi]") {
  const Pomdp tiger = domains::tiger();
  for (int h = 2; h <= 5; ++h) {
    PbviOptions o;
    o.backups = h - 1;
    const PbviResult r = solve_pbvi(tiger, reachable_beliefs(tiger, tiger.start, h), o);
    const Eigen::VectorXd exact = expectimax_q_values(tiger, tiger.start, h);
    const Eigen::VectorXd q = r.policy.q_values(tiger, tiger.start);
    for (int a = 0; a < 3; ++a) CHECK(q[a] == Approx(exact[a]).margin(1e-9));
  }
}

TEST_CASE("Alpha-vector policy JSON round trip is exact", "[planning][pbvi]") {
  const Pomdp m = random_pomdp(5, 5, 3, 3, 0.2);
  const PbviResult r = solve_pbvi(m, PbviOptions{50, 6, 0, 2});
  std::stringstream ss;
  r.policy.write_json(ss, m.action_names);
  const AlphaVectors back = AlphaVectors::read_json(ss, "policy.json");
  CHECK(back == r.policy);
  const nlohmann::json doc = r.policy.to_json(m.action_names);
  CHECK(doc["format"] == "ppi-alpha-vectors");
  CHECK(doc["action_names"].size() == static_cast<std::size_t>(r.policy.size()));
}

TEST_CASE("Reading a bad alpha-vector policy is a UsageError naming the file", "[planning][pbvi]") {
  auto error_of = [](const std::string& text) -> std::string {
    std::istringstream in(text);
    try {
      AlphaVectors::read_json(in, "p.json");
    } catch (const UsageError& e) {
      return e.what();
    }
    return "<no error>";
  };
  CHECK_THAT(error_of("{"), Catch::StartsWith("p.json: malformed JSON"));
  CHECK_THAT(error_of("[]"), Catch::Contains("not a JSON object"));
  CHECK_THAT(error_of(R"({"format":"x"})"), Catch::Contains("\"format\""));
  const std::string head = R"({"format":"ppi-alpha-vectors","version":1,"num_states":2,)";
  CHECK_THAT(error_of(head + R"("actions":[0],"vectors":[]})"), Catch::Contains("1 actions but 0 vectors"));
  CHECK_THAT(error_of(head + R"("actions":[0],"vectors":[[1]]})"), Catch::Contains("vectors[0] must be an array of 2"));
  CHECK_THAT(error_of(head + R"("actions":[-1],"vectors":[[1,2]]})"), Catch::Contains("actions[0]"));
  CHECK_THAT(error_of(head + R"("actions":[0],"vectors":[[1,"x"]]})"), Catch::Contains("vectors[0][1]"));
  CHECK(error_of(head + R"("actions":[0],"vectors":[[1,2]]})") == "<no error>");
}

TEST_CASE("AlphaVectorController tracks the belief and recovers from impossible observations", "[planning][pbvi]") {
  const Pomdp tiger = domains::tiger();
  const PbviResult r = solve_pbvi(tiger, PbviOptions{});
  AlphaVectorController c(tiger, r.policy);
  Rng rng = make_rng(0);
  c.reset(rng);
  CHECK(c.act(rng) == 0);  // listen at ½
  c.observe(0, 0, rng);
  CHECK(c.belief()[0] == Approx(0.85));
  c.observe(0, 0, rng);
  CHECK(c.act(rng) == 2);  // two agreeing listens: open the other door
  CHECK(c.recoveries() == 0);

  // A model in which listening while the tiger is left can only hear "left": hearing "right"
  // from a certain-left belief is impossible, so the controller must recover.
  Pomdp certain = tiger;
  Eigen::Matrix2d hear;
  hear << 1, 0, 0.5, 0.5;
  certain.O[0] = sparse_cols(hear);
  certain.start = Eigen::Vector2d(1, 0);
  AlphaVectorController d(certain, r.policy, AlphaVectorController::Rule::lookahead);
  d.reset(rng);
  d.observe(0, 1, rng);
  CHECK(d.recoveries() == 1);
  CHECK(d.belief()[1] == Approx(1));  // only tiger-right can emit "right": b ∝ O(·, right)
  CHECK(d.belief().sum() == Approx(1));
  CHECK(d.act(rng) >= 0);
}

TEST_CASE("Controller rules: lookahead and alpha argmax both play tiger well", "[planning][pbvi]") {
  const Pomdp tiger = domains::tiger();
  const PbviResult r = solve_pbvi(tiger, PbviOptions{});
  AlphaVectorController greedy(tiger, r.policy), look(tiger, r.policy, AlphaVectorController::Rule::lookahead);
  Rng rng = make_rng(1);
  greedy.reset(rng);
  look.reset(rng);
  CHECK(greedy.act(rng) == look.act(rng));
}

TEST_CASE("Pruning at a belief set drops duplicates and dominated vectors, keeping V(b) on the set", "[planning][pbvi]") {
  Eigen::MatrixXd m(2, 5);
  m << 1, 0, 1, 0.6, 0.9,  //
      0, 1, 0, 0.6, -1;      // α_2 duplicates α_0; α_4 is below α_0 everywhere; α_3 wins only near (½, ½)
  const AlphaVectors g(m, {0, 1, 2, 1, 0});
  const std::vector<Eigen::VectorXd> B = {Eigen::Vector2d(1, 0), Eigen::Vector2d(0, 1), Eigen::Vector2d(0.9, 0.1)};
  const AlphaVectors p = prune_at_beliefs(g, B, 0.0);
  CHECK(p.size() == 2);
  CHECK(p.actions() == std::vector<int>{0, 1});  // kept in their order in Γ
  for (const auto& b : B) CHECK(p.value(b) == g.value(b));
  // A belief where α_3 is strictly best keeps it; a tolerance of 0.1 there lets it go again.
  std::vector<Eigen::VectorXd> B2 = B;
  B2.push_back(Eigen::Vector2d(0.5, 0.5));
  CHECK(prune_at_beliefs(g, B2, 0.0).size() == 3);
  CHECK(prune_at_beliefs(g, B2, 0.1).size() == 2);
  CHECK_THROWS_AS(prune_at_beliefs(g, B, -1.0), std::invalid_argument);
  CHECK_THROWS_AS(prune_at_beliefs(g, std::vector<Eigen::VectorXd>{Eigen::Vector3d(1, 0, 0)}, 0.0), std::invalid_argument);
}

TEST_CASE("Pruning a PBVI solution keeps V(b) at every belief of the set within the tolerance", "[planning][pbvi]") {
  for (std::uint64_t seed : {1, 2, 3}) {
    const Pomdp m = random_pomdp(seed, 6, 3, 4, 0.3);
    Rng rng = make_rng(seed);
    BeliefExpansionOptions ex;
    ex.max_beliefs = 200;
    const BeliefSet B = expand_beliefs(m, ex, rng);
    PbviOptions o;
    o.backups = 15;
    const AlphaVectors g = solve_pbvi(m, B, o).policy;
    for (double tol : {0.0, 1e-9, 1e-4, 1e-2}) {
      const AlphaVectors p = prune_at_beliefs(g, B, tol);
      INFO("seed " << seed << ", tolerance " << tol << ": " << g.size() << " -> " << p.size() << " vectors");
      CHECK(p.size() <= g.size());
      CHECK(p.size() >= 1);
      for (const auto& b : B) {
        CHECK(p.value(b) <= g.value(b) + 1e-12);
        CHECK(p.value(b) >= g.value(b) - tol - 1e-9);
      }
    }
    // Exact pruning: V(b) unchanged on B.
    const AlphaVectors exact = prune_at_beliefs(g, B, 0.0);
    for (const auto& b : B) CHECK(exact.value(b) == Approx(g.value(b)).margin(1e-9));
  }
}
