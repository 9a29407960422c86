// Tests of the fixed-size Dirichlet IO-HMM blocked Gibbs sampler (inference/finite_gibbs.hpp).
//
//  * Exact enumeration: on tiny data sets every labelled state sequence S is enumerated and the
//    exact posterior p(S | Y) ∝ p(S, Y) is computed with every row integrated out
//    (Dirichlet–multinomial marginals of the start row, of every (input, state) transition row and
//    of every emission row, pseudo-counts included as part of the prior). The chain's frequencies
//    over S must match: total variation below a bound, a Pearson χ² p-value above 1e-4 on thinned
//    draws, and batch-means |z| < 4.5 per sequence of probability ≥ 0.005.
//  * Geweke (2004): forward (marginal-conditional) simulator written here vs the
//    successive-conditional chain (one sweep, then the outputs redrawn), label-invariant
//    statistics, |z| > 4 fails; a wrong emission prior in the kernel must be caught.
//  * Pseudo-counts, invariants, validation, reproducibility and the stats.
#include <catch2/catch.hpp>
#include <chrono>
#include <functional>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "beam_test_support.hpp"
#include "inference/distributions.hpp"
#include "inference/finite_draw.hpp"
#include "inference/finite_gibbs.hpp"
#include "inference/tempering.hpp"

using namespace ppi;
using namespace ppi::testing;

namespace {

constexpr std::uint64_t kInputStream = 4242;  // the Geweke tests' fixed inputs (two_episode_inputs)

using Sequences = std::vector<std::vector<int>>;

// ---- an independent log p(S, Y) -----------------------------------------------------------------

double log_dm(const std::vector<double>& alpha, const std::vector<int>& n) {
  double sa = 0, lp = 0;
  int N = 0;
  for (std::size_t k = 0; k < alpha.size(); ++k) {
    sa += alpha[k];
    N += n[k];
    lp += std::lgamma(alpha[k] + n[k]) - std::lgamma(alpha[k]);
  }
  return lp + std::lgamma(sa) - std::lgamma(sa + N);
}

/// log p(S, Y) of the finite model with all rows integrated out, written directly from the model.
/// `row_alpha` (K entries), when given, is the Dirichlet parameter of every start and transition
/// row in place of the symmetric o.start and o.transitions (the weak limit given β: α0·β).
double exact_log_joint(const IohmmData& d, const Sequences& S, const FiniteGibbsOptions& o, const PseudoCounts& pc = {},
                       const std::vector<double>* row_alpha = nullptr, double emission_power = 1) {
  const int K = o.states, X = d.spec.num_inputs;
  double lp = 0;
  std::vector<int> n0(static_cast<std::size_t>(K), 0);
  for (const auto& s : S)
    if (!s.empty()) ++n0[static_cast<std::size_t>(s[0])];
  lp += log_dm(row_alpha ? *row_alpha : std::vector<double>(static_cast<std::size_t>(K), o.start), n0);
  for (int x = 0; x < X; ++x)
    for (int j = 0; j < K; ++j) {
      std::vector<int> n(static_cast<std::size_t>(K), 0);
      for (std::size_t e = 0; e < S.size(); ++e)
        for (std::size_t q = 0; q + 1 < S[e].size(); ++q)
          if (d.episodes[e].inputs[q] == x && S[e][q] == j) ++n[static_cast<std::size_t>(S[e][q + 1])];
      std::vector<double> a = row_alpha ? *row_alpha : std::vector<double>(static_cast<std::size_t>(K), o.transitions);
      if (!pc.transitions.empty())
        for (int k = 0; k < K; ++k) a[static_cast<std::size_t>(k)] += pc.transitions[static_cast<std::size_t>(x)](j, k);
      lp += log_dm(a, n);
    }
  for (std::size_t c = 0; c < d.spec.channels.size(); ++c) {
    const auto& ch = d.spec.channels[c];
    for (int r = 0; r < ch.num_rows(X); ++r)
      for (int k = 0; k < K; ++k) {
        std::vector<int> n(static_cast<std::size_t>(ch.num_symbols), 0);
        for (std::size_t e = 0; e < S.size(); ++e)
          for (int t = 0; t < d.episodes[e].size(); ++t) {
            const int row = ch.depends_on_input ? d.episodes[e].inputs[static_cast<std::size_t>(t)] : 0;
            const int q = t + (ch.attach == Attach::next ? 1 : 0);
            if (row == r && S[e][static_cast<std::size_t>(q)] == k) ++n[static_cast<std::size_t>(d.episodes[e].outputs[c][static_cast<std::size_t>(t)])];
          }
        std::vector<double> a(static_cast<std::size_t>(ch.num_symbols), o.channel_prior(c));
        if (!pc.emissions.empty() && !pc.emissions[c].empty())
          for (int y = 0; y < ch.num_symbols; ++y) a[static_cast<std::size_t>(y)] += pc.emissions[c][static_cast<std::size_t>(r)](k, y);
        if (emission_power == 1) {
          lp += log_dm(a, n);
        } else {  // ∫ Dir(E; a) Π_y E_y^{p n_y} dE: the tempered likelihood's marginal
          double sa = 0, sn = 0;
          for (std::size_t y = 0; y < a.size(); ++y) {
            sa += a[y];
            sn += emission_power * n[y];
            lp += std::lgamma(a[y] + emission_power * n[y]) - std::lgamma(a[y]);
          }
          lp += std::lgamma(sa) - std::lgamma(sa + sn);
        }
      }
  }
  return lp;
}

/// log p(S, Y | θ) for fixed rows (for the brute-force likelihood).
double log_joint_given_rows(const IohmmData& d, const Sequences& S, const HdpParameters& p) {
  double lp = 0;
  for (std::size_t e = 0; e < S.size(); ++e) {
    const auto& ep = d.episodes[e];
    const auto& s = S[e];
    if (s.empty()) continue;
    lp += std::log(p.start[s[0]]);
    for (std::size_t q = 0; q + 1 < s.size(); ++q) lp += std::log(p.transitions[static_cast<std::size_t>(ep.inputs[q])](s[q], s[q + 1]));
    for (std::size_t c = 0; c < d.spec.channels.size(); ++c) {
      const auto& ch = d.spec.channels[c];
      for (int t = 0; t < ep.size(); ++t) {
        const int row = ch.depends_on_input ? ep.inputs[static_cast<std::size_t>(t)] : 0;
        const int q = t + (ch.attach == Attach::next ? 1 : 0);
        lp += std::log(p.emissions[c][static_cast<std::size_t>(row)](s[static_cast<std::size_t>(q)], ep.outputs[c][static_cast<std::size_t>(t)]));
      }
    }
  }
  return lp;
}

// ---- enumeration --------------------------------------------------------------------------------

std::vector<int> lengths_of(const IohmmData& d) {
  std::vector<int> L;
  for (const auto& ep : d.episodes) L.push_back(ep.num_states(d.spec));
  return L;
}

/// Every labelled configuration (base-K digits over all positions), in index order.
std::vector<Sequences> all_configurations(const IohmmData& d, int K) {
  const auto L = lengths_of(d);
  const int P = std::accumulate(L.begin(), L.end(), 0);
  std::size_t n = 1;
  for (int i = 0; i < P; ++i) n *= static_cast<std::size_t>(K);
  std::vector<Sequences> out;
  for (std::size_t code = 0; code < n; ++code) {
    std::vector<int> flat(static_cast<std::size_t>(P));
    std::size_t c = code;
    for (int i = P - 1; i >= 0; --i) {
      flat[static_cast<std::size_t>(i)] = static_cast<int>(c % static_cast<std::size_t>(K));
      c /= static_cast<std::size_t>(K);
    }
    out.push_back(split_by(flat, L));
  }
  return out;
}

std::size_t code_of(const Sequences& S, int K) {
  std::size_t code = 0;
  for (const auto& s : S)
    for (int k : s) code = code * static_cast<std::size_t>(K) + static_cast<std::size_t>(k);
  return code;
}

std::vector<double> exact_posterior(const IohmmData& d, const FiniteGibbsOptions& o, const PseudoCounts& pc) {
  const auto configs = all_configurations(d, o.states);
  std::vector<double> lp;
  for (const auto& S : configs) lp.push_back(exact_log_joint(d, S, o, pc));
  const double top = *std::max_element(lp.begin(), lp.end());
  std::vector<double> p;
  double z = 0;
  for (double v : lp) z += std::exp(v - top);
  for (double v : lp) p.push_back(std::exp(v - top) / z);
  return p;
}

struct Config {
  const char* name;
  IohmmData data;
  FiniteGibbsOptions options;
  PseudoCounts pseudo;
};

Config world_config() {
  // Two episodes of 2 and 3 steps: 3 + 4 = 7 positions, 2^7 = 128 labelled sequences.
  IohmmData d = make_data(world_spec(2, 2, 2), {{0, 1}, {1, 1, 0}});
  d.episodes[0].outputs = {{0, 1}, {1, 0}};
  d.episodes[1].outputs = {{1, 1, 0}, {0, 0, 1}};
  FiniteGibbsOptions o;
  o.states = 2;
  o.transitions = 0.8;
  o.start = 1.3;
  o.emission_prior = {0.7, 0.5};
  return {"world model layout, K = 2", d, o, {}};
}

Config policy_config() {
  // iFSC layout (final node dropped): 3 + 3 = 6 positions, 64 labelled sequences.
  IohmmData d = make_data(policy_spec(2, 2), {{0, 1, 1}, {1, 0, 1}});
  d.episodes[0].outputs = {{0, 0, 1}};
  d.episodes[1].outputs = {{1, 1, 0}};
  FiniteGibbsOptions o;
  o.states = 2;
  o.transitions = 1.5;
  o.start = 0.6;
  o.emission_prior = {0.4};
  return {"policy layout, K = 2", d, o, {}};
}

Config pseudo_config() {
  // K = 3 with pseudo-counts on both parts (remainder column set but ignored): 3 + 2 = 5
  // positions, 3^5 = 243 labelled sequences.
  IohmmData d = make_data(world_spec(2, 2, 2), {{0, 1}, {1}});
  d.episodes[0].outputs = {{0, 1}, {1, 1}};
  d.episodes[1].outputs = {{1}, {0}};
  FiniteGibbsOptions o;
  o.states = 3;
  o.transitions = 0.5;
  o.start = 1.0;
  o.emission_prior = {1.0, 0.3};
  PseudoCounts pc;
  pc.transitions.assign(2, RowMatrix::Zero(3, 4));
  pc.transitions[0] << 2.0, 0.0, 0.5, 7.0,  //
      0.0, 1.0, 0.0, 0.0,                    //
      0.3, 0.0, 0.0, 1.0;
  pc.transitions[1](1, 2) = 3.0;
  pc.emissions.resize(2);
  pc.emissions[0].assign(2, RowMatrix::Zero(3, 2));
  pc.emissions[0][1] << 4.0, 0.0,  //
      0.0, 0.0,                     //
      0.0, 2.5;
  // channel 1 (reward) left empty: no pseudo-counts there.
  return {"world model layout, K = 3, with pseudo-counts", d, o, pc};
}

struct ExactResult {
  double tv = 0, z = 0, p_value = 0, seconds = 0;
  bool outside = false;
};

ExactResult compare_with_exact(const Config& cfg, int n, std::uint64_t seed) {
  const auto exact = exact_posterior(cfg.data, cfg.options, cfg.pseudo);
  const auto t0 = std::chrono::steady_clock::now();
  Rng rng = make_rng(seed);
  FiniteGibbsChain chain(cfg.data, cfg.options, rng);
  if (!cfg.pseudo.empty()) chain.set_pseudo_counts(cfg.pseudo);
  for (int i = 0; i < 100; ++i) chain.sweep(rng);
  std::vector<std::size_t> cells;
  cells.reserve(static_cast<std::size_t>(n));
  ExactResult r;
  for (int i = 0; i < n; ++i) {
    chain.sweep(rng);
    const std::size_t c = code_of(chain.states(), cfg.options.states);
    if (c >= exact.size()) r.outside = true;
    cells.push_back(c);
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<double> freq(exact.size(), 0.0), thinned(exact.size(), 0.0);
  for (std::size_t i = 0; i < cells.size(); ++i) {
    freq[cells[i]] += 1.0 / n;
    if (i % 5 == 0) thinned[cells[i]] += 1.0;  // thinned by 5: close to independent draws
  }
  r.tv = total_variation(freq, exact);
  r.z = max_batch_z(cells, exact);
  r.p_value = chi_squared_p_value(thinned, exact);
  return r;
}

// ---- Geweke -------------------------------------------------------------------------------------

/// Forward draw of the whole finite model (rows, states, outputs) given the inputs in `d`.
/// Weak-limit mode: α0, γ from their hyperpriors, β ~ Dir(γ/K), rows ~ Dir(α0 β).
BeamState forward_sample(IohmmData& d, const FiniteGibbsOptions& o, Rng& rng) {
  const int K = o.states, X = d.spec.num_inputs;
  HdpParameters p;
  p.K = K;
  p.alpha0 = o.transitions * K;
  p.gamma = 1.0;
  p.beta = Eigen::VectorXd::Constant(K + 1, 1.0 / K);
  p.beta[K] = 0;
  Eigen::VectorXd start_alpha = Eigen::VectorXd::Constant(K, o.start), row_alpha = Eigen::VectorXd::Constant(K, o.transitions);
  if (o.weak_limit) {
    const auto draw = [&](const Concentration& c) { return c.sampled ? dist::gamma_variate(rng, c.shape, c.rate) : c.value; };
    p.alpha0 = draw(o.weak_limit->alpha0);
    p.gamma = draw(o.weak_limit->gamma);
    p.beta.head(K) = dist::dirichlet(rng, Eigen::VectorXd::Constant(K, p.gamma / K));
    start_alpha = row_alpha = p.alpha0 * p.beta.head(K);
  }
  p.start = Eigen::VectorXd::Zero(K + 1);
  p.start.head(K) = dist::dirichlet(rng, start_alpha);
  for (int x = 0; x < X; ++x) {
    RowMatrix T = RowMatrix::Zero(K, K + 1);
    for (int j = 0; j < K; ++j) T.row(j).head(K) = dist::dirichlet(rng, row_alpha).transpose();
    p.transitions.push_back(T);
  }
  p.emissions.resize(d.spec.channels.size());
  for (std::size_t c = 0; c < d.spec.channels.size(); ++c) {
    const auto& ch = d.spec.channels[c];
    for (int r = 0; r < ch.num_rows(X); ++r) {
      RowMatrix E(K, ch.num_symbols);
      for (int k = 0; k < K; ++k) E.row(k) = dist::dirichlet(rng, Eigen::VectorXd::Constant(ch.num_symbols, o.channel_prior(c))).transpose();
      p.emissions[c].push_back(E);
    }
  }
  BeamState st;
  st.params = p;
  for (const auto& ep : d.episodes) {
    std::vector<int> s(static_cast<std::size_t>(ep.num_states(d.spec)));
    for (std::size_t q = 0; q < s.size(); ++q) {
      if (q == 0)
        s[q] = dist::categorical(rng, p.start, K, 1.0);
      else
        s[q] = dist::categorical(rng, p.transitions[static_cast<std::size_t>(ep.inputs[q - 1])].row(s[q - 1]), K, 1.0);
    }
    st.states.push_back(s);
  }
  sample_outputs(st, d, rng);
  return st;
}

/// Label-invariant statistics of (θ, S, Y).
std::vector<double> statistics(const BeamState& st, const IohmmData& d, const FiniteGibbsOptions& o) {
  const auto& p = st.params;
  const auto& S = st.states;
  std::vector<double> g;
  {
    std::vector<char> used(static_cast<std::size_t>(p.K), 0);
    for (const auto& s : S)
      for (int k : s) used[static_cast<std::size_t>(k)] = 1;
    g.push_back(std::accumulate(used.begin(), used.end(), 0.0));
  }
  const int last0 = static_cast<int>(S[0].size()) - 1;
  for (double x : co_occupancy_statistics(S)) g.push_back(x);
  for (double x : emission_statistics(d, S, p.emissions)) g.push_back(x);
  // Probe: P(symbol 0 of channel 0 at one more step from the last state of episode 0, input 0).
  {
    const int j = S[0][static_cast<std::size_t>(last0)];
    const auto& ch = d.spec.channels[0];
    const auto& E = p.emissions[0][0];
    double pr = 0.0;
    if (ch.attach == Attach::current)
      pr = E(j, 0);
    else
      for (int k = 0; k < p.K; ++k) pr += p.transitions[0](j, k) * E(k, 0);
    g.push_back(pr);
  }
  const int s1 = S[0][0];
  g.push_back(p.start[s1]);
  g.push_back(p.start.maxCoeff());
  g.push_back(p.transitions[static_cast<std::size_t>(d.episodes[0].inputs[0])](s1, S[0][1]));
  g.push_back(exact_log_joint(d, S, o));
  if (o.weak_limit) {
    g.push_back(std::log(p.alpha0));
    g.push_back(std::log(p.gamma));
    g.push_back(p.beta.head(p.K).maxCoeff());
    g.push_back(p.beta[s1]);
  }
  return g;
}

struct Geweke {
  std::vector<double> z;
  double max_abs_z = 0.0;
  double seconds = 0.0;
};

/// The successive-conditional step's move on (states, rows, hyperparameters); the chain's sweep by default.
using SweepFn = std::function<void(FiniteGibbsChain&, Rng&)>;

Geweke run_geweke(const IohmmData& inputs, const FiniteGibbsOptions& model, const FiniteGibbsOptions& kernel, int n_forward,
                  int n_successive, std::uint64_t seed, const SweepFn& sweep = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  Rng rng = make_rng(seed, {1});
  const auto forward = [&] {
    IohmmData d = inputs;
    const BeamState st = forward_sample(d, model, rng);
    return statistics(st, d, model);
  };
  Rng rng2 = make_rng(seed, {2});  // the chain's own stream: it starts from a prior draw
  IohmmData d = inputs;
  const BeamState st0 = forward_sample(d, model, rng2);
  FiniteGibbsChain chain(d, kernel, rng2);
  chain.set_state(st0);
  if (kernel.weak_limit) chain.set_hyper(st0.params.beta.head(st0.params.K), st0.params.alpha0, st0.params.gamma);
  const auto successive = [&] {
    if (sweep)
      sweep(chain, rng2);
    else
      chain.sweep(rng2);
    const BeamState st{chain.full_parameters(), chain.states()};
    sample_outputs(st, d, rng2);
    chain.set_outputs(d);
    return statistics(st, d, model);
  };
  Geweke out;
  out.z = geweke_z_scores(n_forward, forward, n_successive, successive);
  for (double z : out.z) out.max_abs_z = std::max(out.max_abs_z, std::abs(z));
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

FiniteGibbsOptions geweke_options(std::vector<double> H, int K) {
  FiniteGibbsOptions o;
  o.states = K;
  o.transitions = 0.7;
  o.start = 1.2;
  o.emission_prior = std::move(H);
  return o;
}

std::string describe(const Geweke& g) {
  std::string s;
  for (double z : g.z) s += std::to_string(z) + " ";
  return s + "(" + std::to_string(g.seconds) + " s)";
}

}  // namespace

// ---- exact enumeration --------------------------------------------------------------------------

// Thresholds: batch-means |z| < 4.5 per sequence of probability ≥ 0.005 (≤ 243 sequences, t(49)
// tails: a chance failure < 1e-2 per configuration at the worst, far less in practice); χ² on
// the draws thinned by 5, p > 1e-4; TV < 0.02 at 4·10^5 sweeps.
TEST_CASE("finite Gibbs posterior over labelled state sequences matches exact enumeration", "[finite_gibbs][slow]") {
  for (const Config& cfg : {world_config(), policy_config(), pseudo_config()}) {
    CAPTURE(cfg.name);
    const ExactResult r = compare_with_exact(cfg, 400000, 11);
    CAPTURE(r.tv, r.z, r.p_value, r.seconds);
    CHECK_FALSE(r.outside);
    CHECK(r.tv < 0.02);
    CHECK(r.z < 4.5);
    CHECK(r.p_value > 1e-4);
  }
}

TEST_CASE("finite Gibbs matches exact enumeration (fast variant)", "[finite_gibbs]") {
  const ExactResult r = compare_with_exact(world_config(), 40000, 3);
  CAPTURE(r.tv, r.z, r.p_value, r.seconds);
  CHECK_FALSE(r.outside);
  CHECK(r.tv < 0.05);
  CHECK(r.z < 4.5);
}

// ---- Geweke -------------------------------------------------------------------------------------

TEST_CASE("Geweke joint-distribution test of the finite Gibbs kernel, world-model layout", "[finite_gibbs][slow]") {
  const IohmmData inputs = two_episode_inputs(world_spec(2, 2, 2), kInputStream);
  const auto opts = geweke_options({1.0, 0.5}, 3);
  const Geweke g = run_geweke(inputs, opts, opts, 100000, 200000, 2010);
  INFO("z: " << describe(g));
  CHECK(g.max_abs_z < 4.0);
}

TEST_CASE("Geweke joint-distribution test of the finite Gibbs kernel, policy layout", "[finite_gibbs][slow]") {
  const IohmmData inputs = two_episode_inputs(policy_spec(2, 2), kInputStream);
  const auto opts = geweke_options({0.5}, 2);
  const Geweke g = run_geweke(inputs, opts, opts, 100000, 200000, 2012);
  INFO("z: " << describe(g));
  CHECK(g.max_abs_z < 4.0);
}

// Fast variant (2·10^4 forward draws and successive steps, ≈ 1 s). Measured at this size: the
// correct kernel's max |z| over 30 seeds was 1.2–3.1 except one seed at 4.5 (the statistic
// P0(s_1); at full size it stayed below 1.7 over 8 seeds). The wrong emission prior gives
// max |z| ≈ 80 at 2·10^4 steps (the Σ log E(y | s) statistics), so its control runs at 5·10^3.
TEST_CASE("finite Gibbs Geweke test passes the right kernel and catches a wrong emission prior", "[finite_gibbs]") {
  const IohmmData inputs = two_episode_inputs(world_spec(2, 2, 2), kInputStream);
  const auto opts = geweke_options({1.0, 0.5}, 3);
  {
    const Geweke g = run_geweke(inputs, opts, opts, 20000, 20000, 2990);
    INFO("correct kernel z: " << describe(g));
    CHECK(g.max_abs_z < 4.0);
  }
  {
    auto wrong = opts;
    wrong.emission_prior = {2.0, 1.5};  // the "H + 1" bug: rows redrawn from Dir(H + 1 + counts)
    const Geweke g = run_geweke(inputs, opts, wrong, 5000, 5000, 3001);
    INFO("wrong emission prior z: " << describe(g));
    CHECK(g.max_abs_z > 4.0);
  }
}

// ---- pseudo-counts ------------------------------------------------------------------------------

TEST_CASE("finite Gibbs huge pseudo-counts pin their rows to the pseudo-counts' proportions", "[finite_gibbs]") {
  const Config cfg = world_config();
  Rng rng = make_rng(8);
  FiniteGibbsChain chain(cfg.data, cfg.options, rng);
  REQUIRE(chain.accepts_pseudo_counts());
  PseudoCounts pc;
  pc.emissions.resize(2);
  pc.emissions[0].assign(2, RowMatrix::Zero(2, 2));
  pc.emissions[0][1](1, 0) = 0.2e6;  // observation row of input 1, state 1
  pc.emissions[0][1](1, 1) = 0.8e6;
  pc.transitions.assign(2, RowMatrix::Zero(2, 3));
  pc.transitions[0](0, 0) = 0.9e6;  // transition row of input 0, state 0
  pc.transitions[0](0, 1) = 0.1e6;
  pc.transitions[0](0, 2) = 5e6;  // remainder column: ignored by a finite model
  chain.set_pseudo_counts(pc);
  for (int i = 0; i < 20; ++i) {
    chain.sweep(rng);
    const HdpParameters p = chain.parameters();
    REQUIRE_NOTHROW(p.check(cfg.data.spec));
    CHECK(p.emissions[0][1](1, 0) == Approx(0.2).margin(0.003));
    CHECK(p.emissions[0][1](1, 1) == Approx(0.8).margin(0.003));
    CHECK(p.transitions[0](0, 0) == Approx(0.9).margin(0.003));
    CHECK(p.transitions[0](0, 1) == Approx(0.1).margin(0.003));
    CHECK(p.transitions[0](0, 2) == 0.0);
  }
  // Cleared: the row is free again (with Dir(0.7 + few counts) it leaves the pinned value).
  chain.set_pseudo_counts({});
  double far = 0;
  for (int i = 0; i < 50; ++i) {
    chain.sweep(rng);
    far = std::max(far, std::abs(chain.parameters().emissions[0][1](1, 0) - 0.2));
  }
  CHECK(far > 0.05);
}

TEST_CASE("finite Gibbs pseudo-counts of the wrong shape are rejected", "[finite_gibbs]") {
  const Config cfg = world_config();  // K = 2, 2 inputs, channels of 2 symbols
  Rng rng = make_rng(9);
  FiniteGibbsChain chain(cfg.data, cfg.options, rng);
  auto transitions = [](int blocks, int rows, int cols) {
    PseudoCounts pc;
    pc.transitions.assign(static_cast<std::size_t>(blocks), RowMatrix::Zero(rows, cols));
    return pc;
  };
  CHECK_NOTHROW(chain.set_pseudo_counts(transitions(2, 2, 3)));
  CHECK_NOTHROW(chain.set_pseudo_counts({}));
  CHECK_THROWS_AS(chain.set_pseudo_counts(transitions(1, 2, 3)), std::invalid_argument);  // one block per input
  CHECK_THROWS_AS(chain.set_pseudo_counts(transitions(2, 2, 2)), std::invalid_argument);  // K × K, not K × (K + 1)
  CHECK_THROWS_AS(chain.set_pseudo_counts(transitions(2, 3, 4)), std::invalid_argument);
  {
    PseudoCounts pc = transitions(2, 2, 3);
    pc.transitions[1](0, 1) = -1;
    CHECK_THROWS_AS(chain.set_pseudo_counts(pc), std::invalid_argument);
    pc.transitions[1](0, 1) = NAN;
    CHECK_THROWS_AS(chain.set_pseudo_counts(pc), std::invalid_argument);
  }
  {
    PseudoCounts pc;
    pc.emissions.resize(1);  // two channels
    CHECK_THROWS_AS(chain.set_pseudo_counts(pc), std::invalid_argument);
    pc.emissions.resize(2);  // both channels empty: accepted (zeros)
    CHECK_NOTHROW(chain.set_pseudo_counts(pc));
    pc.emissions[1].assign(1, RowMatrix::Zero(2, 2));  // the reward channel has one row per input
    CHECK_THROWS_AS(chain.set_pseudo_counts(pc), std::invalid_argument);
    pc.emissions[1].assign(2, RowMatrix::Zero(2, 3));  // 2 symbols, not 3
    CHECK_THROWS_AS(chain.set_pseudo_counts(pc), std::invalid_argument);
    pc.emissions[1].assign(2, RowMatrix::Zero(2, 2));
    CHECK_NOTHROW(chain.set_pseudo_counts(pc));
  }
}

// ---- invariants, stats, reproducibility, validation ---------------------------------------------

TEST_CASE("finite Gibbs draws are valid K plus 1 layouts with an empty remainder", "[finite_gibbs]") {
  Config one = world_config();
  one.options.states = 1;
  for (const Config& cfg : {world_config(), policy_config(), one}) {
    CAPTURE(cfg.name);
    const FiniteGibbsKernel kernel(cfg.options);
    Rng rng = make_rng(1);
    const auto chain = kernel.start(cfg.data, rng);
    CHECK(chain->stats().iteration == 0);
    for (int i = 0; i < 30; ++i) {
      chain->sweep(rng);
      const HdpParameters p = chain->parameters();
      REQUIRE_NOTHROW(p.check(cfg.data.spec));
      const int K = cfg.options.states;
      CHECK(p.K == K);
      CHECK(p.beta[K] == 0.0);
      CHECK(p.beta[0] == Approx(1.0 / K));
      CHECK(p.start[K] == 0.0);
      for (const auto& T : p.transitions) CHECK((T.col(K).array() == 0).all());
      CHECK(p.alpha0 == Approx(cfg.options.transitions * K));
      CHECK(p.gamma == 1.0);
      const IterationStats st = chain->stats();
      CHECK(st.iteration == i + 1);
      CHECK(st.num_states == K);
      CHECK(st.alpha0 == p.alpha0);
      CHECK(std::isfinite(st.log_likelihood));
      CHECK(std::isfinite(st.log_joint));
    }
  }
}

TEST_CASE("finite Gibbs stats hold the forward log-likelihood and the collapsed log joint", "[finite_gibbs]") {
  for (const Config& cfg : {world_config(), policy_config(), pseudo_config()}) {
    CAPTURE(cfg.name);
    Rng rng = make_rng(21);
    FiniteGibbsChain chain(cfg.data, cfg.options, rng);
    if (!cfg.pseudo.empty()) chain.set_pseudo_counts(cfg.pseudo);
    const auto configs = all_configurations(cfg.data, cfg.options.states);
    for (int i = 0; i < 5; ++i) {
      chain.sweep(rng);
      // log p(Y | rows) by brute force over every state sequence.
      const HdpParameters p = chain.parameters();
      std::vector<double> terms;
      for (const auto& S : configs) terms.push_back(log_joint_given_rows(cfg.data, S, p));
      CHECK(chain.stats().log_likelihood == Approx(dist::log_sum_exp(terms)).epsilon(1e-10));
      CHECK(chain.stats().log_joint == Approx(exact_log_joint(cfg.data, chain.states(), cfg.options, cfg.pseudo)).epsilon(1e-10));
    }
  }
}

TEST_CASE("finite Gibbs with tiny Dirichlet parameters never gives NaN or an empty row", "[finite_gibbs]") {
  IohmmData d = make_data(world_spec(2, 3, 2), {{0, 1, 1, 0, 1}, {1, 0, 0}});
  d.episodes[0].outputs = {{0, 2, 1, 1, 0}, {1, 0, 0, 1, 1}};
  d.episodes[1].outputs = {{2, 2, 0}, {0, 1, 0}};
  FiniteGibbsOptions o;
  o.states = 4;
  o.transitions = 1e-6;
  o.start = 1e-6;
  o.emission_prior = {1e-6, 1e-6};
  Rng rng = make_rng(6);
  FiniteGibbsChain chain(d, o, rng);
  for (int i = 0; i < 300; ++i) {
    chain.sweep(rng);
    const HdpParameters p = chain.parameters();
    REQUIRE_NOTHROW(p.check(d.spec));
    REQUIRE(std::isfinite(chain.stats().log_likelihood));
    REQUIRE(std::isfinite(chain.stats().log_joint));
  }
}

TEST_CASE("finite Gibbs is reproducible for a fixed seed", "[finite_gibbs]") {
  const Config cfg = pseudo_config();
  auto run = [&](std::uint64_t seed) {
    Rng rng = make_rng(seed, {3, 1});
    FiniteGibbsChain chain(cfg.data, cfg.options, rng);
    chain.set_pseudo_counts(cfg.pseudo);
    for (int i = 0; i < 50; ++i) chain.sweep(rng);
    return std::make_pair(chain.states(), chain.parameters());
  };
  const auto a = run(5), b = run(5), c = run(6);
  CHECK(a.first == b.first);
  CHECK(a.second.start == b.second.start);
  for (std::size_t x = 0; x < a.second.transitions.size(); ++x) CHECK(a.second.transitions[x] == b.second.transitions[x]);
  for (std::size_t ch = 0; ch < a.second.emissions.size(); ++ch)
    for (std::size_t r = 0; r < a.second.emissions[ch].size(); ++r) CHECK(a.second.emissions[ch][r] == b.second.emissions[ch][r]);
  CHECK(a.second.start != c.second.start);
}

TEST_CASE("finite Gibbs options and data are validated", "[finite_gibbs]") {
  const Config cfg = world_config();
  auto with = [&](auto change) {
    FiniteGibbsOptions o = cfg.options;
    change(o);
    return o;
  };
  CHECK_THROWS_AS(FiniteGibbsKernel(with([](auto& o) { o.states = 0; })), std::invalid_argument);
  CHECK_THROWS_AS(FiniteGibbsKernel(with([](auto& o) { o.transitions = 0; })), std::invalid_argument);
  CHECK_THROWS_AS(FiniteGibbsKernel(with([](auto& o) { o.start = NAN; })), std::invalid_argument);
  CHECK_THROWS_AS(FiniteGibbsKernel(with([](auto& o) { o.emission_prior = {1.0, -0.5}; })), std::invalid_argument);
  CHECK_THROWS_AS(with([](auto& o) { o.emission_prior = {1.0}; }).validate(cfg.data.spec), std::invalid_argument);
  CHECK_NOTHROW(with([](auto& o) { o.emission_prior = {}; }).validate(cfg.data.spec));
  try {
    with([](auto& o) { o.states = -2; }).validate(cfg.data.spec);
    FAIL("no exception");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("number of states"));
  }
  Rng rng = make_rng(1);
  const FiniteGibbsKernel kernel(with([](auto& o) { o.emission_prior = {1.0, 1.0, 1.0}; }));
  CHECK_THROWS_AS(kernel.start(cfg.data, rng), std::invalid_argument);
  IohmmData bad = cfg.data;
  bad.episodes[0].outputs[0][1] = 2;  // 2 observation symbols
  CHECK_THROWS_AS(FiniteGibbsKernel(cfg.options).start(bad, rng), std::invalid_argument);
}

TEST_CASE("finite Gibbs throws on an episode of probability zero", "[finite_gibbs]") {
  const Config cfg = world_config();  // observation 1 occurs
  Rng rng = make_rng(2);
  FiniteGibbsChain chain(cfg.data, cfg.options, rng);
  HdpParameters p = chain.parameters();
  for (auto& E : p.emissions[kObservationChannel]) {
    E.col(0).setOnes();
    E.col(1).setZero();
  }
  chain.set_state({p, chain.states()});
  try {
    chain.sample_states(rng);
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    CHECK_THAT(e.what(), Catch::Contains("probability zero"));
  }
  // set_state refuses what a finite model cannot hold.
  HdpParameters q = chain.parameters();
  q.transitions[0].row(0) << 0.5, 0.25, 0.25;  // sums to 1, but mass on the remainder column
  CHECK_THROWS_AS(chain.set_state({q, chain.states()}), std::invalid_argument);
}

TEST_CASE("finite Gibbs kernel runs a posterior schedule", "[finite_gibbs]") {
  const Config cfg = policy_config();
  const FiniteGibbsKernel kernel(cfg.options);
  Rng rng = make_rng(17);
  const RunResult r = kernel.sample_posterior(cfg.data, {20, 5, 4}, rng);
  CHECK(r.samples.size() == 5);
  CHECK(r.stats.size() == 40);
  for (const auto& s : r.samples) CHECK_NOTHROW(s.params.check(cfg.data.spec));
}

// ---- weak-limit HDP mode ----------------------------------------------------------------------

namespace {
FiniteGibbsOptions weak_limit_geweke_options(std::vector<double> H, int K) {
  FiniteGibbsOptions o = geweke_options(std::move(H), K);
  o.weak_limit = WeakLimitPrior{};
  o.weak_limit->alpha0 = Concentration::gamma_prior(2.0, 1.0);
  o.weak_limit->gamma = Concentration::gamma_prior(3.0, 1.0);
  return o;
}
}  // namespace

// The statistics add log α0, log γ, max β and β of s_1 to the finite ones. Measured at 2·10^4
// draws each way: max |z| 2.1 (this seed); the control below (the kernel believes γ ~ Ga(6, 1)
// while the model draws Ga(3, 1)) gives |z| ≈ 69 on log γ at 5·10^3.
TEST_CASE("Geweke joint-distribution test of the weak-limit HDP mode", "[finite_gibbs]") {
  const IohmmData inputs = two_episode_inputs(world_spec(2, 2, 2), kInputStream);
  const auto opts = weak_limit_geweke_options({1.0, 0.5}, 3);
  {
    const Geweke g = run_geweke(inputs, opts, opts, 20000, 20000, 5150);
    INFO("weak-limit z: " << describe(g));
    CHECK(g.max_abs_z < 4.0);
  }
  {
    auto wrong = opts;
    wrong.weak_limit->gamma = Concentration::gamma_prior(6.0, 1.0);
    const Geweke g = run_geweke(inputs, opts, wrong, 5000, 5000, 5151);
    INFO("wrong γ prior z: " << describe(g));
    CHECK(g.max_abs_z > 4.0);
  }
}

TEST_CASE("Geweke joint-distribution test of the weak-limit HDP mode, policy layout, long", "[finite_gibbs][slow]") {
  const IohmmData inputs = two_episode_inputs(policy_spec(2, 2), kInputStream);
  const auto opts = weak_limit_geweke_options({0.5}, 4);
  const Geweke g = run_geweke(inputs, opts, opts, 100000, 200000, 5152);
  INFO("z: " << describe(g));
  CHECK(g.max_abs_z < 4.0);
}

TEST_CASE("weak-limit mode: draws keep the visited states and fold the rest into the remainder", "[finite_gibbs]") {
  const IohmmData inputs = two_episode_inputs(world_spec(2, 2, 2), kInputStream);
  Rng rng = make_rng(77);
  IohmmData d = inputs;
  const auto opts = weak_limit_geweke_options({1.0, 0.5}, 12);  // far more states than 8 positions can visit
  forward_sample(d, opts, rng);
  FiniteGibbsChain chain(d, opts, rng);
  CHECK_FALSE(chain.accepts_pseudo_counts());
  CHECK_THROWS_AS(chain.set_pseudo_counts(PseudoCounts{}), std::logic_error);
  for (int i = 0; i < 50; ++i) chain.sweep(rng);
  const HdpParameters p = chain.parameters();
  p.check(d.spec);
  CHECK(p.K == chain.stats().num_states);
  CHECK(p.K < 12);
  CHECK(p.beta[p.K] > 0);
  CHECK(p.alpha0 == chain.alpha0());
  const HdpParameters full = chain.full_parameters();
  full.check(d.spec);
  CHECK(full.K == 12);
  CHECK(full.beta.head(12).sum() == Approx(1.0));
  CHECK_THROWS_AS(chain.set_hyper(Eigen::VectorXd::Constant(12, 0.5), 1.0, 1.0), std::invalid_argument);
  FiniteGibbsOptions bad = opts;
  bad.weak_limit->gamma = Concentration::fixed(-1.0);
  CHECK_THROWS_AS(FiniteGibbsChain(d, bad, rng), std::invalid_argument);
}

TEST_CASE("weak-limit mode: the random start labels every position with one of the first K0 states", "[finite_gibbs]") {
  const IohmmData inputs = two_episode_inputs(world_spec(2, 2, 2), kInputStream);
  Rng rng = make_rng(78);
  IohmmData d = inputs;
  auto opts = weak_limit_geweke_options({1.0, 0.5}, 12);
  forward_sample(d, opts, rng);
  const auto largest_label = [](const FiniteGibbsChain& c) {
    int m = -1;
    for (const auto& s : c.states())
      for (int k : s) m = std::max(m, k);
    return m;
  };
  int all_below_3 = 0;
  for (int i = 0; i < 20; ++i) {
    opts.initial_states = 3;
    CHECK(largest_label(FiniteGibbsChain(d, opts, rng)) < 3);
    opts.initial_states = 0;  // every one of the 12
    all_below_3 += largest_label(FiniteGibbsChain(d, opts, rng)) < 3 ? 1 : 0;
  }
  CHECK(all_below_3 < 5);  // P(8 positions all below 3 of 12) = 4^-8 each
  opts.initial_states = 13;
  CHECK_THROWS_AS(FiniteGibbsChain(d, opts, rng), std::invalid_argument);
  opts.initial_states = -1;
  CHECK_THROWS_AS(FiniteGibbsChain(d, opts, rng), std::invalid_argument);
}

// ---- weak-limit mode against exact enumeration ----------------------------------------------------

namespace {

/// Weak limit with K = 2 and fixed α0, γ: p(S, Y) = p(Y | S) ∫ p(S | α0 β) Beta(β_0; γ/2, γ/2) dβ_0,
/// the integral by the midpoint rule on 4000 points (γ/2 = 2: a smooth integrand).
std::vector<double> exact_weak_limit_posterior(const IohmmData& d, const FiniteGibbsOptions& o, double emission_power = 1) {
  const double a0 = o.weak_limit->alpha0.value, g = o.weak_limit->gamma.value;
  const int grid = 4000;
  std::vector<double> lp;
  for (const auto& S : all_configurations(d, 2)) {
    std::vector<double> terms;
    for (int i = 0; i < grid; ++i) {
      const double b = (i + 0.5) / grid;
      const std::vector<double> alpha = {a0 * b, a0 * (1 - b)};
      const double log_beta_density = (g / 2 - 1) * (std::log(b) + std::log(1 - b)) - (2 * std::lgamma(g / 2) - std::lgamma(g));
      terms.push_back(exact_log_joint(d, S, o, {}, &alpha, emission_power) + log_beta_density);
    }
    const double top = *std::max_element(terms.begin(), terms.end());
    double s = 0;
    for (double t : terms) s += std::exp(t - top);
    lp.push_back(top + std::log(s / grid));
  }
  const double top = *std::max_element(lp.begin(), lp.end());
  double z = 0;
  for (double v : lp) z += std::exp(v - top);
  std::vector<double> p;
  for (double v : lp) p.push_back(std::exp(v - top) / z);
  return p;
}

Config weak_limit_config() {
  Config c = world_config();
  c.name = "weak limit, world model layout, K = 2, α0 = 1.5, γ = 4";
  c.options.weak_limit = WeakLimitPrior{Concentration::fixed(1.5), Concentration::fixed(4.0), 20};
  return c;
}

struct Agreement {
  double tv = 0, z = 0;
};

/// Runs `step` 100 times, then n times recording `states()` (K = 2); their frequencies against
/// `exact`: total variation and the largest batch-means |z|.
Agreement against_enumeration(const std::function<const Sequences&()>& states, const std::function<void()>& step,
                              const std::vector<double>& exact, int n) {
  for (int i = 0; i < 100; ++i) step();
  std::vector<std::size_t> cells;
  std::vector<double> freq(exact.size(), 0.0);
  for (int i = 0; i < n; ++i) {
    step();
    cells.push_back(code_of(states(), 2));
    freq[cells.back()] += 1.0 / n;
  }
  return {total_variation(freq, exact), max_batch_z(cells, exact)};
}

}  // namespace

TEST_CASE("weak-limit mode matches exact enumeration over labelled state sequences", "[finite_gibbs]") {
  const Config cfg = weak_limit_config();
  const auto exact = exact_weak_limit_posterior(cfg.data, cfg.options);
  Rng rng = make_rng(21);
  FiniteGibbsChain chain(cfg.data, cfg.options, rng);
  const auto [tv, z] = against_enumeration([&]() -> const Sequences& { return chain.states(); }, [&] { chain.sweep(rng); }, exact, 40000);
  CAPTURE(tv, z);
  CHECK(tv < 0.05);
  CHECK(z < 4.5);
  // The symmetric finite prior is a different model: its posterior is measurably elsewhere.
  const auto symmetric = exact_posterior(cfg.data, world_config().options, {});
  CHECK(total_variation(symmetric, exact) > 2 * tv);
}

// ---- split–merge moves (weak limit) ---------------------------------------------------------------

namespace {
/// A kernel whose only move on the states is split–merge: proposals, then β (and α0, γ when
/// sampled) | S, then the rows (for Geweke's output redraw). It is irreducible on its own (a
/// split's final scan reaches every division of a label), so any error in the ratio shows.
void split_merge_only(FiniteGibbsChain& chain, Rng& rng) {
  for (int i = 0; i < 3; ++i) chain.split_merge(rng);
  chain.sample_hyper(rng);
  chain.sample_rows(rng);
}
}  // namespace

// One-off checks of the tests' power (the bugs not kept): dropping the free-label factor log |F|
// from the ratio gives max |z| 38 (split–merge only) and 13 (full sweep) on the Geweke test below
// (K = 2 enumeration cannot see it: |F| ≤ 1 there); dropping the β-share proposal densities gives
// TV 0.15 on the enumeration and |z| 22 / 7 on Geweke.
TEST_CASE("split-merge moves keep the weak-limit posterior: exact enumeration, split-merge the only state move", "[finite_gibbs]") {
  const Config cfg = weak_limit_config();
  const auto exact = exact_weak_limit_posterior(cfg.data, cfg.options);
  Rng rng = make_rng(23);
  FiniteGibbsChain chain(cfg.data, cfg.options, rng);
  int accepted = 0;
  const int n = 40000;
  const auto [tv, z] = against_enumeration(
      [&]() -> const Sequences& { return chain.states(); },
      [&] {
        for (int i = 0; i < 2; ++i) accepted += chain.split_merge(rng) ? 1 : 0;
        chain.sample_hyper(rng);
      },
      exact, n);
  CAPTURE(tv, z, accepted);
  CHECK(accepted > n / 10);  // the moves do move (counted over the burn-in too)
  CHECK(tv < 0.05);
  CHECK(z < 4.5);
}

TEST_CASE("split-merge moves keep the weak-limit joint distribution: Geweke", "[finite_gibbs]") {
  const IohmmData inputs = two_episode_inputs(world_spec(2, 2, 2), kInputStream);
  {  // split–merge alone, K = 4: up to three free labels to choose from
    const auto opts = weak_limit_geweke_options({1.0, 0.5}, 4);
    const Geweke g = run_geweke(inputs, opts, opts, 20000, 20000, 5160, split_merge_only);
    INFO("split-merge only z: " << describe(g));
    CHECK(g.max_abs_z < 4.0);
  }
  {  // the default sweep with two proposals per sweep
    auto opts = weak_limit_geweke_options({1.0, 0.5}, 3);
    opts.weak_limit->split_merge = 2;
    const Geweke g = run_geweke(inputs, opts, opts, 20000, 20000, 5161);
    INFO("sweep with split-merge z: " << describe(g));
    CHECK(g.max_abs_z < 4.0);
  }
}

TEST_CASE("split-merge proposals are validated and counted in the stats", "[finite_gibbs]") {
  const Config cfg = weak_limit_config();
  Rng rng = make_rng(31);
  FiniteGibbsOptions o = cfg.options;
  o.weak_limit->split_merge = -1;
  CHECK_THROWS_AS(FiniteGibbsChain(cfg.data, o, rng), std::invalid_argument);
  o.weak_limit->split_merge = 5;
  FiniteGibbsChain chain(cfg.data, o, rng);
  int accepted = 0;
  for (int i = 0; i < 200; ++i) {
    chain.sweep(rng);
    CHECK(chain.stats().split_merge_accepted >= 0);
    CHECK(chain.stats().split_merge_accepted <= 5);
    accepted += chain.stats().split_merge_accepted;
  }
  CHECK(accepted > 0);
  FiniteGibbsChain finite(cfg.data, world_config().options, rng);
  CHECK_THROWS_AS(finite.split_merge(rng), std::logic_error);
}

// ---- parallel tempering (weak limit) ----------------------------------------------------------------

TEST_CASE("a tempered replica targets the tempered posterior: exact enumeration at power 0.4", "[finite_gibbs]") {
  const Config cfg = weak_limit_config();
  const auto tempered = exact_weak_limit_posterior(cfg.data, cfg.options, 0.4);
  const auto posterior = exact_weak_limit_posterior(cfg.data, cfg.options);
  CHECK(total_variation(tempered, posterior) > 0.1);  // the two targets differ measurably
  Rng rng = make_rng(25);
  FiniteGibbsChain chain(cfg.data, cfg.options, rng);
  chain.set_likelihood_power(0.4);
  CHECK(chain.likelihood_power() == 0.4);
  const auto [tv, z] = against_enumeration([&]() -> const Sequences& { return chain.states(); }, [&] { chain.sweep(rng); }, tempered, 40000);
  CAPTURE(tv, z);
  CHECK(tv < 0.05);
  CHECK(z < 4.5);
  CHECK_THROWS_AS(chain.split_merge(rng), std::logic_error);
  CHECK_THROWS_AS(chain.set_likelihood_power(0), std::invalid_argument);
  CHECK_THROWS_AS(chain.set_likelihood_power(1.5), std::invalid_argument);
}

// One-off check of the test's power (the bug not kept): the swap ratio with its sign flipped gives
// TV 0.15 and |z| 28.
TEST_CASE("parallel tempering keeps the posterior at its cold level: exact enumeration", "[finite_gibbs]") {
  const Config cfg = weak_limit_config();
  const auto exact = exact_weak_limit_posterior(cfg.data, cfg.options);
  Rng rng = make_rng(27);
  TemperedGibbsChain chain(cfg.data, cfg.options, {3, 0.2}, rng);
  const int n = 40000;
  const auto [tv, z] =
      against_enumeration([&]() -> const Sequences& { return chain.cold().states(); }, [&] { chain.sweep(rng); }, exact, n);
  CAPTURE(tv, z, chain.swaps_accepted()[0], chain.swaps_accepted()[1]);
  CHECK(tv < 0.05);
  CHECK(z < 4.5);
  for (std::size_t k = 0; k < 2; ++k) {  // both pairs swap, neither always
    CHECK(chain.swaps_accepted()[k] > chain.swaps_proposed()[k] / 20);
    CHECK(chain.swaps_accepted()[k] < chain.swaps_proposed()[k]);
  }
  CHECK(chain.cold().likelihood_power() == 1.0);
  CHECK(chain.stats().swaps_accepted == chain.swaps_accepted()[0] + chain.swaps_accepted()[1]);
  CHECK(chain.stats().iteration == n + 100);
}

TEST_CASE("tempering settings are validated", "[finite_gibbs]") {
  CHECK((TemperingOptions{4, 0.125}.powers() == std::vector<double>{1.0, 0.5, 0.25, 0.125}));
  CHECK((TemperingOptions{1, 0.5}.powers() == std::vector<double>{1.0}));
  CHECK_THROWS_AS((TemperingOptions{0, 0.5}.powers()), std::invalid_argument);
  CHECK_THROWS_AS((TemperingOptions{2, 0}.powers()), std::invalid_argument);
  const Config cfg = weak_limit_config();
  Rng rng = make_rng(29);
  FiniteGibbsOptions sm = cfg.options;
  sm.weak_limit->split_merge = 2;
  CHECK_THROWS_AS(TemperedGibbsChain(cfg.data, sm, {2, 0.5}, rng), std::invalid_argument);
  CHECK_THROWS_AS(TemperedGibbsChain(cfg.data, world_config().options, {2, 0.5}, rng), std::invalid_argument);
}

TEST_CASE("finite draw: zero rows shaped for the data, and the HDP layout with an empty remainder", "[finite_gibbs]") {
  IohmmSpec spec;
  spec.num_inputs = 2;
  spec.channels = {{"observation", 3, Attach::next, true}, {"action", 2, Attach::current, false}};
  CHECK(spec.channel("action") == 1);
  CHECK(spec.channel("observation") == 0);
  CHECK_THROWS_WITH(spec.channel("reward"), Catch::Contains("no channel 'reward'") && Catch::Contains("observation, action"));
  CHECK_THROWS_AS(FiniteDraw::zeros(spec, 0), std::invalid_argument);
  FiniteDraw d = FiniteDraw::zeros(spec, 2);
  REQUIRE(d.states() == 2);
  REQUIRE(d.transitions.size() == 2);
  REQUIRE(d.emissions.size() == 2);
  CHECK(d.emissions[0].size() == 2);  // one row block per input
  CHECK(d.emissions[1].size() == 1);  // no input dependence
  d.start << 0.25, 0.75;
  for (RowMatrix& T : d.transitions) T << 0.5, 0.5, 0.1, 0.9;
  for (RowMatrix& E : d.emissions[0]) E << 0.2, 0.3, 0.5, 1, 0, 0;
  d.emissions[1][0] << 0.5, 0.5, 0.9, 0.1;
  const HdpParameters p = d.parameters(3.0);
  CHECK_NOTHROW(p.check(spec));
  CHECK(p.K == 2);
  CHECK(p.alpha0 == 3.0);
  CHECK(p.beta[2] == 0.0);
  CHECK(p.beta[0] == 0.5);
  CHECK(p.start[2] == 0.0);
  CHECK(p.transitions[1](1, 1) == 0.9);
  CHECK(p.transitions[1](1, 2) == 0.0);
  Eigen::VectorXd beta(2);
  beta << 0.3, 0.7;
  CHECK(d.parameters(1.0, 2.0, beta).beta.head(2) == beta);
}
