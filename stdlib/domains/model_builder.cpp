#include "stdlib/domains/model_builder.hpp"

#include <fmt/format.h>

#include <charconv>
#include <string>

namespace ppi::domains {

ModelBuilder::ModelBuilder(std::vector<std::string> states, std::vector<std::string> actions,
                           std::vector<std::string> observations, double discount)
    : states_(std::move(states)),
      actions_(std::move(actions)),
      observations_(std::move(observations)),
      discount_(discount),
      t_(actions_.size()),
      o_(actions_.size()),
      r_(Eigen::MatrixXd::Zero(num_states(), num_actions())),
      start_(Eigen::VectorXd::Zero(num_states())) {}

void ModelBuilder::transition(int a, int s, int s2, double p) {
  if (p != 0.0) t_[static_cast<std::size_t>(a)].emplace_back(s, s2, p);
}

void ModelBuilder::observe(int a, int s2, int o, double p) {
  if (p != 0.0) o_[static_cast<std::size_t>(a)].emplace_back(s2, o, p);
}

void ModelBuilder::observe_all(int s2, int o, double p) {
  for (int a = 0; a < num_actions(); ++a) observe(a, s2, o, p);
}

void ModelBuilder::reward(int s, int a, double r) { r_(s, a) = r; }

void ModelBuilder::reward_all(int s, double r) { r_.row(s).setConstant(r); }

void ModelBuilder::start(int s, double p) { start_[s] = p; }

Pomdp ModelBuilder::build() {
  Pomdp p;
  const int S = num_states(), Z = num_observations();
  p.discount = discount_;
  p.T.reserve(actions_.size());
  p.O.reserve(actions_.size());
  for (std::size_t a = 0; a < actions_.size(); ++a) {
    TransitionMatrix t(S, S);
    t.setFromTriplets(t_[a].begin(), t_[a].end());
    p.T.push_back(std::move(t));
    ObservationMatrix o(S, Z);
    o.setFromTriplets(o_[a].begin(), o_[a].end());
    p.O.push_back(std::move(o));
    std::vector<Eigen::Triplet<double>>().swap(t_[a]);
    std::vector<Eigen::Triplet<double>>().swap(o_[a]);
  }
  p.R = std::move(r_);
  p.start = std::move(start_);
  p.state_names = std::move(states_);
  p.action_names = std::move(actions_);
  p.observation_names = std::move(observations_);
  p.validate();
  return p;
}

double printed_6_decimals(double p) {
  const std::string text = fmt::format("{:.6f}", p);  // locale-independent, like the C locale's %f
  double value = 0.0;
  std::from_chars(text.data(), text.data() + text.size(), value);
  return value;
}

}  // namespace ppi::domains
