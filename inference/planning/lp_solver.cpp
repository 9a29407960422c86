#include "inference/planning/lp_solver.hpp"

#include <fmt/format.h>

#include <ClpSimplex.hpp>
#include <CoinFinite.hpp>
#include <Eigen/SparseCore>
#include <cmath>
#include <stdexcept>

#include "runtime/diagnostic.hpp"

namespace ppi {
namespace {

double to_clp(double bound) {
  if (bound == kLpInfinity) return COIN_DBL_MAX;
  if (bound == -kLpInfinity) return -COIN_DBL_MAX;
  return bound;
}

std::string clp_status_text(const ClpSimplex& m) {
  switch (m.status()) {
    case 0:
      return "optimal";
    case 1:
      return "primal infeasible";
    case 2:
      return "dual infeasible (primal unbounded)";
    case 3:
      return fmt::format("stopped after {} iterations (limit {})", m.numberIterations(), m.maximumIterations());
    case 4:
      return "stopped on numerical difficulties";
    case 5:
      return "stopped by an event handler";
    default:
      return fmt::format("unknown status {}", m.status());
  }
}

}  // namespace

std::string to_string(LpStatus s) {
  switch (s) {
    case LpStatus::optimal:
      return "optimal";
    case LpStatus::infeasible:
      return "infeasible";
    case LpStatus::unbounded:
      return "unbounded";
    case LpStatus::failed:
      return "failed";
  }
  return "?";
}

int LpProblem::add_column(double cost, double lower, double upper) {
  objective.push_back(cost);
  col_lower.push_back(lower);
  col_upper.push_back(upper);
  return num_columns() - 1;
}

int LpProblem::add_row(double lower, double upper) {
  row_lower.push_back(lower);
  row_upper.push_back(upper);
  return num_rows() - 1;
}

void LpProblem::validate() const {
  const int n = num_columns(), m = num_rows();
  if (n == 0) throw std::invalid_argument("LP has no columns");
  if (col_lower.size() != objective.size() || col_upper.size() != objective.size())
    throw std::invalid_argument(fmt::format("LP has {} objective coefficients but {} lower and {} upper column bounds",
                                            n, col_lower.size(), col_upper.size()));
  if (row_upper.size() != row_lower.size())
    throw std::invalid_argument(fmt::format("LP has {} lower but {} upper row bounds", m, row_upper.size()));
  for (int j = 0; j < n; ++j) {
    const auto k = static_cast<std::size_t>(j);
    if (!std::isfinite(objective[k]))
      throw std::invalid_argument(fmt::format("LP column {} has objective {}", j, objective[k]));
    if (std::isnan(col_lower[k]) || std::isnan(col_upper[k]) || col_lower[k] > col_upper[k])
      throw std::invalid_argument(fmt::format("LP column {} has bounds [{}, {}]", j, col_lower[k], col_upper[k]));
  }
  for (int i = 0; i < m; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (std::isnan(row_lower[k]) || std::isnan(row_upper[k]) || row_lower[k] > row_upper[k])
      throw std::invalid_argument(fmt::format("LP row {} has bounds [{}, {}]", i, row_lower[k], row_upper[k]));
  }
  for (const Entry& e : entries) {
    if (e.row < 0 || e.row >= m || e.col < 0 || e.col >= n)
      throw std::invalid_argument(fmt::format("LP entry ({}, {}) is outside the {}x{} matrix", e.row, e.col, m, n));
    if (!std::isfinite(e.value))
      throw std::invalid_argument(fmt::format("LP entry ({}, {}) is {}", e.row, e.col, e.value));
  }
}

void LpSolver::load(const LpProblem& problem) {
  problem.validate();
  loaded_ = problem;
}

LpSolution LpSolver::solve_loaded(const std::vector<double>& row_lower, const std::vector<double>& row_upper) {
  if (static_cast<int>(row_lower.size()) != loaded_.num_rows() ||
      static_cast<int>(row_upper.size()) != loaded_.num_rows())
    throw std::invalid_argument(fmt::format("LP: {} and {} row bounds given for a loaded problem with {} rows",
                                            row_lower.size(), row_upper.size(), loaded_.num_rows()));
  loaded_.row_lower = row_lower;
  loaded_.row_upper = row_upper;
  return solve(loaded_);
}

void LpSolver::add_loaded_columns(const std::vector<LpColumn>& columns) {
  for (const LpColumn& c : columns) {
    const int j = loaded_.add_column(c.cost, c.lower, c.upper);
    for (const auto& [row, value] : c.entries) loaded_.add_entry(row, j, value);
  }
  loaded_.validate();
}

// The problem in Clp's column-major arrays, always as a minimisation (a maximisation is passed as
// min −cᵀx and its objective and duals are flipped back), plus the Clp model that last solved it.
struct ClpLpSolver::Model {
  int n = 0, m = 0;
  double flip = 1.0;
  std::vector<double> original_objective;
  std::vector<CoinBigIndex> starts;
  std::vector<int> index;
  std::vector<double> value, obj, cl, cu, rl, ru;
  ClpSimplex simplex;

  Model(const LpProblem& p, const Options& options) : n(p.num_columns()), m(p.num_rows()) {
    p.validate();
    flip = p.sense == LpSense::maximize ? -1.0 : 1.0;
    original_objective = p.objective;
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(p.entries.size());
    for (const auto& e : p.entries) triplets.emplace_back(e.row, e.col, e.value);
    Eigen::SparseMatrix<double, Eigen::ColMajor, int> A(m, n);
    A.setFromTriplets(triplets.begin(), triplets.end());
    A.makeCompressed();
    starts.assign(A.outerIndexPtr(), A.outerIndexPtr() + n + 1);
    index.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
    value.assign(A.valuePtr(), A.valuePtr() + A.nonZeros());
    obj.resize(static_cast<std::size_t>(n));
    cl.resize(obj.size());
    cu.resize(obj.size());
    for (std::size_t j = 0; j < obj.size(); ++j) {
      obj[j] = flip * p.objective[j];
      cl[j] = to_clp(p.col_lower[j]);
      cu[j] = to_clp(p.col_upper[j]);
    }
    set_row_bounds(p.row_lower, p.row_upper);
    load_into(simplex, obj, options);
  }

  void set_row_bounds(const std::vector<double>& lower, const std::vector<double>& upper) {
    rl.resize(lower.size());
    ru.resize(upper.size());
    for (std::size_t i = 0; i < rl.size(); ++i) {
      rl[i] = to_clp(lower[i]);
      ru[i] = to_clp(upper[i]);
    }
  }

  void load_into(ClpSimplex& model, const std::vector<double>& objective, const Options& options) const {
    model.setLogLevel(0);
    model.loadProblem(n, m, starts.data(), index.data(), value.data(), cl.data(), cu.data(), objective.data(),
                      rl.data(), ru.data());
    model.setOptimizationDirection(1.0);
    model.scaling(options.scaling ? 3 : 0);  // 3: Clp's automatic choice, its default
    model.setPrimalTolerance(options.primal_tolerance);
    model.setDualTolerance(options.dual_tolerance);
    model.setMaximumIterations(options.max_iterations);
  }

  bool columns_added = false;  // since the last solve: warm-start with the primal simplex

  void add_columns(const std::vector<LpColumn>& columns) {
    std::vector<double> lower, upper, cost, elements;
    std::vector<CoinBigIndex> col_starts{0};
    std::vector<int> rows;
    for (const LpColumn& c : columns) {
      if (!std::isfinite(c.cost) || std::isnan(c.lower) || std::isnan(c.upper) || c.lower > c.upper)
        throw std::invalid_argument(
            fmt::format("LP: new column {} has cost {} and bounds [{}, {}]", n, c.cost, c.lower, c.upper));
      for (const auto& [row, v] : c.entries) {
        if (row < 0 || row >= m || !std::isfinite(v))
          throw std::invalid_argument(fmt::format("LP: new column {} has entry {} in row {}", n, v, row));
        rows.push_back(row);
        elements.push_back(v);
        index.push_back(row);
        value.push_back(v);
      }
      col_starts.push_back(static_cast<CoinBigIndex>(rows.size()));
      starts.push_back(static_cast<CoinBigIndex>(index.size()));
      lower.push_back(to_clp(c.lower));
      upper.push_back(to_clp(c.upper));
      cost.push_back(flip * c.cost);
      original_objective.push_back(c.cost);
      obj.push_back(flip * c.cost);
      cl.push_back(lower.back());
      cu.push_back(upper.back());
      ++n;
    }
    simplex.addColumns(static_cast<int>(columns.size()), lower.data(), upper.data(), cost.data(), col_starts.data(),
                       rows.data(), elements.data());
    columns_added = true;
  }

  // Runs the simplex on `simplex` (warm when it already holds a basis) and reads the answer.
  LpSolution run(const Options& options, bool primal_first = false) {
    LpSolution out;
    if (primal_first)
      simplex.primal();
    else if (options.presolve)
      simplex.initialSolve();
    else
      simplex.dual();
    columns_added = false;
    out.iterations = simplex.numberIterations();
    if (simplex.status() != 0 && !simplex.isProvenPrimalInfeasible() && !simplex.isProvenDualInfeasible()) {
      // The dual simplex gave up: let the primal simplex have a go before declaring failure.
      simplex.primal();
      out.iterations += simplex.numberIterations();
    }
    out.message = clp_status_text(simplex);
    if (simplex.isProvenOptimal()) {
      out.status = LpStatus::optimal;
      out.x = Eigen::Map<const Eigen::VectorXd>(simplex.primalColumnSolution(), n);
      out.row_duals = flip * Eigen::Map<const Eigen::VectorXd>(simplex.dualRowSolution(), m);
      out.reduced_costs = flip * Eigen::Map<const Eigen::VectorXd>(simplex.dualColumnSolution(), n);
      out.objective = 0;
      for (int j = 0; j < n; ++j) out.objective += original_objective[static_cast<std::size_t>(j)] * out.x[j];
    } else if (simplex.isProvenPrimalInfeasible()) {
      out.status = LpStatus::infeasible;
    } else if (simplex.isProvenDualInfeasible()) {
      // Dual infeasible means unbounded only if the constraints can be met: check with cost 0.
      ClpSimplex feasibility;
      load_into(feasibility, std::vector<double>(obj.size(), 0.0), options);
      feasibility.primal();
      if (feasibility.isProvenOptimal()) {
        out.status = LpStatus::unbounded;
        out.message = fmt::format("the objective is unbounded (it can {} without limit)", flip < 0 ? "grow" : "fall");
      } else {
        out.status = LpStatus::infeasible;
        out.message = "primal infeasible (and dual infeasible)";
      }
    } else {
      out.status = LpStatus::failed;
    }
    return out;
  }
};

ClpLpSolver::ClpLpSolver() = default;
ClpLpSolver::ClpLpSolver(Options options) : options_(options) {}
ClpLpSolver::~ClpLpSolver() = default;

LpSolution ClpLpSolver::solve(const LpProblem& p) {
  Model model(p, options_);
  return model.run(options_);
}

void ClpLpSolver::load(const LpProblem& problem) { loaded_ = std::make_unique<Model>(problem, options_); }

LpSolution ClpLpSolver::solve_loaded(const std::vector<double>& row_lower, const std::vector<double>& row_upper) {
  if (!loaded_) throw std::logic_error("ClpLpSolver::solve_loaded called before load");
  Model& model = *loaded_;
  if (static_cast<int>(row_lower.size()) != model.m || static_cast<int>(row_upper.size()) != model.m)
    throw std::invalid_argument(fmt::format("LP: {} and {} row bounds given for a loaded problem with {} rows",
                                            row_lower.size(), row_upper.size(), model.m));
  for (int i = 0; i < model.m; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (std::isnan(row_lower[k]) || std::isnan(row_upper[k]) || row_lower[k] > row_upper[k])
      throw std::invalid_argument(fmt::format("LP row {} has bounds [{}, {}]", i, row_lower[k], row_upper[k]));
  }
  const std::vector<double> old_lower = model.rl, old_upper = model.ru;
  model.set_row_bounds(row_lower, row_upper);
  const bool same_bounds = old_lower == model.rl && old_upper == model.ru;
  for (int i = 0; i < model.m; ++i)
    model.simplex.setRowBounds(i, model.rl[static_cast<std::size_t>(i)], model.ru[static_cast<std::size_t>(i)]);
  // New columns keep the basis primal feasible (they enter at 0): primal simplex. New row bounds
  // keep it dual feasible: dual simplex.
  LpSolution out = model.run(options_, model.columns_added && same_bounds);
  if (out.status == LpStatus::failed) {
    // A warm start can inherit numerical trouble: retry once from scratch.
    model.simplex = ClpSimplex();
    model.load_into(model.simplex, model.obj, options_);
    out = model.run(options_);
  }
  return out;
}

void ClpLpSolver::add_loaded_columns(const std::vector<LpColumn>& columns) {
  if (!loaded_) throw std::logic_error("ClpLpSolver::add_loaded_columns called before load");
  loaded_->add_columns(columns);
}

std::unique_ptr<LpSolver> make_lp_solver(const std::string& backend) {
  if (backend == "clp") return std::make_unique<ClpLpSolver>();
  throw UsageError(fmt::format("unknown LP solver '{}' (available: clp)", backend));
}

}  // namespace ppi
