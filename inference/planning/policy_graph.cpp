#include "inference/planning/policy_graph.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <stdexcept>

#include "inference/planning/pbvi.hpp"
#include "runtime/belief.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi {

void validate(const PolicyGraphOptions& options) {
  if (options.max_nodes < 0)
    throw UsageError(fmt::format("the policy graph's max_nodes must be ≥ 0 (0: no cap), but max_nodes = {}",
                                 options.max_nodes));
  if (!std::isfinite(options.merge_tolerance) || options.merge_tolerance < 0)
    throw UsageError(fmt::format("the policy graph's merge_tolerance must be a finite number ≥ 0, but merge_tolerance = {}",
                                 options.merge_tolerance));
}

namespace {

void check_fits(const Pomdp& pomdp, const AlphaVectors& values) {
  if (values.empty()) throw std::invalid_argument("policy graph: the alpha-vector set is empty");
  if (values.num_states() != pomdp.num_states())
    throw std::invalid_argument(fmt::format("policy graph: the alpha vectors have {} states, the model {}",
                                            values.num_states(), pomdp.num_states()));
  for (int k = 0; k < values.size(); ++k)
    if (values.action(k) >= pomdp.num_actions())
      throw std::invalid_argument(fmt::format("policy graph: vector {} takes action {}, but the model has {} actions", k,
                                              values.action(k), pomdp.num_actions()));
}

}  // namespace

PolicyGraph build_policy_graph(const Pomdp& pomdp, const AlphaVectors& values, const PolicyGraphOptions& options) {
  validate(options);
  check_fits(pomdp, values);
  const int K = values.size(), Z = pomdp.num_observations();
  const int cap = options.max_nodes == 0 ? K : std::min(options.max_nodes, K);
  const double tau = pbvi_tie_tolerance(values);
  const Eigen::MatrixXd& G = values.vectors();
  const Eigen::MatrixXd Gt = G.transpose();  // K×S: column s holds α_·(s), contiguous
  // v_k = α_k·b over the support of b (successor beliefs are often very sparse).
  auto scores = [&](const Eigen::VectorXd& b) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(K);
    for (Eigen::Index s = 0; s < b.size(); ++s)
      if (b[s] != 0) v.noalias() += b[s] * Gt.col(s);
    return v;
  };

  PolicyGraph g;
  std::deque<int> queue;  // nodes still to expand, in creation order

  auto create = [&](int k, Eigen::VectorXd witness) {
    const int n = static_cast<int>(g.vector_of_node.size());
    g.vector_of_node.push_back(k);
    g.action_of_node.push_back(values.action(k));
    g.witness_value.push_back(G.col(k).dot(witness));
    g.witness.push_back(std::move(witness));
    queue.push_back(n);
    return n;
  };
  // The lowest vector index within τ of the best score.
  auto best_vector = [&](const Eigen::VectorXd& v) {
    const double top = v.maxCoeff();
    int k = 0;
    while (v[k] < top - tau) ++k;
    return k;
  };
  // The existing node of highest score (ties within τ: the lowest node number), or −1 when none
  // scores at least `floor`.
  auto best_existing = [&](const Eigen::VectorXd& v, double floor) {
    double top = -std::numeric_limits<double>::infinity();
    for (int k : g.vector_of_node) top = std::max(top, v[k]);
    if (top < floor) return -1;
    int n = 0;
    while (v[g.vector_of_node[static_cast<std::size_t>(n)]] < top - tau) ++n;
    return n;
  };

  create(best_vector(scores(pomdp.start)), pomdp.start);

  while (!queue.empty()) {
    const int n = queue.front();
    queue.pop_front();
    const int a = g.action_of_node[static_cast<std::size_t>(n)];
    const ObservationMatrix& O = pomdp.O[static_cast<std::size_t>(a)];
    const Eigen::VectorXd pred = predict(pomdp, g.witness[static_cast<std::size_t>(n)], a);
    for (int o = 0; o < Z; ++o) {
      const Eigen::VectorXd column = O.col(o);
      Eigen::VectorXd next = pred.cwiseProduct(column);
      double mass = next.sum();
      if (!(mass > 0)) {
        mass = column.sum();
        if (!(mass > 0)) {  // o never follows a: the edge is never taken
          g.successor.push_back(n);
          g.edge.push_back(PolicyGraphEdge::impossible);
          continue;
        }
        next = column;  // not seen from the witness: what o alone says (uniform prior)
        ++g.unobserved_edges;
      }
      next /= mass;
      const Eigen::VectorXd v = scores(next);
      const double top = v.maxCoeff();
      int m = best_existing(v, top - options.merge_tolerance - tau);
      PolicyGraphEdge how = PolicyGraphEdge::best;
      if (m >= 0) {
        if (v[g.vector_of_node[static_cast<std::size_t>(m)]] < top - tau) {
          how = PolicyGraphEdge::merged;
          ++g.merged_edges;
        }
      } else if (static_cast<int>(g.vector_of_node.size()) < cap) {
        m = create(best_vector(v), std::move(next));
      } else {
        m = best_existing(v, -std::numeric_limits<double>::infinity());
        how = PolicyGraphEdge::capped;
        ++g.capped_edges;
      }
      g.successor.push_back(m);
      g.edge.push_back(how);
    }
  }

  // Nodes are expanded in creation order, so successor/edge are already node-major.
  const int N = static_cast<int>(g.vector_of_node.size());
  std::vector<std::vector<int>> next(static_cast<std::size_t>(N));
  for (int n = 0; n < N; ++n)
    next[static_cast<std::size_t>(n)].assign(g.successor.begin() + static_cast<std::ptrdiff_t>(n) * Z,
                                             g.successor.begin() + static_cast<std::ptrdiff_t>(n + 1) * Z);
  g.fsc = Fsc::deterministic(pomdp.num_actions(), g.action_of_node, next, 0);
  g.fsc.validate();
  return g;
}

Fsc policy_graph(const Pomdp& pomdp, const AlphaVectors& values, const PolicyGraphOptions& options) {
  return build_policy_graph(pomdp, values, options).fsc;
}

}  // namespace ppi
