#include "inference/ipomdp_posterior.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "inference/finite_gibbs.hpp"
#include "runtime/diagnostic.hpp"

namespace ppi {

IpomdpProblem IpomdpProblem::from_domain(const Pomdp& domain) { return from_symbols(WorldSymbols::of(domain)); }

IpomdpProblem IpomdpProblem::from_symbols(const WorldSymbols& s) {
  IpomdpProblem p;
  p.num_actions = s.num_actions();
  p.num_observations = s.num_observations();
  p.rewards = RewardSymbolTable::from_values(s.rewards);
  p.action_names = s.action_names;
  p.observation_names = s.observation_names;
  p.discount = s.discount;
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

SampleInfo SampleInfo::of(const HdpSample& sample) {
  SampleInfo i;
  i.num_instantiated = sample.params.K;
  i.iteration = sample.iteration;
  i.alpha0 = sample.params.alpha0;
  i.gamma = sample.params.gamma;
  i.log_joint = sample.log_joint;
  i.log_likelihood = sample.log_likelihood;
  i.log_weight = sample.log_weight;
  return i;
}

IpomdpSample to_ipomdp_sample(const HdpSample& sample, const IpomdpProblem& problem, const BeamSamplerOptions& options) {
  const HdpParameters& p = sample.params;
  const int K = p.K;
  // A finite prior's draw has an empty remainder: no aggregate state then (nothing can reach it).
  bool empty_remainder = K > 0 && p.beta[K] == 0 && p.start[K] == 0;
  for (const RowMatrix& T : p.transitions) empty_remainder = empty_remainder && (T.rows() == 0 || T.col(K).maxCoeff() == 0);
  const int S = empty_remainder ? K : K + 1;
  const int A = problem.num_actions, O = problem.num_observations, R = problem.rewards.size();
  if (static_cast<int>(p.transitions.size()) != A || p.emissions.size() != 2 ||
      static_cast<int>(p.emissions[kObservationChannel].size()) != A ||
      static_cast<int>(p.emissions[kRewardChannel].size()) != A ||
      (K > 0 && (p.emissions[kObservationChannel][0].cols() != O || p.emissions[kRewardChannel][0].cols() != R)))
    throw std::invalid_argument("to_ipomdp_sample: the sample does not have the world-model layout of the problem");
  (void)options;  // the aggregate rows use the prior means of symmetric Dirichlets: uniform
  IpomdpSample out;
  static_cast<SampleInfo&>(out) = SampleInfo::of(sample);
  out.rvals = problem.rewards.values();

  Pomdp& m = out.pomdp;
  m.state_names = numbered_names("s", K);
  if (!empty_remainder) m.state_names.push_back("new");
  m.action_names = problem.action_names.empty() ? numbered_names("a", A) : problem.action_names;
  m.observation_names = problem.observation_names.empty() ? numbered_names("o", O) : problem.observation_names;
  m.discount = problem.discount;
  m.R.resize(S, A);
  const Eigen::Map<const Eigen::VectorXd> rv(out.rvals.data(), R);
  for (int a = 0; a < A; ++a) {
    Eigen::MatrixXd T(S, S), Om(S, O), Rw(S, R);
    T.topRows(K) = p.transitions[static_cast<std::size_t>(a)].leftCols(S);
    Om.topRows(K) = p.emissions[kObservationChannel][static_cast<std::size_t>(a)];
    Rw.topRows(K) = p.emissions[kRewardChannel][static_cast<std::size_t>(a)];
    if (!empty_remainder) {
      T.row(K) = p.beta.transpose();  // prior mean of a fresh row
      Om.row(K).setConstant(1.0 / O);
      Rw.row(K).setConstant(1.0 / R);
    }
    m.T.push_back(sparse_rows(T));
    m.O.push_back(sparse_cols(Om));
    m.R.col(a) = Rw * rv;
    out.reward_probs.push_back(std::move(Rw));
  }
  m.start = p.start.head(S);
  m.validate();
  return out;
}

const char* to_string(WorldKernel k) { return k == WorldKernel::weak_limit ? "weak_limit" : "beam"; }

const std::vector<std::string>& world_kernel_names() {
  static const std::vector<std::string> names = {"beam", "weak_limit"};
  return names;
}

WorldKernel parse_world_kernel(std::string_view name) {
  if (name == "beam") return WorldKernel::beam;
  if (name == "weak_limit") return WorldKernel::weak_limit;
  throw UsageError(fmt::format("unknown world-model sampler '{}' (choose beam or weak_limit)", name));
}

BeamSamplerOptions IpomdpOptions::beam_options() const {
  BeamSamplerOptions o = sampler;
  if (initial_states > 0) o.initial_states = initial_states;
  return o;
}

void IpomdpOptions::validate() const {
  if (kernel != WorldKernel::weak_limit && (split_merge > 0 || tempering.replicas > 1))
    throw std::invalid_argument("split_merge and replicas (--split-merge, --replicas) are moves of the weak-limit sampler: "
                                "choose sampler = weak_limit (--sampler weak_limit)");
  if (kernel == WorldKernel::beam && beam_options().initial_states > sampler.max_states)
    throw std::invalid_argument(fmt::format("initial_states ({}) is more than max_states ({}), the beam sampler's guard",
                                            beam_options().initial_states, sampler.max_states));
  if (kernel == WorldKernel::weak_limit && initial_states > truncation)
    throw std::invalid_argument(fmt::format("initial_states ({}) is more than the truncation's {} states: the weak-limit "
                                            "start labels every position with one of the first initial_states states",
                                            initial_states, truncation));
  if (split_merge > 0 && tempering.replicas > 1)
    throw std::invalid_argument("split_merge does not combine with replicas > 1 (the split-merge scans assume the untempered "
                                "posterior)");
}

std::unique_ptr<PriorKernel> beam_world_kernel(const IpomdpOptions& options) {
  IpomdpOptions o = options;
  o.kernel = WorldKernel::beam;
  o.validate();
  return std::make_unique<BeamKernel>(o.beam_options());
}

std::unique_ptr<PriorKernel> weak_limit_world_kernel(const IpomdpOptions& options) {
  IpomdpOptions checked = options;
  checked.kernel = WorldKernel::weak_limit;
  checked.validate();
  FiniteGibbsOptions o = weak_limit_options(options.sampler, options.truncation, options.split_merge, options.initial_states);
  if (options.tempering.replicas > 1) return std::make_unique<TemperedGibbsKernel>(std::move(o), options.tempering);
  return std::make_unique<FiniteGibbsKernel>(std::move(o));
}

std::unique_ptr<PriorKernel> world_kernel(const IpomdpOptions& options) {
  return options.kernel == WorldKernel::beam ? beam_world_kernel(options) : weak_limit_world_kernel(options);
}

IpomdpPosterior sample_ipomdp_posterior(const Dataset& data, const IpomdpProblem& problem, const IpomdpOptions& options,
                                        Rng& rng, const RunCallbacks& callbacks) {
  IohmmData iohmm = world_model_data(data, problem.num_actions, problem.num_observations, problem.rewards);
  const auto convert = [&](const HdpSample& s) { return to_ipomdp_sample(s, problem, options.sampler); };
  if (options.kernel == WorldKernel::weak_limit)
    return convert_run<IpomdpSample>(world_kernel(options)->sample_posterior(iohmm, options.schedule, rng, callbacks), convert);
  BeamSampler sampler(std::move(iohmm), options.beam_options());
  return convert_run<IpomdpSample>(run_beam_sampler(sampler, options.schedule, rng, callbacks), convert);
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

IpomdpSample known_model_sample(const Pomdp& pomdp, const RewardSymbolTable& rewards) {
  IpomdpSample s;
  s.pomdp = pomdp;
  s.reward_probs = deterministic_reward_probs(pomdp, rewards);
  s.rvals = rewards.values();
  s.num_instantiated = pomdp.num_states();
  return s;
}

double filter_step(const Pomdp& pomdp, const std::vector<Eigen::MatrixXd>& reward_probs, Eigen::VectorXd& belief,
                   int action, int observation, int reward_symbol) {
  const auto a = static_cast<std::size_t>(action);
  Eigen::VectorXd weighted = reward_symbol >= 0 ? Eigen::VectorXd(belief.cwiseProduct(reward_probs.at(a).col(reward_symbol))) : belief;
  Eigen::VectorXd next = (weighted.transpose() * pomdp.T.at(a)).transpose();
  next = next.cwiseProduct(Eigen::VectorXd(pomdp.O.at(a).col(observation)));
  const double p = next.sum();
  if (p > 0.0) belief = next / p;
  return p > 0.0 ? p : 0.0;
}

double history_log_likelihood(const Pomdp& pomdp, const std::vector<Eigen::MatrixXd>& reward_probs,
                              const RewardSymbolTable& rewards, const History& history) {
  constexpr double kNegInf = -std::numeric_limits<double>::infinity();
  Eigen::VectorXd b = pomdp.start;
  double ll = 0.0;
  for (const Step& st : history.steps) {
    const int r = rewards.find(st.reward);
    if (r < 0) return kNegInf;
    const double c = filter_step(pomdp, reward_probs, b, st.action, st.observation, r);
    if (!(c > 0.0)) return kNegInf;
    ll += std::log(c);
  }
  return ll;
}

double observation_log_likelihood(const Pomdp& pomdp, const History& history) {
  Eigen::VectorXd b = pomdp.start;
  double ll = 0.0;
  for (const Step& st : history.steps) {
    const double c = filter_step(pomdp, {}, b, st.action, st.observation, -1);
    if (!(c > 0.0)) return -std::numeric_limits<double>::infinity();
    ll += std::log(c);
  }
  return ll;
}

double history_log_likelihood(const IpomdpSample& sample, const RewardSymbolTable& rewards, const History& history) {
  return history_log_likelihood(sample.pomdp, sample.reward_probs, rewards, history);
}

}  // namespace ppi
