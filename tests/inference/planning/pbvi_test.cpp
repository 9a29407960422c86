#include <catch2/catch.hpp>
#include <Eigen/LU>
#include <limits>

#include "inference/planning/expectimax.hpp"
#include "inference/planning/pbvi.hpp"
#include "planning_fixtures.hpp"
#include "runtime/diagnostic.hpp"
#include "runtime/evaluation.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;
using ppi::testing::naive_backup;
using ppi::testing::random_belief;
using ppi::testing::random_pomdp;
using ppi::testing::values_at;

namespace {
template <class F>
std::string usage_error_of(F&& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "<no UsageError>";
}
}  // namespace

TEST_CASE("PBVI options are validated with a readable UsageError", "[pbvi][planning]") {
  const Pomdp tiger = domains::tiger();
  PbviOptions o;
  o.beliefs = 0;
  CHECK_THAT(usage_error_of([&] { solve_pbvi(tiger, o); }), Catch::Contains("at least 1 belief") && Catch::Contains("beliefs = 0"));
  o = {};
  o.backups = 0;
  CHECK_THAT(usage_error_of([&] { solve_pbvi(tiger, o); }), Catch::Contains("at least 1 backup") && Catch::Contains("backups = 0"));
  o = {};
  o.tolerance = -1;
  CHECK_THAT(usage_error_of([&] { solve_pbvi(tiger, o); }), Catch::Contains("tolerance"));
  o.tolerance = std::numeric_limits<double>::quiet_NaN();
  CHECK_THAT(usage_error_of([&] { solve_pbvi(tiger, o); }), Catch::Contains("finite"));
  o.tolerance = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(solve_pbvi(tiger, o), UsageError);
  o = {};
  o.prune = -1;
  CHECK_THAT(usage_error_of([&] { solve_pbvi(tiger, o); }), Catch::Contains("prune"));
  o = {};
  CHECK_THROWS_AS(solve_pbvi(tiger, BeliefSet{}, o), std::invalid_argument);
  CHECK_NOTHROW(validate(PbviOptions{}));
}

TEST_CASE("PBVI with one backup returns Gamma_0 = the reward vectors", "[pbvi][planning]") {
  const Pomdp tiger = domains::tiger();
  PbviOptions o;
  o.backups = 1;
  const PbviResult r = solve_pbvi(tiger, o);
  CHECK(r.backups_done == 1);
  CHECK(r.policy == AlphaVectors::immediate_reward(tiger));
  CHECK(r.value_at_start == Approx(-1.0));  // listen
}

TEST_CASE("PBVI on tiger.95 converges to V*(b0) = 19.37", "[pbvi][planning]") {
  const Pomdp tiger = domains::tiger();
  PbviOptions o;
  o.backups = 2000;
  o.tolerance = 1e-7;
  const PbviResult r = solve_pbvi(tiger, o);
  INFO("backups " << r.backups_done << ", beliefs " << r.beliefs_used << ", vectors " << r.policy.size());
  CHECK(r.value_at_start == Approx(19.3714).margin(0.05));
  CHECK(r.backups_done < 2000);  // the tolerance stopped it
  CHECK(r.beliefs_used < 500);  // tiger cannot supply 500 beliefs 0.05 apart
}

TEST_CASE("PBVI on tiger, 25 backups: regression value and simulated return", "[pbvi][planning]") {
  const Pomdp tiger = domains::tiger();
  const PbviResult r = solve_pbvi(tiger, PbviOptions{});
  CHECK(r.backups_done == 25);
  // Regression value (recorded at the first implementation, seed 0, 5 beliefs): the farthest-successor set keeps
  // only beliefs 0.05 apart, so this is a little below the exact horizon-25 value.
  INFO("V25(b0) = " << r.value_at_start);
  CHECK(r.value_at_start == Approx(13.41455).margin(1e-4));
  // The exact horizon-25 value: PBVI on every belief reachable within 25 steps
  // (reference-values.md §0: "about 13.55 after 25 backups").
  const PbviResult exact = solve_pbvi(tiger, reachable_beliefs(tiger, tiger.start, 25), PbviOptions{});
  CHECK(exact.value_at_start == Approx(13.5526).margin(1e-3));
  CHECK(r.value_at_start <= exact.value_at_start + 1e-9);
  AlphaVectorController c(tiger, r.policy);
  const SimulatedReturn sim = simulate_return(tiger, c, 10000, 100, 7);
  INFO("simulated " << sim.mean << " ± " << sim.ci95);
  CHECK(sim.mean >= 18.5);
}

TEST_CASE("PBVI is reproducible for a fixed seed", "[pbvi][planning]") {
  const Pomdp m = random_pomdp(3, 6, 3, 4, 0.3);
  PbviOptions o;
  o.beliefs = 60;
  o.backups = 10;
  o.seed = 11;
  const PbviResult a = solve_pbvi(m, o), b = solve_pbvi(m, o);
  CHECK(a.policy == b.policy);
  CHECK(a.value_at_start == b.value_at_start);
  CHECK(a.beliefs_used == b.beliefs_used);
}

TEST_CASE("PBVI equals exact expectimax on a belief set holding every reachable belief", "[pbvi][planning]") {
  SECTION("tiger, h = 1..5") {
    const Pomdp tiger = domains::tiger();
    for (int h = 1; h <= 5; ++h) {
      const BeliefSet B = reachable_beliefs(tiger, tiger.start, h);
      PbviOptions o;
      o.backups = h;
      const PbviResult r = solve_pbvi(tiger, B, o);
      INFO("h = " << h << ", |B| = " << B.size());
      CHECK(r.value_at_start == Approx(expectimax_value(tiger, tiger.start, h)).margin(1e-9));
    }
  }
  SECTION("random sparse 4-state model, h = 1..4") {
    const Pomdp m = random_pomdp(21, 4, 2, 3, 0.4);
    for (int h = 1; h <= 4; ++h) {
      const BeliefSet B = reachable_beliefs(m, m.start, h);
      PbviOptions o;
      o.backups = h;
      const PbviResult r = solve_pbvi(m, B, o);
      INFO("h = " << h << ", |B| = " << B.size());
      CHECK(r.value_at_start == Approx(expectimax_value(m, m.start, h)).margin(1e-9));
    }
  }
}

TEST_CASE("PBVI values are lower bounds on the exact h-step value", "[pbvi][planning]") {
  Rng rng = make_rng(5);
  auto check_model = [&](const Pomdp& m, int max_h) {
    for (int h = 1; h <= max_h; ++h) {
      PbviOptions o;
      o.backups = h;
      o.beliefs = 100;
      const PbviResult r = solve_pbvi(m, o);
      for (int i = 0; i < 40; ++i) {
        const Eigen::VectorXd b = random_belief(rng, m.num_states(), i % 2 == 1);
        INFO("h = " << h << ", belief " << b.transpose());
        CHECK(r.policy.value(b) <= expectimax_value(m, b, h) + 1e-9);
      }
    }
  };
  check_model(domains::tiger(), 5);
  check_model(random_pomdp(8, 4, 3, 2, 0.3), 4);
}

TEST_CASE("The matrix backup agrees with the textbook belief-by-belief backup", "[pbvi][planning]") {
  // Dense models exercise the GEMM blocks, sparse ones the CSR path.
  struct Case {
    std::uint64_t seed;
    int S, A, Z;
    double zeros;
  };
  for (const Case& c : {Case{1, 5, 3, 3, 0.0}, Case{2, 12, 4, 5, 0.7}, Case{3, 30, 3, 6, 0.9}, Case{4, 20, 2, 2, 0.5}}) {
    const Pomdp m = random_pomdp(c.seed, c.S, c.A, c.Z, c.zeros);
    Rng rng = make_rng(c.seed);
    BeliefExpansionOptions ex;
    ex.max_beliefs = 80;
    BeliefSet B = expand_beliefs(m, ex, rng);
    for (int i = 0; i < 20; ++i) B.push_back(random_belief(rng, c.S, true));
    PbviBackup op(m, B);
    AlphaVectors fast = AlphaVectors::immediate_reward(m), slow = fast;
    for (int n = 0; n < 6; ++n) {
      Eigen::VectorXd fast_values;
      std::vector<double> slow_values;
      fast = op(fast, &fast_values);
      slow = naive_backup(m, B, slow, &slow_values);
      INFO("model " << c.seed << ", backup " << n + 1 << ": " << fast.size() << " vs " << slow.size() << " vectors");
      REQUIRE(fast.size() == slow.size());
      const std::vector<double> vf = values_at(fast, B), vs = values_at(slow, B);
      for (std::size_t b = 0; b < B.size(); ++b) {
        CHECK(fast_values[static_cast<Eigen::Index>(b)] == Approx(slow_values[b]).margin(1e-9));
        CHECK(vf[b] == Approx(vs[b]).margin(1e-9));
      }
      CHECK((fast.vectors() - slow.vectors()).cwiseAbs().maxCoeff() < 1e-9);
      CHECK(fast.actions() == slow.actions());
    }
  }
}

TEST_CASE("Backed-up values are alpha^b . b and the one-step lookahead max_a Q(b, a)", "[pbvi][planning]") {
  const Pomdp m = random_pomdp(9, 7, 3, 3, 0.3);
  Rng rng = make_rng(2);
  BeliefExpansionOptions ex;
  ex.max_beliefs = 50;
  const BeliefSet B = expand_beliefs(m, ex, rng);
  AlphaVectors gamma = AlphaVectors::immediate_reward(m);
  for (int n = 0; n < 4; ++n) gamma = pbvi_backup(m, B, gamma);
  Eigen::VectorXd backed;
  const AlphaVectors next = pbvi_backup(m, B, gamma, &backed);
  for (std::size_t i = 0; i < B.size(); ++i) {
    const Eigen::VectorXd q = gamma.q_values(m, B[i]);
    CHECK(backed[static_cast<Eigen::Index>(i)] == Approx(q.maxCoeff()).margin(1e-9));
    CHECK(next.value(B[i]) >= backed[static_cast<Eigen::Index>(i)] - 1e-9);
  }
  PbviBackup op(m, B);
  const Eigen::VectorXd v = op.values(next);
  for (std::size_t i = 0; i < B.size(); ++i) CHECK(v[static_cast<Eigen::Index>(i)] == Approx(next.value(B[i])).margin(1e-12));
}

TEST_CASE("The tolerance stops PBVI once values settle", "[pbvi][planning]") {
  const Pomdp tiger = domains::tiger();
  PbviOptions o;
  o.backups = 1000;
  o.tolerance = 1e-3;
  const PbviResult loose = solve_pbvi(tiger, o);
  o.tolerance = 1e-8;
  const PbviResult tight = solve_pbvi(tiger, o);
  CHECK(loose.backups_done < tight.backups_done);
  CHECK(tight.backups_done < 1000);
  CHECK(tight.value_at_start >= loose.value_at_start - 1e-9);
}

TEST_CASE("PBVI on the Cassandra files: tiger.95 and shuttle.95 converge to the exact values", "[pbvi][planning]") {
  PbviOptions o;
  o.backups = 2000;
  o.tolerance = 1e-7;
  SECTION("tiger.95.POMDP: 19.3714 (reference-values.md §0)") {
    const Pomdp p = read_cassandra_file(ppi::testing::problem_path("tiger.95.POMDP"));
    const PbviResult r = solve_pbvi(p, o);
    CHECK(r.value_at_start == Approx(19.3714).margin(0.05));
  }
  SECTION("shuttle.95.POMDP: 32.8897 (reference-values.md §0)") {
    const Pomdp p = read_cassandra_file(ppi::testing::problem_path("shuttle.95.POMDP"));
    const PbviResult r = solve_pbvi(p, o);
    INFO("backups " << r.backups_done << ", beliefs " << r.beliefs_used << ", vectors " << r.policy.size());
    CHECK(r.value_at_start == Approx(32.8897).margin(0.05));
    CHECK(r.backups_done < 2000);
  }
}

TEST_CASE("PBVI with the SSEA belief set reaches the known values", "[pbvi][planning]") {
  PbviOptions o;
  o.expansion = BeliefExpansion::ssea;
  SECTION("tiger: 25 backups give the exact horizon-25 value 13.5526 (SSEA holds every posterior that matters)") {
    const Pomdp tiger = domains::tiger();
    const PbviResult r = solve_pbvi(tiger, o);
    CHECK(r.value_at_start == Approx(13.5526).margin(1e-3));
    AlphaVectorController c(tiger, r.policy);
    CHECK(simulate_return(tiger, c, 10000, 100, 7).mean >= 18.5);
  }
  o.backups = 2000;
  o.tolerance = 1e-7;
  SECTION("tiger.95.POMDP converges to 19.3714") {
    const Pomdp p = read_cassandra_file(ppi::testing::problem_path("tiger.95.POMDP"));
    CHECK(solve_pbvi(p, o).value_at_start == Approx(19.3714).margin(0.05));
  }
  SECTION("shuttle.95.POMDP converges to 32.8897") {
    const Pomdp p = read_cassandra_file(ppi::testing::problem_path("shuttle.95.POMDP"));
    const PbviResult r = solve_pbvi(p, o);
    INFO("backups " << r.backups_done << ", beliefs " << r.beliefs_used << ", vectors " << r.policy.size());
    CHECK(r.value_at_start == Approx(32.8897).margin(0.05));
  }
}

TEST_CASE("PBVI with pruning: values on B within the tolerance per backup, the simulated return does not fall", "[pbvi][planning]") {
  for (const Pomdp& p : {domains::tiger(), read_cassandra_file(ppi::testing::problem_path("shuttle.95.POMDP"))}) {
    PbviOptions o;
    o.seed = 1;
    const PbviResult full = solve_pbvi(p, o);
    o.prune = 1e-6;
    const PbviResult pruned = solve_pbvi(p, o);
    INFO(p.num_states() << " states: " << full.policy.size() << " -> " << pruned.policy.size() << " vectors");
    CHECK(pruned.policy.size() <= full.policy.size());
    // Each of the 24 backups loses at most 1e-6·max|Γ| on B; losses compound at most geometrically.
    const double bound = 24 * 1e-6 * std::max(1.0, full.policy.vectors().cwiseAbs().maxCoeff()) / (1 - p.discount);
    CHECK(pruned.value_at_start >= full.value_at_start - bound);
    CHECK(pruned.value_at_start <= full.value_at_start + 1e-9);
    AlphaVectorController a(p, full.policy), b(p, pruned.policy);
    const SimulatedReturn ra = simulate_return(p, a, 4000, 100, 7), rb = simulate_return(p, b, 4000, 100, 7);
    INFO("simulated " << ra.mean << " ± " << ra.ci95 << " vs " << rb.mean << " ± " << rb.ci95);
    CHECK(rb.mean >= ra.mean - std::max(ra.ci95, rb.ci95));
  }
}

TEST_CASE("PBVI with SSEA on hallway.POMDP: 25 backups simulate within SARSOP's bounds", "[pbvi][planning][slow]") {
  // reference-values.md §0: SARSOP 0.989-1.208; the 25-backup greedy policy simulates ≈ 1.01.
  const Pomdp p = read_cassandra_file(ppi::testing::problem_path("hallway.POMDP"));
  PbviOptions o;
  o.expansion = BeliefExpansion::ssea;
  o.seed = 1;
  const PbviResult r = solve_pbvi(p, o);
  CHECK(r.beliefs_used == 500);
  CHECK(r.value_at_start <= 1.208 + 1e-9);
  AlphaVectorController c(p, r.policy);
  const SimulatedReturn sim = simulate_return(p, c, 2000, 100, 7);
  INFO("V25(b0) = " << r.value_at_start << ", simulated " << sim.mean << " ± " << sim.ci95);
  CHECK(sim.mean >= 0.95);
}

TEST_CASE("PBVI on hallway.POMDP reaches 0.95 (SARSOP bounds 0.989-1.208)", "[pbvi][planning][slow]") {
  const Pomdp p = read_cassandra_file(ppi::testing::problem_path("hallway.POMDP"));
  PbviOptions o;
  o.backups = 100;
  const PbviResult r = solve_pbvi(p, o);
  INFO("V(b0) = " << r.value_at_start << " after " << r.backups_done << " backups, " << r.policy.size() << " vectors");
  CHECK(r.value_at_start >= 0.95);
  CHECK(r.value_at_start <= 1.208 + 1e-9);  // a lower bound can never exceed SARSOP's upper bound
}

TEST_CASE("The matrix backup agrees with the textbook backup on RockSample(4,4) and TagAvoid", "[pbvi][planning][slow]") {
  for (const char* file : {"RockSample_4_4.pomdp", "TagAvoid.pomdp", "hallway.POMDP"}) {
    const Pomdp p = read_cassandra_file(ppi::testing::problem_path(file));
    Rng rng = make_rng(0);
    BeliefExpansionOptions ex;
    ex.max_beliefs = 60;
    const BeliefSet B = expand_beliefs(p, ex, rng);
    PbviBackup op(p, B);
    AlphaVectors fast = AlphaVectors::immediate_reward(p), slow = fast;
    for (int n = 0; n < 3; ++n) {
      fast = op(fast);
      slow = naive_backup(p, B, slow);
      INFO(file << ", backup " << n + 1);
      REQUIRE(fast.size() == slow.size());
      const std::vector<double> vf = values_at(fast, B), vs = values_at(slow, B);
      for (std::size_t b = 0; b < B.size(); ++b) CHECK(vf[b] == Approx(vs[b]).margin(1e-9));
    }
  }
}

TEST_CASE("Float screening keeps every near-tie: selections match the textbook backup exactly", "[pbvi][planning]") {
  // Γ holds random vectors and copies perturbed by 1e-7..1e-13 (inside the float error, around
  // and below the tie tolerance), so the exact double decision is needed among the candidates.
  for (std::uint64_t seed : {31u, 32u, 33u}) {
    const Pomdp m = random_pomdp(seed, 10, 3, 3, 0.0);
    Rng rng = make_rng(seed);
    BeliefExpansionOptions ex;
    ex.max_beliefs = 60;
    const BeliefSet B = expand_beliefs(m, ex, rng);
    Eigen::MatrixXd G(10, 40);
    std::vector<int> acts;
    for (int k = 0; k < 10; ++k) {
      for (int s = 0; s < 10; ++s) G(s, k) = 10 * uniform01(rng);
      acts.push_back(k % 3);
    }
    const double eps[] = {1e-7, 1e-9, 1e-11, 1e-13};
    for (int k = 10; k < 40; ++k) {
      G.col(k) = G.col(k % 10);
      for (int s = 0; s < 10; ++s) G(s, k) += eps[(k / 10 + s) % 4] * (uniform01(rng) - 0.5);
      acts.push_back(k % 3);
    }
    const AlphaVectors gamma(G, acts);
    std::vector<double> slow_values;
    Eigen::VectorXd fast_values;
    const AlphaVectors fast = pbvi_backup(m, B, gamma, &fast_values);
    const AlphaVectors slow = naive_backup(m, B, gamma, &slow_values);
    REQUIRE(fast.size() == slow.size());
    CHECK(fast.actions() == slow.actions());
    CHECK((fast.vectors() - slow.vectors()).cwiseAbs().maxCoeff() < 1e-12);
    for (std::size_t b = 0; b < B.size(); ++b)
      CHECK(fast_values[static_cast<Eigen::Index>(b)] == Approx(slow_values[b]).margin(1e-12));
  }
}

TEST_CASE("Values beyond float range are scored in double", "[pbvi][planning]") {
  Pomdp m = random_pomdp(41, 6, 3, 3, 0.0);
  m.R *= 1e33;
  Rng rng = make_rng(1);
  BeliefExpansionOptions ex;
  ex.max_beliefs = 30;
  const BeliefSet B = expand_beliefs(m, ex, rng);
  AlphaVectors fast = AlphaVectors::immediate_reward(m), slow = fast;
  for (int n = 0; n < 3; ++n) {
    fast = pbvi_backup(m, B, fast);
    slow = naive_backup(m, B, slow);
  }
  REQUIRE(fast.size() == slow.size());
  const std::vector<double> vf = values_at(fast, B), vs = values_at(slow, B);
  for (std::size_t b = 0; b < B.size(); ++b) CHECK(vf[b] == Approx(vs[b]).epsilon(1e-12));
}

TEST_CASE("PBVI from the blind policies' values gives lower bounds on V* that rise with the backups", "[pbvi][planning]") {
  const Pomdp tiger = domains::tiger();
  // The blind vectors: at most, and within 1e-6 of, the exact values (I − γT_a)⁻¹ R_a.
  const AlphaVectors blind = AlphaVectors::blind_policy(tiger);
  for (int a = 0; a < tiger.num_actions(); ++a) {
    const Eigen::MatrixXd T = Eigen::MatrixXd(tiger.T[static_cast<std::size_t>(a)]);
    const Eigen::VectorXd exact =
        (Eigen::MatrixXd::Identity(2, 2) - tiger.discount * T).partialPivLu().solve(Eigen::VectorXd(tiger.R.col(a)));
    CHECK((blind.vector(a) - exact).maxCoeff() <= 1e-12);
    CHECK((blind.vector(a) - exact).cwiseAbs().maxCoeff() <= 1e-6);
  }
  for (const auto& [name, optimum] : {std::pair{"tiger.95.POMDP", 19.3714}, std::pair{"shuttle.95.POMDP", 32.8897}}) {
    const Pomdp p = read_cassandra_file(ppi::testing::problem_path(name));
    PbviOptions o;
    o.init = PbviInit::blind;
    o.prune = 0;
    double previous = -std::numeric_limits<double>::infinity();
    for (int backups : {1, 5, 25, 100, 400}) {
      o.backups = backups;
      const double v = solve_pbvi(p, o).value_at_start;
      INFO(name << ", " << backups << " backups: " << v);
      CHECK(v <= optimum + 1e-4);         // a lower bound on V*(b0) (the reference has 4 decimals)
      CHECK(v >= previous - 1e-9);        // monotone at b0 ∈ B
      previous = v;
    }
    CHECK(previous == Approx(optimum).margin(0.05));
  }
  Pomdp undiscounted = tiger;
  undiscounted.discount = 1.0;
  PbviOptions o;
  o.init = PbviInit::blind;
  CHECK_THROWS_AS(solve_pbvi(undiscounted, o), UsageError);
  CHECK(parse_pbvi_init("blind") == PbviInit::blind);
  CHECK_THROWS_WITH(parse_pbvi_init("zero"), Catch::Contains("choose reward or blind"));
}
