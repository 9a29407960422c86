#include <catch2/catch.hpp>

#include "inference/planning/belief_set.hpp"
#include "planning_fixtures.hpp"
#include "runtime/diagnostic.hpp"
#include "stdlib/domains/network.hpp"
#include "stdlib/domains/shuttle.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;
using ppi::testing::random_pomdp;

namespace {

/// The expansion of belief_set.hpp written plainly, for comparison: every sampled candidate is
/// formed and measured against the whole set (no dead-triple marks, no early exit, no stop before
/// the stagnant rounds run out). Draws from `rng` in the same order as expand_beliefs, and
/// measures distances the same way (2 − 2·max overlap, summed over the candidate's support).
BeliefSet plain_expansion(const Pomdp& p, const BeliefExpansionOptions& o, Rng& rng) {
  const bool ssea = o.method == BeliefExpansion::ssea;
  auto draw_in_row = [&rng](auto it) {
    std::vector<double> w;
    std::vector<int> idx;
    double total = 0;
    for (; it; ++it) {
      w.push_back(it.value());
      idx.push_back(static_cast<int>(it.col()));
      total += it.value();
    }
    if (w.empty() || !(total > 0)) return -1;
    return idx[static_cast<std::size_t>(sample_index(rng, w, total))];
  };
  auto distance = [](const BeliefSet& B, std::size_t from, std::size_t to, const Eigen::VectorXd& c) {
    double best = -1;
    for (std::size_t m = from; m < to; ++m) {
      double ov = 0;
      for (Eigen::Index s = 0; s < c.size(); ++s)
        if (c[s] > 0) ov += std::min(B[m][s], c[s]);
      best = std::max(best, ov);
    }
    return best < 0 ? std::numeric_limits<double>::infinity() : std::max(0.0, 2.0 - 2.0 * best);
  };
  std::vector<Eigen::SparseMatrix<double, Eigen::RowMajor>> O_rows(p.O.begin(), p.O.end());
  BeliefSet B{p.start};
  int stagnant = 0;
  while (static_cast<int>(B.size()) < o.max_beliefs && stagnant < o.max_stagnant_rounds) {
    const std::size_t round = B.size();
    bool grew = false;
    for (std::size_t i = 0; i < round && static_cast<int>(B.size()) < o.max_beliefs; ++i) {
      double best_d = -1;
      Eigen::VectorXd best;
      for (int a = 0; a < p.num_actions(); ++a) {
        const Eigen::VectorXd b = B[i];
        const int s = sample_index(rng, b, b.sum());
        const int s2 = draw_in_row(TransitionMatrix::InnerIterator(p.T[static_cast<std::size_t>(a)], s));
        if (s2 < 0) continue;
        const int obs = draw_in_row(Eigen::SparseMatrix<double, Eigen::RowMajor>::InnerIterator(O_rows[static_cast<std::size_t>(a)], s2));
        if (obs < 0) continue;
        Eigen::VectorXd next = (b.transpose() * p.T[static_cast<std::size_t>(a)]).transpose().cwiseProduct(
            Eigen::VectorXd(p.O[static_cast<std::size_t>(a)].col(obs)));
        if (!(next.sum() > 0)) continue;
        next /= next.sum();
        const double d = distance(B, 0, ssea ? round : B.size(), next);
        if (d > best_d) best_d = d, best = next;
      }
      const bool joins = ssea ? best_d > kSseaDuplicateDistance : best_d >= o.min_distance && best_d > 0;
      if (!joins || (ssea && distance(B, round, B.size(), best) <= kSseaDuplicateDistance)) continue;
      B.push_back(best);
      grew = true;
    }
    stagnant = grew ? 0 : stagnant + 1;
  }
  return B;
}

void check_valid(const BeliefSet& B, const Pomdp& m) {
  REQUIRE(!B.empty());
  CHECK(B[0] == m.start);
  for (const auto& b : B) {
    REQUIRE(b.size() == m.num_states());
    CHECK(b.sum() == Approx(1).margin(1e-12));
    CHECK(b.minCoeff() >= 0);
  }
}

}  // namespace

TEST_CASE("Belief expansion: b0 first, probability vectors, at least 0.05 apart", "[planning][pbvi]") {
  const Pomdp m = random_pomdp(4, 10, 3, 4, 0.5);
  Rng rng = make_rng(1);
  BeliefExpansionOptions o;
  o.max_beliefs = 120;
  const BeliefSet B = expand_beliefs(m, o, rng);
  REQUIRE(!B.empty());
  CHECK(static_cast<int>(B.size()) <= o.max_beliefs);
  CHECK(B[0] == m.start);
  for (std::size_t i = 0; i < B.size(); ++i) {
    CHECK(B[i].sum() == Approx(1).margin(1e-12));
    CHECK(B[i].minCoeff() >= 0);
    for (std::size_t j = 0; j < i; ++j) CHECK((B[i] - B[j]).lpNorm<1>() >= o.min_distance - 1e-12);
  }
}

TEST_CASE("Belief expansion is reproducible and fills the cap on a rich model", "[planning][pbvi]") {
  const Pomdp m = random_pomdp(6, 12, 3, 5, 0.2);
  BeliefExpansionOptions o;
  o.max_beliefs = 200;
  Rng r1 = make_rng(3), r2 = make_rng(3), r3 = make_rng(4);
  const BeliefSet a = expand_beliefs(m, o, r1), b = expand_beliefs(m, o, r2), c = expand_beliefs(m, o, r3);
  CHECK(a == b);
  CHECK(a.size() == 200);
  CHECK(a != c);
}

TEST_CASE("Belief expansion stops after stagnant rounds on tiger", "[planning][pbvi]") {
  const Pomdp tiger = domains::tiger();
  Rng rng = make_rng(0);
  const BeliefSet B = expand_beliefs(tiger, BeliefExpansionOptions{}, rng);
  // Listening walks 0.5 → 0.85 → 0.97 → ...; beyond a few steps the posteriors are < 0.05 apart.
  CHECK(B.size() >= 5);
  CHECK(B.size() < 20);
}

TEST_CASE("Belief expansion options are validated", "[planning][pbvi]") {
  const Pomdp tiger = domains::tiger();
  Rng rng = make_rng(0);
  BeliefExpansionOptions o;
  o.max_beliefs = 0;
  CHECK_THROWS_AS(expand_beliefs(tiger, o, rng), UsageError);
  o = {};
  o.min_distance = -0.1;
  CHECK_THROWS_AS(expand_beliefs(tiger, o, rng), UsageError);
  o = {};
  o.max_stagnant_rounds = 0;
  CHECK_THROWS_AS(expand_beliefs(tiger, o, rng), UsageError);
}

TEST_CASE("L1 distance to a set", "[planning][pbvi]") {
  const BeliefSet B{Eigen::Vector2d(1, 0), Eigen::Vector2d(0.5, 0.5)};
  CHECK(l1_distance_to_set(B, Eigen::Vector2d(0.25, 0.75)) == Approx(0.5));
  CHECK(std::isinf(l1_distance_to_set({}, Eigen::Vector2d(0.25, 0.75))));
}

TEST_CASE("Belief expansion names parse and print", "[planning][pbvi]") {
  CHECK(parse_belief_expansion("farthest") == BeliefExpansion::farthest);
  CHECK(parse_belief_expansion("ssea") == BeliefExpansion::ssea);
  CHECK(std::string(to_string(BeliefExpansion::ssea)) == "ssea");
  CHECK(belief_expansion_names() == std::vector<std::string>{"farthest", "ssea"});
  CHECK_THROWS_AS(parse_belief_expansion("random"), UsageError);
}

TEST_CASE("Belief expansion equals the plain algorithm it speeds up (same sets, both methods)", "[planning][pbvi]") {
  // The dead-triple marks, the early exit of the distance scan and the stop once nothing can
  // join must not change a single belief.
  const std::vector<Pomdp> models = {domains::tiger(), domains::network(), domains::shuttle(),
                                     random_pomdp(4, 10, 3, 4, 0.5), random_pomdp(8, 5, 2, 3, 0.3)};
  for (BeliefExpansion method : {BeliefExpansion::farthest, BeliefExpansion::ssea})
    for (std::size_t m = 0; m < models.size(); ++m)
      for (std::uint64_t seed : {1, 2}) {
        BeliefExpansionOptions o;
        o.method = method;
        o.max_beliefs = 300;
        o.max_stagnant_rounds = 30;
        Rng r1 = make_rng(seed), r2 = make_rng(seed);
        const BeliefSet fast = expand_beliefs(models[m], o, r1), plain = plain_expansion(models[m], o, r2);
        INFO(to_string(method) << ", model " << m << ", seed " << seed << ": " << fast.size() << " vs " << plain.size());
        CHECK(fast == plain);
      }
}

TEST_CASE("SSEA expansion: deterministic for a seed, the requested size, valid distinct beliefs", "[planning][pbvi]") {
  const Pomdp m = random_pomdp(6, 12, 3, 5, 0.2);
  BeliefExpansionOptions o;
  o.method = BeliefExpansion::ssea;
  o.max_beliefs = 250;
  Rng r1 = make_rng(3), r2 = make_rng(3), r3 = make_rng(4);
  const BeliefSet a = expand_beliefs(m, o, r1), b = expand_beliefs(m, o, r2), c = expand_beliefs(m, o, r3);
  CHECK(a == b);
  CHECK(a != c);
  CHECK(a.size() == 250);
  check_valid(a, m);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) CHECK((a[i] - a[j]).lpNorm<1>() > kSseaDuplicateDistance);
}

TEST_CASE("SSEA keeps beliefs closer than 0.05 that the farthest expansion drops", "[planning][pbvi]") {
  // Tiger: farthest stops at 5 beliefs (listening posteriors soon lie < 0.05 apart); SSEA keeps
  // every distinct posterior of a listening run until they agree to 1e-12, and then stagnates.
  const Pomdp tiger = domains::tiger();
  BeliefExpansionOptions o;
  o.method = BeliefExpansion::ssea;
  Rng rng = make_rng(0);
  const BeliefSet B = expand_beliefs(tiger, o, rng);
  check_valid(B, tiger);
  CHECK(B.size() > 20);
  CHECK(B.size() < 500);
  // The cap is met exactly when the model can supply it.
  for (int cap : {1, 2, 3, 7}) {
    o.max_beliefs = cap;
    Rng r = make_rng(0);
    CHECK(static_cast<int>(expand_beliefs(tiger, o, r).size()) == cap);
  }
}

TEST_CASE("Farthest expansion on small models stops as soon as no triple can join", "[planning][pbvi]") {
  // Same set as running every stagnant round (checked above), here only the size bound.
  const Pomdp shuttle = domains::shuttle();
  Rng rng = make_rng(1);
  const BeliefSet B = expand_beliefs(shuttle, BeliefExpansionOptions{}, rng);
  check_valid(B, shuttle);
  CHECK(B.size() < 500);
  for (std::size_t i = 0; i < B.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) CHECK((B[i] - B[j]).lpNorm<1>() >= 0.05 - 1e-12);
}
