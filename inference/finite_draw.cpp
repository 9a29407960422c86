#include "inference/finite_draw.hpp"

#include <stdexcept>
#include <string>

namespace ppi {

FiniteDraw FiniteDraw::zeros(const IohmmSpec& spec, int K) {
  if (K < 1) throw std::invalid_argument("a finite draw needs at least one state (K = " + std::to_string(K) + ")");
  FiniteDraw d;
  d.start = Eigen::VectorXd::Zero(K);
  d.transitions.assign(static_cast<std::size_t>(spec.num_inputs), RowMatrix::Zero(K, K));
  for (const OutputChannel& ch : spec.channels)
    d.emissions.emplace_back(static_cast<std::size_t>(ch.num_rows(spec.num_inputs)), RowMatrix::Zero(K, ch.num_symbols));
  return d;
}

HdpParameters finite_parameters(const Eigen::VectorXd& start, const std::vector<RowMatrix>& transitions,
                                const std::vector<std::vector<RowMatrix>>& emissions, double alpha0, double gamma,
                                const std::optional<Eigen::VectorXd>& beta) {
  const int K = static_cast<int>(start.size());
  HdpParameters p;
  p.K = K;
  p.alpha0 = alpha0;
  p.gamma = gamma;
  p.beta = Eigen::VectorXd::Constant(K + 1, 1.0 / K);
  if (beta) p.beta.head(K) = *beta;
  p.beta[K] = 0;
  p.start = Eigen::VectorXd::Zero(K + 1);
  p.start.head(K) = start;
  p.transitions.resize(transitions.size());
  for (std::size_t x = 0; x < transitions.size(); ++x) {
    p.transitions[x] = RowMatrix::Zero(K, K + 1);
    p.transitions[x].leftCols(K) = transitions[x];
  }
  p.emissions = emissions;
  return p;
}

HdpParameters FiniteDraw::parameters(double alpha0, double gamma, const std::optional<Eigen::VectorXd>& beta) const {
  return finite_parameters(start, transitions, emissions, alpha0, gamma, beta);
}

}  // namespace ppi
