// Geweke (2004) joint-distribution test of the whole beam-sampler kernel, hyperparameters
// included (Geweke 2004).
//
//  * Marginal-conditional simulator: (α0, γ) from their Ga(2, 2) priors, then β, rows and states
//    lazily by stick-breaking, then the outputs (sample_prior). The inputs are fixed.
//  * Successive-conditional simulator: from one forward draw, repeat one full sampler iteration
//    (pruning included), then redraw the outputs given the new states and emission rows.
//  * Label-invariant test functions g(θ, Y): number of states, equalities of states at pairs of
//    positions, the fraction of self-transitions, α0, γ, per channel Σ log E(y | s) along the
//    path and the count of symbol 0, a probe predictive probability, β and P0 of the first
//    state, the probability of the first transition, β_rem.
//  * For each g: z = (ḡ_mc − ḡ_sc) / sqrt(se_mc² + se_sc²), se_mc iid, se_sc from 50 batch means.
//    The test fails if any |z| > 4. Under a correct sampler, P(|z| > 4) per statistic is
//    ≈ 6e-5 (normal) to ≈ 2e-4 (t with 49 degrees of freedom for the batch-means part); with
//    ~17 statistics the false-alarm rate of one configuration is ≲ 4e-3. Seeds are fixed, so a
//    pass is reproducible.
//  * Negative controls (fast variant, 2·10^4 successive steps): the H + 1 emission bug, the K + 1
//    Escobar–West count and tables from counts merged over inputs must each be caught
//    (max |z| > 4), while the correct kernel at the same size passes.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "beam_test_support.hpp"
#include "inference/beam_sampler.hpp"

using namespace ppi;
using namespace ppi::testing;

namespace {

constexpr std::uint64_t kInputStream = 99;  // the Geweke tests' fixed inputs (two_episode_inputs)

std::vector<double> statistics(const BeamState& st, const IohmmData& d, bool fixed_start) {
  const auto& p = st.params;
  const auto& S = st.states;
  std::vector<double> g;
  g.push_back(p.K);
  const int last0 = static_cast<int>(S[0].size()) - 1;
  for (double x : co_occupancy_statistics(S)) g.push_back(x);
  g.push_back(p.alpha0);
  g.push_back(p.gamma);
  for (double x : emission_statistics(d, S, p.emissions)) g.push_back(x);
  // Probe: P(symbol 0 of channel 0 | one more step from the last state of episode 0 with input 0).
  {
    const int j = S[0][static_cast<std::size_t>(last0)];
    const auto& ch = d.spec.channels[0];
    const auto& E = p.emissions[0][0];
    const int from = ch.attach == Attach::next ? -1 : j;  // current-attached: emitted by j itself
    double pr = 0.0;
    if (from >= 0) {
      pr = E(from, 0);
    } else {
      for (int k = 0; k < p.K; ++k) pr += p.transitions[0](j, k) * E(k, 0);
      pr += p.transitions[0](j, p.K) / ch.num_symbols;
    }
    g.push_back(pr);
  }
  const int s1 = S[0][0];
  g.push_back(p.beta[s1]);
  g.push_back(p.beta[p.K]);
  if (!fixed_start) g.push_back(p.start[s1]);
  g.push_back(p.transitions[static_cast<std::size_t>(d.episodes[0].inputs[0])](s1, S[0][1]));
  return g;
}

struct Geweke {
  std::vector<double> z;
  double max_abs_z = 0.0;
};

Geweke run_geweke(IohmmData inputs, const BeamSamplerOptions& model, const BeamSamplerOptions& kernel, int n_forward,
                  int n_successive, std::uint64_t seed) {
  Rng rng = make_rng(seed, {1});
  const auto forward = [&] {
    IohmmData d = inputs;
    const BeamState st = sample_prior(d, model, rng);
    return statistics(st, d, model.fixed_start);
  };
  Rng rng2 = make_rng(seed, {2});  // the chain's own stream: it starts from a prior draw
  IohmmData d = inputs;
  BeamSampler sampler(d, kernel);
  {
    const BeamState st0 = sample_prior(d, model, rng2);
    sampler.set_outputs(d);
    sampler.set_state(st0);
  }
  const auto successive = [&] {
    sampler.iterate(rng2);
    const BeamState st = sampler.state();
    sample_outputs(st, d, rng2);
    sampler.set_outputs(d);
    return statistics(st, d, model.fixed_start);
  };
  Geweke out;
  out.z = geweke_z_scores(n_forward, forward, n_successive, successive);
  for (double z : out.z) out.max_abs_z = std::max(out.max_abs_z, std::abs(z));
  return out;
}

BeamSamplerOptions geweke_options(std::size_t channels) {
  BeamSamplerOptions o;
  o.alpha0 = Concentration::gamma_prior(2.0, 2.0);
  o.gamma = Concentration::gamma_prior(2.0, 2.0);
  o.emission_prior = channels == 2 ? std::vector<double>{1.0, 0.5} : std::vector<double>{0.5};
  return o;
}

std::string describe(const Geweke& g) {
  std::string s;
  for (double z : g.z) s += std::to_string(z) + " ";
  return s;
}

}  // namespace

TEST_CASE("Geweke joint-distribution test of the world-model kernel", "[beam][slow]") {
  const IohmmData inputs = two_episode_inputs(world_spec(2, 2, 2), kInputStream);
  const auto opts = geweke_options(2);
  const Geweke g = run_geweke(inputs, opts, opts, 100000, 200000, 2010);
  INFO("z: " << describe(g));
  CHECK(g.max_abs_z < 4.0);
}

TEST_CASE("Geweke joint-distribution test of the world-model kernel with a fixed start", "[beam][slow]") {
  const IohmmData inputs = two_episode_inputs(world_spec(2, 2, 2), kInputStream);
  auto opts = geweke_options(2);
  opts.fixed_start = true;
  const Geweke g = run_geweke(inputs, opts, opts, 100000, 200000, 2011);
  INFO("z: " << describe(g));
  CHECK(g.max_abs_z < 4.0);
}

TEST_CASE("Geweke joint-distribution test of the policy (iFSC) kernel", "[beam][slow]") {
  const IohmmData inputs = two_episode_inputs(policy_spec(2, 2), kInputStream);
  const auto opts = geweke_options(1);
  const Geweke g = run_geweke(inputs, opts, opts, 100000, 200000, 2012);
  INFO("z: " << describe(g));
  CHECK(g.max_abs_z < 4.0);
}

TEST_CASE("Geweke test catches seeded bugs (fast variant)", "[beam][slow]") {
  const IohmmData inputs = two_episode_inputs(world_spec(2, 2, 2), kInputStream);
  const auto opts = geweke_options(2);
  {
    const Geweke g = run_geweke(inputs, opts, opts, 20000, 20000, 3000);
    INFO("correct kernel z: " << describe(g));
    CHECK(g.max_abs_z < 4.0);
  }
  for (InjectedBug bug : {InjectedBug::emission_prior_plus_one, InjectedBug::escobar_west_k_plus_one,
                          InjectedBug::merge_inputs_for_tables}) {
    auto kernel = opts;
    kernel.inject = bug;
    const Geweke g = run_geweke(inputs, opts, kernel, 20000, 20000, 3001);
    INFO("bug " << static_cast<int>(bug) << " z: " << describe(g));
    CHECK(g.max_abs_z > 4.0);
  }
}
