#pragma once
// The policy graph of an alpha-vector policy: a deterministic finite-state controller that runs
// the greedy policy of Γ by following, from one "witness" belief per node, which vector is best
// after each observation (the policy graph of a value function, like pomdp-solve's .pg output).
// With it the plan chain `pbvi(...), bpi(...)` hands PBVI's solution to BPI as a controller that
// BPI can improve.
//
// Construction (deterministic; node numbers are creation order):
//   * Nodes are vectors of Γ that are reached; node n takes the action of its vector.
//   * The start node is the best vector at b0; its witness belief is b0.
//   * Nodes are expanded breadth-first, in creation order; for node n (vector k, action a,
//     witness b) and each observation o in index order:
//       - P(o|b,a) > 0: the successor is chosen at the Bayes update b' = b_{a,o};
//       - P(o|b,a) = 0 but O[a](·,o) ≠ 0: the edge is never taken from the witness, but it can be
//         taken from other beliefs the controller visits in node n. The successor is chosen at
//         b' ∝ O[a](·,o), the observation conditioned on a uniform prior (what the observation alone
//         says; the same recovery AlphaVectorController uses for an impossible observation).
//         It matters little in practice: on hallway (560 such edges at 25 backups) a self-loop
//         gives 0.860 instead of 0.862, and the first later belief reaching n at which o is
//         possible gives the same 0.862, so the simplest rule is kept;
//       - O[a](·,o) = 0 (o never follows a): the edge can never be taken; it points back to n.
//   * "Chosen at b'": let v_k = α_k·b', v* = max_k v_k and τ = pbvi_tie_tolerance(Γ).
//       1. If an existing node's vector scores ≥ v* − merge_tolerance − τ, the successor is the
//          existing node of highest score (ties within τ: the lowest node number). With the default
//          merge_tolerance = 0 this only reuses nodes tied with the best, so no value is given up.
//       2. Otherwise, while fewer than max_nodes nodes exist (or max_nodes = 0), a new node for the
//          lowest k with v_k ≥ v* − τ, with witness b'; it joins the end of the queue.
//       3. Otherwise (the cap is reached) the existing node of highest score (ties: lowest number).
//   * η(·|n,a',o) is the same successor for every action a' (the node only ever takes a, so the
//     other rows are never used; filling them keeps η action-independent and the JSON compact).
// Vectors never reached are dropped. The result validates (runtime/fsc.hpp) and has at most
// min(|Γ|, max_nodes) nodes (max_nodes = 0: no cap beyond |Γ|).
//
// Guarantees: none about the value. The controller takes the greedy action of Γ (AlphaVectorController,
// alpha_argmax) on every history along which the exact belief picks the node's vector, as it does
// at the witness; then the two are the same policy and the graph's exact value is the greedy
// policy's return (measured: tiger, shuttle, network and RockSample(4,4) at 25 backups). Where the
// beliefs that reach a node differ enough from its witness the two part ways, and the graph can be
// worse (hallway, 500 beliefs × 25 backups: 415 nodes worth 0.862 against the greedy policy's
// 1.025; at 100 backups 0.863 against V_Γ(b0) = 0.967). The value is not monotone in max_nodes
// (hallway: 25 nodes 0.754, 50 0.750, 100 0.834, 200 0.928, uncapped 0.862).
// Cost: O(nodes·Z·(nnz(T) + |S|·|Γ| + nodes)).
#include <Eigen/Core>
#include <vector>

#include "inference/planning/alpha_vectors.hpp"
#include "runtime/fsc.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

struct PolicyGraphOptions {
  int max_nodes = 0;           ///< node cap; 0: no cap beyond |Γ|
  double merge_tolerance = 0;  ///< reuse an existing node whose value at b' is within this of the best
};

/// Throws ppi::UsageError with a sentence naming the bad field: max_nodes ≥ 0, merge_tolerance
/// finite and ≥ 0.
void validate(const PolicyGraphOptions& options);

/// How each edge (n, o) of the graph was decided.
enum class PolicyGraphEdge {
  best,       ///< the best vector at b' (a new node or an existing one tied with the best)
  merged,     ///< an existing node within merge_tolerance of the best (rule 1, not tied)
  capped,     ///< the best vector was not a node and the cap was reached (rule 3)
  impossible  ///< O[a](·,o) = 0: o never follows the node's action; the edge points to the node itself
};

/// The policy graph with how it was built.
struct PolicyGraph {
  Fsc fsc;                             ///< deterministic: ψ one-hot, η one-hot, start one-hot at node 0
  std::vector<int> vector_of_node;     ///< index into Γ of node n's vector
  std::vector<int> action_of_node;     ///< node n's action (= Γ's action of that vector)
  std::vector<int> successor;          ///< node-major, n·Z + o: the node after o
  std::vector<PolicyGraphEdge> edge;   ///< node-major, n·Z + o: how successor[n·Z + o] was chosen
  std::vector<Eigen::VectorXd> witness;  ///< the belief at which node n was created (b0 for node 0)
  /// Edges with P(o | witness, a) = 0 but O[a](·,o) ≠ 0 (chosen at b' ∝ O[a](·,o)).
  int unobserved_edges = 0;
  int merged_edges = 0;  ///< edges decided by merge_tolerance
  int capped_edges = 0;  ///< edges redirected because of max_nodes
  /// V_Γ at the witness of node n, α_{vector_of_node[n]}·witness[n] (node 0: V_Γ(b0)).
  std::vector<double> witness_value;
};

/// Builds the policy graph of `values` in `pomdp` (see the header comment). Throws
/// std::invalid_argument when Γ is empty, its state count differs from the model's, or a vector's
/// action is not an action of the model; ppi::UsageError for bad options.
PolicyGraph build_policy_graph(const Pomdp& pomdp, const AlphaVectors& values, const PolicyGraphOptions& options = {});

/// build_policy_graph(...).fsc.
Fsc policy_graph(const Pomdp& pomdp, const AlphaVectors& values, const PolicyGraphOptions& options = {});

}  // namespace ppi
