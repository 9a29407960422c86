// Beam sampler: degenerate data, invariants, reproducibility, run loop, guards, pseudo-counts and
// a prior fact. Statistical checks are z-tests with |z| < 5 (false alarm ≈ 6e-7 each).
#include <catch2/catch.hpp>
#include <cmath>

#include "beam_test_support.hpp"
#include "inference/beam_sampler.hpp"
#include "inference/iohmm_data.hpp"

using namespace ppi;
using namespace ppi::testing;

namespace {

// A random world-model data set: `episodes` episodes of `length` steps over the given sizes.
IohmmData random_world_data(int episodes, int length, int A, int O, int R, std::uint64_t seed) {
  Rng rng = make_rng(seed);
  IohmmData d = make_data(world_spec(A, O, R), std::vector<std::vector<int>>(static_cast<std::size_t>(episodes)));
  for (auto& ep : d.episodes) {
    ep.outputs.assign(2, {});
    for (int t = 0; t < length; ++t) {
      ep.inputs.push_back(static_cast<int>(uniform01(rng) * A));
      ep.outputs[0].push_back(static_cast<int>(uniform01(rng) * O));
      ep.outputs[1].push_back(static_cast<int>(uniform01(rng) * R));
    }
  }
  return d;
}

bool finite_stats(const IterationStats& st) {
  return std::isfinite(st.alpha0) && std::isfinite(st.gamma) && std::isfinite(st.log_joint) &&
         std::isfinite(st.log_likelihood) && std::isfinite(st.slice_log_evidence);
}

bool same_parameters(const HdpParameters& a, const HdpParameters& b) {
  if (a.K != b.K || a.beta != b.beta || a.start != b.start || a.alpha0 != b.alpha0 || a.gamma != b.gamma) return false;
  for (std::size_t x = 0; x < a.transitions.size(); ++x)
    if (a.transitions[x] != b.transitions[x]) return false;
  for (std::size_t c = 0; c < a.emissions.size(); ++c)
    for (std::size_t r = 0; r < a.emissions[c].size(); ++r)
      if (a.emissions[c][r] != b.emissions[c][r]) return false;
  return true;
}

}  // namespace

TEST_CASE("an empty data set samples the hyperparameters from their prior", "[beam]") {
  IohmmData d;
  d.spec = world_spec(2, 3, 2);
  BeamSamplerOptions o;
  o.alpha0 = Concentration::gamma_prior(3.0, 2.0);
  o.gamma = Concentration::gamma_prior(5.0, 1.0);
  BeamSampler s(d, o);
  Rng rng = make_rng(1);
  s.initialise(rng);
  const int n = 4000;
  double a = 0, g = 0;
  for (int i = 0; i < n; ++i) {
    const auto& st = s.iterate(rng);
    REQUIRE(st.num_states == 0);
    REQUIRE(finite_stats(st));
    a += st.alpha0;
    g += st.gamma;
  }
  // Each sweep's draw is an exact prior draw: mean shape/rate, variance shape/rate².
  CHECK(std::abs(a / n - 1.5) / std::sqrt(0.75 / n) < 5);
  CHECK(std::abs(g / n - 5.0) / std::sqrt(5.0 / n) < 5);
  const HdpSample smp = s.sample();
  CHECK(smp.params.K == 0);
  CHECK(smp.params.beta.size() == 1);
  CHECK_NOTHROW(smp.params.check(d.spec));
}

TEST_CASE("degenerate data: one-step episodes, empty episodes, unused actions and observations", "[beam]") {
  SECTION("world model") {
    // Action 2 and observation 2 never occur; some episodes have one step, one has none.
    IohmmData d = make_data(world_spec(3, 3, 2), {{0}, {1}, {0}, {}, {1, 0}});
    d.episodes[0].outputs = {{0}, {1}};
    d.episodes[1].outputs = {{1}, {0}};
    d.episodes[2].outputs = {{0}, {0}};
    d.episodes[3].outputs = {{}, {}};
    d.episodes[4].outputs = {{1, 1}, {0, 1}};
    BeamSampler s(d, BeamSamplerOptions{});
    Rng rng = make_rng(2);
    s.initialise(rng);
    for (int i = 0; i < 300; ++i) {
      const auto& st = s.iterate(rng);
      REQUIRE(finite_stats(st));
      REQUIRE(st.skipped_episodes == 0);
      REQUIRE_NOTHROW(s.params().check(d.spec));
      REQUIRE(st.num_states >= 1);
    }
  }
  SECTION("policy layout with one-step and empty episodes") {
    IohmmData d = make_data(policy_spec(2, 3), {{0}, {}, {1}, {0, 1}});
    d.episodes[0].outputs = {{2}};
    d.episodes[1].outputs = {{}};
    d.episodes[2].outputs = {{2}};
    d.episodes[3].outputs = {{0, 2}};
    BeamSamplerOptions o;
    o.emission_prior = {0.1};
    BeamSampler s(d, o);
    Rng rng = make_rng(3);
    s.initialise(rng);
    for (int i = 0; i < 300; ++i) {
      const auto& st = s.iterate(rng);
      REQUIRE(finite_stats(st));
      REQUIRE_NOTHROW(s.params().check(d.spec));
    }
    CHECK(s.states()[1].empty());
  }
  SECTION("tiny emission priors never produce NaN") {
    IohmmData d = random_world_data(3, 5, 2, 4, 3, 4);
    BeamSamplerOptions o;
    o.emission_prior = {1e-6, 1e-6};
    o.alpha0 = Concentration::fixed(1e-3);
    o.gamma = Concentration::fixed(1e-3);
    BeamSampler s(d, o);
    Rng rng = make_rng(5);
    s.initialise(rng);
    for (int i = 0; i < 300; ++i) {
      const auto& st = s.iterate(rng);
      REQUIRE(std::isfinite(st.log_joint));
      REQUIRE_NOTHROW(s.params().check(d.spec));
    }
  }
}

TEST_CASE("invariants hold along a run and the trellis is bounded by T·K²", "[beam]") {
  const IohmmData d = random_world_data(10, 20, 3, 2, 2, 6);
  BeamSampler s(d, BeamSamplerOptions{});
  Rng rng = make_rng(7);
  s.initialise(rng);
  for (int i = 0; i < 200; ++i) {
    const auto& st = s.iterate(rng);
    REQUIRE_NOTHROW(s.params().check(d.spec));
    const auto S = s.states();
    int K_used = 0;
    for (const auto& seq : S)
      for (int k : seq) {
        REQUIRE(k >= 0);
        REQUIRE(k < st.num_states);
        K_used = std::max(K_used, k + 1);
      }
    REQUIRE(K_used == st.num_states);  // pruned: every instantiated state is visited
    const std::int64_t K_ext = st.num_states + st.states_pruned;
    REQUIRE(st.trellis_pairs <= static_cast<std::int64_t>(d.num_steps()) * K_ext * K_ext);
    REQUIRE(st.total_tables >= st.num_states);
  }
}

TEST_CASE("the same seed gives identical samples, another seed does not", "[beam]") {
  const IohmmData d = random_world_data(5, 10, 2, 3, 2, 8);
  const RunSchedule sched{20, 5, 3};
  auto run = [&](std::uint64_t seed) {
    BeamSampler s(d, BeamSamplerOptions{});
    Rng rng = make_rng(seed, {4, 2});
    return run_beam_sampler(s, sched, rng);
  };
  const RunResult a = run(42), b = run(42), c = run(43);
  REQUIRE(a.samples.size() == 5);
  REQUIRE(b.samples.size() == 5);
  bool all_same = true, any_diff = false;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    all_same = all_same && same_parameters(a.samples[i].params, b.samples[i].params) &&
               a.samples[i].log_joint == b.samples[i].log_joint;
    any_diff = any_diff || !same_parameters(a.samples[i].params, c.samples[i].params);
  }
  CHECK(all_same);
  CHECK(any_diff);
  for (std::size_t i = 0; i < a.stats.size(); ++i) CHECK(a.stats[i].trellis_pairs == b.stats[i].trellis_pairs);
}

TEST_CASE("run loop: schedule, sample iterations, callbacks and interrupts", "[beam]") {
  const IohmmData d = random_world_data(4, 6, 2, 2, 2, 9);
  BeamSampler s(d, BeamSamplerOptions{});
  Rng rng = make_rng(10);
  int seen = 0;
  RunCallbacks cb;
  cb.on_iteration = [&](const IterationStats& st) { CHECK(st.iteration == ++seen); };
  const RunResult r = run_beam_sampler(s, RunSchedule{10, 4, 5}, rng, cb);
  CHECK(r.stats.size() == 30);
  CHECK(seen == 30);
  REQUIRE(r.samples.size() == 4);
  for (int j = 0; j < 4; ++j) CHECK(r.samples[static_cast<std::size_t>(j)].iteration == 10 + 5 * (j + 1));
  CHECK(!r.interrupted);

  int polls = 0;
  RunCallbacks stop;
  stop.interrupted = [&] { return ++polls > 7; };
  const RunResult r2 = run_beam_sampler(s, RunSchedule{100, 10, 10}, rng, stop);
  CHECK(r2.interrupted);
  CHECK(r2.stats.size() == 7);
  CHECK(r2.samples.empty());
  CHECK_THROWS_AS(run_beam_sampler(s, RunSchedule{0, 1, 0}, rng), std::invalid_argument);
}

TEST_CASE("the K_max guard stops the extension and is counted", "[beam]") {
  const IohmmData d = random_world_data(10, 30, 3, 4, 2, 11);
  BeamSamplerOptions o;
  o.max_states = 2;
  o.initial_states = 2;
  o.gamma = Concentration::fixed(50.0);  // many sticks: the remainders stay above the slices
  BeamSampler s(d, o);
  Rng rng = make_rng(12);
  const RunResult r = run_beam_sampler(s, RunSchedule{0, 30, 1}, rng);
  CHECK(r.max_state_hits > 0);
  for (const auto& st : r.stats) {
    CHECK(st.num_states <= 2);
    CHECK(finite_stats(st));
  }
}

TEST_CASE("pseudo-counts steer the rows and follow relabelling", "[beam]") {
  IohmmData d = make_data(policy_spec(2, 3), {{0, 1, 0, 1, 1}, {1, 0, 0}});
  d.episodes[0].outputs = {{0, 1, 2, 0, 1}};
  d.episodes[1].outputs = {{2, 2, 0}};
  BeamSamplerOptions o;
  o.emission_prior = {0.1};
  o.fixed_start = true;  // node 0 is always kept, so some node always carries pseudo-counts
  BeamSampler s(d, o);
  Rng rng = make_rng(13);
  s.initialise(rng);
  for (int i = 0; i < 20; ++i) s.iterate(rng);
  for (int it = 0; it < 50; ++it) {
    const int K = s.num_states();
    PseudoCounts pc;
    pc.emissions = {{RowMatrix::Zero(K, 3)}};
    pc.emissions[0][0].col(1).setConstant(1e6);  // every node emits action 1
    pc.transitions.assign(2, RowMatrix::Zero(K, K + 1));
    for (auto& C : pc.transitions)
      for (int j = 0; j < K; ++j) C(j, j) = 1e6;  // every node stays put
    s.set_pseudo_counts(pc);
    s.iterate(rng);
    const int K2 = s.num_states();
    REQUIRE(s.pseudo_counts().emissions[0][0].rows() == K2);
    REQUIRE(s.pseudo_counts().transitions[0].rows() == K2);
    REQUIRE(s.pseudo_counts().transitions[0].cols() == K2 + 1);
    // Rows are redrawn with the carried (relabelled) pseudo-counts; nodes created during the
    // sweep carry zeros (the paths may still jump: the slices come from the previous rows).
    const HdpParameters p = s.params();
    int carried = 0;
    for (int k = 0; k < K2; ++k) {
      if (s.pseudo_counts().emissions[0][0](k, 1) > 0) {
        ++carried;
        CHECK(p.emissions[0][0](k, 1) > 0.99);
      }
      if (s.pseudo_counts().transitions[0](k, k) > 0) CHECK(p.transitions[0](k, k) > 0.99);
      CHECK(s.pseudo_counts().transitions[1](k, k) == s.pseudo_counts().transitions[0](k, k));
    }
    CHECK(carried >= 1);
  }
  CHECK_THROWS_AS(s.set_pseudo_counts(PseudoCounts{{RowMatrix::Zero(1, 1)}, {}}), std::invalid_argument);
  s.set_pseudo_counts({});
  CHECK(s.pseudo_counts().empty());
}

TEST_CASE("prior fact: with a fixed start P(s_2 = s_1) = E(beta_1) = 1/(1+gamma)", "[beam]") {
  IohmmData d = make_data(world_spec(2, 2, 2), {{1}});
  BeamSamplerOptions o;
  o.fixed_start = true;
  o.alpha0 = Concentration::fixed(0.7);
  o.gamma = Concentration::fixed(2.0);
  Rng rng = make_rng(14);
  const int n = 40000;
  int same = 0;
  for (int i = 0; i < n; ++i) {
    const BeamState st = sample_prior(d, o, rng);
    same += st.states[0][0] == st.states[0][1];
  }
  const double p = 1.0 / 3.0;
  CHECK(std::abs(static_cast<double>(same) / n - p) / std::sqrt(p * (1 - p) / n) < 5);
}

TEST_CASE("bad options and data are rejected", "[beam]") {
  IohmmData d = make_data(world_spec(2, 2, 2), {{0, 1}});
  d.episodes[0].outputs = {{0, 1}, {1, 0}};
  BeamSamplerOptions o;
  o.emission_prior = {1.0};  // two channels
  CHECK_THROWS_AS(BeamSampler(d, o), std::invalid_argument);
  o.emission_prior = {1.0, -1.0};
  CHECK_THROWS_AS(BeamSampler(d, o), std::invalid_argument);
  o = {};
  o.alpha0 = Concentration::fixed(0.0);
  CHECK_THROWS_AS(BeamSampler(d, o), std::invalid_argument);
  o = {};
  o.gamma = Concentration::gamma_prior(0.0, 1.0);
  CHECK_THROWS_AS(BeamSampler(d, o), std::invalid_argument);
  IohmmData bad = d;
  bad.episodes[0].outputs[0][1] = 2;
  CHECK_THROWS_AS(BeamSampler(bad, BeamSamplerOptions{}), std::invalid_argument);
  bad = d;
  bad.episodes[0].inputs[0] = 5;
  CHECK_THROWS_AS(BeamSampler(bad, BeamSamplerOptions{}), std::invalid_argument);
  IohmmSpec impossible = policy_spec(2, 2);
  impossible.channels[0].attach = Attach::next;
  CHECK_THROWS_AS(impossible.validate(), std::invalid_argument);
}
