// Parallel chains: per-chain streams make the results independent of the thread count.
#include <catch2/catch.hpp>
#include <algorithm>
#include <stdexcept>

#include "inference/chains.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;
using ppi::domains::tiger;

namespace {

Dataset tiger_data(int episodes, int length, std::uint64_t seed, Source source = Source::agent) {
  const Pomdp m = tiger();
  Dataset d;
  for (int e = 0; e < episodes; ++e) {
    Rng rng = make_rng(seed, {static_cast<std::uint64_t>(e)});
    Simulator sim(m, rng);
    History h;
    h.source = source;
    for (int t = 0; t < length; ++t) {
      const int a = std::min(static_cast<int>(uniform01(rng) * m.num_actions()), m.num_actions() - 1);
      const StepResult r = sim.step(a);
      h.steps.push_back({a, r.observation, r.reward});
    }
    d.histories.push_back(std::move(h));
  }
  return d;
}

}  // namespace

TEST_CASE("for_each_chain runs every chain once and rethrows the lowest failing chain", "[chains]") {
  std::vector<int> hits(7, 0);
  for_each_chain(7, 3, [&](int c) { hits[static_cast<std::size_t>(c)] += 1; });
  CHECK(hits == std::vector<int>(7, 1));
  for_each_chain(0, 4, [](int) { FAIL("no chain expected"); });
  try {
    for_each_chain(5, 2, [](int c) {
      if (c == 2 || c == 4) throw std::runtime_error("chain " + std::to_string(c));
    });
    FAIL("expected a throw");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()) == "chain 2");
  }
  CHECK_THROWS_AS(for_each_chain(-1, 1, [](int) {}), std::invalid_argument);
}

TEST_CASE("run_chains gives chain c the stream make_rng(seed, {c})", "[chains]") {
  const auto res = run_chains<double>(4, 2, 77, [](int, Rng& rng) {
    ChainResult<double> r;
    r.samples.push_back(uniform01(rng));
    return r;
  });
  REQUIRE(res.size() == 4);
  for (std::uint64_t c = 0; c < 4; ++c) {
    Rng ref = make_rng(77, {c});
    CHECK(res[c].samples.at(0) == uniform01(ref));
  }
}

TEST_CASE("iPOMDP chains are bit-identical with 1 and 3 threads", "[chains]") {
  const Dataset data = tiger_data(10, 20, 5);
  const IpomdpProblem problem = IpomdpProblem::from_domain(tiger());
  IpomdpOptions opt;
  opt.schedule = {10, 4, 2};
  const auto a = run_ipomdp_chains(data, problem, opt, 4, 1, 123);
  const auto b = run_ipomdp_chains(data, problem, opt, 4, 3, 123);
  REQUIRE(a.size() == 4);
  REQUIRE(b.size() == 4);
  for (std::size_t c = 0; c < 4; ++c) {
    const ChainTrace ta = a[c].trace(), tb = b[c].trace();
    CHECK(ta.size() == opt.schedule.total_sweeps());
    CHECK(ta == tb);
    REQUIRE(a[c].samples.size() == 4);
    REQUIRE(b[c].samples.size() == 4);
    for (std::size_t i = 0; i < 4; ++i) {
      CHECK(max_difference(a[c].samples[i].pomdp, b[c].samples[i].pomdp) == 0.0);
      CHECK(a[c].samples[i].log_joint == b[c].samples[i].log_joint);
      CHECK(a[c].samples[i].iteration == b[c].samples[i].iteration);
    }
  }
  // Different chains are different streams.
  CHECK_FALSE(a[0].trace().log_joint == a[1].trace().log_joint);
}

TEST_CASE("iFSC chains are bit-identical with 1 and 3 threads", "[chains]") {
  const Dataset data = tiger_data(8, 15, 9, Source::expert);
  IfscOptions opt;
  opt.schedule = {8, 3, 2};
  const auto a = run_ifsc_chains(data, 3, 2, opt, 3, 1, 42);
  const auto b = run_ifsc_chains(data, 3, 2, opt, 3, 3, 42);
  for (std::size_t c = 0; c < 3; ++c) {
    CHECK(a[c].trace() == b[c].trace());
    REQUIRE(a[c].samples.size() == 3);
    for (std::size_t i = 0; i < 3; ++i) CHECK(a[c].samples[i].fsc == b[c].samples[i].fsc);
  }
}
