#include "engine/greedy.hpp"

#include <algorithm>
#include <stdexcept>

namespace ppi {
namespace {

double tie_tolerance(const Eigen::VectorXd& q) { return 1e-9 * std::max(1.0, q.cwiseAbs().maxCoeff()); }

}  // namespace

bool is_greedy(const Eigen::VectorXd& q, int a) { return q[a] >= q.maxCoeff() - tie_tolerance(q); }

int greedy_count(const Eigen::VectorXd& q) {
  const double floor = q.maxCoeff() - tie_tolerance(q);
  return static_cast<int>((q.array() >= floor).count());
}

int greedy_action(const Eigen::VectorXd& q, Rng& rng) {
  if (q.size() == 0) throw std::invalid_argument("greedy_action: no actions");
  const int ties = greedy_count(q);
  const double floor = q.maxCoeff() - tie_tolerance(q);
  int pick = ties == 1 ? 0 : std::min(static_cast<int>(uniform01(rng) * ties), ties - 1);
  for (int a = 0; a < q.size(); ++a)
    if (q[a] >= floor && pick-- == 0) return a;
  return static_cast<int>(q.size()) - 1;  // not reached
}

}  // namespace ppi
