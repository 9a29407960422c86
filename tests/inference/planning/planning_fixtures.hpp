#pragma once
// Shared helpers for the planning tests: random models and a textbook (belief-by-belief) PBVI
// backup to compare the matrix formulation against.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "inference/planning/alpha_vectors.hpp"
#include "inference/planning/belief_set.hpp"
#include "inference/planning/pbvi.hpp"
#include "runtime/pomdp.hpp"
#include "runtime/rng.hpp"

namespace ppi::testing {

/// Random row-stochastic matrix; each entry is zero with probability `zero_fraction`.
inline Eigen::MatrixXd random_stochastic(Rng& rng, int rows, int cols, double zero_fraction) {
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) m(i, j) = uniform01(rng) < zero_fraction ? 0.0 : uniform01(rng);
    if (m.row(i).sum() == 0) m(i, static_cast<int>(uniform01(rng) * cols)) = 1;
    m.row(i) /= m.row(i).sum();
  }
  return m;
}

/// A random POMDP with rewards in [-10, 10], b0 random with some zeros, γ = 0.9.
inline Pomdp random_pomdp(std::uint64_t seed, int S, int A, int Z, double zero_fraction) {
  Rng rng = make_rng(seed, {0x7e57});
  Pomdp p;
  p.state_names = numbered_names("s", S);
  p.action_names = numbered_names("a", A);
  p.observation_names = numbered_names("o", Z);
  p.discount = 0.9;
  for (int a = 0; a < A; ++a) {
    p.T.push_back(sparse_rows(random_stochastic(rng, S, S, zero_fraction)));
    p.O.push_back(sparse_cols(random_stochastic(rng, S, Z, zero_fraction)));
  }
  p.R.resize(S, A);
  for (int s = 0; s < S; ++s)
    for (int a = 0; a < A; ++a) p.R(s, a) = 20 * uniform01(rng) - 10;
  p.start = random_stochastic(rng, 1, S, zero_fraction).row(0).transpose();
  p.validate();
  return p;
}

/// A random point of the simplex (flat Dirichlet), with a few exact zeros when `sparse`.
inline Eigen::VectorXd random_belief(Rng& rng, int S, bool sparse = false) {
  Eigen::VectorXd b(S);
  for (int s = 0; s < S; ++s) b[s] = (sparse && uniform01(rng) < 0.3) ? 0.0 : -std::log(1 - uniform01(rng));
  if (b.sum() == 0) b[0] = 1;
  return b / b.sum();
}

/// The textbook PBVI backup (Pineau, Gordon & Thrun 2003), one belief at a time: project every vector,
/// g_{a,o}^k = γ T_a diag(O_a(·,o)) α_k, then per belief take argmax_k g·b, sum over o, pick
/// argmax_a, keep the distinct results. Ties as pbvi.hpp defines them: the lowest k within
/// γ·τ·P(o|b,a) of the best, the lowest a within τ, τ = pbvi_tie_tolerance(Γ).
/// `values` receives α^b·b as computed.
inline AlphaVectors naive_backup(const Pomdp& p, const BeliefSet& B, const AlphaVectors& gamma,
                                 std::vector<double>* values = nullptr) {
  const int S = p.num_states(), A = p.num_actions(), Z = p.num_observations(), K = gamma.size();
  const double tie = pbvi_tie_tolerance(gamma);
  std::vector<Eigen::MatrixXd> g(static_cast<std::size_t>(A * Z));  // S×K per (a,o)
  std::vector<Eigen::VectorXd> reach(static_cast<std::size_t>(A * Z));  // P(o | s, a)
  for (int a = 0; a < A; ++a) {
    const TransitionMatrix& T = p.T[static_cast<std::size_t>(a)];
    const Eigen::MatrixXd O = Eigen::MatrixXd(p.O[static_cast<std::size_t>(a)]);
    for (int o = 0; o < Z; ++o) {
      Eigen::MatrixXd& G = g[static_cast<std::size_t>(a * Z + o)];
      G.setZero(S, K);
      for (int k = 0; k < K; ++k)
        for (int s = 0; s < S; ++s) {
          double x = 0;
          for (TransitionMatrix::InnerIterator it(T, s); it; ++it)
            x += it.value() * O(it.col(), o) * gamma.vectors()(it.col(), k);
          G(s, k) = p.discount * x;
        }
      reach[static_cast<std::size_t>(a * Z + o)] = T * O.col(o);
    }
  }
  std::vector<Eigen::VectorXd> out;
  std::vector<int> actions;
  if (values) values->clear();
  for (const auto& b : B) {
    std::vector<Eigen::VectorXd> alpha(static_cast<std::size_t>(A));
    std::vector<double> v(static_cast<std::size_t>(A));
    for (int a = 0; a < A; ++a) {
      alpha[static_cast<std::size_t>(a)] = p.R.col(a);
      for (int o = 0; o < Z; ++o) {
        const Eigen::MatrixXd& G = g[static_cast<std::size_t>(a * Z + o)];
        std::vector<double> x(static_cast<std::size_t>(K));
        double best = -std::numeric_limits<double>::infinity();
        for (int k = 0; k < K; ++k) {
          double y = 0;
          for (int s = 0; s < S; ++s) y += b[s] * G(s, k);
          x[static_cast<std::size_t>(k)] = y;
          best = std::max(best, y);
        }
        const double mass = b.dot(reach[static_cast<std::size_t>(a * Z + o)]);
        int bk = 0;
        while (x[static_cast<std::size_t>(bk)] < best - p.discount * tie * mass) ++bk;
        alpha[static_cast<std::size_t>(a)] += G.col(bk);
      }
      v[static_cast<std::size_t>(a)] = alpha[static_cast<std::size_t>(a)].dot(b);
    }
    const double vmax = *std::max_element(v.begin(), v.end());
    int best_a = 0;
    while (v[static_cast<std::size_t>(best_a)] < vmax - tie) ++best_a;
    if (values) values->push_back(v[static_cast<std::size_t>(best_a)]);
    const Eigen::VectorXd& best_alpha = alpha[static_cast<std::size_t>(best_a)];
    bool dup = false;
    for (const auto& y : out)
      if (y == best_alpha) dup = true;
    if (!dup) {
      out.push_back(best_alpha);
      actions.push_back(best_a);
    }
  }
  Eigen::MatrixXd M(S, static_cast<Eigen::Index>(out.size()));
  for (std::size_t k = 0; k < out.size(); ++k) M.col(static_cast<Eigen::Index>(k)) = out[k];
  return AlphaVectors(M, actions);
}

/// max_k α_k·b at every belief of B.
inline std::vector<double> values_at(const AlphaVectors& gamma, const BeliefSet& B) {
  std::vector<double> v;
  for (const auto& b : B) v.push_back(gamma.value(b));
  return v;
}

inline std::string problem_path(const std::string& file) { return std::string(PPI_PROBLEMS_DIR) + "/" + file; }

}  // namespace ppi::testing
