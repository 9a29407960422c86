// Tests of the EM (Baum–Welch) baseline (paper §4).
#include <catch2/catch.hpp>

#include <array>
#include <cmath>

#include "inference/em.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/simulator.hpp"

using namespace ppi;

namespace {

History episode(const std::vector<std::array<double, 3>>& steps) {
  History h;
  for (const auto& s : steps) h.steps.push_back({static_cast<int>(s[0]), static_cast<int>(s[1]), s[2]});
  return h;
}

// Brute force over all K^{L+1} state paths: likelihood, γ and ξ.
struct Exact {
  double likelihood = 0.0;
  Eigen::MatrixXd gamma;
  std::vector<Eigen::MatrixXd> xi;
};

Exact enumerate(const EmParameters& p, const History& h, const RewardSymbolTable& rs) {
  const int K = p.num_states(), L = h.size();
  Exact ex;
  ex.gamma = Eigen::MatrixXd::Zero(K, L + 1);
  ex.xi.assign(static_cast<std::size_t>(L), Eigen::MatrixXd::Zero(K, K));
  long paths = 1;
  for (int t = 0; t <= L; ++t) paths *= K;
  std::vector<int> s(static_cast<std::size_t>(L + 1));
  for (long code = 0; code < paths; ++code) {
    long c = code;
    for (int t = 0; t <= L; ++t, c /= K) s[static_cast<std::size_t>(t)] = static_cast<int>(c % K);
    double joint = p.start[s[0]];
    for (int t = 0; t < L; ++t) {
      const Step& st = h.steps[static_cast<std::size_t>(t)];
      const auto a = static_cast<std::size_t>(st.action);
      const int j = s[static_cast<std::size_t>(t)], k = s[static_cast<std::size_t>(t + 1)];
      joint *= p.Rw[a](j, rs.symbol(st.reward)) * p.T[a](j, k) * p.Omega[a](k, st.observation);
    }
    ex.likelihood += joint;
    for (int t = 0; t <= L; ++t) ex.gamma(s[static_cast<std::size_t>(t)], t) += joint;
    for (int t = 0; t < L; ++t)
      ex.xi[static_cast<std::size_t>(t)](s[static_cast<std::size_t>(t)], s[static_cast<std::size_t>(t + 1)]) += joint;
  }
  ex.gamma /= ex.likelihood;
  for (auto& m : ex.xi) m /= ex.likelihood;
  return ex;
}

// A 2-action, 2-observation, 2-state model; rewards reveal the state under action 1 only.
Pomdp two_state_model() {
  Pomdp m;
  m.state_names = numbered_names("s", 2);
  m.action_names = numbered_names("a", 2);
  m.observation_names = numbered_names("o", 2);
  Eigen::MatrixXd T0(2, 2), T1(2, 2), O0(2, 2), O1(2, 2);
  T0 << 0.9, 0.1, 0.1, 0.9;
  T1 << 0.2, 0.8, 0.85, 0.15;
  O0 << 0.9, 0.1, 0.15, 0.85;
  O1 << 0.8, 0.2, 0.1, 0.9;
  m.T = {sparse_rows(T0), sparse_rows(T1)};
  m.O = {sparse_cols(O0), sparse_cols(O1)};
  m.R.resize(2, 2);
  m.R << 0.0, -1.0, 0.0, 1.0;
  m.start = Eigen::Vector2d(0.5, 0.5);
  m.validate();
  return m;
}

// A random model with K states (rows Dirichlet(1)) and rewards in {0, 1, 2}.
Pomdp random_model(int K, int A, int Z, std::uint64_t seed) {
  Rng rng = make_rng(seed, {99});
  const EmParameters p = EmParameters::random(K, A, Z, 1, rng);
  Pomdp m;
  m.state_names = numbered_names("s", K);
  m.action_names = numbered_names("a", A);
  m.observation_names = numbered_names("o", Z);
  m.R.resize(K, A);
  for (int a = 0; a < A; ++a) {
    m.T.push_back(sparse_rows(p.T[static_cast<std::size_t>(a)]));
    m.O.push_back(sparse_cols(p.Omega[static_cast<std::size_t>(a)]));
    for (int k = 0; k < K; ++k) m.R(k, a) = static_cast<double>((k + a) % 3);
  }
  m.start = p.start;
  return m;
}

Dataset simulate(const Pomdp& m, int episodes, int length, std::uint64_t seed) {
  Rng rng = make_rng(seed, {7});
  Simulator sim(m, rng);
  Dataset d;
  for (int e = 0; e < episodes; ++e) {
    sim.reset();
    History h;
    for (int t = 0; t < length; ++t) {
      const int a = static_cast<int>(uniform01(rng) * m.num_actions());
      const StepResult r = sim.step(a);
      h.steps.push_back({a, r.observation, r.reward});
    }
    d.histories.push_back(std::move(h));
  }
  return d;
}

bool all_finite(const EmParameters& p) {
  bool ok = p.start.allFinite();
  for (int a = 0; a < p.num_actions(); ++a) {
    const auto i = static_cast<std::size_t>(a);
    ok = ok && p.T[i].allFinite() && p.Omega[i].allFinite() && p.Rw[i].allFinite();
  }
  return ok;
}

void require_stochastic(const EmParameters& p) {
  CHECK(std::abs(p.start.sum() - 1.0) < 1e-12);
  CHECK((p.start.array() > 0).all());
  for (int a = 0; a < p.num_actions(); ++a) {
    const auto i = static_cast<std::size_t>(a);
    for (const Eigen::MatrixXd* m : {&p.T[i], &p.Omega[i], &p.Rw[i]}) {
      if (m->cols() == 0) continue;
      CHECK((m->array() > 0).all());
      CHECK((m->rowwise().sum().array() - 1.0).abs().maxCoeff() < 1e-12);
    }
  }
}

}  // namespace

TEST_CASE("EM builds its reward symbols from the data unless given a reward set", "[em]") {
  Dataset d;
  d.histories.push_back(episode({{0, 0, 2.5}, {1, 1, -1}}));
  d.histories.push_back(episode({{0, 0, 2.5}}));
  EmOptions o;
  o.states = 2;
  CHECK(fit_em(d, 2, 2, o).rewards.values() == std::vector<double>{-1.0, 2.5});
  const auto given = RewardSymbolTable::from_values({-1.0, 2.5, 7.0});
  const EmResult r = fit_em(d, 2, 2, given, o);
  CHECK(r.rewards.values() == given.values());
  CHECK(r.parameters.num_rewards() == 3);
}

TEST_CASE("forward-backward matches brute-force enumeration of all paths", "[em]") {
  const RewardSymbolTable rs = RewardSymbolTable::from_values({0.0, 1.0});
  const int K = 2, A = 2, Z = 2, L = 6;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng = make_rng(seed, {1});
    const EmParameters p = EmParameters::random(K, A, Z, rs.size(), rng);
    History h;
    for (int t = 0; t < L; ++t)
      h.steps.push_back({static_cast<int>(uniform01(rng) * A), static_cast<int>(uniform01(rng) * Z),
                         uniform01(rng) < 0.5 ? 0.0 : 1.0});
    const Exact ex = enumerate(p, h, rs);
    const EpisodePosterior fb = forward_backward(p, h, rs);
    INFO("seed " << seed);
    CHECK(std::abs(std::exp(fb.log_likelihood) - ex.likelihood) <= 1e-12 * ex.likelihood);
    CHECK(std::abs(fb.log_likelihood - std::log(ex.likelihood)) < 1e-12);
    REQUIRE(fb.gamma.rows() == K);
    REQUIRE(fb.gamma.cols() == L + 1);
    CHECK((fb.gamma - ex.gamma).cwiseAbs().maxCoeff() < 1e-12);
    REQUIRE(fb.xi.size() == static_cast<std::size_t>(L));
    for (int t = 0; t < L; ++t) {
      CHECK((fb.xi[static_cast<std::size_t>(t)] - ex.xi[static_cast<std::size_t>(t)]).cwiseAbs().maxCoeff() < 1e-12);
      // ξ_t marginalises to γ_t and γ_{t+1}.
      CHECK((fb.xi[static_cast<std::size_t>(t)].rowwise().sum() - fb.gamma.col(t)).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((fb.xi[static_cast<std::size_t>(t)].colwise().sum().transpose() - fb.gamma.col(t + 1)).cwiseAbs().maxCoeff() <
            1e-12);
    }
    CHECK(log_likelihood(p, Dataset{{h}}, rs) == Approx(fb.log_likelihood).epsilon(1e-14));
  }
}

TEST_CASE("forward-backward on long episodes stays finite (scaling)", "[em]") {
  const Pomdp m = random_model(4, 3, 5, 11);
  const Dataset d = simulate(m, 1, 20000, 3);
  const RewardSymbolTable rs = RewardSymbolTable::from_data(d);
  Rng rng = make_rng(4);
  const EmParameters p = EmParameters::random(4, 3, 5, rs.size(), rng);
  const EpisodePosterior fb = forward_backward(p, d.histories[0], rs);
  CHECK(std::isfinite(fb.log_likelihood));
  CHECK(fb.log_likelihood < -1000.0);  // far below what an unscaled product could represent
  CHECK(fb.gamma.allFinite());
  CHECK((fb.gamma.colwise().sum().array() - 1.0).abs().maxCoeff() < 1e-9);
}

namespace {
// The largest relative decrease (tr[i-1] - tr[i]) / |tr[i-1]| along a trace; 0 when monotone.
double worst_decrease(const std::vector<double>& tr) {
  double worst = 0.0;
  for (std::size_t i = 1; i < tr.size(); ++i) worst = std::max(worst, (tr[i - 1] - tr[i]) / std::abs(tr[i - 1]));
  return worst;
}
}  // namespace

TEST_CASE("the log-likelihood never decreases across EM iterations", "[em]") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Pomdp m = random_model(3, 2, 3, seed);
    const Dataset d = simulate(m, 20, 40, seed);
    for (int K : {2, 3, 5, 8}) {
      EmOptions o;  // default stopping rule: relative change 1e-6 or 200 iterations
      o.states = K;
      o.seed = seed;
      const EmResult r = fit_em(d, 2, 3, o);
      INFO("seed " << seed << ", K " << K << ", " << r.iterations << " iterations");
      const auto& tr = r.log_likelihood_trace;
      REQUIRE(tr.size() == static_cast<std::size_t>(r.iterations) + 1);
      REQUIRE(r.log_posterior_trace.size() == tr.size());
      CHECK(worst_decrease(tr) <= 1e-9);
      CHECK(worst_decrease(r.log_posterior_trace) <= 1e-12);
      CHECK(tr.back() > tr.front());
      CHECK(r.best_log_likelihood == tr.back());
      CHECK(log_likelihood(r.parameters, d, r.rewards) == Approx(r.best_log_likelihood).epsilon(1e-12));
      CHECK(r.log_posterior_trace.back() ==
            Approx(tr.back() + em_log_prior(r.parameters, o.pseudo_count)).epsilon(1e-14));
      require_stochastic(r.parameters);
    }
  }
}

TEST_CASE("the MAP objective never decreases, even far past convergence", "[em]") {
  // With the tolerance at 0, EM runs on into the regime where the pseudo-counts move rows off a
  // boundary: the log-likelihood may then fall by ~1e-8 relative per iteration, but the objective
  // the MAP M-step maximises (log-likelihood + log prior) may not.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Pomdp m = random_model(4, 3, 3, seed);
    const Dataset d = simulate(m, 10, 60, seed);
    for (int K : {2, 4, 8}) {
      EmOptions o;
      o.states = K;
      o.max_iterations = 300;
      o.tolerance = 0.0;
      o.seed = seed;
      const EmResult r = fit_em(d, 3, 3, o);
      INFO("seed " << seed << ", K " << K);
      CHECK(worst_decrease(r.log_posterior_trace) <= 1e-12);
      CHECK(worst_decrease(r.log_likelihood_trace) <= 1e-7);
    }
  }
}

TEST_CASE("EM recovers a known 2-state model up to relabelling", "[em]") {
  const Pomdp truth = two_state_model();
  const std::uint64_t data_seed = GENERATE(2024, 2025, 2026);
  const Dataset d = simulate(truth, 100, 50, data_seed);  // 5000 steps
  REQUIRE(d.num_steps() == 5000);
  EmOptions o;
  o.states = 2;
  o.restarts = 3;
  o.seed = 17 + data_seed;
  const EmResult r = fit_em(d, 2, 2, o);
  INFO("data seed " << data_seed << ", EM seed " << o.seed);
  CHECK(r.converged);
  REQUIRE(r.rewards.values() == std::vector<double>{-1.0, 0.0, 1.0});
  const Pomdp est = to_pomdp(r, 0.95);
  // Error under a relabelling perm: the largest absolute difference over T, O and R̄.
  auto error = [&](const std::array<int, 2>& perm) {
    double e = 0.0;
    for (int a = 0; a < 2; ++a)
      for (int s = 0; s < 2; ++s) {
        const int es = perm[static_cast<std::size_t>(s)];
        for (int s2 = 0; s2 < 2; ++s2)
          e = std::max(e, std::abs(truth.T[static_cast<std::size_t>(a)].coeff(s, s2) -
                                   est.T[static_cast<std::size_t>(a)].coeff(es, perm[static_cast<std::size_t>(s2)])));
        for (int z = 0; z < 2; ++z)
          e = std::max(e, std::abs(truth.O[static_cast<std::size_t>(a)].coeff(s, z) -
                                   est.O[static_cast<std::size_t>(a)].coeff(es, z)));
        e = std::max(e, std::abs(truth.R(s, a) - est.R(es, a)));
      }
    return e;
  };
  const double err = std::min(error({0, 1}), error({1, 0}));
  INFO("error after matching labels: " << err);
  CHECK(err < 0.05);
}

TEST_CASE("to_pomdp gives a valid planning model with the expected reward", "[em]") {
  const Pomdp m = random_model(3, 2, 4, 5);
  const Dataset d = simulate(m, 10, 30, 5);
  EmOptions o;
  o.states = 4;
  o.max_iterations = 30;
  o.seed = 3;
  const EmResult r = fit_em(d, 2, 4, o);
  const Pomdp p = to_pomdp(r, 0.9);
  CHECK_NOTHROW(p.validate(1e-12));
  CHECK(p.num_states() == 4);
  CHECK(p.num_actions() == 2);
  CHECK(p.num_observations() == 4);
  CHECK(p.discount == 0.9);
  CHECK((p.start - r.parameters.start).cwiseAbs().maxCoeff() == 0.0);
  for (int a = 0; a < 2; ++a)
    for (int s = 0; s < 4; ++s) {
      double expected = 0.0;
      for (int k = 0; k < r.rewards.size(); ++k)
        expected += r.parameters.Rw[static_cast<std::size_t>(a)](s, k) * r.rewards.value(k);
      CHECK(p.R(s, a) == Approx(expected).epsilon(1e-14));
      for (int s2 = 0; s2 < 4; ++s2)
        CHECK(p.T[static_cast<std::size_t>(a)].coeff(s, s2) == r.parameters.T[static_cast<std::size_t>(a)](s, s2));
    }
  CHECK_THROWS_AS(to_pomdp(r, 1.5), UsageError);
  CHECK_THROWS_AS(to_pomdp(r, -0.1), UsageError);
}

TEST_CASE("EM on degenerate data gives finite, stochastic output", "[em]") {
  EmOptions o;
  o.states = 3;
  o.seed = 1;

  SECTION("an empty data set") {
    const EmResult r = fit_em(Dataset{}, 2, 3, o);
    CHECK(r.best_log_likelihood == 0.0);
    CHECK(r.converged);
    CHECK(r.rewards.size() == 0);
    CHECK(all_finite(r.parameters));
    require_stochastic(r.parameters);
    // No evidence: the M-step gives uniform rows.
    CHECK((r.parameters.T[0].array() - 1.0 / 3).abs().maxCoeff() < 1e-12);
    const Pomdp p = to_pomdp(r, 0.95);
    CHECK_NOTHROW(p.validate());
    CHECK(p.R.cwiseAbs().maxCoeff() == 0.0);
  }
  SECTION("episodes without steps") {
    Dataset d;
    d.histories.resize(3);
    const EmResult r = fit_em(d, 1, 1, o);
    CHECK(r.best_log_likelihood == 0.0);
    CHECK(all_finite(r.parameters));
    CHECK_NOTHROW(to_pomdp(r, 0.95).validate());
  }
  SECTION("one-step episodes, an action never taken, an observation never seen") {
    Dataset d;
    for (int i = 0; i < 20; ++i) d.histories.push_back(episode({{0.0, double(i % 2), i % 3 == 0 ? 1.0 : 0.0}}));
    const EmResult r = fit_em(d, 3, 4, o);  // actions 1, 2 and observations 2, 3 never appear
    CHECK(std::isfinite(r.best_log_likelihood));
    CHECK(all_finite(r.parameters));
    require_stochastic(r.parameters);
    for (int a : {1, 2}) {
      CHECK((r.parameters.T[static_cast<std::size_t>(a)].array() - 1.0 / 3).abs().maxCoeff() < 1e-12);
      CHECK((r.parameters.Omega[static_cast<std::size_t>(a)].array() - 0.25).abs().maxCoeff() < 1e-12);
    }
    CHECK(r.parameters.Omega[0].col(3).maxCoeff() < 1e-3);
    CHECK_NOTHROW(to_pomdp(r, 0.95).validate());
  }
  SECTION("more states than steps") {
    Dataset d;
    d.histories.push_back(episode({{0, 0, 1.0}, {0, 1, 0.0}}));
    o.states = 25;
    o.restarts = 2;
    const EmResult r = fit_em(d, 1, 2, o);
    CHECK(all_finite(r.parameters));
    require_stochastic(r.parameters);
  }
  SECTION("a single state") {
    const Dataset d = simulate(two_state_model(), 5, 20, 1);
    o.states = 1;
    const EmResult r = fit_em(d, 2, 2, o);
    CHECK(r.converged);
    CHECK(r.parameters.T[0](0, 0) == Approx(1.0));
    require_stochastic(r.parameters);
  }
}

TEST_CASE("EM rejects bad options and out-of-range data with UsageError", "[em]") {
  Dataset d;
  d.histories.push_back(episode({{0, 1, 0.0}, {1, 0, 1.0}}));
  EmOptions ok;
  ok.states = 2;
  CHECK_NOTHROW(fit_em(d, 2, 2, ok));
  auto with = [&](auto change) {
    EmOptions o = ok;
    change(o);
    return o;
  };
  CHECK_THROWS_AS(fit_em(d, 2, 2, with([](EmOptions& o) { o.states = 0; })), UsageError);
  CHECK_THROWS_AS(fit_em(d, 2, 2, with([](EmOptions& o) { o.max_iterations = -1; })), UsageError);
  CHECK_THROWS_AS(fit_em(d, 2, 2, with([](EmOptions& o) { o.tolerance = -1e-3; })), UsageError);
  CHECK_THROWS_AS(fit_em(d, 2, 2, with([](EmOptions& o) { o.tolerance = std::nan(""); })), UsageError);
  CHECK_THROWS_AS(fit_em(d, 2, 2, with([](EmOptions& o) { o.restarts = 0; })), UsageError);
  CHECK_THROWS_AS(fit_em(d, 2, 2, with([](EmOptions& o) { o.pseudo_count = 0.0; })), UsageError);
  CHECK_THROWS_AS(fit_em(d, 2, 2, with([](EmOptions& o) { o.pseudo_count = INFINITY; })), UsageError);
  CHECK_THROWS_AS(fit_em(d, 0, 2, ok), UsageError);
  CHECK_THROWS_AS(fit_em(d, 2, 0, ok), UsageError);
  CHECK_THROWS_AS(fit_em(d, 1, 2, ok), UsageError);  // action 1 out of range
  CHECK_THROWS_AS(fit_em(d, 2, 1, ok), UsageError);  // observation 1 out of range
  CHECK_THROWS_AS(fit_em(d, 2, 2, RewardSymbolTable::from_values({0.0}), ok), UsageError);  // reward 1 not in the set
  CHECK_NOTHROW(fit_em(d, 2, 2, RewardSymbolTable::from_values({0.0, 1.0, 5.0}), ok));
  try {
    fit_em(d, 2, 2, with([](EmOptions& o) { o.restarts = 0; }));
  } catch (const UsageError& e) {
    CHECK(std::string(e.what()).find("restart") != std::string::npos);
  }
}

TEST_CASE("a domain reward set may hold values the data never shows", "[em]") {
  const Dataset d = simulate(two_state_model(), 10, 20, 8);
  EmOptions o;
  o.states = 2;
  o.seed = 2;
  const EmResult r = fit_em(d, 2, 2, RewardSymbolTable::from_values({-1.0, 0.0, 1.0, 100.0}), o);
  REQUIRE(r.parameters.num_rewards() == 4);
  CHECK(r.parameters.Rw[0].col(3).maxCoeff() < 1e-3);
  CHECK_NOTHROW(to_pomdp(r, 0.95).validate());
}

TEST_CASE("EM is reproducible by seed and keeps the best restart", "[em]") {
  const Pomdp m = random_model(3, 2, 3, 21);
  const Dataset d = simulate(m, 10, 30, 21);
  EmOptions o;
  o.states = 3;
  o.restarts = 4;
  o.max_iterations = 40;
  o.seed = 123;
  const EmResult a = fit_em(d, 2, 3, o);
  const EmResult b = fit_em(d, 2, 3, o);
  CHECK(a.log_likelihood_trace == b.log_likelihood_trace);
  CHECK(a.parameters.T[1] == b.parameters.T[1]);
  CHECK(a.parameters.Omega[0] == b.parameters.Omega[0]);
  CHECK(a.best_restart == b.best_restart);
  o.seed = 124;
  const EmResult c = fit_em(d, 2, 3, o);
  CHECK(c.log_likelihood_trace != a.log_likelihood_trace);

  REQUIRE(a.restart_log_likelihoods.size() == 4);
  for (double ll : a.restart_log_likelihoods) CHECK(ll <= a.best_log_likelihood);
  CHECK(a.restart_log_likelihoods[static_cast<std::size_t>(a.best_restart)] == a.best_log_likelihood);

  // Restart r is the same run whatever the number of restarts.
  EmOptions one = o;
  one.seed = 123;
  one.restarts = 1;
  CHECK(fit_em(d, 2, 3, one).best_log_likelihood == a.restart_log_likelihoods[0]);

  // No M-step: only the random start is evaluated.
  one.max_iterations = 0;
  const EmResult z = fit_em(d, 2, 3, one);
  CHECK(z.iterations == 0);
  CHECK(z.log_likelihood_trace.size() == 1);
  CHECK_FALSE(z.converged);
}
