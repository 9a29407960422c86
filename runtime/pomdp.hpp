#pragma once
// The tabular POMDP every planner, sampler and simulator works on.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

namespace ppi {

/// Row-major sparse S×S transition matrix of one action: T(s, s') = P(s' | s, a).
using TransitionMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;
/// Column-major sparse S'×Z observation matrix of one action: O(s', o) = P(o | s', a).
/// Column-major because planners consume one observation column at a time.
using ObservationMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor>;

/// A finite POMDP {S, A, O, T, Ω, R, γ, b0} (paper §2). Conventions (the paper's, and the iPOMDP code's):
/// r_t = R(s_t, a_t), s_{t+1} ~ T[a](s_t, ·), o_t ~ O[a](s_{t+1}, ·).
/// Both T and O are sparse so large problems (tag, image-search) need no dense S×S storage.
struct Pomdp {
  std::vector<std::string> state_names;
  std::vector<std::string> action_names;
  std::vector<std::string> observation_names;
  double discount = 0.95;
  std::vector<TransitionMatrix> T;   ///< one per action, S×S, rows sum to 1
  std::vector<ObservationMatrix> O;  ///< one per action, S×Z, rows sum to 1
  Eigen::MatrixXd R;                 ///< S×A expected immediate reward
  Eigen::VectorXd start;             ///< initial belief b0, sums to 1

  int num_states() const { return static_cast<int>(state_names.size()); }
  int num_actions() const { return static_cast<int>(action_names.size()); }
  int num_observations() const { return static_cast<int>(observation_names.size()); }

  /// Throws std::invalid_argument naming the first broken invariant: sizes agree, every entry is
  /// finite and non-negative, every T/O row and b0 sum to 1 within `tol`, discount in [0, 1].
  void validate(double tol = 1e-9) const;
};

/// Names "prefix0", "prefix1", ... used when a problem gives only counts.
std::vector<std::string> numbered_names(const std::string& prefix, int count);

/// Builds a sparse matrix from a dense one, dropping exact zeros.
TransitionMatrix sparse_rows(const Eigen::MatrixXd& dense);
ObservationMatrix sparse_cols(const Eigen::MatrixXd& dense);

/// Largest absolute difference between two POMDPs of the same shape (names must agree too);
/// +infinity when shapes or names differ. Used to compare generated and file-read problems.
double max_difference(const Pomdp& a, const Pomdp& b);

}  // namespace ppi
