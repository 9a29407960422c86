#include <catch2/catch.hpp>

#include "runtime/belief.hpp"
#include "runtime/rng.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

namespace {
// A random dense 3-state, 2-action, 3-observation POMDP with some zero entries.
Pomdp random_pomdp(std::uint64_t seed) {
  Rng rng = make_rng(seed);
  Pomdp p;
  p.state_names = numbered_names("s", 3);
  p.action_names = numbered_names("a", 2);
  p.observation_names = numbered_names("o", 3);
  auto stochastic = [&](int r, int c) {
    Eigen::MatrixXd m(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) m(i, j) = uniform01(rng) < 0.2 ? 0.0 : uniform01(rng);
    for (int i = 0; i < r; ++i) {
      if (m.row(i).sum() == 0) m(i, 0) = 1;
      m.row(i) /= m.row(i).sum();
    }
    return m;
  };
  for (int a = 0; a < 2; ++a) {
    p.T.push_back(sparse_rows(stochastic(3, 3)));
    p.O.push_back(sparse_cols(stochastic(3, 3)));
  }
  p.R = Eigen::MatrixXd::Random(3, 2);
  p.start = stochastic(1, 3).row(0).transpose();
  p.validate();
  return p;
}
}  // namespace

TEST_CASE("the Bayes update matches brute-force enumeration", "[belief]") {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Pomdp p = random_pomdp(seed);
    const Eigen::MatrixXd T0(p.T[1]), O0(p.O[1]);
    const Belief b = Belief::initial(p);
    for (int o = 0; o < 3; ++o) {
      // P(s', o | b, a) = Σ_s b(s) T(s,s') O(s',o), summed by hand.
      Eigen::Vector3d joint = Eigen::Vector3d::Zero();
      for (int s = 0; s < 3; ++s)
        for (int s2 = 0; s2 < 3; ++s2) joint[s2] += b[s] * T0(s, s2) * O0(s2, o);
      CHECK(b.observation_probability(p, 1, o) == Approx(joint.sum()).margin(1e-14));
      if (joint.sum() > 0) {
        const Belief next = b.update(p, 1, o);
        CHECK(next.probabilities().sum() == Approx(1.0).margin(1e-12));
        for (int s2 = 0; s2 < 3; ++s2) CHECK(next[s2] == Approx(joint[s2] / joint.sum()).margin(1e-12));
      } else {
        CHECK_THROWS_AS(b.update(p, 1, o), ZeroProbabilityObservation);
      }
    }
  }
}

TEST_CASE("tiger: listening shifts the belief by the accuracy", "[belief]") {
  const Pomdp p = domains::tiger();
  const Belief b = Belief::initial(p).update(p, 0, 0);
  CHECK(b[0] == Approx(0.85));
  const Belief b2 = b.update(p, 0, 0);
  CHECK(b2[0] == Approx(0.85 * 0.85 / (0.85 * 0.85 + 0.15 * 0.15)));
  CHECK(b2.expected_reward(p, 1) == Approx(b2[0] * -100 + b2[1] * 10));
}

TEST_CASE("an impossible observation is refused with a clear message", "[belief]") {
  Pomdp p = domains::tiger();
  p.O[0] = sparse_cols(Eigen::Matrix2d::Identity());  // perfect hearing
  const Belief left(Eigen::Vector2d(1.0, 0.0));
  CHECK_THROWS_WITH(left.update(p, 0, 1), Catch::Contains("observation 'tiger-right' has probability zero after action 'listen'"));
}
