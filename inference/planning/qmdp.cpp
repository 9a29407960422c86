#include "inference/planning/qmdp.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace ppi {

QmdpResult solve_qmdp(const Pomdp& pomdp, const QmdpOptions& options) {
  const int S = pomdp.num_states(), A = pomdp.num_actions();
  const double gamma = pomdp.discount;
  if (!(options.tolerance > 0)) throw std::invalid_argument("QMDP tolerance must be positive");
  QmdpResult out;
  out.Q = pomdp.R;
  out.V = Eigen::VectorXd::Zero(S);
  const double stop = gamma < 1.0 ? options.tolerance * (1.0 - gamma) / std::max(gamma, 1e-300) : options.tolerance;
  for (int k = 1; k <= options.max_iterations; ++k) {
    for (int a = 0; a < A; ++a) out.Q.col(a) = pomdp.R.col(a) + gamma * (pomdp.T[static_cast<std::size_t>(a)] * out.V);
    const Eigen::VectorXd next = out.Q.rowwise().maxCoeff();
    out.residual = (next - out.V).cwiseAbs().maxCoeff();
    out.V = next;
    out.iterations = k;
    if (out.residual <= stop || gamma == 0.0) {
      out.converged = true;
      break;
    }
  }
  return out;
}

Eigen::VectorXd qmdp_action_values(const Eigen::MatrixXd& Q, const Eigen::VectorXd& belief) {
  if (belief.size() != Q.rows())
    throw std::invalid_argument(fmt::format("belief has {} entries but Q has {} states", belief.size(), Q.rows()));
  return Q.transpose() * belief;
}

int qmdp_action(const Eigen::MatrixXd& Q, const Eigen::VectorXd& belief) {
  const Eigen::VectorXd q = qmdp_action_values(Q, belief);
  int best = 0;
  for (int a = 1; a < q.size(); ++a)
    if (q[a] > q[best]) best = a;
  return best;
}

double qmdp_value(const Eigen::MatrixXd& Q, const Eigen::VectorXd& belief) {
  return qmdp_action_values(Q, belief).maxCoeff();
}

QmdpController::QmdpController(const Pomdp& pomdp, Eigen::MatrixXd Q)
    : pomdp_(pomdp), Q_(std::move(Q)), belief_(Belief::initial(pomdp)) {
  if (Q_.rows() != pomdp.num_states() || Q_.cols() != pomdp.num_actions())
    throw std::invalid_argument(fmt::format("Q is {}x{}, expected {}x{} (states × actions)", Q_.rows(), Q_.cols(),
                                            pomdp.num_states(), pomdp.num_actions()));
}

void QmdpController::reset(Rng&) { belief_ = Belief::initial(pomdp_); }

int QmdpController::act(Rng&) { return qmdp_action(Q_, belief_.probabilities()); }

void QmdpController::observe(int action, int observation, Rng&) {
  try {
    belief_ = belief_.update(pomdp_, action, observation);
  } catch (const ZeroProbabilityObservation&) {
    ++impossible_;
    belief_ = Belief(predict(pomdp_, belief_.probabilities(), action));
  }
}

}  // namespace ppi
