#include "inference/planning/expectimax.hpp"

#include <fmt/format.h>

#include <limits>

#include "runtime/belief.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi {
namespace {

void check_horizon(int horizon, int min) {
  if (horizon < min) throw UsageError(fmt::format("the expectimax horizon must be at least {}, but it is {}", min, horizon));
}

double value_rec(const Pomdp& pomdp, const Eigen::VectorXd& b, int h);

double q_rec(const Pomdp& pomdp, const Eigen::VectorXd& b, int a, int h) {
  double q = b.dot(pomdp.R.col(a));
  if (h <= 1) return q;
  const Eigen::VectorXd pred = predict(pomdp, b, a);
  double future = 0;
  for (int o = 0; o < pomdp.num_observations(); ++o) {
    const Eigen::VectorXd next = pred.cwiseProduct(Eigen::VectorXd(pomdp.O[static_cast<std::size_t>(a)].col(o)));
    const double p = next.sum();
    if (p > 0) future += p * value_rec(pomdp, next / p, h - 1);
  }
  return q + pomdp.discount * future;
}

double value_rec(const Pomdp& pomdp, const Eigen::VectorXd& b, int h) {
  if (h == 0) return 0;
  double best = -std::numeric_limits<double>::infinity();
  for (int a = 0; a < pomdp.num_actions(); ++a) best = std::max(best, q_rec(pomdp, b, a, h));
  return best;
}

}  // namespace

double expectimax_value(const Pomdp& pomdp, const Eigen::VectorXd& belief, int horizon) {
  check_horizon(horizon, 0);
  return value_rec(pomdp, belief, horizon);
}

Eigen::VectorXd expectimax_q_values(const Pomdp& pomdp, const Eigen::VectorXd& belief, int horizon) {
  check_horizon(horizon, 1);
  Eigen::VectorXd q(pomdp.num_actions());
  for (int a = 0; a < pomdp.num_actions(); ++a) q[a] = q_rec(pomdp, belief, a, horizon);
  return q;
}

std::vector<Eigen::VectorXd> reachable_beliefs(const Pomdp& pomdp, const Eigen::VectorXd& belief, int horizon,
                                               double tolerance) {
  check_horizon(horizon, 0);
  std::vector<Eigen::VectorXd> all{belief};
  auto known = [&](const Eigen::VectorXd& c) {
    for (const auto& b : all)
      if ((b - c).cwiseAbs().maxCoeff() <= tolerance) return true;
    return false;
  };
  std::size_t layer_begin = 0;
  for (int d = 1; d <= horizon; ++d) {
    const std::size_t layer_end = all.size();
    for (std::size_t i = layer_begin; i < layer_end; ++i)
      for (int a = 0; a < pomdp.num_actions(); ++a) {
        const Eigen::VectorXd pred = predict(pomdp, all[i], a);
        for (int o = 0; o < pomdp.num_observations(); ++o) {
          Eigen::VectorXd next = pred.cwiseProduct(Eigen::VectorXd(pomdp.O[static_cast<std::size_t>(a)].col(o)));
          const double p = next.sum();
          if (!(p > 0)) continue;
          next /= p;
          if (!known(next)) all.push_back(std::move(next));
        }
      }
    layer_begin = layer_end;
  }
  return all;
}

}  // namespace ppi
