#include "inference/finite_gibbs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

#include "inference/distributions.hpp"
#include "inference/finite_draw.hpp"

namespace ppi {
namespace {

using std::size_t;

bool positive_finite(double v) { return std::isfinite(v) && v > 0; }

void check_concentrations(const FiniteGibbsOptions& o) {
  if (o.states < 1)
    throw std::invalid_argument("gibbs_finite: the number of states must be at least 1 (got " + std::to_string(o.states) + ")");
  if (!positive_finite(o.transitions))
    throw std::invalid_argument("gibbs_finite: the transition Dirichlet parameter must be finite and positive (got " +
                                std::to_string(o.transitions) + ")");
  if (!positive_finite(o.start))
    throw std::invalid_argument("gibbs_finite: the start Dirichlet parameter must be finite and positive (got " +
                                std::to_string(o.start) + ")");
  for (size_t c = 0; c < o.emission_prior.size(); ++c)
    if (!positive_finite(o.emission_prior[c]))
      throw std::invalid_argument("gibbs_finite: the emission Dirichlet parameter of channel " + std::to_string(c) +
                                  " must be finite and positive (got " + std::to_string(o.emission_prior[c]) + ")");
  if (o.weak_limit) {
    for (const auto& [c, name] : {std::pair{o.weak_limit->alpha0, "alpha0"}, std::pair{o.weak_limit->gamma, "gamma"}}) {
      if (!positive_finite(c.initial_value()))
        throw std::invalid_argument(std::string("gibbs_finite (weak limit): ") + name + " must be finite and positive");
      if (c.sampled && !(positive_finite(c.shape) && positive_finite(c.rate)))
        throw std::invalid_argument(std::string("gibbs_finite (weak limit): the Gamma hyperprior of ") + name +
                                    " needs a finite positive shape and rate");
    }
    if (o.weak_limit->hyper_iterations < 1)
      throw std::invalid_argument("gibbs_finite (weak limit): hyper_iterations must be at least 1");
    if (o.weak_limit->split_merge < 0)
      throw std::invalid_argument("gibbs_finite (weak limit): split_merge (proposals per sweep) must be at least 0 (got " +
                                  std::to_string(o.weak_limit->split_merge) + ")");
  }
}

/// log of the Dirichlet–multinomial probability of one ordered sequence with `counts` under
/// Dir(alpha): log Γ(Σα) − log Γ(Σα + N) + Σ_k [log Γ(α_k + n_k) − log Γ(α_k)].
double log_dirichlet_multinomial(const double* alpha, const int* counts, int n) {
  double a = 0, lp = 0;
  int total = 0;
  for (int k = 0; k < n; ++k) {
    a += alpha[k];
    if (counts[k] == 0) continue;
    total += counts[k];
    lp += std::lgamma(alpha[k] + counts[k]) - std::lgamma(alpha[k]);
  }
  if (total == 0) return 0.0;
  return lp + std::lgamma(a) - std::lgamma(a + total);
}

// f = Tᵀ fp for a row-major K × K matrix T: the forward pass's inner loop, O(K²) per step. On
// x86-64 it is also compiled for AVX2/FMA and picked at load time (the build itself targets the
// baseline ISA); the sums are the same loop either way.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void propagate(const double* __restrict T, const double* __restrict fp, double* __restrict f, int K) {
  for (int k = 0; k < K; ++k) f[k] = 0;
  int j = 0;
  for (; j + 4 <= K; j += 4) {  // four rows per pass: a quarter of the loads and stores of f
    const double a = fp[j], b = fp[j + 1], c = fp[j + 2], d = fp[j + 3];
    const double* T0 = T + static_cast<std::ptrdiff_t>(j) * K;
    const double* T1 = T0 + K;
    const double* T2 = T1 + K;
    const double* T3 = T2 + K;
    for (int k = 0; k < K; ++k) f[k] += a * T0[k] + b * T1[k] + c * T2[k] + d * T3[k];
  }
  for (; j < K; ++j) {
    const double fj = fp[j];
    const double* Tj = T + static_cast<std::ptrdiff_t>(j) * K;
    for (int k = 0; k < K; ++k) f[k] += fj * Tj[k];
  }
}

/// Counts of a state configuration: start [k], transitions [(x·K + j)·K + k], emissions
/// [c][(r·K + k)·Y_c + y].
struct Counts {
  std::vector<int> start, trans;
  std::vector<std::vector<int>> emis;
};

}  // namespace

void FiniteGibbsOptions::validate(const IohmmSpec& spec) const {
  spec.validate();
  check_concentrations(*this);
  if (initial_states < 0 || initial_states > states)
    throw std::invalid_argument("gibbs_finite: initial_states (" + std::to_string(initial_states) +
                                ") must be between 0 (all states) and the " + std::to_string(states) + " states");
  if (!emission_prior.empty() && emission_prior.size() != spec.channels.size())
    throw std::invalid_argument("gibbs_finite: " + std::to_string(emission_prior.size()) +
                                " emission priors were given but the data have " + std::to_string(spec.channels.size()) +
                                " output channels (give one per channel, or none for 1.0 each)");
}

FiniteGibbsOptions weak_limit_options(const BeamSamplerOptions& beam, int truncation, int split_merge, int initial_states) {
  FiniteGibbsOptions o;
  o.states = truncation;
  o.initial_states = initial_states;
  o.emission_prior = beam.emission_prior;
  o.weak_limit = WeakLimitPrior{beam.alpha0, beam.gamma, beam.hyper_iterations, split_merge};
  return o;
}

// ------------------------------------------------------------------------------------------------

FiniteGibbsChain::FiniteGibbsChain(IohmmData data, FiniteGibbsOptions options, Rng& rng)
    : data_(std::move(data)), options_(std::move(options)) {
  data_.validate();
  options_.validate(data_.spec);
  const IohmmSpec& spec = data_.spec;
  K_ = options_.states;
  const int X = spec.num_inputs;
  start_ = Eigen::VectorXd::Constant(K_, 1.0 / K_);
  trans_.assign(static_cast<size_t>(X), RowMatrix::Constant(K_, K_, 1.0 / K_));
  emis_.resize(spec.channels.size());
  for (size_t c = 0; c < spec.channels.size(); ++c) {
    const auto& ch = spec.channels[c];
    emis_[c].assign(static_cast<size_t>(ch.num_rows(X)), RowMatrix::Constant(K_, ch.num_symbols, 1.0 / ch.num_symbols));
  }
  compile_layout();
  if (options_.weak_limit) {
    alpha0_ = options_.weak_limit->alpha0.initial_value();
    gamma_ = options_.weak_limit->gamma.initial_value();
    beta_ = Eigen::VectorXd::Constant(K_, 1.0 / K_);
  }
  const int K0 = options_.initial_states > 0 ? options_.initial_states : K_;
  s_.resize(data_.episodes.size());
  for (size_t e = 0; e < data_.episodes.size(); ++e) {
    s_[e].resize(static_cast<size_t>(data_.episodes[e].num_states(spec)));
    for (int& v : s_[e]) v = std::min(static_cast<int>(dist::uniform01_fast(rng) * K0), K0 - 1);
  }
  sample_rows(rng);
  // Stats of the initial point: the forward pass only (no new states).
  transpose_rows();
  double ll = 0;
  for (size_t e = 0; e < data_.episodes.size(); ++e) ll += forward(e);
  stats_ = {};
  stats_.iteration = 0;
  stats_.log_likelihood = ll;
  update_stats();
}

void FiniteGibbsChain::update_stats() {
  if (options_.weak_limit) {
    const std::vector<char> used = visited();
    stats_.num_states = static_cast<int>(std::count(used.begin(), used.end(), 1));
    stats_.alpha0 = alpha0_;
    stats_.gamma = gamma_;
  } else {
    stats_.num_states = K_;
    stats_.alpha0 = options_.transitions * K_;
    stats_.gamma = 1.0;
  }
  stats_.log_joint = log_joint(s_);
}

void FiniteGibbsChain::compile_layout() {
  const IohmmSpec& spec = data_.spec;
  emit_off_.assign(data_.episodes.size(), {});
  emit_.clear();
  for (size_t e = 0; e < data_.episodes.size(); ++e) {
    const auto& ep = data_.episodes[e];
    const int P = ep.num_states(spec);
    auto& off = emit_off_[e];
    off.push_back(static_cast<int>(emit_.size()));
    for (int q = 0; q < P; ++q) {
      for (size_t c = 0; c < spec.channels.size(); ++c) {
        const auto& ch = spec.channels[c];
        const int t = ch.attach == Attach::next ? q - 1 : q;  // the step whose symbol position q emits
        if (t < 0 || t >= ep.size()) continue;
        const int row = ch.depends_on_input ? ep.inputs[static_cast<size_t>(t)] : 0;
        emit_.push_back({static_cast<int>(c), row, ep.outputs[c][static_cast<size_t>(t)]});
      }
      off.push_back(static_cast<int>(emit_.size()));
    }
  }
}

namespace {

Counts count_states(const IohmmData& data, const std::vector<std::vector<int>>& S, int K) {
  const IohmmSpec& spec = data.spec;
  const int X = spec.num_inputs;
  Counts n;
  n.start.assign(static_cast<size_t>(K), 0);
  n.trans.assign(static_cast<size_t>(X * K * K), 0);
  n.emis.resize(spec.channels.size());
  for (size_t c = 0; c < spec.channels.size(); ++c)
    n.emis[c].assign(static_cast<size_t>(spec.channels[c].num_rows(X) * K * spec.channels[c].num_symbols), 0);
  for (size_t e = 0; e < data.episodes.size(); ++e) {
    const auto& ep = data.episodes[e];
    const auto& s = S[e];
    const int P = static_cast<int>(s.size());
    if (P == 0) continue;
    ++n.start[static_cast<size_t>(s[0])];
    for (int q = 0; q + 1 < P; ++q)
      ++n.trans[static_cast<size_t>((ep.inputs[static_cast<size_t>(q)] * K + s[static_cast<size_t>(q)]) * K +
                                    s[static_cast<size_t>(q + 1)])];
    for (size_t c = 0; c < spec.channels.size(); ++c) {
      const auto& ch = spec.channels[c];
      for (int t = 0; t < ep.size(); ++t) {
        const int q = ch.attach == Attach::next ? t + 1 : t;
        const int row = ch.depends_on_input ? ep.inputs[static_cast<size_t>(t)] : 0;
        ++n.emis[c][static_cast<size_t>((row * K + s[static_cast<size_t>(q)]) * ch.num_symbols +
                                        ep.outputs[c][static_cast<size_t>(t)])];
      }
    }
  }
  return n;
}

}  // namespace

void FiniteGibbsChain::sample_rows(Rng& rng) {
  const IohmmSpec& spec = data_.spec;
  const int K = K_, X = spec.num_inputs;
  const Counts n = count_states(data_, s_, K);
  std::vector<double> alpha(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) alpha[static_cast<size_t>(k)] = start_prior(k) + n.start[static_cast<size_t>(k)];
  dist::dirichlet(rng, std::span<const double>(alpha), std::span<double>(start_.data(), static_cast<size_t>(K)));
  for (int x = 0; x < X; ++x) {
    RowMatrix& T = trans_[static_cast<size_t>(x)];
    for (int j = 0; j < K; ++j) {
      for (int k = 0; k < K; ++k) {
        double a = transition_prior(k) + n.trans[static_cast<size_t>((x * K + j) * K + k)];
        if (!pseudo_.transitions.empty()) a += pseudo_.transitions[static_cast<size_t>(x)](j, k);
        alpha[static_cast<size_t>(k)] = a;
      }
      dist::dirichlet(rng, std::span<const double>(alpha), std::span<double>(T.data() + static_cast<std::ptrdiff_t>(j) * K, static_cast<size_t>(K)));
    }
  }
  for (size_t c = 0; c < spec.channels.size(); ++c) {
    const int Y = spec.channels[c].num_symbols;
    const double H = options_.channel_prior(c);
    std::vector<double> ay(static_cast<size_t>(Y));
    for (size_t r = 0; r < emis_[c].size(); ++r) {
      RowMatrix& E = emis_[c][r];
      const RowMatrix* pc = pseudo_.emissions.empty() ? nullptr : &pseudo_.emissions[c][r];
      for (int k = 0; k < K; ++k) {
        for (int y = 0; y < Y; ++y) {
          double a = H + power_ * n.emis[c][(static_cast<size_t>(r) * static_cast<size_t>(K) + static_cast<size_t>(k)) * static_cast<size_t>(Y) + static_cast<size_t>(y)];
          if (pc) a += (*pc)(k, y);
          ay[static_cast<size_t>(y)] = a;
        }
        dist::dirichlet(rng, std::span<const double>(ay), std::span<double>(E.data() + static_cast<std::ptrdiff_t>(k) * Y, static_cast<size_t>(Y)));
      }
    }
  }
}

double FiniteGibbsChain::forward(size_t e) {
  const int K = K_;
  const auto& ep = data_.episodes[e];
  const int P = static_cast<int>(s_[e].size());
  f_.resize(static_cast<size_t>(P * K));
  double ll = 0;
  double z_product = 1;  // the normalisers' product since the last log, so log runs rarely
  for (int q = 0; q < P; ++q) {
    double* f = f_.data() + static_cast<size_t>(q * K);
    if (q == 0) {
      for (int k = 0; k < K; ++k) f[k] = start_[k];
    } else {
      propagate(trans_[static_cast<size_t>(ep.inputs[static_cast<size_t>(q - 1)])].data(), f - K, f, K);
    }
    for (int i = emit_off_[e][static_cast<size_t>(q)]; i < emit_off_[e][static_cast<size_t>(q + 1)]; ++i) {
      const Emission& em = emit_[static_cast<size_t>(i)];
      const double* Ey = emis_t_[static_cast<size_t>(em.channel)][static_cast<size_t>(em.row)].data() +
                         static_cast<std::ptrdiff_t>(em.symbol) * K;
      for (int k = 0; k < K; ++k) f[k] *= Ey[k];
    }
    double z = 0;
    for (int k = 0; k < K; ++k) z += f[k];
    if (!(z > 0) || !std::isfinite(z))
      throw std::runtime_error("gibbs_finite: episode " + std::to_string(e) +
                               " has probability zero under the current rows (forward pass, position " +
                               std::to_string(q) + "), so its states cannot be sampled");
    const double inv = 1.0 / z;
    for (int k = 0; k < K; ++k) f[k] *= inv;
    z_product *= z;
    if (z_product < 1e-200 || z_product > 1e200 || q + 1 == P) {
      ll += std::log(z_product);
      z_product = 1;
    }
  }
  return ll;
}

void FiniteGibbsChain::transpose_rows() {
  trans_t_.resize(trans_.size());
  for (size_t x = 0; x < trans_.size(); ++x) trans_t_[x] = trans_[x].transpose();
  emis_t_.resize(emis_.size());
  for (size_t c = 0; c < emis_.size(); ++c) {
    emis_t_[c].resize(emis_[c].size());
    for (size_t r = 0; r < emis_[c].size(); ++r) {
      emis_t_[c][r] = emis_[c][r].transpose();
      if (power_ != 1) emis_t_[c][r] = emis_t_[c][r].array().pow(power_).matrix();
    }
  }
}

void FiniteGibbsChain::sample_states(Rng& rng) {
  const int K = K_;
  transpose_rows();
  double ll = 0;
  w_.resize(static_cast<size_t>(K));
  for (size_t e = 0; e < data_.episodes.size(); ++e) {
    const auto& ep = data_.episodes[e];
    auto& s = s_[e];
    const int P = static_cast<int>(s.size());
    if (P == 0) continue;
    ll += forward(e);
    // Backward sampling.
    {
      const double* f = f_.data() + static_cast<size_t>((P - 1) * K);
      s[static_cast<size_t>(P - 1)] = dist::categorical(rng, f, K, 1.0);
    }
    for (int q = P - 2; q >= 0; --q) {
      const double* f = f_.data() + static_cast<size_t>(q * K);
      const int next = s[static_cast<size_t>(q + 1)];
      const double* Tnext = trans_t_[static_cast<size_t>(ep.inputs[static_cast<size_t>(q)])].data() +
                            static_cast<std::ptrdiff_t>(next) * K;  // T[x](·, next)
      double total = 0;
      for (int k = 0; k < K; ++k) total += w_[static_cast<size_t>(k)] = f[k] * Tnext[k];
      s[static_cast<size_t>(q)] = dist::categorical(rng, w_, K, total);
    }
  }
  stats_.log_likelihood = ll;
}

void FiniteGibbsChain::sweep(Rng& rng) {
  if (options_.weak_limit) {
    // States first, so that the draw reported after the sweep (states, hyperparameters, rows)
    // is a consistent point of the chain: rows are drawn last, given the new β and α0.
    sample_states(rng);
    int accepted = 0;
    for (int i = 0; i < options_.weak_limit->split_merge; ++i) accepted += split_merge(rng) ? 1 : 0;
    stats_.split_merge_accepted = accepted;
    sample_hyper(rng);
    sample_rows(rng);
  } else {
    sample_rows(rng);
    sample_states(rng);
  }
  stats_.iteration += 1;
  update_stats();
}

void FiniteGibbsChain::sample_hyper(Rng& rng) {
  if (!options_.weak_limit) throw std::logic_error("gibbs_finite: sample_hyper needs the weak-limit prior");
  const WeakLimitPrior& w = *options_.weak_limit;
  const int K = K_, X = data_.spec.num_inputs;
  const Counts n = count_states(data_, s_, K);
  // Tables of every restaurant (the start row, and every (input, state) transition row).
  std::vector<int> m(static_cast<size_t>(K), 0), sizes;
  sizes.reserve(static_cast<size_t>(X * K + 1));
  int tables = 0;
  const auto restaurant = [&](const int* counts) {
    int size = 0;
    for (int k = 0; k < K; ++k) {
      if (counts[k] == 0) continue;
      const int t = dist::crt(rng, counts[k], alpha0_ * beta_[k]);
      m[static_cast<size_t>(k)] += t;
      tables += t;
      size += counts[k];
    }
    sizes.push_back(size);
  };
  restaurant(n.start.data());
  for (int r = 0; r < X * K; ++r) restaurant(n.trans.data() + static_cast<std::ptrdiff_t>(r) * K);
  if (w.alpha0.sampled)
    alpha0_ = resample_alpha0(rng, alpha0_, sizes, tables, w.alpha0.shape, w.alpha0.rate, w.hyper_iterations);
  if (w.gamma.sampled) {
    // log p(γ | m) + log γ (the Jacobian of u = log γ), β integrated out.
    const auto log_target = [&](double u) {
      const double g = std::exp(u);
      double lp = w.gamma.shape * u - w.gamma.rate * g + std::lgamma(g) - std::lgamma(g + tables);
      for (int k = 0; k < K; ++k)
        if (m[static_cast<size_t>(k)] > 0) lp += std::lgamma(g / K + m[static_cast<size_t>(k)]) - std::lgamma(g / K);
      return lp;
    };
    double u = std::log(gamma_), lu = log_target(u);
    for (int it = 0; it < w.hyper_iterations; ++it) {
      const double v = u + 0.5 * dist::standard_normal(rng);
      const double lv = log_target(v);
      if (std::log(dist::uniform_open01(rng)) < lv - lu) u = v, lu = lv;
    }
    gamma_ = std::exp(u);
  }
  std::vector<double> a(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) a[static_cast<size_t>(k)] = gamma_ / K + m[static_cast<size_t>(k)];
  dist::dirichlet(rng, std::span<const double>(a), std::span<double>(beta_.data(), static_cast<size_t>(K)));
  stats_.total_tables = tables;
}

// ---- split–merge moves (weak limit) -------------------------------------------------------------

namespace {
/// Restricted Gibbs scans per proposal: a random launch, then kSplitMergeScans − 1 intermediate
/// scans, then the final one whose probability enters the ratio (Jain & Neal use a few).
constexpr int kSplitMergeScans = 4;

/// log density of Beta(a, 1) at v: the merge's proposal for the freed label's share of β.
double log_share_density(double a, double v) { return std::log(a) + (a - 1) * std::log(v); }
}  // namespace

double FiniteGibbsChain::log_beta_prior(const Eigen::VectorXd& beta) const {
  double lp = 0;
  for (int k = 0; k < K_; ++k) lp += (gamma_ / K_ - 1) * std::log(beta[k]);
  return lp;
}

bool FiniteGibbsChain::split_merge(Rng& rng) {
  if (!options_.weak_limit) throw std::logic_error("gibbs_finite: split_merge needs the weak-limit prior");
  if (power_ != 1) throw std::logic_error("gibbs_finite: split_merge needs the untempered posterior (likelihood power 1)");
  const IohmmSpec& spec = data_.spec;
  const int K = K_, E = static_cast<int>(s_.size());
  std::vector<int> off(static_cast<size_t>(E) + 1, 0);  // flat position index of each episode's first
  for (int e = 0; e < E; ++e) off[static_cast<size_t>(e) + 1] = off[static_cast<size_t>(e)] + static_cast<int>(s_[static_cast<size_t>(e)].size());
  const int N = off.back();
  if (N < 2) return false;
  const auto locate = [&](int flat) {
    const int e = static_cast<int>(std::upper_bound(off.begin(), off.end(), flat) - off.begin()) - 1;
    return std::pair{e, flat - off[static_cast<size_t>(e)]};
  };
  const auto uniform_int = [&](int n) { return std::min(static_cast<int>(dist::uniform01_fast(rng) * n), n - 1); };

  // The anchors: an ordered pair of distinct positions. Same label: split; else merge j's into i's.
  const int fi = uniform_int(N);
  int fj = uniform_int(N - 1);
  fj += fj >= fi ? 1 : 0;
  const auto [ei, qi] = locate(fi);
  const auto [ej, qj] = locate(fj);
  const int c = s_[static_cast<size_t>(ei)][static_cast<size_t>(qi)];
  const bool split = c == s_[static_cast<size_t>(ej)][static_cast<size_t>(qj)];
  const std::vector<char> used = visited();
  std::vector<int> free_labels;
  for (int k = 0; k < K; ++k)
    if (!used[static_cast<size_t>(k)]) free_labels.push_back(k);
  if (split && free_labels.empty()) return false;
  const int k = split ? free_labels[static_cast<size_t>(uniform_int(static_cast<int>(free_labels.size())))]
                      : s_[static_cast<size_t>(ej)][static_cast<size_t>(qj)];

  // β: the pair's mass is kept and re-divided (split: c's share u ~ U(0, 1); merge: k's share
  // v ~ Beta(γ/K, 1)); log_q_beta = log q(reverse share) − log q(forward share).
  const double a = gamma_ / K, mass = beta_[c] + beta_[k];
  if (!(beta_[c] > 0 && beta_[k] > 0 && mass > 0)) return false;
  Eigen::VectorXd beta_new = beta_;
  double log_q_beta = 0;
  if (split) {
    const double u = dist::uniform_open01(rng);
    beta_new[c] = u * mass;
    beta_new[k] = (1 - u) * mass;
    log_q_beta = log_share_density(a, beta_[k] / mass);
  } else {
    const double v = std::exp(std::log(dist::uniform_open01(rng)) / a);
    beta_new[c] = (1 - v) * mass;
    beta_new[k] = v * mass;
    log_q_beta = -log_share_density(a, v);
  }
  if (!(beta_new[c] > 0 && beta_new[k] > 0)) return false;
  // The restricted scans run in the split configuration: under the proposed β for a split, the
  // current β for a merge's reverse split.
  const Eigen::VectorXd& bs = split ? beta_new : beta_;

  // The members: every position labelled c (split) or c or k (merge) but the anchors, in order.
  std::vector<std::pair<int, int>> members;
  for (int e = 0; e < E; ++e)
    for (int q = 0; q < static_cast<int>(s_[static_cast<size_t>(e)].size()); ++q) {
      const int l = s_[static_cast<size_t>(e)][static_cast<size_t>(q)];
      if ((l == c || l == k) && !(e == ei && q == qi) && !(e == ej && q == qj)) members.emplace_back(e, q);
    }
  // The launch: anchors i → c, j → k, members uniformly at random; then its counts and totals.
  std::vector<std::vector<int>> w = s_;
  w[static_cast<size_t>(ej)][static_cast<size_t>(qj)] = k;
  for (const auto& [e, q] : members) w[static_cast<size_t>(e)][static_cast<size_t>(q)] = dist::uniform01_fast(rng) < 0.5 ? c : k;
  Counts n = count_states(data_, w, K);
  const int X = spec.num_inputs;
  std::vector<int> trans_total(static_cast<size_t>(X * K), 0);
  for (int r = 0; r < X * K; ++r)
    for (int l = 0; l < K; ++l) trans_total[static_cast<size_t>(r)] += n.trans[static_cast<size_t>(r * K + l)];
  std::vector<std::vector<int>> emis_total(spec.channels.size());
  for (size_t ch = 0; ch < spec.channels.size(); ++ch) {
    const int Y = spec.channels[ch].num_symbols;
    emis_total[ch].assign(n.emis[ch].size() / static_cast<size_t>(Y), 0);
    for (size_t r = 0; r < emis_total[ch].size(); ++r)
      for (int y = 0; y < Y; ++y) emis_total[ch][r] += n.emis[ch][r * static_cast<size_t>(Y) + static_cast<size_t>(y)];
  }
  const int start_total = static_cast<int>(std::count_if(w.begin(), w.end(), [](const auto& v) { return !v.empty(); }));

  // Position (e, q)'s factors under label l: the transition into it (or the start), the one out
  // of it, its emissions. `apply` adds (d = +1) or removes (d = −1) their counts; `log_insert`
  // is their collapsed predictive log probability with q's own counts removed, which is
  // log p(S with s_q = l, Y) up to a constant that is the same for every l.
  const auto apply = [&](int e, int q, int l, int d) {
    const auto& ep = data_.episodes[static_cast<size_t>(e)];
    const auto& s = w[static_cast<size_t>(e)];
    if (q == 0) {
      n.start[static_cast<size_t>(l)] += d;
    } else {
      const int row = ep.inputs[static_cast<size_t>(q - 1)] * K + s[static_cast<size_t>(q - 1)];
      n.trans[static_cast<size_t>(row * K + l)] += d;
      trans_total[static_cast<size_t>(row)] += d;
    }
    if (q + 1 < static_cast<int>(s.size())) {
      const int row = ep.inputs[static_cast<size_t>(q)] * K + l;
      n.trans[static_cast<size_t>(row * K + s[static_cast<size_t>(q + 1)])] += d;
      trans_total[static_cast<size_t>(row)] += d;
    }
    for (int i = emit_off_[static_cast<size_t>(e)][static_cast<size_t>(q)]; i < emit_off_[static_cast<size_t>(e)][static_cast<size_t>(q + 1)]; ++i) {
      const Emission& em = emit_[static_cast<size_t>(i)];
      const int row = em.row * K + l;
      n.emis[static_cast<size_t>(em.channel)][static_cast<size_t>(row * spec.channels[static_cast<size_t>(em.channel)].num_symbols + em.symbol)] += d;
      emis_total[static_cast<size_t>(em.channel)][static_cast<size_t>(row)] += d;
    }
  };
  const auto log_insert = [&](int e, int q, int l) {
    const auto& ep = data_.episodes[static_cast<size_t>(e)];
    const auto& s = w[static_cast<size_t>(e)];
    double lp;
    int in_row = -1;
    if (q == 0) {
      lp = std::log((n.start[static_cast<size_t>(l)] + alpha0_ * bs[l]) / (start_total + alpha0_));
    } else {
      in_row = ep.inputs[static_cast<size_t>(q - 1)] * K + s[static_cast<size_t>(q - 1)];
      lp = std::log((n.trans[static_cast<size_t>(in_row * K + l)] + alpha0_ * bs[l]) / (trans_total[static_cast<size_t>(in_row)] + alpha0_));
    }
    if (q + 1 < static_cast<int>(s.size())) {
      const int out_row = ep.inputs[static_cast<size_t>(q)] * K + l, next = s[static_cast<size_t>(q + 1)];
      const int same = out_row == in_row ? 1 : 0;  // the transition into q already sits in this row
      lp += std::log((n.trans[static_cast<size_t>(out_row * K + next)] + (same && next == l ? 1 : 0) + alpha0_ * bs[next]) /
                     (trans_total[static_cast<size_t>(out_row)] + same + alpha0_));
    }
    for (int i = emit_off_[static_cast<size_t>(e)][static_cast<size_t>(q)]; i < emit_off_[static_cast<size_t>(e)][static_cast<size_t>(q + 1)]; ++i) {
      const Emission& em = emit_[static_cast<size_t>(i)];
      const int Y = spec.channels[static_cast<size_t>(em.channel)].num_symbols, row = em.row * K + l;
      const double H = options_.channel_prior(static_cast<size_t>(em.channel));
      lp += std::log((n.emis[static_cast<size_t>(em.channel)][static_cast<size_t>(row * Y + em.symbol)] + H) /
                     (emis_total[static_cast<size_t>(em.channel)][static_cast<size_t>(row)] + Y * H));
    }
    return lp;
  };
  // One restricted Gibbs scan over the members, each given all the others; `to` makes every
  // member take its label there instead of a draw. Returns the log probability of the labels the
  // scan ends with, NaN when a conditional cannot be normalised.
  const auto scan = [&](const std::vector<std::vector<int>>* to) {
    double lq = 0;
    for (const auto& [e, q] : members) {
      int& label = w[static_cast<size_t>(e)][static_cast<size_t>(q)];
      apply(e, q, label, -1);
      const double lc = log_insert(e, q, c), lk = log_insert(e, q, k);
      const double top = std::max(lc, lk);
      if (!std::isfinite(top)) return std::numeric_limits<double>::quiet_NaN();
      const double lse = top + std::log(std::exp(lc - top) + std::exp(lk - top));
      label = to ? (*to)[static_cast<size_t>(e)][static_cast<size_t>(q)] : (std::log(dist::uniform_open01(rng)) < lc - lse ? c : k);
      lq += (label == c ? lc : lk) - lse;
      apply(e, q, label, +1);
    }
    return lq;
  };
  for (int i = 0; i + 1 < kSplitMergeScans; ++i)
    if (std::isnan(scan(nullptr))) return false;
  // Split: the final scan proposes; merge: the probability that the reverse split's final scan
  // reaches the current labels.
  const double log_q_scan = scan(split ? nullptr : &s_);
  if (std::isnan(log_q_scan)) return false;

  std::vector<std::vector<int>> proposal;
  if (split) {
    proposal = std::move(w);
  } else {
    proposal = s_;
    for (auto& v : proposal)
      for (int& l : v) l = l == k ? c : l;
  }
  const double log_current = log_joint(s_) + log_beta_prior(beta_);
  const Eigen::VectorXd beta_old = beta_;
  beta_ = beta_new;  // log_joint reads α0 β from the chain
  const double log_proposed = log_joint(proposal) + log_beta_prior(beta_new);
  // Choosing the labels: a split picks k among the free labels, a merge is determined by i and j.
  const double free_count = static_cast<double>(free_labels.size());
  const double log_choice = split ? std::log(free_count) : -std::log(free_count + 1);
  const double log_accept = log_proposed - log_current + log_choice + log_q_beta + (split ? -log_q_scan : log_q_scan);
  if (std::log(dist::uniform_open01(rng)) < log_accept) {
    s_ = std::move(proposal);
    return true;
  }
  beta_ = beta_old;
  return false;
}

void FiniteGibbsChain::set_likelihood_power(double power) {
  if (!options_.weak_limit) throw std::invalid_argument("gibbs_finite: tempering needs the weak-limit prior");
  if (!(std::isfinite(power) && power > 0 && power <= 1))
    throw std::invalid_argument("gibbs_finite: the likelihood power must be in (0, 1] (got " + std::to_string(power) + ")");
  power_ = power;
}

double FiniteGibbsChain::emission_log_likelihood() const {
  double ll = 0;
  for (size_t e = 0; e < s_.size(); ++e)
    for (int q = 0; q < static_cast<int>(s_[e].size()); ++q)
      for (int i = emit_off_[e][static_cast<size_t>(q)]; i < emit_off_[e][static_cast<size_t>(q + 1)]; ++i) {
        const Emission& em = emit_[static_cast<size_t>(i)];
        ll += std::log(emis_[static_cast<size_t>(em.channel)][static_cast<size_t>(em.row)](s_[e][static_cast<size_t>(q)], em.symbol));
      }
  return ll;
}

void FiniteGibbsChain::set_hyper(const Eigen::VectorXd& beta, double alpha0, double gamma) {
  if (!options_.weak_limit) throw std::invalid_argument("gibbs_finite: set_hyper needs the weak-limit prior");
  if (beta.size() != K_ || !beta.allFinite() || (beta.array() < 0).any() || std::abs(beta.sum() - 1.0) > 1e-9)
    throw std::invalid_argument("gibbs_finite: set_hyper: beta must be a probability vector over the K states");
  if (!positive_finite(alpha0) || !positive_finite(gamma))
    throw std::invalid_argument("gibbs_finite: set_hyper: alpha0 and gamma must be finite and positive");
  beta_ = beta;
  alpha0_ = alpha0;
  gamma_ = gamma;
  update_stats();
}

double FiniteGibbsChain::log_joint(const std::vector<std::vector<int>>& S) const {
  const IohmmSpec& spec = data_.spec;
  const int K = K_, X = spec.num_inputs;
  if (S.size() != data_.episodes.size())
    throw std::invalid_argument("gibbs_finite: log_joint needs one state sequence per episode");
  for (size_t e = 0; e < S.size(); ++e) {
    if (static_cast<int>(S[e].size()) != data_.episodes[e].num_states(spec))
      throw std::invalid_argument("gibbs_finite: log_joint: episode " + std::to_string(e) + " has the wrong number of states");
    for (int k : S[e])
      if (k < 0 || k >= K) throw std::invalid_argument("gibbs_finite: log_joint: a state is out of range");
  }
  const Counts n = count_states(data_, S, K);
  std::vector<double> alpha(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) alpha[static_cast<size_t>(k)] = start_prior(k);
  double lp = log_dirichlet_multinomial(alpha.data(), n.start.data(), K);
  for (int x = 0; x < X; ++x)
    for (int j = 0; j < K; ++j) {
      for (int k = 0; k < K; ++k)
        alpha[static_cast<size_t>(k)] =
            transition_prior(k) + (pseudo_.transitions.empty() ? 0.0 : pseudo_.transitions[static_cast<size_t>(x)](j, k));
      lp += log_dirichlet_multinomial(alpha.data(), n.trans.data() + static_cast<std::ptrdiff_t>((x * K + j) * K), K);
    }
  for (size_t c = 0; c < spec.channels.size(); ++c) {
    const int Y = spec.channels[c].num_symbols;
    std::vector<double> ay(static_cast<size_t>(Y));
    for (size_t r = 0; r < emis_[c].size(); ++r)
      for (int k = 0; k < K; ++k) {
        for (int y = 0; y < Y; ++y)
          ay[static_cast<size_t>(y)] = options_.channel_prior(c) + (pseudo_.emissions.empty() ? 0.0 : pseudo_.emissions[c][r](k, y));
        lp += log_dirichlet_multinomial(ay.data(), n.emis[c].data() + static_cast<std::ptrdiff_t>((static_cast<int>(r) * K + k) * Y), Y);
      }
  }
  return lp;
}

HdpParameters FiniteGibbsChain::parameters() const {
  // Weak limit: keep the visited states; the others become the remainder.
  return options_.weak_limit ? keep_states(full_parameters(), visited()) : full_parameters();
}

std::vector<char> FiniteGibbsChain::visited() const {
  std::vector<char> used(static_cast<size_t>(K_), 0);
  for (const auto& s : s_)
    for (int k : s) used[static_cast<size_t>(k)] = 1;
  return used;
}

HdpParameters FiniteGibbsChain::full_parameters() const {
  if (options_.weak_limit) return finite_parameters(start_, trans_, emis_, alpha0_, gamma_, beta_);
  return finite_parameters(start_, trans_, emis_, options_.transitions * K_, 1.0, std::nullopt);
}

void FiniteGibbsChain::set_pseudo_counts(PseudoCounts counts) {
  const IohmmSpec& spec = data_.spec;
  const int K = K_;
  const std::string who = "gibbs_finite: set_pseudo_counts: ";
  if (options_.weak_limit) throw std::logic_error(who + "the weak-limit prior does not take pseudo-counts");
  if (!counts.transitions.empty()) {
    if (static_cast<int>(counts.transitions.size()) != spec.num_inputs)
      throw std::invalid_argument(who + "expected one transition block per input (" + std::to_string(spec.num_inputs) +
                                  "), got " + std::to_string(counts.transitions.size()));
    for (size_t x = 0; x < counts.transitions.size(); ++x) {
      const RowMatrix& C = counts.transitions[x];
      if (C.rows() != K || C.cols() != K + 1)
        throw std::invalid_argument(who + "the transition block of input " + std::to_string(x) + " is " +
                                    std::to_string(C.rows()) + " x " + std::to_string(C.cols()) + ", expected " +
                                    std::to_string(K) + " x " + std::to_string(K + 1));
      if (!C.allFinite() || (C.array() < 0).any())
        throw std::invalid_argument(who + "the transition block of input " + std::to_string(x) +
                                    " has a negative or non-finite entry");
    }
  }
  if (!counts.emissions.empty()) {
    if (counts.emissions.size() != spec.channels.size())
      throw std::invalid_argument(who + "expected one emission set per channel (" + std::to_string(spec.channels.size()) +
                                  "), got " + std::to_string(counts.emissions.size()));
    for (size_t c = 0; c < counts.emissions.size(); ++c) {
      const auto& ch = spec.channels[c];
      if (counts.emissions[c].empty()) {  // none for this channel: zeros keep the sampler uniform
        counts.emissions[c].assign(static_cast<size_t>(ch.num_rows(spec.num_inputs)), RowMatrix::Zero(K, ch.num_symbols));
        continue;
      }
      if (static_cast<int>(counts.emissions[c].size()) != ch.num_rows(spec.num_inputs))
        throw std::invalid_argument(who + "channel " + ch.name + " has " + std::to_string(ch.num_rows(spec.num_inputs)) +
                                    " emission rows per state, got " + std::to_string(counts.emissions[c].size()) + " blocks");
      for (size_t r = 0; r < counts.emissions[c].size(); ++r) {
        const RowMatrix& E = counts.emissions[c][r];
        if (E.rows() != K || E.cols() != ch.num_symbols)
          throw std::invalid_argument(who + "the emission block of channel " + ch.name + ", row " + std::to_string(r) +
                                      " is " + std::to_string(E.rows()) + " x " + std::to_string(E.cols()) + ", expected " +
                                      std::to_string(K) + " x " + std::to_string(ch.num_symbols));
        if (!E.allFinite() || (E.array() < 0).any())
          throw std::invalid_argument(who + "the emission block of channel " + ch.name + ", row " + std::to_string(r) +
                                      " has a negative or non-finite entry");
      }
    }
  }
  pseudo_ = std::move(counts);
}

void FiniteGibbsChain::set_state(const BeamState& state) {
  const IohmmSpec& spec = data_.spec;
  const HdpParameters& p = state.params;
  if (p.K != K_)
    throw std::invalid_argument("gibbs_finite: set_state: the parameters have " + std::to_string(p.K) +
                                " states, the chain " + std::to_string(K_));
  try {
    p.check(spec);
  } catch (const std::logic_error& err) {
    throw std::invalid_argument(std::string("gibbs_finite: set_state: ") + err.what());
  }
  bool remainder = p.start[K_] != 0;
  for (const auto& T : p.transitions) remainder = remainder || (T.col(K_).array() != 0).any();
  if (remainder) throw std::invalid_argument("gibbs_finite: set_state: a finite model has no remainder (column K must be 0)");
  if (state.states.size() != data_.episodes.size())
    throw std::invalid_argument("gibbs_finite: set_state: one state sequence per episode expected");
  for (size_t e = 0; e < state.states.size(); ++e) {
    if (static_cast<int>(state.states[e].size()) != data_.episodes[e].num_states(spec))
      throw std::invalid_argument("gibbs_finite: set_state: episode " + std::to_string(e) + " has the wrong number of states");
    for (int k : state.states[e])
      if (k < 0 || k >= K_) throw std::invalid_argument("gibbs_finite: set_state: a state label is out of range");
  }
  s_ = state.states;
  start_ = p.start.head(K_);
  for (size_t x = 0; x < trans_.size(); ++x) trans_[x] = p.transitions[x].leftCols(K_);
  emis_ = p.emissions;
  stats_.log_joint = log_joint(s_);
}

void FiniteGibbsChain::set_outputs(const IohmmData& data) {
  const IohmmSpec& a = data_.spec;
  const IohmmSpec& b = data.spec;
  bool same = a.num_inputs == b.num_inputs && a.final_state == b.final_state && a.channels.size() == b.channels.size() &&
              data.episodes.size() == data_.episodes.size();
  for (size_t c = 0; same && c < a.channels.size(); ++c)
    same = a.channels[c].num_symbols == b.channels[c].num_symbols && a.channels[c].attach == b.channels[c].attach &&
           a.channels[c].depends_on_input == b.channels[c].depends_on_input;
  for (size_t e = 0; same && e < data.episodes.size(); ++e) same = data.episodes[e].inputs == data_.episodes[e].inputs;
  if (!same) throw std::invalid_argument("gibbs_finite: set_outputs: the new data must have the same spec, inputs and lengths");
  data.validate();
  for (size_t e = 0; e < data.episodes.size(); ++e) data_.episodes[e].outputs = data.episodes[e].outputs;
  compile_layout();
}

// ------------------------------------------------------------------------------------------------

FiniteGibbsKernel::FiniteGibbsKernel(FiniteGibbsOptions options) : options_(std::move(options)) {
  check_concentrations(options_);
}

std::unique_ptr<PriorChain> FiniteGibbsKernel::start(const IohmmData& data, Rng& rng) const {
  return std::make_unique<FiniteGibbsChain>(data, options_, rng);
}

std::unique_ptr<PriorChain> FiniteGibbsKernel::resume(const IohmmData& data, const BeamState& from, Rng& rng) const {
  auto chain = std::make_unique<FiniteGibbsChain>(data, options_, rng);
  if (from.params.K != options_.states) return chain;
  chain->set_state({from.params, continue_states(chain->data(), from, rng)});
  if (options_.weak_limit) chain->set_hyper(from.params.beta.head(from.params.K), from.params.alpha0, from.params.gamma);
  return chain;
}

}  // namespace ppi
