// Stochastic forward search (inference/forward_search.hpp, Doshi-Velez 2009).
//
//  * With branching ≥ |O| every observation is used, and the root scores equal an independently
//    written brute-force expectimax over the weighted model mixture (Q_i at the leaves), depth
//    1..3, on tiger and perturbed tigers solved by PBVI — one model, two models, and a mixture in
//    which one model gives an observation probability zero.
//  * One model at depth 0 gives AlphaVectors::q_values exactly.
//  * Observations are drawn from the mixture p̄, not from the first model's P(o).
//  * Deterministic for a fixed seed; invalid inputs throw std::invalid_argument.
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "inference/forward_search.hpp"
#include "inference/planning/pbvi.hpp"
#include "runtime/belief.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

namespace {

struct Solved {
  Pomdp model;
  AlphaVectors values;
};

Solved solve(Pomdp p) {
  PbviOptions o;
  o.beliefs = 40;
  o.backups = 8;
  o.seed = 3;
  AlphaVectors v = solve_pbvi(p, o).policy;
  return {std::move(p), std::move(v)};
}

/// A tiger with another listening accuracy and listening cost.
Pomdp perturbed_tiger(double accuracy, double listen_cost) {
  Pomdp p = domains::tiger(accuracy);
  p.R(0, 0) = p.R(1, 0) = -listen_cost;
  p.validate();
  return p;
}

const std::vector<Solved>& solved() {
  static const std::vector<Solved> s = {solve(domains::tiger()), solve(perturbed_tiger(0.7, 2.0)),
                                        solve(perturbed_tiger(1.0, 0.5))};
  return s;
}

/// Brute-force expectimax over the mixture, every observation expanded (written independently of
/// the search, with Belief's Bayes update).
Eigen::VectorXd brute_force(const std::vector<const Solved*>& ms, const std::vector<Eigen::VectorXd>& b,
                            const std::vector<double>& w, int depth) {
  const Pomdp& m0 = ms[0]->model;
  const int A = m0.num_actions(), O = m0.num_observations();
  Eigen::VectorXd out = Eigen::VectorXd::Zero(A);
  for (int a = 0; a < A; ++a) {
    double v = 0;
    if (depth == 0) {
      for (std::size_t i = 0; i < ms.size(); ++i) v += w[i] * ms[i]->values.q_values(ms[i]->model, b[i])[a];
      out[a] = v;
      continue;
    }
    for (std::size_t i = 0; i < ms.size(); ++i) v += w[i] * Belief(b[i]).expected_reward(ms[i]->model, a);
    double future = 0;
    for (int o = 0; o < O; ++o) {
      std::vector<double> p(ms.size());
      double pbar = 0;
      for (std::size_t i = 0; i < ms.size(); ++i) {
        p[i] = Belief(b[i]).observation_probability(ms[i]->model, a, o);
        pbar += w[i] * p[i];
      }
      if (pbar <= 0) continue;
      std::vector<double> w2(ms.size());
      std::vector<Eigen::VectorXd> b2(ms.size());
      for (std::size_t i = 0; i < ms.size(); ++i) {
        w2[i] = w[i] * p[i] / pbar;
        b2[i] = p[i] > 0 ? Belief(b[i]).update(ms[i]->model, a, o).probabilities() : b[i];
      }
      future += pbar * brute_force(ms, b2, w2, depth - 1).maxCoeff();
    }
    out[a] = v + m0.discount * future;
  }
  return out;
}

struct Case {
  std::vector<const Solved*> models;
  std::vector<Eigen::VectorXd> beliefs;
  std::vector<double> weights;
};

std::vector<SearchModel> search_models(const Case& c) {
  std::vector<SearchModel> out;
  for (const Solved* s : c.models) out.push_back({&s->model, &s->values});
  return out;
}

Eigen::VectorXd as_vector(const std::vector<double>& w) { return Eigen::Map<const Eigen::VectorXd>(w.data(), static_cast<Eigen::Index>(w.size())); }

std::vector<Case> cases() {
  const auto& s = solved();
  return {
      {{&s[0]}, {Eigen::Vector2d(0.5, 0.5)}, {1.0}},
      {{&s[0]}, {Eigen::Vector2d(0.8, 0.2)}, {1.0}},
      {{&s[0], &s[1]}, {Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.3, 0.7)}, {0.6, 0.4}},
      // Model 2 hears perfectly and is sure of the left: "right" has probability 0 under it.
      {{&s[0], &s[2]}, {Eigen::Vector2d(0.6, 0.4), Eigen::Vector2d(1.0, 0.0)}, {0.3, 0.7}},
      // A zero-weight model is never used.
      {{&s[1], &s[0], &s[2]}, {Eigen::Vector2d(0.9, 0.1), Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.2, 0.8)}, {0.5, 0.0, 0.5}},
  };
}

}  // namespace

TEST_CASE("forward search with full branching equals brute-force expectimax over the mixture", "[forward_search]") {
  int n = 0;
  for (const Case& c : cases()) {
    for (int depth = 1; depth <= 3; ++depth)
      for (int branching : {2, 3}) {  // |O| = 2
        CAPTURE(n, depth, branching);
        Rng rng = make_rng(7, {static_cast<std::uint64_t>(depth)});
        const Eigen::VectorXd got = forward_search_scores(search_models(c), c.beliefs, as_vector(c.weights), {depth, branching}, rng);
        const Eigen::VectorXd want = brute_force(c.models, c.beliefs, c.weights, depth);
        REQUIRE(got.size() == 3);
        for (int a = 0; a < 3; ++a) CHECK(got[a] == Approx(want[a]).margin(1e-9).epsilon(0));
        int best = 0;
        for (int a = 1; a < 3; ++a)
          if (want[a] > want[best]) best = a;
        Rng rng2 = make_rng(7, {static_cast<std::uint64_t>(depth)});
        CHECK(forward_search_action(search_models(c), c.beliefs, as_vector(c.weights), {depth, branching}, rng2) == best);
      }
    ++n;
  }
}

TEST_CASE("forward search with one model at depth 0 is greedy on the lookahead Q", "[forward_search]") {
  const Solved& s = solved()[0];
  for (const Eigen::VectorXd& b : {Eigen::VectorXd(Eigen::Vector2d(0.5, 0.5)), Eigen::VectorXd(Eigen::Vector2d(0.97, 0.03)),
                                   Eigen::VectorXd(Eigen::Vector2d(0.1, 0.9))}) {
    Rng rng = make_rng(1);
    const Eigen::VectorXd q = s.values.q_values(s.model, b);
    const Eigen::VectorXd got = forward_search_scores({{&s.model, &s.values}}, {b}, Eigen::VectorXd::Ones(1), {0, 3}, rng);
    CHECK(got == q);
    int best = 0;
    for (int a = 1; a < q.size(); ++a)
      if (q[a] > q[best]) best = a;
    CHECK(forward_search_action({{&s.model, &s.values}}, {b}, Eigen::VectorXd::Ones(1), {0, 3}, rng) == best);
  }
}

TEST_CASE("forward search draws observations from the mixture, not from the first model", "[forward_search]") {
  // Depth 1, branching 1, one root repetition: score(listen) = r̄ + γ v(o) for the one drawn o,
  // which shows which observation was drawn. p̄(left | listen) = 0.5·0.78 + 0.5·0.38 = 0.58
  // (model 0 alone would say 0.78).
  const auto& s = solved();
  const Case c{{&s[0], &s[1]}, {Eigen::Vector2d(0.9, 0.1), Eigen::Vector2d(0.2, 0.8)}, {0.5, 0.5}};
  double pleft = 0;
  for (std::size_t i = 0; i < 2; ++i) pleft += c.weights[i] * Belief(c.beliefs[i]).observation_probability(c.models[i]->model, 0, 0);
  REQUIRE(pleft == Approx(0.58));
  // Scores for each forced observation, from the brute force restricted to it.
  auto branch_value = [&](int o) {
    std::vector<double> w2(2);
    std::vector<Eigen::VectorXd> b2(2);
    double pbar = 0;
    std::vector<double> p(2);
    for (std::size_t i = 0; i < 2; ++i) pbar += c.weights[i] * (p[i] = Belief(c.beliefs[i]).observation_probability(c.models[i]->model, 0, o));
    double r = 0;
    for (std::size_t i = 0; i < 2; ++i) {
      w2[i] = c.weights[i] * p[i] / pbar;
      b2[i] = Belief(c.beliefs[i]).update(c.models[i]->model, 0, o).probabilities();
      r += c.weights[i] * Belief(c.beliefs[i]).expected_reward(c.models[i]->model, 0);
    }
    return r + 0.95 * brute_force(c.models, b2, w2, 0).maxCoeff();
  };
  const double v_left = branch_value(0), v_right = branch_value(1);
  REQUIRE(std::abs(v_left - v_right) > 1e-6);
  const int n = 4000;
  int left = 0;
  for (int i = 0; i < n; ++i) {
    Rng rng = make_rng(100, {static_cast<std::uint64_t>(i)});
    const double got = forward_search_scores(search_models(c), c.beliefs, as_vector(c.weights), {1, 1}, rng)[0];
    const bool is_left = std::abs(got - v_left) < 1e-9, is_right = std::abs(got - v_right) < 1e-9;
    REQUIRE(is_left != is_right);
    left += is_left;
  }
  const double freq = static_cast<double>(left) / n;
  CAPTURE(freq);
  CHECK(std::abs(freq - 0.58) < 0.035);  // sd ≈ 0.0078
}

TEST_CASE("forward search is deterministic for a fixed seed", "[forward_search]") {
  const auto& s = solved();
  const Case c{{&s[0], &s[1]}, {Eigen::Vector2d(0.5, 0.5), Eigen::Vector2d(0.3, 0.7)}, {0.6, 0.4}};
  auto run = [&](std::uint64_t seed) {
    Rng rng = make_rng(seed);
    return forward_search_scores(search_models(c), c.beliefs, as_vector(c.weights), {3, 1}, rng);
  };
  CHECK(run(4) == run(4));
  bool differs = false;
  for (std::uint64_t seed = 5; seed < 40 && !differs; ++seed) differs = run(seed) != run(4);
  CHECK(differs);  // branching 1 < |O|: the draws matter
}

TEST_CASE("forward search validates its inputs", "[forward_search]") {
  const auto& s = solved();
  const std::vector<SearchModel> one = {{&s[0].model, &s[0].values}};
  const std::vector<Eigen::VectorXd> b = {Eigen::Vector2d(0.5, 0.5)};
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(1);
  Rng rng = make_rng(1);
  CHECK_NOTHROW(forward_search_scores(one, b, w, {2, 2}, rng));
  CHECK_THROWS_AS(forward_search_scores(one, b, w, {-1, 2}, rng), std::invalid_argument);
  CHECK_THROWS_AS(forward_search_scores(one, b, w, {2, 0}, rng), std::invalid_argument);
  CHECK_THROWS_AS(forward_search_scores({}, {}, Eigen::VectorXd(0), {2, 2}, rng), std::invalid_argument);
  CHECK_THROWS_AS(forward_search_scores(one, {}, w, {2, 2}, rng), std::invalid_argument);
  CHECK_THROWS_AS(forward_search_scores(one, b, Eigen::VectorXd::Ones(2) / 2, {2, 2}, rng), std::invalid_argument);
  CHECK_THROWS_AS(forward_search_scores(one, b, Eigen::VectorXd::Constant(1, NAN), {2, 2}, rng), std::invalid_argument);
  CHECK_THROWS_AS(forward_search_scores(one, b, Eigen::VectorXd::Constant(1, 0.5), {2, 2}, rng), std::invalid_argument);
  CHECK_THROWS_AS(forward_search_scores({{&s[0].model, &s[0].values}, {&s[1].model, &s[1].values}}, {b[0], b[0]},
                                        Eigen::Vector2d(1.5, -0.5), {2, 2}, rng),
                  std::invalid_argument);
  CHECK_THROWS_AS(forward_search_scores(one, {Eigen::Vector3d(0.2, 0.3, 0.5)}, w, {2, 2}, rng), std::invalid_argument);
  CHECK_THROWS_AS(forward_search_scores(one, {Eigen::Vector2d(0.7, 0.7)}, w, {2, 2}, rng), std::invalid_argument);
  CHECK_THROWS_AS(forward_search_scores({{&s[0].model, nullptr}}, b, w, {2, 2}, rng), std::invalid_argument);
  const AlphaVectors empty;
  CHECK_THROWS_AS(forward_search_scores({{&s[0].model, &empty}}, b, w, {2, 2}, rng), std::invalid_argument);
  const AlphaVectors wrong(Eigen::MatrixXd::Zero(3, 1), {0});
  CHECK_THROWS_AS(forward_search_scores({{&s[0].model, &wrong}}, b, w, {2, 2}, rng), std::invalid_argument);
  const Solved other = solve(domains::tiger(0.85, 0.9));
  CHECK_THROWS_AS(forward_search_scores({{&s[0].model, &s[0].values}, {&other.model, &other.values}}, {b[0], b[0]},
                                        Eigen::Vector2d(0.5, 0.5), {2, 2}, rng),
                  std::invalid_argument);
}
