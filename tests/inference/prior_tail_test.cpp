// The prior's tail of a draw (inference/prior_tail.hpp): the reach bound against enumeration of
// every input sequence, what a stick split keeps of the draw, and policy samples with no expert
// data against the prior's own forward sampler (sample_prior), Geweke-style.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "inference/ifsc_posterior.hpp"
#include "inference/prior_chain.hpp"
#include "inference/prior_tail.hpp"
#include "runtime/fsc.hpp"

using namespace ppi;

namespace {

/// A compact 2-state draw with 2 inputs, rows chosen by hand (column 2 = the remainder).
HdpParameters two_states() {
  HdpParameters p;
  p.K = 2;
  p.beta = Eigen::Vector3d(0.5, 0.3, 0.2);
  p.start = Eigen::Vector3d(0.7, 0.2, 0.1);
  RowMatrix a(2, 3), b(2, 3);
  a << 0.8, 0.15, 0.05, 0.1, 0.6, 0.3;
  b << 0.2, 0.7, 0.1, 0.5, 0.45, 0.05;
  p.transitions = {a, b};
  p.emissions = {{RowMatrix::Constant(2, 3, 1.0 / 3)}};
  return p;
}

/// max over input sequences x_1..x_{H-1} of P(the run visits the remainder within H steps), by
/// enumerating every sequence and propagating the state distribution exactly.
double enumerated_reach(const HdpParameters& p, int horizon) {
  const int X = static_cast<int>(p.transitions.size()), K = p.K;
  double best = 0;
  long sequences = 1;
  for (int t = 1; t < horizon; ++t) sequences *= X;
  for (long code = 0; code < sequences; ++code) {
    Eigen::VectorXd q = p.start.head(K);
    double reached = p.start[K];
    long c = code;
    for (int t = 1; t < horizon; ++t) {
      const int x = static_cast<int>(c % X);
      c /= X;
      const RowMatrix& T = p.transitions[static_cast<std::size_t>(x)];
      reached += q.dot(T.col(K));
      Eigen::VectorXd next = (q.transpose() * T.leftCols(K)).transpose();
      q = next;
    }
    best = std::max(best, reached);
  }
  return best;
}

}  // namespace

TEST_CASE("prior tail: the reach bound is the worst case over input sequences", "[prior_tail]") {
  const HdpParameters p = two_states();
  CHECK(aggregate_reach_bound(p, 0) == 0.0);
  CHECK(aggregate_reach_bound(p, 1) == Approx(0.1));  // only the start can be the remainder
  // The recursion takes the worst input per state (an observation may depend on the world's state,
  // which may go with the node), so it bounds every fixed input sequence from above.
  for (int h = 2; h <= 7; ++h) {
    INFO("horizon " << h);
    CHECK(aggregate_reach_bound(p, h) >= enumerated_reach(p, h) - 1e-12);
    CHECK(aggregate_reach_bound(p, h) <= 1.0);
  }
  // Two steps by hand: the start's remainder, then each node's worst input: 0.1 + 0.7·0.1 + 0.2·0.3;
  // the best fixed input (a) reaches 0.1 + 0.7·0.05 + 0.2·0.3 = 0.195.
  CHECK(aggregate_reach_bound(p, 2) == Approx(0.23));
  CHECK(enumerated_reach(p, 2) == Approx(0.195));
  HdpParameters empty;
  empty.beta = empty.start = Eigen::VectorXd::Ones(1);
  empty.transitions = {RowMatrix(0, 1)};
  CHECK(aggregate_reach_bound(empty, 3) == 1.0);  // nothing instantiated: the run starts there
}

TEST_CASE("prior tail: extension reaches the tolerance and keeps the draw's states", "[prior_tail]") {
  const HdpParameters before = two_states();
  IohmmSpec spec;
  spec.num_inputs = 2;
  spec.channels = {{"action", 3, Attach::current, false}};
  spec.final_state = false;
  BeamSamplerOptions prior = ifsc_default_options();
  prior.alpha0 = Concentration::fixed(1.0);
  prior.gamma = Concentration::fixed(3.0);
  PriorTailOptions tail;
  tail.horizon = 20;
  tail.tolerance = 0.01;
  Rng rng = make_rng(11);
  HdpParameters p = before;
  p.alpha0 = 1.0;
  p.gamma = 3.0;
  const TailReport r = extend_tail(p, spec, prior, tail, rng);
  CHECK(r.added > 0);
  CHECK(p.K == 2 + r.added);
  CHECK(r.bound <= 0.01);
  CHECK(r.bound == Approx(aggregate_reach_bound(p, 20)));
  CHECK_NOTHROW(p.check(spec));
  // The instantiated states keep their rows; only their remainder mass is split among the new ones.
  for (std::size_t x = 0; x < 2; ++x)
    for (int n = 0; n < 2; ++n) {
      CHECK(p.transitions[x](n, 0) == Approx(before.transitions[x](n, 0)));
      CHECK(p.transitions[x](n, 1) == Approx(before.transitions[x](n, 1)));
      CHECK(p.transitions[x].row(n).tail(p.K - 1).sum() == Approx(before.transitions[x](n, 2)));
    }
  CHECK(p.emissions[0][0].topRows(2).isApprox(before.emissions[0][0]));

  SECTION("horizon 0 draws nothing") {
    HdpParameters q = before;
    Rng r2 = make_rng(11);
    const Rng untouched = r2;
    const TailReport none = extend_tail(q, spec, prior, PriorTailOptions{}, r2);
    CHECK(none.added == 0);
    CHECK(q.K == 2);
    CHECK(r2 == untouched);
  }
  SECTION("the cap stops the extension") {
    HdpParameters q = before;
    PriorTailOptions capped = tail;
    capped.max_added = 3;
    capped.tolerance = 1e-9;
    const TailReport c = extend_tail(q, spec, prior, capped, rng);
    CHECK(c.added == 3);
    CHECK(c.bound > 1e-9);
  }
}

namespace {

constexpr int kActions = 3;
const std::vector<int> kObservations = {0, 1, 1, 0, 1, 0, 0, 1};

/// Label-free statistics of one run of the controller over kObservations.
struct RunStats {
  double same_first_two = 0;   ///< a_1 == a_2
  double distinct_actions = 0;
  double distinct_nodes = 0;
};

struct Moments {
  double n = 0, s1 = 0, s2 = 0, a = 0, a2 = 0, d = 0, d2 = 0;
  void add(const RunStats& r) {
    n += 1;
    s1 += r.same_first_two, s2 += r.same_first_two * r.same_first_two;
    a += r.distinct_actions, a2 += r.distinct_actions * r.distinct_actions;
    d += r.distinct_nodes, d2 += r.distinct_nodes * r.distinct_nodes;
  }
};

/// |mean difference| in standard errors.
double z(double sx, double sx2, double nx, double sy, double sy2, double ny) {
  const double mx = sx / nx, my = sy / ny;
  const double vx = sx2 / nx - mx * mx, vy = sy2 / ny - my * my;
  return std::abs(mx - my) / std::sqrt(vx / nx + vy / ny + 1e-300);
}

BeamSamplerOptions test_prior() {
  BeamSamplerOptions o = ifsc_default_options();
  o.alpha0 = Concentration::fixed(1.0);
  o.gamma = Concentration::fixed(3.0);
  o.emission_prior = {0.5};
  return o;
}

IohmmData observations_only() {
  IohmmData d;
  d.spec.num_inputs = 2;
  d.spec.channels = {{"action", kActions, Attach::current, false}};
  d.spec.final_state = false;
  IohmmEpisode e;
  e.inputs = kObservations;
  e.outputs = {std::vector<int>(kObservations.size(), 0)};
  d.episodes = {e};
  return d;
}

/// The prior exactly: lazy stick-breaking along the run (sample_prior).
RunStats forward_run(Rng& rng) {
  IohmmData d = observations_only();
  const BeamState s = sample_prior(d, test_prior(), rng);
  const std::vector<int>& a = d.episodes[0].outputs[0];
  return {a[0] == a[1] ? 1.0 : 0.0, static_cast<double>(std::set<int>(a.begin(), a.end()).size()),
          static_cast<double>(std::set<int>(s.states[0].begin(), s.states[0].end()).size())};
}

/// A policy sample of a chain with no data, completed from the tail, run as a controller. Visits
/// of the aggregate node count as new nodes every time (the prior would instantiate one there).
RunStats sampled_run(const PriorTailOptions& tail, Rng& rng) {
  const Dataset none;
  const BeamKernel kernel(test_prior(), tail);
  const auto chain = kernel.start(policy_data(none, kActions, 2), rng);
  chain->sweep(rng);
  const Fsc f = to_fsc(chain->draw(rng), kActions, 2);
  const int aggregate = f.num_nodes() - 1;
  std::vector<int> acts;
  std::set<int> nodes;
  int fresh = 0;
  int n = sample_index(rng, f.start(), 1.0);
  for (int o : kObservations) {
    if (n == aggregate) ++fresh; else nodes.insert(n);
    const Eigen::VectorXd psi = f.psi().row(n).transpose();
    acts.push_back(sample_index(rng, psi, 1.0));
    const Eigen::VectorXd eta = f.eta(acts.back(), o).row(n).transpose();
    n = sample_index(rng, eta, 1.0);
  }
  return {acts[0] == acts[1] ? 1.0 : 0.0, static_cast<double>(std::set<int>(acts.begin(), acts.end()).size()),
          static_cast<double>(nodes.size() + fresh)};
}

}  // namespace

TEST_CASE("prior tail: with no expert data a policy sample behaves as a draw from the policy prior", "[prior_tail][ifsc]") {
  // 3,000 runs each way; the statistics agree within 4.5 standard errors, and without the tail
  // (the sample is the aggregate node alone, uniform actions) the actions differ by far more.
  const int runs = 3000;
  PriorTailOptions tail;
  tail.horizon = static_cast<int>(kObservations.size());
  tail.tolerance = 0.005;
  Rng rng = make_rng(2026, {1});
  Moments prior, sampled, bare;
  for (int i = 0; i < runs; ++i) {
    prior.add(forward_run(rng));
    sampled.add(sampled_run(tail, rng));
    bare.add(sampled_run(PriorTailOptions{}, rng));
  }
  const double z_same = z(prior.s1, prior.s2, prior.n, sampled.s1, sampled.s2, sampled.n);
  const double z_actions = z(prior.a, prior.a2, prior.n, sampled.a, sampled.a2, sampled.n);
  const double z_nodes = z(prior.d, prior.d2, prior.n, sampled.d, sampled.d2, sampled.n);
  INFO("P(a1 = a2): prior " << prior.s1 / runs << ", sampled " << sampled.s1 / runs << ", no tail " << bare.s1 / runs);
  INFO("distinct actions: prior " << prior.a / runs << ", sampled " << sampled.a / runs << ", no tail " << bare.a / runs);
  INFO("distinct nodes: prior " << prior.d / runs << ", sampled " << sampled.d / runs);
  CHECK(z_same < 4.5);
  CHECK(z_actions < 4.5);
  CHECK(z_nodes < 4.5);
  CHECK(z(prior.a, prior.a2, prior.n, bare.a, bare.a2, bare.n) > 8);
}
