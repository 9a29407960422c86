#pragma once
// Stochastic forward search over a weighted set of models (Doshi-Velez 2009),
// the `forward_search(depth D, branch K)` action rule of the learning agent.
//
//   score({b_i}, w, a, d):
//     d = 0:  Σ_i w_i Q_i(b_i, a)                   Q_i = AlphaVectors::q_values (exact lookahead)
//     d > 0:  r̄ = Σ_i w_i R̄_i(b_i, a),  p_i(o) = P_i(o | b_i, a),  p̄(o) = Σ_i w_i p_i(o);
//             draw K distinct observations o_1..o_K from p̄ without replacement (renormalising
//             after each draw; all of them, in index order and with no draw, when at most K have
//             p̄ > 0); for each o_k: w'_i = w_i p_i(o_k) / p̄(o_k), b'_i = update(b_i, a, o_k)
//             (a model with P_i(o_k | b_i, a) = 0 gets weight 0 and is not updated), and
//             v_k = max_a' score({b'_i}, w', a', d − 1);
//             return r̄ + γ Σ_k (p̄(o_k) / Σ_k' p̄(o_k')) v_k.
//   root:     the search is repeated K times; the score of action a is the MEAN of the K
//             repetitions (the reference code's sum divided by K: the same argmax, on the scale of Q).
//             At depth 0 nothing is random and the repetition is skipped.
//
// The normalisation uses the mixture p̄, not the first model's P(o) (a bug of the reference
// code). γ is the models' common discount (all models must share it). Models of weight 0 are
// never evaluated. With K ≥ |O| every observation is used and the score equals exact expectimax
// over the weighted mixture with Q_i at the leaves.
//
// Cost: O((|A|·K)^D · M · |S|²) belief updates: use it for small problems and comparisons only.
// Every random draw comes from the Rng passed in; the result is deterministic for a fixed seed.
#include <Eigen/Core>
#include <vector>

#include "inference/planning/alpha_vectors.hpp"
#include "runtime/pomdp.hpp"
#include "runtime/rng.hpp"

namespace ppi {

/// One model of the mixture: its POMDP and the value function its leaves use. Both must outlive
/// the call.
struct SearchModel {
  const Pomdp* model;
  const AlphaVectors* values;
};

struct ForwardSearchOptions {
  int depth = 4;      ///< D ≥ 0 (reference tester default 4)
  int branching = 3;  ///< K ≥ 1 observations per node, also the number of root repetitions (default 3)
};

/// Root score of every action (size |A|), as described above. `beliefs[i]` is model i's belief,
/// `weights` the normalised model weights (≥ 0, summing to 1 within 1e-6). Throws
/// std::invalid_argument with a sentence on: no models, a null pointer, mismatched sizes
/// (beliefs, weights, states of a model and of its alpha vectors, actions or observations
/// across models), an empty value function, a belief that is not a probability vector, weights
/// that are negative, non-finite or not normalised, different discounts, depth < 0, branching < 1.
Eigen::VectorXd forward_search_scores(const std::vector<SearchModel>& models, const std::vector<Eigen::VectorXd>& beliefs,
                                      const Eigen::VectorXd& weights, const ForwardSearchOptions& options, Rng& rng);

/// argmax of forward_search_scores (the lowest index on ties).
int forward_search_action(const std::vector<SearchModel>& models, const std::vector<Eigen::VectorXd>& beliefs,
                          const Eigen::VectorXd& weights, const ForwardSearchOptions& options, Rng& rng);

}  // namespace ppi
