#include "inference/beam_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

#include "inference/distributions.hpp"

namespace ppi {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::span<const double> span_of(const Eigen::VectorXd& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}

void check_concentration(const Concentration& c, const char* name) {
  if (c.sampled) {
    if (!(c.shape > 0 && c.rate > 0 && std::isfinite(c.shape) && std::isfinite(c.rate)))
      throw std::invalid_argument(std::string("BeamSamplerOptions: ") + name + " hyperprior needs shape > 0 and rate > 0");
  } else if (!(c.value > 0 && std::isfinite(c.value))) {
    throw std::invalid_argument(std::string("BeamSamplerOptions: fixed ") + name + " must be finite and > 0");
  }
}

double draw_concentration(const Concentration& c, Rng& rng) {
  return c.sampled ? dist::gamma_variate(rng, c.shape, c.rate) : c.value;
}

// Empty parameter shells for K = 0: β and P0 all remainder, rows with no states.
HdpParameters empty_parameters(const IohmmSpec& spec, double alpha0, double gamma) {
  HdpParameters p;
  p.K = 0;
  p.beta = Eigen::VectorXd::Ones(1);
  p.start = Eigen::VectorXd::Ones(1);
  p.transitions.assign(static_cast<std::size_t>(spec.num_inputs), RowMatrix(0, 1));
  p.emissions.resize(spec.channels.size());
  for (std::size_t c = 0; c < spec.channels.size(); ++c)
    p.emissions[c].assign(static_cast<std::size_t>(spec.channels[c].num_rows(spec.num_inputs)),
                          RowMatrix(0, spec.channels[c].num_symbols));
  p.alpha0 = alpha0;
  p.gamma = gamma;
  return p;
}

// Working parameters are padded: transitions cap × (cap + 1), emissions cap × Y, β and P0 cap + 1.
int capacity_of(const HdpParameters& p) { return static_cast<int>(p.transitions.front().rows()); }

void ensure_capacity(HdpParameters& p, int need) {
  const int cap = capacity_of(p);
  if (need <= cap) return;
  const int nc = std::max({need, 2 * cap, 8});
  const int K = p.K;
  for (auto& T : p.transitions) {
    RowMatrix N = RowMatrix::Zero(nc, nc + 1);
    N.topLeftCorner(K, K + 1) = T.topLeftCorner(K, K + 1);
    T.swap(N);
  }
  for (auto& ch : p.emissions)
    for (auto& E : ch) {
      RowMatrix N = RowMatrix::Zero(nc, E.cols());
      N.topRows(K) = E.topRows(K);
      E.swap(N);
    }
  for (Eigen::VectorXd* v : {&p.beta, &p.start}) {
    Eigen::VectorXd N = Eigen::VectorXd::Zero(nc + 1);
    N.head(K + 1) = v->head(K + 1);
    v->swap(N);
  }
}

// The live block of padded parameters.
HdpParameters crop(const HdpParameters& p) {
  HdpParameters c;
  const int K = p.K;
  c.K = K;
  c.beta = p.beta.head(K + 1);
  c.start = p.start.head(K + 1);
  c.transitions.reserve(p.transitions.size());
  for (const auto& T : p.transitions) c.transitions.emplace_back(T.topLeftCorner(K, K + 1));
  c.emissions.resize(p.emissions.size());
  for (std::size_t ch = 0; ch < p.emissions.size(); ++ch)
    for (const auto& E : p.emissions[ch]) c.emissions[ch].emplace_back(E.topRows(K));
  c.alpha0 = p.alpha0;
  c.gamma = p.gamma;
  return c;
}

// Splits a remainder cell of a DP(α0, β) row when atom K is broken off β:
// ξ ~ Beta(α0 β_K, α0 β_rem'), new cell = ξ·rem, remainder = (1 − ξ)·rem, both in log space.
void split_remainder(double& col_new, double& col_rem, double a, double b, Rng& rng) {
  const double r = col_new;
  if (a == 0.0 && b == 0.0) {  // β_rem underflowed to 0: nothing left to split
    col_new = 0.0;
    col_rem = r;
    return;
  }
  const dist::LogBeta xi = dist::log_beta_variate(rng, a, b);
  col_new = std::exp(xi.log_x) * r;
  col_rem = std::exp(xi.log_1mx) * r;
}

// Breaks atom K off β: ν ~ Beta(1, γ), β_K = ν β_rem, β_rem ← (1 − ν) β_rem.
void split_beta(HdpParameters& p, Rng& rng) {
  const int K = p.K;
  const double brem = p.beta[K];
  const dist::LogBeta nu = dist::log_beta_variate(rng, 1.0, p.gamma);
  p.beta[K] = std::exp(nu.log_x) * brem;
  p.beta[K + 1] = std::exp(nu.log_1mx) * brem;
}

void extend_pseudo_counts(PseudoCounts& pseudo, int K) {
  for (auto& C : pseudo.transitions) {
    C.conservativeResize(K + 1, K + 2);
    for (int j = 0; j < K; ++j) {
      C(j, K + 1) = C(j, K);
      C(j, K) = 0.0;
    }
    C.row(K).setZero();
  }
  for (auto& ch : pseudo.emissions)
    for (auto& E : ch) {
      E.conservativeResize(K + 1, E.cols());
      E.row(K).setZero();
    }
}

// Instantiates state K in full (used by the forward simulator): its rows are drawn from the prior
// with the current β, then β and every row's remainder (P0 when it is a DP row, the old rows and
// the new ones) are split with independent ξ's, as in step 2.
void add_state_full(HdpParameters& p, const IohmmSpec& spec, const BeamSamplerOptions& options, Rng& rng) {
  const int K = p.K;
  ensure_capacity(p, K + 1);
  const double a0 = p.alpha0;
  const Eigen::VectorXd alpha = a0 * p.beta.head(K + 1);  // the CURRENT β (before the split)
  for (auto& T : p.transitions)
    dist::dirichlet(rng, span_of(alpha), std::span<double>(T.row(K).data(), static_cast<std::size_t>(K + 1)));
  for (std::size_t c = 0; c < spec.channels.size(); ++c) {
    const Eigen::VectorXd h = Eigen::VectorXd::Constant(spec.channels[c].num_symbols, options.channel_prior(c));
    for (auto& E : p.emissions[c])
      dist::dirichlet(rng, span_of(h), std::span<double>(E.row(K).data(), static_cast<std::size_t>(h.size())));
  }
  split_beta(p, rng);
  const double a = a0 * p.beta[K], b = a0 * p.beta[K + 1];
  if (options.fixed_start) {
    p.start[K + 1] = p.start[K];
    p.start[K] = 0.0;
  } else {
    split_remainder(p.start[K], p.start[K + 1], a, b, rng);
  }
  for (auto& T : p.transitions)
    for (int j = 0; j <= K; ++j) split_remainder(T(j, K), T(j, K + 1), a, b, rng);
  p.K = K + 1;
}

// Keeps the states with keep[k] (order preserved), in place: dropped β mass and dropped columns
// merge into the remainders. Returns the relabelling (−1 for dropped states).
std::vector<int> prune_in_place(HdpParameters& p, PseudoCounts* pseudo, const std::vector<char>& keep) {
  const int K = p.K;
  std::vector<int> label(static_cast<std::size_t>(K), -1);
  std::vector<int> kept;
  for (int k = 0; k < K; ++k)
    if (keep[static_cast<std::size_t>(k)]) {
      label[static_cast<std::size_t>(k)] = static_cast<int>(kept.size());
      kept.push_back(k);
    }
  const int K2 = static_cast<int>(kept.size());
  if (K2 == K) return label;
  std::vector<int> dropped;
  for (int k = 0; k < K; ++k)
    if (label[static_cast<std::size_t>(k)] < 0) dropped.push_back(k);
  // Rows and columns move to lower indices in increasing order, so reading ahead is safe.
  auto squash_vector = [&](Eigen::VectorXd& v) {
    double rem = v[K];
    for (int k : dropped) rem += v[k];
    for (int i = 0; i < K2; ++i) v[i] = v[kept[static_cast<std::size_t>(i)]];
    v[K2] = rem;
  };
  squash_vector(p.beta);
  squash_vector(p.start);
  for (auto& T : p.transitions)
    for (int i = 0; i < K2; ++i) {
      const int j = kept[static_cast<std::size_t>(i)];
      double rem = T(j, K);
      for (int k : dropped) rem += T(j, k);
      for (int i2 = 0; i2 < K2; ++i2) T(i, i2) = T(j, kept[static_cast<std::size_t>(i2)]);
      T(i, K2) = rem;
    }
  for (auto& ch : p.emissions)
    for (auto& E : ch)
      for (int i = 0; i < K2; ++i)
        if (kept[static_cast<std::size_t>(i)] != i) E.row(i) = E.row(kept[static_cast<std::size_t>(i)]);
  if (pseudo) {  // pseudo-counts are stored compact (K × (K+1)), not padded
    for (auto& C : pseudo->transitions) {
      RowMatrix out(K2, K2 + 1);
      for (int i = 0; i < K2; ++i) {
        const int j = kept[static_cast<std::size_t>(i)];
        double rem = C(j, K);
        for (int k : dropped) rem += C(j, k);
        for (int i2 = 0; i2 < K2; ++i2) out(i, i2) = C(j, kept[static_cast<std::size_t>(i2)]);
        out(i, K2) = rem;
      }
      C.swap(out);
    }
    for (auto& ch : pseudo->emissions)
      for (auto& E : ch) {
        RowMatrix out(K2, E.cols());
        for (int i = 0; i < K2; ++i) out.row(i) = E.row(kept[static_cast<std::size_t>(i)]);
        E.swap(out);
      }
  }
  p.K = K2;
  return label;
}

void check_probability_vector(const double* v, int n, double tol, const std::string& what) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i]) || v[i] < 0.0) throw std::logic_error(what + ": entry " + std::to_string(i) + " is " +
                                                                    std::to_string(v[i]));
    s += v[i];
  }
  if (std::abs(s - 1.0) > tol) throw std::logic_error(what + ": sums to " + std::to_string(s));
}

}  // namespace

// ------------------------------------------------------------------------------------------------

void BeamSamplerOptions::validate(const IohmmSpec& spec) const {
  check_concentration(alpha0, "alpha0");
  check_concentration(gamma, "gamma");
  if (!emission_prior.empty() && emission_prior.size() != spec.channels.size())
    throw std::invalid_argument("BeamSamplerOptions: emission_prior has " + std::to_string(emission_prior.size()) +
                                " entries for " + std::to_string(spec.channels.size()) + " channels");
  for (double h : emission_prior)
    if (!(h > 0 && std::isfinite(h))) throw std::invalid_argument("BeamSamplerOptions: emission priors must be > 0");
  if (initial_states < 1) throw std::invalid_argument("BeamSamplerOptions: initial_states must be >= 1");
  if (max_states < 1) throw std::invalid_argument("BeamSamplerOptions: max_states must be >= 1");
  if (initial_states > max_states) throw std::invalid_argument("BeamSamplerOptions: initial_states must be <= max_states");
  if (hyper_iterations < 0 || init_hyper_rounds < 0)
    throw std::invalid_argument("BeamSamplerOptions: iteration counts must be >= 0");
}

void HdpParameters::check(const IohmmSpec& spec, double tol) const {
  if (K < 0) throw std::logic_error("HdpParameters: negative K");
  if (beta.size() != K + 1 || start.size() != K + 1) throw std::logic_error("HdpParameters: beta/start size != K + 1");
  check_probability_vector(beta.data(), K + 1, tol, "HdpParameters: beta");
  check_probability_vector(start.data(), K + 1, tol, "HdpParameters: start");
  if (!(alpha0 > 0 && std::isfinite(alpha0) && gamma > 0 && std::isfinite(gamma)))
    throw std::logic_error("HdpParameters: alpha0/gamma must be finite and > 0");
  if (static_cast<int>(transitions.size()) != spec.num_inputs)
    throw std::logic_error("HdpParameters: one transition matrix per input expected");
  for (std::size_t x = 0; x < transitions.size(); ++x) {
    const auto& T = transitions[x];
    if (T.rows() != K || T.cols() != K + 1) throw std::logic_error("HdpParameters: transition matrix is not K x (K+1)");
    for (int j = 0; j < K; ++j)
      check_probability_vector(T.row(j).data(), K + 1, tol,
                               "HdpParameters: transition row (input " + std::to_string(x) + ", state " +
                                   std::to_string(j) + ")");
  }
  if (emissions.size() != spec.channels.size()) throw std::logic_error("HdpParameters: one emission set per channel");
  for (std::size_t c = 0; c < emissions.size(); ++c) {
    const auto& ch = spec.channels[c];
    if (static_cast<int>(emissions[c].size()) != ch.num_rows(spec.num_inputs))
      throw std::logic_error("HdpParameters: wrong number of emission rows for channel " + ch.name);
    for (std::size_t r = 0; r < emissions[c].size(); ++r) {
      const auto& E = emissions[c][r];
      if (E.rows() != K || E.cols() != ch.num_symbols)
        throw std::logic_error("HdpParameters: emission matrix of channel " + ch.name + " is not K x symbols");
      for (int k = 0; k < K; ++k)
        check_probability_vector(E.row(k).data(), ch.num_symbols, tol,
                                 "HdpParameters: emission row (channel " + ch.name + ", row " + std::to_string(r) +
                                     ", state " + std::to_string(k) + ")");
    }
  }
}

// ------------------------------------------------------------------------------------------------

BeamSampler::BeamSampler(IohmmData data, BeamSamplerOptions options)
    : data_(std::move(data)), options_(std::move(options)) {
  data_.validate();
  options_.validate(data_.spec);
  compile_layout();
  params_ = empty_parameters(data_.spec, options_.alpha0.initial_value(), options_.gamma.initial_value());
  s_.assign(input_.size(), 0);
}

void BeamSampler::compile_layout() {
  const auto& spec = data_.spec;
  const int C = static_cast<int>(spec.channels.size());
  offset_.assign(1, 0);
  input_.clear();
  emit_row_.clear();
  emit_sym_.clear();
  for (const auto& ep : data_.episodes) {
    const int N = ep.num_states(spec);
    const int base = offset_.back();
    offset_.push_back(base + N);
    input_.resize(static_cast<std::size_t>(base + N), -1);
    emit_row_.resize(static_cast<std::size_t>((base + N) * C), -1);
    emit_sym_.resize(static_cast<std::size_t>((base + N) * C), 0);
    for (int t = 0; t + 1 < N; ++t) input_[static_cast<std::size_t>(base + t)] = ep.inputs[static_cast<std::size_t>(t)];
    for (int c = 0; c < C; ++c) {
      const auto& ch = spec.channels[static_cast<std::size_t>(c)];
      for (int t = 0; t < ep.size(); ++t) {
        const std::size_t i = static_cast<std::size_t>((base + t + (ch.attach == Attach::next ? 1 : 0)) * C + c);
        emit_row_[i] = ch.depends_on_input ? ep.inputs[static_cast<std::size_t>(t)] : 0;
        emit_sym_[i] = ep.outputs[static_cast<std::size_t>(c)][static_cast<std::size_t>(t)];
      }
    }
  }
}

HdpParameters BeamSampler::params() const { return crop(params_); }

std::vector<std::vector<int>> BeamSampler::states() const {
  std::vector<std::vector<int>> out(data_.episodes.size());
  for (std::size_t e = 0; e < out.size(); ++e)
    out[e].assign(s_.begin() + offset_[e], s_.begin() + offset_[e + 1]);
  return out;
}

HdpSample BeamSampler::sample() const {
  HdpSample s;
  s.params = crop(params_);
  s.iteration = iteration_;
  s.log_joint = stats_.log_joint;
  s.log_likelihood = stats_.log_likelihood;
  return s;
}

void BeamSampler::set_state(const BeamState& state) {
  const auto& spec = data_.spec;
  state.params.check(spec);
  if (state.states.size() != data_.episodes.size()) throw std::invalid_argument("BeamSampler::set_state: episode count");
  const auto& p = state.params;
  for (std::size_t e = 0; e < state.states.size(); ++e) {
    const auto& s = state.states[e];
    if (static_cast<int>(s.size()) != offset_[e + 1] - offset_[e])
      throw std::invalid_argument("BeamSampler::set_state: wrong sequence length in episode " + std::to_string(e));
    for (std::size_t t = 0; t < s.size(); ++t) {
      if (s[t] < 0 || s[t] >= p.K) throw std::invalid_argument("BeamSampler::set_state: state out of range");
      if (t == 0 && options_.fixed_start && s[0] != 0)
        throw std::invalid_argument("BeamSampler::set_state: fixed start needs s_1 = 0");
      const double pr = t == 0 ? (options_.fixed_start ? 1.0 : p.start[s[0]])
                               : p.transitions[static_cast<std::size_t>(data_.episodes[e].inputs[t - 1])](s[t - 1], s[t]);
      if (!(pr > 0.0)) throw std::invalid_argument("BeamSampler::set_state: the path has a zero-probability step");
    }
  }
  for (std::size_t e = 0; e < state.states.size(); ++e)
    std::copy(state.states[e].begin(), state.states[e].end(), s_.begin() + offset_[e]);
  params_ = p;
  pseudo_ = {};
}

void BeamSampler::set_outputs(const IohmmData& data) {
  if (data.episodes.size() != data_.episodes.size()) throw std::invalid_argument("BeamSampler::set_outputs: shape");
  for (std::size_t e = 0; e < data.episodes.size(); ++e)
    if (data.episodes[e].inputs != data_.episodes[e].inputs)
      throw std::invalid_argument("BeamSampler::set_outputs: inputs differ in episode " + std::to_string(e));
  IohmmData next = data;
  next.spec = data_.spec;
  next.validate();
  data_ = std::move(next);
  compile_layout();
}

void BeamSampler::set_pseudo_counts(PseudoCounts counts) {
  const auto& spec = data_.spec;
  const int K = params_.K;
  if (!counts.transitions.empty()) {
    if (static_cast<int>(counts.transitions.size()) != spec.num_inputs)
      throw std::invalid_argument("BeamSampler::set_pseudo_counts: one transition block per input expected");
    for (const auto& C : counts.transitions)
      if (C.rows() != K || C.cols() != K + 1 || (C.array() < 0).any() || !C.allFinite())
        throw std::invalid_argument("BeamSampler::set_pseudo_counts: transition block must be K x (K+1), >= 0");
  }
  if (!counts.emissions.empty()) {
    if (counts.emissions.size() != spec.channels.size())
      throw std::invalid_argument("BeamSampler::set_pseudo_counts: one emission set per channel expected");
    for (std::size_t c = 0; c < counts.emissions.size(); ++c) {
      if (counts.emissions[c].empty()) {  // this channel has none: zeros keep the code uniform
        counts.emissions[c].assign(static_cast<std::size_t>(spec.channels[c].num_rows(spec.num_inputs)),
                                   RowMatrix::Zero(K, spec.channels[c].num_symbols));
        continue;
      }
      if (static_cast<int>(counts.emissions[c].size()) != spec.channels[c].num_rows(spec.num_inputs))
        throw std::invalid_argument("BeamSampler::set_pseudo_counts: wrong number of emission rows");
      for (const auto& E : counts.emissions[c])
        if (E.rows() != K || E.cols() != spec.channels[c].num_symbols || (E.array() < 0).any() || !E.allFinite())
          throw std::invalid_argument("BeamSampler::set_pseudo_counts: emission block must be K x symbols, >= 0");
    }
  }
  pseudo_ = std::move(counts);
}

// ------------------------------------------------------------------------------------------------

void BeamSampler::initialise(Rng& rng) {
  const auto& spec = data_.spec;
  iteration_ = 0;
  pseudo_ = {};
  params_ = empty_parameters(spec, options_.alpha0.initial_value(), options_.gamma.initial_value());
  const int P = static_cast<int>(s_.size());
  const int K0 = P > 0 ? options_.initial_states : 0;
  for (std::size_t e = 0; e + 1 < offset_.size(); ++e)
    for (int p = offset_[e]; p < offset_[e + 1]; ++p)
      s_[static_cast<std::size_t>(p)] =
          (options_.fixed_start && p == offset_[e]) ? 0 : std::min(static_cast<int>(dist::uniform01_fast(rng) * K0), K0 - 1);
  params_.K = K0;
  params_.beta = Eigen::VectorXd::Constant(K0 + 1, 1.0 / (K0 + 1));
  params_.start = Eigen::VectorXd::Constant(K0 + 1, 1.0 / (K0 + 1));
  for (auto& T : params_.transitions) T = RowMatrix::Constant(K0, K0 + 1, 1.0 / (K0 + 1));
  for (std::size_t c = 0; c < spec.channels.size(); ++c)
    for (auto& E : params_.emissions[c])
      E = RowMatrix::Constant(K0, spec.channels[c].num_symbols, 1.0 / spec.channels[c].num_symbols);
  stats_ = {};
  prune();
  count();
  for (int r = 0; r < options_.init_hyper_rounds; ++r) {
    sample_tables(rng);
    sample_alpha0(rng);
    sample_gamma(rng);
    sample_beta(rng);
  }
  sample_emissions(rng);
  sample_transitions(rng);
  compute_stats();
}

const IterationStats& BeamSampler::iterate(Rng& rng) {
  ++iteration_;
  stats_ = {};
  stats_.iteration = iteration_;
  slice(rng);
  extend(rng);
  ffbs(rng);
  prune();
  count();
  sample_tables(rng);
  sample_alpha0(rng);
  sample_gamma(rng);
  sample_beta(rng);
  sample_emissions(rng);
  sample_transitions(rng);
  compute_stats();
#ifndef NDEBUG
  crop(params_).check(data_.spec);
#endif
  return stats_;
}

// Step 1: u_1 ~ U(0, P0[s_1]), u_t ~ U(0, T[x_{t-1}](s_{t-1}, s_t)).
void BeamSampler::slice(Rng& rng) {
  u_.resize(s_.size());
  u_min_ = kInf;
  for (std::size_t e = 0; e + 1 < offset_.size(); ++e) {
    for (int p = offset_[e]; p < offset_[e + 1]; ++p) {
      const std::size_t i = static_cast<std::size_t>(p);
      double bound;
      if (p == offset_[e]) {
        if (options_.fixed_start) {
          u_[i] = kInf;  // deterministic start: no slice
          continue;
        }
        bound = params_.start[s_[i]];
      } else {
        bound = params_.transitions[static_cast<std::size_t>(input_[i - 1])](s_[i - 1], s_[i]);
      }
      u_[i] = dist::uniform_open01(rng) * bound;
      u_min_ = std::min(u_min_, u_[i]);
    }
  }
}

// Step 2: instantiate states until no remainder exceeds the smallest slice.
//
// Lazy but exact. A transition j → k is allowed in FFBS only if T(j,k) > u_t ≥ u_min, and every
// row the FFBS does not read is redrawn in step 8 (emission rows in step 7) before anything else
// reads it. Hence:
//  * a row whose remainder is already ≤ u_min need not be split further: every later column of it
//    is ≤ u_min, so its value cannot matter; we give the new column 0 and keep the remainder;
//  * the rows of a new state are drawn as Dir(α0 β) by aggregation: first its remainder share
//    r ~ Beta(α0 β_rem, α0 (1 − β_rem)), then, only if the FFBS reaches the state, the head
//    (1 − r)·Dir(α0 β_1..K) (β of existing atoms does not change during extension);
//  * emission rows of a new state are drawn from the prior only when the FFBS reaches it.
// This turns the O(|X| K²) gamma draws of a naive extension into O(rows still above u_min).
void BeamSampler::extend(Rng& rng) {
  const int X = data_.spec.num_inputs;
  row_pending_.assign(static_cast<std::size_t>(capacity_of(params_) * X), -1);
  head_mass_.assign(row_pending_.size(), 0.0);
  emis_pending_.assign(static_cast<std::size_t>(capacity_of(params_)), 0);
  auto above = [&] {
    const int K = params_.K;
    if (!options_.fixed_start && params_.start[K] > u_min_) return true;
    for (const auto& T : params_.transitions)
      for (int j = 0; j < K; ++j)
        if (T(j, K) > u_min_) return true;
    return false;
  };
  while (above()) {
    if (params_.K >= options_.max_states) {
      stats_.hit_max_states = true;
      break;
    }
    add_state_lazy(rng);
    ++stats_.states_added;
  }
}

void BeamSampler::add_state_lazy(Rng& rng) {
  auto& p = params_;
  const int K = p.K;
  const int X = data_.spec.num_inputs;
  ensure_capacity(p, K + 1);
  const std::size_t need = static_cast<std::size_t>(capacity_of(p) * X);
  if (row_pending_.size() < need) {
    row_pending_.resize(need, -1);
    head_mass_.resize(need, 0.0);
    emis_pending_.resize(static_cast<std::size_t>(capacity_of(p)), 0);
  }
  const double a0 = p.alpha0;
  double b_in = 0.0;
  for (int k = 0; k < K; ++k) b_in += p.beta[k];
  // Rows of the new state: remainder share now, head later (ready_row).
  for (int x = 0; x < X; ++x) {
    auto& T = p.transitions[static_cast<std::size_t>(x)];
    const dist::LogBeta r = dist::log_beta_variate(rng, a0 * p.beta[K], a0 * b_in);
    for (int k = 0; k < K; ++k) T(K, k) = 0.0;
    T(K, K) = std::exp(r.log_x);
    const std::size_t idx = static_cast<std::size_t>(K * X + x);
    row_pending_[idx] = K > 0 ? K : -1;
    head_mass_[idx] = std::exp(r.log_1mx);
  }
  emis_pending_[static_cast<std::size_t>(K)] = 1;
  split_beta(p, rng);
  const double a = a0 * p.beta[K], b = a0 * p.beta[K + 1];
  auto update = [&](double& col, double& next) {
    if (col > u_min_) {
      split_remainder(col, next, a, b, rng);
    } else {
      next = col;
      col = 0.0;
    }
  };
  if (options_.fixed_start) {
    p.start[K + 1] = p.start[K];
    p.start[K] = 0.0;
  } else {
    update(p.start[K], p.start[K + 1]);
  }
  for (auto& T : p.transitions)
    for (int j = 0; j <= K; ++j) update(T(j, K), T(j, K + 1));
  if (!pseudo_.empty()) extend_pseudo_counts(pseudo_, K);
  p.K = K + 1;
}

// Draws the head of a lazily created row if needed, then sorts its above-u_min columns by
// decreasing probability (once per sweep): the forward scan of a row stops at the first column
// below the slice, so it costs O(allowed pairs).
void BeamSampler::ready_row(int x, int j, Rng& rng) {
  const int K = params_.K;
  const int X = data_.spec.num_inputs;
  const std::size_t idx = static_cast<std::size_t>(j * X + x);
  auto& T = params_.transitions[static_cast<std::size_t>(x)];
  if (row_pending_[idx] >= 0) {
    const int Kc = row_pending_[idx];
    const Eigen::VectorXd alpha = params_.alpha0 * params_.beta.head(Kc);
    dist::dirichlet(rng, span_of(alpha), std::span<double>(T.row(j).data(), static_cast<std::size_t>(Kc)));
    T.row(j).head(Kc) *= head_mass_[idx];
    row_pending_[idx] = -1;
  }
  if (order_off_[idx] >= 0) return;
  const double* row = T.row(j).data();
  const int off = static_cast<int>(order_pool_.size());
  for (int k = 0; k < K; ++k)
    if (row[k] > u_min_) order_pool_.push_back(k);
  std::sort(order_pool_.begin() + off, order_pool_.end(), [row](int a, int b) { return row[a] > row[b]; });
  order_off_[idx] = off;
  order_len_[idx] = static_cast<int>(order_pool_.size()) - off;
}

void BeamSampler::ready_emissions(int k, Rng& rng) {
  if (!emis_pending_[static_cast<std::size_t>(k)]) return;
  const auto& spec = data_.spec;
  for (std::size_t c = 0; c < spec.channels.size(); ++c) {
    const Eigen::VectorXd h = Eigen::VectorXd::Constant(spec.channels[c].num_symbols, options_.channel_prior(c));
    for (auto& E : params_.emissions[c])
      dist::dirichlet(rng, span_of(h), std::span<double>(E.row(k).data(), static_cast<std::size_t>(h.size())));
  }
  emis_pending_[static_cast<std::size_t>(k)] = 0;
}

// Step 3: forward filtering over the above-slice pairs (sparse supports), backward sampling.
void BeamSampler::ffbs(Rng& rng) {
  const int K = params_.K;
  const int X = data_.spec.num_inputs;
  if (s_.empty()) return;
  order_off_.assign(static_cast<std::size_t>(K * X), -1);
  order_len_.assign(static_cast<std::size_t>(K * X), 0);
  order_pool_.clear();
  acc_.resize(static_cast<std::size_t>(K));
  mark_.assign(static_cast<std::size_t>(K), 0);
  stamp_ = 0;
  sup_off_.resize(s_.size() + 1);
  sup_k_.clear();
  sup_f_.clear();
  std::vector<int> path;
  std::vector<double> w;
  std::int64_t pairs = 0;
  // Σ log of the normalisers, kept as mantissa × 2^exponent so that each step costs a multiply
  // (renormalised with frexp when it drifts), not a log.
  double evidence_mantissa = 1.0;
  long evidence_exponent = 0;

  // Normalises the support entries [begin, end); false if they sum to 0.
  auto normalise = [&](std::size_t begin) {
    double s = 0.0;
    for (std::size_t i = begin; i < sup_f_.size(); ++i) s += sup_f_[i];
    if (!(s > 0.0)) return false;
    const double inv = 1.0 / s;
    for (std::size_t i = begin; i < sup_f_.size(); ++i) sup_f_[i] *= inv;
    evidence_mantissa *= s;
    if (evidence_mantissa < 1e-150 || evidence_mantissa > 1e150) {
      int ex = 0;
      evidence_mantissa = std::frexp(evidence_mantissa, &ex);
      evidence_exponent += ex;
    }
    return true;
  };
  auto push = [&](int k, double v) {
    if (v > 0.0) {
      sup_k_.push_back(k);
      sup_f_.push_back(v);
    }
  };
  // Emission lookup without the nested containers: base pointer of every (channel, row) matrix
  // (no reallocation can happen during the FFBS: the extension is over).
  const std::size_t C = params_.emissions.size();
  std::vector<const double*> base;
  std::vector<std::size_t> first(C + 1, 0);
  std::vector<int> stride(C);
  for (std::size_t c = 0; c < C; ++c) {
    first[c + 1] = first[c] + params_.emissions[c].size();
    stride[c] = static_cast<int>(data_.spec.channels[c].num_symbols);
    for (const auto& E : params_.emissions[c]) base.push_back(E.data());
  }
  auto emission_of = [&](int p, int k) {
    double v = 1.0;
    for (std::size_t c = 0; c < C; ++c) {
      const std::size_t i = static_cast<std::size_t>(p) * C + c;
      const int row = emit_row_[i];
      if (row < 0) continue;
      v *= base[first[c] + static_cast<std::size_t>(row)][k * stride[c] + emit_sym_[i]];
    }
    return v;
  };
  int* mark = mark_.data();
  double* acc = acc_.data();

  for (std::size_t e = 0; e + 1 < offset_.size(); ++e) {
    const int p0 = offset_[e], p1 = offset_[e + 1];
    if (p1 == p0) continue;
    const std::size_t rollback = sup_k_.size();
    sup_off_[static_cast<std::size_t>(p0)] = static_cast<int>(rollback);
    if (options_.fixed_start) {
      ready_emissions(0, rng);
      push(0, emission_of(p0, 0));
    } else {
      const double u = u_[static_cast<std::size_t>(p0)];
      for (int k = 0; k < K; ++k)
        if (params_.start[k] > u) {
          ready_emissions(k, rng);
          push(k, emission_of(p0, k));
        }
    }
    bool ok = normalise(rollback);
    sup_off_[static_cast<std::size_t>(p0) + 1] = static_cast<int>(sup_k_.size());
    for (int p = p0 + 1; ok && p < p1; ++p) {
      const int x = input_[static_cast<std::size_t>(p - 1)];
      const RowMatrix& T = params_.transitions[static_cast<std::size_t>(x)];
      const double u = u_[static_cast<std::size_t>(p)];
      ++stamp_;
      touched_.clear();
      const int b = sup_off_[static_cast<std::size_t>(p - 1)], end = sup_off_[static_cast<std::size_t>(p)];
      for (int i = b; i < end; ++i) {
        const int j = sup_k_[static_cast<std::size_t>(i)];
        const double fj = sup_f_[static_cast<std::size_t>(i)];
        const std::size_t idx = static_cast<std::size_t>(j * X + x);
        if (order_off_[idx] < 0) ready_row(x, j, rng);
        const double* row = T.row(j).data();
        const int* ord = order_pool_.data() + order_off_[idx];
        const int len = order_len_[idx];
        for (int r = 0; r < len; ++r) {
          const int k = ord[r];
          if (!(row[k] > u)) break;
          if (mark[k] != stamp_) {
            mark[k] = stamp_;
            acc[k] = fj;
            touched_.push_back(k);
          } else {
            acc[k] += fj;
          }
          ++pairs;
        }
      }
      const std::size_t begin = sup_k_.size();
      for (int k : touched_) {
        ready_emissions(k, rng);
        push(k, acc[k] * emission_of(p, k));
      }
      ok = normalise(begin);
      sup_off_[static_cast<std::size_t>(p) + 1] = static_cast<int>(sup_k_.size());
    }
    if (!ok) {
      // Underflow of a long episode's forward pass: keep the old path (always valid under the
      // slices), and count the skip (IterationStats; `ppi posterior` reports it, the tests
      // require none).
      ++stats_.skipped_episodes;
      sup_k_.resize(rollback);
      sup_f_.resize(rollback);
      for (int p = p0; p <= p1; ++p) sup_off_[static_cast<std::size_t>(p)] = static_cast<int>(rollback);
      continue;
    }
    // Backward sampling.
    path.resize(static_cast<std::size_t>(p1 - p0));
    {
      const int b = sup_off_[static_cast<std::size_t>(p1 - 1)], end = sup_off_[static_cast<std::size_t>(p1)];
      const int i = dist::categorical(rng, sup_f_.data() + b, end - b, 1.0);
      path.back() = sup_k_[static_cast<std::size_t>(b + i)];
    }
    for (int p = p1 - 2; p >= p0; --p) {
      const int x = input_[static_cast<std::size_t>(p)];
      const RowMatrix& T = params_.transitions[static_cast<std::size_t>(x)];
      const int next = path[static_cast<std::size_t>(p + 1 - p0)];
      const double u = u_[static_cast<std::size_t>(p + 1)];
      const int b = sup_off_[static_cast<std::size_t>(p)], end = sup_off_[static_cast<std::size_t>(p) + 1];
      w.resize(static_cast<std::size_t>(end - b));
      double total = 0.0;
      for (int i = b; i < end; ++i) {
        const int k = sup_k_[static_cast<std::size_t>(i)];
        const double v = T(k, next) > u ? sup_f_[static_cast<std::size_t>(i)] : 0.0;
        w[static_cast<std::size_t>(i - b)] = v;
        total += v;
      }
      path[static_cast<std::size_t>(p - p0)] = sup_k_[static_cast<std::size_t>(b + dist::categorical(rng, w, end - b, total))];
    }
    std::copy(path.begin(), path.end(), s_.begin() + p0);
  }
  stats_.trellis_pairs = pairs;
  stats_.slice_log_evidence = std::log(evidence_mantissa) + static_cast<double>(evidence_exponent) * std::log(2.0);
}

// Step 4: drop unvisited states, relabel compactly (order kept, so a fixed start stays state 0).
// Rows of kept states that were lazily left undrawn are overwritten in steps 7–8.
void BeamSampler::prune() {
  const int K = params_.K;
  std::vector<char> keep(static_cast<std::size_t>(K), 0);
  for (int s : s_) keep[static_cast<std::size_t>(s)] = 1;
  const std::vector<int> label = prune_in_place(params_, pseudo_.empty() ? nullptr : &pseudo_, keep);
  if (params_.K != K) {
    for (int& s : s_) s = label[static_cast<std::size_t>(s)];
    stats_.states_pruned = K - params_.K;
  }
  stats_.num_states = params_.K;
}

// Step 5: transition, start and emission counts.
void BeamSampler::count() {
  const auto& spec = data_.spec;
  const std::size_t K = static_cast<std::size_t>(params_.K);
  const std::size_t C = spec.channels.size();
  n_.assign(static_cast<std::size_t>(spec.num_inputs) * K * K, 0);
  n0_.assign(K, 0);
  ce_.resize(C);
  for (std::size_t c = 0; c < C; ++c) {
    const auto& ch = spec.channels[c];
    ce_[c].assign(static_cast<std::size_t>(ch.num_rows(spec.num_inputs)) * K * static_cast<std::size_t>(ch.num_symbols), 0);
  }
  for (std::size_t e = 0; e + 1 < offset_.size(); ++e) {
    const int p0 = offset_[e], p1 = offset_[e + 1];
    if (p1 == p0) continue;
    ++n0_[static_cast<std::size_t>(s_[static_cast<std::size_t>(p0)])];
    for (int p = p0; p < p1; ++p) {
      const std::size_t i = static_cast<std::size_t>(p);
      const std::size_t k = static_cast<std::size_t>(s_[i]);
      if (p + 1 < p1)
        ++n_[(static_cast<std::size_t>(input_[i]) * K + k) * K + static_cast<std::size_t>(s_[i + 1])];
      for (std::size_t c = 0; c < C; ++c) {
        const int row = emit_row_[i * C + c];
        if (row < 0) continue;
        const std::size_t Y = static_cast<std::size_t>(spec.channels[c].num_symbols);
        ++ce_[c][(static_cast<std::size_t>(row) * K + k) * Y + static_cast<std::size_t>(emit_sym_[i * C + c])];
      }
    }
  }
}

// Step 6a: tables of every (state, input) restaurant, inputs kept apart, and of the start restaurant.
void BeamSampler::sample_tables(Rng& rng) {
  const int K = params_.K;
  const std::size_t Ku = static_cast<std::size_t>(K);
  const int X = data_.spec.num_inputs;
  const double a0 = params_.alpha0;
  tables_.assign(Ku, 0);
  restaurant_sizes_.clear();
  alpha_tables_ = 0;
  auto cell = [&](int x, int j, int k) {
    return n_[(static_cast<std::size_t>(x) * Ku + static_cast<std::size_t>(j)) * Ku + static_cast<std::size_t>(k)];
  };
  if (options_.inject == InjectedBug::merge_inputs_for_tables) {
    for (int j = 0; j < K; ++j) {
      int nr = 0;
      for (int k = 0; k < K; ++k) {
        int n = 0;
        for (int x = 0; x < X; ++x) n += cell(x, j, k);
        if (n == 0) continue;
        const int m = dist::crt(rng, n, a0 * params_.beta[k]);
        tables_[static_cast<std::size_t>(k)] += m;
        alpha_tables_ += m;
        nr += n;
      }
      if (nr > 0) restaurant_sizes_.push_back(nr);
    }
  } else {
    for (int x = 0; x < X; ++x)
      for (int j = 0; j < K; ++j) {
        int nr = 0;
        for (int k = 0; k < K; ++k) {
          const int n = cell(x, j, k);
          if (n == 0) continue;
          const int m = dist::crt(rng, n, a0 * params_.beta[k]);
          tables_[static_cast<std::size_t>(k)] += m;
          alpha_tables_ += m;
          nr += n;
        }
        if (nr > 0) restaurant_sizes_.push_back(nr);
      }
  }
  int episodes = 0;
  for (int k = 0; k < K; ++k) episodes += n0_[static_cast<std::size_t>(k)];
  if (options_.fixed_start) {
    if (episodes > 0) tables_[0] += 1;  // state 0 is a size-biased pick from β: one top-level table
  } else if (episodes > 0) {
    for (int k = 0; k < K; ++k) {
      if (n0_[static_cast<std::size_t>(k)] == 0) continue;
      const int m = dist::crt(rng, n0_[static_cast<std::size_t>(k)], a0 * params_.beta[k]);
      tables_[static_cast<std::size_t>(k)] += m;
      alpha_tables_ += m;
    }
    restaurant_sizes_.push_back(episodes);
  }
  stats_.total_tables = std::accumulate(tables_.begin(), tables_.end(), 0);
}

// Step 6c: α0 | m, n by auxiliary variables (Teh et al. 2006, appendix A), R_h rounds.
void BeamSampler::sample_alpha0(Rng& rng) {
  const auto& prior = options_.alpha0;
  params_.alpha0 = prior.sampled ? resample_alpha0(rng, params_.alpha0, restaurant_sizes_, alpha_tables_, prior.shape,
                                                   prior.rate, options_.hyper_iterations)
                                 : prior.value;
}

// Step 6d: γ | K, m (Escobar & West 1995) with K = the instantiated dishes (not K + 1), R_h rounds.
void BeamSampler::sample_gamma(Rng& rng) {
  const auto& prior = options_.gamma;
  if (!prior.sampled) {
    params_.gamma = prior.value;
    return;
  }
  int k_dishes = 0;
  for (int t : tables_) k_dishes += t > 0 ? 1 : 0;
  if (options_.inject == InjectedBug::escobar_west_k_plus_one) ++k_dishes;
  params_.gamma = resample_gamma(rng, params_.gamma, k_dishes, stats_.total_tables, prior.shape, prior.rate,
                                 options_.hyper_iterations);
}

// Step 6b: β ~ Dir(m_·1, ..., m_·K, γ).
void BeamSampler::sample_beta(Rng& rng) {
  const int K = params_.K;
  Eigen::VectorXd a(K + 1);
  for (int k = 0; k < K; ++k) a[k] = tables_[static_cast<std::size_t>(k)];
  a[K] = params_.gamma;
  dist::dirichlet(rng, span_of(a), std::span<double>(params_.beta.data(), static_cast<std::size_t>(K + 1)));
}

// Step 7: emission rows from Dir(H + counts [+ pseudo-counts]).
void BeamSampler::sample_emissions(Rng& rng) {
  const auto& spec = data_.spec;
  const std::size_t K = static_cast<std::size_t>(params_.K);
  for (std::size_t c = 0; c < spec.channels.size(); ++c) {
    const int Y = spec.channels[c].num_symbols;
    const double h = options_.channel_prior(c) + (options_.inject == InjectedBug::emission_prior_plus_one ? 1.0 : 0.0);
    const bool has_pseudo = !pseudo_.emissions.empty();
    std::vector<double> a(static_cast<std::size_t>(Y));
    for (std::size_t r = 0; r < params_.emissions[c].size(); ++r) {
      auto& E = params_.emissions[c][r];
      for (std::size_t k = 0; k < K; ++k) {
        const int* cnt = &ce_[c][(r * K + k) * static_cast<std::size_t>(Y)];
        for (int y = 0; y < Y; ++y)
          a[static_cast<std::size_t>(y)] =
              h + cnt[y] + (has_pseudo ? pseudo_.emissions[c][r](static_cast<Eigen::Index>(k), y) : 0.0);
        dist::dirichlet(rng, a, std::span<double>(E.row(static_cast<Eigen::Index>(k)).data(), static_cast<std::size_t>(Y)));
      }
    }
  }
}

// Step 8: T[x](j,·) ~ Dir(α0 β + n [+ pseudo]); P0 ~ Dir(α0 β + n0).
void BeamSampler::sample_transitions(Rng& rng) {
  const int K = params_.K;
  const std::size_t Ku = static_cast<std::size_t>(K);
  const double a0 = params_.alpha0;
  const bool has_pseudo = !pseudo_.transitions.empty();
  std::vector<double> a(Ku + 1);
  for (std::size_t x = 0; x < params_.transitions.size(); ++x) {
    auto& T = params_.transitions[x];
    for (int j = 0; j < K; ++j) {
      const int* cnt = &n_[(x * Ku + static_cast<std::size_t>(j)) * Ku];
      for (std::size_t k = 0; k < Ku; ++k) a[k] = a0 * params_.beta[static_cast<Eigen::Index>(k)] + cnt[k];
      a[Ku] = a0 * params_.beta[K];
      if (has_pseudo)
        for (std::size_t k = 0; k <= Ku; ++k) a[k] += pseudo_.transitions[x](j, static_cast<Eigen::Index>(k));
      dist::dirichlet(rng, a, std::span<double>(T.row(j).data(), Ku + 1));
    }
  }
  if (options_.fixed_start) {
    params_.start.head(K + 1).setZero();
    params_.start[K > 0 ? 0 : K] = 1.0;
  } else {
    for (std::size_t k = 0; k < Ku; ++k) a[k] = a0 * params_.beta[static_cast<Eigen::Index>(k)] + n0_[k];
    a[Ku] = a0 * params_.beta[K];
    dist::dirichlet(rng, a, std::span<double>(params_.start.data(), Ku + 1));
  }
}

void BeamSampler::compute_stats() {
  const auto& spec = data_.spec;
  const int K = params_.K;
  const std::size_t Ku = static_cast<std::size_t>(K);
  const std::size_t C = spec.channels.size();
  stats_.num_states = K;
  stats_.alpha0 = params_.alpha0;
  stats_.gamma = params_.gamma;
  // log p(Y | S, Θ) along the path, from the counts: Σ count · log E.
  double ll = 0.0;
  for (std::size_t c = 0; c < C; ++c) {
    const int Y = spec.channels[c].num_symbols;
    for (std::size_t r = 0; r < params_.emissions[c].size(); ++r) {
      const auto& E = params_.emissions[c][r];
      for (int k = 0; k < K; ++k) {
        const int* cnt = &ce_[c][(r * Ku + static_cast<std::size_t>(k)) * static_cast<std::size_t>(Y)];
        for (int y = 0; y < Y; ++y)
          if (cnt[y] > 0) ll += cnt[y] * std::log(E(k, y));
      }
    }
  }
  stats_.log_likelihood = ll;
  if (!options_.compute_log_joint) {
    stats_.log_joint = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  // log p(S, Y | β, α0, H): Dirichlet–multinomial terms of every restaurant and emission row,
  // pseudo-counts included as part of the prior.
  const double a0 = params_.alpha0;
  double lj = 0.0;
  auto restaurant = [&](const int* cnt, const double* pseudo_row) {
    int nr = 0;
    double total = a0;
    double terms = 0.0;
    for (int k = 0; k < K; ++k) {
      const double h = a0 * params_.beta[k] + (pseudo_row ? pseudo_row[k] : 0.0);
      if (pseudo_row) total += pseudo_row[k];
      if (cnt[k] == 0) continue;
      nr += cnt[k];
      terms += std::lgamma(h + cnt[k]) - std::lgamma(h);
    }
    if (pseudo_row) total += pseudo_row[K];
    if (nr > 0) lj += std::lgamma(total) - std::lgamma(total + nr) + terms;
  };
  for (int x = 0; x < spec.num_inputs; ++x)
    for (int j = 0; j < K; ++j)
      restaurant(&n_[(static_cast<std::size_t>(x) * Ku + static_cast<std::size_t>(j)) * Ku],
                 pseudo_.transitions.empty() ? nullptr : pseudo_.transitions[static_cast<std::size_t>(x)].row(j).data());
  if (!options_.fixed_start && K > 0) restaurant(n0_.data(), nullptr);
  for (std::size_t c = 0; c < C; ++c) {
    const auto& ch = spec.channels[c];
    const int Y = ch.num_symbols;
    const double h = options_.channel_prior(c);
    const bool has_pseudo = !pseudo_.emissions.empty();
    for (int r = 0; r < ch.num_rows(spec.num_inputs); ++r)
      for (int k = 0; k < K; ++k) {
        const int* cnt = &ce_[c][(static_cast<std::size_t>(r) * Ku + static_cast<std::size_t>(k)) * static_cast<std::size_t>(Y)];
        int tot = 0;
        double sum_h = 0.0, terms = 0.0;
        for (int y = 0; y < Y; ++y) {
          const double hy = h + (has_pseudo ? pseudo_.emissions[c][static_cast<std::size_t>(r)](k, y) : 0.0);
          sum_h += hy;
          if (cnt[y] == 0) continue;
          tot += cnt[y];
          terms += std::lgamma(hy + cnt[y]) - std::lgamma(hy);
        }
        if (tot > 0) lj += std::lgamma(sum_h) - std::lgamma(sum_h + tot) + terms;
      }
  }
  stats_.log_joint = lj;
}

// ------------------------------------------------------------------------------------------------

double resample_alpha0(Rng& rng, double alpha0, const std::vector<int>& restaurant_sizes, int tables, double shape,
                       double rate, int rounds) {
  double a0 = alpha0;
  for (int it = 0; it < rounds; ++it) {
    double sum_log_w = 0.0;
    int sum_s = 0;
    for (int nr : restaurant_sizes) {
      if (nr <= 0) continue;  // Beta(·, 0) is degenerate: empty restaurants carry no information
      sum_log_w += dist::log_beta_variate(rng, a0 + 1.0, nr).log_x;
      if (dist::uniform01_fast(rng) * (nr + a0) < nr) ++sum_s;
    }
    a0 = dist::gamma_variate(rng, shape + tables - sum_s, rate - sum_log_w);
    if (!(a0 > 0.0)) a0 = std::numeric_limits<double>::min();  // underflow guard (shape ≥ prior shape > 0)
  }
  return a0;
}

double resample_gamma(Rng& rng, double gamma, int components, int tables, double shape, double rate, int rounds) {
  double g = gamma;
  for (int it = 0; it < rounds; ++it) {
    if (tables == 0) {
      g = dist::gamma_variate(rng, shape, rate);
    } else {
      const double log_eta = dist::log_beta_variate(rng, g + 1.0, tables).log_x;
      const double r = rate - log_eta;
      const double odds = (shape + components - 1.0) / (tables * r);
      const bool upper = dist::uniform01_fast(rng) * (1.0 + odds) < odds;
      g = dist::gamma_variate(rng, shape + components - (upper ? 0.0 : 1.0), r);
    }
    if (!(g > 0.0)) g = std::numeric_limits<double>::min();
  }
  return g;
}

void instantiate_state(HdpParameters& params, const IohmmSpec& spec, const BeamSamplerOptions& options, Rng& rng) {
  if (static_cast<int>(params.transitions.size()) != spec.num_inputs)
    throw std::invalid_argument("instantiate_state: one transition matrix per input expected");
  add_state_full(params, spec, options, rng);
  params = crop(params);
}

HdpParameters keep_states(HdpParameters params, const std::vector<char>& keep) {
  if (static_cast<int>(keep.size()) != params.K) throw std::invalid_argument("keep_states: one flag per state expected");
  prune_in_place(params, nullptr, keep);
  return crop(params);
}

RunResult run_beam_sampler(BeamSampler& sampler, const RunSchedule& schedule, Rng& rng, const RunCallbacks& callbacks) {
  if (schedule.burn_in < 0 || schedule.samples < 0 || schedule.thin < 1)
    throw std::invalid_argument("RunSchedule: burn_in >= 0, samples >= 0 and thin >= 1 required");
  RunResult result;
  sampler.initialise(rng);
  const int total = schedule.total_sweeps();
  result.stats.reserve(static_cast<std::size_t>(total));
  result.samples.reserve(static_cast<std::size_t>(schedule.samples));
  for (int sweep = 1; sweep <= total; ++sweep) {
    if (callbacks.interrupted && callbacks.interrupted()) {
      result.interrupted = true;
      break;
    }
    const IterationStats& st = sampler.iterate(rng);
    result.stats.push_back(st);
    if (st.hit_max_states) ++result.max_state_hits;
    result.skipped_episodes += st.skipped_episodes;
    if (callbacks.on_iteration) callbacks.on_iteration(st);
    if (sweep > schedule.burn_in && (sweep - schedule.burn_in) % schedule.thin == 0)
      result.samples.push_back(sampler.sample());
  }
  return result;
}

BeamState sample_prior(IohmmData& data, const BeamSamplerOptions& options, Rng& rng) {
  const auto& spec = data.spec;
  spec.validate();
  options.validate(spec);
  for (auto& ep : data.episodes) ep.outputs.assign(spec.channels.size(), std::vector<int>(ep.inputs.size(), 0));
  data.validate();
  HdpParameters p =
      empty_parameters(spec, draw_concentration(options.alpha0, rng), draw_concentration(options.gamma, rng));
  // Draws a column from a row (the start row when x < 0) of the infinite matrix, instantiating new
  // states while the uniform falls in the remainder.
  auto draw = [&](int x, int j) {
    auto entry = [&](int k) { return x < 0 ? p.start[k] : p.transitions[static_cast<std::size_t>(x)](j, k); };
    const double u = dist::uniform01_fast(rng);
    double cum = 0.0;
    for (int k = 0; k < p.K; ++k) {
      cum += entry(k);
      if (u < cum) return k;
    }
    for (;;) {
      if (p.K >= options.max_states) throw std::runtime_error("sample_prior: max_states reached");
      add_state_full(p, spec, options, rng);
      cum += entry(p.K - 1);
      if (u < cum) return p.K - 1;
    }
  };
  BeamState st;
  st.states.resize(data.episodes.size());
  for (std::size_t e = 0; e < data.episodes.size(); ++e) {
    const auto& ep = data.episodes[e];
    const int N = ep.num_states(spec);
    auto& s = st.states[e];
    s.resize(static_cast<std::size_t>(N));
    if (N == 0) continue;
    if (options.fixed_start) {
      if (p.K == 0) add_state_full(p, spec, options, rng);
      s[0] = 0;
    } else {
      s[0] = draw(-1, 0);
    }
    for (int t = 1; t < N; ++t)
      s[static_cast<std::size_t>(t)] = draw(ep.inputs[static_cast<std::size_t>(t - 1)], s[static_cast<std::size_t>(t - 1)]);
  }
  std::vector<char> keep(static_cast<std::size_t>(p.K), 0);
  for (const auto& s : st.states)
    for (int k : s) keep[static_cast<std::size_t>(k)] = 1;
  const std::vector<int> label = prune_in_place(p, nullptr, keep);
  for (auto& s : st.states)
    for (int& k : s) k = label[static_cast<std::size_t>(k)];
  if (options.fixed_start) {
    p.start.setZero();
    p.start[p.K > 0 ? 0 : p.K] = 1.0;
  }
  st.params = crop(p);
  sample_outputs(st, data, rng);
  return st;
}

void sample_outputs(const BeamState& state, IohmmData& data, Rng& rng) {
  const auto& spec = data.spec;
  for (std::size_t e = 0; e < data.episodes.size(); ++e) {
    auto& ep = data.episodes[e];
    const auto& s = state.states.at(e);
    ep.outputs.resize(spec.channels.size());
    for (std::size_t c = 0; c < spec.channels.size(); ++c) {
      const auto& ch = spec.channels[c];
      ep.outputs[c].resize(ep.inputs.size());
      for (int t = 0; t < ep.size(); ++t) {
        const int pos = t + (ch.attach == Attach::next ? 1 : 0);
        const int row = ch.depends_on_input ? ep.inputs[static_cast<std::size_t>(t)] : 0;
        const auto& E = state.params.emissions[c][static_cast<std::size_t>(row)];
        const int k = s.at(static_cast<std::size_t>(pos));
        ep.outputs[c][static_cast<std::size_t>(t)] = dist::categorical(rng, E.row(k), static_cast<int>(E.cols()), 1.0);
      }
    }
  }
}

}  // namespace ppi
