#include "engine/greedy.hpp"

#include <algorithm>
#include <stdexcept>

namespace ppi {
namespace {

/// Scores at or above this are tied for the best (relative tolerance 1e-9).
double greedy_floor(const Eigen::VectorXd& q) { return q.maxCoeff() - 1e-9 * std::max(1.0, q.cwiseAbs().maxCoeff()); }

int count_at_least(const Eigen::VectorXd& q, double floor) { return static_cast<int>((q.array() >= floor).count()); }

}  // namespace

bool is_greedy(const Eigen::VectorXd& q, int a) { return q[a] >= greedy_floor(q); }

int greedy_count(const Eigen::VectorXd& q) { return count_at_least(q, greedy_floor(q)); }

int greedy_action(const Eigen::VectorXd& q, Rng& rng) {
  if (q.size() == 0) throw std::invalid_argument("greedy_action: no actions");
  const double floor = greedy_floor(q);
  const int ties = count_at_least(q, floor);
  int pick = ties == 1 ? 0 : uniform_index(rng, ties);
  for (int a = 0; a < q.size(); ++a)
    if (q[a] >= floor && pick-- == 0) return a;
  return static_cast<int>(q.size()) - 1;  // not reached
}

}  // namespace ppi
