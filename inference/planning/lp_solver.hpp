#pragma once
// A small linear-programming interface for the planners (BPI's per-node LP),
// with a COIN-OR Clp backend (EPL-2.0, Debian package coinor-libclp-dev).
//
//   optimise  cᵀx   s.t.   row_lower ≤ A x ≤ row_upper,   col_lower ≤ x ≤ col_upper
//
// Infinite bounds are ±std::numeric_limits<double>::infinity() (kLpInfinity). Equality rows have
// row_lower == row_upper.
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace ppi {

inline constexpr double kLpInfinity = std::numeric_limits<double>::infinity();

enum class LpSense { maximize, minimize };

enum class LpStatus {
  optimal,     ///< an optimal solution was found (x, objective and duals are set)
  infeasible,  ///< the constraints have no solution
  unbounded,   ///< feasible, but the objective is unbounded in the optimisation direction
  failed,      ///< the backend stopped (iteration limit, numerical trouble); see message
};

std::string to_string(LpStatus s);

/// An LP built column by column and row by row.
struct LpProblem {
  LpSense sense = LpSense::maximize;
  std::vector<double> objective, col_lower, col_upper;  ///< one per column
  std::vector<double> row_lower, row_upper;             ///< one per row
  struct Entry {
    int row, col;
    double value;
  };
  std::vector<Entry> entries;  ///< A's non-zeros; repeated (row, col) pairs are summed

  /// Adds a column with objective coefficient `cost`; returns its index.
  int add_column(double cost, double lower = 0.0, double upper = kLpInfinity);
  /// Adds a row lower ≤ (its entries) ≤ upper; returns its index.
  int add_row(double lower, double upper);
  /// A(row, col) += value.
  void add_entry(int row, int col, double value) { entries.push_back({row, col, value}); }

  int num_columns() const { return static_cast<int>(objective.size()); }
  int num_rows() const { return static_cast<int>(row_lower.size()); }
  /// Throws std::invalid_argument naming the first problem: size mismatch, index out of range,
  /// NaN, lower > upper, or an infinite coefficient.
  void validate() const;
};

/// A column to append to a loaded problem (column generation).
struct LpColumn {
  double cost = 0.0, lower = 0.0, upper = kLpInfinity;
  std::vector<std::pair<int, double>> entries;  ///< (row, value)
};

struct LpSolution {
  LpStatus status = LpStatus::failed;
  double objective = 0.0;  ///< cᵀx in the problem's own sense
  Eigen::VectorXd x;       ///< primal solution (one per column)
  /// Shadow prices: row_duals[i] = ∂(optimal objective)/∂(bound of row i that is active), in the
  /// problem's own sense. For a maximisation, a binding "≤ upper" row has a non-negative dual.
  Eigen::VectorXd row_duals;
  Eigen::VectorXd reduced_costs;  ///< ∂(optimal objective)/∂(active column bound), same convention
  int iterations = 0;
  std::string message;  ///< backend status in words (always set; useful on failure)
  bool ok() const { return status == LpStatus::optimal; }
};

/// A backend. Instances are not shared between threads; each solve() is independent.
class LpSolver {
 public:
  virtual ~LpSolver() = default;
  /// Validates and solves; never throws for infeasible/unbounded (see status), throws
  /// std::invalid_argument for a malformed problem.
  virtual LpSolution solve(const LpProblem& problem) = 0;
  virtual std::string name() const = 0;

  /// A series of LPs that differ only in their row bounds (BPI: one LP per node, same matrix):
  /// load() the problem once, then solve_loaded() with each set of row bounds. Backends that can
  /// warm-start from the previous optimal basis do (Clp: dual simplex, the natural method after a
  /// bound change). The default keeps a copy and calls solve().
  virtual void load(const LpProblem& problem);
  /// Solves the loaded problem with row bounds replaced (sizes must equal num_rows()).
  virtual LpSolution solve_loaded(const std::vector<double>& row_lower, const std::vector<double>& row_upper);
  /// Appends columns to the loaded problem (column generation); they get the next indices. The next
  /// solve_loaded warm-starts from the current basis (Clp: primal simplex, the natural method after
  /// adding columns).
  virtual void add_loaded_columns(const std::vector<LpColumn>& columns);

 private:
  LpProblem loaded_;
};

/// COIN-OR Clp's simplex (dual simplex, then primal to classify a failure).
class ClpLpSolver : public LpSolver {
 public:
  struct Options {
    double primal_tolerance = 1e-9;
    double dual_tolerance = 1e-9;
    int max_iterations = 1000000;
    bool presolve = false;  ///< the BPI LPs are small and dense; presolve rarely pays
    /// Clp's automatic row and column scaling. The BPI LPs' coefficients are probabilities times
    /// values of one problem's reward scale; unscaled, a BPI sweep was faster on most problems
    /// measured for the same optimum ε (bench/bench_fsc measures both in one run;
    /// docs/results/cost.md).
    bool scaling = false;
  };
  ClpLpSolver();
  explicit ClpLpSolver(Options options);
  ~ClpLpSolver() override;
  LpSolution solve(const LpProblem& problem) override;
  std::string name() const override { return "clp"; }
  void load(const LpProblem& problem) override;
  LpSolution solve_loaded(const std::vector<double>& row_lower, const std::vector<double>& row_upper) override;
  void add_loaded_columns(const std::vector<LpColumn>& columns) override;

  struct Model;  ///< the loaded Clp model (defined in lp_solver.cpp; keeps Clp out of this header)

 private:
  Options options_;
  std::unique_ptr<Model> loaded_;
};

/// The backend named `backend` ("clp" is the only one built in); throws ppi::UsageError listing the
/// available names otherwise.
std::unique_ptr<LpSolver> make_lp_solver(const std::string& backend = "clp");

}  // namespace ppi
