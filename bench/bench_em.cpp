// EM (Baum–Welch) iterations per second on 2,500 time steps, for a tiger-sized model (K = 2) and a
// hallway-sized one (K = 25, 5 actions, 21 observations), against a baseline measured in the same
// run: the textbook log-space forward–backward (no scaling, log-sum-exp in plain loops over
// nested std::vector), with the same M-step. Both start from the same random parameters; the
// bench checks that their log-likelihood traces agree before it reports a speed ratio.
//
// Usage: bench_em [seconds-per-measurement, default 1]
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <vector>

#include "inference/em.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/domains/tiger.hpp"
#include "runtime/timing.hpp"

using namespace ppi;

namespace {

using Clock = std::chrono::steady_clock;

using timing::seconds_since;

// ---- data --------------------------------------------------------------------------------------

Dataset simulate(const Pomdp& m, int episodes, int length, std::uint64_t seed) {
  Rng rng = make_rng(seed, {1});
  Simulator sim(m, rng);
  Dataset d;
  for (int e = 0; e < episodes; ++e) {
    sim.reset();
    History h;
    for (int t = 0; t < length; ++t) {
      const int a = std::min(m.num_actions() - 1, static_cast<int>(uniform01(rng) * m.num_actions()));
      const StepResult r = sim.step(a);
      h.steps.push_back({a, r.observation, r.reward});
    }
    d.histories.push_back(std::move(h));
  }
  return d;
}

// A random hallway-sized model: sparse-ish transitions (each state reaches 4 neighbours), noisy
// observations, a reward of 1 in one state.
Pomdp random_hallway_like(int K, int A, int Z, std::uint64_t seed) {
  Rng rng = make_rng(seed, {2});
  Pomdp m;
  m.state_names = numbered_names("s", K);
  m.action_names = numbered_names("a", A);
  m.observation_names = numbered_names("o", Z);
  m.R = Eigen::MatrixXd::Zero(K, A);
  m.R.row(K - 1).setOnes();
  for (int a = 0; a < A; ++a) {
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(K, K), O(K, Z);
    for (int s = 0; s < K; ++s) {
      for (int d = 0; d < 4; ++d) T(s, (s + a * d + d) % K) += 0.05 + uniform01(rng);
      T.row(s) /= T.row(s).sum();
      for (int z = 0; z < Z; ++z) O(s, z) = 0.05 + (z == s % Z ? 3.0 : 0.0) + uniform01(rng) * 0.2;
      O.row(s) /= O.row(s).sum();
    }
    m.T.push_back(sparse_rows(T));
    m.O.push_back(sparse_cols(O));
  }
  m.start = Eigen::VectorXd::Constant(K, 1.0 / K);
  m.validate();
  return m;
}

// ---- baseline: log-space forward–backward in plain loops ----------------------------------------

double log_sum_exp(const std::vector<double>& x) {
  double m = -std::numeric_limits<double>::infinity();
  for (double v : x) m = std::max(m, v);
  if (!std::isfinite(m)) return m;
  double s = 0.0;
  for (double v : x) s += std::exp(v - m);
  return m + std::log(s);
}

struct Episode {
  std::vector<int> a, o, r;
};

std::vector<Episode> encode(const Dataset& d, const RewardSymbolTable& rs) {
  std::vector<Episode> out;
  for (const auto& h : d.histories) {
    Episode e;
    for (const auto& s : h.steps) {
      e.a.push_back(s.action);
      e.o.push_back(s.observation);
      e.r.push_back(rs.symbol(s.reward));
    }
    if (!e.a.empty()) out.push_back(std::move(e));
  }
  return out;
}

// One EM iteration (E-step on p, then the same MAP M-step as fit_em); returns log p(D | p before).
double baseline_iteration(EmParameters& p, const std::vector<Episode>& data, double kappa) {
  const int K = p.num_states(), A = p.num_actions(), Z = p.num_observations(), R = p.num_rewards();
  using Vec = std::vector<double>;
  using Mat = std::vector<Vec>;
  // Log parameters.
  Vec lstart(K);
  std::vector<Mat> lT(A, Mat(K, Vec(K))), lO(A, Mat(K, Vec(Z))), lR(A, Mat(K, Vec(R)));
  for (int k = 0; k < K; ++k) lstart[k] = std::log(p.start[k]);
  for (int a = 0; a < A; ++a)
    for (int j = 0; j < K; ++j) {
      for (int k = 0; k < K; ++k) lT[a][j][k] = std::log(p.T[a](j, k));
      for (int o = 0; o < Z; ++o) lO[a][j][o] = std::log(p.Omega[a](j, o));
      for (int r = 0; r < R; ++r) lR[a][j][r] = std::log(p.Rw[a](j, r));
    }
  // Expected counts.
  Vec nstart(K, 0.0);
  std::vector<Mat> nT(A, Mat(K, Vec(K, 0.0))), nO(A, Mat(K, Vec(Z, 0.0))), nR(A, Mat(K, Vec(R, 0.0)));
  double total = 0.0;
  Vec terms(K);
  for (const Episode& ep : data) {
    const int L = static_cast<int>(ep.a.size());
    Mat le(L + 1, Vec(K, 0.0)), la(L + 1, Vec(K)), lb(L + 1, Vec(K, 0.0));
    for (int t = 0; t <= L; ++t)
      for (int k = 0; k < K; ++k)
        le[t][k] = (t < L ? lR[ep.a[t]][k][ep.r[t]] : 0.0) + (t > 0 ? lO[ep.a[t - 1]][k][ep.o[t - 1]] : 0.0);
    for (int k = 0; k < K; ++k) la[0][k] = lstart[k] + le[0][k];
    for (int t = 1; t <= L; ++t)
      for (int k = 0; k < K; ++k) {
        for (int j = 0; j < K; ++j) terms[j] = la[t - 1][j] + lT[ep.a[t - 1]][j][k];
        la[t][k] = log_sum_exp(terms) + le[t][k];
      }
    for (int t = L - 1; t >= 0; --t)
      for (int j = 0; j < K; ++j) {
        for (int k = 0; k < K; ++k) terms[k] = lT[ep.a[t]][j][k] + le[t + 1][k] + lb[t + 1][k];
        lb[t][j] = log_sum_exp(terms);
      }
    const double ll = log_sum_exp(la[L]);
    total += ll;
    for (int t = 0; t <= L; ++t)
      for (int k = 0; k < K; ++k) {
        const double g = std::exp(la[t][k] + lb[t][k] - ll);
        if (t == 0) nstart[k] += g;
        if (t < L) nR[ep.a[t]][k][ep.r[t]] += g;
        if (t > 0) nO[ep.a[t - 1]][k][ep.o[t - 1]] += g;
      }
    for (int t = 0; t < L; ++t)
      for (int j = 0; j < K; ++j)
        for (int k = 0; k < K; ++k)
          nT[ep.a[t]][j][k] += std::exp(la[t][j] + lT[ep.a[t]][j][k] + le[t + 1][k] + lb[t + 1][k] - ll);
  }
  // M-step.
  auto normalised = [kappa](const Vec& counts, auto&& out) {
    double s = 0.0;
    for (double c : counts) s += c + kappa;
    for (std::size_t i = 0; i < counts.size(); ++i) out(static_cast<int>(i)) = (counts[i] + kappa) / s;
  };
  normalised(nstart, [&](int k) -> double& { return p.start[k]; });
  for (int a = 0; a < A; ++a)
    for (int j = 0; j < K; ++j) {
      normalised(nT[a][j], [&](int k) -> double& { return p.T[a](j, k); });
      normalised(nO[a][j], [&](int o) -> double& { return p.Omega[a](j, o); });
      normalised(nR[a][j], [&](int r) -> double& { return p.Rw[a](j, r); });
    }
  return total;
}

// ---- measurement -------------------------------------------------------------------------------

struct Case {
  const char* name;
  Dataset data;
  int A, Z, K;
  RewardSymbolTable rewards;
};

struct Speed {
  double iterations_per_second = 0.0;
  std::vector<double> trace;
};

// Best of three timed runs of fit_em (one restart, never converging), each ~`budget` seconds.
Speed time_fit_em(const Case& c, double budget) {
  EmOptions o;
  o.states = c.K;
  o.tolerance = 0.0;
  o.seed = 1;
  // Calibrate the number of iterations on a short run.
  o.max_iterations = 5;
  auto t0 = Clock::now();
  EmResult r = fit_em(c.data, c.A, c.Z, c.rewards, o);
  const double per = seconds_since(t0) / o.max_iterations;
  o.max_iterations = std::max(5, static_cast<int>(budget / per));
  Speed s;
  for (int rep = 0; rep < 3; ++rep) {
    t0 = Clock::now();
    r = fit_em(c.data, c.A, c.Z, c.rewards, o);
    s.iterations_per_second = std::max(s.iterations_per_second, r.iterations / seconds_since(t0));
  }
  s.trace = r.log_likelihood_trace;
  return s;
}

Speed time_baseline(const Case& c, double budget) {
  const std::vector<Episode> data = encode(c.data, c.rewards);
  Rng rng = make_rng(1, {0});  // fit_em's first restart draws from make_rng(seed, {0})
  const EmParameters start = EmParameters::random(c.K, c.A, c.Z, c.rewards.size(), rng);
  Speed s;
  for (int rep = 0; rep < 3; ++rep) {
    EmParameters p = start;
    std::vector<double> trace;
    const auto t0 = Clock::now();
    int n = 0;
    while (n < 3 || seconds_since(t0) < budget) {
      trace.push_back(baseline_iteration(p, data, 1e-3));
      ++n;
    }
    s.iterations_per_second = std::max(s.iterations_per_second, n / seconds_since(t0));
    if (trace.size() > s.trace.size()) s.trace = trace;
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const double budget = argc > 1 ? std::atof(argv[1]) : 1.0;
  if (!(budget > 0)) {
    std::fprintf(stderr, "usage: bench_em [seconds-per-measurement > 0]\n");
    return 2;
  }
  std::vector<Case> cases;
  {
    const Pomdp tiger = domains::tiger();
    cases.push_back({"tiger-sized (K=2, |A|=3, |O|=2, |R|=3)", simulate(tiger, 50, 50, 11), 3, 2, 2,
                     RewardSymbolTable::from_pomdp(tiger)});
    const Pomdp hall = random_hallway_like(25, 5, 21, 12);
    cases.push_back({"hallway-sized (K=25, |A|=5, |O|=21, |R|=2)", simulate(hall, 25, 100, 12), 5, 21, 25,
                     RewardSymbolTable::from_pomdp(hall)});
  }
  std::printf("EM iterations per second on 2,500 time steps (best of 3, ~%.1f s each)\n", budget);
  std::printf("baseline: unscaled log-space forward-backward, plain loops, same M-step (in this file)\n\n");
  std::printf("%-44s %14s %14s %8s %12s\n", "data", "fit_em it/s", "baseline it/s", "ratio", "max rel dll");
  bool ok = true;
  for (const Case& c : cases) {
    if (c.data.num_steps() != 2500) return 1;
    const Speed fast = time_fit_em(c, budget);
    const Speed base = time_baseline(c, budget);
    // The two traces start from the same parameters and must agree where both exist.
    double diff = 0.0;
    const std::size_t n = std::min(fast.trace.size(), base.trace.size());
    for (std::size_t i = 0; i < n; ++i)
      diff = std::max(diff, std::abs(fast.trace[i] - base.trace[i]) / std::abs(base.trace[i]));
    ok = ok && diff < 1e-8;
    std::printf("%-44s %14.1f %14.1f %7.1fx %12.2e\n", c.name, fast.iterations_per_second,
                base.iterations_per_second, fast.iterations_per_second / base.iterations_per_second, diff);
  }
  if (!ok) {
    std::printf("\nerror: fit_em and the baseline disagree on the log-likelihood trace\n");
    return 1;
  }
  return 0;
}
