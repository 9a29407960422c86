// Split-R̂ and ESS on chains with known behaviour. Fixed seeds: the checks are deterministic; the
// tolerances hold with a wide margin for these seeds (they were chosen to be ~4 standard errors).
#include <catch2/catch.hpp>
#include <boost/random/normal_distribution.hpp>
#include <cmath>

#include "inference/mcmc_diagnostics.hpp"
#include "runtime/rng.hpp"

using namespace ppi;

namespace {

ChainDraws ar1_chains(int chains, int n, double rho, std::uint64_t seed, double shift_per_chain = 0.0) {
  ChainDraws out;
  for (int c = 0; c < chains; ++c) {
    Rng rng = make_rng(seed, {static_cast<std::uint64_t>(c)});
    boost::random::normal_distribution<double> z;
    const double sd = std::sqrt(1 - rho * rho);
    std::vector<double> x;
    double v = z(rng);  // stationary start
    for (int i = 0; i < n; ++i) {
      x.push_back(v + shift_per_chain * c);
      v = rho * v + sd * z(rng);
    }
    out.push_back(std::move(x));
  }
  return out;
}

}  // namespace

TEST_CASE("iid normal chains: R-hat near 1, ESS near N", "[diagnostics]") {
  const ChainDraws d = ar1_chains(4, 5000, 0.0, 11);
  const double N = 4 * 5000;
  CHECK(std::abs(split_rhat(d) - 1.0) < 0.01);
  CHECK(std::abs(rank_normalized_rhat(d) - 1.0) < 0.01);
  CHECK(std::abs(rhat(d) - 1.0) < 0.01);
  CHECK(ess(d) / N == Approx(1.0).margin(0.1));
  CHECK(split_ess(d) / N == Approx(1.0).margin(0.1));
  CHECK(bulk_ess(d) / N == Approx(1.0).margin(0.1));
  CHECK(tail_ess(d) / N == Approx(1.0).margin(0.15));
}

TEST_CASE("AR(1) chains: ESS near N(1-rho)/(1+rho)", "[diagnostics]") {
  for (double rho : {0.5, 0.8, 0.9}) {
    const ChainDraws d = ar1_chains(4, 20000, rho, 12);
    const double expected = 4 * 20000 * (1 - rho) / (1 + rho);
    INFO("rho " << rho << " ess " << ess(d) << " bulk " << bulk_ess(d) << " expected " << expected);
    CHECK(std::abs(ess(d) / expected - 1) < 0.15);
    CHECK(std::abs(split_ess(d) / expected - 1) < 0.15);
    CHECK(std::abs(bulk_ess(d) / expected - 1) < 0.15);
    CHECK(std::abs(split_rhat(d) - 1.0) < 0.01);
  }
}

TEST_CASE("chains with shifted means: R-hat much larger than 1", "[diagnostics]") {
  const ChainDraws d = ar1_chains(4, 1000, 0.3, 13, 3.0);
  CHECK(split_rhat(d) > 2.0);
  CHECK(rank_normalized_rhat(d) > 2.0);
  CHECK(rhat(d) > 2.0);
  // A trend within each chain is caught by splitting even with one chain.
  ChainDraws trend(1);
  for (int i = 0; i < 1000; ++i) trend[0].push_back(i * 0.01);
  CHECK(std::isnan(rhat(trend)));
  CHECK(split_rhat(trend) > 1.5);
}

TEST_CASE("degenerate inputs give NaN, never a crash", "[diagnostics]") {
  CHECK(std::isnan(split_rhat({})));
  CHECK(std::isnan(ess({})));
  CHECK(std::isnan(split_rhat({{1, 2}})));
  const ChainDraws constant = {{2, 2, 2, 2, 2, 2, 2, 2, 2, 2}, {2, 2, 2, 2, 2, 2, 2, 2, 2, 2}};
  CHECK(std::isnan(split_rhat(constant)));
  CHECK(std::isnan(bulk_ess(constant)));
  CHECK(std::isnan(rank_normalized_rhat(constant)));
  const ChainDraws with_nan = {{1, 2, 3, std::nan(""), 5, 6, 7, 8}, {1, 2, 3, 4, 5, 6, 7, 8}};
  CHECK(std::isnan(split_rhat(with_nan)));
  const SummaryRow r = summarize("k", constant);
  CHECK(r.mean == 2.0);
  CHECK(r.q50 == 2.0);
  CHECK(std::isnan(r.rhat));
  const auto j = to_json(r);
  CHECK(j["rhat"].is_null());
  CHECK(j["mean"] == 2.0);
}

TEST_CASE("ESS of short chains stays within the draws", "[diagnostics]") {
  // 4 to 11 draws per chain: the autocorrelation sum stops before lag n − 5 even when that is
  // negative (it once wrapped around as an unsigned number and wrote past the end: `ppi posterior
  // --samples 8 --burnin 0` crashed). Strongly autocorrelated draws keep the pair sums positive.
  for (int n = 4; n <= 11; ++n) {
    const ChainDraws c = ar1_chains(4, n, 0.95, 40 + static_cast<std::uint64_t>(n));
    const double e = ess(c), b = bulk_ess(c);
    CHECK((std::isnan(e) || (e > 0 && std::isfinite(e))));
    CHECK((std::isnan(b) || (b > 0 && std::isfinite(b))));
    const SummaryRow r = summarize("x", c);
    CHECK(r.draws_per_chain == n);
  }
}

TEST_CASE("summary row: quantiles, table", "[diagnostics]") {
  ChainDraws d = {{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}};
  CHECK(pooled_quantile(d, 0.5) == 6.0);
  CHECK(pooled_quantile(d, 0.05) == Approx(1.5));
  CHECK(pooled_quantile(d, 0.0) == 1.0);
  CHECK(pooled_quantile(d, 1.0) == 11.0);
  const ChainDraws iid = ar1_chains(2, 400, 0.0, 14);
  const SummaryRow r = summarize("log_joint", iid);
  CHECK(r.chains == 2);
  CHECK(r.draws_per_chain == 400);
  CHECK(std::abs(r.mean) < 0.2);
  CHECK(r.sd == Approx(1.0).margin(0.1));
  CHECK(r.q5 < r.q50);
  CHECK(r.q50 < r.q95);
  const std::string t = format_summary_table({r});
  CHECK(t.find("R_hat") != std::string::npos);
  CHECK(t.find("log_joint") != std::string::npos);
  // A name longer than the default column still leaves every line the same length (columns aligned).
  SummaryRow longer = r;
  longer.name = "a_rather_long_quantity_name";
  const std::string t2 = format_summary_table({r, longer});
  std::vector<std::size_t> lengths;
  for (std::size_t b = 0, e; (e = t2.find('\n', b)) != std::string::npos; b = e + 1) lengths.push_back(e - b);
  REQUIRE(lengths.size() == 3);
  CHECK(lengths[0] == lengths[1]);
  CHECK(lengths[1] == lengths[2]);
  // Ranks: ties share their average rank, and the normalised draws are symmetric.
  const ChainDraws z = rank_normalize({{1, 2, 2, 3}});
  CHECK(z[0][1] == z[0][2]);
  CHECK(z[0][0] == Approx(-z[0][3]));
}
