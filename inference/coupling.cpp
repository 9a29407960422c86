#include "inference/coupling.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "inference/planning/fsc_evaluation.hpp"

namespace ppi {
namespace {

/// log x with x floored at the smallest normal double: Dirichlet draws of tiny shape may
/// underflow to 0, and a count on such an entry must give a very low factor, not −∞·0 = NaN.
double safe_log(double x) { return std::log(std::max(x, std::numeric_limits<double>::min())); }

}  // namespace

CouplingForm coupling_form(const std::string& name) {
  if (name == "exp_value") return CouplingForm::exp_value;
  if (name == "smoothed") return CouplingForm::smoothed;
  if (name == "counts") return CouplingForm::counts;
  throw std::invalid_argument("unknown coupling form '" + name + "' (exp_value, smoothed or counts)");
}

ImprovedPolicy improve_in_model(const Fsc& policy, const Pomdp& model, BpiOptions options) {
  options.max_nodes = 0;  // no escape step: new nodes would break the alignment with π's labels
  options.reselect_start = false;
  options.evaluate_last_sweep = false;
  BpiResult r = bounded_policy_iteration(model, policy, options);
  ImprovedPolicy out;
  out.value_before = r.initial_value;
  if (r.evaluated) out.known_value = r.value_trace().back();
  else out.warm_start = std::move(r.V);
  out.evaluation = options.evaluation;
  out.fsc = std::move(r.fsc);
  return out;
}

double ImprovedPolicy::value_after(const Pomdp& model) const {
  if (known_value) return *known_value;
  FscEvaluationOptions e = evaluation;
  e.warm_start = warm_start;
  return fsc_start_value(fsc, model, evaluate_fsc(fsc, model, e).V);
}

double coupling_log_factor(CouplingForm form, double scale, const Fsc& policy, int instantiated, const Pomdp& model,
                           const BpiOptions& bpi, const Fsc* improved) {
  if (!(scale >= 0) || !std::isfinite(scale)) throw std::invalid_argument("coupling_log_factor: the scale must be finite and >= 0");
  if (instantiated < 0 || instantiated > policy.num_nodes())
    throw std::invalid_argument("coupling_log_factor: more instantiated nodes than the controller has");
  if (scale == 0) return 0;
  if (form == CouplingForm::exp_value) return scale * fsc_value(policy, model);
  Fsc local;
  if (!improved) {
    local = improve_in_model(policy, model, bpi).fsc;
    improved = &local;
  }
  if (improved->num_nodes() != policy.num_nodes())
    throw std::invalid_argument("coupling_log_factor: the improved controller is not node-aligned with the policy");
  if (form == CouplingForm::smoothed) {
    const double gap = fsc_value(policy, model) - fsc_value(*improved, model);
    return -scale * gap * gap;
  }
  // counts
  const std::vector<Eigen::MatrixXd> target = improved->action_averaged_eta();
  const std::vector<Eigen::MatrixXd> own = policy.action_averaged_eta();
  double sum = 0;
  for (int n = 0; n < instantiated; ++n) {
    for (int a = 0; a < policy.num_actions(); ++a) sum += improved->psi()(n, a) * safe_log(policy.psi()(n, a));
    for (int o = 0; o < policy.num_observations(); ++o)
      for (int m = 0; m < policy.num_nodes(); ++m)
        sum += target[static_cast<std::size_t>(o)](n, m) * safe_log(own[static_cast<std::size_t>(o)](n, m));
  }
  return scale * sum;
}

}  // namespace ppi
