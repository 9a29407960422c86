#pragma once
// Exact finite-horizon planning by full expectimax over the belief tree: the reference the
// point-based planners are tested against. Cost (|A||O|)^h: small h only.
#include <Eigen/Core>
#include <vector>

#include "runtime/pomdp.hpp"

namespace ppi {

/// The optimal h-step value V_h(b) = max_a [ R̄(b,a) + γ Σ_{o: P(o|b,a)>0} P(o|b,a) V_{h−1}(b_{a,o}) ],
/// V_0 = 0 (h = 1 is max_a R̄(b,a), the value of PBVI's Γ_0). Throws ppi::UsageError for h < 0.
double expectimax_value(const Pomdp& pomdp, const Eigen::VectorXd& belief, int horizon);

/// Q_h(b,a) = R̄(b,a) + γ Σ_o P(o|b,a) V_{h−1}(b_{a,o}) for every action (size A); h ≥ 1.
Eigen::VectorXd expectimax_q_values(const Pomdp& pomdp, const Eigen::VectorXd& belief, int horizon);

/// Every belief reachable from `belief` in at most `horizon` steps (depth 0 = `belief` itself),
/// through observations of positive probability, in breadth-first order. Beliefs whose
/// entries all agree within `tolerance` are kept once. Throws ppi::UsageError for h < 0.
std::vector<Eigen::VectorXd> reachable_beliefs(const Pomdp& pomdp, const Eigen::VectorXd& belief, int horizon,
                                               double tolerance = 1e-12);

}  // namespace ppi
