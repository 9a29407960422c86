#pragma once
// Bounded Policy Iteration (Poupart & Boutilier, "Bounded Finite State Controllers", NIPS 2003).
//
// One iteration: evaluate V exactly (fsc_evaluation.hpp); for every node n, solve
//   maximise ε  over ε, c_a ≥ 0, c_{a,o,n'} ≥ 0
//   s.t. ∀s: V(n,s) + ε ≤ Σ_a [c_a R̄(s,a) + γ Σ_{s'} T[a](s,s') Σ_o Ω[a](s',o) Σ_{n'} c_{a,o,n'} V(n',s')]
//        Σ_a c_a = 1;   ∀a,o: Σ_{n'} c_{a,o,n'} = c_a
// against the same V, and where ε > tolerance replace ψ(·|n) ← c, η(·|n,a,o) ← c_{a,o,·}/c_a
// (keeping the old η where c_a ≈ 0); then re-evaluate.
//
// Guarantee: V_new(n,s) ≥ V_old(n,s) for every node and state (each accepted node's backup is checked
// against V_old exactly after rounding, not just trusted from the LP), so the value at b0 never
// decreases. The node count never exceeds max(initial nodes, max_nodes).
//
// Escape from local optima (Poupart & Boutilier §4.2; optional, off unless max_nodes > nodes): when
// a sweep's largest ε is below escape_threshold, the duals of each node's |S| value rows form its
// tangent belief b (they sum to 1). From every tangent belief and every belief one step away from it,
// b_{a,o}, a one-step lookahead (point backup on the current V) builds the best deterministic node
// (a*, n*_o); nodes that beat max_n V(n)·b' there are added, best gain first, up to max_nodes.
// New nodes are appended at the end; nobody points to them yet, so old values are unchanged.
//
// Does not: prune dominated nodes, or optimise the start distribution beyond picking the best node
// at b0 (reselect_start).
#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "inference/planning/fsc_evaluation.hpp"
#include "inference/planning/lp_solver.hpp"
#include "runtime/fsc.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

/// Which of a node's own columns c_{a,o,n'} its LP's column pool starts with, besides every (a, o)'s
/// best successor at the uniform belief. Either way column generation ends at the full LP's optimum;
/// they differ in time, and where the optimum is not unique, in which optimal (ψ, η) it returns.
enum class PoolSeed {
  /// The node's support when it is no larger than a basic solution of its LP (|S| + 1 + |A||Z|
  /// columns), as deterministic nodes and BPI's own nodes are; none for a denser node. A controller
  /// drawn from a Dirichlet posterior has every successor positive, and seeding all A·Z·N of its
  /// columns would turn column generation back into the full LP.
  sparse,
  always,  ///< the node's whole support, however dense
};

/// "sparse" | "always".
const char* to_string(PoolSeed s);
/// The names of to_string, in enum order.
const std::vector<std::string>& pool_seed_names();
/// Parses a name of pool_seed_names(); throws ppi::UsageError naming the choices otherwise.
PoolSeed parse_pool_seed(std::string_view name);

struct BpiOptions {
  int iterations = 1;                    ///< improvement sweeps (the paper: one per sampled model)
  int max_nodes = 0;                     ///< node cap for the escape step; ≤ the current count disables node addition
  double improvement_tolerance = 1e-9;   ///< a node changes only when ε > this·scale (scale = max|R|/(1−γ))
  double escape_threshold = 1e-6;        ///< escape when the sweep's largest ε ≤ this·scale
  int max_new_nodes_per_escape = 1;      ///< nodes added per escape, best gain first (0: as many as the cap allows)
  bool escape_from_start_belief = true;  ///< also look ahead from b0 and its successors when escaping
  bool reselect_start = true;            ///< p0 ← the best node at b0 when it beats the current start
  bool stop_when_converged = true;       ///< stop early when a sweep changes nothing and adds nothing
  /// Solve each node's LP by column generation over a pool of c_{a,o,n'} columns shared by the sweep
  /// (same optimum as the full LP, far fewer columns on large problems); false: the full LP.
  bool column_generation = true;
  double pricing_tolerance = 1e-9;  ///< a column enters when its reduced cost exceeds this
  /// Column generation keeps one pool for the whole sweep (what one node's LP brings in helps the
  /// next) while the controller has at most this many nodes; above it every node's LP starts from
  /// its own pool. A shared pool grows with N, and every simplex iteration prices all of it: one
  /// sweep over hallway's 150-node policy graph takes about 4× longer shared than per node.
  /// Dense nodes that bring no columns of their own (PoolSeed::sparse) share one pool at any size:
  /// it then holds only the columns that priced in.
  int shared_pool_max_nodes = 64;
  PoolSeed pool_seed = PoolSeed::sparse;
  /// Evaluate the controller the last sweep produced. false: where the last sweep changed the
  /// controller, the result's V stay those of the controller before it and `evaluated` is false (for
  /// callers that need only the controller; its value is evaluate_fsc with those V as warm start).
  /// The escape step and start reselection need the new values: with either enabled it is ignored.
  bool evaluate_last_sweep = true;
  FscEvaluationOptions evaluation;
};

/// One sweep of the trace.
struct BpiIteration {
  int iteration = 0;           ///< 1-based
  int nodes = 0;               ///< node count after the sweep
  int improved_nodes = 0;      ///< nodes whose (ψ, η) were replaced
  int added_nodes = 0;         ///< nodes added by the escape step
  double max_improvement = 0;  ///< largest LP optimum ε over the nodes
  double value = 0;            ///< V(π|M) after the sweep (fsc_start_value)
  double seconds = 0;          ///< wall time of the sweep, evaluation included
  int lp_columns = 0;          ///< c_{a,o,n'} columns in the LPs (the pool size under column generation; the last node's pool when pools are per node)
  int lp_retries = 0;          ///< node LPs the warm solver failed on, solved again from scratch
  int lp_failures = 0;         ///< node LPs no solve answered: those nodes were left as they were
};

struct BpiResult {
  Fsc fsc;                          ///< the improved controller
  Eigen::MatrixXd V;                ///< its values V(n,s)
  double initial_value = 0;         ///< V(π|M) of the controller passed in
  std::vector<BpiIteration> trace;  ///< one entry per sweep run
  bool converged = false;           ///< the last sweep changed nothing and added nothing
  /// V and the last trace value belong to fsc; false only under evaluate_last_sweep = false, when V
  /// are the values of the controller before the last sweep and that sweep's value is NaN.
  bool evaluated = true;
  /// initial_value followed by every sweep's value.
  std::vector<double> value_trace() const;
};

/// The LP of one node against fixed V.
struct NodeImprovement {
  LpStatus status = LpStatus::failed;
  double epsilon = 0;              ///< LP optimum: min_s [backup(s) − V(n,s)] of the best (c)
  Eigen::VectorXd psi;             ///< c_a (A)
  Eigen::MatrixXd eta;             ///< (A·Z)×N, row a·Z+o: c_{a,o,·}/c_a (the old row where c_a ≈ 0)
  Eigen::VectorXd tangent_belief;  ///< duals of the |S| value rows, normalised (S)
};

/// Precomputed per-sweep quantities: G(s, (a·Z+o)·N + n') = Σ_{s'} T[a](s,s') Ω[a](s',o) V(n',s'),
/// the discounted-away value of moving to node n' after (a, o) from state s.
struct BpiBackupTerms {
  int nodes = 0, observations = 0;
  Eigen::MatrixXd G;  ///< S × (A·Z·N)
  static BpiBackupTerms compute(const Pomdp& pomdp, const Eigen::MatrixXd& V);
  auto block(int a, int o) const {
    return G.middleCols((static_cast<Eigen::Index>(a) * observations + o) * nodes, nodes);
  }
};

/// Solves the full LP(node) for the Fsc with values V (N×S) from scratch (the reference form;
/// bounded_policy_iteration loads one LP per sweep, warm-starts and uses column generation).
NodeImprovement improve_node(const Pomdp& pomdp, const Fsc& fsc, const Eigen::MatrixXd& V, int node, LpSolver& solver);

/// Runs options.iterations sweeps from `initial`. Uses Clp when `solver` is null.
/// Throws std::invalid_argument for shape mismatches or γ ∉ [0, 1); std::runtime_error when an LP fails.
BpiResult bounded_policy_iteration(const Pomdp& pomdp, Fsc initial, const BpiOptions& options = {},
                                   LpSolver* solver = nullptr);

}  // namespace ppi
