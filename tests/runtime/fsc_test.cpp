#include "runtime/fsc.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>

#include "runtime/diagnostic.hpp"
#include "runtime/rng.hpp"
#include "tests/runtime/random_fsc.hpp"

using namespace ppi;
using namespace ppi::testing;

namespace {

bool throws_with(const std::function<void()>& fn, const std::string& fragment) {
  try {
    fn();
  } catch (const std::exception& e) {
    const std::string what = e.what();
    if (what.find(fragment) != std::string::npos) return true;
    FAIL("message '" << what << "' does not contain '" << fragment << "'");
  }
  return false;
}

}  // namespace

TEST_CASE("an Fsc starts uniform and validates", "[fsc]") {
  const Fsc f(3, 2, 4);
  CHECK(f.num_nodes() == 3);
  CHECK(f.num_actions() == 2);
  CHECK(f.num_observations() == 4);
  CHECK(f.psi()(2, 1) == Approx(0.5));
  CHECK(f.eta(1, 3)(0, 2) == Approx(1.0 / 3));
  CHECK(f.start().sum() == Approx(1.0));
  CHECK_NOTHROW(f.validate());
  CHECK(f.action_independent());
  CHECK_THROWS_AS(Fsc(0, 2, 2), std::invalid_argument);
  CHECK_THROWS_AS(Fsc(2, 0, 2), std::invalid_argument);
}

TEST_CASE("invalid FSCs are rejected with messages naming the broken invariant", "[fsc]") {
  Fsc f(2, 2, 2);
  f.psi()(1, 0) = 0.7;  // row 1 sums to 1.2
  CHECK(throws_with([&] { f.validate(); }, "FSC π(·|n=1) (action distribution of node 1) sums to 1.2, not 1"));
  f = Fsc(2, 2, 2);
  f.eta(1, 0)(0, 0) = -0.5;
  f.eta(1, 0)(0, 1) = 1.5;
  CHECK(throws_with([&] { f.validate(); }, "FSC β(·|n=0, a=1, o=0) (node transition) has a negative entry -0.5"));
  f = Fsc(2, 2, 2);
  f.eta(0, 1)(1, 1) = std::nan("");
  CHECK(throws_with([&] { f.validate(); }, "non-finite entry"));
  f = Fsc(2, 2, 2);
  f.eta(1, 1)(1, 0) += 0.25;  // the last node's row sums to 1.25
  CHECK(throws_with([&] { f.validate(); }, "FSC β(·|n=1, a=1, o=1) (node transition) sums to 1.25, not 1"));
  f = Fsc(2, 2, 2);
  f.start() = Eigen::Vector2d(0.2, 0.2);
  CHECK(throws_with([&] { f.validate(); }, "FSC start distribution sums to 0.4"));
  f = Fsc(2, 2, 2);
  f.start().resize(3);
  CHECK(throws_with([&] { f.validate(); }, "start distribution has 3 entries, expected 2"));
  CHECK(throws_with([&] { Fsc(2, 2, 2).check_shape(3, 2); },
                    "FSC has 2 actions and 2 observations but the POMDP has 3 and 2"));
  CHECK(throws_with([] { Fsc::deterministic(2, {0, 5}, {{0}, {1}}); }, "node 1 takes action 5"));
  CHECK(throws_with(
      [] {
        Fsc::deterministic(2, {0, 1}, {{0, 1}, {1, 2}});
      },
      "node 1 moves to node 2 after observation 1"));
  CHECK(throws_with(
      [] {
        Fsc::from_action_independent(Eigen::MatrixXd::Constant(2, 2, 0.5), {Eigen::MatrixXd::Identity(3, 3)},
                                     Eigen::Vector2d(1, 0));
      },
      "β for observation 0 is 3x3, expected 2x2"));
}

TEST_CASE("deterministic and action-independent constructors", "[fsc]") {
  const Fsc d = Fsc::deterministic(3, {0, 2}, {{1, 0}, {0, 0}}, 1);
  CHECK(d.psi()(0, 0) == 1.0);
  CHECK(d.psi()(1, 2) == 1.0);
  CHECK(d.eta(0, 0)(0, 1) == 1.0);
  CHECK(d.eta(2, 1)(1, 0) == 1.0);
  CHECK(d.start()[1] == 1.0);
  CHECK(d.action_independent());

  Eigen::MatrixXd psi(2, 2);
  psi << 0.3, 0.7, 1, 0;
  Eigen::MatrixXd e0(2, 2), e1(2, 2);
  e0 << 1, 0, 0.5, 0.5;
  e1 << 0, 1, 0, 1;
  const Fsc f = Fsc::from_action_independent(psi, {e0, e1}, Eigen::Vector2d(0.5, 0.5));
  CHECK(f.action_independent());
  CHECK(f.eta(1, 0) == e0);
  CHECK(f.eta(0, 1) == e1);
}

TEST_CASE("action averaging collapses η(n'|n,a,o) to η(n'|n,o)", "[fsc]") {
  const Fsc f = random_fsc_with_zeros(3, 3, 2, 2, 0.0);
  CHECK_FALSE(f.action_independent(1e-12));
  const auto avg = f.action_averaged_eta();
  REQUIRE(avg.size() == 2);
  for (int o = 0; o < 2; ++o)
    for (int n = 0; n < 3; ++n)
      for (int m = 0; m < 3; ++m)
        CHECK(avg[static_cast<std::size_t>(o)](n, m) ==
              Approx(f.psi()(n, 0) * f.eta(n, 0, o, m) + f.psi()(n, 1) * f.eta(n, 1, o, m)));
  const Fsc g = f.action_averaged();
  CHECK_NOTHROW(g.validate());
  CHECK(g.action_independent());
  CHECK(g.psi() == f.psi());
  // An already action-independent controller is unchanged.
  const Fsc h = g.action_averaged();
  for (int o = 0; o < 2; ++o) CHECK((h.eta(0, o) - g.eta(0, o)).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("add_node appends a node nobody points to", "[fsc]") {
  Fsc f = random_fsc_with_zeros(4, 2, 2, 3, 0.0);
  const Fsc before = f;
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(6, 3);
  rows.col(0).setOnes();
  const int idx = f.add_node(Eigen::Vector2d(0, 1), rows);
  CHECK(idx == 2);
  CHECK(f.num_nodes() == 3);
  CHECK_NOTHROW(f.validate());
  CHECK(f.start()[2] == 0.0);
  CHECK(f.eta(1, 2)(0, 2) == 0.0);
  CHECK(f.eta(1, 2)(2, 0) == 1.0);
  CHECK(f.eta(0, 1).topLeftCorner(2, 2) == before.eta(0, 1));
  CHECK_THROWS_AS(f.add_node(Eigen::Vector3d(1, 0, 0), rows), std::invalid_argument);
}

TEST_CASE("FSC JSON round trip in both η forms", "[fsc]") {
  SECTION("action-dependent η is written as beta_by_action") {
    const Fsc f = random_fsc_with_zeros(5, 3, 2, 2, 0.3);
    const nlohmann::json j = f.to_json();
    CHECK(j.contains("beta_by_action"));
    CHECK_FALSE(j.contains("beta"));
    CHECK(j["pi"].size() == 3);
    CHECK(Fsc::from_json(j) == f);
    CHECK(Fsc::read_json(f.to_json_text(), "f.json") == f);  // %.17g round trip is exact
  }
  SECTION("action-independent η is written as the paper's beta(n'|n,o)") {
    const Fsc f = random_fsc_with_zeros(6, 3, 2, 2, 0.0).action_averaged();
    const nlohmann::json j = f.to_json();
    CHECK(j.contains("beta"));
    CHECK(j["beta"][0].size() == 2);  // [n][o][n']
    CHECK(j["beta"][0][1].size() == 3);
    CHECK(Fsc::read_json(f.to_json_text(0), "f.json") == f);
  }
}

TEST_CASE("malformed FSC JSON is reported with a position or the offending key", "[fsc]") {
  const std::string good = Fsc(2, 2, 2).to_json_text();
  try {
    Fsc::read_json("{\n  \"nodes\": 2,\n  \"pi\": [1, 2,]\n}", "bad.json");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.pos().file == "bad.json");
    CHECK(e.pos().line == 3);
    CHECK(std::string(e.what()).find("malformed FSC JSON") != std::string::npos);
  }
  nlohmann::json j = nlohmann::json::parse(good);
  j["pi"][1] = nlohmann::json::array({0.5, 0.6});
  CHECK(throws_with([&] { Fsc::read_json(j.dump(), "x.json"); }, "x.json: error: FSC π(·|n=1)"));
  j = nlohmann::json::parse(good);
  j.erase("start");
  CHECK(throws_with([&] { Fsc::read_json(j.dump(), "x.json"); }, "missing \"start\""));
  j = nlohmann::json::parse(good);
  j["beta"][0][1] = nlohmann::json::array({1.0});
  CHECK(throws_with([&] { Fsc::read_json(j.dump(), "x.json"); }, "beta[0][1] has 1 entries, expected 2"));
  j = nlohmann::json::parse(good);
  j["beta_by_action"] = j["beta"];
  CHECK(throws_with([&] { Fsc::read_json(j.dump(), "x.json"); }, "exactly one of \"beta\""));
  j = nlohmann::json::parse(good);
  j["pi"][0][0] = "half";
  CHECK(throws_with([&] { Fsc::read_json(j.dump(), "x.json"); }, "pi[0][0] must be a number"));
  CHECK_THROWS_AS(Fsc::read_json_file("/nonexistent/fsc.json"), UsageError);
  // Found by fuzz/fsc_fuzzer.cpp: uncaught nlohmann exceptions before.
  try {
    Fsc::read_json("{\"nodes\": 1e999999}", "big.json");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.pos().line == 1);
    CHECK_THAT(std::string(e.what()), Catch::Contains("malformed FSC JSON") && Catch::Contains("number overflow"));
  }
  j = nlohmann::json::parse(good);
  j["nodes"] = nlohmann::json::array({1});
  CHECK_THROWS_AS(Fsc::read_json(j.dump(), "x.json"), UsageError);
}

TEST_CASE("action log-likelihood equals brute-force enumeration over node paths", "[fsc]") {
  const int N = 3, A = 2, Z = 2;
  const Fsc f = random_fsc_with_zeros(11, N, A, Z, 0.2);
  const std::vector<int> actions{0, 1, 1, 0, 1}, observations{1, 0, 1, 1, 0};
  const int L = static_cast<int>(actions.size());
  // Σ over n_1..n_L of p0(n_1) Π_t ψ(a_t|n_t) Π_{t<L} η(n_{t+1}|n_t, a_t, o_t).
  double total = 0;
  std::vector<int> path(static_cast<std::size_t>(L), 0);
  std::function<void(int, double)> rec = [&](int t, double p) {
    if (t == L) {
      total += p;
      return;
    }
    for (int n = 0; n < N; ++n) {
      double q = t == 0 ? f.start()[n]
                        : p * f.eta(path[static_cast<std::size_t>(t - 1)], actions[static_cast<std::size_t>(t - 1)],
                                    observations[static_cast<std::size_t>(t - 1)], n);
      q *= f.psi()(n, actions[static_cast<std::size_t>(t)]);
      path[static_cast<std::size_t>(t)] = n;
      rec(t + 1, q);
    }
  };
  rec(0, 1.0);
  REQUIRE(total > 0);
  CHECK(action_log_likelihood(f, actions, observations) == Approx(std::log(total)).epsilon(1e-12));

  History h;
  for (int t = 0; t < L; ++t)
    h.steps.push_back({actions[static_cast<std::size_t>(t)], observations[static_cast<std::size_t>(t)], 0.0});
  CHECK(action_log_likelihood(f, h) == Approx(std::log(total)).epsilon(1e-12));
  Dataset d;
  d.histories = {h, h};
  CHECK(action_log_likelihood(f, d) == Approx(2 * std::log(total)).epsilon(1e-12));

  // The filter's predictive distribution at each step sums to one.
  FscNodeFilter filter(f);
  for (int t = 0; t < L; ++t) {
    CHECK(filter.action_distribution().sum() == Approx(1.0));
    filter.step(actions[static_cast<std::size_t>(t)], observations[static_cast<std::size_t>(t)]);
    CHECK(filter.belief().sum() == Approx(1.0));
  }
  CHECK_THROWS_AS(action_log_likelihood(f, {0, 1}, {0}), std::invalid_argument);
  CHECK_THROWS_AS(action_log_likelihood(f, {2}, {0}), std::invalid_argument);
}

TEST_CASE("an impossible action has log-likelihood minus infinity", "[fsc]") {
  // Always-listen (action 0): any other action is impossible.
  const Fsc f = Fsc::deterministic(3, {0}, {{0, 0}});
  CHECK(action_log_likelihood(f, {0, 0, 0}, {0, 1, 0}) == 0.0);
  const double ll = action_log_likelihood(f, {0, 1, 0}, {0, 1, 0});
  CHECK(std::isinf(ll));
  CHECK(ll < 0);
}

TEST_CASE("FscController samples nodes and actions from the FSC", "[fsc]") {
  // Node 0 acts 0 and goes to node 1 after observation 1; node 1 acts 1 w.p. 0.25, else 0.
  Fsc f = Fsc::deterministic(2, {0, 0}, {{0, 1}, {1, 1}});
  f.psi().row(1) << 0.75, 0.25;
  FscController c(f);
  Rng rng = make_rng(21);
  c.reset(rng);
  CHECK(c.node() == 0);
  CHECK(c.act(rng) == 0);
  c.observe(0, 0, rng);
  CHECK(c.node() == 0);
  c.observe(0, 1, rng);
  CHECK(c.node() == 1);
  int ones = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) ones += c.act(rng);
  CHECK(ones / double(n) == Approx(0.25).margin(0.015));  // > 4 sd
  Fsc bad = f;
  bad.psi()(0, 0) = 2;
  CHECK_THROWS_AS(FscController(bad), std::invalid_argument);
}
