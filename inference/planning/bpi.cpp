#include "inference/planning/bpi.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <stdexcept>

#include "runtime/belief.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi {
namespace {

constexpr double kZeroAction = 1e-12;  // c_a at or below this counts as "action not taken"

double value_scale(const Pomdp& pomdp) {
  const double rmax = pomdp.R.size() ? pomdp.R.cwiseAbs().maxCoeff() : 0.0;
  return (rmax > 0 ? rmax : 1.0) / (1.0 - pomdp.discount);
}

// Layout of LP(n): columns ε, c_a (a < A), then the c_{a,o,n'} columns present (all of them for the
// full LP, a growing pool under column generation), listed in `cols` as flat (a·Z + o)·N + n'.
// Rows: |S| value rows, Σ_a c_a = 1, then one consistency row per (a, o).
struct LpLayout {
  int S, A, Z, N;
  int eps() const { return 0; }
  int ca(int a) const { return 1 + a; }
  int first_caon() const { return 1 + A; }
  int value_row(int s) const { return s; }
  int simplex_row() const { return S; }
  int consistency_row(int ao) const { return S + 1 + ao; }
};

// The column c_{a,o,n'} (flat index j = (a·Z + o)·N + n'):
// −γ G(s, j) in every value row, +1 in its consistency row.
LpColumn caon_column(const BpiBackupTerms& terms, const LpLayout& L, double gamma, int j) {
  LpColumn c;
  for (int s = 0; s < L.S; ++s) {
    const double g = terms.G(s, j);
    if (g != 0.0) c.entries.emplace_back(L.value_row(s), -gamma * g);
  }
  c.entries.emplace_back(L.consistency_row(j / L.N), 1.0);
  return c;
}

// LP(n) with the c_{a,o,n'} columns `cols` and value rows' right-hand side −V(n, s) from `node_values`:
//   ε − Σ_a R(s,a) c_a − γ Σ_{j ∈ cols} G(s, j) c_j ≤ −V(n,s);  Σ_a c_a = 1;  Σ_{j ∈ (a,o)} c_j − c_a = 0.
LpProblem build_node_lp(const Pomdp& pomdp, const BpiBackupTerms& terms, const LpLayout& L,
                        const Eigen::VectorXd& node_values, const std::vector<int>& cols) {
  LpProblem lp;
  lp.sense = LpSense::maximize;
  lp.add_column(1.0, -kLpInfinity, kLpInfinity);  // ε is free
  for (int a = 0; a < L.A; ++a) lp.add_column(0.0);
  for (int s = 0; s < L.S; ++s) lp.add_row(-kLpInfinity, -node_values[s]);
  lp.add_row(1.0, 1.0);
  for (int ao = 0; ao < L.A * L.Z; ++ao) lp.add_row(0.0, 0.0);
  for (int s = 0; s < L.S; ++s) {
    lp.add_entry(L.value_row(s), L.eps(), 1.0);
    for (int a = 0; a < L.A; ++a)
      if (pomdp.R(s, a) != 0.0) lp.add_entry(L.value_row(s), L.ca(a), -pomdp.R(s, a));
  }
  for (int a = 0; a < L.A; ++a) {
    lp.add_entry(L.simplex_row(), L.ca(a), 1.0);
    for (int o = 0; o < L.Z; ++o) lp.add_entry(L.consistency_row(a * L.Z + o), L.ca(a), -1.0);
  }
  for (int j : cols) {
    const LpColumn c = caon_column(terms, L, pomdp.discount, j);
    const int col = lp.add_column(0.0);
    for (const auto& [row, v] : c.entries) lp.add_entry(row, col, v);
  }
  return lp;
}

// The columns c_{a,o,n'} a node uses: (a, o, n') with ψ(a|n) > 0 and η(n'|n,a,o) > 0, in column
// order, stopping after `limit` + 1 of them (enough to tell that there are more than `limit`).
std::vector<int> node_support(const Fsc& fsc, const LpLayout& L, int node, std::size_t limit = std::numeric_limits<std::size_t>::max()) {
  std::vector<int> out;
  for (int a = 0; a < L.A; ++a) {
    if (!(fsc.psi()(node, a) > 0)) continue;
    for (int o = 0; o < L.Z; ++o)
      for (int m = 0; m < L.N; ++m)
        if (fsc.eta(node, a, o, m) > 0) {
          out.push_back(((a * L.Z + o) * L.N) + m);
          if (out.size() > limit) return out;
        }
  }
  return out;
}

// A basic solution of LP(n) has at most one positive variable per row.
std::size_t basic_solution_size(const LpLayout& L) { return static_cast<std::size_t>(L.S + 1 + L.A * L.Z); }

// The support that seeds node n's pool: all of it (always), or all of it when it is no larger
// than a basic solution (sparse); empty otherwise.
std::vector<int> pool_seed_columns(PoolSeed seed, const Fsc& fsc, const LpLayout& L, int node) {
  if (seed == PoolSeed::always) return node_support(fsc, L, node);
  std::vector<int> support = node_support(fsc, L, node, basic_solution_size(L));
  if (support.size() > basic_solution_size(L)) support.clear();
  return support;
}

std::vector<int> all_columns(const LpLayout& L) {
  std::vector<int> cols(static_cast<std::size_t>(L.A * L.Z * L.N));
  for (std::size_t j = 0; j < cols.size(); ++j) cols[j] = static_cast<int>(j);
  return cols;
}

// Reads (ψ, η, tangent belief) of node `node` from an optimal LP solution with columns `cols`.
NodeImprovement read_solution(const LpSolution& sol, const LpLayout& L, const std::vector<int>& cols, const Fsc& fsc,
                              int node) {
  NodeImprovement out;
  out.status = sol.status;
  if (!sol.ok()) return out;
  out.epsilon = sol.x[L.eps()];
  out.psi.resize(L.A);
  for (int a = 0; a < L.A; ++a) {
    const double c = sol.x[L.ca(a)];
    out.psi[a] = c > kZeroAction ? c : 0.0;
  }
  out.psi /= out.psi.sum();  // Σ c_a = 1 holds, so the sum is positive
  Eigen::MatrixXd caon = Eigen::MatrixXd::Zero(L.A * L.Z, L.N);
  for (std::size_t k = 0; k < cols.size(); ++k)
    caon(cols[k] / L.N, cols[k] % L.N) = std::max(0.0, sol.x[L.first_caon() + static_cast<Eigen::Index>(k)]);
  out.eta.resize(L.A * L.Z, L.N);
  for (int a = 0; a < L.A; ++a)
    for (int o = 0; o < L.Z; ++o) {
      const int ao = a * L.Z + o;
      const double sum = caon.row(ao).sum();
      if (out.psi[a] > 0 && sum > 0)
        out.eta.row(ao) = caon.row(ao) / sum;
      else
        out.eta.row(ao) = fsc.eta(a, o).row(node);  // action not taken: keep the old row
    }
  out.tangent_belief.resize(L.S);
  for (int s = 0; s < L.S; ++s) out.tangent_belief[s] = std::max(0.0, sol.row_duals[L.value_row(s)]);
  const double z = out.tangent_belief.sum();
  if (z > 0)
    out.tangent_belief /= z;
  else
    out.tangent_belief.setConstant(1.0 / L.S);
  return out;
}

// Solves LP(node) by column generation over a pool shared by the nodes of a sweep (the LP matrix is
// the same for every node; only the right-hand side differs). The node's current support is added
// first where PoolSeed allows, so the LP starts from a pool that reproduces the node (ε ≥ 0). Then, while some c_{a,o,n'}
// outside the pool has reduced cost γ yᵀG(·,j) − μ_{a,o} > price_tol (y, μ: duals of the value and consistency rows),
// the best such column of every (a, o) enters and the primal simplex resumes. When no column prices
// out, the pool optimum is the optimum of the full LP.
class ColumnPool {
 public:
  ColumnPool(const Pomdp& pomdp, const BpiBackupTerms& terms, const LpLayout& L, LpSolver& solver,
             const Eigen::MatrixXd& V, double price_tol, PoolSeed seed)
      : pomdp_(pomdp),
        terms_(terms),
        L_(L),
        solver_(solver),
        price_tol_(price_tol),
        seed_(seed),
        in_pool_(static_cast<std::size_t>(L.A * L.Z * L.N), 0) {
    // Seed: for every (a, o), the best successor at the uniform belief.
    const Eigen::RowVectorXd score = Eigen::RowVectorXd::Ones(L.S) * terms.G;
    for (int ao = 0; ao < L.A * L.Z; ++ao) {
      Eigen::Index best = 0;
      score.segment(static_cast<Eigen::Index>(ao) * L.N, L.N).maxCoeff(&best);
      mark(ao * L.N + static_cast<int>(best));
    }
    lp_ = build_node_lp(pomdp, terms, L, V.row(0).transpose(), cols_);
    upper_ = lp_.row_upper;
    solver_.load(lp_);
  }

  const std::vector<int>& columns() const { return cols_; }
  int rounds() const { return rounds_; }

  LpSolution solve(const Fsc& fsc, const Eigen::MatrixXd& V, int node) {
    std::vector<LpColumn> fresh;
    for (int j : pool_seed_columns(seed_, fsc, L_, node)) add(j, fresh);
    if (!fresh.empty()) solver_.add_loaded_columns(fresh);
    for (int s = 0; s < L_.S; ++s) upper_[static_cast<std::size_t>(L_.value_row(s))] = -V(node, s);
    LpSolution sol = solver_.solve_loaded(lp_.row_lower, upper_);
    while (sol.ok()) {
      ++rounds_;
      const Eigen::RowVectorXd y = sol.row_duals.head(L_.S).transpose();
      const Eigen::RowVectorXd price = pomdp_.discount * (y * terms_.G);
      fresh.clear();
      for (int ao = 0; ao < L_.A * L_.Z; ++ao) {
        Eigen::Index best = 0;
        const double top = price.segment(static_cast<Eigen::Index>(ao) * L_.N, L_.N).maxCoeff(&best);
        const int j = ao * L_.N + static_cast<int>(best);
        if (top - sol.row_duals[L_.consistency_row(ao)] > price_tol_ && !in_pool_[static_cast<std::size_t>(j)])
          add(j, fresh);
      }
      if (fresh.empty()) break;
      solver_.add_loaded_columns(fresh);
      sol = solver_.solve_loaded(lp_.row_lower, upper_);
    }
    return sol;
  }

 private:
  void mark(int j) {
    in_pool_[static_cast<std::size_t>(j)] = 1;
    cols_.push_back(j);
  }
  void add(int j, std::vector<LpColumn>& fresh) {
    if (in_pool_[static_cast<std::size_t>(j)]) return;
    mark(j);
    fresh.push_back(caon_column(terms_, L_, pomdp_.discount, j));
  }

  const Pomdp& pomdp_;
  const BpiBackupTerms& terms_;
  LpLayout L_;
  LpSolver& solver_;
  double price_tol_;
  PoolSeed seed_;
  std::vector<char> in_pool_;
  std::vector<int> cols_;
  LpProblem lp_;
  std::vector<double> upper_;
  int rounds_ = 0;
};

// The one-step backup of a node (ψ, η rows) against V (through G): Σ_a ψ_a [R(·,a) + γ Σ_o G_ao η_ao].
Eigen::VectorXd node_backup(const Pomdp& pomdp, const BpiBackupTerms& terms, const Eigen::VectorXd& psi,
                            const Eigen::MatrixXd& eta, int Z) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(pomdp.num_states());
  for (int a = 0; a < pomdp.num_actions(); ++a) {
    if (psi[a] == 0.0) continue;
    Eigen::VectorXd q = pomdp.R.col(a);
    for (int o = 0; o < Z; ++o) q += pomdp.discount * (terms.block(a, o) * eta.row(a * Z + o).transpose());
    out += psi[a] * q;
  }
  return out;
}

// A deterministic node proposed by a point backup at some belief.
struct Candidate {
  double gain = 0;
  int action = 0;
  std::vector<int> next;  // per observation
  Eigen::VectorXd alpha;  // its value vector against the current V
};

Candidate point_backup(const Pomdp& pomdp, const BpiBackupTerms& terms, const Eigen::VectorXd& b) {
  const int A = pomdp.num_actions(), Z = pomdp.num_observations();
  Candidate best;
  best.gain = -std::numeric_limits<double>::infinity();
  std::vector<int> next(static_cast<std::size_t>(Z));
  for (int a = 0; a < A; ++a) {
    double v = b.dot(pomdp.R.col(a));
    for (int o = 0; o < Z; ++o) {
      Eigen::Index m = 0;
      v += pomdp.discount * (b.transpose() * terms.block(a, o)).maxCoeff(&m);
      next[static_cast<std::size_t>(o)] = static_cast<int>(m);
    }
    if (v > best.gain) {
      best.gain = v;
      best.action = a;
      best.next = next;
    }
  }
  best.alpha = pomdp.R.col(best.action);
  for (int o = 0; o < Z; ++o)
    best.alpha += pomdp.discount * terms.block(best.action, o).col(best.next[static_cast<std::size_t>(o)]);
  return best;  // gain holds the backed-up value at b; the caller subtracts the current value
}

// The escape step: candidate nodes from point backups at the tangent beliefs and one step beyond.
std::vector<Candidate> escape_candidates(const Pomdp& pomdp, const Eigen::MatrixXd& V,
                                         const std::vector<Eigen::VectorXd>& seeds, double tol) {
  const int A = pomdp.num_actions(), Z = pomdp.num_observations();
  std::vector<Eigen::VectorXd> beliefs;
  auto add_belief = [&](const Eigen::VectorXd& b) {
    for (const auto& x : beliefs)
      if ((x - b).lpNorm<1>() < 1e-9) return;
    beliefs.push_back(b);
  };
  for (const auto& b : seeds) {
    add_belief(b);
    const Belief belief(b);
    for (int a = 0; a < A; ++a)
      for (int o = 0; o < Z; ++o)
        if (belief.observation_probability(pomdp, a, o) > 1e-12) add_belief(belief.update(pomdp, a, o).probabilities());
  }
  const BpiBackupTerms terms = BpiBackupTerms::compute(pomdp, V);
  std::vector<Candidate> out;
  std::set<std::vector<int>> seen;
  for (const auto& b : beliefs) {
    Candidate c = point_backup(pomdp, terms, b);
    c.gain -= (V * b).maxCoeff();
    if (!(c.gain > tol)) continue;
    std::vector<int> key = c.next;
    key.push_back(c.action);
    if (!seen.insert(key).second) {
      for (auto& x : out)  // keep the largest gain seen for this node
        if (x.action == c.action && x.next == c.next) x.gain = std::max(x.gain, c.gain);
      continue;
    }
    out.push_back(std::move(c));
  }
  std::stable_sort(out.begin(), out.end(), [](const Candidate& x, const Candidate& y) { return x.gain > y.gain; });
  return out;
}

}  // namespace

const char* to_string(PoolSeed s) {
  switch (s) {
    case PoolSeed::sparse: return "sparse";
    case PoolSeed::always: return "always";
  }
  return "?";
}

const std::vector<std::string>& pool_seed_names() {
  static const std::vector<std::string> names = {"sparse", "always"};
  return names;
}

PoolSeed parse_pool_seed(std::string_view name) {
  if (name == "sparse") return PoolSeed::sparse;
  if (name == "always") return PoolSeed::always;
  throw UsageError(fmt::format("unknown pool seed '{}' (choose sparse or always)", name));
}

std::vector<double> BpiResult::value_trace() const {
  std::vector<double> out{initial_value};
  for (const auto& it : trace) out.push_back(it.value);
  return out;
}

BpiBackupTerms BpiBackupTerms::compute(const Pomdp& pomdp, const Eigen::MatrixXd& V) {
  const int S = pomdp.num_states(), A = pomdp.num_actions(), Z = pomdp.num_observations();
  const int N = static_cast<int>(V.rows());
  if (V.cols() != S) throw std::invalid_argument(fmt::format("V has {} columns, the POMDP {} states", V.cols(), S));
  BpiBackupTerms t;
  t.nodes = N;
  t.observations = Z;
  t.G.resize(S, static_cast<Eigen::Index>(A) * Z * N);
  const Eigen::MatrixXd Vt = V.transpose();  // S×N
  Eigen::MatrixXd X(S, N);
  for (int a = 0; a < A; ++a)
    for (int o = 0; o < Z; ++o) {
      const Eigen::VectorXd obs = pomdp.O[static_cast<std::size_t>(a)].col(o);
      X.noalias() = obs.asDiagonal() * Vt;  // X(s', n') = Ω[a](s',o) V(n',s')
      t.G.middleCols((static_cast<Eigen::Index>(a) * Z + o) * N, N).noalias() =
          pomdp.T[static_cast<std::size_t>(a)] * X;
    }
  return t;
}

NodeImprovement improve_node(const Pomdp& pomdp, const Fsc& fsc, const Eigen::MatrixXd& V, int node, LpSolver& solver) {
  fsc.check_shape(pomdp.num_actions(), pomdp.num_observations());
  if (node < 0 || node >= fsc.num_nodes())
    throw std::invalid_argument(fmt::format("node {} is outside [0, {})", node, fsc.num_nodes()));
  if (V.rows() != fsc.num_nodes() || V.cols() != pomdp.num_states())
    throw std::invalid_argument(
        fmt::format("V is {}x{}, expected {}x{}", V.rows(), V.cols(), fsc.num_nodes(), pomdp.num_states()));
  const LpLayout L{pomdp.num_states(), pomdp.num_actions(), pomdp.num_observations(), fsc.num_nodes()};
  const BpiBackupTerms terms = BpiBackupTerms::compute(pomdp, V);
  const std::vector<int> cols = all_columns(L);
  const LpProblem lp = build_node_lp(pomdp, terms, L, V.row(node).transpose(), cols);
  return read_solution(solver.solve(lp), L, cols, fsc, node);
}

BpiResult bounded_policy_iteration(const Pomdp& pomdp, Fsc initial, const BpiOptions& options, LpSolver* solver) {
  using Clock = std::chrono::steady_clock;
  if (options.iterations < 0) throw std::invalid_argument("BPI needs a non-negative iteration count");
  initial.check_shape(pomdp.num_actions(), pomdp.num_observations());
  initial.validate();
  std::unique_ptr<LpSolver> own;
  if (!solver) {
    own = make_lp_solver("clp");
    solver = own.get();
  }
  const int S = pomdp.num_states(), A = pomdp.num_actions(), Z = pomdp.num_observations();
  const double scale = value_scale(pomdp);
  const double improve_tol = options.improvement_tolerance * scale;
  const double escape_tol = options.escape_threshold * scale;

  BpiResult out;
  out.fsc = std::move(initial);
  FscEvaluationOptions eval = options.evaluation;
  out.V = evaluate_fsc(out.fsc, pomdp, eval).V;
  out.initial_value = fsc_start_value(out.fsc, pomdp, out.V);

  auto reselect_start = [&]() {
    if (!options.reselect_start) return false;
    const Eigen::VectorXd at_b0 = out.V * pomdp.start;
    Eigen::Index best = 0;
    const double best_value = at_b0.maxCoeff(&best);
    if (best_value > out.fsc.start().dot(at_b0) + improve_tol) {
      out.fsc.start().setZero();
      out.fsc.start()[best] = 1.0;
      return true;
    }
    return false;
  };
  reselect_start();

  for (int iter = 1; iter <= options.iterations; ++iter) {
    const auto t0 = Clock::now();
    const int N = out.fsc.num_nodes();
    const LpLayout L{S, A, Z, N};
    const BpiBackupTerms terms = BpiBackupTerms::compute(pomdp, out.V);
    std::unique_ptr<ColumnPool> pool;
    std::vector<int> full_cols;
    LpProblem full_lp;
    std::vector<double> upper;
    bool pool_per_node = false;
    if (options.column_generation) {
      if (N > options.shared_pool_max_nodes)
        for (int n = 0; n < N && !pool_per_node; ++n)
          pool_per_node = !pool_seed_columns(options.pool_seed, out.fsc, L, n).empty();
      pool = std::make_unique<ColumnPool>(pomdp, terms, L, *solver, out.V, options.pricing_tolerance, options.pool_seed);
    } else {
      full_cols = all_columns(L);
      full_lp = build_node_lp(pomdp, terms, L, out.V.row(0).transpose(), full_cols);
      solver->load(full_lp);
      upper = full_lp.row_upper;
    }

    BpiIteration rec;
    rec.iteration = iter;
    rec.max_improvement = -std::numeric_limits<double>::infinity();
    Fsc next = out.fsc;
    std::vector<Eigen::VectorXd> tangents;
    for (int n = 0; n < N; ++n) {
      LpSolution sol;
      if (pool) {
        if (n > 0 && pool_per_node)
          pool = std::make_unique<ColumnPool>(pomdp, terms, L, *solver, out.V, options.pricing_tolerance, options.pool_seed);
        sol = pool->solve(out.fsc, out.V, n);
      } else {
        for (int s = 0; s < S; ++s) upper[static_cast<std::size_t>(L.value_row(s))] = -out.V(n, s);
        sol = solver->solve_loaded(full_lp.row_lower, upper);
      }
      std::vector<int> cold_cols;
      if (!sol.ok()) {
        // LP(n) is bounded and feasible (ε ≤ min over s of a convex combination, c = the node's own
        // (ψ, η) meets every row), so a failure is the simplex's numerics, seen on sampled models with
        // a warm basis or a column pool: solve the full LP again, from scratch (solve() is cold).
        cold_cols = all_columns(L);
        sol = solver->solve(build_node_lp(pomdp, terms, L, out.V.row(n).transpose(), cold_cols));
        ++rec.lp_retries;
        // Still no answer: the node keeps its (ψ, η) this sweep, which BPI allows (it only improves).
        if (!sol.ok()) {
          ++rec.lp_failures;
          continue;
        }
      }
      const NodeImprovement imp = read_solution(sol, L, !cold_cols.empty() ? cold_cols : pool ? pool->columns() : full_cols, out.fsc, n);
      rec.max_improvement = std::max(rec.max_improvement, imp.epsilon);
      tangents.push_back(imp.tangent_belief);
      if (!(imp.epsilon > improve_tol)) continue;
      // Accept only what the rounded (ψ, η) achieve against V_old, so monotonicity is exact.
      const Eigen::VectorXd backup = node_backup(pomdp, terms, imp.psi, imp.eta, Z);
      if (!((backup - out.V.row(n).transpose()).minCoeff() > improve_tol)) continue;
      next.psi().row(n) = imp.psi.transpose();
      for (int a = 0; a < A; ++a)
        for (int o = 0; o < Z; ++o) next.eta(a, o).row(n) = imp.eta.row(a * Z + o);
      ++rec.improved_nodes;
    }
    bool changed = rec.improved_nodes > 0;
    if (changed) {
      out.fsc = std::move(next);
      const bool needs_values = options.evaluate_last_sweep || iter < options.iterations || options.reselect_start ||
                                out.fsc.num_nodes() < options.max_nodes;
      if (needs_values) {
        eval.warm_start = out.V;
        out.V = evaluate_fsc(out.fsc, pomdp, eval).V;
      } else {
        out.evaluated = false;
      }
    }

    if (rec.max_improvement <= escape_tol && out.fsc.num_nodes() < options.max_nodes) {
      std::vector<Eigen::VectorXd> seeds = tangents;
      if (options.escape_from_start_belief) seeds.push_back(pomdp.start);
      const std::vector<Candidate> cands = escape_candidates(pomdp, out.V, seeds, improve_tol);
      const int room = options.max_nodes - out.fsc.num_nodes();
      const int limit = options.max_new_nodes_per_escape > 0 ? std::min(room, options.max_new_nodes_per_escape) : room;
      Eigen::MatrixXd warm = out.V;
      for (const Candidate& c : cands) {
        if (rec.added_nodes >= limit) break;
        const int M = out.fsc.num_nodes();
        Eigen::VectorXd psi = Eigen::VectorXd::Zero(A);
        psi[c.action] = 1.0;
        Eigen::MatrixXd eta = Eigen::MatrixXd::Zero(A * Z, M + 1);
        for (int a = 0; a < A; ++a)
          for (int o = 0; o < Z; ++o) eta(a * Z + o, c.next[static_cast<std::size_t>(o)]) = 1.0;
        out.fsc.add_node(psi, eta);
        warm.conservativeResize(M + 1, Eigen::NoChange);
        warm.row(M) = c.alpha.transpose();
        ++rec.added_nodes;
      }
      if (rec.added_nodes > 0) {
        eval.warm_start = warm;
        out.V = evaluate_fsc(out.fsc, pomdp, eval).V;
        changed = true;
      }
    }
    if (reselect_start()) changed = true;

    rec.lp_columns = pool ? static_cast<int>(pool->columns().size()) : static_cast<int>(full_cols.size());
    rec.nodes = out.fsc.num_nodes();
    rec.value = out.evaluated ? fsc_start_value(out.fsc, pomdp, out.V) : std::numeric_limits<double>::quiet_NaN();
    rec.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    out.trace.push_back(rec);
    if (!changed && rec.lp_failures == 0) {
      out.converged = true;
      if (options.stop_when_converged) break;
    }
  }
  return out;
}

}  // namespace ppi
