// Beam-sampler throughput: sweeps per second of the full §2.5 iteration (world-model layout) on
// 2,500 time steps (episodes of 50 steps) of random-action data from tiger-, hallway- and
// tag-sized POMDPs, one core.
//
// Baseline, measured in the same run on the same data: a dense forward-filtering
// backward-sampling pass WITHOUT slice pruning (textbook O(T·K²) loops), on a K-state model of the
// same sizes, for K = the sampler's mean K and for K = the mean number of states alive during its
// FFBS (after extension). The ratio printed is beam sweeps/s ÷ dense passes/s: 1 means one whole
// beam iteration (slices, extension, FFBS, pruning, counts, tables, α0/γ, β and every row) costs
// as much as the dense FFBS step alone. Times are thread CPU time (the machine may be shared).
//
// Usage: bench_beam [CPU seconds per measurement (default 2)] [tiger|hallway|tag|ident30]
#include <Eigen/Core>
#include <ctime>
#include <span>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "runtime/timing.hpp"
#include "inference/beam_sampler.hpp"
#include "inference/iohmm_data.hpp"
#include "runtime/pomdp.hpp"
#include "runtime/simulator.hpp"
#include "stdlib/cassandra.hpp"
#include "stdlib/domains/tiger.hpp"

using namespace ppi;

namespace {

// A random sparse POMDP of the given size (used when a problem file is missing): each row of T
// has 3 successors, each row of O 3 observations, rewards from {-1, 0, 10}.
Pomdp random_pomdp(int S, int A, int O, std::uint64_t seed) {
  Rng rng = make_rng(seed);
  Pomdp p;
  p.state_names = numbered_names("s", S);
  p.action_names = numbered_names("a", A);
  p.observation_names = numbered_names("o", O);
  auto sparse_row = [&](int n, auto row) {
    row.setZero();
    for (int i = 0; i < 3; ++i) row[std::min(static_cast<int>(uniform01(rng) * n), n - 1)] += uniform01(rng) + 0.1;
    row /= row.sum();
  };
  for (int a = 0; a < A; ++a) {
    Eigen::MatrixXd T(S, S), Om(S, O);
    for (int s = 0; s < S; ++s) {
      sparse_row(S, T.row(s));
      sparse_row(O, Om.row(s));
    }
    p.T.push_back(sparse_rows(T));
    p.O.push_back(sparse_cols(Om));
  }
  p.R.resize(S, A);
  const double rv[3] = {-1.0, 0.0, 10.0};
  for (int s = 0; s < S; ++s)
    for (int a = 0; a < A; ++a) p.R(s, a) = rv[std::min(static_cast<int>(uniform01(rng) * 3), 2)];
  p.start = Eigen::VectorXd::Constant(S, 1.0 / S);
  p.validate();
  return p;
}

// A POMDP whose states are nearly identifiable (state s emits observation s with 0.9), so the
// posterior K is large: shows how the sliced trellis scales against T·K².
Pomdp identifiable_pomdp(int S, int A, std::uint64_t seed) {
  Pomdp p = random_pomdp(S, A, S, seed);
  Eigen::MatrixXd Om = Eigen::MatrixXd::Constant(S, S, 0.1 / (S - 1));
  for (int s = 0; s < S; ++s) Om(s, s) = 0.9;
  for (auto& O : p.O) O = sparse_cols(Om);
  p.validate();
  return p;
}

Pomdp load(const std::string& file, int S, int A, int O, std::string& origin) {
  const std::string path = std::string(PPI_PROBLEMS_DIR) + "/" + file;
  try {
    Pomdp p = read_cassandra_file(path);
    origin = path;
    return p;
  } catch (const std::exception& e) {
    origin = "random sparse POMDP of the same size (" + std::string(e.what()) + ")";
    return random_pomdp(S, A, O, 17);
  }
}

Dataset random_action_data(const Pomdp& m, int steps, int length, Rng& rng) {
  Dataset d;
  for (int done = 0; done < steps; done += length) {
    Simulator sim(m, rng);
    History h;
    for (int t = 0; t < length && done + t < steps; ++t) {
      const int a = std::min(static_cast<int>(uniform01(rng) * m.num_actions()), m.num_actions() - 1);
      const StepResult r = sim.step(a);
      h.steps.push_back({a, r.observation, r.reward});
    }
    d.histories.push_back(std::move(h));
  }
  return d;
}

// Baseline: one dense FFBS pass over K states with no slices, in the world-model layout:
// α_1 ∝ P0 ⊙ e_1, α_t(k) ∝ Σ_j α_{t-1}(j) T[a](j,k) · e_t(k), then backward sampling
// s_t ~ α_t(k) T[a_t](k, s_{t+1}). Plain loops over contiguous rows, buffers preallocated:
// the textbook O(T·K²) implementation.
struct DenseFfbs {
  int K;
  std::vector<RowMatrix> T;   // [a] K × K
  std::vector<RowMatrix> Om;  // [a] K × |O|
  std::vector<RowMatrix> Rw;  // [a] K × |R|
  Eigen::VectorXd start;
  std::vector<double> f, w;
  std::vector<int> path;

  // A random model of K states with the problem's sizes (the cost depends only on the sizes).
  DenseFfbs(int K_, int A, int O, int R, Rng& rng) : K(K_) {
    auto random_rows = [&](int rows, int cols) {
      RowMatrix m(rows, cols);
      for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < cols; ++j) m(i, j) = uniform01(rng) + 1e-3;
        m.row(i) /= m.row(i).sum();
      }
      return m;
    };
    for (int a = 0; a < A; ++a) {
      T.push_back(random_rows(K, K));
      Om.push_back(random_rows(K, O));
      Rw.push_back(random_rows(K, R));
    }
    start = random_rows(1, K).row(0).transpose();
    w.resize(static_cast<std::size_t>(K));
  }

  double run(const IohmmData& d, Rng& rng) {
    double ll = 0;
    for (const auto& ep : d.episodes) {
      const int L = ep.size();
      f.resize(static_cast<std::size_t>((L + 1) * K));
      for (int t = 0; t <= L; ++t) {
        double* cur = &f[static_cast<std::size_t>(t * K)];
        if (t == 0) {
          for (int k = 0; k < K; ++k) cur[k] = start[k];
        } else {
          const double* prev = &f[static_cast<std::size_t>((t - 1) * K)];
          const int a = ep.inputs[static_cast<std::size_t>(t - 1)], o = ep.outputs[kObservationChannel][static_cast<std::size_t>(t - 1)];
          const RowMatrix& Ta = T[static_cast<std::size_t>(a)];
          for (int k = 0; k < K; ++k) cur[k] = 0.0;
          for (int j = 0; j < K; ++j) {
            const double fj = prev[j];
            const double* row = Ta.row(j).data();
            for (int k = 0; k < K; ++k) cur[k] += fj * row[k];
          }
          for (int k = 0; k < K; ++k) cur[k] *= Om[static_cast<std::size_t>(a)](k, o);
        }
        if (t < L) {
          const int a = ep.inputs[static_cast<std::size_t>(t)], r = ep.outputs[kRewardChannel][static_cast<std::size_t>(t)];
          for (int k = 0; k < K; ++k) cur[k] *= Rw[static_cast<std::size_t>(a)](k, r);
        }
        double c = 0;
        for (int k = 0; k < K; ++k) c += cur[k];
        for (int k = 0; k < K; ++k) cur[k] /= c;
        ll += std::log(c);
      }
      path.assign(static_cast<std::size_t>(L + 1), 0);
      path[static_cast<std::size_t>(L)] = sample_index(rng, std::span<const double>(&f[static_cast<std::size_t>(L * K)], static_cast<std::size_t>(K)), 1.0);
      for (int t = L - 1; t >= 0; --t) {
        const RowMatrix& Ta = T[static_cast<std::size_t>(ep.inputs[static_cast<std::size_t>(t)])];
        const int next = path[static_cast<std::size_t>(t + 1)];
        double total = 0;
        for (int k = 0; k < K; ++k) total += w[static_cast<std::size_t>(k)] = f[static_cast<std::size_t>(t * K + k)] * Ta(k, next);
        path[static_cast<std::size_t>(t)] = sample_index(rng, w, total);
      }
    }
    return ll;
  }
};

// Dense FFBS passes per CPU second on a K-state model of the problem's sizes.
double dense_rate(int K, int A, int O, int R, const IohmmData& d, double budget, Rng& rng) {
  DenseFfbs dense(std::max(K, 1), A, O, R, rng);
  int passes = 0;
  double sink = 0;
  const double t1 = ppi::timing::thread_cpu_seconds();
  while (ppi::timing::thread_cpu_seconds() - t1 < budget || passes < 20) {
    sink += dense.run(d, rng);
    ++passes;
  }
  const double rate = passes / (ppi::timing::thread_cpu_seconds() - t1);
  return sink == 0.0 ? rate : rate;  // keep the result alive
}

void bench(const std::string& name, const Pomdp& model, const std::string& origin, double budget) {
  Rng rng = make_rng(2010, {static_cast<std::uint64_t>(model.num_states())});
  const Dataset data = random_action_data(model, 2500, 50, rng);
  const RewardSymbolTable rewards = RewardSymbolTable::from_pomdp(model);
  const IohmmData d = world_model_data(data, model.num_actions(), model.num_observations(), rewards);
  BeamSampler sampler(d, BeamSamplerOptions{.emission_prior = {1.0, 0.1}});
  sampler.initialise(rng);
  // Burn in so that K and the hyperparameters are at their working values.
  for (int i = 0; i < 300; ++i) sampler.iterate(rng);
  int sweeps = 0;
  double K = 0, K_ext = 0, trellis = 0, added = 0;
  const double t0 = ppi::timing::thread_cpu_seconds();
  while (ppi::timing::thread_cpu_seconds() - t0 < budget || sweeps < 20) {
    const IterationStats& st = sampler.iterate(rng);
    K += st.num_states;
    K_ext += st.num_states + st.states_pruned;  // states alive during the FFBS of this sweep
    trellis += static_cast<double>(st.trellis_pairs);
    added += st.states_added;
    ++sweeps;
  }
  const double beam = sweeps / (ppi::timing::thread_cpu_seconds() - t0);
  K /= sweeps;
  K_ext /= sweeps;
  trellis /= sweeps;
  added /= sweeps;
  const int A = model.num_actions(), O = model.num_observations(), R = rewards.size();
  const int k1 = static_cast<int>(std::lround(K)), k2 = static_cast<int>(std::lround(K_ext));
  const double dense_k = dense_rate(k1, A, O, R, d, budget / 2, rng);
  const double dense_ext = dense_rate(k2, A, O, R, d, budget / 2, rng);
  std::printf("%-8s |S|=%-4d |A|=%d |O|=%-3d |R|=%-3d steps=%d  (%s)\n", name.c_str(), model.num_states(), A, O, R,
              d.num_steps(), origin.c_str());
  std::printf("  beam sampler, full sweep : %9.1f sweeps/s  mean K %.1f (after extension %.1f, %.1f states added/sweep)\n",
              beam, K, K_ext, added);
  std::printf("    trellis: %.0f above-slice pairs/sweep = %.2f per step; dense T*K_ext^2 would be %.0f\n", trellis,
              trellis / d.num_steps(), d.num_steps() * K_ext * K_ext);
  std::printf("  baseline dense FFBS, K=%-3d: %9.1f passes/s  -> ratio beam sweep / dense pass = %.2f\n", k1, dense_k,
              beam / dense_k);
  std::printf("  baseline dense FFBS, K=%-3d: %9.1f passes/s  -> ratio beam sweep / dense pass = %.2f\n", k2, dense_ext,
              beam / dense_ext);
}

}  // namespace

int main(int argc, char** argv) {
  const double budget = argc > 1 ? std::atof(argv[1]) : 2.0;
  const std::string only = argc > 2 ? argv[2] : "";  // optional: run one problem (for profiling)
  auto want = [&](const char* name) { return only.empty() || only == name; };
  std::printf("bench_beam: one core, 2,500 random-action steps, episodes of 50; %.1f CPU s per measurement\n", budget);
  std::string origin;
  if (want("tiger")) bench("tiger", domains::tiger(), "stdlib/domains/tiger.hpp", budget);
  if (want("hallway")) bench("hallway", load("hallway.POMDP", 60, 5, 21, origin), origin, budget);
  if (want("tag")) bench("tag", load("TagAvoid.pomdp", 870, 5, 30, origin), origin, budget);
  if (want("ident30"))
    bench("ident30", identifiable_pomdp(30, 5, 23), "30 nearly identifiable states, 5 actions, 30 observations", budget);
  return 0;
}
