#pragma once
// The coupling factor f_M(π) of the paper's Fig. 1(b) in the forms approach #3's MH step needs,
// for an iFSC policy π with K instantiated nodes (node K is the aggregate node, ifsc_posterior.hpp)
// and a finite world model M:
//   exp_value   log f_M(π) = a·V(π | M)                                 (Eq. 8's exp{V}, a = 1/T)
//   smoothed    log f_M(π) = −a·(V(π | M) − V(π_M | M))²                (the smoothed δ(plan(M)), sign fixed)
//   counts      log f_M(π) = a·Σ_{n<K} [Σ_a ψ_M(a|n) log ψ(a|n) + Σ_{o,n'} η̃_M(n'|n,o) log η(n'|n,o)]
//               (the Dirichlet-count approximation of Eq. 9 that the policy step is conjugate to)
// where π_M is π improved by BPI in M without adding nodes, so it stays node-aligned with π,
// and η̃ averages BPI's action-dependent η_M(n'|n,a,o) over ψ_M(a|n). V is the exact controller
// value at the model's b0 and the controller's start distribution.
#include <optional>
#include <string>

#include "inference/planning/bpi.hpp"
#include "inference/planning/fsc_evaluation.hpp"
#include "runtime/fsc.hpp"
#include "runtime/pomdp.hpp"

namespace ppi {

enum class CouplingForm { exp_value, smoothed, counts };

/// "exp_value", "smoothed", "counts" (the registry's coupling names); std::invalid_argument otherwise.
CouplingForm coupling_form(const std::string& name);

/// π improved in M by BPI, with π's exact value. The improved controller's value is evaluated only
/// when asked for: the MH step needs the controller alone, in two models a sweep.
struct ImprovedPolicy {
  Fsc fsc;                  ///< π_M
  double value_before = 0;  ///< V(π | M)
  /// V(π_M | M), for the model `model` the improvement ran in: BPI's evaluation of its last sweep,
  /// made here (the same solve from the same warm start, so the same number).
  double value_after(const Pomdp& model) const;

  std::optional<double> known_value;  ///< V(π_M | M) when BPI evaluated it (its last sweep changed nothing)
  Eigen::MatrixXd warm_start;         ///< otherwise: the values before the last sweep
  FscEvaluationOptions evaluation;    ///< and BPI's evaluation options
};

/// π improved in M by BPI with `options`, node addition and start reselection disabled, so the
/// result stays node-aligned with π.
ImprovedPolicy improve_in_model(const Fsc& policy, const Pomdp& model, BpiOptions options);

/// log f_M(π) at scale a ≥ 0 (see the header comment). `instantiated` = K. `improved` is π_M when
/// the caller has it already (smoothed, counts); otherwise it is computed with `bpi`.
double coupling_log_factor(CouplingForm form, double scale, const Fsc& policy, int instantiated, const Pomdp& model,
                           const BpiOptions& bpi, const Fsc* improved = nullptr);

}  // namespace ppi
