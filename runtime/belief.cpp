#include "runtime/belief.hpp"

#include <fmt/format.h>

namespace ppi {

Belief::Belief(Eigen::VectorXd probabilities) : p_(std::move(probabilities)) {}

Eigen::VectorXd predict(const Pomdp& pomdp, const Eigen::VectorXd& b, int action) {
  return (b.transpose() * pomdp.T[action]).transpose();
}

double Belief::observation_probability(const Pomdp& pomdp, int action, int observation) const {
  return pomdp.O[action].col(observation).dot(predict(pomdp, p_, action));
}

Belief Belief::update(const Pomdp& pomdp, int action, int observation) const {
  Eigen::VectorXd next = predict(pomdp, p_, action).cwiseProduct(Eigen::VectorXd(pomdp.O[action].col(observation)));
  const double z = next.sum();
  if (!(z > 0))
    throw ZeroProbabilityObservation(fmt::format("observation '{}' has probability zero after action '{}' under the current belief",
                                                 pomdp.observation_names[observation], pomdp.action_names[action]));
  return Belief(next / z);
}

double Belief::expected_reward(const Pomdp& pomdp, int action) const { return p_.dot(pomdp.R.col(action)); }

}  // namespace ppi
