#pragma once
// Exact evaluation of a finite-state controller in a POMDP.
//
// V(n,s) = Σ_a ψ(a|n) [ R̄(s,a) + γ Σ_s' T[a](s,s') Σ_o Ω[a](s',o) Σ_n' η(n'|n,a,o) V(n',s') ],
// i.e. (I − γP) v = r over the |N|·|S| pairs (n,s), unknown index n·|S| + s, with
// P[(n,s),(n',s')] = Σ_a ψ(a|n) T[a](s,s') Σ_o Ω[a](s',o) η(n'|n,a,o).
// P is never formed for the iterative solvers: it is kept as the product of two very sparse factors
// through the active (node, action) pairs k = (n, a), ψ(a|n) > 0 (built looping a, o per node first):
//   P = Tm·Wm,  Tm[(n,s),(k,s')] = ψ(a|n) T[a](s,s'),  Wm[(k,s'),(n',s')] = Σ_o Ω[a](s',o) η(n'|n,a,o).
// P itself fans every (s, s') pair out to every successor node (hallway, 50 deterministic nodes:
// nnz(P) ≈ 2.6e5 against nnz(Tm) + nnz(Wm) ≈ 2e4), so one product costs ~10× less in factored form.
// Guarantees: the returned V satisfies ‖(I − γP)v − r‖∞ ≤ tolerance·scale, scale = max(|R|)/(1−γ)
// (or 1/(1−γ) when R = 0); every solver is checked against that residual before returning.
// Does not handle γ = 1 (the system can be singular): throws std::invalid_argument.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

#include "runtime/fsc.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

enum class FscSolver {
  automatic,     ///< dense LU when |N||S| ≤ dense_limit, else BiCGSTAB
  dense_lu,      ///< Eigen PartialPivLU on the assembled dense I − γP (O((|N||S|)³))
  sparse_lu,     ///< Eigen SparseLU (COLAMD) on the assembled P; suffers heavy fill-in on large controllers
  bicgstab,      ///< BiCGSTAB applying P in factored form; falls back to Gauss–Seidel if it breaks down
  gauss_seidel,  ///< block (per-node) Gauss–Seidel in factored form; a γ-contraction, so it always converges
};

std::string to_string(FscSolver s);

struct FscEvaluationOptions {
  FscSolver solver = FscSolver::automatic;
  double tolerance = 1e-12;  ///< residual bound relative to scale = max|R|/(1−γ) (design asks ≤ 1e-10)
  int max_iterations = 100000;
  int dense_limit = 400;       ///< automatic: dense LU up to this many unknowns
  Eigen::MatrixXd warm_start;  ///< N×S initial guess for the iterative solvers (empty: r)
};

struct FscEvaluation {
  Eigen::MatrixXd V;                        ///< N×S, V(n, s)
  double residual = 0.0;                    ///< ‖(I − γP)v − r‖∞ of the returned V
  int iterations = 0;                       ///< iterations of the iterative solver (0 for direct solvers)
  FscSolver solver = FscSolver::automatic;  ///< the solver that produced V
  long nonzeros = 0;                        ///< nnz of the two factors of P (what one product with P costs)
};

/// A deterministic controller as successor lists (the form policy graphs are built in): node n
/// takes action[n] and moves to next[n·Z + o] after observation o; it starts in node `start`.
/// evaluate_deterministic and deterministic_occupancy give what evaluate_fsc and fsc_occupancy give
/// for Fsc::deterministic(A, action, next, start), without the Fsc's A·Z dense N×N η matrices
/// (hallway's 381-node policy graph: 120 MB to build, where the lists take 32 KB).
struct DeterministicController {
  std::vector<int> action;  ///< per node
  std::vector<int> next;    ///< node-major, n·Z + o
  int start = 0;
};

/// The system (I − γP) v = r in assembled form (tests, benchmarks, external solvers): P is
/// (|N||S|)², row-major, index n·|S| + s.
struct FscLinearSystem {
  Eigen::SparseMatrix<double, Eigen::RowMajor> P;
  Eigen::VectorXd r;
};

/// Assembles P and r. Throws std::invalid_argument when the FSC's action/observation counts do not
/// match the POMDP's.
FscLinearSystem fsc_linear_system(const Fsc& fsc, const Pomdp& pomdp);

/// Solves for V(n,s). Validates the FSC and its shape against the POMDP.
FscEvaluation evaluate_fsc(const Fsc& fsc, const Pomdp& pomdp, const FscEvaluationOptions& options = {});

/// evaluate_fsc for a deterministic controller (its shape and indices checked: std::invalid_argument).
FscEvaluation evaluate_deterministic(const DeterministicController& controller, const Pomdp& pomdp,
                                     const FscEvaluationOptions& options = {});

/// V(π|M) = Σ_n Σ_s p0(n) b0(s) V(n,s) (at the model's b0 and the FSC's start distribution).
double fsc_start_value(const Fsc& fsc, const Pomdp& pomdp, const Eigen::MatrixXd& V);
/// evaluate_fsc then fsc_start_value.
double fsc_value(const Fsc& fsc, const Pomdp& pomdp, const FscEvaluationOptions& options = {});

/// The discounted occupancy of (node, state) pairs from the start, D(n,s) = Σ_t γ^t P(n_t = n, s_t = s)
/// with (n_0, s_0) ~ p0 × b0: the solution of the transposed system (I − γPᵀ) d = p0 ⊗ b0. It weighs
/// what happens in (n, s) by how much it matters at b0: V(π|M) = Σ_{n,s} D(n,s) Σ_a ψ(a|n) R̄(s,a),
/// and Σ D = 1/(1−γ). Solved like evaluate_fsc (dense LU up to dense_limit unknowns, else BiCGSTAB
/// with Pᵀ in factored form, falling back to the fixed-point iteration d ← p0⊗b0 + γPᵀd); the
/// residual ‖(I − γPᵀ)d − p0⊗b0‖∞ is at most tolerance/(1−γ). Entries are clamped at 0.
struct FscOccupancy {
  Eigen::MatrixXd D;        ///< N×S
  double residual = 0.0;    ///< of the solve, before clamping
  int iterations = 0;       ///< of the iterative solver (0 for dense LU)
  FscSolver solver = FscSolver::automatic;  ///< dense_lu, bicgstab, or gauss_seidel for the fixed-point fallback
};
FscOccupancy fsc_occupancy(const Fsc& fsc, const Pomdp& pomdp, const FscEvaluationOptions& options = {});
/// fsc_occupancy for a deterministic controller.
FscOccupancy deterministic_occupancy(const DeterministicController& controller, const Pomdp& pomdp,
                                     const FscEvaluationOptions& options = {});

/// Node values at a belief: (V b)(n) = Σ_s V(n,s) b(s).
Eigen::VectorXd node_values(const Eigen::MatrixXd& V, const Eigen::VectorXd& belief);

}  // namespace ppi
