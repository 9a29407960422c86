#include "runtime/pomdp.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ppi {
namespace {

template <class Sparse>
void check_rows(const Sparse& m, int rows, int cols, double tol, const std::string& what) {
  if (m.rows() != rows || m.cols() != cols)
    throw std::invalid_argument(fmt::format("{} is {}x{}, expected {}x{}", what, m.rows(), m.cols(), rows, cols));
  Eigen::VectorXd sums = Eigen::VectorXd::Zero(rows);
  for (int k = 0; k < m.outerSize(); ++k)
    for (typename Sparse::InnerIterator it(m, k); it; ++it) {
      if (!std::isfinite(it.value()) || it.value() < 0)
        throw std::invalid_argument(
            fmt::format("{} has entry {} at ({}, {})", what, it.value(), it.row(), it.col()));
      sums[it.row()] += it.value();
    }
  for (int r = 0; r < rows; ++r)
    if (std::abs(sums[r] - 1.0) > tol)
      throw std::invalid_argument(fmt::format("{} row {} sums to {}, not 1", what, r, sums[r]));
}

}  // namespace

void Pomdp::validate(double tol) const {
  const int S = num_states(), A = num_actions(), Z = num_observations();
  if (S == 0 || A == 0 || Z == 0) throw std::invalid_argument("a POMDP needs at least one state, action and observation");
  if (!(discount >= 0.0 && discount <= 1.0))
    throw std::invalid_argument(fmt::format("discount {} is outside [0, 1]", discount));
  if (static_cast<int>(T.size()) != A || static_cast<int>(O.size()) != A)
    throw std::invalid_argument("need one transition and one observation matrix per action");
  for (int a = 0; a < A; ++a) {
    check_rows(T[a], S, S, tol, fmt::format("T[{}]", action_names[a]));
    check_rows(O[a], S, Z, tol, fmt::format("O[{}]", action_names[a]));
  }
  if (R.rows() != S || R.cols() != A) throw std::invalid_argument("R must be S x A");
  if (!R.allFinite()) throw std::invalid_argument("R has a non-finite entry");
  if (start.size() != S) throw std::invalid_argument("start belief has the wrong size");
  if (!start.allFinite() || (start.array() < 0).any() || std::abs(start.sum() - 1.0) > tol)
    throw std::invalid_argument("start belief is not a probability distribution");
}

std::vector<std::string> numbered_names(const std::string& prefix, int count) {
  std::vector<std::string> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) out.push_back(prefix + std::to_string(i));
  return out;
}

TransitionMatrix sparse_rows(const Eigen::MatrixXd& dense) { return dense.sparseView(0.0, 0.0); }
ObservationMatrix sparse_cols(const Eigen::MatrixXd& dense) { return dense.sparseView(0.0, 0.0); }

double max_difference(const Pomdp& a, const Pomdp& b) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (a.state_names != b.state_names || a.action_names != b.action_names ||
      a.observation_names != b.observation_names)
    return inf;
  double d = std::abs(a.discount - b.discount);
  auto sparse_diff = [](const auto& x, const auto& y) {
    if (x.rows() != y.rows() || x.cols() != y.cols()) return std::numeric_limits<double>::infinity();
    auto diff = (x - y).eval();  // sparse: never densify S×S (image-search has 16k states)
    return diff.nonZeros() == 0 ? 0.0 : diff.coeffs().cwiseAbs().maxCoeff();
  };
  if (a.T.size() != b.T.size() || a.O.size() != b.O.size()) return inf;
  for (int k = 0; k < a.num_actions(); ++k) {
    d = std::max(d, sparse_diff(a.T[k], b.T[k]));
    d = std::max(d, sparse_diff(a.O[k], b.O[k]));
  }
  if (a.R.rows() != b.R.rows() || a.R.cols() != b.R.cols() || a.start.size() != b.start.size()) return inf;
  d = std::max(d, (a.R - b.R).cwiseAbs().maxCoeff());
  d = std::max(d, (a.start - b.start).cwiseAbs().maxCoeff());
  return d;
}

}  // namespace ppi
