// One update's posterior, as `ppi report --samples` shows it (report/posterior_plots.hpp): whether
// the world model's chains agree, from the trace's sweeps after the burn-in.
#include <catch2/catch.hpp>
#include <boost/random/normal_distribution.hpp>

#include <cmath>
#include <vector>

#include "report/posterior_plots.hpp"
#include "runtime/rng.hpp"

using namespace ppi;
using namespace ppi::report;

namespace {

/// `chains` chains of `sweeps` sweeps of update `update`: iid N(shift · chain, 1) log
/// likelihoods after the burn-in, 1e6 during it.
std::vector<SweepPoint> trace_of(int update, int chains, int sweeps, int burnin, double shift, std::uint64_t seed) {
  std::vector<SweepPoint> out;
  for (int c = 0; c < chains; ++c) {
    Rng rng = make_rng(seed, {static_cast<std::uint64_t>(c)});
    boost::random::normal_distribution<double> z;
    for (int s = 1; s <= sweeps; ++s) {
      SweepPoint p;
      p.update = update, p.chain = c, p.sweep = s, p.world_states = 3;
      p.world_log_likelihood = s <= burnin ? 1e6 : z(rng) + shift * c;
      p.world_log_joint = p.world_log_likelihood - 10;
      out.push_back(p);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("chain agreement: chains from one distribution agree and shifted chains do not", "[report]") {
  RunRecord run;
  run.burnin = 50;
  const ChainAgreement same = chain_agreement(run, trace_of(2, 4, 250, 50, 0.0, 1), 2);
  CHECK(same.world_log_likelihood.chains == 4);
  CHECK(same.world_log_likelihood.draws_per_chain == 200);  // the burn-in's sweeps left out
  CHECK(std::abs(same.world_log_likelihood.mean) < 0.2);
  CHECK(same.world_log_likelihood.rhat < kAgreeingRhat);
  CHECK(same.world_log_likelihood.ess_bulk > 400);
  CHECK(same.world_log_joint.mean == Approx(same.world_log_likelihood.mean - 10));
  const ChainAgreement apart = chain_agreement(run, trace_of(2, 4, 250, 50, 2.0, 1), 2);
  CHECK(apart.world_log_likelihood.rhat >= kAgreeingRhat);
}

TEST_CASE("chain agreement: only the update asked for, chains cut to the shortest, nothing without a world model", "[report]") {
  RunRecord run;
  run.burnin = 0;
  std::vector<SweepPoint> t = trace_of(1, 2, 40, 0, 0.0, 2);
  const std::vector<SweepPoint> other = trace_of(2, 3, 10, 0, 100.0, 3);
  t.insert(t.end(), other.begin(), other.end());
  t.pop_back();  // update 2's chain 2: 9 sweeps
  const ChainAgreement one = chain_agreement(run, t, 1);
  CHECK(one.world_log_likelihood.chains == 2);
  CHECK(one.world_log_likelihood.draws_per_chain == 40);
  const ChainAgreement two = chain_agreement(run, t, 2);
  CHECK(two.world_log_likelihood.chains == 3);
  CHECK(two.world_log_likelihood.draws_per_chain == 9);
  CHECK(chain_agreement(run, t, 3).world_log_likelihood.chains == 0);
  for (SweepPoint& p : t) p.world_states = -1, p.world_log_likelihood = std::nan("");  // a run without a world model
  CHECK(chain_agreement(run, t, 1).world_log_likelihood.chains == 0);
}
