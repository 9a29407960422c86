#include "stdlib/domains/tiger.hpp"

namespace ppi::domains {

Pomdp tiger(double listen_accuracy, double discount) {
  Pomdp p;
  p.state_names = {"tiger-left", "tiger-right"};
  p.action_names = {"listen", "open-left", "open-right"};
  p.observation_names = {"tiger-left", "tiger-right"};
  p.discount = discount;
  const Eigen::Matrix2d stay = Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d reset = Eigen::Matrix2d::Constant(0.5);
  Eigen::Matrix2d hear;
  hear << listen_accuracy, 1 - listen_accuracy, 1 - listen_accuracy, listen_accuracy;
  p.T = {sparse_rows(stay), sparse_rows(reset), sparse_rows(reset)};
  p.O = {sparse_cols(hear), sparse_cols(reset), sparse_cols(reset)};
  p.R.resize(2, 3);
  p.R << -1, -100, 10,  //
      -1, 10, -100;
  p.start = Eigen::Vector2d(0.5, 0.5);
  p.validate();
  return p;
}

}  // namespace ppi::domains
