// iFSC policy posterior: conversion to ppi::Fsc (§3.3), prior draws with no expert data,
// App. 3 pseudo-counts, and recovery of known deterministic controllers on tiger (§3.4).
//
// Recovery thresholds were measured over seeds 1..5 (fixed seed here): see the comments at each
// test. The generators are deterministic, so their per-step action likelihood is exactly 1.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "inference/ifsc_posterior.hpp"
#include "runtime/fsc.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

namespace {

constexpr int kListen = 0, kOpenLeft = 1, kOpenRight = 2;  // tiger's actions; observations 0 = left, 1 = right

// Expert episodes of `length` steps: the controller acts in the world (tiger resets after opens).
Dataset expert_data(const Pomdp& world, const Fsc& policy, int episodes, int length, Rng& rng) {
  Dataset d;
  FscController ctl(policy);
  for (int e = 0; e < episodes; ++e) {
    Simulator sim(world, rng);
    ctl.reset(rng);
    History h;
    h.source = Source::expert;
    for (int t = 0; t < length; ++t) {
      const int a = ctl.act(rng);
      const StepResult r = sim.step(a);
      ctl.observe(a, r.observation, rng);
      h.steps.push_back({a, r.observation, r.reward});
    }
    d.histories.push_back(std::move(h));
  }
  return d;
}

// Posterior-predictive per-step action probability on held-out episodes:
// exp( Σ_episodes log mean_i p(a | o, FSC_i) / steps ).
double predictive_per_step(const IfscPosterior& post, const Dataset& test) {
  double ll = 0;
  int steps = 0;
  for (const auto& h : test.histories) {
    std::vector<double> v;
    for (const auto& s : post.samples) v.push_back(action_log_likelihood(s.fsc, h));
    const double m = *std::max_element(v.begin(), v.end());
    double z = 0;
    for (double x : v) z += std::exp(x - m);
    ll += m + std::log(z / static_cast<double>(v.size()));
    steps += h.size();
  }
  return std::exp(ll / steps);
}

int median_nodes(const IfscPosterior& post) {
  std::vector<int> k;
  for (const auto& s : post.samples) k.push_back(s.num_instantiated);
  std::sort(k.begin(), k.end());
  return k[k.size() / 2];
}

}  // namespace

TEST_CASE("conversion of a sample to a finite controller follows §3.3", "[ifsc]") {
  HdpParameters p;
  p.K = 2;
  p.beta = Eigen::Vector3d(0.6, 0.3, 0.1);
  p.start = Eigen::Vector3d(0.9, 0.05, 0.05);
  RowMatrix T0(2, 3), T1(2, 3);
  T0 << 0.7, 0.2, 0.1, 0.0, 1.0, 0.0;
  T1 << 0.1, 0.1, 0.8, 0.5, 0.25, 0.25;
  p.transitions = {T0, T1};
  RowMatrix psi(2, 3);
  psi << 0.98, 0.01, 0.01, 0.0, 0.5, 0.5;
  p.emissions = {{psi}};
  const Fsc f = to_fsc(p, 3, 2);
  REQUIRE(f.num_nodes() == 3);
  CHECK(f.num_actions() == 3);
  CHECK(f.num_observations() == 2);
  CHECK(f.action_independent());
  CHECK(f.psi().topRows(2).isApprox(Eigen::MatrixXd(psi)));
  CHECK(f.psi().row(2).isApprox(Eigen::RowVector3d::Constant(1.0 / 3)));
  for (int a = 0; a < 3; ++a) {
    CHECK(f.eta(a, 1).topRows(2).isApprox(Eigen::MatrixXd(T1)));
    CHECK(f.eta(a, 0).row(2).isApprox(p.beta.transpose()));
  }
  CHECK(f.start().isApprox(p.start));
  CHECK_NOTHROW(f.validate());
  CHECK_THROWS_AS(to_fsc(p, 2, 2), std::invalid_argument);
}

TEST_CASE("with no expert data the iFSC samples come from the prior", "[ifsc]") {
  Dataset d;
  d.histories.push_back({Source::agent, {{0, 1, -1.0}, {1, 0, 10.0}}});  // agent data is ignored
  IfscOptions o;
  o.schedule = {5, 4, 1};
  Rng rng = make_rng(3);
  const IfscPosterior post = sample_ifsc_posterior(d, 3, 2, o, rng);
  REQUIRE(post.samples.size() == 4);
  for (const auto& s : post.samples) {
    // Nodes drawn from the prior's tail until the 50-step horizon rarely reaches the aggregate node.
    CHECK(s.num_instantiated > 0);
    CHECK(s.fsc.num_nodes() == s.num_instantiated + 1);
    CHECK_NOTHROW(s.fsc.validate());
  }
  SECTION("without the tail a sample is the aggregate node alone") {
    o.tail.horizon = 0;
    Rng r2 = make_rng(3);
    for (const auto& s : sample_ifsc_posterior(d, 3, 2, o, r2).samples) CHECK(s.fsc.num_nodes() == 1);
  }
}

TEST_CASE("App. 3 pseudo-counts from an aligned controller", "[ifsc]") {
  const Fsc f = Fsc::deterministic(3, {kListen, kOpenLeft, kOpenRight}, {{0, 1}, {2, 2}, {0, 0}}, 0);
  const PseudoCounts pc = ifsc_pseudo_counts(f, 2, 10.0);  // 2 sampler nodes + the aggregate node 2
  REQUIRE(pc.transitions.size() == 2);
  REQUIRE(pc.emissions.size() == 1);
  CHECK(pc.emissions[0][0].rows() == 2);
  CHECK(pc.emissions[0][0](1, kOpenLeft) == 10.0);
  CHECK(pc.transitions[1].rows() == 2);
  CHECK(pc.transitions[1].cols() == 3);
  CHECK(pc.transitions[1](0, 1) == 10.0);
  CHECK(pc.transitions[0](1, 2) == 10.0);  // towards the aggregate node: the remainder column
  CHECK_THROWS_AS(ifsc_pseudo_counts(f, 5, 1.0), std::invalid_argument);
  // For 1 sampler node, nodes 1 and 2 (a drawn tail and the aggregate) both go to the remainder.
  const PseudoCounts one = ifsc_pseudo_counts(f, 1, 10.0);
  CHECK(one.transitions[0].cols() == 2);
  CHECK(one.transitions[0](0, 0) == 10.0);  // node 0 after observation 0 stays in node 0
  CHECK(one.transitions[1](0, 1) == 10.0);  // after observation 1 it moves to node 1: the remainder

  // Round trip through a running sampler: its own controller (K + 1 nodes) gives aligned counts.
  Rng rng = make_rng(4);
  const Dataset d = expert_data(domains::tiger(), f, 5, 6, rng);
  BeamSampler s(policy_data(d, 3, 2), ifsc_default_options());
  s.initialise(rng);
  for (int i = 0; i < 20; ++i) {
    s.iterate(rng);
    const int K = s.num_states();
    const Fsc mine = to_fsc(s.params(), 3, 2);
    REQUIRE(mine.num_nodes() == K + 1);
    s.set_pseudo_counts(ifsc_pseudo_counts(mine, K, 5.0));
    CHECK(s.pseudo_counts().transitions[0].rows() == K);
  }
  CHECK_NOTHROW(s.iterate(rng));
}

// "Listen until the tiger is heard on the right, then open the left door" (2 nodes; opening
// resets the tiger and the controller), 40 expert episodes × 20 steps. With Van Gael's
// hyperpriors (α ~ Ga(4,2), γ ~ Ga(3,6)) and the default 500 + 50×10 sweeps, seeds 1..5 give
// median used nodes 2, 2, 3, 3, 3 and a held-out per-step action probability of 0.998–0.999.
// With the default priors the chain needs far longer: median 5 nodes after 500 sweeps, 2–4 after
// 5,000–10,000 (α_π drifts to ≈ 0.03 on deterministic data, the rows become near one-hot and the
// slices rarely let the sampler merge duplicated nodes).
TEST_CASE("recovery: a 2-node deterministic controller on tiger", "[ifsc]") {
  const Pomdp tiger = domains::tiger();
  const Fsc gen = Fsc::deterministic(3, {kListen, kOpenLeft}, {{0, 1}, {0, 0}}, 0);
  Rng rng = make_rng(1);
  const Dataset train = expert_data(tiger, gen, 40, 20, rng), test = expert_data(tiger, gen, 20, 20, rng);
  IfscOptions o;
  o.sampler.alpha0 = Concentration::gamma_prior(4.0, 2.0);
  o.sampler.gamma = Concentration::gamma_prior(3.0, 6.0);
  const IfscPosterior post = sample_ifsc_posterior(train, 3, 2, o, rng);
  REQUIRE(post.samples.size() == 50);
  CHECK(action_log_likelihood(gen, test) == 0.0);
  const double per_step = predictive_per_step(post, test);
  CAPTURE(per_step, median_nodes(post));
  CHECK(median_nodes(post) >= 2);
  CHECK(median_nodes(post) <= 3);
  CHECK(per_step > 0.99);
}

// The literal "listen until two consistent growls, then open the other door": with one action per
// node it needs 5 nodes (start, heard-left, heard-right, open-right, open-left); opening resets.
// With the default priors and 60 episodes × 20 steps, seeds 1..5 give median 6, 5, 5, 5, 5 nodes and
// a per-step action probability of 0.9986–0.9990.
TEST_CASE("recovery: the two-consistent-growls controller on tiger", "[ifsc]") {
  const Pomdp tiger = domains::tiger();
  //                       node:      0 start   1 heard L  2 heard R   3 open R    4 open L
  const Fsc gen = Fsc::deterministic(3, {kListen, kListen, kListen, kOpenRight, kOpenLeft},
                                     {{1, 2}, {3, 2}, {1, 4}, {0, 0}, {0, 0}}, 0);
  Rng rng = make_rng(2);
  const Dataset train = expert_data(tiger, gen, 60, 20, rng), test = expert_data(tiger, gen, 20, 20, rng);
  const IfscPosterior post = sample_ifsc_posterior(train, 3, 2, IfscOptions{}, rng);
  const double per_step = predictive_per_step(post, test);
  CAPTURE(per_step, median_nodes(post));
  CHECK(median_nodes(post) >= 5);
  CHECK(median_nodes(post) <= 7);
  CHECK(per_step > 0.99);
}
