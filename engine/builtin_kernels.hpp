#pragma once
// The built-in program steps other than the prior samplers (those are PriorKernels: sample_world,
// beam_policy, gibbs_finite), each a ppi::Kernel built from its KernelContext. The registry's
// kernel entries (engine/registry_builtins.cpp) point their kernel().make at these factories.
//
//   baum_welch       fit      M ← EM (Baum–Welch) with K = the finite prior's states (the paper's
//                             EM baseline)
//   importance_plan  weigh    log w_i += Σ_{expert steps} log p_ε(a_t | plan(M_i)), ε-soft greedy
//                             on M_i's own belief track (Eq. 6; soft, so that one deviation of
//                             the expert cannot make w_i zero)
//   weight_value     weigh    log w_i += log Σ_j exp{a·V(π_j | M_i)} over the recorded policies
//                             (Eq. 8; the paper's a = 1 by default)
//   gibbs_policy     sweep    π_e | M: pseudo-counts a_k·(π improved by BPI in M) on the policy prior's
//                             chain, then R_π sweeps of it (Eq. 9)
//   mh_world         sweep    M | π_e: independence MH from the pool, accepted by f_M'(π)/f_M(π) at a_k
//                             (Eq. 10; f_M in one of the forms of coupling.hpp)
#include <memory>

#include "engine/kernel.hpp"
#include "engine/option_schema.hpp"
#include "inference/em.hpp"

namespace ppi {

/// The EM approach's settings (`infer em { iterations = ...; restarts = ...; }`), bound to EmOptions:
/// the approach entry's signature and baum_welch's decoder (K comes from the finite prior).
const OptionSchema<EmOptions>& em_schema();

std::unique_ptr<Kernel> make_baum_welch(const KernelContext& context);
std::unique_ptr<Kernel> make_importance_plan(const KernelContext& context);
std::unique_ptr<Kernel> make_weight_value(const KernelContext& context);
std::unique_ptr<Kernel> make_gibbs_policy(const KernelContext& context);
std::unique_ptr<Kernel> make_mh_world(const KernelContext& context);

/// ε-soft greedy action probability (so a deterministic plan never rules out an expert's action):
/// (1 − ε)·1[a ∈ argmax Q]/|argmax| + ε/|A|, ties within 1e-9·max(1, max|Q|) sharing the greedy
/// mass.
double soft_greedy_probability(const Eigen::VectorXd& q, int action, double epsilon);

}  // namespace ppi
