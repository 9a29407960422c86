// Exact posterior by enumeration. With α0 and γ fixed, the posterior over
// state sequences, as restricted-growth strings (RGS), is p(S | Y) ∝ p(S) p(Y | S) with the CRF
// marginal p(S) and the collapsed likelihood p(Y | S) computed by brute force over table counts.
//  1. The p(S) routine is first validated against the forward (lazy stick-breaking) simulator
//     with no data: Pearson χ² goodness of fit, p-value > 1e-4 (false-alarm rate 1e-4 per
//     configuration), plus TV < 0.02.
//  2. The beam sampler's RGS frequencies must then match the exact posterior (thresholds below).
// This checks the slice, extension, pruning, start restaurant and FFBS indexing together.
#include <catch2/catch.hpp>
#include <map>

#include "beam_test_support.hpp"
#include "inference/beam_sampler.hpp"

using namespace ppi;
using namespace ppi::testing;

namespace {

struct Config {
  const char* name;
  IohmmData data;
  BeamSamplerOptions options;
};

std::vector<int> lengths_of(const IohmmData& d) {
  std::vector<int> L;
  for (const auto& ep : d.episodes) L.push_back(ep.num_states(d.spec));
  return L;
}

std::vector<double> exact_posterior(const IohmmData& d, const BeamSamplerOptions& o,
                                    const std::vector<std::vector<int>>& strings, bool with_data) {
  std::vector<double> H;
  for (std::size_t c = 0; c < d.spec.channels.size(); ++c) H.push_back(o.channel_prior(c));
  std::vector<double> p;
  double z = 0;
  for (const auto& rgs : strings) {
    const auto S = split_by(rgs, lengths_of(d));
    double w = crf_probability(d, S, o.alpha0.value, o.gamma.value, o.fixed_start);
    if (with_data) w *= collapsed_likelihood(d, S, H);
    p.push_back(w);
    z += w;
  }
  for (double& v : p) v /= z;
  return p;
}

// Index of a string in the enumeration; every sampled string must be there (checked by callers).
std::size_t index_of(const std::map<std::vector<int>, int>& idx, const std::vector<int>& rgs) {
  auto it = idx.find(rgs);
  return it == idx.end() ? idx.size() : static_cast<std::size_t>(it->second);
}

// The string index visited by each of `n` sweeps after `burn` sweeps (index idx.size() = a string
// outside the enumeration, which must never happen).
std::vector<std::size_t> sampler_cells(const Config& cfg, const std::map<std::vector<int>, int>& idx, int burn, int n,
                                       std::uint64_t seed) {
  BeamSampler sampler(cfg.data, cfg.options);
  Rng rng = make_rng(seed);
  sampler.initialise(rng);
  for (int i = 0; i < burn; ++i) sampler.iterate(rng);
  std::vector<std::size_t> cells;
  for (int i = 0; i < n; ++i) {
    sampler.iterate(rng);
    cells.push_back(index_of(idx, rgs_of(sampler.states())));
  }
  return cells;
}

std::vector<double> frequencies(const std::vector<std::size_t>& cells, std::size_t size) {
  std::vector<double> f(size, 0.0);
  for (std::size_t c : cells) f[c] += 1.0 / static_cast<double>(cells.size());
  return f;
}

// Checks sampler against exact: no string outside the enumeration, batch-means max |z| < 4.5 over
// the strings of probability ≥ 0.005, and TV < tv_max.
void compare_with_exact(const Config& cfg, int n, double tv_max, std::uint64_t seed) {
  const auto L = lengths_of(cfg.data);
  const auto strings = all_rgs(std::accumulate(L.begin(), L.end(), 0));
  std::map<std::vector<int>, int> idx;
  for (std::size_t i = 0; i < strings.size(); ++i) idx[strings[i]] = static_cast<int>(i);
  auto exact = exact_posterior(cfg.data, cfg.options, strings, true);
  exact.push_back(0.0);
  const auto cells = sampler_cells(cfg, idx, 200, n, seed);
  const auto freq = frequencies(cells, exact.size());
  CHECK(freq.back() == 0.0);
  const double tv = total_variation(freq, exact);
  const double z = max_batch_z(cells, exact);
  CAPTURE(tv, z);
  CHECK(tv < tv_max);
  CHECK(z < 4.5);
}

Config world_config(bool fixed_start) {
  // Two episodes, lengths 2 and 1: 3 + 2 = 5 positions, Bell(5) = 52 strings.
  IohmmData d = make_data(world_spec(2, 2, 2), {{0, 1}, {0}});
  d.episodes[0].outputs = {{0, 1}, {1, 0}};
  d.episodes[1].outputs = {{1}, {0}};
  BeamSamplerOptions o;
  o.alpha0 = Concentration::fixed(1.0);
  o.gamma = Concentration::fixed(1.5);
  o.emission_prior = {0.7, 0.5};
  o.fixed_start = fixed_start;
  return {fixed_start ? "world model, fixed start" : "world model, start restaurant", d, o};
}

Config policy_config() {
  // iFSC layout: lengths 3 and 2 (final node dropped): 5 positions.
  IohmmData d = make_data(policy_spec(2, 3), {{0, 1, 1}, {1, 0}});
  d.episodes[0].outputs = {{0, 0, 2}};
  d.episodes[1].outputs = {{1, 2}};
  BeamSamplerOptions o;
  o.alpha0 = Concentration::fixed(2.0);
  o.gamma = Concentration::fixed(1.0);
  o.emission_prior = {0.3};
  return {"policy layout", d, o};
}

Config bare_config() {
  // No output channels at all, one episode of 4 inputs (5 states): the posterior is the prior.
  IohmmSpec spec;
  spec.num_inputs = 2;
  IohmmData d = make_data(spec, {{0, 1, 1, 0}});
  BeamSamplerOptions o;
  o.alpha0 = Concentration::fixed(0.8);
  o.gamma = Concentration::fixed(2.0);
  return {"no outputs", d, o};
}

}  // namespace

TEST_CASE("the exact CRF marginal matches the forward simulator with no data", "[beam][slow]") {
  for (Config cfg : {world_config(false), world_config(true), policy_config(), bare_config()}) {
    CAPTURE(cfg.name);
    const int P = [&] {
      int n = 0;
      for (int l : lengths_of(cfg.data)) n += l;
      return n;
    }();
    const auto strings = all_rgs(P);
    std::map<std::vector<int>, int> idx;
    for (std::size_t i = 0; i < strings.size(); ++i) idx[strings[i]] = static_cast<int>(i);
    const auto exact = exact_posterior(cfg.data, cfg.options, strings, false);
    double sum = 0;
    for (double v : exact) sum += v;
    CHECK(sum == Approx(1.0));

    Rng rng = make_rng(2024, {static_cast<std::uint64_t>(P), cfg.options.fixed_start ? 1u : 0u});
    const int n = 200000;
    std::vector<double> counts(strings.size() + 1, 0.0);
    IohmmData d = cfg.data;
    for (int i = 0; i < n; ++i) {
      const BeamState st = sample_prior(d, cfg.options, rng);
      counts[index_of(idx, rgs_of(st.states))] += 1;
    }
    REQUIRE(counts.back() == 0);
    counts.pop_back();
    std::vector<double> freq = counts;
    for (double& v : freq) v /= n;
    CHECK(total_variation(freq, exact) < 0.02);
    CHECK(chi_squared_p_value(counts, exact) > 1e-4);
  }
}

// Statistical thresholds: per string a batch-means z (50 batches) with |z| < 4.5; with ≤ 52
// strings and t(49) tails this fails by chance with probability < 2e-3 per configuration. TV is
// a secondary check: measured Monte Carlo TV noise is ≈ 0.009 at 2·10^5 sweeps (it halves when
// the sweeps are quadrupled: 0.014, 0.0074, 0.0035 at 1e5, 4e5, 1.6e6), so the bound is 0.025.
TEST_CASE("the beam sampler's posterior over state partitions matches exact enumeration", "[beam][slow]") {
  for (Config cfg : {world_config(false), world_config(true), policy_config(), bare_config()}) {
    CAPTURE(cfg.name);
    compare_with_exact(cfg, 200000, 0.025, 77);
  }
}

// Fast variant for the quick loop: one configuration, 2·10^4 sweeps (TV noise ≈ 0.03).
TEST_CASE("beam sampler matches exact enumeration (fast variant)", "[beam]") {
  compare_with_exact(world_config(false), 20000, 0.08, 5);
}
