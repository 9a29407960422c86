#include "inference/em.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "runtime/diagnostic.hpp"

namespace ppi {
namespace {

// ---- data encoding -----------------------------------------------------------------------------

// One non-empty episode as symbols; slot[t] is the column of step t in its action's gathered
// matrices (fit_em's batched ξ accumulation).
struct Encoded {
  std::vector<int> a, o, r, slot;
  int size() const { return static_cast<int>(a.size()); }
};

Encoded encode_episode(const History& h, int episode, int A, int Z, const RewardSymbolTable& rewards) {
  Encoded e;
  const int L = h.size();
  e.a.resize(static_cast<std::size_t>(L));
  e.o.resize(static_cast<std::size_t>(L));
  e.r.resize(static_cast<std::size_t>(L));
  e.slot.assign(static_cast<std::size_t>(L), 0);
  for (int t = 0; t < L; ++t) {
    const Step& s = h.steps[static_cast<std::size_t>(t)];
    if (s.action < 0 || s.action >= A)
      throw UsageError(fmt::format("episode {} step {} has action {}, but the model has {} action{} (0..{})",
                                   episode, t, s.action, A, A == 1 ? "" : "s", A - 1));
    if (s.observation < 0 || s.observation >= Z)
      throw UsageError(fmt::format(
          "episode {} step {} has observation {}, but the model has {} observation{} (0..{})", episode, t,
          s.observation, Z, Z == 1 ? "" : "s", Z - 1));
    const int sym = rewards.find(s.reward);
    if (sym < 0)
      throw UsageError(fmt::format("episode {} step {} has reward {}, which is not in the reward set", episode, t,
                                   s.reward));
    e.a[static_cast<std::size_t>(t)] = s.action;
    e.o[static_cast<std::size_t>(t)] = s.observation;
    e.r[static_cast<std::size_t>(t)] = sym;
  }
  return e;
}

// ---- forward–backward ----------------------------------------------------------------------

// Column t (0-based, t = 0..L) holds the quantity of (1-based) time t+1.
struct Workspace {
  Eigen::MatrixXd e;      // evidence e_t
  Eigen::MatrixXd alpha;  // scaled forward messages α̂_t
  Eigen::MatrixXd beta;   // scaled backward messages β̂_t
  Eigen::MatrixXd v;      // v_t = e_t ⊙ β̂_t / c_t (t ≥ 1): ξ_{t-1} = (α̂_{t-1} v_tᵀ) ⊙ T[a_{t-1}]
  Eigen::VectorXd c;      // normalisers c_t

  void resize(int K, int L) {
    if (e.rows() != K || e.cols() < L + 1) {
      e.resize(K, L + 1);
      alpha.resize(K, L + 1);
      beta.resize(K, L + 1);
      v.resize(K, L + 1);
      c.resize(L + 1);
    }
  }
};

double checked_log(double c, int t) {
  if (!(c > 0.0) || !std::isfinite(c))
    throw std::domain_error(fmt::format("the episode has probability zero under the model at time {}", t + 1));
  return std::log(c);
}

// Fills e, alpha and c; returns Σ_t log c_t.
double forward(const EmParameters& p, const Encoded& ep, Workspace& w) {
  const int L = ep.size();
  for (int t = 0; t <= L; ++t) {
    auto col = w.e.col(t);
    if (t < L) col = p.Rw[static_cast<std::size_t>(ep.a[t])].col(ep.r[t]);
    else col.setOnes();
    if (t > 0) col.array() *= p.Omega[static_cast<std::size_t>(ep.a[t - 1])].col(ep.o[t - 1]).array();
  }
  double ll = 0.0;
  w.alpha.col(0) = p.start.cwiseProduct(w.e.col(0));
  for (int t = 0;; ++t) {
    const double c = w.alpha.col(t).sum();
    ll += checked_log(c, t);
    w.c[t] = c;
    w.alpha.col(t) /= c;
    if (t == L) break;
    w.alpha.col(t + 1).noalias() = p.T[static_cast<std::size_t>(ep.a[t])].transpose() * w.alpha.col(t);
    w.alpha.col(t + 1).array() *= w.e.col(t + 1).array();
  }
  return ll;
}

// Fills beta and v (needs forward first).
void backward(const EmParameters& p, const Encoded& ep, Workspace& w) {
  const int L = ep.size();
  w.beta.col(L).setOnes();
  for (int t = L - 1; t >= 0; --t) {
    w.v.col(t + 1) = w.e.col(t + 1).cwiseProduct(w.beta.col(t + 1)) / w.c[t + 1];
    w.beta.col(t).noalias() = p.T[static_cast<std::size_t>(ep.a[t])] * w.v.col(t + 1);
  }
}

void check_shapes(const EmParameters& p) {
  const int K = p.num_states(), A = p.num_actions(), Z = p.num_observations(), R = p.num_rewards();
  if (K < 1 || A < 1 || Z < 1) throw UsageError("EM parameters need at least one state, action and observation.");
  if (static_cast<int>(p.Omega.size()) != A || static_cast<int>(p.Rw.size()) != A)
    throw UsageError("EM parameters need one T, one Omega and one Rw matrix per action.");
  for (int a = 0; a < A; ++a) {
    const auto i = static_cast<std::size_t>(a);
    if (p.T[i].rows() != K || p.T[i].cols() != K || p.Omega[i].rows() != K || p.Omega[i].cols() != Z ||
        p.Rw[i].rows() != K || p.Rw[i].cols() != R)
      throw UsageError(fmt::format("EM parameters for action {} have inconsistent shapes.", a));
  }
}

// ---- random rows -------------------------------------------------------------------------------

// Dirichlet(1) row by normalised exponential variates (Gamma(1) = Exp(1)); never an all-zero row.
void dirichlet1_row(Rng& rng, auto&& row) {
  for (Eigen::Index i = 0; i < row.size(); ++i) {
    double g = 0.0;
    while (!(g > 0.0)) g = -std::log1p(-uniform01(rng));  // U in [0, 1) → Exp(1); redraw an exact 0
    row[i] = g;
  }
  if (row.size() > 0) row /= row.sum();
}

void normalise_rows(Eigen::MatrixXd& m) {
  if (m.cols() == 0) return;
  m.array().colwise() /= m.rowwise().sum().array();
}

// ---- the EM loop -------------------------------------------------------------------------------

struct Counts {
  Eigen::VectorXd start;
  std::vector<Eigen::MatrixXd> Omega, Rw;
  std::vector<Eigen::MatrixXd> alpha_by_action, v_by_action;  // gathered columns for ξ (K × n_a)

  Counts(int K, int A, int Z, int R, const std::vector<int>& steps_per_action) {
    start = Eigen::VectorXd::Zero(K);
    for (int a = 0; a < A; ++a) {
      Omega.push_back(Eigen::MatrixXd::Zero(K, Z));
      Rw.push_back(Eigen::MatrixXd::Zero(K, R));
      alpha_by_action.emplace_back(K, steps_per_action[static_cast<std::size_t>(a)]);
      v_by_action.emplace_back(K, steps_per_action[static_cast<std::size_t>(a)]);
    }
  }
  void clear() {
    start.setZero();
    for (auto& m : Omega) m.setZero();
    for (auto& m : Rw) m.setZero();
  }
};

// E-step over the whole data set; returns log p(D | θ) and fills the expected counts.
double e_step(const EmParameters& p, const std::vector<Encoded>& data, Workspace& w, Counts& n) {
  n.clear();
  double ll = 0.0;
  for (const Encoded& ep : data) {
    const int L = ep.size();
    ll += forward(p, ep, w);
    backward(p, ep, w);
    // γ_t = α̂_t ⊙ β̂_t; reuse beta's storage for γ.
    w.beta.leftCols(L + 1).array() *= w.alpha.leftCols(L + 1).array();
    n.start += w.beta.col(0);
    for (int t = 0; t < L; ++t) {
      const auto a = static_cast<std::size_t>(ep.a[t]);
      n.Rw[a].col(ep.r[t]) += w.beta.col(t);
      n.Omega[a].col(ep.o[t]) += w.beta.col(t + 1);
      n.alpha_by_action[a].col(ep.slot[t]) = w.alpha.col(t);
      n.v_by_action[a].col(ep.slot[t]) = w.v.col(t + 1);
    }
  }
  return ll;
}

// MAP M-step with pseudo-count κ on every entry. T uses Σ_t ξ_t = T ⊙ (Σ_t α̂_t v_{t+1}ᵀ), one
// matrix product per action.
void m_step(EmParameters& p, const Counts& n, double kappa) {
  p.start = (n.start.array() + kappa).matrix();
  p.start /= p.start.sum();
  for (std::size_t a = 0; a < p.T.size(); ++a) {
    if (n.alpha_by_action[a].cols() == 0) {
      p.T[a].setConstant(kappa);
    } else {
      Eigen::MatrixXd outer = n.alpha_by_action[a] * n.v_by_action[a].transpose();
      p.T[a] = (p.T[a].cwiseProduct(outer).array() + kappa).matrix();
    }
    normalise_rows(p.T[a]);
    p.Omega[a] = (n.Omega[a].array() + kappa).matrix();
    normalise_rows(p.Omega[a]);
    p.Rw[a] = (n.Rw[a].array() + kappa).matrix();
    normalise_rows(p.Rw[a]);
  }
}

void validate(const EmOptions& o, int A, int Z) {
  if (o.states < 1)
    throw UsageError(fmt::format("EM needs at least one hidden state (states = {}).", o.states));
  if (A < 1) throw UsageError(fmt::format("EM needs at least one action (num_actions = {}).", A));
  if (Z < 1) throw UsageError(fmt::format("EM needs at least one observation (num_observations = {}).", Z));
  if (o.max_iterations < 0)
    throw UsageError(fmt::format("EM max_iterations must be zero or more, not {}.", o.max_iterations));
  if (!(o.tolerance >= 0.0) || !std::isfinite(o.tolerance))
    throw UsageError(fmt::format("EM tolerance must be a finite number >= 0, not {}.", o.tolerance));
  if (o.restarts < 1) throw UsageError(fmt::format("EM needs at least one restart (restarts = {}).", o.restarts));
  if (!(o.pseudo_count > 0.0) || !std::isfinite(o.pseudo_count))
    throw UsageError(fmt::format(
        "EM pseudo_count must be a finite number > 0, not {} (without it, rows of unvisited state-action "
        "pairs are undefined).",
        o.pseudo_count));
}

}  // namespace

// ---- EmParameters ------------------------------------------------------------------------------

EmParameters EmParameters::random(int K, int A, int Z, int R, Rng& rng) {
  if (K < 1 || A < 1 || Z < 1 || R < 0)
    throw UsageError(fmt::format("cannot build EM parameters with {} states, {} actions, {} observations and {} "
                                 "reward symbols.",
                                 K, A, Z, R));
  EmParameters p;
  p.start.resize(K);
  dirichlet1_row(rng, p.start);
  for (int a = 0; a < A; ++a) {
    Eigen::MatrixXd T(K, K), O(K, Z), Rw(K, R);
    for (int k = 0; k < K; ++k) dirichlet1_row(rng, T.row(k));
    for (int k = 0; k < K; ++k) dirichlet1_row(rng, O.row(k));
    for (int k = 0; k < K; ++k) dirichlet1_row(rng, Rw.row(k));
    p.T.push_back(std::move(T));
    p.Omega.push_back(std::move(O));
    p.Rw.push_back(std::move(Rw));
  }
  return p;
}

// ---- E-step for tests --------------------------------------------------------------------------

EpisodePosterior forward_backward(const EmParameters& params, const History& episode,
                                  const RewardSymbolTable& rewards) {
  check_shapes(params);
  const Encoded ep = encode_episode(episode, 0, params.num_actions(), params.num_observations(), rewards);
  for (int r : ep.r)
    if (r >= params.num_rewards())
      throw UsageError("the episode has a reward symbol beyond the parameters' reward matrices.");
  const int K = params.num_states(), L = ep.size();
  Workspace w;
  w.resize(K, L);
  EpisodePosterior out;
  out.log_likelihood = forward(params, ep, w);
  backward(params, ep, w);
  out.gamma = w.alpha.leftCols(L + 1).cwiseProduct(w.beta.leftCols(L + 1));
  for (int t = 0; t < L; ++t)
    out.xi.push_back((w.alpha.col(t) * w.v.col(t + 1).transpose()).cwiseProduct(params.T[static_cast<std::size_t>(ep.a[t])]));
  return out;
}

double log_likelihood(const EmParameters& params, const Dataset& data, const RewardSymbolTable& rewards) {
  check_shapes(params);
  Workspace w;
  double ll = 0.0;
  for (std::size_t i = 0; i < data.histories.size(); ++i) {
    const Encoded ep =
        encode_episode(data.histories[i], static_cast<int>(i), params.num_actions(), params.num_observations(), rewards);
    for (int r : ep.r)
      if (r >= params.num_rewards())
        throw UsageError("the data has a reward symbol beyond the parameters' reward matrices.");
    w.resize(params.num_states(), ep.size());
    ll += forward(params, ep, w);
  }
  return ll;
}

double em_log_prior(const EmParameters& p, double kappa) {
  double s = p.start.array().log().sum();
  for (std::size_t a = 0; a < p.T.size(); ++a)
    s += p.T[a].array().log().sum() + p.Omega[a].array().log().sum() + p.Rw[a].array().log().sum();
  return kappa * s;
}

// ---- fit_em ------------------------------------------------------------------------------------

EmResult fit_em(const Dataset& data, int num_actions, int num_observations, const EmOptions& options) {
  return fit_em(data, num_actions, num_observations, RewardSymbolTable::from_data(data), options);
}

EmResult fit_em(const Dataset& data, int A, int Z, const RewardSymbolTable& rewards, const EmOptions& options) {
  validate(options, A, Z);
  const int K = options.states, R = rewards.size();

  // Encode once; empty episodes carry no evidence (their likelihood is 1) and are skipped.
  std::vector<Encoded> encoded;
  std::vector<int> steps_per_action(static_cast<std::size_t>(A), 0);
  int longest = 0;
  for (std::size_t i = 0; i < data.histories.size(); ++i) {
    if (data.histories[i].size() == 0) continue;
    Encoded ep = encode_episode(data.histories[i], static_cast<int>(i), A, Z, rewards);
    for (int t = 0; t < ep.size(); ++t) ep.slot[static_cast<std::size_t>(t)] = steps_per_action[static_cast<std::size_t>(ep.a[t])]++;
    longest = std::max(longest, ep.size());
    encoded.push_back(std::move(ep));
  }

  Workspace w;
  w.resize(K, longest);
  Counts counts(K, A, Z, R, steps_per_action);

  EmResult best;
  best.rewards = rewards;
  for (int restart = 0; restart < options.restarts; ++restart) {
    Rng rng = make_rng(options.seed, {static_cast<std::uint64_t>(restart)});
    EmParameters p = EmParameters::random(K, A, Z, R, rng);
    const double kappa = options.pseudo_count;
    std::vector<double> trace{e_step(p, encoded, w, counts)};
    std::vector<double> posterior{trace.back() + em_log_prior(p, kappa)};
    bool converged = false;
    int it = 0;
    while (it < options.max_iterations) {
      m_step(p, counts, kappa);
      ++it;
      const double prev = trace.back();
      trace.push_back(e_step(p, encoded, w, counts));
      posterior.push_back(trace.back() + em_log_prior(p, kappa));
      if (std::abs(trace.back() - prev) <= options.tolerance * std::abs(prev)) {
        converged = true;
        break;
      }
    }
    best.restart_log_likelihoods.push_back(trace.back());
    if (restart == 0 || trace.back() > best.best_log_likelihood) {
      best.parameters = std::move(p);
      best.best_log_likelihood = trace.back();
      best.log_likelihood_trace = std::move(trace);
      best.log_posterior_trace = std::move(posterior);
      best.iterations = it;
      best.converged = converged;
      best.best_restart = restart;
    }
  }
  return best;
}

// ---- planning model ----------------------------------------------------------------------------

Pomdp to_pomdp(const EmResult& result, double discount) {
  if (!(discount >= 0.0 && discount <= 1.0))
    throw UsageError(fmt::format("the discount must be in [0, 1], not {}.", discount));
  const EmParameters& p = result.parameters;
  check_shapes(p);
  const int K = p.num_states(), A = p.num_actions();
  if (result.rewards.size() != p.num_rewards())
    throw UsageError(fmt::format("the EM result has {} reward symbols but Rw has {} columns.", result.rewards.size(),
                                 p.num_rewards()));
  Pomdp m;
  m.state_names = numbered_names("s", K);
  m.action_names = numbered_names("a", A);
  m.observation_names = numbered_names("o", p.num_observations());
  m.discount = discount;
  const Eigen::Map<const Eigen::VectorXd> rvals(result.rewards.values().data(), result.rewards.size());
  m.R.resize(K, A);
  for (int a = 0; a < A; ++a) {
    const auto i = static_cast<std::size_t>(a);
    m.T.push_back(sparse_rows(p.T[i]));
    m.O.push_back(sparse_cols(p.Omega[i]));
    if (result.rewards.size() == 0) m.R.col(a).setZero();
    else m.R.col(a).noalias() = p.Rw[i] * rvals;
  }
  m.start = p.start;
  return m;
}

IpomdpSample to_world_sample(const EmResult& result, const IpomdpProblem& problem) {
  if (result.rewards.values() != problem.rewards.values())
    throw UsageError("to_world_sample: the EM fit uses other reward symbols than the problem (fit with the problem's table)");
  IpomdpSample out;
  out.pomdp = to_pomdp(result, problem.discount);
  if (!problem.action_names.empty()) out.pomdp.action_names = problem.action_names;
  if (!problem.observation_names.empty()) out.pomdp.observation_names = problem.observation_names;
  out.reward_probs = result.parameters.Rw;
  out.rvals = result.rewards.values();
  out.num_instantiated = result.parameters.num_states();
  out.iteration = result.iterations;
  out.log_likelihood = result.best_log_likelihood;
  out.log_joint = result.log_posterior_trace.empty() ? result.best_log_likelihood : result.log_posterior_trace.back();
  return out;
}

}  // namespace ppi
