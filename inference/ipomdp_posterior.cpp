#include "inference/ipomdp_posterior.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace ppi {

IpomdpProblem IpomdpProblem::from_domain(const Pomdp& domain) {
  IpomdpProblem p;
  p.num_actions = domain.num_actions();
  p.num_observations = domain.num_observations();
  p.rewards = RewardSymbolTable::from_pomdp(domain);
  p.action_names = domain.action_names;
  p.observation_names = domain.observation_names;
  p.discount = domain.discount;
  return p;
}

IpomdpProblem IpomdpProblem::from_data(const Dataset& data, int num_actions, int num_observations, double discount) {
  IpomdpProblem p;
  p.num_actions = num_actions;
  p.num_observations = num_observations;
  p.rewards = RewardSymbolTable::from_data(data);
  if (p.rewards.size() == 0) p.rewards = RewardSymbolTable::from_values({0.0});
  p.discount = discount;
  return p;
}

BeamSamplerOptions ipomdp_default_options() {
  BeamSamplerOptions o;
  o.alpha0 = Concentration::gamma_prior(1.0, 1.0);
  o.gamma = Concentration::gamma_prior(5.0, 1.0);
  o.emission_prior = {1.0, 0.1};  // H_o, H_r
  return o;
}

IpomdpSample to_ipomdp_sample(const HdpSample& sample, const IpomdpProblem& problem, const BeamSamplerOptions& options) {
  const HdpParameters& p = sample.params;
  const int K = p.K, S = K + 1;
  const int A = problem.num_actions, O = problem.num_observations, R = problem.rewards.size();
  if (static_cast<int>(p.transitions.size()) != A || p.emissions.size() != 2 ||
      static_cast<int>(p.emissions[kObservationChannel].size()) != A ||
      static_cast<int>(p.emissions[kRewardChannel].size()) != A ||
      (K > 0 && (p.emissions[kObservationChannel][0].cols() != O || p.emissions[kRewardChannel][0].cols() != R)))
    throw std::invalid_argument("to_ipomdp_sample: the sample does not have the world-model layout of the problem");
  (void)options;  // the aggregate rows use the prior means of symmetric Dirichlets: uniform
  IpomdpSample out;
  out.num_instantiated = K;
  out.iteration = sample.iteration;
  out.alpha0 = p.alpha0;
  out.gamma = p.gamma;
  out.log_joint = sample.log_joint;
  out.log_likelihood = sample.log_likelihood;
  out.log_weight = sample.log_weight;
  out.rvals = problem.rewards.values();

  Pomdp& m = out.pomdp;
  m.state_names = numbered_names("s", K);
  m.state_names.push_back("new");
  m.action_names = problem.action_names.empty() ? numbered_names("a", A) : problem.action_names;
  m.observation_names = problem.observation_names.empty() ? numbered_names("o", O) : problem.observation_names;
  m.discount = problem.discount;
  m.R.resize(S, A);
  const Eigen::Map<const Eigen::VectorXd> rv(out.rvals.data(), R);
  for (int a = 0; a < A; ++a) {
    Eigen::MatrixXd T(S, S), Om(S, O), Rw(S, R);
    T.topRows(K) = p.transitions[static_cast<std::size_t>(a)];
    T.row(K) = p.beta.transpose();  // prior mean of a fresh row
    Om.topRows(K) = p.emissions[kObservationChannel][static_cast<std::size_t>(a)];
    Om.row(K).setConstant(1.0 / O);
    Rw.topRows(K) = p.emissions[kRewardChannel][static_cast<std::size_t>(a)];
    Rw.row(K).setConstant(1.0 / R);
    m.T.push_back(sparse_rows(T));
    m.O.push_back(sparse_cols(Om));
    m.R.col(a) = Rw * rv;
    out.reward_probs.push_back(std::move(Rw));
  }
  m.start = p.start;
  m.validate();
  return out;
}

IpomdpPosterior sample_ipomdp_posterior(const Dataset& data, const IpomdpProblem& problem, const IpomdpOptions& options,
                                        Rng& rng, const RunCallbacks& callbacks) {
  BeamSampler sampler(world_model_data(data, problem.num_actions, problem.num_observations, problem.rewards),
                      options.sampler);
  RunResult run = run_beam_sampler(sampler, options.schedule, rng, callbacks);
  IpomdpPosterior post;
  post.samples.reserve(run.samples.size());
  for (const auto& s : run.samples) post.samples.push_back(to_ipomdp_sample(s, problem, options.sampler));
  post.stats = std::move(run.stats);
  post.interrupted = run.interrupted;
  post.max_state_hits = run.max_state_hits;
  post.skipped_episodes = run.skipped_episodes;
  return post;
}

std::vector<Eigen::MatrixXd> deterministic_reward_probs(const Pomdp& pomdp, const RewardSymbolTable& rewards) {
  std::vector<Eigen::MatrixXd> out;
  for (int a = 0; a < pomdp.num_actions(); ++a) {
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(pomdp.num_states(), rewards.size());
    for (int s = 0; s < pomdp.num_states(); ++s) m(s, rewards.symbol(pomdp.R(s, a))) = 1.0;
    out.push_back(std::move(m));
  }
  return out;
}

double history_log_likelihood(const Pomdp& pomdp, const std::vector<Eigen::MatrixXd>& reward_probs,
                              const RewardSymbolTable& rewards, const History& history) {
  constexpr double kNegInf = -std::numeric_limits<double>::infinity();
  Eigen::VectorXd b = pomdp.start;
  double ll = 0.0;
  for (const Step& st : history.steps) {
    const int r = rewards.find(st.reward);
    if (r < 0) return kNegInf;
    const Eigen::VectorXd br = b.cwiseProduct(reward_probs.at(static_cast<std::size_t>(st.action)).col(r));
    Eigen::VectorXd next = (br.transpose() * pomdp.T.at(static_cast<std::size_t>(st.action))).transpose();
    next = next.cwiseProduct(Eigen::VectorXd(pomdp.O.at(static_cast<std::size_t>(st.action)).col(st.observation)));
    const double c = next.sum();
    if (!(c > 0.0)) return kNegInf;
    ll += std::log(c);
    b = next / c;
  }
  return ll;
}

double history_log_likelihood(const IpomdpSample& sample, const RewardSymbolTable& rewards, const History& history) {
  return history_log_likelihood(sample.pomdp, sample.reward_probs, rewards, history);
}

}  // namespace ppi
