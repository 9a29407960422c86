#include "inference/ifsc_posterior.hpp"

#include <stdexcept>
#include <string>

namespace ppi {

BeamSamplerOptions ifsc_default_options() {
  BeamSamplerOptions o;
  o.alpha0 = Concentration::gamma_prior(1.0, 1.0);
  o.gamma = Concentration::gamma_prior(5.0, 1.0);
  o.emission_prior = {0.1};  // H_a
  return o;
}

PriorTailOptions ifsc_default_tail() {
  PriorTailOptions t;
  t.horizon = 50;
  t.tolerance = 0.01;
  t.max_added = 200;
  return t;
}

Fsc to_fsc(const HdpParameters& p, int num_actions, int num_observations) {
  const int K = p.K, N = K + 1;
  if (static_cast<int>(p.transitions.size()) != num_observations || p.emissions.size() != 1 ||
      p.emissions[kActionChannel].size() != 1 || (K > 0 && p.emissions[kActionChannel][0].cols() != num_actions))
    throw std::invalid_argument("to_fsc: the parameters do not have the policy layout of policy_data");
  Eigen::MatrixXd psi(N, num_actions);
  psi.topRows(K) = p.emissions[kActionChannel][0];
  psi.row(K).setConstant(1.0 / num_actions);  // prior mean of the symmetric action Dirichlet
  std::vector<Eigen::MatrixXd> eta;
  eta.reserve(static_cast<std::size_t>(num_observations));
  for (int o = 0; o < num_observations; ++o) {
    Eigen::MatrixXd m(N, N);
    m.topRows(K) = p.transitions[static_cast<std::size_t>(o)];  // remainder column → aggregate node
    m.row(K) = p.beta.transpose();                             // a fresh row's mean
    eta.push_back(std::move(m));
  }
  return Fsc::from_action_independent(std::move(psi), eta, p.start);
}

IfscSample to_ifsc_sample(const HdpSample& sample, int num_actions, int num_observations) {
  IfscSample s;
  static_cast<SampleInfo&>(s) = SampleInfo::of(sample);
  s.fsc = to_fsc(sample.params, num_actions, num_observations);
  return s;
}

IfscPosterior sample_ifsc_posterior(const Dataset& data, int num_actions, int num_observations, const IfscOptions& options,
                                    Rng& rng, const RunCallbacks& callbacks) {
  options.tail.validate();
  BeamSampler sampler(policy_data(data, num_actions, num_observations), options.sampler);
  RunResult run = run_beam_sampler(sampler, options.schedule, rng, callbacks);
  for (HdpSample& s : run.samples) extend_tail(s.params, sampler.data().spec, options.sampler, options.tail, rng);
  return convert_run<IfscSample>(std::move(run), [&](const HdpSample& s) { return to_ifsc_sample(s, num_actions, num_observations); });
}

PseudoCounts ifsc_pseudo_counts(const Fsc& fsc, int K, double scale) {
  const int N = fsc.num_nodes(), Z = fsc.num_observations();
  if (K < 0 || N < K)
    throw std::invalid_argument("ifsc_pseudo_counts: the controller has " + std::to_string(N) + " nodes, fewer than the " +
                                std::to_string(K) + " the counts are for");
  if (!(scale >= 0.0)) throw std::invalid_argument("ifsc_pseudo_counts: scale must be >= 0");
  const std::vector<Eigen::MatrixXd> eta = fsc.action_averaged_eta();
  PseudoCounts pc;
  pc.emissions = {{RowMatrix(scale * fsc.psi().topRows(K))}};
  pc.transitions.reserve(static_cast<std::size_t>(Z));
  for (int o = 0; o < Z; ++o) {
    RowMatrix c = RowMatrix::Zero(K, K + 1);
    c.leftCols(K) = scale * eta[static_cast<std::size_t>(o)].topLeftCorner(K, K);
    if (N > K) c.col(K) = scale * eta[static_cast<std::size_t>(o)].topRightCorner(K, N - K).rowwise().sum();
    pc.transitions.push_back(std::move(c));
  }
  return pc;
}

}  // namespace ppi
