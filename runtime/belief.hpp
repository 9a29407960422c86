#pragma once
// Beliefs over the states of a Pomdp and their exact Bayes update.
#include <Eigen/Core>
#include <stdexcept>

#include "runtime/pomdp.hpp"

namespace ppi {

/// Thrown when an observation has probability zero under the current belief and action:
/// the Bayes update is undefined, so we refuse rather than return garbage.
class ZeroProbabilityObservation : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A probability distribution over states.
class Belief {
 public:
  explicit Belief(Eigen::VectorXd probabilities);
  /// The start belief b0 of `pomdp`.
  static Belief initial(const Pomdp& pomdp) { return Belief(pomdp.start); }

  const Eigen::VectorXd& probabilities() const { return p_; }
  double operator[](int s) const { return p_[s]; }
  int size() const { return static_cast<int>(p_.size()); }

  /// P(o | b, a) = Σ_s' O[a](s', o) Σ_s b(s) T[a](s, s').
  double observation_probability(const Pomdp& pomdp, int action, int observation) const;
  /// b_{a,o}(s') ∝ O[a](s', o) Σ_s b(s) T[a](s, s'); throws ZeroProbabilityObservation when P(o|b,a) = 0.
  Belief update(const Pomdp& pomdp, int action, int observation) const;
  /// Expected immediate reward Σ_s b(s) R(s, a).
  double expected_reward(const Pomdp& pomdp, int action) const;

 private:
  Eigen::VectorXd p_;
};

/// The predicted next-state distribution b T[a] (before observing).
Eigen::VectorXd predict(const Pomdp& pomdp, const Eigen::VectorXd& b, int action);

}  // namespace ppi
