// Benchmark: PBVI, 500 beliefs × 25 backups (Γ_0 = R̄ + 24 backups) on hallway,
// hallway2, RockSample(4,4) and TagAvoid.
//
// For each problem: expand the belief set once (farthest successors ≥ 0.05 apart, seed 0), then time
//   * fast:  ppi::PbviBackup (the matrix formulation of inference/planning/pbvi.cpp), set-up
//            included, best of 3 runs;
//   * naive: the NAIVE REFERENCE below, a straightforward belief-by-belief scalar-loop PBVI
//            backup written only for this comparison, on the same belief set from the same Γ_0.
// Times are this thread's CPU seconds (the machine may be shared; wall time for the fast run is
// shown too), and speed is the ratio naive/fast measured in the same run. The fast run uses the
// screening kernel chosen at run time for this CPU (printed; PPI_PBVI_KERNEL=portable|avx2
// forces a lesser one, e.g. `PPI_PBVI_KERNEL=portable bench_pbvi` for the baseline-x86-64 path).
//
// The naive backup is capped by a budget (default 20 CPU s per problem): when it runs out (tag),
// the naive total for 24 backups is EXTRAPOLATED from the backups it did finish, assuming its
// cost per backup is proportional to |Γ| going in (it is: every cost term is linear in K), with
// |Γ| per backup taken from the fast run. The table marks extrapolated times with '*'.
//
// Correctness: after the backups the naive run completed, the fast run's Γ is compared with the
// naive Γ: same number of vectors and max over B of |V_fast(b) − V_naive(b)| ≤ 1e-9 (exit 1 if not).
//
// Usage: bench_pbvi [naive_budget_seconds]   (files from PPI_PROBLEMS_DIR)
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "runtime/timing.hpp"
#include "inference/planning/alpha_vectors.hpp"
#include "inference/planning/belief_set.hpp"
#include "inference/planning/pbvi.hpp"
#include "stdlib/cassandra.hpp"

using namespace ppi;

namespace {

using Clock = std::chrono::steady_clock;
using timing::seconds_since;

// ------------------------------------------------------------------------------------------
// NAIVE REFERENCE: the textbook PBVI backup (Pineau, Gordon & Thrun 2003), one belief at a time with
// scalar loops, as a straightforward implementation (and AI-Toolbox's) does it:
//   for each (a, o): project every vector, g_{a,o}^k(s) = γ Σ_{s'} T[a](s,s') O[a](s',o) α_k(s')
//                    (the sparse rows of T are used), then for each belief b take
//                    argmax_k Σ_s b(s) g_{a,o}^k(s) (a scalar dot over all S) and add that g to
//                    the running g_a^b = R̄(·,a) + Σ_o g_{a,o}^{k*};
//   then α^b = the g_a^b with the largest g_a^b·b; Γ' = distinct α^b in belief order.
// Ties follow pbvi.hpp's rule (lowest k within γ·τ·P(o|b,a) of the best, lowest a within τ).
// ------------------------------------------------------------------------------------------
AlphaVectors naive_backup(const Pomdp& p, const BeliefSet& B, const AlphaVectors& gamma) {
  const int S = p.num_states(), A = p.num_actions(), Z = p.num_observations(), K = gamma.size();
  const int N = static_cast<int>(B.size());
  const Eigen::MatrixXd& G = gamma.vectors();
  std::vector<Eigen::MatrixXd> running(static_cast<std::size_t>(A));  // S×N per action: g_a^b
  for (int a = 0; a < A; ++a) {
    running[static_cast<std::size_t>(a)].resize(S, N);
    for (int b = 0; b < N; ++b) running[static_cast<std::size_t>(a)].col(b) = p.R.col(a);
  }
  const double tie = pbvi_tie_tolerance(gamma);
  Eigen::MatrixXd proj(S, K);
  std::vector<double> Ocol(static_cast<std::size_t>(S)), reach(static_cast<std::size_t>(S)), scores(static_cast<std::size_t>(K));
  for (int a = 0; a < A; ++a) {
    const auto& T = p.T[static_cast<std::size_t>(a)];
    for (int o = 0; o < Z; ++o) {
      for (int s2 = 0; s2 < S; ++s2) Ocol[static_cast<std::size_t>(s2)] = p.O[static_cast<std::size_t>(a)].coeff(s2, o);
      for (int k = 0; k < K; ++k)
        for (int s = 0; s < S; ++s) {
          double x = 0;
          for (TransitionMatrix::InnerIterator it(T, s); it; ++it)
            x += it.value() * Ocol[static_cast<std::size_t>(it.col())] * G(it.col(), k);
          proj(s, k) = p.discount * x;
        }
      for (int s = 0; s < S; ++s) {
        double x = 0;
        for (TransitionMatrix::InnerIterator it(T, s); it; ++it) x += it.value() * Ocol[static_cast<std::size_t>(it.col())];
        reach[static_cast<std::size_t>(s)] = x;  // P(o | s, a)
      }
      for (int b = 0; b < N; ++b) {
        const double* bb = B[static_cast<std::size_t>(b)].data();
        double best = -std::numeric_limits<double>::infinity(), mass = 0;
        for (int k = 0; k < K; ++k) {
          const double* g = proj.col(k).data();
          double x = 0;
          for (int s = 0; s < S; ++s) x += bb[s] * g[s];
          scores[static_cast<std::size_t>(k)] = x;
          best = std::max(best, x);
        }
        for (int s = 0; s < S; ++s) mass += bb[s] * reach[static_cast<std::size_t>(s)];
        int best_k = 0;
        while (scores[static_cast<std::size_t>(best_k)] < best - p.discount * tie * mass) ++best_k;
        double* r = running[static_cast<std::size_t>(a)].col(b).data();
        const double* g = proj.col(best_k).data();
        for (int s = 0; s < S; ++s) r[s] += g[s];
      }
    }
  }
  std::map<std::vector<double>, int> seen;
  std::vector<std::vector<double>> vecs;
  std::vector<int> actions;
  for (int b = 0; b < N; ++b) {
    std::vector<double> v(static_cast<std::size_t>(A));
    for (int a = 0; a < A; ++a) v[static_cast<std::size_t>(a)] = running[static_cast<std::size_t>(a)].col(b).dot(B[static_cast<std::size_t>(b)]);
    const double vmax = *std::max_element(v.begin(), v.end());
    int best_a = 0;
    while (v[static_cast<std::size_t>(best_a)] < vmax - tie) ++best_a;
    const auto col = running[static_cast<std::size_t>(best_a)].col(b);
    std::vector<double> content(col.data(), col.data() + S);
    if (seen.emplace(content, 0).second) {
      vecs.push_back(std::move(content));
      actions.push_back(best_a);
    }
  }
  Eigen::MatrixXd M(S, static_cast<Eigen::Index>(vecs.size()));
  for (std::size_t k = 0; k < vecs.size(); ++k)
    M.col(static_cast<Eigen::Index>(k)) = Eigen::Map<const Eigen::VectorXd>(vecs[k].data(), S);
  return AlphaVectors(std::move(M), std::move(actions));
}

double max_value_gap(const AlphaVectors& x, const AlphaVectors& y, const BeliefSet& B) {
  double gap = 0;
  for (const auto& b : B) gap = std::max(gap, std::abs(x.value(b) - y.value(b)));
  return gap;
}

struct Row {
  std::string name;
  int S = 0, A = 0, Z = 0;
  std::size_t beliefs = 0;
  double expand_s = 0, setup_s = 0, fast_s = 0, fast_cpu = 0, naive_s = 0;
  bool extrapolated = false;
  int naive_backups = 0;
  int vectors = 0;
  double value = 0, gap = 0;
  bool same_count = true;
};

}  // namespace

int main(int argc, char** argv) try {
  const double budget = argc > 1 ? std::atof(argv[1]) : 20.0;
  const int total_backups = 25;  // Γ_0 + 24 backups
  const std::vector<std::string> files = {"hallway.POMDP", "hallway2.POMDP", "RockSample_4_4.pomdp", "TagAvoid.pomdp"};
  std::vector<Row> rows;
  bool ok = true;
  for (const auto& file : files) {
    Row row;
    row.name = file;
    const Pomdp p = read_cassandra_file(std::string(PPI_PROBLEMS_DIR) + "/" + file);
    row.S = p.num_states();
    row.A = p.num_actions();
    row.Z = p.num_observations();

    const double e0 = ppi::timing::thread_cpu_seconds();
    Rng rng = make_rng(0);
    BeliefExpansionOptions ex;
    ex.max_beliefs = 500;
    const BeliefSet B = expand_beliefs(p, ex, rng);
    row.expand_s = ppi::timing::thread_cpu_seconds() - e0;
    row.beliefs = B.size();

    // Fast: best of 3 (set-up + 24 backups).
    std::vector<int> k_in;  // |Γ| entering each backup
    AlphaVectors fast;
    row.fast_s = row.fast_cpu = std::numeric_limits<double>::infinity();
    for (int rep = 0; rep < 3; ++rep) {
      const auto t0 = Clock::now();
      const double c0 = ppi::timing::thread_cpu_seconds();
      PbviBackup op(p, B);
      const double setup = ppi::timing::thread_cpu_seconds() - c0;
      AlphaVectors g = AlphaVectors::immediate_reward(p);
      std::vector<int> sizes;
      for (int n = 1; n < total_backups; ++n) {
        sizes.push_back(g.size());
        g = op(g);
      }
      row.fast_s = std::min(row.fast_s, seconds_since(t0));
      const double cpu = ppi::timing::thread_cpu_seconds() - c0;
      if (cpu < row.fast_cpu) {
        row.fast_cpu = cpu;
        row.setup_s = setup;
      }
      fast = std::move(g);
      k_in = std::move(sizes);
    }
    row.vectors = fast.size();
    row.value = fast.value(p.start);

    // Naive, within the budget.
    const double n0 = ppi::timing::thread_cpu_seconds();
    AlphaVectors naive = AlphaVectors::immediate_reward(p);
    int done = 0;
    while (done < total_backups - 1 && (done == 0 || ppi::timing::thread_cpu_seconds() - n0 < budget)) {
      naive = naive_backup(p, B, naive);
      ++done;
    }
    const double naive_measured = ppi::timing::thread_cpu_seconds() - n0;
    row.naive_backups = done;
    if (done < total_backups - 1) {
      double k_done = 0, k_all = 0;
      for (int n = 0; n < total_backups - 1; ++n) (n < done ? k_done : k_all) += k_in[static_cast<std::size_t>(n)];
      k_all += k_done;
      row.naive_s = naive_measured * k_all / k_done;
      row.extrapolated = true;
    } else {
      row.naive_s = naive_measured;
    }

    // Fast Γ after the same number of backups, for the correctness check.
    AlphaVectors fast_same = fast;
    if (done < total_backups - 1) {
      PbviBackup op(p, B);
      fast_same = AlphaVectors::immediate_reward(p);
      for (int n = 0; n < done; ++n) fast_same = op(fast_same);
    }
    row.same_count = fast_same.size() == naive.size();
    row.gap = max_value_gap(fast_same, naive, B);
    if (!row.same_count || !(row.gap <= 1e-9)) ok = false;
    rows.push_back(row);
    fmt::print(stderr, "{}: done ({} naive backups in {:.1f} s)\n", file, done, naive_measured);
  }

  fmt::print("PBVI, 500 beliefs x 25 backups (Gamma_0 = R + 24 backups), one thread, screening kernel: {}\n",
             pbvi_screening_kernel());
  fmt::print("{:<21} {:>10} {:>4} {:>7} {:>7} {:>8} {:>8} {:>9} {:>9} {:>9} {:>7} {:>6} {:>9} {:>8}\n", "problem", "S/A/Z", "|B|",
             "expand", "set-up", "fast", "fast", "backup/s", "naive", "speed-up", "naive", "|Gam|", "V(b0)", "max");
  fmt::print("{:<21} {:>10} {:>4} {:>7} {:>7} {:>8} {:>8} {:>9} {:>9} {:>9} {:>7} {:>6} {:>9} {:>8}\n", "", "", "", "cpu s",
             "cpu s", "wall s", "cpu s", "(cpu)", "cpu s", "(cpu)", "backups", "", "", "gap");
  for (const auto& r : rows)
    fmt::print("{:<21} {:>10} {:>4} {:>7.3f} {:>7.3f} {:>8.3f} {:>8.3f} {:>9.1f} {:>8.2f}{} {:>8.1f}x {:>7} {:>6} {:>9.4f} {:>8.1e}{}\n",
               r.name, fmt::format("{}/{}/{}", r.S, r.A, r.Z), r.beliefs, r.expand_s, r.setup_s, r.fast_s, r.fast_cpu,
               (total_backups - 1) / r.fast_cpu, r.naive_s, r.extrapolated ? "*" : " ", r.naive_s / r.fast_cpu,
               r.naive_backups, r.vectors, r.value, r.gap, r.same_count ? "" : " (vector counts differ!)");
  fmt::print("fast: belief-set set-up + 24 backups, best of 3 (expansion excluded); backup/s = 24 / fast cpu s.\n");
  fmt::print("naive: the NAIVE REFERENCE in this file, same belief set, same Gamma_0; speed-up = naive cpu / fast cpu.\n");
  fmt::print("'*': the naive reference ran only 'naive backups' backups (budget {} cpu s); its time for 24 is\n"
             "     extrapolated per backup in proportion to |Gamma| entering each backup.\n", budget);
  fmt::print("max gap: max over B of |V_fast(b) - V_naive(b)| after the naive backups (must be <= 1e-9): {}\n",
             ok ? "OK" : "FAILED");
  return ok ? 0 : 1;
} catch (const std::exception& e) {
  fmt::print(stderr, "bench_pbvi: {}\n", e.what());
  return 2;
}
