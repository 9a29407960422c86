#pragma once
// Assembles a Pomdp from sparse entries, so generators never hold a dense S×S matrix.
#include <string>
#include <vector>

#include <Eigen/SparseCore>

#include "runtime/pomdp.hpp"

namespace ppi::domains {

/// Collects T, O, R and b0 entry by entry and turns them into a validated Pomdp.
/// transition() and observe() *add* to an entry (duplicates are summed), so "a blocked move
/// stays in place" is simply another transition to s; reward() and start() set an entry.
class ModelBuilder {
 public:
  ModelBuilder(std::vector<std::string> states, std::vector<std::string> actions,
               std::vector<std::string> observations, double discount);

  int num_states() const { return static_cast<int>(states_.size()); }
  int num_actions() const { return static_cast<int>(actions_.size()); }
  int num_observations() const { return static_cast<int>(observations_.size()); }

  /// T[a](s, s2) += p. Zero probabilities are dropped.
  void transition(int a, int s, int s2, double p);
  /// O[a](s2, o) += p, where s2 is the state reached by action a.
  void observe(int a, int s2, int o, double p);
  /// Same observation distribution for every action.
  void observe_all(int s2, int o, double p);
  /// R(s, a) = r.
  void reward(int s, int a, double r);
  /// Same reward for every action.
  void reward_all(int s, double r);
  /// b0(s) = p.
  void start(int s, double p);

  /// Builds the matrices and runs Pomdp::validate(). The builder is left empty.
  Pomdp build();

 private:
  std::vector<std::string> states_, actions_, observations_;
  double discount_;
  std::vector<std::vector<Eigen::Triplet<double>>> t_, o_;
  Eigen::MatrixXd r_;
  Eigen::VectorXd start_;
};

/// Value as printed by C's printf("%f") (6 decimals) and read back. Some published generators
/// wrote their probabilities that way; reproducing it keeps our models equal to their files.
double printed_6_decimals(double p);

}  // namespace ppi::domains
